#pragma once
// An isothermal atmosphere in hydrostatic equilibrium in the uniform field of
// ExternalPotential (g along the last axis, pointing down):
// rho(z) = rho0 exp(-z / H), P = c^2 rho, H = c^2 / |g|, in a box with the
// gas resting on z = 0; in 2D/3D periodic across. Optionally a blob of
// denser gas at the same pressure (cooler), which sinks through it.
// Particles sit on a cubic lattice with masses following the profile, so h
// is uniform.
#include "problems/problem.hpp"

namespace kilonova {

void declare_atmosphere_parameters(ParameterSchema& schema);

template <int D>
InitialConditions<D> make_atmosphere(const Parameters& params, const EquationOfState& eos,
                                     double eta);

// The particles make_atmosphere builds, without building them.
template <int D>
double atmosphere_particle_count(const Parameters& params);

// rho(z) / rho0 of the isothermal atmosphere of scale height H.
inline double isothermal_profile(double z, double scale_height) {
  return std::exp(-z / scale_height);
}

}  // namespace kilonova
