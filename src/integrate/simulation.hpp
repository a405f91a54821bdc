#pragma once
// The Newtonian SPH run: initial conditions, kick-drift-kick leapfrog with a
// global adaptive time step (seed eqs. 25-29), snapshots, logs.
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "boundary/boundary.hpp"
#include "boundary/ghosts.hpp"
#include "core/error.hpp"
#include "core/exact_sum.hpp"
#include "core/params.hpp"
#include "core/units.hpp"
#include "eos/eos.hpp"
#include "hydro/density.hpp"
#include "hydro/forces.hpp"
#include "hydro/sph_config.hpp"
#include "integrate/block_steps.hpp"
#include "integrate/run_config.hpp"
#include "integrate/stop_request.hpp"
#include "io/checkpoint.hpp"
#include "io/snapshot.hpp"
#include "kilonova/version.hpp"
#include "parallel/domain.hpp"
#include "parallel/exact_reduction.hpp"
#include "problems/problem.hpp"
#include "relativity/sr_forces.hpp"
#include "relativity/sr_state.hpp"
#include "tree/octree.hpp"

namespace kilonova {

struct RunOptions {
  bool quiet = false;
  std::string restart_checkpoint;  // --restart PATH; empty: start from the initial conditions
};

struct ConservedQuantities {
  double mass = 0.0;
  std::array<double, 3> momentum{};
  double momentum_scale = 0.0;  // sum of m |v|: the scale momentum errors are measured on
  double kinetic = 0.0;
  double internal = 0.0;
  double total() const { return kinetic + internal; }
};

// Totals over the real particles, with each one's velocity and energy given
// by velocity_and_energy(slot), summed exactly: the log does not depend on the threads, the slot
// order or (later) the split over ranks.
template <int D, class State>
ConservedQuantities conserved_quantities(const Particles<D>& p, State&& velocity_and_energy,
                                         const Communicator& comm = Communicator::single()) {
  std::array<ExactSum, 7> partial =
      exact_partial_sums<7>(p.size(), [&](std::size_t a, std::array<double, 7>& t) {
        if (p.is_ghost(a)) return false;
        const auto [v, u] = velocity_and_energy(a);
        const double m = p.m[a];
        t = {m, 0.0, 0.0, 0.0, m * norm(v), 0.5 * m * norm2(v), m * u};
        for (int i = 0; i < D; ++i) t[1 + i] = m * v[i];
        return true;
      });
  std::array<double, 7> sums;
  for (std::size_t k = 0; k < 7; ++k) sums[k] = allreduce_exact(partial[k], comm).value();
  return {sums[0], {sums[1], sums[2], sums[3]}, sums[4], sums[5], sums[6]};
}

template <int D>
ConservedQuantities conserved_quantities(const Particles<D>& p,
                                         const Communicator& comm = Communicator::single()) {
  return conserved_quantities(
      p,
      [&p](std::size_t a) {
        return std::pair{p.v[a], p.u[a]};
      },
      comm);
}

// How a force evaluation ended: done, or to be redone with wider mirror
// ghosts or a wider halo (a smoothing length outgrew them).
enum class Evaluation { done, ghosts_outgrown, halo_outgrown };

struct StepTimers {
  double tree = 0.0, density = 0.0, forces = 0.0, integrate = 0.0, io = 0.0;
};

template <int D, class Kernel>
class Simulation {
 public:
  Simulation(const Parameters& params, RunOptions options)
      : params_(params),
        options_(options),
        sph_(read_sph_config(params)),
        time_(read_time_config(params)),
        output_(read_output_config(params, time_)),
        boundary_(read_boundary_config(params)),
        eos_(make_eos(params)) {
    InitialConditions<D> ic = make_initial_conditions<D>(params, *eos_, sph_.eta);
    p_ = std::move(ic.particles);
    box_ = make_box<D>(ic.box_length, boundary_);
    for (std::size_t a = 0; a < p_.size(); ++a)
      for (int i = 0; i < D; ++i)
        if (!(p_.x[a][i] >= 0.0 && p_.x[a][i] < box_.length[i]))
          throw std::logic_error("initial conditions put a particle outside the box");
    mark_frozen_layers(p_, box_, boundary_, Kernel::support);
    evolved_count_ = p_.count_active();
    real_total_ = p_.size();
    t_ = time_.start_time;
    if (distributed()) start_distributed();
    if (sph_.special_relativistic) start_relativistic();
    update_forces(0.0);
    check_periodic_reach(true);
    initial_ = totals();
  }

  void run() {
    namespace fs = std::filesystem;
    // Rank 0 writes the text files; snapshots and checkpoints are collective.
    if (lead()) {
      fs::create_directories(output_.directory);
      write_text_file_atomically(output_.directory + "/used_parameters.yaml", params_.to_yaml());
    }
    comm().barrier();
    if (restart_.checkpoint.empty()) {
      if (lead()) {
        log_.open(conserved_log_path(), std::ios::trunc);
        log_ << "step,time,dt,mass,momentum_x,momentum_y,momentum_z,kinetic_energy,"
                "internal_energy,total_energy\n";
      }
      log_conserved(0.0);
      if (output_.write_initial) write_snapshot();
    } else if (lead()) {
      // The log up to the checkpoint's step, the rows after it dropped.
      prepare_conserved_log_for_restart(conserved_log_path(), restart_.checkpoint, restart_.run);
      log_.open(conserved_log_path(), std::ios::app);
    }

    const auto wall_start = std::chrono::steady_clock::now();
    last_checkpoint_ = wall_start;
    startup_seconds_ = seconds_since(constructed_);
    const StepTimers timers_before_loop = timers_;
    const CommunicationStats communication_before_loop = comm().stats();
    loop_start_ = {step_, t_, updates_, h_iterations_};  // after a restart: the checkpoint's
    std::size_t next_output = static_cast<std::size_t>(restart_.run.next_output);
    while (next_output < output_.times.size()) {
      checkpoint_if_requested(next_output);
      // (Block steps stop inside the interval, after the checkpoint of its first tick.)
      if (!time_.block_steps && time_.stop_after_steps > 0 && step_ >= time_.stop_after_steps) {
        write_snapshot();  // a run always ends with a snapshot
        break;
      }
      if (step_ >= time_.max_steps)
        throw std::runtime_error(
            fmt::format("reached TimeIntegration:max_steps = {} at t = {}", time_.max_steps, t_));
      const double target = output_.times[next_output];
      if (time_.block_steps) {
        if (!advance_block_steps(target, wall_start, std::exchange(block_resume_, {}))) {
          write_snapshot();  // stopped by stop_after_steps
          break;
        }
        write_snapshot();
        ++next_output;
        continue;
      }
      const double remaining = target - t_;
      double dt = comm().allreduce_min(global_time_step(p_, time_.cfl, time_.force_factor));
      bool lands = false;
      if (dt >= remaining) {
        dt = remaining, lands = true;
      } else if (dt > 0.5 * remaining) {
        dt = 0.5 * remaining;  // two equal steps rather than one long and one tiny
      }
      // A collapsing step means particles have interpenetrated or the setup is
      // under-resolved; stop with a message rather than creep on for ever.
      const double dt_floor = 1e-10 * (time_.end_time - time_.start_time);
      if (!(dt > dt_floor) && !lands)
        throw std::runtime_error(fmt::format(
            "time step collapsed to {:.3e} at t = {} (step {}); the run is under-resolved or "
            "particles interpenetrate",
            dt, t_, step_));
      kick_drift_kick(dt);
      t_ = lands ? target : t_ + dt;
      ++step_;
      updates_ += static_cast<double>(evolved_count_);
      log_conserved(dt);
      if (lands) {
        write_snapshot();
        ++next_output;
      }
      if (!options_.quiet &&
          (step_ % output_.status_every == 0 || next_output == output_.times.size()))
        print_status(dt, wall_start);
    }
    wall_seconds_ = seconds_since(wall_start);
    loop_timers_ = difference(timers_, timers_before_loop);
    loop_communication_ = comm().stats() - communication_before_loop;
    const std::string timings = timings_json();  // collective
    const std::int64_t clamped = clamped_evaluations();
    if (!lead()) return;
    write_text_file_atomically(output_.directory + "/timings.json", timings);
    if (!options_.quiet) print_summary();
    if (!options_.quiet || clamped > 0)
      fmt::print("EOS {}: {} evaluations clamped to its valid domain\n", eos_->name(), clamped);
  }

  // Replaces the state set up by the constructor with the checkpoint's (which
  // check_checkpoint_matches has found to be of this run): run() then
  // continues where the checkpointed run stood.
  void restore_state(const Checkpoint& c, const std::string& path) {
    // A distributed run's ranks each hold their share of the rows (read_checkpoint).
    Particles<D> restored = restored_particles<D>(c.particles);
    const auto restored_count = comm().allreduce_sum(std::uint64_t{restored.size()});
    const auto restored_evolved = comm().allreduce_sum(std::uint64_t{restored.count_active()});
    if (restored_count != real_count() || restored_evolved != evolved_count_ ||
        c.run.next_output < 0 || static_cast<std::size_t>(c.run.next_output) > output_.times.size())
      throw InputError(fmt::format(
          "{}: checkpoint {} holds {} particles ({} evolved) and output {}, the initial conditions "
          "have {} ({} evolved) and {} outputs",
          params_.file(), path, restored_count, restored_evolved, c.run.next_output, real_count(),
          evolved_count_, output_.times.size()));
    p_ = std::move(restored);
    if (distributed()) {
      // Rows in the order of one process's slots: their index orders them for
      // output until the next tree sort.
      std::iota(p_.sort_key.begin(), p_.sort_key.end(),
                std::uint64_t{domain_.share(restored_count).first});
    }
    const RunState& r = c.run;
    t_ = r.time, step_ = r.step, snapshot_count_ = static_cast<int>(r.snapshot_count);
    const auto& q = r.initial_conserved;
    initial_ = ConservedQuantities{q[0], {q[1], q[2], q[3]}, q[4], q[5], q[6]};
    updates_ = r.particle_updates, woken_ = r.woken_by_limiter;
    outgrown_ = r.outgrown_neighbour_lists;
    h_iterations_ = r.h_iterations;
    last_force_count_ = r.last_force_count, updates_since_sort_ = r.updates_since_sort;
    // The constructor's force evaluation counted clamps of its own.
    clamps_before_restart_ = r.eos_clamped_evaluations - clamped_by_this_run();
    restart_ = {path, r};
    if (!time_.block_steps) return;
    block_resume_ = BlockPosition{r.block_interval_start, r.block_tick};
    if (has_mirror_walls()) return;  // the tree is rebuilt at every tick
    // The first tick refits the tree of the last sort: rebuild it from that sort's keys.
    if (c.tree_keys.size() != p_.size())
      throw InputError(fmt::format("{}: checkpoint {} lacks the tree keys of its particles",
                                   params_.file(), path));
    p_.sort_key = c.tree_keys;
    if (!distributed())
      tree_.build(p_.x, p_.sort_key, box_);  // distributed: built at the first tick
  }

  // Block steps: between two ticks of an interval (start time and tick).
  struct BlockPosition {
    double interval_start = 0.0;
    Tick now = 0;
  };

  // Everything restore_state needs, between two steps.
  // Collective.
  Checkpoint save_state(std::size_t next_output, BlockPosition at = {}) const {
    Checkpoint c;
    c.code_version = version_string, c.code_commit = git_commit;
    c.dimension = D, c.kernel_name = std::string(Kernel::name);
    c.time_steps = time_.block_steps ? "block" : "global";
    c.parameters = params_.flattened();
    Particles<D> gathered;
    const Particles<D>& rows = output_rows(gathered);
    c.particles = checkpoint_particles(rows);
    RunState& r = c.run;
    r.time = t_, r.step = step_, r.snapshot_count = snapshot_count_;
    r.next_output = static_cast<long>(next_output);
    r.initial_conserved = {initial_.mass,        initial_.momentum[0],    initial_.momentum[1],
                           initial_.momentum[2], initial_.momentum_scale, initial_.kinetic,
                           initial_.internal};
    r.particle_updates = updates_, r.woken_by_limiter = woken_;
    r.outgrown_neighbour_lists = outgrown_;
    r.h_iterations = h_iterations_;
    r.last_force_count = last_force_count_, r.updates_since_sort = updates_since_sort_;
    r.eos_clamped_evaluations = clamped_evaluations();
    r.conserved_log_bytes = lead() ? std::filesystem::file_size(conserved_log_path()) : 0;
    comm().broadcast(r.conserved_log_bytes);
    r.block_interval_start = at.interval_start, r.block_tick = at.now;
    if (time_.block_steps && !has_mirror_walls())
      for (std::size_t a = 0; a < rows.size(); ++a)
        if (!rows.is_ghost(a)) c.tree_keys.push_back(rows.sort_key[a]);
    return c;
  }

  const Particles<D>& particles() const { return p_; }
  // Real particles on all ranks (collective).
  std::size_t real_count() const {
    const auto local = static_cast<std::uint64_t>(std::count_if(
        p_.ghost_flip.begin(), p_.ghost_flip.end(), [](std::uint8_t f) { return f == 0; }));
    return static_cast<std::size_t>(comm().allreduce_sum(local));
  }
  double time() const { return t_; }

 private:
  const Communicator& comm() const { return domain_.comm(); }
  bool distributed() const { return domain_.distributed(); }
  bool lead() const { return comm().rank() == 0; }  // writes the text files and prints

  // What this rank writes of a snapshot or checkpoint (collective): p_ (its
  // ghosts left out), or a distributed run's rows in the order of one
  // process's slots, this rank's block of them stored in `gathered`.
  const Particles<D>& output_rows(Particles<D>& gathered) const {
    if (!distributed()) return p_;
    gathered = rows_in_serial_order(p_, comm());
    return gathered;
  }

  // More than one rank: every rank set up the same initial conditions and
  // keeps a share; the first tree build moves them to their owners.
  void start_distributed() { domain_.keep_share(p_); }

  static double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  std::string conserved_log_path() const { return output_.directory + "/conserved.csv"; }

  std::size_t output_index(double output_time) const {
    return static_cast<std::size_t>(
        std::find(output_.times.begin(), output_.times.end(), output_time) - output_.times.begin());
  }

  // Over all ranks (collective).
  std::int64_t clamped_evaluations() const {
    return clamps_before_restart_ + clamped_by_this_run();
  }
  std::int64_t clamped_by_this_run() const {
    return comm().allreduce_sum(long{eos_->clamped_evaluations()});
  }

  // Called between steps: a checkpoint when the wall-clock interval has
  // passed or stop_after_steps ends the run, and on SIGTERM or SIGINT a
  // checkpoint and the end of the run. Block steps checkpoint only between
  // two ticks of an interval (`at`): at its start the opening kicks need the
  // force partners of the last evaluation, which checkpoints do not hold.
  void checkpoint_if_requested(std::size_t next_output, std::optional<BlockPosition> at = {}) {
    if (time_.block_steps && !at) return;
    // Decided together: a signal may reach the ranks in different steps, and
    // the clocks differ.
    const int signal = static_cast<int>(comm().allreduce_max(long{stop_signal_received()}));
    const bool due =
        output_.checkpoint_wall_interval > 0.0 &&
        comm().allreduce_max(seconds_since(last_checkpoint_)) >= output_.checkpoint_wall_interval;
    const bool stopping = time_.stop_after_steps > 0 && step_ >= time_.stop_after_steps;
    if (!signal && !due && !stopping) return;
    const std::string path = write_checkpoint(next_output, at.value_or(BlockPosition{}));
    if (signal)
      throw StoppedBySignal(
          signal, t_, step_, path,
          fmt::format("stopped by {} at t = {} (step {})", signal_name(signal), t_, step_));
  }

  std::string write_checkpoint(std::size_t next_output, BlockPosition at) {
    const auto start = std::chrono::steady_clock::now();
    const std::string path = output_.checkpoint_path();
    kilonova::write_checkpoint(path, save_state(next_output, at), comm());
    last_checkpoint_ = std::chrono::steady_clock::now();
    timers_.io += seconds_since(start);
    return path;
  }

  // Replaces the mirror ghosts, keeps particles in Morton order (memory
  // locality) and rebuilds the tree.
  // A distributed run first rebalances the ranks and fetches the halo, and
  // sorts in the key frame of all ranks' particles, so that each rank holds
  // its particles in the relative order of one process's.
  // With fresh_keys false (a distributed run's ticks between sorts, where
  // one process refits its tree) the slots keep the order of the last sort.
  void rebuild_tree(double ghost_margin, bool fresh_keys = true) {
    const auto start = std::chrono::steady_clock::now();
    remove_ghosts(p_);  // and halo copies
    if (distributed()) {
      domain_.forget_halo();
      domain_.balance(p_);
      domain_.add_halo(p_, box_, Kernel::support, halo_margin_);
    }
    ghost_reach_ = add_mirror_ghosts(p_, box_, boundary_, Kernel::support, ghost_margin,
                                     [this](double reach) { return comm().allreduce_max(reach); });
    std::vector<std::uint32_t> order;
    std::vector<std::uint64_t> keys;
    if (fresh_keys) {
      std::optional<typename Octree<D>::KeyFrame> frame;
      if (distributed()) frame = global_key_frame(p_.x, comm());
      order = Octree<D>::morton_order(p_.x, keys, &p_.id, frame);
    } else {
      order = Octree<D>::order_by_key_and_id(p_.sort_key, &p_.id);
    }
    p_.permute(order);
    if (fresh_keys) p_.sort_key = std::move(keys);
    domain_.after_permute(order);
    tree_.build(p_.x, p_.sort_key, box_);
    timers_.tree += seconds_since(start);
  }

  // v and u predicted half_dt ahead, for the force evaluation.
  void predict(double half_dt) {
    if (sph_.special_relativistic) return predict_canonical(half_dt);
    const std::size_t n = p_.size();
    v_predicted_.resize(n), u_predicted_.resize(n);
#pragma omp parallel for
    for (std::size_t a = 0; a < n; ++a) {
      const double half = p_.frozen[a] ? 0.0 : half_dt;
      v_predicted_[a] = p_.v[a] + p_.a[a] * half;
      u_predicted_[a] = p_.u[a] + half * p_.du[a];
    }
  }

  // Calls attempt(ghost_margin, first) (tree, prediction, evaluation) until it
  // succeeds, widening the mirror ghosts or the halo each time a kernel
  // outgrew them. The halo starts from halo_margin_base each time.
  template <class Attempt>
  void with_ghost_retries(Attempt&& attempt) {
    double margin = 1.25;
    halo_margin_ = halo_margin_base;
    int ghost_retries = 0, halo_retries = 0;
    for (;;) {
      // "first": no ghost retry yet (a halo retry redoes what one process does once).
      const Evaluation e = attempt(margin, ghost_retries == 0);
      if (e == Evaluation::done) return;
      if (e == Evaluation::ghosts_outgrown) {
        if (++ghost_retries > 5)
          throw std::runtime_error("smoothing lengths outgrew the mirror ghosts of a wall");
        margin *= 1.5;
      } else {
        if (++halo_retries > 5) throw std::runtime_error("smoothing lengths outgrew the halo");
        halo_margin_ *= 1.5;
      }
    }
  }

  // Ghosts, tree, prediction and force evaluation at the current positions.
  void update_forces(double half_dt) {
    with_ghost_retries([&](double margin, bool) {
      rebuild_tree(margin);
      predict(half_dt);
      return evaluate(v_predicted_, u_predicted_);
    });
  }

  // Density and h, then EOS, then forces, for the given velocities and
  // energies (ghost entries are refreshed from their sources). Not done if
  // a kernel reaches beyond the ghosts of a reflecting wall or the halo.
  Evaluation evaluate(std::vector<Vec<D>>& velocity, std::vector<double>& u) {
    return evaluate(velocity, u, evolved_particles(p_));
  }

  Evaluation evaluate(std::vector<Vec<D>>& velocity, std::vector<double>& u,
                      const std::vector<std::uint32_t>& active) {
    if (sph_.special_relativistic) return evaluate_relativistic(velocity, u, active);
    auto start = std::chrono::steady_clock::now();
    // With block steps the inactive neighbours' densities are summed afresh
    // too, at their drifted h: the active particles' forces then see the
    // pressures of the current configuration. In development builds
    // (docs/performance.md), predicting them by drho/dt = -rho div v instead
    // left the 2D Sedov blast (64^2) with an energy error of +2.1e-3, stale
    // densities -5.8e-3; summed ones give -3.5e-4 (global step: -5.1e-4). The
    // neighbours are those within the active particles' kernels (found by
    // their density walk); partners reached only by their own kernel keep the
    // drifted density.
    tree_.update_h_max(p_.h);  // the walk records scatter partners by the tree's h_max
    if (distributed()) save_before_solve();
    last_force_count_ = comm().allreduce_sum(std::uint64_t{active.size()});
    DensityStats density;
    if (last_force_count_ < evolved_count_) {  // block steps: some particles inactive
      touched_.assign(p_.size(), 0);
      density = compute_density<Kernel, D>(p_, tree_, sph_, active, {&touched_, &lists_});
      if (distributed())  // halo copies touched here are summed by their owners
        domain_.template to_owners<std::uint8_t>(
            [&](std::uint32_t c) {
              return touched_[c] ? std::optional<std::uint8_t>(1) : std::nullopt;
            },
            [&](std::uint32_t a, std::uint8_t) { touched_[a] = 1; });
      for (std::uint32_t a : active) touched_[a] = 0;
      neighbour_list_.clear();
      for (std::size_t a = 0; a < p_.size(); ++a)
        if (touched_[a] && p_.evolved(a)) neighbour_list_.push_back(static_cast<std::uint32_t>(a));
      DensityStats neighbours =
          compute_density<Kernel, D>(p_, tree_, sph_, neighbour_list_, {.fixed_h = true});
      density.h_iterations += neighbours.h_iterations;
      density.outgrown.insert(density.outgrown.end(), neighbours.outgrown.begin(),
                              neighbours.outgrown.end());
    } else {
      density = compute_density<Kernel, D>(p_, tree_, sph_, active, {nullptr, &lists_});
    }
    std::vector<std::uint32_t>& outgrown = density.outgrown;
    if (!solved_within_halo(density, active)) return Evaluation::halo_outgrown;
    count_solves(density);
    if (distributed()) {
      // Halo copies that outgrew their lists' reach, as their owners found.
      for (const std::uint32_t a : domain_.halo_slots())
        if (p_.h[a] > list_reach_margin * h_before_solve_[a]) outgrown.push_back(a);
    }
    refresh_ghosts(p_, velocity, u);
    if (!all_ranks(ghosts_cover_kernels(p_, box_, boundary_, ghost_reach_, Kernel::support)))
      return Evaluation::ghosts_outgrown;
    tree_.update_h_max(p_.h);
    mark_lists_missing_outgrown<Kernel, D>(p_, tree_, active, outgrown, lists_);
    eos_->pressure_and_sound_speed(p_.rho, u, p_.P, p_.cs);
    timers_.density += seconds_since(start);
    start = std::chrono::steady_clock::now();
    const ForceStats forces = compute_forces<Kernel, D>(
        p_, velocity, u, tree_, sph_, active, time_.block_steps ? &paired_ : nullptr, &lists_);
    last_forces_ = forces;
    for (std::size_t k = 0; k < active.size(); ++k)
      p_.cost[active[k]] = static_cast<float>(lists_.complete(k) ? lists_.of(k).size() : 0);
    timers_.forces += seconds_since(start);
    return Evaluation::done;
  }

  // Distributed: whether the h solves of every rank stayed within its halo
  // (then the halo copies get their owners' solutions); if not, h is
  // restored for a retry with a wider halo (collective).
  bool solved_within_halo(const DensityStats& density, const std::vector<std::uint32_t>& active) {
    if (!distributed()) return true;
    if (!halo_held(density, active)) {
      // The retry starts from the same state.
      p_.h = h_before_solve_, p_.rho = rho_before_solve_, p_.omega = omega_before_solve_;
      return false;
    }
    domain_.refresh_halo(p_);
    return true;
  }

  void save_before_solve() {
    h_before_solve_ = p_.h, rho_before_solve_ = p_.rho, omega_before_solve_ = p_.omega;
  }

  // Adds a solve's h iterations and outgrown lists, over all ranks.
  void count_solves(const DensityStats& density) {
    std::array<double, 2> counts{static_cast<double>(density.h_iterations),
                                 static_cast<double>(density.outgrown.size())};
    comm().allreduce(std::span<double>(counts), Reduction::sum);
    h_iterations_ += counts[0];
    outgrown_ += counts[1];
  }

  // Whether this evaluation's halo held every particle the h solves of all
  // ranks searched, and every kernel they grew to (collective).
  bool halo_held(const DensityStats& density, const std::vector<std::uint32_t>& active) const {
    bool held = true;
    for (std::size_t k = 0; k < active.size(); ++k) {
      const std::uint32_t a = active[k];
      held &= density.search_radius[k] <= domain_.held_radius(a);
      held &= p_.h[a] <= halo_margin_ * h_before_solve_[a];
    }
    return all_ranks(held);
  }

  bool all_ranks(bool local) const {
    return comm().allreduce_min(long{local}) == 1;
  }

  void kick_drift_kick(double dt) {
    if (sph_.special_relativistic) return relativistic_kick_drift_kick(dt);
    const auto start = std::chrono::steady_clock::now();
    std::size_t n = p_.size();
#pragma omp parallel for
    for (std::size_t a = 0; a < n; ++a) {
      if (!p_.evolved(a)) continue;
      half_kick(a, 0.5 * dt);
      drift_particle(a, dt);
    }
    timers_.integrate += seconds_since(start);
    update_forces(0.5 * dt);
    check_periodic_reach(false);
    n = p_.size();

    const auto kick = std::chrono::steady_clock::now();
    long negative = 0;
#pragma omp parallel for reduction(+ : negative)
    for (std::size_t a = 0; a < n; ++a) {
      if (!p_.evolved(a)) continue;
      half_kick(a, 0.5 * dt);
      if (!(p_.u[a] > 0.0)) ++negative;
    }
    fail_on_non_positive_energy(comm().allreduce_sum(negative));
    timers_.integrate += seconds_since(kick);
  }

  // Block time steps from t_ to `target` (an output time, where every particle
  // lands): at each tick where some particles end their step, all particles
  // drift, the active ones get density and forces at the predicted state of
  // their neighbours, the closing half kick, a new bin (time-step criterion,
  // alignment, limiter) and the opening half kick; their inactive neighbours
  // whose steps are too long are woken. False if stop_after_steps ended it.
  // With `resume` (a restart), the interval is taken up between two ticks.
  bool advance_block_steps(double target, std::chrono::steady_clock::time_point wall_start,
                           std::optional<BlockPosition> resume = {}) {
    const double interval_start = resume ? resume->interval_start : t_;
    const double tick = (target - interval_start) / static_cast<double>(ticks_per_interval);
    Tick now = resume ? resume->now : 0;
    // At an interval's start every particle is synchronised, and the last
    // force evaluation was of all.
    std::vector<std::uint32_t> active = evolved_particles(p_);
    if (!resume && last_force_count_ != evolved_count_)
      throw std::logic_error("block steps: an interval must start with every particle's forces");
    if (!resume) start_block_steps(active, now, target - interval_start, tick);
    while (now < ticks_per_interval) {
      checkpoint_if_requested(output_index(target), BlockPosition{interval_start, now});
      if (time_.stop_after_steps > 0 && step_ >= time_.stop_after_steps) return false;
      if (step_ >= time_.max_steps)
        throw std::runtime_error(
            fmt::format("reached TimeIntegration:max_steps = {} at t = {}", time_.max_steps, t_));
      Tick next = ticks_per_interval;
#pragma omp parallel for reduction(min : next)
      for (std::size_t a = 0; a < p_.size(); ++a)
        if (p_.evolved(a)) next = std::min(next, p_.step_begin[a] + p_.step_length[a]);
      next = comm().allreduce_min(next);
      drift(static_cast<double>(next - now) * tick);
      now = next;
      t_ = now == ticks_per_interval ? target : interval_start + static_cast<double>(now) * tick;
      active = update_forces_at(now, tick);
      const auto kick = std::chrono::steady_clock::now();
      Tick shortest = ticks_per_interval;
      for (std::uint32_t a : active) {
        shortest = std::min(shortest, p_.step_length[a]);
        half_kick(a, 0.5 * static_cast<double>(p_.step_length[a]) * tick);
      }
      shortest = comm().allreduce_min(shortest);
      check_positive_energy(active);
      timers_.integrate += seconds_since(kick);
      check_periodic_reach(false);
      ++step_;
      const std::size_t active_count = last_force_count_;  // on all ranks
      updates_ += static_cast<double>(active_count);
      const double dt = static_cast<double>(shortest) * tick;
      log_conserved(dt, now, tick);
      if (now < ticks_per_interval) start_block_steps(active, now, target - interval_start, tick);
      if (!options_.quiet && (step_ % output_.status_every == 0 || now == ticks_per_interval))
        print_status(dt, wall_start, active_count);
    }
    return true;
  }

  // New bins and opening half kicks for the active particles at tick `now`;
  // inactive neighbours with too long a step are cut short.
  void start_block_steps(const std::vector<std::uint32_t>& active, Tick now, double interval,
                         double tick) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<int>& bins = new_bins_;  // read for active slots only
    bins.resize(p_.size());
    int too_short = 0;
#pragma omp parallel for reduction(max : too_short)
    for (std::size_t k = 0; k < active.size(); ++k) {
      const std::uint32_t a = active[k];
      double dt =
          particle_time_step(p_.h[a], p_.vsig[a], norm(p_.a[a]), time_.cfl, time_.force_factor);
      const int required = bin_for_time_step(dt, interval);
      if (required > max_time_bin) too_short = 1;
      bins[a] = next_bin(std::min(required, max_time_bin), step_ == 0 ? 0 : int{p_.bin[a]}, now);
    }
    if (comm().allreduce_max(long{too_short}))
      throw std::runtime_error(fmt::format(
          "time step collapsed below 2^-{} of the output interval at t = {} (step {}); the run "
          "is under-resolved or particles interpenetrate",
          max_time_bin, t_, step_));
    // The run starts with every particle in the shortest bin, and steps then
    // lengthen by at most a factor 2 per step: a blast that starts from a jump
    // in u of many orders of magnitude heats its surroundings faster than
    // their own time-step criterion can tell (their du/dt grows by orders of
    // magnitude within the first steps).
    if (step_ == 0) {
      long shortest = 0;
      for (std::uint32_t a : active) shortest = std::max(shortest, long{bins[a]});
      shortest = comm().allreduce_max(shortest);
      for (std::uint32_t a : active) bins[a] = static_cast<int>(shortest);
    }
    // The step an inactive neighbour needs for the signal speed of the pair.
    const auto pair_bin = [&](std::uint32_t a, std::uint32_t b, std::uint32_t s, const Vec<D>& r_ab,
                              double r2) {
      const double r = std::sqrt(r2);
      if (!(r > 0.0)) return 0;
      const double w = dot(v_predicted_[a] - v_predicted_[b], r_ab) / r;
      const double vsig = signal_velocity(p_.cs[a], p_.cs[b], w);
      const double dt = time_.cfl * p_.h[s] / vsig;
      // Most pairs allow s its own step: then its bin will do (no log2).
      if (std::ldexp(interval, -int{p_.bin[s]}) <= dt) return int{p_.bin[s]};
      return bin_for_time_step(dt, interval);
    };
    // Distributed: the halo copies active now take their owners' new bins,
    // round by round, and the wake-ups of inactive copies go to their owners.
    // (At an interval's start, now = 0, every particle is active.)
    const bool everyone = last_force_count_ == evolved_count_;
    std::vector<std::uint32_t> active_copies;
    for (const std::uint32_t c : domain_.halo_slots())
      if (!p_.frozen[c] && (everyone || p_.step_begin[c] + p_.step_length[c] == now))
        active_copies.push_back(c);
    const auto sync_bins = [&] {
      if (!distributed()) return false;
      bool changed = false;
      domain_.template to_copies<int>([&](std::uint32_t a) { return bins[a]; },
                                      [&](std::uint32_t c, int bin) {
                                        changed |= bins[c] != bin;
                                        bins[c] = bin;
                                      });
      return !all_ranks(!changed);
    };
    sync_bins();  // the copies' first bins
    limit_time_bins(p_, box_, active, paired_, bins, pair_bin, limiter_buffers_, active_copies,
                    sync_bins);
    if (distributed()) send_wake_ups_to_owners();
    const std::vector<WakeUp>& wake = limiter_buffers_.wake;
    for (std::uint32_t a : active) {
      p_.bin[a] = static_cast<std::uint8_t>(bins[a]);
      p_.step_begin[a] = now;
      p_.step_length[a] = bin_ticks(bins[a]);
      half_kick(a, 0.5 * static_cast<double>(p_.step_length[a]) * tick);
    }
    long woken = 0;
    for (const std::uint32_t s : limiter_buffers_.woken) {  // this rank's particles
      const Tick end = shortened_step_end(now, std::min(wake[s].end_bin, max_time_bin));
      const Tick old_end = p_.step_begin[s] + p_.step_length[s];
      p_.bin[s] = static_cast<std::uint8_t>(
          std::min(max_time_bin, std::max(int{p_.bin[s]}, wake[s].min_bin)));
      if (end >= old_end) continue;
      // The opening kick was for the old length: take back the difference, and
      // the drift it caused since the step began.
      const double dt_change = 0.5 * static_cast<double>(end - p_.step_begin[s]) * tick -
                               0.5 * static_cast<double>(p_.step_length[s]) * tick;
      const Vec<D> dv = p_.a[s] * dt_change;
      p_.v[s] += dv;
      p_.u[s] += p_.du[s] * dt_change;
      Vec<D> x = p_.x[s] + dv * (static_cast<double>(now - p_.step_begin[s]) * tick);
      reflect_at_walls(x, p_.v[s], box_, boundary_);
      p_.x[s] = box_.wrap(x);
      p_.step_length[s] = end - p_.step_begin[s];
      ++woken;
    }
    woken_ += comm().allreduce_sum(woken);
    check_positive_energy(active);
    timers_.integrate += seconds_since(start);
  }

  // The limiter's wake-ups of halo copies: merged (the larger bins win) into
  // their owners' own, and cleared here.
  void send_wake_ups_to_owners() {
    std::vector<WakeUp>& wake = limiter_buffers_.wake;
    std::vector<std::uint32_t>& woken = limiter_buffers_.woken;
    domain_.template to_owners<WakeUp>(
        [&](std::uint32_t c) {
          return wake[c].end_bin >= 0 ? std::optional<WakeUp>(wake[c]) : std::nullopt;
        },
        [&](std::uint32_t s, const WakeUp& w) {
          if (wake[s].end_bin < 0) woken.push_back(s);
          wake[s].end_bin = std::max(wake[s].end_bin, w.end_bin);
          wake[s].min_bin = std::max(wake[s].min_bin, w.min_bin);
        });
    std::erase_if(woken, [&](std::uint32_t s) {
      if (!p_.is_halo_copy(s)) return false;
      wake[s] = WakeUp{};
      return true;
    });
    std::sort(woken.begin(), woken.end());
  }

  void half_kick(std::size_t a, double half_dt) {
    p_.v[a] += p_.a[a] * half_dt;
    p_.u[a] += half_dt * p_.du[a];
  }

  void check_positive_energy(const std::vector<std::uint32_t>& list) const {
    long negative = 0;
    for (std::uint32_t a : list)
      if (!(p_.u[a] > 0.0)) ++negative;
    fail_on_non_positive_energy(comm().allreduce_sum(negative));
  }

  void fail_on_non_positive_energy(long count) const {
    if (count)
      throw std::runtime_error(
          fmt::format("{} particles with non-positive internal energy at t = {}", count, t_));
  }

  void drift(double dt) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel for
    for (std::size_t a = 0; a < p_.size(); ++a)
      if (p_.evolved(a)) drift_particle(a, dt);
    timers_.integrate += seconds_since(start);
  }

  // Position, and density and h along the flow (drho/dt = -rho div v): the
  // h solve's first guess.
  void drift_particle(std::size_t a, double dt) {
    Vec<D> x = p_.x[a] + p_.v[a] * dt;
    reflect_at_walls(x, p_.v[a], box_, boundary_);
    p_.x[a] = box_.wrap(x);
    // At rest relative to its neighbours (div v = 0: most of a blast's
    // surroundings) rho and h stay: no exp and root for them.
    if (p_.divv[a] == 0.0) return;
    p_.rho[a] /= std::exp(p_.divv[a] * dt);
    p_.h[a] *= std::exp(p_.divv[a] * dt / D);  // the D-th root of the expansion, without pow
  }

  // Velocities and energies of every particle at tick `now`: the values a
  // particle would have if its step ended now (its v and u are those of the
  // middle of its step). With `ended_kicked`, particles whose step ends now
  // have had their closing kick already and are taken as they are.
  void predict_to_tick(Tick now, double tick, bool ended_kicked, std::vector<Vec<D>>& v,
                       std::vector<double>& u) const {
    const std::size_t n = p_.size();
    v.resize(n), u.resize(n);
#pragma omp parallel for
    for (std::size_t a = 0; a < n; ++a) std::tie(v[a], u[a]) = at_tick(a, now, tick, ended_kicked);
  }

  // One particle's velocity and energy at tick `now` (predict_to_tick).
  std::pair<Vec<D>, double> at_tick(std::size_t a, Tick now, double tick, bool ended_kicked) const {
    const bool as_is =
        p_.frozen[a] || (ended_kicked && p_.step_begin[a] + p_.step_length[a] == now);
    const double since_midstep = as_is ? 0.0
                                       : (static_cast<double>(now - p_.step_begin[a]) -
                                          0.5 * static_cast<double>(p_.step_length[a])) *
                                             tick;
    return {p_.v[a] + p_.a[a] * since_midstep, p_.u[a] + since_midstep * p_.du[a]};
  }

  // Tree, prediction and forces of the particles whose step ends at `now`.
  // Without mirror ghosts to renew, the tree is refitted to the drifted
  // positions, and rebuilt (sorted again) once the updates since the last
  // rebuild add up to the particle count.
  // A distributed run renews its decomposition and halo at every tick; where
  // one process refits, it keeps the slot order of the last sort.
  std::vector<std::uint32_t> update_forces_at(Tick now, double tick) {
    std::vector<std::uint32_t> active;
    with_ghost_retries([&](double margin, bool first) {
      const bool refit =
          !has_mirror_walls() && first && updates_since_sort_ < static_cast<double>(real_total_);
      if (refit && !distributed()) {
        const auto start = std::chrono::steady_clock::now();
        tree_.refit(p_.x);
        timers_.tree += seconds_since(start);
      } else {
        rebuild_tree(margin, !refit);
        if (!refit) updates_since_sort_ = 0.0;
      }
      active.clear();
      for (std::size_t a = 0; a < p_.size(); ++a)
        if (p_.evolved(a) && p_.step_begin[a] + p_.step_length[a] == now)
          active.push_back(static_cast<std::uint32_t>(a));
      predict_to_tick(now, tick, false, v_predicted_, u_predicted_);
      return evaluate(v_predicted_, u_predicted_, active);
    });
    updates_since_sort_ += static_cast<double>(last_force_count_);
    return active;
  }

  // Reflecting faces are made of mirror ghosts, renewed at every tree build.
  bool has_mirror_walls() const {
    for (int i = 0; i < D; ++i)
      if (boundary_.any(i, BoundaryKind::Reflecting)) return true;
    return false;
  }

  // A kernel must not reach half-way round a periodic axis: the minimum image
  // would then miss neighbours.
  void check_periodic_reach(bool at_start) const {
    const double h_max =
        comm().allreduce_max(p_.h.empty() ? 0.0 : *std::max_element(p_.h.begin(), p_.h.end()));
    for (int i = 0; i < D; ++i) {
      if (!box_.periodic[i] || Kernel::support * h_max < 0.5 * box_.length[i]) continue;
      const std::string message = fmt::format(
          "kernel reach {} exceeds half the periodic box length {} on axis {}; widen the box "
          "or raise the resolution",
          Kernel::support * h_max, box_.length[i], "xyz"[i]);
      if (at_start) throw InputError(params_.file() + ": " + message);
      throw std::runtime_error(message);
    }
  }

  void log_conserved(double dt) {
    write_conserved_row(dt, totals());
  }

  // The logged totals; the relativistic scheme's are per baryon (sr_state.hpp).
  ConservedQuantities totals() const {
    return sph_.special_relativistic ? relativistic_totals<D, ConservedQuantities>(p_, comm())
                                     : conserved_quantities(p_, comm());
  }

  // Block steps: inactive particles are mid-step, so their velocities and
  // energies are predicted to `now` first.
  void log_conserved(double dt, Tick now, double tick) {
    last_conserved_ = conserved_quantities(
        p_, [&](std::size_t a) { return at_tick(a, now, tick, true); }, comm());
    write_conserved_row(dt, last_conserved_);
  }

  void write_conserved_row(double dt, const ConservedQuantities& c) {
    if (!lead()) return;
    log_ << fmt::format(
        "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", step_, t_,
        dt, c.mass, c.momentum[0], c.momentum[1], c.momentum[2], c.kinetic, c.internal, c.total());
    log_.flush();
  }

  void write_snapshot() {
    const auto start = std::chrono::steady_clock::now();
    SnapshotData s;
    s.dimension = D;
    s.time = t_;
    for (int i = 0; i < D; ++i) s.box_lengths[i] = box_.length[i], s.periodic[i] = box_.periodic[i];
    s.kernel_name = std::string(Kernel::name);
    s.kernel_support = Kernel::support;
    s.parameters = params_.flattened();
    s.units = read_units(params_);
    Particles<D> gathered;
    const Particles<D>& rows = output_rows(gathered);
    // Real particles only: ghosts are rebuilt from them.
    for (std::size_t a = 0; a < rows.size(); ++a) {
      if (rows.is_ghost(a)) continue;
      for (int i = 0; i < 3; ++i) {
        s.coordinates.push_back(i < D ? rows.x[a][i] : 0.0);
        s.velocities.push_back(i < D ? rows.v[a][i] : 0.0);
      }
      s.masses.push_back(rows.m[a]), s.density.push_back(rows.rho[a]);
      s.internal_energy.push_back(rows.u[a]), s.smoothing_length.push_back(rows.h[a]);
      s.ids.push_back(rows.id[a]), s.frozen.push_back(rows.frozen[a]);
    }
    // P and c_s of the synchronised state (the force evaluation used predicted u).
    s.pressure.resize(s.size()), s.sound_speed.resize(s.size());
    if (sph_.special_relativistic)
      add_relativistic_fields(s, rows);
    else
      eos_->pressure_and_sound_speed(s.density, s.internal_energy, s.pressure, s.sound_speed);
    const std::string path =
        fmt::format("{}/snapshot_{:04d}.hdf5", output_.directory, snapshot_count_++);
    kilonova::write_snapshot(path, s, comm());  // collective: one file, rows in rank order
    timers_.io += seconds_since(start);
  }

  void print_status(double dt, std::chrono::steady_clock::time_point wall_start) const {
    print_status(dt, wall_start, real_count(), totals());
  }

  void print_status(double dt, std::chrono::steady_clock::time_point wall_start,
                    std::size_t active) const {
    print_status(dt, wall_start, active, last_conserved_);
  }

  void print_status(double dt, std::chrono::steady_clock::time_point wall_start, std::size_t active,
                    const ConservedQuantities& c) const {
    const std::size_t real = real_count();  // collective
    if (!lead()) return;
    const double wall = seconds_since(wall_start);
    // Progress of this process's loop (a restarted run began at the checkpoint's time).
    const double done = (t_ - loop_start_.time) / (time_.end_time - loop_start_.time);
    fmt::print(
        "step {:6d}  t {:.6e}  dt {:.3e}  active {}/{}  wall {:.2f}s  ETA {:.1f}s  dE/E {:+.2e}\n",
        step_, t_, dt, active, real, wall, done > 0 ? wall * (1.0 - done) / done : 0.0,
        (c.total() - initial_.total()) / initial_.total());
  }

  static StepTimers difference(const StepTimers& a, const StepTimers& b) {
    return {a.tree - b.tree, a.density - b.density, a.forces - b.forces, a.integrate - b.integrate,
            a.io - b.io};
  }

  // Where the step loop's time went, for bench/: everything after the
  // initial force evaluation, which counts as start-up. Collective: phase
  // times are the slowest rank's, communication is summed over ranks
  // (bytes) or the slowest rank's (seconds, waiting included).
  std::string timings_json() const {
    const double updates = loop_updates();
    StepTimers phases = loop_timers_;
    const auto rss = static_cast<std::uint64_t>(peak_resident_bytes());
    std::array<double, 9> slowest{phases.tree,      phases.density,   phases.forces,
                                  phases.integrate, phases.io,        loop_communication_.seconds,
                                  wall_seconds_,    startup_seconds_, static_cast<double>(rss)};
    comm().allreduce(std::span<double>(slowest), Reduction::max);
    phases = {slowest[0], slowest[1], slowest[2], slowest[3], slowest[4]};
    const auto bytes = comm().allreduce_sum(loop_communication_.bytes);
    const auto halo_copies = comm().allreduce_sum(std::uint64_t{domain_.halo_slots().size()});
    const auto all_rss = comm().allreduce_sum(rss);
    const long min_neighbours = comm().allreduce_min(long{last_forces_.min_neighbours});
    const long max_neighbours = comm().allreduce_max(long{last_forces_.max_neighbours});
    const double interactions =
        comm().allreduce_sum(static_cast<double>(last_forces_.interactions));
    const long steps = step_ - loop_start_.step;
    const double wall = slowest[6], io = slowest[4];
    const double compute = std::max(1e-12, wall - io);
    return fmt::format(
        "{{\n  \"dimension\": {},\n  \"kernel\": \"{}\",\n  \"particles\": {},\n"
        "  \"ranks\": {},\n  \"threads\": {},\n  \"time_steps\": \"{}\",\n  \"first_step\": {},\n"
        "  \"steps\": {},\n"
        "  \"particle_updates\": {:.0f},\n  \"woken_by_limiter\": {},\n"
        "  \"outgrown_neighbour_lists\": {:.0f},\n"
        "  \"loop_seconds\": {:.6f},\n"
        "  \"startup_seconds\": {:.6f},\n  \"particle_updates_per_second\": {:.1f},\n"
        "  \"breakdown_seconds\": {{\"tree\": {:.6f}, \"density\": {:.6f}, \"forces\": "
        "{:.6f}, \"integration\": {:.6f}, \"io\": {:.6f}}},\n"
        "  \"h_iterations_per_particle_step\": {:.4f},\n"
        "  \"neighbours\": {{\"min\": {}, \"max\": {}, \"mean\": {:.2f}}},\n"
        "  \"communication\": {{\"seconds\": {:.6f}, \"bytes\": {}, \"bytes_per_step\": {:.0f}, "
        "\"collectives_per_step\": {:.1f}, \"halo_copies\": {}, \"rebalances\": {}}},\n"
        "  \"peak_rss_bytes\": {},\n  \"peak_rss_bytes_all_ranks\": {}\n}}\n",
        D, Kernel::name, evolved_count_, comm().size(), omp_get_max_threads(),
        time_.block_steps ? "block" : "global", loop_start_.step, steps, updates, woken_, outgrown_,
        wall, slowest[7], updates > 0.0 ? updates / compute : 0.0, phases.tree, phases.density,
        phases.forces, phases.integrate, phases.io, loop_h_iterations() / std::max(1.0, updates),
        min_neighbours, max_neighbours, interactions / std::max<double>(1, last_force_count_),
        slowest[5], bytes, static_cast<double>(bytes) / static_cast<double>(std::max(1L, steps)),
        static_cast<double>(loop_communication_.calls) / static_cast<double>(std::max(1L, steps)),
        halo_copies, domain_.rebalances(), static_cast<long>(slowest[8]), all_rss);
  }

  // Peak resident memory of this process image: VmHWM from /proc (Linux), as
  // getrusage's ru_maxrss keeps the high-water mark of the process that
  // exec'd us (a Python harness would set the floor of every small run).
  static long peak_resident_bytes() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6)) * 1024;  // in kB
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<long>(usage.ru_maxrss) * 1024;
  }

  // The step loop's wall time without its snapshot and checkpoint writes: the
  // time behind the particle-update rate (I/O is reported on its own).
  double compute_seconds() const {
    return std::max(1e-12, wall_seconds_ - loop_timers_.io);
  }

  // h iterations and particle updates of this process's step loop (a
  // restarted run counts from its checkpoint).
  double loop_h_iterations() const {
    return h_iterations_ - loop_start_.h_iterations;
  }
  double loop_updates() const {
    return updates_ - loop_start_.updates;
  }

  void print_summary() const {
    const double updates = loop_updates();
    fmt::print("done: {} steps to t = {} in {:.2f} s ({:.3g} particle-updates/s on {} threads)\n",
               step_, t_, wall_seconds_, updates / compute_seconds(), omp_get_max_threads());
    fmt::print(
        "time: tree {:.2f}s, density {:.2f}s, forces {:.2f}s, integration {:.2f}s, "
        "I/O {:.2f}s; h iterations/particle/step {:.2f}; neighbours {}..{}\n",
        timers_.tree, timers_.density, timers_.forces, timers_.integrate, timers_.io,
        loop_h_iterations() / std::max(1.0, updates), last_forces_.min_neighbours,
        last_forces_.max_neighbours);
  }

  // Special-relativistic scheme (SPH:scheme = special_relativistic; Rosswog
  // 2010, docs/relativity.md): m is the baryon number, rho the rest-frame
  // density n, and S, epsilon are evolved; the density walk sums N, recovery
  // gives v, n, u, P, c_s. Global time step only.
  void start_relativistic() {
    if (time_.block_steps)
      params_.fail("TimeIntegration", "time_steps",
                   "must be global with SPH:scheme = special_relativistic");
    for (int i = 0; i < D; ++i)
      if (boundary_.any(i, BoundaryKind::Reflecting))
        params_.fail("Boundary", std::string(1, "xyz"[i]),
                     "reflecting walls are not available with SPH:scheme = "
                     "special_relativistic; allowed: periodic, frozen, open");
    p_.relativistic = true;
    p_.resize(p_.size());
    std::vector<double> prescribed_rho, prescribed_u;
    with_ghost_retries([&](double margin, bool) {
      rebuild_tree(margin);
      prescribed_rho = p_.rho, prescribed_u = p_.u;
      return solve_density(evolved_particles(p_));
    });
    initialise_relativistic_state(p_, prescribed_rho, prescribed_u, *eos_);
  }

  // h and rho of `active` (no records): halo_outgrown, with the state
  // restored, if on some rank a solve searched beyond the halo.
  Evaluation solve_density(const std::vector<std::uint32_t>& active) {
    if (distributed()) save_before_solve();
    const DensityStats density = compute_density<Kernel, D>(p_, tree_, sph_, active);
    if (!solved_within_halo(density, active)) return Evaluation::halo_outgrown;
    count_solves(density);
    return Evaluation::done;
  }

  // `list` and, in a distributed run, the halo copies of evolved particles.
  std::vector<std::uint32_t> with_evolved_halo_copies(
      const std::vector<std::uint32_t>& list) const {
    std::vector<std::uint32_t> out = list;
    for (const std::uint32_t a : domain_.halo_slots())
      if (!p_.frozen[a]) out.push_back(a);
    return out;
  }

  // S and epsilon half_dt ahead: epsilon gains v_bar.dS (v_bar the
  // time-centred velocity, as in the kicks) and the last kick's rate beyond it.
  void predict_canonical(double half_dt) {
    const std::size_t n = p_.size();
    v_predicted_ = p_.v, u_predicted_ = p_.u;
    S_predicted_.resize(n), epsilon_predicted_.resize(n);
#pragma omp parallel for
    for (std::size_t a = 0; a < n; ++a) {
      const double half = p_.frozen[a] ? 0.0 : half_dt;
      const Vec<D> dS = p_.a[a] * half;
      S_predicted_[a] = p_.S[a] + dS;
      const Vec<D> v_bar = (p_.v[a] + S_predicted_[a] * (1.0 / momentum_per_velocity(a))) * 0.5;
      epsilon_predicted_[a] = p_.epsilon[a] + dot(v_bar, dS) + half * p_.thermal_rate[a];
    }
  }

  // gamma w = S / v of the last recovered state.
  double momentum_per_velocity(std::size_t a) const {
    return p_.lorentz[a] * p_.enthalpy[a];
  }

  Evaluation evaluate_relativistic(std::vector<Vec<D>>& velocity, std::vector<double>& u,
                                   const std::vector<std::uint32_t>& active) {
    auto start = std::chrono::steady_clock::now();
    last_force_count_ = comm().allreduce_sum(std::uint64_t{active.size()});
    if (const Evaluation solved = solve_density(active); solved != Evaluation::done) return solved;
    // Halo copies are recovered here as their owners recover them (the
    // same N, S, epsilon and first guess of P): the forces read their v and P.
    const std::vector<std::uint32_t> recovered = with_evolved_halo_copies(active);
    for (std::uint32_t a : recovered) p_.N[a] = p_.rho[a];
    recover_primitives(p_, S_predicted_, epsilon_predicted_, *eos_, recovered, velocity, u, t_);
    tree_.update_h_max(p_.h);
    timers_.density += seconds_since(start);
    start = std::chrono::steady_clock::now();
    last_forces_ = compute_sr_forces<Kernel, D>(p_, velocity, tree_, sph_, active);
    timers_.forces += seconds_since(start);
    return Evaluation::done;
  }

  // Kicks S by dS/dt, and epsilon by the dissipative rate plus the pressure
  // work evaluated with v_bar = (v + S_new/(gamma w))/2, the velocity centred
  // on the kick: the kinetic energy epsilon gains then matches v.dS to second
  // order, where the rate at the kick's start would give a cold particle
  // pushed from rest momentum without energy (u < 0, no primitive state).
  void canonical_half_kick(const std::vector<std::uint32_t>& list, double half_dt) {
    v_centred_ = p_.v;
#pragma omp parallel for
    for (std::size_t k = 0; k < list.size(); ++k) p_.S[list[k]] += p_.a[list[k]] * half_dt;
    // The pressure work reads the partners' centred velocities: halo copies
    // take their owners' kicked S (and the v, gamma w it is centred with).
    if (distributed()) domain_.refresh_halo_copies(p_);
    const std::vector<std::uint32_t> centred = with_evolved_halo_copies(list);
#pragma omp parallel for
    for (std::size_t k = 0; k < centred.size(); ++k) {
      const std::uint32_t a = centred[k];
      v_centred_[a] = (p_.v[a] + p_.S[a] * (1.0 / momentum_per_velocity(a))) * 0.5;
    }
    sr_pressure_work<Kernel, D>(p_, v_centred_, tree_, sph_, list, pressure_work_);
#pragma omp parallel for
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::uint32_t a = list[k];
      const double rate = pressure_work_[a] + p_.depsilon[a];
      p_.epsilon[a] += half_dt * rate;
      p_.thermal_rate[a] = rate - dot(v_centred_[a], p_.a[a]);
    }
  }

  // KDK on (S, epsilon): the drift uses the velocity recovered after the
  // opening kick (N is that of the current positions), the forces the state
  // predicted to mid-step, and the closing kick ends with a recovery at the
  // new positions.
  void relativistic_kick_drift_kick(double dt) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::uint32_t> evolved = evolved_particles(p_);
    canonical_half_kick(evolved, 0.5 * dt);
    recover_primitives(p_, p_.S, p_.epsilon, *eos_, evolved, p_.v, p_.u, t_);
#pragma omp parallel for
    for (std::size_t k = 0; k < evolved.size(); ++k) drift_particle(evolved[k], dt);
    timers_.integrate += seconds_since(start);
    update_forces(0.5 * dt);
    check_periodic_reach(false);
    const auto kick = std::chrono::steady_clock::now();
    evolved = evolved_particles(p_);  // the tree build reorders the slots
    canonical_half_kick(evolved, 0.5 * dt);
    recover_primitives(p_, p_.S, p_.epsilon, *eos_, evolved, p_.v, p_.u, t_ + dt);
    timers_.integrate += seconds_since(kick);
  }

  // P and the relativistic c_s as recovered, and the scheme's own datasets.
  void add_relativistic_fields(SnapshotData& s, const Particles<D>& rows) const {
    s.scheme = "special_relativistic";
    SchemeField N{
        "ComputingFrameDensity", "Computing-frame baryon density N = gamma n", 1, {0, -3, 0}, {}};
    SchemeField gamma{"LorentzFactor", "Lorentz factor", 1, {0, 0, 0}, {}};
    SchemeField S{"CanonicalMomentum",
                  "Canonical momentum per baryon S = gamma w v (c = 1)",
                  3,
                  {0, 0, 0},
                  {}};
    SchemeField epsilon{"CanonicalEnergy",
                        "Canonical energy per baryon epsilon = gamma w - P/N (c = 1)",
                        1,
                        {0, 0, 0},
                        {}};
    std::size_t k = 0;
    for (std::size_t a = 0; a < rows.size(); ++a) {
      if (rows.is_ghost(a)) continue;
      s.pressure[k] = rows.P[a], s.sound_speed[k] = rows.cs[a], ++k;
      N.values.push_back(rows.N[a]), gamma.values.push_back(rows.lorentz[a]);
      for (int i = 0; i < 3; ++i) S.values.push_back(i < D ? rows.S[a][i] : 0.0);
      epsilon.values.push_back(rows.epsilon[a]);
    }
    s.scheme_fields = {std::move(N), std::move(gamma), std::move(S), std::move(epsilon)};
  }

  // The halo holds support x margin x h around a rank's particles; the
  // margin starts here at every evaluation and widens if an h solve outgrew
  // it (halo_held).
  static constexpr double halo_margin_base = 1.3;

  Domain<D> domain_{Communicator::current()};
  const Parameters& params_;
  RunOptions options_;
  SphConfig sph_;
  TimeConfig time_;
  OutputConfig output_;
  BoundaryConfig boundary_;
  std::unique_ptr<EquationOfState> eos_;
  Particles<D> p_;
  Box<D> box_;
  Octree<D> tree_;
  GhostReach ghost_reach_;
  std::vector<Vec<D>> v_predicted_;
  std::vector<double> u_predicted_;
  std::vector<Vec<D>> S_predicted_;  // relativistic: S and epsilon at mid-step
  std::vector<double> epsilon_predicted_;
  std::vector<Vec<D>> v_centred_;      // relativistic: velocities centred on a kick
  std::vector<double> pressure_work_;  // relativistic: pressure part of d(epsilon)/dt
  std::vector<int> new_bins_;
  double halo_margin_ = halo_margin_base;
  // Distributed: the solve's inputs of every slot, for a retry.
  std::vector<double> h_before_solve_, rho_before_solve_, omega_before_solve_;
  CommunicationStats loop_communication_;
  ConservedQuantities last_conserved_;
  double updates_ = 0.0;  // particle updates in the step loop
  // Where this process's step loop began (rates in timings.json count from it).
  struct LoopStart {
    long step = 0;
    double time = 0.0;
    double updates = 0.0;
    double h_iterations = 0.0;
  } loop_start_;
  long woken_ = 0;                    // steps cut short by the limiter
  std::size_t last_force_count_ = 0;  // particles of the last force evaluation, on all ranks
  std::size_t evolved_count_ = 0;     // on all ranks
  std::size_t real_total_ = 0;        // particles (not ghosts) on all ranks
  LimiterBuffers limiter_buffers_;    // block steps: the limiter's per-slot state
  double updates_since_sort_ = 0.0;   // block steps: updates since the tree was sorted
  std::vector<std::vector<std::uint32_t>> paired_;  // force partners of each active particle
  std::vector<std::uint8_t> touched_;               // within an active particle's kernel
  std::vector<std::uint32_t> neighbour_list_;       // inactive particles among them
  NeighbourLists lists_;                            // force partners recorded by the density walk
  double outgrown_ = 0.0;                           // h solves that outgrew the lists' reach
  double t_ = 0.0;
  long step_ = 0;
  int snapshot_count_ = 0;
  ConservedQuantities initial_;
  StepTimers timers_;
  ForceStats last_forces_;
  double h_iterations_ = 0.0;
  double wall_seconds_ = 0.0;
  double startup_seconds_ = 0.0;
  StepTimers loop_timers_;
  std::chrono::steady_clock::time_point constructed_ = std::chrono::steady_clock::now();
  std::ofstream log_;
  // Checkpoints: the last one's wall time; after restore_state, where the run
  // was restored from (empty for a fresh run) and its state.
  std::chrono::steady_clock::time_point last_checkpoint_ = constructed_;
  struct {
    std::string checkpoint;
    RunState run;
  } restart_;
  std::int64_t clamps_before_restart_ = 0;
  std::optional<BlockPosition> block_resume_;  // block steps: the tick a restart resumes at
};

}  // namespace kilonova
