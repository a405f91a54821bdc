#pragma once
// Sod shock tube (seed eq. 13) in 1D, 2D and 3D: two uniform states of
// equal-mass particles meeting at x = interface; in 2D/3D a thin periodic box.
#include "problems/problem.hpp"

namespace kilonova {

void declare_sod_parameters(ParameterSchema& schema);

template <int D>
InitialConditions<D> make_sod(const Parameters& params, const EquationOfState& eos, double eta);

}  // namespace kilonova
