#pragma once
// The special-relativistic force loop: dS/dt, d(epsilon)/dt, signal
// velocities and div v of the listed particles, from N (summed by
// hydro/density.hpp with m = nu), P, c_s, w and the given velocities. The
// neighbour walk is the Newtonian one's (hydro/forces.hpp); the pair bodies
// are in relativity/sr_physics.hpp.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/particles.hpp"
#include "hydro/forces.hpp"
#include "hydro/sph_config.hpp"
#include "kernels/kernels.hpp"
#include "relativity/sr_physics.hpp"
#include "tree/octree.hpp"

namespace kilonova {

// Visits the SPH partners b of particle a (the Newtonian criterion: within
// the support of h_ab, or of max(h_a, h_b) with grad-h) with the unit
// separation e = (x_a - x_b)/r and the kernel gradients at h_a, h_b, h_ab.
template <class Kernel, int D, class Visit>
void for_each_sr_partner(const Particles<D>& p, const Octree<D>& tree, const SphConfig& config,
                         std::uint32_t a, Visit&& visit) {
  const double h_a = p.h[a];
  tree.for_each_neighbour(
      p.x, p.x[a], Kernel::support * h_a, true, Kernel::support,
      [&](std::uint32_t b, const Vec<D>& r_ab, double r2) {
        const double h_b = p.h[b], h_bar = 0.5 * (h_a + h_b);
        if (b == a || !force_partners<Kernel>(h_a, h_b, r2, config.grad_h)) return;
        const double r = std::sqrt(r2);
        const Vec<D> e = r_ab * (1.0 / r);
        const Vec<D> grad_bar = e * kernel_dr<Kernel, D>(r, h_bar);
        const Vec<D> grad_a = config.grad_h ? e * kernel_dr<Kernel, D>(r, h_a) : grad_bar;
        const Vec<D> grad_b = config.grad_h ? e * kernel_dr<Kernel, D>(r, h_b) : grad_bar;
        visit(b, e, grad_a, grad_b, grad_bar);
      });
}

// dS/dt (pressure and dissipation), the dissipative part of d(epsilon)/dt,
// P/(Omega N^2), the signal velocity and div v of the listed particles. The
// pressure part of d(epsilon)/dt, which is linear in the velocities, is left
// to sr_pressure_work: the kicks evaluate it with time-centred velocities.
template <class Kernel, int D>
ForceStats compute_sr_forces(Particles<D>& p, const std::vector<Vec<D>>& velocity,
                             const Octree<D>& tree, const SphConfig& config,
                             const std::vector<std::uint32_t>& active) {
  const std::size_t n = active.size();
  // Every particle's pressure term first: the pair terms read the partner's.
  for (std::size_t a = 0; a < p.size(); ++a)
    p.pressure_term[a] = p.P[a] / ((config.grad_h ? p.omega[a] : 1.0) * p.N[a] * p.N[a]);
  long interactions = 0;
  int max_neighbours = 0, min_neighbours = 1 << 30;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : interactions) \
    reduction(max : max_neighbours) reduction(min : min_neighbours)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t a = active[k];
    const double N_a = p.N[a];
    const DissipationState<D> state_a{velocity[a], p.enthalpy[a], p.P[a] / N_a};
    CanonicalRates<D> rates;
    double vsig = particle_signal_speed(norm(velocity[a]), norm2(velocity[a]), p.cs[a]);
    double divv_sum = 0.0;
    int neighbour_count = 0;
    for_each_sr_partner<Kernel, D>(
        p, tree, config, a,
        [&](std::uint32_t b, const Vec<D>& e, const Vec<D>& grad_a, const Vec<D>& grad_b,
            const Vec<D>& grad_bar) {
          const CanonicalRates<D> pressure =
              sr_pressure_rates<D>(p.m[b], p.pressure_term[a], p.pressure_term[b], velocity[a],
                                   velocity[b], grad_a, grad_b);
          const double pair_vsig =
              sr_signal_velocity<D>(velocity[a], p.cs[a], velocity[b], p.cs[b], e);
          const DissipationState<D> state_b{velocity[b], p.enthalpy[b], p.P[b] / p.N[b]};
          const CanonicalRates<D> dissipation =
              sr_dissipation_rates<D>(p.m[b], config.sr_dissipation, pair_vsig,
                                      0.5 * (N_a + p.N[b]), e, state_a, state_b, grad_bar);
          rates.dS += pressure.dS + dissipation.dS;
          rates.depsilon += dissipation.depsilon;
          divv_sum += p.m[b] * dot(velocity[a] - velocity[b], grad_a);
          vsig = std::max(vsig, pair_vsig);
          ++neighbour_count;
        });
    p.a[a] = rates.dS;  // the scheme's "acceleration": global_time_step reads it
    p.depsilon[a] = rates.depsilon;
    p.vsig[a] = vsig;
    p.divv[a] = -divv_sum / N_a;  // dN/dt = -N div v drifts N and h between solves
    interactions += neighbour_count;
    max_neighbours = std::max(max_neighbours, neighbour_count);
    min_neighbours = std::min(min_neighbours, neighbour_count);
  }
  return {interactions, max_neighbours, min_neighbours == (1 << 30) ? 0 : min_neighbours};
}

// The pressure part of d(epsilon_a)/dt for the listed particles, with the
// pressure terms of the last force evaluation and the given velocities:
// -sum_b nu_b [P_a/(Omega_a N_a^2) v_b.g_a + P_b/(Omega_b N_b^2) v_a.g_b].
template <class Kernel, int D>
void sr_pressure_work(const Particles<D>& p, const std::vector<Vec<D>>& velocity,
                      const Octree<D>& tree, const SphConfig& config,
                      const std::vector<std::uint32_t>& active, std::vector<double>& rate) {
  rate.resize(p.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t k = 0; k < active.size(); ++k) {
    const std::uint32_t a = active[k];
    double sum = 0.0;
    for_each_sr_partner<Kernel, D>(p, tree, config, a,
                                   [&](std::uint32_t b, const Vec<D>&, const Vec<D>& grad_a,
                                       const Vec<D>& grad_b, const Vec<D>&) {
                                     sum += sr_pressure_rates<D>(p.m[b], p.pressure_term[a],
                                                                 p.pressure_term[b], velocity[a],
                                                                 velocity[b], grad_a, grad_b)
                                                .depsilon;
                                   });
    rate[a] = sum;
  }
}

}  // namespace kilonova
