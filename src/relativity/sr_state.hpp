#pragma once
// Particle-level state of the special-relativistic scheme: the initial
// conserved variables, primitive recovery over a particle list, and the
// conserved totals the run logs. Storage: m holds the baryon number nu, rho
// the rest-frame density n, N the summed computing-frame density.
#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/exact_sum.hpp"
#include "core/particles.hpp"
#include "eos/eos.hpp"
#include "parallel/exact_reduction.hpp"
#include "relativity/primitive_recovery.hpp"

namespace kilonova {

// Fills the primitive fields of slot a from a recovered state; velocity and u
// go to the given arrays (the synchronised or the predicted ones).
template <int D>
void store_primitive(Particles<D>& p, std::size_t a, const Primitive<D>& s,
                     std::vector<Vec<D>>& velocity, std::vector<double>& u) {
  velocity[a] = s.velocity;
  u[a] = s.internal_energy;
  p.rho[a] = s.density;
  p.P[a] = s.pressure;
  p.cs[a] = s.sound_speed;
  p.lorentz[a] = s.lorentz_factor;
  p.enthalpy[a] = s.enthalpy;
}

// Primitive variables of the listed particles from (N, S, epsilon), each
// started from the particle's pressure. A failure (unphysical conserved
// state) ends the run with the particle's id and its values.
template <int D>
void recover_primitives(Particles<D>& p, const std::vector<Vec<D>>& S,
                        const std::vector<double>& epsilon, const EquationOfState& eos,
                        const std::vector<std::uint32_t>& list, std::vector<Vec<D>>& velocity,
                        std::vector<double>& u, double time) {
  std::atomic<bool> failed{false};
  std::string message;
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (failed.load(std::memory_order_relaxed)) continue;
    const std::uint32_t a = list[k];
    try {
      store_primitive(p, a, recover_primitive<D>({p.N[a], S[a], epsilon[a]}, eos, p.P[a]), velocity,
                      u);
    } catch (const std::runtime_error& e) {
#pragma omp critical(sr_recovery_failure)
      if (!failed.exchange(true)) message = fmt::format("particle {}: {}", p.id[a], e.what());
    }
  }
  if (failed) throw std::runtime_error(fmt::format("at t = {}: {}", time, message));
}

// Initial state of every real particle from the set-up's x, v, rho (the
// computing-frame density N it prescribes), u and h: the pressure is the
// prescribed P = P_eos(rho, u); an evolved particle's N is its summed density
// (already in rho), a frozen one's the prescribed one; then n = N / gamma,
// u = u_eos(n, P) (so P is uniform where the set-up's is, whatever the
// summation gives at a jump), and S, epsilon from (n, u, v).
template <int D>
void initialise_relativistic_state(Particles<D>& p, const std::vector<double>& prescribed_rho,
                                   const std::vector<double>& prescribed_u,
                                   const EquationOfState& eos) {
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (p.is_ghost(a)) continue;
    const double v2 = norm2(p.v[a]);
    if (!(v2 < 1.0))
      throw std::runtime_error(fmt::format("particle {}: |v| = {} >= 1 in the initial conditions",
                                           p.id[a], std::sqrt(v2)));
    const double gamma = 1.0 / std::sqrt((1.0 - v2));
    const double P = eos.evaluate(prescribed_rho[a], prescribed_u[a]).pressure;
    p.N[a] = p.frozen[a] ? prescribed_rho[a] : p.rho[a];
    const double n = p.N[a] / gamma;
    const double u = eos.internal_energy(n, P);
    const Conserved<D> c = conserved_from_primitive<D>(n, u, p.v[a], eos);
    p.S[a] = c.S;
    p.epsilon[a] = c.epsilon;
    p.a[a] = Vec<D>{};  // dS/dt
    p.depsilon[a] = 0.0;
    // The primitive state as recovery will see it (N here is the summed one).
    store_primitive(p, a, recover_primitive<D>({p.N[a], c.S, c.epsilon}, eos, P), p.v, p.u);
  }
}

// Totals over the real particles: baryon number, momentum sum nu S, and
// energies per baryon without the rest mass: total sum nu (epsilon - 1)
// (conserved), internal sum nu u, "kinetic" the difference.
template <int D, class Totals>
Totals relativistic_totals(const Particles<D>& p,
                           const Communicator& comm = Communicator::single()) {
  const auto partial =
      exact_partial_sums<7>(p.size(), [&](std::size_t a, std::array<double, 7>& t) {
        if (p.is_ghost(a)) return false;
        const double nu = p.m[a];
        t = {nu, 0.0, 0.0, 0.0, nu * norm(p.S[a]), nu * p.u[a], nu * (p.epsilon[a] - 1.0)};
        for (int i = 0; i < D; ++i) t[1 + i] = nu * p.S[a][i];
        return true;
      });
  std::array<double, 7> sums;
  for (std::size_t k = 0; k < 7; ++k) sums[k] = allreduce_exact(partial[k], comm).value();
  Totals c;
  c.mass = sums[0];
  for (int i = 0; i < 3; ++i) c.momentum[i] = sums[1 + i];
  c.momentum_scale = sums[4];
  c.internal = sums[5];
  c.kinetic = sums[6] - c.internal;
  return c;
}

}  // namespace kilonova
