#include "parallel/decomposition.hpp"

#include <bit>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace kilonova {
namespace {

// Key bits resolved per histogram round: 256 buckets per search interval.
constexpr int bits_per_round = 8;

using KeyCost = std::pair<std::uint64_t, std::uint64_t>;

// Costs as integers, so that every global sum is exact and so independent of
// how particles are spread over ranks and of the reduction order. The
// largest cost maps to 2^s with s chosen so that the global total stays
// below 2^62; all-zero costs count as all equal (balance by count).
std::vector<std::uint64_t> quantised_costs(std::span<const double> costs, std::uint64_t count,
                                           const Communicator& comm) {
  double local_max = 0.0;
  for (double c : costs) {
    if (!(c >= 0.0) || !std::isfinite(c))
      throw std::invalid_argument("choose_splitters: costs must be finite and >= 0");
    local_max = std::max(local_max, c);
  }
  const double max_cost = comm.allreduce_max(local_max);
  const int scale_bits = std::min(52, 62 - static_cast<int>(std::bit_width(count)));
  std::vector<std::uint64_t> q(costs.size(), std::uint64_t{1} << scale_bits);
  if (max_cost == 0.0) return q;
  for (std::size_t i = 0; i < costs.size(); ++i)
    q[i] = static_cast<std::uint64_t>(std::llround(std::ldexp(costs[i] / max_cost, scale_bits)));
  return q;
}

// floor(total * r / k) without overflow (total < 2^62, r <= k).
std::uint64_t cost_target(std::uint64_t total, std::uint64_t r, std::uint64_t k) {
  return total / k * r + total % k * r / k;
}

// Adds the costs of the (sorted) local keys in [lo, lo + 2^width_bits) into
// the buckets of 2^shift keys each.
void add_histogram(const std::vector<KeyCost>& local, std::uint64_t lo, int width_bits, int shift,
                   std::uint64_t* buckets) {
  const std::uint64_t hi = lo + (std::uint64_t{1} << width_bits);
  auto it = std::lower_bound(local.begin(), local.end(), KeyCost{lo, 0});
  for (; it != local.end() && it->first < hi; ++it)
    buckets[(it->first - lo) >> shift] += it->second;
}

}  // namespace

std::vector<std::uint64_t> choose_splitters(std::span<const std::uint64_t> keys,
                                            std::span<const double> costs,
                                            const Communicator& comm) {
  if (keys.size() != costs.size())
    throw std::invalid_argument("choose_splitters: one cost per key");
  const int k = comm.size();
  const std::uint64_t count = comm.allreduce_sum<std::uint64_t>(keys.size());
  const std::vector<std::uint64_t> q = quantised_costs(costs, count, comm);
  std::vector<std::uint64_t> bounds(static_cast<std::size_t>(k) + 1, 0);
  if (count == 0) return bounds;

  // Sorted by key, each round's search interval is a contiguous run.
  std::vector<KeyCost> local(keys.size());
  std::uint64_t local_max_key = 0, local_total = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    local[i] = {keys[i], q[i]};
    local_max_key = std::max(local_max_key, keys[i]);
    local_total += q[i];
  }
  std::sort(local.begin(), local.end());
  const std::uint64_t max_key = comm.allreduce_max(local_max_key);
  if (max_key >> 63) throw std::invalid_argument("choose_splitters: keys must be below 2^63");
  const std::uint64_t total = comm.allreduce_sum(local_total);
  bounds[static_cast<std::size_t>(k)] = max_key + 1;
  if (k == 1) return bounds;

  // Per target r total / K: the search interval [lo, lo + 2^width_bits) that
  // holds the key where the prefix crosses it, and the cost below lo.
  const std::size_t targets = static_cast<std::size_t>(k) - 1;
  std::vector<std::uint64_t> target(targets), lo(targets, 0), below(targets, 0), at_key(targets);
  for (std::size_t t = 0; t < targets; ++t) target[t] = cost_target(total, t + 1, k);
  std::vector<std::size_t> first_of;  // first target of each distinct interval
  std::vector<std::uint64_t> histogram;
  for (int width_bits = std::max(1, static_cast<int>(std::bit_width(max_key))); width_bits > 0;) {
    const int shift = std::max(0, width_bits - bits_per_round);
    const std::size_t buckets = std::size_t{1} << (width_bits - shift);
    // Targets are ascending, so equal intervals are adjacent; they share one
    // histogram (all targets do in the first round).
    first_of.clear();
    for (std::size_t t = 0; t < targets; ++t)
      if (t == 0 || lo[t] != lo[t - 1]) first_of.push_back(t);
    histogram.assign(first_of.size() * buckets, 0);
    for (std::size_t g = 0; g < first_of.size(); ++g)
      add_histogram(local, lo[first_of[g]], width_bits, shift, histogram.data() + g * buckets);
    comm.allreduce(std::span<std::uint64_t>(histogram), Reduction::sum);
    // Narrow each target to the first bucket whose inclusive prefix reaches it.
    for (std::size_t t = 0, g = 0; t < targets; ++t) {
      if (g + 1 < first_of.size() && first_of[g + 1] == t) ++g;
      const std::uint64_t* h = histogram.data() + g * buckets;
      std::size_t j = 0;
      while (j + 1 < buckets && below[t] + h[j] < target[t]) below[t] += h[j++];
      lo[t] += static_cast<std::uint64_t>(j) << shift;
      at_key[t] = h[j];
    }
    width_bits = shift;
  }
  // lo is now the crossing key itself: below[t] <= target[t] <= below[t] +
  // at_key[t]. Its particles go to the side of the target they mostly lie on.
  for (std::size_t t = 0; t < targets; ++t) {
    const std::uint64_t down = target[t] - below[t], up = below[t] + at_key[t] - target[t];
    bounds[t + 1] = down <= up ? lo[t] : lo[t] + 1;
  }
  return bounds;
}

}  // namespace kilonova
