#pragma once
// The special-relativistic scheme (SPH:scheme = special_relativistic;
// Rosswog 2010, docs/relativity.md): m is the baryon number, rho the
// rest-frame density n, and S, epsilon are evolved; the density walk sums N,
// recovery gives v, n, u, P, c_s. Global time steps only: its kicks act on
// (S, epsilon), which the block stepper does not know.
#include <chrono>
#include <string_view>
#include <vector>

#include "driver/force_pipeline.hpp"
#include "driver/scheme.hpp"
#include "relativity/sr_forces.hpp"
#include "relativity/sr_state.hpp"

namespace kilonova {

template <int D, class Kernel>
class RelativisticScheme final : public Scheme<D, Kernel> {
 public:
  explicit RelativisticScheme(SimulationState<D>& state) : s_(state) {}

  std::string_view name() const override { return "special_relativistic"; }
  unsigned field_group() const override { return field_group::relativistic; }
  bool supports_block_steps() const override { return false; }

  void check_parameters(const SimulationState<D>& s) const override {
    for (int i = 0; i < D; ++i)
      if (s.boundary.any(i, BoundaryKind::Reflecting))
        s.params.fail("Boundary", std::string(1, "xyz"[i]),
                      "reflecting walls are not available with SPH:scheme = "
                      "special_relativistic; allowed: periodic, frozen, open");
  }

  // The conserved variables from the set-up's primitive state, N summed.
  void start(ForcePipeline<D, Kernel>& pipeline) override {
    std::vector<double> prescribed_rho, prescribed_u;
    pipeline.with_ghost_retries([&](double margin, bool) {
      pipeline.rebuild_tree(margin);
      prescribed_rho = s_.p.rho, prescribed_u = s_.p.u;
      return pipeline.solve_density_only(evolved_particles(s_.p));
    });
    initialise_relativistic_state(s_.p, prescribed_rho, prescribed_u, *s_.eos);
  }

  // The opening kick's pressure work walks the tree of the last evaluation
  // (with its halo): rebuilt from the restored positions, which are those of
  // that evaluation's sort, so the slots keep their order.
  void restarted(ForcePipeline<D, Kernel>& pipeline) override {
    pipeline.rebuild_tree(ghost_margin_of_restart);
    s_.tree.update_h_max(s_.p.h);
  }

  // S and epsilon half_dt ahead: epsilon gains v_bar.dS (v_bar the
  // time-centred velocity, as in the kicks) and the last kick's rate beyond
  // it; v and u are recovered from them in the evaluation.
  void predict(double half_dt, std::vector<Vec<D>>& v, std::vector<double>& u) override {
    const Particles<D>& p = s_.p;
    const std::size_t n = p.size();
    v = p.v, u = p.u;
    S_predicted_.resize(n), epsilon_predicted_.resize(n);
#pragma omp parallel for
    for (std::size_t a = 0; a < n; ++a) {
      const double half = p.frozen[a] ? 0.0 : half_dt;
      const Vec<D> dS = p.a[a] * half;
      S_predicted_[a] = p.S[a] + dS;
      const Vec<D> v_bar = (p.v[a] + S_predicted_[a] * (1.0 / momentum_per_velocity(a))) * 0.5;
      epsilon_predicted_[a] = p.epsilon[a] + dot(v_bar, dS) + half * p.thermal_rate[a];
    }
  }

  Evaluation evaluate(ForcePipeline<D, Kernel>& pipeline, std::vector<Vec<D>>& velocity,
                      std::vector<double>& u, const std::vector<std::uint32_t>& active) override {
    Particles<D>& p = s_.p;
    auto start = std::chrono::steady_clock::now();
    if (!pipeline.solve_density(active, nullptr)) return Evaluation::halo_outgrown;
    // Halo copies are recovered here as their owners recover them (the
    // same N, S, epsilon and first guess of P): the forces read their v and P.
    const std::vector<std::uint32_t> recovered = s_.domain.with_evolved_halo_copies(p, active);
    for (std::uint32_t a : recovered) p.N[a] = p.rho[a];
    recover_primitives(p, S_predicted_, epsilon_predicted_, *s_.eos, recovered, velocity, u, s_.t);
    s_.tree.update_h_max(p.h);
    s_.timers.density += seconds_since(start);
    start = std::chrono::steady_clock::now();
    s_.last_forces = compute_sr_forces<Kernel, D>(p, velocity, s_.tree, s_.sph, active);
    s_.timers.forces += seconds_since(start);
    return Evaluation::done;
  }

  // Kicks S by dS/dt, and epsilon by the dissipative rate plus the pressure
  // work evaluated with v_bar = (v + S_new/(gamma w))/2, the velocity centred
  // on the kick: the kinetic energy epsilon gains then matches v.dS to second
  // order, where the rate at the kick's start would give a cold particle
  // pushed from rest momentum without energy (u < 0, no primitive state).
  // Then v, n, u, P, c_s are recovered from the kicked state.
  void kick(const std::vector<std::uint32_t>& list, double half_dt, double time) override {
    Particles<D>& p = s_.p;
    v_centred_ = p.v;
#pragma omp parallel for
    for (std::size_t k = 0; k < list.size(); ++k) p.S[list[k]] += p.a[list[k]] * half_dt;
    // The pressure work reads the partners' centred velocities: halo copies
    // take their owners' kicked S (and the v, gamma w it is centred with).
    if (s_.distributed()) s_.domain.template refresh_halo_copies<field_group::halo_relativistic>(p);
    const std::vector<std::uint32_t> centred = s_.domain.with_evolved_halo_copies(p, list);
#pragma omp parallel for
    for (std::size_t k = 0; k < centred.size(); ++k) {
      const std::uint32_t a = centred[k];
      v_centred_[a] = (p.v[a] + p.S[a] * (1.0 / momentum_per_velocity(a))) * 0.5;
    }
    sr_pressure_work<Kernel, D>(p, v_centred_, s_.tree, s_.sph, list, pressure_work_);
#pragma omp parallel for
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::uint32_t a = list[k];
      const double rate = pressure_work_[a] + p.depsilon[a];
      p.epsilon[a] += half_dt * rate;
      p.thermal_rate[a] = rate - dot(v_centred_[a], p.a[a]);
    }
    recover_primitives(p, p.S, p.epsilon, *s_.eos, list, p.v, p.u, time);
  }

  // Per baryon, as the totals: nu, nu S, nu (epsilon - 1).
  typename Scheme<D, Kernel>::Content content(std::size_t a, const Vec<D>&, double) const override {
    const double nu = s_.p.m[a];
    return {nu, s_.p.S[a] * nu, nu * (s_.p.epsilon[a] - 1.0)};
  }

  // Per baryon (relativity/sr_state.hpp).
  ConservedQuantities totals() const override {
    return relativistic_totals<D, ConservedQuantities>(s_.p, s_.comm());
  }

 private:
  static constexpr double ghost_margin_of_restart = 1.25;  // no mirror ghosts: any will do

  // gamma w = S / v of the last recovered state.
  double momentum_per_velocity(std::size_t a) const {
    return s_.p.lorentz[a] * s_.p.enthalpy[a];
  }

  SimulationState<D>& s_;
  std::vector<Vec<D>> S_predicted_;  // S and epsilon at mid-step
  std::vector<double> epsilon_predicted_;
  std::vector<Vec<D>> v_centred_;      // velocities centred on a kick
  std::vector<double> pressure_work_;  // pressure part of d(epsilon)/dt
};

}  // namespace kilonova
