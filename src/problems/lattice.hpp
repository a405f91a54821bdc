#pragma once
// Particle lattices for initial conditions.
#include <array>
#include <cmath>
#include <vector>

#include "core/vec.hpp"

namespace kilonova {

// Cell-centred cubic lattice of count[i] points per axis with spacing[i],
// starting at lo: point (i, j, k) sits at lo + (i + 1/2, j + 1/2, k + 1/2) * spacing.
template <int D>
std::vector<Vec<D>> cubic_lattice(const Vec<D>& lo, const Vec<D>& spacing,
                                  const std::array<long, D>& count) {
  long total = 1;
  for (int i = 0; i < D; ++i) total *= count[i];
  std::vector<Vec<D>> points;
  points.reserve(static_cast<std::size_t>(total));
  for (long n = 0; n < total; ++n) {
    long rest = n;
    Vec<D> x;
    for (int i = 0; i < D; ++i) {
      const long index = rest % count[i];
      rest /= count[i];
      x[i] = lo[i] + (static_cast<double>(index) + 0.5) * spacing[i];
    }
    points.push_back(x);
  }
  return points;
}

}  // namespace kilonova
