#pragma once
// Special-relativistic shock tube (Marti & Mueller problem 1, Rosswog 2010's
// 2D version; c = 1): the Sod tube's layout with states [P, v_x, N] =
// [40/3, 0, 10] | [1e-6, 0, 1] by default, for SPH:scheme =
// special_relativistic. Problem:left_/right_density is the computing-frame
// density N = gamma n of the state.
#include "problems/problem.hpp"

namespace kilonova {

void declare_srshock_parameters(ParameterSchema& schema);

template <int D>
InitialConditions<D> make_srshock(const Parameters& params, const EquationOfState& eos, double eta);

}  // namespace kilonova
