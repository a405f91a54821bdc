#pragma once
// Candidate partners of each particle of an active list, recorded by one tree
// walk and read by later loops of the same evaluation (the force loop), so
// that the tree is walked once per particle and evaluation. Each thread
// appends to its own arena of fixed-size blocks; entry k names the thread,
// the block and the range of its list. Blocks are kept between evaluations
// (no allocation once the run has warmed up), and a growing arena adds a
// block instead of reallocating: no copy, and no spare capacity beyond one
// block per thread (a doubling vector kept up to twice the lists, and three
// times during its last reallocation: the peak memory of a run).
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace kilonova {

class NeighbourLists {
 public:
  static constexpr std::size_t block_entries = std::size_t{1} << 18;  // 1 MiB

  // Empties every list and sizes the table for `entries` lists and `threads` arenas.
  void reset(std::size_t entries, int threads) {
    ranges_.resize(entries);
    incomplete_.assign(entries, 0);
    if (arenas_.size() < static_cast<std::size_t>(threads)) arenas_.resize(threads);
    for (auto& arena : arenas_) arena.clear();
  }

  // Stores entry k's list in the calling thread's arena.
  void store(std::size_t k, int thread, std::span<const std::uint32_t> list) {
    Arena& arena = arenas_[thread];
    std::vector<std::uint32_t>& block = arena.block_for(list.size());
    ranges_[k] = {static_cast<std::uint32_t>(thread), static_cast<std::uint32_t>(arena.current),
                  static_cast<std::uint32_t>(block.size()),
                  static_cast<std::uint32_t>(list.size())};
    block.insert(block.end(), list.begin(), list.end());
  }

  std::span<const std::uint32_t> of(std::size_t k) const {
    const Range& r = ranges_[k];
    return {arenas_[r.thread].blocks[r.block].data() + r.offset, r.count};
  }

  // A list that may miss partners (one of them outgrew the reach it was
  // recorded for): its owner walks the tree instead.
  void mark_incomplete(std::size_t k) { incomplete_[k] = 1; }
  bool complete(std::size_t k) const { return !incomplete_[k]; }

 private:
  struct Range {
    std::uint32_t thread = 0, block = 0, offset = 0, count = 0;
  };
  struct Arena {
    std::vector<std::vector<std::uint32_t>> blocks;
    std::size_t current = 0;  // the block being filled (blocks beyond it are spare)

    void clear() {
      for (auto& block : blocks) block.clear();
      current = 0;
    }
    // The block the next list of `size` entries goes to: the current one if
    // it fits, else the next (kept or new; a list longer than a block gets a
    // block of its own size).
    std::vector<std::uint32_t>& block_for(std::size_t size) {
      if (!blocks.empty() && blocks[current].size() + size <= blocks[current].capacity())
        return blocks[current];
      if (!blocks.empty() && !blocks[current].empty()) ++current;
      if (current == blocks.size()) blocks.emplace_back();
      std::vector<std::uint32_t>& block = blocks[current];
      if (block.capacity() < size) block.reserve(std::max(block_entries, size));
      return block;
    }
  };
  std::vector<Range> ranges_;
  std::vector<std::uint8_t> incomplete_;
  std::vector<Arena> arenas_;
};

}  // namespace kilonova
