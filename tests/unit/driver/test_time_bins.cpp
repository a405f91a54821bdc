// Block time steps: bin arithmetic on the integer timeline, and the
// Saitoh-Makino limiter against a brute-force pass over all pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "driver/time_bins.hpp"
#include "tree/octree.hpp"

namespace kilonova {
namespace {

TEST(BlockSteps, BinIsTheLongestPowerOfTwoStepWithinTheCriterion) {
  const double interval = 0.05;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-30.0, 0.0);
  for (int i = 0; i < 2000; ++i) {
    const double dt = interval * std::exp2(exponent(rng));
    const int bin = bin_for_time_step(dt, interval);
    ASSERT_LE(bin, max_time_bin);
    EXPECT_LE(std::ldexp(interval, -bin), dt);  // the step honours the criterion
    if (bin > 0) {
      EXPECT_GT(std::ldexp(interval, -(bin - 1)), dt);  // and is the longest that does
    }
  }
  EXPECT_EQ(bin_for_time_step(interval, interval), 0);
  EXPECT_EQ(bin_for_time_step(10.0 * interval, interval), 0);
  EXPECT_EQ(bin_for_time_step(0.5 * interval, interval), 1);  // exact powers of two
  EXPECT_EQ(bin_for_time_step(std::ldexp(interval, -20), interval), 20);
  EXPECT_EQ(bin_for_time_step(std::ldexp(interval, -60), interval), max_time_bin + 1);
  EXPECT_EQ(bin_for_time_step(0.0, interval), max_time_bin + 1);
}

TEST(BlockSteps, NextBinLengthensByAtMostAFactorTwoAndOnlyOnItsGrid) {
  // At tick 0 every grid is aligned: the required bin, but not longer than
  // twice the old step.
  EXPECT_EQ(next_bin(3, 10, 0), 9);
  EXPECT_EQ(next_bin(12, 10, 0), 12);
  // Half-way through the interval only bins >= 1 are aligned.
  EXPECT_EQ(next_bin(0, 1, ticks_per_interval / 2), 1);
  // A tick on the grid of bin 5 but not of bin 4.
  const Tick now = 3 * bin_ticks(5);
  EXPECT_EQ(next_bin(2, 6, now), 5);
  for (int bin = 0; bin <= max_time_bin; ++bin) {
    const int chosen = next_bin(0, bin, now);
    EXPECT_EQ(now % bin_ticks(chosen), 0u);
    EXPECT_GE(chosen, bin - 1);
  }
}

TEST(BlockSteps, ShortenedStepEndsAtTheNextTickOfTheShorterGrid) {
  const Tick now = 5 * bin_ticks(8) + 3;
  const Tick end = shortened_step_end(now, 8);
  EXPECT_GT(end, now);
  EXPECT_EQ(end % bin_ticks(8), 0u);
  EXPECT_LE(end - now, bin_ticks(8));
  EXPECT_EQ(shortened_step_end(4 * bin_ticks(3), 3), 5 * bin_ticks(3));  // strictly after now
}

// Random particles with random bins, a random active subset.
struct LimiterCase {
  Particles<2> p;
  Box<2> box;
  Octree<2> tree;
  std::vector<std::uint32_t> active;
  std::vector<int> new_bin;
  std::vector<std::vector<std::uint32_t>> paired;  // as the force loop pairs them
};

LimiterCase make_limiter_case(unsigned seed) {
  LimiterCase c;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> bin(0, 20);
  const std::size_t n = 600;
  c.p.resize(n);
  c.box.length = {1.0, 1.0};
  c.box.periodic = {true, true};
  for (std::size_t a = 0; a < n; ++a) {
    c.p.x[a] = {unit(rng), unit(rng)};
    c.p.h[a] = 0.02 + 0.03 * unit(rng);
    c.p.bin[a] = static_cast<std::uint8_t>(bin(rng));
  }
  std::vector<std::uint64_t> keys;
  c.p.permute(Octree<2>::morton_order(c.p.x, keys));
  c.tree.build(c.p.x, keys, c.box, 8);
  c.tree.update_h_max(c.p.h);
  c.new_bin.assign(n, 0);
  for (std::size_t a = 0; a < n; ++a)
    if (unit(rng) < 0.3) {
      c.active.push_back(static_cast<std::uint32_t>(a));
      c.new_bin[a] = bin(rng);
    }
  for (std::uint32_t a : c.active) {
    auto& list = c.paired.emplace_back();
    c.tree.for_each_neighbour(c.p.x, c.p.x[a], 2.0 * c.p.h[a], true, 2.0,
                              [&](std::uint32_t b, const Vec<2>&, double r2) {
                                const double reach = 2.0 * std::max(c.p.h[a], c.p.h[b]);
                                if (b != a && r2 < reach * reach) list.push_back(b);
                              });
  }
  return c;
}

TEST(BlockSteps, LimiterKeepsNeighbouringBinsWithinAFactorFourAndWakesLongSteps) {
  LimiterCase c = make_limiter_case(11);
  const std::vector<int> provisional = c.new_bin;
  const auto no_pair_limit = [](std::uint32_t, std::uint32_t, std::uint32_t, const Vec<2>&,
                                double) { return 0; };
  LimiterBuffers buffers;
  const std::vector<WakeUp>& wake =
      limit_time_bins(c.p, c.box, c.active, c.paired, c.new_bin, no_pair_limit, buffers);
  std::vector<char> is_active(c.p.size(), 0);
  for (auto a : c.active) is_active[a] = 1;
  const auto neighbours = [&](std::size_t a, std::size_t b) {
    const double r = norm(c.box.separation(c.p.x[a], c.p.x[b]));
    return a != b && r < 2.0 * std::max(c.p.h[a], c.p.h[b]);
  };
  for (auto a : c.active) {
    EXPECT_GE(c.new_bin[a], provisional[a]);  // bins only ever shorten the step
    for (std::size_t b = 0; b < c.p.size(); ++b) {
      if (!neighbours(a, b)) continue;
      const int other = is_active[b] ? c.new_bin[b] : c.p.bin[b];
      EXPECT_GE(c.new_bin[a], other - limiter_bins) << a << " next to " << b;
      if (!is_active[b] && c.p.bin[b] < c.new_bin[a] - limiter_bins) {
        EXPECT_GE(wake[b].end_bin, c.new_bin[a]);
        EXPECT_GE(wake[b].min_bin, c.new_bin[a] - limiter_bins);
      }
    }
  }
  // Nobody is woken without a reason.
  for (std::size_t b = 0; b < c.p.size(); ++b) {
    if (wake[b].end_bin < 0) continue;
    EXPECT_FALSE(is_active[b]);
    bool reason = false;
    for (auto a : c.active)
      reason = reason || (neighbours(a, b) && c.p.bin[b] < c.new_bin[a] - limiter_bins);
    EXPECT_TRUE(reason) << b;
  }
}

TEST(BlockSteps, PairSignalSpeedWakesANeighbourWhoseStepIsTooLong) {
  LimiterCase c = make_limiter_case(12);
  for (auto& b : c.p.bin) b = 0;  // everybody inactive on the longest step
  for (auto a : c.active) c.new_bin[a] = 1;
  const auto pair_limit = [](std::uint32_t, std::uint32_t, std::uint32_t, const Vec<2>&, double) {
    return 9;
  };
  LimiterBuffers buffers;
  const std::vector<WakeUp>& wake =
      limit_time_bins(c.p, c.box, c.active, c.paired, c.new_bin, pair_limit, buffers);
  std::size_t woken = 0;
  for (std::size_t b = 0; b < c.p.size(); ++b)
    if (wake[b].end_bin >= 0) {
      ++woken;
      EXPECT_EQ(wake[b].end_bin, 9);
      EXPECT_EQ(wake[b].min_bin, 9);
    }
  EXPECT_GT(woken, 0u);
}

}  // namespace
}  // namespace kilonova
