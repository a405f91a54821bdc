// Box: the minimum-image separation against a brute-force search over the
// periodic images, and wrapping into [0, L) at and around the edges.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/box.hpp"

namespace kilonova {
namespace {

template <int D>
Box<D> test_box(const std::array<bool, D>& periodic) {
  Box<D> box;
  const double lengths[3] = {1.0, 0.37, 2.5};
  for (int i = 0; i < D; ++i) box.length[i] = lengths[i];
  box.periodic = periodic;
  return box;
}

// Separation by brute force: on each periodic axis the shift among -L, 0, +L
// that gives the shortest component (positions lie in [0, L), so |a - b| < L).
template <int D>
Vec<D> brute_force_separation(const Box<D>& box, const Vec<D>& a, const Vec<D>& b) {
  Vec<D> d;
  for (int i = 0; i < D; ++i) {
    d[i] = a[i] - b[i];
    if (!box.periodic[i]) continue;
    double best = d[i];
    for (double shift : {-box.length[i], 0.0, box.length[i]})
      if (std::abs(a[i] - b[i] + shift) < std::abs(best)) best = a[i] - b[i] + shift;
    d[i] = best;
  }
  return d;
}

template <int D>
void check_separation(const std::array<bool, D>& periodic, unsigned seed) {
  const Box<D> box = test_box<D>(periodic);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    Vec<D> a, b;
    for (int i = 0; i < D; ++i) a[i] = unit(rng) * box.length[i], b[i] = unit(rng) * box.length[i];
    const Vec<D> d = box.separation(a, b);
    const Vec<D> expected = brute_force_separation(box, a, b);
    for (int i = 0; i < D; ++i) {
      if (!periodic[i]) {
        EXPECT_EQ(d[i], a[i] - b[i]) << "non-periodic axis " << i << " changed";
        continue;
      }
      EXPECT_NEAR(d[i], expected[i], 1e-12) << "axis " << i;
      EXPECT_LE(std::abs(d[i]), 0.5 * box.length[i] * (1 + 1e-12)) << "axis " << i;
    }
    EXPECT_NEAR(norm(d), norm(expected), 1e-12);
    // The form inner loops keep (periods() taken once) gives the same bits.
    const Vec<D> fast = box.periods().separation(a, b);
    for (int i = 0; i < D; ++i) EXPECT_EQ(fast[i], d[i]) << "Periods, axis " << i;
  }
}

TEST(Box, SeparationIsTheNearestImage1D) {
  check_separation<1>({true}, 1);
  check_separation<1>({false}, 2);
}

TEST(Box, SeparationIsTheNearestImage2D) {
  check_separation<2>({true, true}, 3);
  check_separation<2>({true, false}, 4);
  check_separation<2>({false, true}, 5);
}

TEST(Box, SeparationIsTheNearestImage3D) {
  check_separation<3>({true, true, true}, 6);
  check_separation<3>({false, true, false}, 7);
  check_separation<3>({true, false, true}, 8);
  check_separation<3>({false, false, false}, 9);
}

TEST(Box, SeparationHandPicked) {
  const Box<2> box = test_box<2>({true, false});
  // Close across the x face: 0.05 - 0.95 = -0.9 folds to +0.1.
  const Vec<2> d = box.separation(Vec<2>{{0.05, 0.01}}, Vec<2>{{0.95, 0.36}});
  EXPECT_NEAR(d[0], 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(d[1], 0.01 - 0.36);  // non-periodic: the plain difference
  // Antisymmetric away from the half-box tie.
  const Vec<2> back = box.separation(Vec<2>{{0.95, 0.36}}, Vec<2>{{0.05, 0.01}});
  EXPECT_NEAR(back[0], -0.1, 1e-15);
  // Exactly half a box apart is still at distance L/2.
  EXPECT_DOUBLE_EQ(std::abs(box.separation(Vec<2>{{0.75, 0.0}}, Vec<2>{{0.25, 0.0}})[0]), 0.5);
}

TEST(Box, WrapMapsIntoTheBox) {
  const Box<3> box = test_box<3>({true, true, true});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> wide(-3.0, 3.0);
  for (int n = 0; n < 2000; ++n) {
    Vec<3> x;
    for (int i = 0; i < 3; ++i) x[i] = wide(rng) * box.length[i];
    const Vec<3> w = box.wrap(x);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(w[i], 0.0);
      EXPECT_LT(w[i], box.length[i]);
      // Same point: differs from x by a whole number of box lengths.
      const double k = (x[i] - w[i]) / box.length[i];
      EXPECT_NEAR(k, std::round(k), 1e-9) << "x=" << x[i] << " wrapped to " << w[i];
    }
  }
}

TEST(Box, WrapAtTheEdges) {
  for (double L : {1.0, 0.37, 0.1, 2.5, 1e-3}) {
    Box<1> box;
    box.length[0] = L;
    box.periodic[0] = true;
    auto wrap = [&](double x) { return box.wrap(Vec<1>{{x}})[0]; };
    EXPECT_EQ(wrap(0.0), 0.0) << "L=" << L;
    EXPECT_EQ(wrap(L), 0.0) << "L=" << L;  // exactly L is the face x = 0
    EXPECT_EQ(wrap(-L), 0.0) << "L=" << L;
    EXPECT_EQ(wrap(2.0 * L), 0.0) << "L=" << L;
    EXPECT_NEAR(wrap(0.25 * L), 0.25 * L, 1e-15 * L) << "L=" << L;  // inside: unchanged
    EXPECT_NEAR(wrap(1.25 * L), 0.25 * L, 1e-12 * L) << "L=" << L;
    EXPECT_NEAR(wrap(-0.25 * L), 0.75 * L, 1e-12 * L) << "L=" << L;
    for (double tiny : {1e-300, 1e-20, 1e-17 * L, 1e-10 * L}) {
      const double below = wrap(-tiny);  // just below 0: near L, or 0 when -tiny + L rounds to L
      EXPECT_GE(below, 0.0) << "L=" << L << " x=-" << tiny;
      EXPECT_LT(below, L) << "L=" << L << " x=-" << tiny;
      EXPECT_TRUE(below == 0.0 || std::abs(below - (L - tiny)) <= 1e-15 * L)
          << "L=" << L << " x=-" << tiny << " wrapped to " << below;
      const double above = wrap(std::nextafter(L, 0.0));  // just below L: kept
      EXPECT_EQ(above, std::nextafter(L, 0.0));
      const double past = wrap(L + tiny);  // just above L: near 0
      EXPECT_GE(past, 0.0);
      EXPECT_LT(past, L);
      EXPECT_TRUE(past <= 2.0 * tiny + 1e-15 * L || past == 0.0)
          << "L=" << L << " x=L+" << tiny << " wrapped to " << past;
    }
  }
}

// Regression: for a negative subnormal x and L > 2, x / L underflows to -0.0
// and floor(-0.0) = -0.0, which once returned x unchanged (negative).
TEST(Box, WrapOfANegativeSubnormalStaysInTheBox) {
  for (double L : {1.0, 2.5, 1e6}) {
    Box<1> box;
    box.length[0] = L;
    box.periodic[0] = true;
    for (double tiny : {std::numeric_limits<double>::denorm_min(),
                        4 * std::numeric_limits<double>::denorm_min()}) {
      const double w = box.wrap(Vec<1>{{-tiny}})[0];
      EXPECT_GE(w, 0.0) << "L=" << L << " x=-" << tiny;
      EXPECT_LT(w, L) << "L=" << L << " x=-" << tiny;
    }
  }
}

TEST(Box, WrapLeavesNonPeriodicAxesAlone) {
  const Box<3> box = test_box<3>({false, true, false});
  const Vec<3> x{{-0.5, 0.5, 7.25}};
  const Vec<3> w = box.wrap(x);
  EXPECT_EQ(w[0], -0.5);
  EXPECT_NEAR(w[1], 0.5 - 0.37, 1e-15);
  EXPECT_EQ(w[2], 7.25);
}

}  // namespace
}  // namespace kilonova
