#pragma once
// Morton (Z-order) keys: interleaved bits of the particle's cell on each axis.
// Sorting particles by key keeps neighbours close in memory, and key prefixes
// are the octree's nodes.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/vec.hpp"

namespace kilonova {

template <int D>
inline constexpr int morton_bits_per_axis = D == 1 ? 32 : (D == 2 ? 31 : 21);

inline std::uint64_t spread_bits_3d(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

inline std::uint64_t spread_bits_2d(std::uint64_t x) {
  x &= 0x7fffffff;
  x = (x | x << 16) & 0x0000ffff0000ffffULL;
  x = (x | x << 8) & 0x00ff00ff00ff00ffULL;
  x = (x | x << 4) & 0x0f0f0f0f0f0f0f0fULL;
  x = (x | x << 2) & 0x3333333333333333ULL;
  x = (x | x << 1) & 0x5555555555555555ULL;
  return x;
}

template <int D>
std::uint64_t morton_key(const std::array<std::uint64_t, D>& cell) {
  if constexpr (D == 1) return cell[0];
  if constexpr (D == 2) return spread_bits_2d(cell[0]) << 1 | spread_bits_2d(cell[1]);
  if constexpr (D == 3)
    return spread_bits_3d(cell[0]) << 2 | spread_bits_3d(cell[1]) << 1 | spread_bits_3d(cell[2]);
}

// Key of a position inside the axis-aligned cube [lo, lo + size)^D.
template <int D>
std::uint64_t morton_key(const Vec<D>& x, const Vec<D>& lo, double size) {
  constexpr std::uint64_t cells = std::uint64_t{1} << morton_bits_per_axis<D>;
  std::array<std::uint64_t, D> cell{};
  for (int i = 0; i < D; ++i) {
    const double f = (x[i] - lo[i]) / size * static_cast<double>(cells);
    cell[i] = static_cast<std::uint64_t>(std::clamp(f, 0.0, static_cast<double>(cells - 1)));
  }
  return morton_key<D>(cell);
}

}  // namespace kilonova
