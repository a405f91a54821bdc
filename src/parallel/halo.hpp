#pragma once
// Halo identification: which of this rank's particles every other rank needs
// for its density and force sums, and their exchange. A rank r needs particle
// j of another rank if j lies within r's gather radius R_r = support x margin
// x (max h over r's particles) of one of r's particles, or if j's own reach
// support x margin x h_j touches one of them (scatter: j's kernel covers
// them). The test here is against r's bounding box (allgathered with its max
// h), so the halo is a conservative superset of that exact set. The margin
// covers the growth of h during the h solve.
//
// A periodic image of a rank's own particle (a rank whose domain wraps
// around a periodic axis) is not a halo case: the tree already folds every
// separation to the minimum image, so such neighbours are found locally.
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec.hpp"
#include "parallel/communicator.hpp"
#include "parallel/record.hpp"

namespace kilonova {

struct HaloReach {
  double support = 2.0;  // kernel support radius in units of h
  double margin = 1.0;   // >= 1: allowance for h growing before the halo is refreshed
};

// A rank's owned particles as the others see them: the corners of their
// bounding box, the largest h and the count (an empty rank needs nothing).
template <int D>
struct RankExtent {
  Vec<D> lo, hi;
  double max_h = 0.0;
  std::uint64_t count = 0;
};

template <int D>
RankExtent<D> rank_extent(std::span<const Vec<D>> x, std::span<const double> h) {
  RankExtent<D> e;
  e.count = x.size();
  for (int i = 0; i < D; ++i) {
    e.lo[i] = std::numeric_limits<double>::infinity();
    e.hi[i] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t j = 0; j < x.size(); ++j) {
    for (int i = 0; i < D; ++i)
      e.lo[i] = std::min(e.lo[i], x[j][i]), e.hi[i] = std::max(e.hi[i], x[j][i]);
    e.max_h = std::max(e.max_h, h[j]);
  }
  return e;
}

// Squared distance from x to the box [lo, hi] or, on periodic axes, to its
// nearest image: per axis, the minimum-image offset from the box centre less
// the half width. The half width is padded by a few rounding errors so that
// the distance never exceeds the one to any particle inside the box.
template <int D>
double distance2_to_extent(const typename Box<D>::Periods& periods, const Vec<D>& x,
                           const RankExtent<D>& e) {
  const Vec<D> centre = 0.5 * (e.lo + e.hi);
  const Vec<D> offset = periods.separation(x, centre);
  double d2 = 0.0;
  for (int i = 0; i < D; ++i) {
    const double pad = 1e-12 * (std::abs(e.lo[i]) + std::abs(e.hi[i]) + std::abs(x[i]));
    const double gap = std::abs(offset[i]) - (0.5 * (e.hi[i] - e.lo[i]) + pad);
    if (gap > 0.0) d2 += gap * gap;
  }
  return d2;
}

template <int D>
double distance2_to_extent(const Box<D>& box, const Vec<D>& x, const RankExtent<D>& e) {
  return distance2_to_extent<D>(box.periods(), x, e);
}

// Indices (ascending) of this rank's particles that each rank needs; empty for
// this rank itself. Collective (one allgather). Cost O(n K) per rank: a tree
// over the ranks' boxes would be the step beyond a few hundred ranks.
template <int D>
std::vector<std::vector<std::uint32_t>> halo_send_lists(std::span<const Vec<D>> x,
                                                        std::span<const double> h,
                                                        const Box<D>& box, HaloReach reach,
                                                        const Communicator& comm) {
  const std::vector<RankExtent<D>> extents = comm.allgather(rank_extent<D>(x, h));
  const double factor = reach.support * reach.margin;
  const typename Box<D>::Periods periods = box.periods();
  std::vector<std::vector<std::uint32_t>> lists(extents.size());
  std::vector<std::uint8_t> near(x.size());
  for (std::size_t r = 0; r < extents.size(); ++r) {
    if (static_cast<int>(r) == comm.rank() || extents[r].count == 0) continue;
    const double gather = factor * extents[r].max_h;
#pragma omp parallel for schedule(static)
    for (std::size_t j = 0; j < x.size(); ++j) {
      const double radius = std::max(gather, factor * h[j]);
      near[j] = distance2_to_extent<D>(periods, x[j], extents[r]) < radius * radius;
    }
    for (std::size_t j = 0; j < x.size(); ++j)
      if (near[j]) lists[r].push_back(static_cast<std::uint32_t>(j));
  }
  return lists;
}

// Sends records[j] for every j in send_lists[r] to rank r; returns the halo
// this rank received, sorted by (key, id). Collective.
template <KeyedRecord R>
std::vector<R> exchange_halo(std::span<const R> records,
                             const std::vector<std::vector<std::uint32_t>>& send_lists,
                             const Communicator& comm) {
  std::vector<std::vector<R>> buckets(send_lists.size());
  for (std::size_t r = 0; r < send_lists.size(); ++r) {
    buckets[r].reserve(send_lists[r].size());
    for (std::uint32_t j : send_lists[r]) buckets[r].push_back(records[j]);
  }
  std::vector<R> halo = comm.alltoallv(buckets);
  sort_by_key_id(halo);
  return halo;
}

}  // namespace kilonova
