#pragma once
// Checkpoints: when to write one (wall-clock interval, stop_after_steps,
// SIGTERM/SIGINT), what it holds of the run (the table's checkpoint fields
// and the counters of SimulationState), and how a restart takes it back so
// that the run continues bit for bit (docs/checkpoint.md).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <numeric>
#include <optional>
#include <string>

#include "driver/scheme.hpp"
#include "driver/simulation_state.hpp"
#include "driver/snapshots.hpp"
#include "driver/stop_request.hpp"
#include "driver/time_bins.hpp"
#include "io/checkpoint.hpp"
#include "kilonova/version.hpp"

namespace kilonova {

// Block steps: between two ticks of an interval (start time and tick).
struct BlockPosition {
  double interval_start = 0.0;
  Tick now = 0;
};

template <int D, class Kernel>
class Checkpointing {
 public:
  Checkpointing(SimulationState<D>& state, const Scheme<D, Kernel>& scheme,
                std::string conserved_log_path)
      : s_(state), scheme_(scheme), conserved_log_path_(std::move(conserved_log_path)) {}

  // Whether particles may enter or leave the run (open faces, moving layers).
  void allow_particle_count_changes(bool allow) { particle_count_changes_ = allow; }

  // Where the run was restored from (empty for a fresh run) and its state.
  const std::string& restored_from() const { return restored_from_; }
  const RunState& restored_run() const { return restored_run_; }

  // Replaces the state set up by the constructor with the checkpoint's (which
  // check_checkpoint_matches has found to be of this run): the run loop then
  // continues where the checkpointed run stood. Block steps: the tick to
  // resume at.
  std::optional<BlockPosition> restore(const Checkpoint& c, const std::string& path) {
    // A distributed run's ranks each hold their share of the rows (read_checkpoint).
    Particles<D> restored = restored_particles<D>(c);
    const auto restored_count = s_.comm().allreduce_sum(std::uint64_t{restored.size()});
    const auto restored_evolved = s_.comm().allreduce_sum(std::uint64_t{restored.count_active()});
    const std::size_t outputs = s_.output.times.size();
    // Particles may have left through open faces, or entered and left with
    // moving frozen layers, before the checkpoint.
    const bool counts_change = particle_count_changes_;
    const auto mismatch = [&](std::uint64_t restored, std::uint64_t initial) {
      return !counts_change && restored != initial;
    };
    if (c.field_groups != s_.p.stored || mismatch(restored_count, s_.real_count()) ||
        mismatch(restored_evolved, s_.evolved_count) || c.run.next_output < 0 ||
        static_cast<std::size_t>(c.run.next_output) > outputs)
      throw InputError(fmt::format(
          "{}: checkpoint {} holds {} particles ({} evolved, {} fields) and output {}, the "
          "initial conditions have {} ({} evolved, {} fields) and {} outputs",
          s_.params.file(), path, restored_count, restored_evolved, c.scheme, c.run.next_output,
          s_.real_count(), s_.evolved_count, scheme_.name(), outputs));
    const bool refits = s_.time.block_steps && !s_.has_mirror_walls();
    s_.p = std::move(restored);
    s_.evolved_count = restored_evolved;
    s_.real_total = restored_count;
    if (s_.distributed() && !refits) {
      // Rows in the order of one process's slots: their index orders them for
      // output until the next tree sort.
      std::iota(s_.p.sort_key.begin(), s_.p.sort_key.end(),
                std::uint64_t{s_.domain.share(restored_count).first});
    }
    const RunState& r = c.run;
    s_.t = r.time, s_.step = r.step, s_.snapshot_count = static_cast<int>(r.snapshot_count);
    s_.initial = ConservedQuantities::from_array(r.initial_conserved);
    s_.updates = r.particle_updates, s_.woken = r.woken_by_limiter;
    s_.outgrown = r.outgrown_neighbour_lists;
    s_.h_iterations = r.h_iterations;
    s_.last_force_count = r.last_force_count, s_.updates_since_sort = r.updates_since_sort;
    // The constructor's force evaluation counted clamps of its own.
    s_.clamps_before_restart = r.eos_clamped_evaluations - s_.clamped_by_this_process();
    for (std::size_t k = 0; k < s_.outflow.size(); ++k)
      s_.outflow[k] = FaceOutflow::from(r.outflow.data() + FaceOutflow::values * k);
    restored_from_ = path, restored_run_ = r;
    if (!s_.time.block_steps) return std::nullopt;
    // The first tick refits the tree of the last sort: rebuilt from its keys
    // (distributed: at the first tick).
    if (refits && !s_.distributed()) s_.tree.build(s_.p.x, s_.p.sort_key, s_.box);
    return BlockPosition{r.block_interval_start, r.block_tick};
  }

  // The step loop begins: the wall-clock interval counts from now.
  void begin_loop() { last_checkpoint_ = std::chrono::steady_clock::now(); }

  // Called between steps: a checkpoint when the wall-clock interval has
  // passed or stop_after_steps ends the run, and on SIGTERM or SIGINT a
  // checkpoint and the end of the run. Block steps checkpoint only between
  // two ticks of an interval (`at`): at its start the opening kicks need the
  // force partners of the last evaluation, which checkpoints do not hold.
  void checkpoint_if_requested(std::size_t next_output, std::optional<BlockPosition> at = {}) {
    if (s_.time.block_steps && !at) return;
    // Decided together: a signal may reach the ranks in different steps, and
    // the clocks differ.
    const Communicator& comm = s_.comm();
    const int signal = static_cast<int>(comm.allreduce_max(long{stop_signal_received()}));
    const bool due =
        s_.output.checkpoint_wall_interval > 0.0 &&
        comm.allreduce_max(seconds_since(last_checkpoint_)) >= s_.output.checkpoint_wall_interval;
    const bool stopping = s_.time.stop_after_steps > 0 && s_.step >= s_.time.stop_after_steps;
    if (!signal && !due && !stopping) return;
    const std::string path = write(next_output, at.value_or(BlockPosition{}));
    if (signal)
      throw StoppedBySignal(
          signal, s_.t, s_.step, path,
          fmt::format("stopped by {} at t = {} (step {})", signal_name(signal), s_.t, s_.step));
  }

 private:
  std::string write(std::size_t next_output, BlockPosition at) {
    const auto start = std::chrono::steady_clock::now();
    const std::string path = s_.output.checkpoint_path();
    write_checkpoint(path, save(next_output, at), s_.comm());
    last_checkpoint_ = std::chrono::steady_clock::now();
    s_.timers.io += seconds_since(start);
    return path;
  }

  // Everything restore() needs, between two steps (collective).
  Checkpoint save(std::size_t next_output, BlockPosition at) const {
    Checkpoint c;
    c.code_version = version_string, c.code_commit = git_commit;
    c.dimension = D, c.kernel_name = std::string(Kernel::name);
    c.time_steps = s_.time.block_steps ? "block" : "global";
    c.scheme = std::string(scheme_.name());
    c.field_groups = s_.p.stored;
    c.run_identifier = s_.run_identifier;
    c.parameters = s_.params.flattened();
    Particles<D> gathered;
    c.particles = checkpoint_particles(output_rows(s_, gathered));
    RunState& r = c.run;
    r.time = s_.t, r.step = s_.step, r.snapshot_count = s_.snapshot_count;
    r.next_output = static_cast<long>(next_output);
    r.initial_conserved = s_.initial.as_array();
    r.particle_updates = s_.updates, r.woken_by_limiter = s_.woken;
    r.outgrown_neighbour_lists = s_.outgrown;
    r.h_iterations = s_.h_iterations;
    r.last_force_count = s_.last_force_count, r.updates_since_sort = s_.updates_since_sort;
    r.eos_clamped_evaluations = s_.clamped_evaluations();
    r.conserved_log_bytes = s_.lead() ? std::filesystem::file_size(conserved_log_path_) : 0;
    s_.comm().broadcast(r.conserved_log_bytes);
    for (std::size_t k = 0; k < s_.outflow.size(); ++k) {
      const auto values = s_.outflow[k].as_array();
      std::copy(values.begin(), values.end(),
                r.outflow.begin() + static_cast<long>(FaceOutflow::values * k));
    }
    r.block_interval_start = at.interval_start, r.block_tick = at.now;
    return c;
  }

  SimulationState<D>& s_;
  const Scheme<D, Kernel>& scheme_;
  std::string conserved_log_path_;
  std::chrono::steady_clock::time_point last_checkpoint_ = s_.constructed;
  std::string restored_from_;
  RunState restored_run_;
  bool particle_count_changes_ = false;
};

}  // namespace kilonova
