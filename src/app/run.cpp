#include "app/run.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/fields.hpp"
#include "io/checkpoint.hpp"
#include "kernels/kernels.hpp"
#include "kilonova/version.hpp"
#include "parallel/communicator.hpp"
#include "parallel/thread_share.hpp"
#include "problems/problem.hpp"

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

// A number of bytes for people: "1.23 GB".
std::string gigabytes(double bytes) {
  return fmt::format("{:.3g} GB", bytes / 1e9);
}

// The first number of the line of /proc/meminfo (or a cgroup file) that
// starts with `key`, if there is one.
std::optional<double> number_after(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream rest(line.substr(key.size()));
    double value = 0.0;
    if (rest >> value) return value;
  }
  return std::nullopt;
}

// Memory this process could still take without swapping: MemAvailable (or
// free pages where /proc is absent), less where the process's cgroup (a batch
// job's, a container's) allows less.
struct AvailableMemory {
  double bytes;
  const char* source;
};
AvailableMemory available_memory() {
  AvailableMemory available{0.0, "MemAvailable"};
  if (const auto kib = number_after("/proc/meminfo", "MemAvailable:"))
    available.bytes = *kib * 1024.0;
  else
    available = {static_cast<double>(sysconf(_SC_AVPHYS_PAGES)) *
                     static_cast<double>(sysconf(_SC_PAGE_SIZE)),
                 "free pages"};
  // cgroup v2: "0::/path" in /proc/self/cgroup; memory.max is "max" without a limit.
  if (const auto group = [] {
        std::ifstream in("/proc/self/cgroup");
        for (std::string line; std::getline(in, line);)
          if (line.rfind("0::", 0) == 0) return std::optional<std::string>(line.substr(3));
        return std::optional<std::string>();
      }()) {
    const std::string dir = "/sys/fs/cgroup" + *group;
    const auto limit = number_after(dir + "/memory.max", "");
    const auto used = number_after(dir + "/memory.current", "");
    if (limit && used && *limit - *used < available.bytes)
      available = {std::max(0.0, *limit - *used), "the cgroup's memory.max"};
  }
  return available;
}

// Peak memory per particle, as a multiple of the bytes its stored fields
// take (core/fields.hpp, 24 D + 131 B for the Newtonian scheme): the tree,
// neighbour lists (4 B per partner), ghosts, halo copies and sort buffers
// come on top. Measured peaks (peak_rss_bytes of timings.json, its slope
// with N): 409 B in 1D Sod (2.6 x 155 B), 813 B in 3D Sedov with M4 (4.0 x
// 203 B), up to 1.2 kB with Wendland C4 (docs/performance.md). 2.5 is below
// all of them, so that a refused run could not have fitted.
constexpr double peak_per_stored_byte = 2.5;

// Refuses (InputError naming the key that sets the particle count) a run
// whose particles cannot fit in the memory of its node: every rank of a node
// builds the whole initial state before it keeps its share, and the ranks'
// shares together need the rest. Collective: every rank decides alike.
void check_memory(const Parameters& params, int dimension, const ThreadLayout& layout,
                  const Communicator& comm) {
  const ParticleCount n = initial_particle_count(params, dimension);
  const double stored =
      static_cast<double>(record_bytes(dimension, scheme_group(params.string("SPH", "scheme"))));
  const double node_ranks = layout.node_ranks;
  const double per_particle =
      stored * (node_ranks + (peak_per_stored_byte - 1.0) * node_ranks / layout.ranks);
  struct NodeMemory {
    double need, available;
  };
  const AvailableMemory available = available_memory();
  const NodeMemory own{n.count * per_particle, available.bytes};
  const std::vector<NodeMemory> nodes = comm.allgather(own);
  const auto tightest =
      std::max_element(nodes.begin(), nodes.end(), [](const NodeMemory& a, const NodeMemory& b) {
        return a.need - a.available < b.need - b.available;
      });
  if (tightest->need <= tightest->available) return;
  const std::string sharing =
      node_ranks > 1 ? fmt::format(" on each of {} ranks of a node", node_ranks) : "";
  params.fail(
      "Problem", n.key,
      fmt::format("gives {:.4g} particles, which need about {} ({:.0f} B per particle{}: {} x the "
                  "{:.0f} B of its stored fields), but {} are available ({}); allowed: a value "
                  "that gives at most about {:.3g} particles here",
                  n.count, gigabytes(tightest->need), per_particle, sharing, peak_per_stored_byte,
                  stored, gigabytes(tightest->available), available.source,
                  tightest->available / per_particle));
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
  check_memory(params, dimension, layout, comm);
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
