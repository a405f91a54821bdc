#pragma once
// Sedov-Taylor point explosion (seed section 4): energy E released as heat in
// a small balloon of uniform gas, in a periodic box with the blast at its
// centre, or in the octant 0 < x_i < L with the blast at the origin and
// reflecting planes, which then holds E / 2^D.
#include "problems/problem.hpp"

namespace kilonova {

void declare_sedov_parameters(ParameterSchema& schema);

template <int D>
InitialConditions<D> make_sedov(const Parameters& params, const EquationOfState& eos, double eta);

// The particles make_sedov builds, without building them.
template <int D>
double sedov_particle_count(const Parameters& params);

}  // namespace kilonova
