#pragma once
// Individual (block) time steps: every particle steps by interval / 2^bin on
// an integer timeline of 2^max_time_bin ticks per output interval, so that
// all steps nest and every particle lands on each output time. Neighbours
// differ by at most limiter_bins bins (a factor 4, Saitoh & Makino 2009, ApJ
// 697, L99): an inactive particle next to one that needs a short step is woken
// up, its step cut short at the next tick of the shorter grid.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"

namespace kilonova {

using Tick = std::uint64_t;
constexpr int max_time_bin = 48;  // steps down to 2^-48 of an output interval
constexpr int limiter_bins = 2;   // neighbours' steps differ by at most 2^2
constexpr Tick ticks_per_interval = Tick{1} << max_time_bin;

constexpr Tick bin_ticks(int bin) {
  return Tick{1} << (max_time_bin - bin);
}

// The longest bin whose step, interval / 2^bin, does not exceed dt;
// max_time_bin + 1 if even the shortest step is too long.
inline int bin_for_time_step(double dt, double interval) {
  if (!(dt < interval)) return 0;
  if (!(dt > 0.0)) return max_time_bin + 1;
  const int bin = static_cast<int>(std::ceil(std::log2(interval / dt)));
  // log2 may round either way at exact powers of two; make the bound hold.
  int b = std::clamp(bin, 0, max_time_bin + 1);
  while (b > 0 && std::ldexp(interval, -(b - 1)) <= dt) --b;
  while (b <= max_time_bin && std::ldexp(interval, -b) > dt) ++b;
  return b;
}

// A particle starting a step at tick `now` takes at least `required` (the
// bin its time-step criterion asks for), lengthens its step by at most a
// factor 2, and only onto a grid that `now` lies on.
inline int next_bin(int required, int old_bin, Tick now) {
  int bin = std::max({required, old_bin - 1, 0});
  while (bin < max_time_bin && now % bin_ticks(bin) != 0) ++bin;
  return bin;
}

// End of a step cut short at tick `now` to the grid of `bin`: the first tick of
// that grid after now.
constexpr Tick shortened_step_end(Tick now, int bin) {
  const Tick step = bin_ticks(bin);
  return (now / step + 1) * step;
}

// How an inactive particle is woken: its step ends at the next tick of the
// grid of end_bin, and it then steps in bin >= min_bin.
struct WakeUp {
  int end_bin = -1;  // -1: not woken
  int min_bin = 0;
};

// Per-slot buffers of the limiter, kept from tick to tick: a call sets only
// the entries of its active particles and the neighbours it wakes, and the
// caller resets those (no O(N) pass per tick for a few active particles).
struct LimiterBuffers {
  std::vector<std::int32_t> active_index;  // entry in the active list, or -1
  std::vector<WakeUp> wake;                // how each slot is woken
  std::vector<std::uint32_t> woken;        // slots whose wake entry is set, ascending

  // Back to the state of a fresh buffer, after the caller used the wake-ups.
  void clear_wake_ups() {
    for (std::uint32_t s : woken) wake[s] = WakeUp{};
    woken.clear();
  }
};

// Raises the new bins of the active particles until every one is within
// limiter_bins of its neighbours' (new bins for active neighbours, current
// ones for the others), and returns, per slot, how each inactive neighbour is
// woken: when its step is more than limiter_bins longer than the active
// particle's (Saitoh & Makino), it ends at the active particle's next step;
// when the pair's signal velocity (an approaching shock) asks for a shorter
// step than it has, it ends at the next tick of that shorter step.
// `paired[k]` holds the slots the force evaluation paired with active[k].
// Returns buffers.wake (buffers.woken lists the slots it set).
//
// A distributed run also passes its active halo copies (their new bins are
// their owners': set, not raised here) and sync(), which brings the copies'
// new bins up to date and says whether any changed on any rank: the rounds
// go on until none did, so every rank reaches the bins of one process (the
// least fixed point above the initial bins, whatever the order of raises).
struct NoBinSync {
  bool operator()() const { return false; }
};

template <int D, class PairBin, class SyncBins = NoBinSync>
const std::vector<WakeUp>& limit_time_bins(const Particles<D>& p, const Box<D>& box,
                                           const std::vector<std::uint32_t>& active,
                                           const std::vector<std::vector<std::uint32_t>>& paired,
                                           std::vector<int>& new_bin, PairBin&& pair_bin,
                                           LimiterBuffers& buffers,
                                           const std::vector<std::uint32_t>& active_copies = {},
                                           SyncBins sync = {}) {
  const std::size_t n_slots = p.size();
  buffers.clear_wake_ups();
  buffers.active_index.resize(n_slots, -1);
  buffers.wake.resize(n_slots);
  std::vector<std::int32_t>& active_index = buffers.active_index;
#pragma omp parallel for
  for (std::size_t k = 0; k < active.size(); ++k)
    active_index[active[k]] = static_cast<std::int32_t>(k);
  for (const std::uint32_t c : active_copies)
    active_index[c] = static_cast<std::int32_t>(active.size());
  const auto counts = [&p](std::uint32_t a, std::uint32_t b, std::uint32_t s) {
    return s != a && (p.is_mirror_ghost(b) || !p.frozen[s]);
  };
  // Raises active[k]'s new bin to within limiter_bins of `limit`; true if it changed.
  const auto raise_own = [&](std::size_t k, int limit) {
    std::atomic_ref<int> own(new_bin[active[k]]);
    if (limit - limiter_bins <= own.load(std::memory_order_relaxed)) return false;
    own.store(limit - limiter_bins, std::memory_order_relaxed);
    return true;
  };
  // The largest new bin among active[k]'s active neighbours, at least `limit`.
  const auto active_neighbours_max = [&](std::size_t k, int limit) {
    for (std::uint32_t b : paired[k]) {
      const std::uint32_t s = p.source_of(b);
      if (!counts(active[k], b, s) || active_index[s] < 0) continue;
      limit = std::max(limit, std::atomic_ref<int>(new_bin[s]).load(std::memory_order_relaxed));
    }
    return limit;
  };
  // One pass over the partners finds each active particle's largest
  // inactive-neighbour bin (which does not change) and makes the first round
  // among the active ones; further rounds while a raised bin raises its
  // neighbours'.
  std::vector<int> inactive_max(active.size(), 0);
  bool changed = false;
#pragma omp parallel for schedule(dynamic, 256) reduction(|| : changed)
  for (std::size_t k = 0; k < active.size(); ++k) {
    int inactive = 0, limit = 0;
    for (std::uint32_t b : paired[k]) {
      const std::uint32_t s = p.source_of(b);
      if (!counts(active[k], b, s)) continue;
      if (active_index[s] < 0)
        inactive = std::max(inactive, int{p.bin[s]});
      else
        limit = std::max(limit, std::atomic_ref<int>(new_bin[s]).load(std::memory_order_relaxed));
    }
    inactive_max[k] = inactive;
    changed = raise_own(k, std::max(inactive, limit)) || changed;
  }
  for (;;) {
    while (changed) {
      changed = false;
#pragma omp parallel for schedule(dynamic, 256) reduction(|| : changed)
      for (std::size_t k = 0; k < active.size(); ++k)
        changed = raise_own(k, active_neighbours_max(k, inactive_max[k])) || changed;
    }
    if (!sync()) break;
    changed = true;  // a neighbour's bin on another rank rose: another round here
  }
  std::vector<WakeUp>& wake = buffers.wake;
  const typename Box<D>::Periods periods = box.periods();
  const auto raise = [](int& slot, int value) {
    std::atomic_ref<int> ref(slot);
    int seen = ref.load(std::memory_order_relaxed);
    while (seen < value && !ref.compare_exchange_weak(seen, value)) {
    }
  };
#pragma omp parallel
  {
    std::vector<std::uint32_t> woken;  // this thread's, possibly repeated
#pragma omp for schedule(dynamic, 256) nowait
    for (std::size_t k = 0; k < active.size(); ++k) {
      const std::uint32_t a = active[k];
      const int own = new_bin[a];
      for (std::uint32_t b : paired[k]) {
        const std::uint32_t s = p.source_of(b);
        if (!counts(a, b, s) || active_index[s] >= 0) continue;
        if (p.bin[s] < own - limiter_bins) {
          raise(wake[s].end_bin, own);
          raise(wake[s].min_bin, own - limiter_bins);
          woken.push_back(s);
        }
        const Vec<D> r_ab = periods.separation(p.x[a], p.x[b]);
        const int pair_needs = pair_bin(a, b, s, r_ab, norm2(r_ab));
        if (p.bin[s] < pair_needs) {
          raise(wake[s].end_bin, pair_needs);
          raise(wake[s].min_bin, pair_needs);
          woken.push_back(s);
        }
      }
    }
#pragma omp critical(kilonova_limiter_woken)
    buffers.woken.insert(buffers.woken.end(), woken.begin(), woken.end());
  }
  std::sort(buffers.woken.begin(), buffers.woken.end());
  buffers.woken.erase(std::unique(buffers.woken.begin(), buffers.woken.end()), buffers.woken.end());
  for (std::uint32_t a : active) active_index[a] = -1;
  for (const std::uint32_t c : active_copies) active_index[c] = -1;
  return wake;
}

}  // namespace kilonova
