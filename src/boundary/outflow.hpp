#pragma once
// Open faces: a particle that crosses one has left the domain. It is removed
// at the end of its step, and what it carried (mass, momentum, energy:
// kinetic + internal + potential) is added to that face's outflow totals,
// which conserved.csv reports, so that the gas plus the outflow is
// conserved and no snapshot holds a particle outside the box.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "boundary/boundary.hpp"
#include "core/box.hpp"

namespace kilonova {

// Totals of one face: mass, momentum (x, y, z), energy.
struct FaceOutflow {
  double mass = 0.0;
  std::array<double, 3> momentum{};
  double energy = 0.0;

  static constexpr std::size_t values = 5;

  // As conserved.csv and the checkpoint hold them: mass, momentum x, y, z, energy.
  std::array<double, values> as_array() const {
    return {mass, momentum[0], momentum[1], momentum[2], energy};
  }
  static FaceOutflow from(const double* v) { return {v[0], {v[1], v[2], v[3]}, v[4]}; }
};

// Per face, index 2 axis + side.
using OutflowTotals = std::array<FaceOutflow, 6>;

inline int face_index(int axis, int side) {
  return 2 * axis + side;
}

// The open faces of a D-dimensional box, by index.
template <int D>
std::vector<int> open_faces(const BoundaryConfig& config) {
  std::vector<int> faces;
  for (int i = 0; i < D; ++i)
    for (int side : {lower, upper})
      if (config.face[i][side] == BoundaryKind::Open) faces.push_back(face_index(i, side));
  return faces;
}

// The open face a particle at x has left the box through, or -1 (the first
// axis on which it is out, if more than one).
template <int D>
int crossed_open_face(const Vec<D>& x, const Box<D>& box, const BoundaryConfig& config) {
  for (int i = 0; i < D; ++i) {
    if (x[i] < 0.0 && config.face[i][lower] == BoundaryKind::Open) return face_index(i, lower);
    if (x[i] >= box.length[i] && config.face[i][upper] == BoundaryKind::Open)
      return face_index(i, upper);
  }
  return -1;
}

// "x_lower", "y_upper", ...
inline std::string face_name(int face) {
  return std::string(1, "xyz"[face / 2]) + (face % 2 == lower ? "_lower" : "_upper");
}

}  // namespace kilonova
