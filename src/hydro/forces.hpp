#pragma once
// Newtonian SPH momentum and energy equations with Monaghan artificial
// viscosity (seed eqs. 7-9), pair kernel gradients at h_ab = (h_a + h_b)/2;
// optionally with the grad-h correction terms.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"
#include "hydro/sph_config.hpp"
#include "kernels/kernels.hpp"
#include "tree/neighbour_lists.hpp"
#include "tree/octree.hpp"

namespace kilonova {

// Pi_ab of seed eq. 9; vr = v_ab . r_ab, zero for receding pairs.
inline double monaghan_viscosity(double vr, double r2, double h_bar, double c_bar, double rho_bar,
                                 double alpha, double beta, double epsilon) {
  if (vr >= 0.0) return 0.0;
  const double mu = h_bar * vr / (r2 + epsilon * h_bar * h_bar);
  return (-alpha * c_bar * mu + beta * mu * mu) / rho_bar;
}

// Pair signal velocity (Monaghan 1997): approaching pairs add 3|w_ab|.
inline double signal_velocity(double c_a, double c_b, double vr_over_r) {
  return c_a + c_b - 3.0 * std::min(0.0, vr_over_r);
}

// Artificial conductivity (Price 2008, JCP 227, 10040): du_a/dt gains
// m_b alpha_u v_sig^u (u_a - u_b) / rho_ab * (r_ab . grad W) / r with
// v_sig^u = sqrt(|P_a - P_b| / rho_ab); it smooths the thermal energy across
// contacts and blast cores, and conserves energy pair by pair.
inline double conductivity_factor(double m_b, double alpha_u, double u_a, double u_b, double P_a,
                                  double P_b, double rho_bar) {
  return m_b * alpha_u * std::sqrt(std::abs(P_a - P_b) / rho_bar) * (u_a - u_b) / rho_bar;
}

// The pair's pressure and viscosity terms (seed eqs. 7-8), in the form that
// also holds the grad-h correction (Price 2012, JCP 231, 759, eqs. 84-85):
//   dv_a/dt -= m_b [P_a/(Omega_a rho_a^2) g_a + P_b/(Omega_b rho_b^2) g_b + Pi g],
//   du_a/dt += m_b [P_a/(Omega_a rho_a^2) v_ab.g_a + Pi/2 v_ab.g],
// with g_x = grad W(r_ab, h_x) and g = grad W(r_ab, (h_a + h_b)/2). Without
// grad-h, Omega = 1 and g_a = g_b = g: exactly the seed's equations.
template <int D>
struct PairForce {
  Vec<D> acceleration;
  double energy_rate;
};

template <int D>
inline PairForce<D> pair_force(double m_b, double pressure_term_a, double pressure_term_b,
                               double viscosity, const Vec<D>& v_ab, const Vec<D>& grad_a,
                               const Vec<D>& grad_b, const Vec<D>& grad_bar) {
  return {-m_b * (grad_a * pressure_term_a + grad_b * pressure_term_b + grad_bar * viscosity),
          m_b * (pressure_term_a * dot(v_ab, grad_a) + 0.5 * viscosity * dot(v_ab, grad_bar))};
}

struct ForceStats {
  long interactions = 0;
  int max_neighbours = 0;
  int min_neighbours = 0;
};

// Accelerations, du/dt and signal velocities of the particles listed in
// `active`, from positions, densities, pressures and sound speeds, and the
// given velocities and energies (the predicted ones in the leapfrog).
// With `neighbours`, entry k receives the slots paired with active[k]. With
// `lists` (recorded by the density walk of the same active list), partners
// are taken from them instead of a tree walk where they are complete.
template <class Kernel, int D>
ForceStats compute_forces(Particles<D>& p, const std::vector<Vec<D>>& velocity,
                          const std::vector<double>& u, const Octree<D>& tree,
                          const SphConfig& config, const std::vector<std::uint32_t>& active,
                          std::vector<std::vector<std::uint32_t>>* neighbours = nullptr,
                          const NeighbourLists* lists = nullptr) {
  const std::size_t n = active.size();
  if (neighbours && neighbours->size() < n) neighbours->resize(n);
  long interactions = 0;
  int max_neighbours = 0, min_neighbours = 1 << 30;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : interactions) \
    reduction(max : max_neighbours) reduction(min : min_neighbours)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t a = active[k];
    const double h_a = p.h[a], rho_a = p.rho[a], c_a = p.cs[a];
    const double omega_a = config.grad_h ? p.omega[a] : 1.0;
    const double pressure_term_a = p.P[a] / (omega_a * rho_a * rho_a);
    const Vec<D> v_a = velocity[a];
    const double support2 = Kernel::support * Kernel::support;
    Vec<D> acc{};
    double du = 0.0, vsig = c_a, divv_sum = 0.0;
    int neighbour_count = 0;
    std::vector<std::uint32_t>* list = neighbours ? &(*neighbours)[k] : nullptr;
    if (list) list->clear();
    const auto pair = [&](std::uint32_t b, const Vec<D>& r_ab, double r2) {
      if (b == a) return;
      const double h_b = p.h[b], h_bar = 0.5 * (h_a + h_b);
      const double reach = config.grad_h ? std::max(h_a, h_b) : h_bar;
      if (r2 >= support2 * reach * reach) return;
      const double r = std::sqrt(r2);
      const Vec<D> r_hat = r_ab * (1.0 / r);
      const Vec<D> grad_bar = r_hat * kernel_dr<Kernel, D>(r, h_bar);
      const Vec<D> grad_a = config.grad_h ? r_hat * kernel_dr<Kernel, D>(r, h_a) : grad_bar;
      const Vec<D> grad_b = config.grad_h ? r_hat * kernel_dr<Kernel, D>(r, h_b) : grad_bar;
      const Vec<D> v_ab = v_a - velocity[b];
      const double vr = dot(v_ab, r_ab);
      const double rho_b = p.rho[b];
      const double rho_bar = 0.5 * (rho_a + rho_b);
      const double viscosity = monaghan_viscosity(vr, r2, h_bar, 0.5 * (c_a + p.cs[b]), rho_bar,
                                                  config.alpha, config.beta, config.epsilon);
      const PairForce<D> f = pair_force<D>(
          p.m[b], pressure_term_a, p.P[b] / ((config.grad_h ? p.omega[b] : 1.0) * rho_b * rho_b),
          viscosity, v_ab, grad_a, grad_b, grad_bar);
      acc += f.acceleration;
      du += f.energy_rate;
      divv_sum += p.m[b] * dot(v_ab, grad_a);
      if (config.conductivity > 0.0)
        du +=
            conductivity_factor(p.m[b], config.conductivity, u[a], u[b], p.P[a], p.P[b], rho_bar) *
            dot(r_hat, grad_bar);
      vsig = std::max(vsig, signal_velocity(c_a, p.cs[b], vr / r));
      ++neighbour_count;
      if (list) list->push_back(b);
    };
    if (lists && lists->complete(k)) {
      // The list is in the tree walk's order: the sums are the same.
      for (const std::uint32_t b : lists->of(k)) {
        const Vec<D> r_ab = tree.box().separation(p.x[a], p.x[b]);
        pair(b, r_ab, norm2(r_ab));
      }
    } else {
      tree.for_each_neighbour(p.x, p.x[a], Kernel::support * h_a, true, Kernel::support, pair);
    }
    p.a[a] = acc;
    p.du[a] = du;
    p.vsig[a] = vsig;
    p.divv[a] = -divv_sum / rho_a;
    interactions += neighbour_count;
    max_neighbours = std::max(max_neighbours, neighbour_count);
    min_neighbours = std::min(min_neighbours, neighbour_count);
  }
  return {interactions, max_neighbours, min_neighbours == (1 << 30) ? 0 : min_neighbours};
}

// Every evolved particle; frozen ones get zero acceleration and du/dt.
template <class Kernel, int D>
ForceStats compute_forces(Particles<D>& p, const std::vector<Vec<D>>& velocity,
                          const std::vector<double>& u, const Octree<D>& tree,
                          const SphConfig& config) {
  for (std::size_t a = 0; a < p.size(); ++a)
    if (p.frozen[a]) p.a[a] = Vec<D>{}, p.du[a] = 0.0, p.vsig[a] = p.cs[a];
  return compute_forces<Kernel, D>(p, velocity, u, tree, config, evolved_particles(p));
}

// Courant and force conditions of one particle.
inline double particle_time_step(double h, double vsig, double acceleration, double cfl,
                                 double force_factor) {
  double dt = vsig > 0.0 ? cfl * h / vsig : HUGE_VAL;
  if (acceleration > 0.0) dt = std::min(dt, force_factor * std::sqrt(h / acceleration));
  return dt;
}

template <int D>
double global_time_step(const Particles<D>& p, double cfl, double force_factor) {
  double dt = HUGE_VAL;
#pragma omp parallel for reduction(min : dt)
  for (std::size_t a = 0; a < p.size(); ++a)
    if (!p.frozen[a])
      dt = std::min(dt, particle_time_step(p.h[a], p.vsig[a], norm(p.a[a]), cfl, force_factor));
  return dt;
}

}  // namespace kilonova
