#include "problems/srshock.hpp"

#include <cmath>
#include <string>

#include "core/params.hpp"
#include "problems/sod.hpp"

namespace kilonova {

void declare_srshock_parameters(ParameterSchema& schema) {
  declare_tube_parameters(
      schema, {{10.0, 1.0}, {40.0 / 3.0, 1e-6}, 1600.0, "computing-frame baryon density N"});
}

// The lattice is the Sod tube's, with N in place of rho (equal baryon
// numbers); the scheme derives n = N / gamma and u from P at start-up.
template <int D>
InitialConditions<D> make_srshock(const Parameters& params, const EquationOfState& eos,
                                  double eta) {
  if (params.string("SPH", "scheme") != "special_relativistic")
    params.fail("SPH", "scheme", "must be special_relativistic for Problem:type srshock");
  for (const std::string side : {"left", "right"}) {
    const double v = params.real("Problem", side + "_velocity");
    if (!(std::abs(v) < 1.0))
      params.fail("Problem", side + "_velocity", "must satisfy |v| < 1 (c = 1)");
  }
  return make_sod<D>(params, eos, eta);
}

template InitialConditions<1> make_srshock<1>(const Parameters&, const EquationOfState&, double);
template InitialConditions<2> make_srshock<2>(const Parameters&, const EquationOfState&, double);
template InitialConditions<3> make_srshock<3>(const Parameters&, const EquationOfState&, double);

}  // namespace kilonova
