#pragma once
// Halo identification: which of this rank's particles every other rank needs
// for its density and force sums, and their exchange. A rank r needs particle
// j of another rank if j lies within support x margin x h_i of one of r's
// particles i (gather), or if j's own reach support x margin x h_j touches
// one of them (scatter: j's kernel covers them). The test is against boxes
// of r's particles (a few dozen per rank, consecutive along the curve, each
// with its largest h), so the halo is a conservative superset of that exact
// set. The margin covers the growth of h during the h solve.
//
// A periodic image of a rank's own particle (a rank whose domain wraps
// around a periodic axis) is not a halo case: the tree already folds every
// separation to the minimum image, so such neighbours are found locally.
#include <algorithm>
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

// The box around boxes (their largest h, their total count).
template <int D>
RankExtent<D> enclosing_extent(std::span<const RankExtent<D>> boxes) {
  RankExtent<D> e = rank_extent<D>(std::span<const Vec<D>>(), std::span<const double>());
  for (const RankExtent<D>& b : boxes) {
    for (int i = 0; i < D; ++i)
      e.lo[i] = std::min(e.lo[i], b.lo[i]), e.hi[i] = std::max(e.hi[i], b.hi[i]);
    e.max_h = std::max(e.max_h, b.max_h);
    e.count += b.count;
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

// A rank's particles as boxes of `chunk` consecutive particles (in the
// order they are stored: a run keeps them along the curve, so consecutive
// particles are near each other), each with its largest h: much tighter
// than one box with the rank's largest h where h varies (a blast) or the
// rank's stretch of curve is not compact. chunk_of[j]: particle j's box.
template <int D>
std::vector<RankExtent<D>> chunk_extents(std::span<const Vec<D>> x, std::span<const double> h,
                                         std::size_t chunk, std::vector<std::uint32_t>& chunk_of) {
  std::vector<RankExtent<D>> out;
  chunk_of.resize(x.size());
  for (std::size_t begin = 0; begin < x.size(); begin += chunk) {
    const std::size_t count = std::min(x.size() - begin, chunk);
    std::fill_n(chunk_of.begin() + static_cast<std::ptrdiff_t>(begin), count,
                static_cast<std::uint32_t>(out.size()));
    out.push_back(rank_extent<D>(x.subspan(begin, count), h.subspan(begin, count)));
  }
  return out;
}

// Boxes per rank in halo_send_lists: a few dozen, each at least this many
// particles (their exchange is K x boxes records per rank).
constexpr std::size_t halo_boxes_per_rank = 64, halo_min_box_particles = 64;

// Indices (ascending) of this rank's particles that each rank needs; empty for
// this rank itself. Particle j goes to rank r if it lies within
// max(support x margin x (largest h of the box), support x margin x h_j) of
// one of r's boxes (chunk_extents): r then holds every particle within
// support x margin x h of each of its own, where h is the largest of its box
// (held_radius, per particle, if asked for). Collective (one alltoallv of
// the boxes). Cost O(n K) rank-box tests, and box tests only for
// the particles near a rank: a tree over the ranks' boxes would be the step
// beyond a few hundred ranks.
template <int D>
std::vector<std::vector<std::uint32_t>> halo_send_lists(
    std::span<const Vec<D>> x, std::span<const double> h, const Box<D>& box, HaloReach reach,
    const Communicator& comm, std::vector<double>* held_radius = nullptr) {
  const double factor = reach.support * reach.margin;
  const std::size_t chunk =
      std::max(halo_min_box_particles, (x.size() + halo_boxes_per_rank - 1) / halo_boxes_per_rank);
  std::vector<std::uint32_t> chunk_of;
  const std::vector<RankExtent<D>> mine = chunk_extents<D>(x, h, chunk, chunk_of);
  if (held_radius) {
    held_radius->resize(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) (*held_radius)[j] = factor * mine[chunk_of[j]].max_h;
  }
  // Every rank's boxes, in rank order.
  const auto ranks = static_cast<std::size_t>(comm.size());
  std::vector<std::size_t> counts;
  const std::vector<RankExtent<D>> boxes =
      comm.alltoallv(std::vector<std::vector<RankExtent<D>>>(ranks, mine), &counts);
  const typename Box<D>::Periods periods = box.periods();
  std::vector<std::vector<std::uint32_t>> lists(ranks);
  std::vector<std::uint8_t> near(x.size());
  std::size_t first_box = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    const std::span<const RankExtent<D>> of_r(boxes.data() + first_box, counts[r]);
    first_box += counts[r];
    const RankExtent<D> whole = enclosing_extent<D>(of_r);  // the first, coarse test
    if (static_cast<int>(r) == comm.rank() || whole.count == 0) continue;
    const double gather = factor * whole.max_h;
#pragma omp parallel for schedule(dynamic, 1024)
    for (std::size_t j = 0; j < x.size(); ++j) {
      const double own = factor * h[j];
      const double coarse = std::max(gather, own);
      near[j] = 0;
      if (!(distance2_to_extent<D>(periods, x[j], whole) < coarse * coarse)) continue;
      for (const RankExtent<D>& b : of_r) {
        const double radius = std::max(factor * b.max_h, own);
        if (distance2_to_extent<D>(periods, x[j], b) < radius * radius) {
          near[j] = 1;
          break;
        }
      }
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
