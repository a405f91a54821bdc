#pragma once
// A glass: particles placed at random and relaxed until their summation
// densities agree. The particles repel through the SPH pressure force of an
// isothermal gas (P = rho, c_s = 1) with full damping: each step moves them by
// a dt^2 / 2 and discards the velocity, so the system slides down to a
// disordered configuration of nearly uniform density with no preferred axes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "hydro/density.hpp"
#include "hydro/forces.hpp"
#include "problems/lattice.hpp"
#include "problems/problem.hpp"

namespace kilonova {

struct GlassStatistics {
  int steps = 0;
  double rms_density_error = 0.0;  // of rho / <rho> - 1 after the last step
};

// Uniform random positions in [0, L) from a fixed seed; the conversion of the
// generator's bits is written out so every platform draws the same points.
template <int D>
std::vector<Vec<D>> random_points(const Vec<D>& box, std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec<D>> points(count);
  for (auto& x : points)
    for (int i = 0; i < D; ++i) x[i] = static_cast<double>(rng() >> 11) * 0x1.0p-53 * box[i];
  return points;
}

// A gas of unit density filling a periodic box, with its tree and solved
// densities: what the glass relaxation evolves and the lattice report measures.
template <int D>
struct PeriodicGas {
  Particles<D> p;
  Box<D> box;
  Octree<D> tree;
  std::vector<std::uint64_t> keys;
  SphConfig config;

  PeriodicGas(const std::vector<Vec<D>>& points, const Vec<D>& length, double eta,
              double h_tolerance) {
    double volume = 1.0;
    for (int i = 0; i < D; ++i) volume *= length[i];
    append_uniform_state<D>(p, points, volume / static_cast<double>(points.size()), 1.0, Vec<D>{},
                            1.0, eta);
    box.length = length;
    box.periodic.fill(true);
    config.eta = eta;
    config.h_tolerance = h_tolerance;
  }

  // Morton order, tree and the h solve at the current positions.
  template <class Kernel>
  void solve_density() {
    p.permute(Octree<D>::morton_order(p.x, keys));
    tree.build(p.x, keys, box);
    compute_density<Kernel, D>(p, tree, config);
    tree.update_h_max(p.h);
  }
};

// Statistics of rho / reference - 1 over the particles.
struct DensityError {
  std::size_t count = 0;
  double mean = 0.0, rms = 0.0, max_abs = 0.0;
};

inline DensityError density_error(const std::vector<double>& rho, double reference) {
  DensityError e;
  e.count = rho.size();
  for (double value : rho) {
    const double d = value / reference - 1.0;
    e.mean += d, e.rms += d * d, e.max_abs = std::max(e.max_abs, std::abs(d));
  }
  e.mean /= static_cast<double>(e.count);
  e.rms = std::sqrt(e.rms / static_cast<double>(e.count));
  return e;
}

template <class Kernel, int D>
GlassStatistics relax_to_glass(std::vector<Vec<D>>& points, const Vec<D>& box, double eta,
                               int steps) {
  PeriodicGas<D> gas(points, box, eta, 1e-8);
  Particles<D>& p = gas.p;
  GlassStatistics stats;
  gas.template solve_density<Kernel>();
  for (int step = 0; step < steps; ++step) {
    for (std::size_t a = 0; a < p.size(); ++a) p.P[a] = p.rho[a], p.cs[a] = 1.0;
    compute_forces<Kernel, D>(p, p.v, p.u, gas.tree, gas.config);
#pragma omp parallel for
    for (std::size_t a = 0; a < p.size(); ++a) {
      // Half a smoothing length in time at c_s = 1, the move capped at h/5 so
      // that random starts, where forces are large, stay stable.
      const double dt = 0.5 * p.h[a];
      Vec<D> move = p.a[a] * (0.5 * dt * dt);
      const double length = norm(move), cap = 0.2 * p.h[a];
      if (length > cap) move *= cap / length;
      p.x[a] = gas.box.wrap(p.x[a] + move);
    }
    gas.template solve_density<Kernel>();
    stats.steps = step + 1;
  }
  double mean = 0.0;
  for (double rho : p.rho) mean += rho;
  stats.rms_density_error = density_error(p.rho, mean / static_cast<double>(p.size())).rms;
  points = p.x;
  return stats;
}

// Points of the given arrangement filling the periodic box: a lattice, or a
// glass relaxed for `glass_steps` with the run's kernel.
template <int D>
std::vector<Vec<D>> arrange_particles(LatticeKind kind, const Vec<D>& box, double points_per_volume,
                                      const std::string& kernel, double eta, int glass_steps) {
  if (kind != LatticeKind::Glass) return fill_box<D>(kind, box, points_per_volume);
  auto points = random_points<D>(
      box, static_cast<std::size_t>(lattice_point_count<D>(kind, box, points_per_volume)),
      20261213);
  with_kernel(kernel,
              [&](auto k) { relax_to_glass<decltype(k), D>(points, box, eta, glass_steps); });
  return points;
}

}  // namespace kilonova
