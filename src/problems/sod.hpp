#pragma once
// Sod shock tube (seed eq. 13) in 1D, 2D and 3D: two uniform states of
// equal-mass particles meeting at x = interface; in 2D/3D a thin periodic box.
#include "problems/problem.hpp"

namespace kilonova {

// The keys of a two-state tube (Problem:left_/right_density, _velocity,
// _pressure, interface, x_max, resolution, transverse_width); the SR shock
// tube shares them with its own defaults.
struct TubeDefaults {
  double density[2], pressure[2];
  double resolution;
  const char* density_meaning;  // for the key's description
};
void declare_tube_parameters(ParameterSchema& schema, const TubeDefaults& defaults);

void declare_sod_parameters(ParameterSchema& schema);

template <int D>
InitialConditions<D> make_sod(const Parameters& params, const EquationOfState& eos, double eta);

// The particles make_sod builds (also the SR shock tube's), without building them.
template <int D>
double sod_particle_count(const Parameters& params);

}  // namespace kilonova
