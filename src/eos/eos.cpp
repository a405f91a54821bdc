#include "eos/eos.hpp"

#include "core/params.hpp"
#include "eos/ideal_gas.hpp"

namespace kilonova {

void declare_eos_parameters(ParameterSchema& schema) {
  schema.add(string_param("EOS", "type", "ideal_gas", "equation of state", {"ideal_gas"}));
  schema.add(greater_than(real_param("EOS", "gamma", 5.0 / 3.0, "adiabatic index (> 1)"), 1.0));
}

std::unique_ptr<EquationOfState> make_eos(const Parameters& params) {
  return std::make_unique<IdealGas>(params.real("EOS", "gamma"));
}

}  // namespace kilonova
