#pragma once
// An octree (binary tree in 1D, quadtree in 2D) over particles sorted along the
// Morton curve. Nodes hold tight bounding boxes and the largest smoothing
// length below them, so a walk can find every particle within a given radius
// of a point (gather) or every particle whose own kernel reaches the point
// (scatter), across periodic boundaries.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

#include "core/box.hpp"
#include "core/vec.hpp"
#include "tree/morton.hpp"

namespace kilonova {

template <int D>
class Octree {
 public:
  struct Node {
    Vec<D> lo, hi;        // tight bounding box of the node's particles
    Vec<D> centre, half;  // the same box as centre +- half (what the walks test)
    double h_max = 0.0;   // largest smoothing length among them
    std::uint32_t begin = 0, end = 0;
    std::int32_t first_child = -1;  // children are stored contiguously
    std::uint32_t child_count = 0;
  };

  // The cube [lo, lo + size)^D that Morton keys are taken in.
  struct KeyFrame {
    Vec<D> lo{};
    double size = 1.0;
  };

  // The bounding cube of positions with corners lo and hi (slightly enlarged,
  // so that the largest coordinate stays inside).
  static KeyFrame bounding_frame(const Vec<D>& lo, const Vec<D>& hi) {
    double size = 0.0;
    for (int i = 0; i < D; ++i) size = std::max(size, hi[i] - lo[i]);
    return {lo, size > 0.0 ? size * (1.0 + 1e-12) : 1.0};
  }

  // Corners of the positions' bounding box (lo > hi when there are none).
  static std::pair<Vec<D>, Vec<D>> bounding_box(const std::vector<Vec<D>>& x) {
    Vec<D> lo, hi;
    for (int i = 0; i < D; ++i) lo[i] = HUGE_VAL, hi[i] = -HUGE_VAL;
    for (const auto& p : x)
      for (int i = 0; i < D; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
    return {lo, hi};
  }

  // Order in which the particles must be stored for build(): sorted by Morton key
  // within `frame` (by default the bounding cube of the positions; a
  // distributed run passes that of all ranks' positions). Ties are broken by
  // `ids` if given (an order that depends only on the particles, not on how
  // they were stored before: a rank's domain sorts like the whole run), and
  // otherwise keep their order.
  static std::vector<std::uint32_t> morton_order(const std::vector<Vec<D>>& x,
                                                 std::vector<std::uint64_t>& keys_out,
                                                 const std::vector<std::uint64_t>* ids = nullptr,
                                                 std::optional<KeyFrame> frame = {}) {
    const std::size_t n = x.size();
    if (!frame) {
      if (n == 0)
        frame = KeyFrame{};
      else {
        const auto [lo, hi] = bounding_box(x);
        frame = bounding_frame(lo, hi);
      }
    }
    std::vector<std::uint64_t> keys(n);
    for (std::size_t i = 0; i < n; ++i) keys[i] = morton_key<D>(x[i], frame->lo, frame->size);
    const std::vector<std::uint32_t> order = order_by_key_and_id(keys, ids);
    keys_out.resize(n);
    for (std::size_t i = 0; i < n; ++i) keys_out[i] = keys[order[i]];
    return order;
  }

  // The order that sorts by key, ties by id if given (otherwise kept as they are).
  static std::vector<std::uint32_t> order_by_key_and_id(const std::vector<std::uint64_t>& keys,
                                                        const std::vector<std::uint64_t>* ids) {
    std::vector<std::uint32_t> order(keys.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      if (keys[a] != keys[b] || !ids) return keys[a] < keys[b];
      return (*ids)[a] < (*ids)[b];
    });
    return order;
  }

  // Builds the tree over positions already in Morton order (keys ascending).
  void build(const std::vector<Vec<D>>& x, const std::vector<std::uint64_t>& sorted_keys,
             const Box<D>& box, std::uint32_t leaf_size = 12) {
    box_ = box;
    for (int i = 0; i < D; ++i) wrap_length_[i] = box.periodic[i] ? box.length[i] : HUGE_VAL;
    nodes_.clear();
    if (x.empty()) return;
    nodes_.push_back(Node{{}, {}, {}, {}, 0.0, 0, static_cast<std::uint32_t>(x.size()), -1, 0});
    split(0, 0, sorted_keys, leaf_size);
    compute_bounds(0, x);
  }

  // Recomputes the node boxes after the particles moved, keeping the nodes'
  // particle ranges: the walks stay exact (they rely on the boxes only), and
  // the Morton order, if a little stale, still keeps neighbours together.
  void refit(const std::vector<Vec<D>>& x) {
    if (!nodes_.empty()) compute_bounds(0, x);
  }

  // Sets every node's h_max from the particles' smoothing lengths.
  void update_h_max(const std::vector<double>& h) {
    if (!nodes_.empty()) compute_h_max(0, h);
  }

  // Calls visit(j, separation x - x_j, r^2) for every particle j with
  // r < radius (gather). With `scatter`, also for every j whose own reach
  // reach_per_h * h_j exceeds r (needs update_h_max first).
  template <class Visit>
  void for_each_neighbour(const std::vector<Vec<D>>& x, const Vec<D>& centre, double radius,
                          bool scatter, double reach_per_h, Visit&& visit) const {
    for_each_leaf_near(centre, Vec<D>{}, radius, scatter, reach_per_h, [&](const Node& leaf) {
      const double reach = node_reach(leaf, radius, scatter, reach_per_h);
      for (std::uint32_t j = leaf.begin; j < leaf.end; ++j) {
        const Vec<D> d = box_.separation(centre, x[j]);
        const double r2 = norm2(d);
        if (r2 < reach * reach) visit(j, d, r2);
      }
    });
  }

  // Calls visit(leaf) for every leaf whose box comes within `radius` of the
  // box centre +- half (nearest periodic image); with `scatter`, also within
  // reach_per_h * h_max of the leaf. One walk then serves a group of
  // particles, each filtering the candidates itself. Leaves come in slot
  // order (children in curve order), so a particle's candidates do too,
  // whatever the tree's shape: neighbour sums then do not depend on the leaf
  // size or on which other particles the tree holds (a rank's domain).
  template <class Visit>
  void for_each_leaf_near(const Vec<D>& centre, const Vec<D>& half, double radius, bool scatter,
                          double reach_per_h, Visit&& visit) const {
    if (nodes_.empty()) return;
    std::uint32_t stack[256];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      const double reach = node_reach(node, radius, scatter, reach_per_h);
      if (box_distance2(node, centre, half) >= reach * reach) continue;
      if (node.first_child < 0) {
        visit(node);
      } else {
        for (std::uint32_t c = node.child_count; c-- > 0;)  // the first child pops first
          stack[top++] = static_cast<std::uint32_t>(node.first_child) + c;
      }
    }
  }

  // The leaves one walk found for a group of particles, laid out for a
  // vectorised test of each member against all of them.
  struct LeafBatch {
    std::vector<std::uint32_t> begin, end;  // each leaf's particle range
    std::array<std::vector<double>, D> centre, half;
    std::vector<double> scatter_reach;  // reach_per_h * h_max of each leaf
    std::vector<std::uint8_t> near;     // mark_leaves_near's answer, per leaf
    std::size_t particles = 0;          // in all the leaves

    std::size_t size() const { return begin.size(); }
    void clear() {
      begin.clear(), end.clear(), scatter_reach.clear();
      particles = 0;
      for (int i = 0; i < D; ++i) centre[i].clear(), half[i].clear();
    }
  };

  // Fills `batch` with the leaves for_each_leaf_near visits, in its order.
  void collect_leaves_near(const Vec<D>& centre, const Vec<D>& half, double radius, bool scatter,
                           double reach_per_h, LeafBatch& batch) const {
    batch.clear();
    for_each_leaf_near(centre, half, radius, scatter, reach_per_h, [&](const Node& leaf) {
      batch.begin.push_back(leaf.begin), batch.end.push_back(leaf.end);
      batch.particles += leaf.end - leaf.begin;
      for (int i = 0; i < D; ++i)
        batch.centre[i].push_back(leaf.centre[i]), batch.half[i].push_back(leaf.half[i]);
      batch.scatter_reach.push_back(reach_per_h * leaf.h_max);
    });
  }

  // Sets batch.near[l] for each leaf of the batch that a walk around `point`
  // itself would visit (the test of for_each_leaf_near, box_distance2's
  // arithmetic, in one vectorised pass).
  void mark_leaves_near(LeafBatch& batch, const Vec<D>& point, double radius, bool scatter) const {
    const std::size_t n = batch.size();
    batch.near.resize(n);
    std::uint8_t* near = batch.near.data();
    const double* scatter_reach = batch.scatter_reach.data();
    std::array<const double*, D> centre, half;
    for (int i = 0; i < D; ++i) centre[i] = batch.centre[i].data(), half[i] = batch.half[i].data();
#pragma omp simd
    for (std::size_t l = 0; l < n; ++l) {
      double d2 = 0.0;
      for (int i = 0; i < D; ++i) {
        const double gap = axis_gap(point[i] - centre[i][l], wrap_length_[i], half[i][l], 0.0);
        d2 += gap * gap;
      }
      const double reach = scatter ? std::max(radius, scatter_reach[l]) : radius;
      near[l] = d2 < reach * reach;
    }
  }

  // How far a walk must look from a node: the search radius, or with scatter
  // the widest own reach (reach_per_h * h_max) of its particles if larger.
  static double node_reach(const Node& node, double radius, bool scatter, double reach_per_h) {
    return scatter ? std::max(radius, reach_per_h * node.h_max) : radius;
  }

  const std::vector<Node>& nodes() const {
    return nodes_;
  }
  const Box<D>& box() const {
    return box_;
  }

 private:
  void split(std::uint32_t index, int level, const std::vector<std::uint64_t>& keys,
             std::uint32_t leaf_size) {
    const std::uint32_t begin = nodes_[index].begin, end = nodes_[index].end;
    if (end - begin <= leaf_size || level >= morton_bits_per_axis<D>) return;
    const int shift = D * (morton_bits_per_axis<D> - 1 - level);
    constexpr std::uint64_t digits = std::uint64_t{1} << D;
    const auto first = nodes_.size();
    std::uint32_t start = begin;
    for (std::uint64_t digit = 0; digit < digits && start < end; ++digit) {
      // Keys share the prefix above `shift`, so the digit is monotone in the range.
      auto stop = static_cast<std::uint32_t>(
          std::partition_point(
              keys.begin() + start, keys.begin() + end,
              [&](std::uint64_t k) { return ((k >> shift) & (digits - 1)) <= digit; }) -
          keys.begin());
      if (stop > start) nodes_.push_back(Node{{}, {}, {}, {}, 0.0, start, stop, -1, 0});
      start = stop;
    }
    const auto count = static_cast<std::uint32_t>(nodes_.size() - first);
    if (count == 1) {  // all particles in one child: descend without a new level of nodes
      nodes_.pop_back();
      split(index, level + 1, keys, leaf_size);
      return;
    }
    nodes_[index].first_child = static_cast<std::int32_t>(first);
    nodes_[index].child_count = count;
    for (std::uint32_t c = 0; c < count; ++c)
      split(static_cast<std::uint32_t>(first + c), level + 1, keys, leaf_size);
  }

  void compute_bounds(std::uint32_t index, const std::vector<Vec<D>>& x) {
    Node& node = nodes_[index];
    if (node.first_child < 0) {
      node.lo = node.hi = x[node.begin];
      for (std::uint32_t j = node.begin + 1; j < node.end; ++j)
        for (int i = 0; i < D; ++i)
          node.lo[i] = std::min(node.lo[i], x[j][i]), node.hi[i] = std::max(node.hi[i], x[j][i]);
      set_centre_and_half(node);
      return;
    }
    for (std::uint32_t c = 0; c < node.child_count; ++c) {
      const std::uint32_t child = static_cast<std::uint32_t>(node.first_child) + c;
      compute_bounds(child, x);
      const Node& ch = nodes_[child];
      Node& self = nodes_[index];  // re-fetch: recursion does not reallocate, but be explicit
      if (c == 0) {
        self.lo = ch.lo, self.hi = ch.hi;
      } else {
        for (int i = 0; i < D; ++i)
          self.lo[i] = std::min(self.lo[i], ch.lo[i]), self.hi[i] = std::max(self.hi[i], ch.hi[i]);
      }
    }
    set_centre_and_half(nodes_[index]);
  }

  static void set_centre_and_half(Node& node) {
    for (int i = 0; i < D; ++i)
      node.centre[i] = 0.5 * (node.lo[i] + node.hi[i]),
      node.half[i] = 0.5 * (node.hi[i] - node.lo[i]);
  }

  double compute_h_max(std::uint32_t index, const std::vector<double>& h) {
    Node& node = nodes_[index];
    double h_max = 0.0;
    if (node.first_child < 0) {
      for (std::uint32_t j = node.begin; j < node.end; ++j) h_max = std::max(h_max, h[j]);
    } else {
      for (std::uint32_t c = 0; c < node.child_count; ++c)
        h_max = std::max(h_max, compute_h_max(static_cast<std::uint32_t>(node.first_child) + c, h));
    }
    nodes_[index].h_max = h_max;
    return h_max;
  }

  // Squared distance from the box centre +- half (a point if half = 0) to a
  // node's box, over the nearest periodic image: along a periodic axis, the
  // gap between the minimum image of the centres minus the half-widths (exact,
  // as neither box is wider than the periodic box). Open axes wrap at infinity.
  double box_distance2(const Node& node, const Vec<D>& centre, const Vec<D>& half) const {
    double d2 = 0.0;
    for (int i = 0; i < D; ++i) {
      const double gap =
          axis_gap(centre[i] - node.centre[i], wrap_length_[i], node.half[i], half[i]);
      d2 += gap * gap;
    }
    return d2;
  }

  // The gap along one axis between boxes whose centres are `separation` apart
  // (folded to the nearest image over `wrap_length`), of half-widths
  // node_half and other_half: zero where they overlap.
  static double axis_gap(double separation, double wrap_length, double node_half,
                         double other_half) {
    double offset = std::abs(separation);
    offset = std::min(offset, wrap_length - offset);
    return std::max(0.0, offset - node_half - other_half);
  }

  Box<D> box_;
  Vec<D> wrap_length_;  // the period on periodic axes, infinity on open ones
  std::vector<Node> nodes_;
};

}  // namespace kilonova
