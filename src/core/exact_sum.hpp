#pragma once
// An exact sum of doubles: a fixed-point accumulator spanning every finite
// double (limbs of 32 bits from 2^-1074 up), so that the total does not
// depend on the order of the terms. Diagnostics summed with it are the same
// bits for any thread count and any split of the particles over MPI ranks
// (the limbs of partial sums add exactly).
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace kilonova {

class ExactSum {
 public:
  static constexpr int limb_bits = 32;
  // A double's 53-bit significand shifted by up to 31 bits spans 3 limbs;
  // the largest exponent starts at limb 63; two more hold the carries of
  // up to 2^64 terms.
  static constexpr int limb_count = 68;
  using Limbs = std::array<std::int64_t, limb_count>;

  void add(double x) {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const auto exponent_field = static_cast<unsigned>((bits >> 52) & 0x7ff);
    if (exponent_field == 0x7ff) [[unlikely]] {  // inf or NaN: no exact total exists
      non_finite_ += x;
      return;
    }
    const bool normal = exponent_field != 0;
    const std::uint64_t significand =
        (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{normal} << 52);
    // x = +-significand * 2^(shift - 1074), shift >= 0; the shifted
    // significand (up to 84 bits) is split over three limbs.
    const unsigned shift = exponent_field - unsigned{normal};
    const unsigned limb = shift / limb_bits, offset = shift % limb_bits;
    const std::uint64_t low = significand << offset;
    const std::uint64_t high = (significand >> 1) >> (63 - offset);
    const auto negative = -static_cast<std::int64_t>(bits >> 63);  // 0 or -1
    const auto with_sign = [negative](std::uint64_t v) {
      return (static_cast<std::int64_t>(v) ^ negative) - negative;
    };
    constexpr std::uint64_t mask = (std::uint64_t{1} << limb_bits) - 1;
    limbs_[limb] += with_sign(low & mask);
    limbs_[limb + 1] += with_sign(low >> limb_bits);
    limbs_[limb + 2] += with_sign(high);
    // Each limb takes terms below 2^32: carry before 2^31 of them can overflow it.
    if (++pending_ == (std::uint32_t{1} << 30)) [[unlikely]]
      normalise();
  }

  ExactSum& operator+=(const ExactSum& other) {
    normalise();
    ExactSum o = other;
    o.normalise();
    for (int i = 0; i < limb_count; ++i) limbs_[i] += o.limbs_[i];
    non_finite_ += o.non_finite_;
    normalise();
    return *this;
  }

  // The total rounded to a double: a function of the exact total only (the
  // normalised limbs are unique), within a few units in the last place.
  double value() const {
    if (non_finite_ != 0.0) return non_finite_;  // also NaN
    ExactSum s = *this;
    s.normalise();
    // A negative total normalises to a two's-complement tail of full limbs
    // under a top limb of -1: round its magnitude instead.
    const bool negative = s.limbs_[limb_count - 1] < 0;
    if (negative) {
      for (std::int64_t& limb : s.limbs_) limb = -limb;
      s.normalise();
    }
    double total = 0.0;
    for (int i = limb_count - 1; i >= 0; --i)
      if (s.limbs_[i] != 0)
        total += std::ldexp(static_cast<double>(s.limbs_[i]), limb_bits * i - 1074);
    return negative ? -total : total;
  }

  // Normalised limbs (every limb but the top one in [0, 2^32)): what ranks
  // exchange; adding them limb by limb and normalising adds the sums exactly.
  Limbs normalised_limbs() const {
    ExactSum s = *this;
    s.normalise();
    return s.limbs_;
  }
  static ExactSum from_limbs(const Limbs& limbs, double non_finite = 0.0) {
    ExactSum s;
    s.limbs_ = limbs;
    s.non_finite_ = non_finite;
    s.normalise();
    return s;
  }
  double non_finite_part() const { return non_finite_; }

 private:
  void normalise() {
    for (int i = 0; i + 1 < limb_count; ++i) {
      const std::int64_t carry = limbs_[i] >> limb_bits;  // floor division by 2^32
      limbs_[i] -= carry * (std::int64_t{1} << limb_bits);
      limbs_[i + 1] += carry;
    }
    pending_ = 0;
  }

  Limbs limbs_{};
  double non_finite_ = 0.0;    // sum of the inf and NaN terms
  std::uint32_t pending_ = 0;  // terms added since the last carry pass
};

// K exact sums over items [0, n), on the OpenMP threads: terms(i, out) fills
// out[k] with item i's term of sum k, or returns false to leave the item out.
// The totals do not depend on the thread count (nor on the merge order).
template <std::size_t K, class Terms>
std::array<ExactSum, K> exact_partial_sums(std::size_t n, Terms&& terms) {
  std::array<ExactSum, K> total;
#pragma omp parallel
  {
    std::array<ExactSum, K> partial;
    std::array<double, K> item{};
#pragma omp for schedule(static) nowait
    for (std::size_t i = 0; i < n; ++i)
      if (terms(i, item))
        for (std::size_t k = 0; k < K; ++k) partial[k].add(item[k]);
#pragma omp critical(kilonova_exact_sums)
    for (std::size_t k = 0; k < K; ++k) total[k] += partial[k];
  }
  return total;
}

// The same sums as doubles.
template <std::size_t K, class Terms>
std::array<double, K> exact_sums(std::size_t n, Terms&& terms) {
  const std::array<ExactSum, K> total = exact_partial_sums<K>(n, std::forward<Terms>(terms));
  std::array<double, K> out;
  for (std::size_t k = 0; k < K; ++k) out[k] = total[k].value();
  return out;
}

}  // namespace kilonova
