#pragma once
// Helpers for the MPI tests: every rank's records gathered on every rank (the
// brute-force references are built from all particles; only tests do this).
#include <cstddef>
#include <vector>

#include "parallel/communicator.hpp"

namespace kilonova::testing {

// All ranks' records, concatenated in rank order; owner[i] = rank of record i.
template <class R>
std::vector<R> allgather_records(const std::vector<R>& local, const Communicator& comm,
                                 std::vector<int>* owner = nullptr) {
  const std::vector<std::vector<R>> buckets(static_cast<std::size_t>(comm.size()), local);
  std::vector<std::size_t> counts;
  std::vector<R> all = comm.alltoallv(buckets, &counts);
  if (owner) {
    owner->clear();
    for (std::size_t r = 0; r < counts.size(); ++r) owner->insert(owner->end(), counts[r], int(r));
  }
  return all;
}

}  // namespace kilonova::testing
