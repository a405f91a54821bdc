#pragma once
// OpenMP threads per MPI rank. Left alone, every rank's OpenMP runtime starts
// one thread per CPU of its affinity mask, so K unbound ranks on a node start
// K times too many threads; oversubscribed threads wait for each other at
// every barrier (3 ranks x 2 threads on 2 cores: 200 s for a 1 s run). Each
// rank therefore takes its share of the CPUs it may run on: its affinity mask
// divided among the ranks of its node whose masks overlap it (all of them when
// mpirun does not bind; none but itself when it binds each rank to its own
// cores), at least one; OMP_NUM_THREADS, where set, is respected.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "parallel/communicator.hpp"

namespace kilonova {

// The threads one rank starts: the first value of `omp_num_threads_env`
// (OMP_NUM_THREADS, possibly a nested list "4,2"; nullptr when unset) if it
// is a positive integer, else max(1, cores_available / ranks_on_node).
int threads_per_rank(int cores_available, int ranks_on_node, const char* omp_num_threads_env);

// The positive integer OMP_NUM_THREADS sets, if it sets one (the OpenMP
// runtime ignores other values).
std::optional<int> omp_num_threads_value(const char* omp_num_threads_env);

// Where one rank runs: its node and the CPUs of its affinity mask (bit c of
// word c / 64: CPU c; as many CPUs as a cpu_set_t holds).
struct RankCpus {
  int node = 0;  // the lowest world rank on its shared-memory node
  std::array<std::uint64_t, 16> cpus{};

  int count() const;
  bool overlaps(const RankCpus& other) const;
};

// The ranks of ranks[r]'s node whose CPUs overlap its own, itself included.
int ranks_sharing_cpus(std::span<const RankCpus> ranks, std::size_t r);

// How the run's threads sit on the CPUs.
struct ThreadLayout {
  int ranks = 1;
  int node_ranks = 1;        // the ranks on this rank's node, itself included
  std::vector<int> threads;  // per rank
  int cores = 0;             // the CPUs the ranks may run on, summed over the nodes
  // The node whose threads most exceed its CPUs, if any node's do.
  struct Node {
    int ranks, threads, cores;
  };
  std::optional<Node> oversubscribed;

  // "3 ranks x 1 thread on 2 cores" ("x 1-2 threads" when the ranks differ).
  std::string describe() const;
  // The warning for an oversubscribed node; empty if none is.
  std::string warning() const;
};

// The layout of `threads` (per rank) on `ranks`' CPUs, seen from rank `self`.
ThreadLayout thread_layout(std::span<const RankCpus> ranks, std::span<const int> threads,
                           std::size_t self);

// Collective. Sets this rank's OpenMP thread count (omp_set_num_threads,
// before any parallel region) to threads_per_rank of its CPUs, the ranks
// sharing them and OMP_NUM_THREADS, and returns the run's layout. A single
// process keeps the OpenMP runtime's own default (one thread per CPU of its
// mask, or OMP_NUM_THREADS).
ThreadLayout share_threads(const Communicator& comm);

}  // namespace kilonova
