#include "app/run.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <optional>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "kernels/kernels.hpp"
#include "kilonova/version.hpp"
#include "parallel/communicator.hpp"
#include "parallel/thread_share.hpp"

namespace kilonova {

namespace {
template <int D>
void run_in_dimension(const Parameters& params, const RunOptions& options,
                      std::optional<Checkpoint>& checkpoint) {
  with_kernel(params.string("SPH", "kernel"), [&](auto kernel) {
    Simulation<D, decltype(kernel)> simulation(params, options);
    if (checkpoint) simulation.restore_state(*checkpoint, options.restart_checkpoint);
    checkpoint.reset();  // its particles are in the simulation now
    simulation.run();
  });
}

// The checkpoint to continue from, checked against the parameter file before
// any work is done.
std::optional<Checkpoint> checkpoint_to_restart(const Parameters& params,
                                                const RunOptions& options) {
  if (options.restart_checkpoint.empty()) return std::nullopt;
  // A distributed run reads each rank's share of the particles.
  const Communicator comm = Communicator::current();
  Checkpoint checkpoint = read_checkpoint(options.restart_checkpoint, comm);
  check_checkpoint_matches(checkpoint, options.restart_checkpoint, params);
  if (checkpoint.code_commit != git_commit && comm.rank() == 0)
    fmt::print(stderr,
               "kilonova: warning: {} was written by kilonova {} ({}), this is {} ({}); the "
               "continued run is bitwise that of an uninterrupted one only with the same build\n",
               options.restart_checkpoint, checkpoint.code_version, checkpoint.code_commit,
               version_string, git_commit);
  return checkpoint;
}

// Rank 0's start-up line (ranks x threads), also under --quiet when the run is
// distributed or oversubscribed, and one warning when the threads exceed the
// cores.
void report_threads(const ThreadLayout& layout, const RunOptions& options,
                    const Communicator& comm) {
  if (comm.rank() != 0) return;
  if (!options.quiet || layout.ranks > 1 || layout.oversubscribed) {
    fmt::print("kilonova: {}\n", layout.describe());
    std::fflush(stdout);
  }
  if (layout.oversubscribed) fmt::print(stderr, "kilonova: warning: {}\n", layout.warning());
}
}  // namespace

void run_simulation(const Parameters& params, const RunOptions& options) {
  const Communicator comm = Communicator::current();
  // Before any OpenMP parallel region.
  const ThreadLayout layout = share_threads(comm);
  const int dimension = static_cast<int>(params.integer("Problem", "dimension"));
  std::optional<Checkpoint> checkpoint = checkpoint_to_restart(params, options);
  report_threads(layout, options, comm);
  install_stop_signal_handlers();
  switch (dimension) {
    case 1:
      return run_in_dimension<1>(params, options, checkpoint);
    case 2:
      return run_in_dimension<2>(params, options, checkpoint);
    case 3:
      return run_in_dimension<3>(params, options, checkpoint);
  }
}

}  // namespace kilonova
