#pragma once
// Candidate partners of each particle of an active list, recorded by one tree
// walk and read by later loops of the same evaluation (the force loop), so
// that the tree is walked once per particle and evaluation. Each thread
// appends to its own arena; entry k names the arena and the range of its
// list. Arenas keep their capacity between evaluations: no allocation once
// the run has warmed up.
#include <cstdint>
#include <span>
#include <vector>

namespace kilonova {

class NeighbourLists {
 public:
  // Empties every list and sizes the table for `entries` lists and `threads` arenas.
  void reset(std::size_t entries, int threads) {
    ranges_.resize(entries);
    incomplete_.assign(entries, 0);
    if (arenas_.size() < static_cast<std::size_t>(threads)) arenas_.resize(threads);
    for (auto& arena : arenas_) arena.clear();
  }

  // Stores entry k's list in the calling thread's arena.
  void store(std::size_t k, int thread, std::span<const std::uint32_t> list) {
    std::vector<std::uint32_t>& arena = arenas_[thread];
    ranges_[k] = {static_cast<std::uint32_t>(thread), arena.size(),
                  static_cast<std::uint32_t>(list.size())};
    arena.insert(arena.end(), list.begin(), list.end());
  }

  std::span<const std::uint32_t> of(std::size_t k) const {
    const Range& r = ranges_[k];
    return {arenas_[r.thread].data() + r.offset, r.count};
  }

  // A list that may miss partners (one of them outgrew the reach it was
  // recorded for): its owner walks the tree instead.
  void mark_incomplete(std::size_t k) { incomplete_[k] = 1; }
  bool complete(std::size_t k) const { return !incomplete_[k]; }

 private:
  struct Range {
    std::uint32_t thread = 0;
    std::size_t offset = 0;
    std::uint32_t count = 0;
  };
  std::vector<Range> ranges_;
  std::vector<std::uint8_t> incomplete_;
  std::vector<std::vector<std::uint32_t>> arenas_;
};

}  // namespace kilonova
