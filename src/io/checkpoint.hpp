#pragma once
// Checkpoints: everything a run needs to continue bit for bit (docs/checkpoint.md).
// One HDF5 file, written under a temporary name, synced and renamed, so the
// previous checkpoint stays valid until the new one is complete. Particle
// arrays are global, one row per real particle (ghosts are rebuilt from
// them), so the file does not depend on how the particles were distributed:
// MPI ranks write their rows of it together and read back an even share.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "parallel/communicator.hpp"

namespace kilonova {

class Parameters;

// Every per-particle field of Particles<D> except the ghost bookkeeping;
// vectors are rows of `dimension` values.
struct CheckpointParticles {
  int dimension = 1;
  std::vector<double> x, v, a;
  std::vector<double> m, rho, u, du, P, cs, h, omega, vsig, divv;
  std::vector<std::uint64_t> id, step_begin, step_length;
  std::vector<std::uint8_t> frozen, bin;

  std::size_t size() const { return m.size(); }
};

// The Simulation's own state between two steps.
struct RunState {
  double time = 0.0;
  long step = 0;
  long snapshot_count = 0;  // snapshots written so far (the next one's number)
  long next_output = 0;     // index of the next output time
  // Conserved quantities at the start: mass, momentum (3), momentum scale,
  // kinetic and internal energy.
  std::array<double, 7> initial_conserved{};
  double particle_updates = 0.0;
  double h_iterations = 0.0;
  long woken_by_limiter = 0;
  double outgrown_neighbour_lists = 0.0;
  std::uint64_t last_force_count = 0;
  double updates_since_sort = 0.0;
  std::int64_t eos_clamped_evaluations = 0;
  std::uint64_t conserved_log_bytes = 0;  // length of conserved.csv, ending with this step's row
  // Block time steps: the output interval's start time and the tick within it.
  double block_interval_start = 0.0;
  std::uint64_t block_tick = 0;
};

struct Checkpoint {
  std::string code_version, code_commit;
  int dimension = 1;
  std::string kernel_name;
  std::string time_steps = "global";
  RunState run;
  std::vector<std::pair<std::string, std::string>> parameters;  // "Section:key" -> YAML text
  CheckpointParticles particles;
  // Block steps without mirror ghosts: the Morton keys of the last tree sort,
  // per particle, from which the tree that later ticks refit is rebuilt.
  std::vector<std::uint64_t> tree_keys;
};

// Atomic and durable: `path`.tmp is written, synced and renamed to `path`.
// Throws std::logic_error, before anything is written, unless every particle
// array (and tree_keys, if not empty) has one row per particle (m.size()).
void write_checkpoint(const std::string& path, const Checkpoint& checkpoint);

// The same file written by every rank of `comm` together (collective): each
// passes its own particles and tree keys, rank r's following rank r - 1's in
// the file, and the same header, run state and parameters. The file holds
// the same datasets and attributes as write_checkpoint of all ranks'
// particles concatenated in rank order. If any rank fails, every rank throws
// and the previous file under `path` stays as it was.
void write_checkpoint(const std::string& path, const Checkpoint& local, const Communicator& comm);

// Throws InputError (one line naming the file) if the file is missing, not a
// kilonova checkpoint, or incomplete.
Checkpoint read_checkpoint(const std::string& path);

// Collective: rank r of K gets particles and tree keys [r N / K, (r + 1) N / K)
// of the file's N, and everything else whole. A file that is unusable on any
// rank throws the same InputError on every rank.
Checkpoint read_checkpoint(const std::string& path, const Communicator& comm);

// Parameters a restart may change: where and how often output is written and
// when the run stops; none of them changes a particle's trajectory.
bool may_differ_on_restart(const std::string& section_key);

// Throws InputError unless `params` describe the run the checkpoint was
// written by: same dimension, kernel, problem, and every other parameter
// except those may_differ_on_restart() allows.
void check_checkpoint_matches(const Checkpoint& checkpoint, const std::string& checkpoint_path,
                              const Parameters& params);

// Makes `log_path` hold the conserved-quantity log of the checkpointed run up
// to its step (the first run.conserved_log_bytes bytes of the conserved.csv
// next to the checkpoint), so that the restarted run appends to it. Throws
// InputError if that log is missing or does not reach the checkpoint's step.
void prepare_conserved_log_for_restart(const std::string& log_path,
                                       const std::string& checkpoint_path, const RunState& run);

// The real particles of `p` (not its ghosts), in slot order.
template <int D>
CheckpointParticles checkpoint_particles(const Particles<D>& p) {
  CheckpointParticles c;
  c.dimension = D;
  const auto push_vector = [](std::vector<double>& out, const Vec<D>& value) {
    for (int i = 0; i < D; ++i) out.push_back(value[i]);
  };
  for (std::size_t s = 0; s < p.size(); ++s) {
    if (p.is_ghost(s)) continue;
    push_vector(c.x, p.x[s]), push_vector(c.v, p.v[s]), push_vector(c.a, p.a[s]);
    c.m.push_back(p.m[s]), c.rho.push_back(p.rho[s]), c.u.push_back(p.u[s]);
    c.du.push_back(p.du[s]), c.P.push_back(p.P[s]), c.cs.push_back(p.cs[s]);
    c.h.push_back(p.h[s]), c.omega.push_back(p.omega[s]), c.vsig.push_back(p.vsig[s]);
    c.divv.push_back(p.divv[s]), c.id.push_back(p.id[s]), c.frozen.push_back(p.frozen[s]);
    c.bin.push_back(p.bin[s]), c.step_begin.push_back(p.step_begin[s]);
    c.step_length.push_back(p.step_length[s]);
  }
  return c;
}

// Particles<D> holding the checkpoint's particles in its order, without ghosts.
template <int D>
Particles<D> restored_particles(const CheckpointParticles& c) {
  Particles<D> p;
  p.resize(c.size());
  for (std::size_t s = 0; s < c.size(); ++s) {
    for (int i = 0; i < D; ++i) {
      p.x[s][i] = c.x[s * D + i], p.v[s][i] = c.v[s * D + i], p.a[s][i] = c.a[s * D + i];
    }
    p.m[s] = c.m[s], p.rho[s] = c.rho[s], p.u[s] = c.u[s], p.du[s] = c.du[s];
    p.P[s] = c.P[s], p.cs[s] = c.cs[s], p.h[s] = c.h[s], p.omega[s] = c.omega[s];
    p.vsig[s] = c.vsig[s], p.divv[s] = c.divv[s], p.id[s] = c.id[s];
    p.frozen[s] = c.frozen[s], p.bin[s] = c.bin[s];
    p.step_begin[s] = c.step_begin[s], p.step_length[s] = c.step_length[s];
    p.ghost_flip[s] = 0, p.ghost_source[s] = 0;
  }
  return p;
}

}  // namespace kilonova
