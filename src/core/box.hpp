#pragma once
// The simulation box [0, L_i) on each axis, with the periodicity of each axis.
#include <array>
#include <cmath>

#include "core/vec.hpp"

namespace kilonova {

template <int D>
struct Box {
  Vec<D> length;
  std::array<bool, D> periodic{};

  // The minimum image in branch-free arithmetic: inner loops take periods()
  // once and call its separation per pair (no division there).
  struct Periods {
    Vec<D> length, inverse;  // zero on open axes
    Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const {
      Vec<D> d;
      for (int i = 0; i < D; ++i) {
        d[i] = a[i] - b[i];
        d[i] -= length[i] * std::nearbyint(d[i] * inverse[i]);
      }
      return d;
    }
  };
  Periods periods() const {
    Periods out;
    for (int i = 0; i < D; ++i)
      if (periodic[i]) out.length[i] = length[i], out.inverse[i] = 1.0 / length[i];
    return out;
  }

  // Separation a - b folded to the nearest periodic image.
  Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const { return periods().separation(a, b); }

  // Maps a position back into [0, L) on periodic axes.
  Vec<D> wrap(Vec<D> x) const {
    for (int i = 0; i < D; ++i) {
      if (!periodic[i]) continue;
      x[i] -= length[i] * std::floor(x[i] / length[i]);
      // Rounding guards: -tiny + L can round to L, and x/L can underflow to -0.
      if (x[i] < 0.0) x[i] += length[i];
      if (x[i] >= length[i]) x[i] = 0.0;
    }
    return x;
  }
};

}  // namespace kilonova
