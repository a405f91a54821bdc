// ExactSum: totals independent of the order and grouping of the terms, and
// exact where the naive sum loses everything (cancellation across 600 orders
// of magnitude, subnormals, overflowing partial sums).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "core/exact_sum.hpp"

namespace kilonova {
namespace {

double exact_total(const std::vector<double>& terms) {
  ExactSum s;
  for (double x : terms) s.add(x);
  return s.value();
}

// Terms spread over [-1e150, 1e150] in magnitude, both signs.
std::vector<double> wide_terms(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-500, 500);
  std::vector<double> terms(n);
  for (double& x : terms) x = std::ldexp(mantissa(rng), exponent(rng));
  return terms;
}

TEST(ExactSum, SameBitsForEveryOrderAndGrouping) {
  std::vector<double> terms = wide_terms(20000, 1);
  const double reference = exact_total(terms);
  std::mt19937_64 rng(2);
  for (int round = 0; round < 5; ++round) {
    std::shuffle(terms.begin(), terms.end(), rng);
    EXPECT_EQ(exact_total(terms), reference) << "round " << round;
    // Partial sums over uneven chunks (threads, ranks), merged in reverse.
    std::vector<ExactSum> parts(7);
    for (std::size_t k = 0; k < terms.size(); ++k)
      parts[(k * k + round) % parts.size()].add(terms[k]);
    ExactSum merged;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) merged += *it;
    EXPECT_EQ(merged.value(), reference) << "round " << round;
    // And through the limbs that ranks would exchange.
    ExactSum::Limbs sum{};
    for (const ExactSum& part : parts) {
      const ExactSum::Limbs limbs = part.normalised_limbs();
      for (int i = 0; i < ExactSum::limb_count; ++i) sum[i] += limbs[i];
    }
    EXPECT_EQ(ExactSum::from_limbs(sum).value(), reference) << "round " << round;
  }
}

TEST(ExactSum, CancellationIsExact) {
  // Each large term cancels: the total is the small ones', which the naive
  // sum loses entirely.
  std::vector<double> terms;
  for (int k = 0; k < 100; ++k) {
    terms.push_back(std::ldexp(1.0, 300 + k));
    terms.push_back(1.0 / (k + 3));
    terms.push_back(-std::ldexp(1.0, 300 + k));
  }
  long double small = 0.0L;  // 11 more bits: the double total to within rounding
  for (int k = 0; k < 100; ++k) small += static_cast<long double>(1.0 / (k + 3));
  EXPECT_NEAR(exact_total(terms), static_cast<double>(small),
              2.0 * std::numeric_limits<double>::epsilon() * static_cast<double>(small));
  EXPECT_EQ(exact_total({1e300, 1.0, -1e300}), 1.0);
  EXPECT_EQ(exact_total({std::ldexp(1.0, -1074), std::ldexp(1.0, -1074)}), std::ldexp(1.0, -1073));
  EXPECT_EQ(exact_total({std::numeric_limits<double>::denorm_min(), 1.0, -1.0}),
            std::numeric_limits<double>::denorm_min());
  // Partial sums beyond the double range come back.
  EXPECT_EQ(exact_total({1.5e308, 1.5e308, -1.5e308}), 1.5e308);
  EXPECT_EQ(exact_total({-1e300, -1.0, 1e300}), -1.0);
  EXPECT_EQ(exact_total({-2.5, 1.0}), -1.5);
  EXPECT_EQ(exact_total({-0.0, 0.0}), 0.0);
  EXPECT_EQ(exact_total({}), 0.0);
}

TEST(ExactSum, IntegersAreExactAndAccurateOtherwise) {
  // Integer-valued terms whose total is representable: the exact total.
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<long> integer(-(1L << 40), 1L << 40);
  std::vector<double> terms(100000);
  long total = 0;
  for (double& x : terms) {
    const long k = integer(rng);
    x = static_cast<double>(k);
    total += k;
  }
  EXPECT_EQ(exact_total(terms), static_cast<double>(total));
  // Positive terms of one scale: within an ulp or two of a compensated sum.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double kahan = 0.0, compensation = 0.0;
  for (double& x : terms) {
    x = unit(rng);
    const double y = x - compensation, t = kahan + y;
    compensation = (t - kahan) - y;
    kahan = t;
  }
  EXPECT_NEAR(exact_total(terms), kahan, 4.0 * std::numeric_limits<double>::epsilon() * kahan);
}

TEST(ExactSum, ManyTermsCarryWithoutOverflow) {
  // More terms than a limb can take between carry passes (2^30 of them).
  ExactSum s;
  const double x = std::ldexp(1.0, 20) - 1.0;  // fills the low bits of its limbs
  const long n = (1L << 30) + 12345;
  for (long k = 0; k < n; ++k) s.add(x);
  EXPECT_EQ(s.value(), x * static_cast<double>(n));
}

TEST(ExactSum, NonFiniteTermsPropagate) {
  EXPECT_TRUE(std::isinf(exact_total({1.0, std::numeric_limits<double>::infinity()})));
  EXPECT_TRUE(std::isnan(exact_total({1.0, std::numeric_limits<double>::quiet_NaN()})));
  EXPECT_TRUE(std::isnan(exact_total(
      {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()})));
}

}  // namespace
}  // namespace kilonova

namespace kilonova {
namespace {

TEST(ExactSums, ThreadedSumsEqualSerialOnes) {
  std::vector<double> x = wide_terms(50001, 4), y = wide_terms(50001, 5);
  for (std::size_t i = 0; i < y.size(); i += 3) y[i] = std::ldexp(y[i], -400);  // tiny terms too
  ExactSum sx, sy, sxy;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx.add(x[i]), sy.add(y[i]);
    if (i % 2 == 0) sxy.add(x[i] * y[i]);
  }
  const auto sums = exact_sums<3>(x.size(), [&](std::size_t i, std::array<double, 3>& t) {
    t = {x[i], y[i], x[i] * y[i]};
    return i % 2 == 0 || true;
  });
  EXPECT_EQ(sums[0], sx.value());
  EXPECT_EQ(sums[1], sy.value());
  const auto even = exact_sums<1>(x.size(), [&](std::size_t i, std::array<double, 1>& t) {
    t[0] = x[i] * y[i];
    return i % 2 == 0;
  });
  EXPECT_EQ(even[0], sxy.value());
}

}  // namespace
}  // namespace kilonova
