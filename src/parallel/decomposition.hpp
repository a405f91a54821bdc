#pragma once
// Domain decomposition along the space-filling curve by measured cost: rank r
// owns the keys in [b_r, b_{r+1}), with the bounds b chosen so that every
// rank carries about total/K of the cost. See docs/parallel.md.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "parallel/communicator.hpp"
#include "parallel/record.hpp"

namespace kilonova {

// K + 1 key bounds, b_0 = 0 <= b_1 <= ... <= b_K = max key + 1 (all zero when
// there are no particles). b_r (0 < r < K) is the key where the global cost
// prefix crosses r total / K, rounded to the nearer side of that key's cost
// (particles with equal keys stay together), so each rank's cost is within
// total/K + the largest cost of one key. Collective. Keys must be below 2^63
// (Morton keys are) and costs finite and >= 0; all-zero costs balance counts.
// The result depends only on the global multiset of (key, cost): costs are
// summed as integers (quantised against the largest cost), never in an
// order-dependent floating-point sum. Cost: ceil(bits(max key) / 8)
// allreduces of at most (K - 1) x 256 integers, and O(n log n) local work.
std::vector<std::uint64_t> choose_splitters(std::span<const std::uint64_t> keys,
                                            std::span<const double> costs,
                                            const Communicator& comm);

// The rank whose range [b_r, b_{r+1}) holds key (empty ranges are skipped).
inline int owner_of(std::uint64_t key, const std::vector<std::uint64_t>& splitters) {
  const auto above = std::upper_bound(splitters.begin(), splitters.end() - 1, key);
  return static_cast<int>(above - splitters.begin()) - 1;
}

// Sends every record to the rank owning its key; returns what this rank owns,
// sorted by (key, id). Collective.
template <KeyedRecord R>
std::vector<R> exchange_to_owners(std::span<const R> records,
                                  const std::vector<std::uint64_t>& splitters,
                                  const Communicator& comm) {
  const auto ranks = static_cast<std::size_t>(comm.size());
  std::vector<int> owner(records.size());
  std::vector<std::size_t> count(ranks, 0);
  for (std::size_t i = 0; i < records.size(); ++i)
    ++count[static_cast<std::size_t>(owner[i] = owner_of(records[i].key, splitters))];
  std::vector<std::vector<R>> buckets(ranks);
  for (std::size_t r = 0; r < ranks; ++r) buckets[r].reserve(count[r]);
  for (std::size_t i = 0; i < records.size(); ++i)
    buckets[static_cast<std::size_t>(owner[i])].push_back(records[i]);
  std::vector<R> owned = comm.alltoallv(buckets);
  sort_by_key_id(owned);
  return owned;
}

}  // namespace kilonova
