// Exact sums over K ranks: the same bits as one process summing every term,
// for any split of the terms over the ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "parallel/exact_reduction.hpp"

namespace kilonova {
namespace {

// The same terms on every rank: wide exponents, both signs, heavy cancellation.
std::vector<double> all_terms() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::vector<double> terms(30011);
  for (double& x : terms) x = std::ldexp(mantissa(rng), exponent(rng));
  for (std::size_t i = 0; i + 1 < terms.size(); i += 7) terms[i + 1] = -terms[i];
  return terms;
}

TEST(MpiExactSum, TotalsOverRanksAreTheSerialBits) {
  const Communicator comm;
  const auto k = static_cast<std::size_t>(comm.size()), r = static_cast<std::size_t>(comm.rank());
  const std::vector<double> terms = all_terms();
  ExactSum serial;
  for (double x : terms) serial.add(x);
  // Round robin, contiguous blocks of uneven size, and all on the last rank.
  ExactSum round_robin, blocks, last;
  for (std::size_t i = 0; i < terms.size(); ++i) {
    if (i % k == r) round_robin.add(terms[i]);
    if ((i * i / terms.size()) * k / terms.size() == r) blocks.add(terms[i]);
    if (r + 1 == k) last.add(terms[i]);
  }
  EXPECT_EQ(allreduce_exact(round_robin, comm).value(), serial.value());
  EXPECT_EQ(allreduce_exact(blocks, comm).value(), serial.value());
  EXPECT_EQ(allreduce_exact(last, comm).value(), serial.value());
  // A negative total, and non-finite terms on one rank only.
  ExactSum negative;
  if (r == 0) negative.add(-1.0);
  negative.add(std::ldexp(1.0, -40));
  EXPECT_EQ(allreduce_exact(negative, comm).value(), -1.0 + std::ldexp(double(k), -40));
  ExactSum infinite;
  if (r + 1 == k) infinite.add(HUGE_VAL);
  EXPECT_EQ(allreduce_exact(infinite, comm).value(), HUGE_VAL);
}

}  // namespace
}  // namespace kilonova
