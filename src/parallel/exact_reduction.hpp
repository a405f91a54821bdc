#pragma once
// Exact sums over ranks: every rank's partial ExactSum adds limb by limb (the
// limbs are integers), so the total is the bits one process would get from
// all the terms, whatever their split over ranks. The diagnostics of a
// distributed run (the conserved-quantity log) reduce through this.
#include <array>
#include <cstdint>
#include <span>

#include "core/exact_sum.hpp"
#include "parallel/communicator.hpp"

namespace kilonova {

inline ExactSum allreduce_exact(const ExactSum& local, const Communicator& comm) {
  const ExactSum::Limbs limbs = local.normalised_limbs();
  // Two's complement in unsigned words: the sum wraps back to the signed one
  // (normalised limbs are below 2^32, the top one small, so no true overflow).
  std::array<std::uint64_t, ExactSum::limb_count> words;
  for (int i = 0; i < ExactSum::limb_count; ++i) words[i] = static_cast<std::uint64_t>(limbs[i]);
  comm.allreduce(std::span<std::uint64_t>(words), Reduction::sum);
  ExactSum::Limbs total;
  for (int i = 0; i < ExactSum::limb_count; ++i) total[i] = static_cast<std::int64_t>(words[i]);
  // Only infinities and NaNs, whose sum does not depend on the order.
  const double non_finite = comm.allreduce_sum(local.non_finite_part());
  return ExactSum::from_limbs(total, non_finite);
}

}  // namespace kilonova
