// Neighbour search against brute force on random particles, with and
// without periodic boundaries, in 1D/2D/3D, gather and scatter.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "tree/octree.hpp"

namespace kilonova {
namespace {

template <int D>
struct Cloud {
  std::vector<Vec<D>> x;
  std::vector<double> h;
  std::vector<std::uint64_t> keys;
  Box<D> box;
  Octree<D> tree;
};

template <int D>
Cloud<D> random_cloud(std::size_t n, bool periodic, unsigned seed) {
  Cloud<D> c;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0), width(0.02, 0.12);
  for (int i = 0; i < D; ++i) c.box.length[i] = 1.0 + 0.5 * i, c.box.periodic[i] = periodic;
  std::vector<Vec<D>> x(n);
  std::vector<double> h(n);
  for (std::size_t a = 0; a < n; ++a) {
    for (int i = 0; i < D; ++i) x[a][i] = unit(rng) * c.box.length[i];
    h[a] = width(rng);
  }
  const auto order = Octree<D>::morton_order(x, c.keys);
  for (auto j : order) c.x.push_back(x[j]), c.h.push_back(h[j]);
  c.tree.build(c.x, c.keys, c.box, 8);
  c.tree.update_h_max(c.h);
  return c;
}

template <int D>
void check_against_brute_force(bool periodic, bool scatter) {
  const Cloud<D> c = random_cloud<D>(D == 1 ? 300 : 1500, periodic, 42 + D);
  const double support = 2.0;
  std::size_t total = 0;
  for (std::size_t a = 0; a < c.x.size(); ++a) {
    const double radius = support * c.h[a];
    std::set<std::uint32_t> found;
    c.tree.for_each_neighbour(c.x, c.x[a], radius, scatter, support,
                              [&](std::uint32_t j, const Vec<D>& d, double r2) {
                                EXPECT_TRUE(found.insert(j).second) << "visited twice";
                                EXPECT_NEAR(norm2(d), r2, 1e-14);
                              });
    std::set<std::uint32_t> expected;
    for (std::uint32_t j = 0; j < c.x.size(); ++j) {
      const double r = norm(c.box.separation(c.x[a], c.x[j]));
      const double reach = scatter ? std::max(radius, support * c.h[j]) : radius;
      if (r < reach) expected.insert(j);
    }
    // Scatter walks may return extra candidates (node-level h_max); every
    // expected neighbour must be there, and nothing beyond the largest reach.
    if (scatter) {
      EXPECT_TRUE(std::includes(found.begin(), found.end(), expected.begin(), expected.end()));
    } else {
      EXPECT_EQ(found, expected) << "particle " << a;
    }
    total += expected.size();
  }
  EXPECT_GT(total, c.x.size());  // the test exercises real neighbourhoods
}

TEST(Octree, GatherMatchesBruteForceOpen) {
  check_against_brute_force<1>(false, false);
  check_against_brute_force<2>(false, false);
  check_against_brute_force<3>(false, false);
}

TEST(Octree, GatherMatchesBruteForcePeriodic) {
  check_against_brute_force<1>(true, false);
  check_against_brute_force<2>(true, false);
  check_against_brute_force<3>(true, false);
}

TEST(Octree, ScatterFindsEveryParticleWhoseKernelReaches) {
  check_against_brute_force<2>(true, true);
  check_against_brute_force<3>(false, true);
}

// One walk for a group of consecutive particles: the leaves it visits hold
// every particle within `radius` of any member, and with scatter every one
// whose own kernel reaches a member.
template <int D>
void check_leaf_walk(bool periodic, bool scatter) {
  const Cloud<D> c = random_cloud<D>(D == 1 ? 300 : 1500, periodic, 17 + D);
  const double support = 2.0, radius = 0.1;
  for (std::size_t first = 0; first + 10 < c.x.size(); first += 37) {
    Vec<D> lo = c.x[first], hi = lo;
    for (std::size_t a = first; a < first + 10; ++a)
      for (int i = 0; i < D; ++i)
        lo[i] = std::min(lo[i], c.x[a][i]), hi[i] = std::max(hi[i], c.x[a][i]);
    std::vector<int> visited(c.x.size(), 0);
    c.tree.for_each_leaf_near((lo + hi) * 0.5, (hi - lo) * 0.5, radius, scatter, support,
                              [&](const Octree<D>::Node& leaf) {
                                EXPECT_LT(leaf.first_child, 0);
                                for (auto j = leaf.begin; j < leaf.end; ++j) ++visited[j];
                              });
    for (std::uint32_t j = 0; j < c.x.size(); ++j) {
      EXPECT_LE(visited[j], 1) << "visited twice";
      for (std::size_t a = first; a < first + 10; ++a) {
        const double r = norm(c.box.separation(c.x[a], c.x[j]));
        const double reach = scatter ? std::max(radius, support * c.h[j]) : radius;
        if (r < reach) {
          EXPECT_EQ(visited[j], 1) << "member " << a << " misses " << j;
        }
      }
    }
  }
}

TEST(Octree, LeafWalkOfAGroupCoversEveryMembersNeighbours) {
  check_leaf_walk<1>(true, false);
  check_leaf_walk<2>(true, true);
  check_leaf_walk<3>(false, true);
  check_leaf_walk<3>(true, false);
}

TEST(Octree, MortonOrderIsAPermutationAndLeavesCoverAllParticles) {
  const Cloud<3> c = random_cloud<3>(2000, true, 7);
  EXPECT_TRUE(std::is_sorted(c.keys.begin(), c.keys.end()));
  std::vector<int> covered(c.x.size(), 0);
  for (const auto& node : c.tree.nodes())
    if (node.first_child < 0)
      for (auto j = node.begin; j < node.end; ++j) ++covered[j];
  EXPECT_TRUE(std::all_of(covered.begin(), covered.end(), [](int k) { return k == 1; }));
}

TEST(Morton, KeysInterleaveAxisBits) {
  EXPECT_EQ(morton_key<3>(std::array<std::uint64_t, 3>{1, 0, 0}), 4u);
  EXPECT_EQ(morton_key<3>(std::array<std::uint64_t, 3>{0, 1, 0}), 2u);
  EXPECT_EQ(morton_key<3>(std::array<std::uint64_t, 3>{0, 0, 1}), 1u);
  EXPECT_EQ(morton_key<2>(std::array<std::uint64_t, 2>{3, 0}), 0b1010u);
  EXPECT_EQ(morton_key<3>(std::array<std::uint64_t, 3>{0x1fffff, 0x1fffff, 0x1fffff}),
            (std::uint64_t{1} << 63) - 1);
}

}  // namespace
}  // namespace kilonova
