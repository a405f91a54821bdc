// OpenMP threads per MPI rank (parallel/thread_share.hpp): each rank's share
// of the CPUs it may run on, OMP_NUM_THREADS where set, the ranks that share
// a rank's CPUs (unbound: all of its node; bound: itself), and the
// oversubscription a layout has.
#include "parallel/thread_share.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace kilonova {
namespace {

TEST(ThreadShare, EachRankTakesItsShareOfTheCores) {
  EXPECT_EQ(threads_per_rank(2, 1, nullptr), 2);  // a single process: every core
  EXPECT_EQ(threads_per_rank(16, 4, nullptr), 4);
  EXPECT_EQ(threads_per_rank(16, 3, nullptr), 5);  // the remainder stays idle
  EXPECT_EQ(threads_per_rank(2, 3, nullptr), 1);   // at least one
  EXPECT_EQ(threads_per_rank(1, 2, nullptr), 1);
  EXPECT_EQ(threads_per_rank(8, 0, nullptr), 8);
}

TEST(ThreadShare, OmpNumThreadsIsRespected) {
  EXPECT_EQ(threads_per_rank(2, 2, "2"), 2);  // even if that oversubscribes
  EXPECT_EQ(threads_per_rank(16, 4, "1"), 1);
  EXPECT_EQ(threads_per_rank(16, 4, " 3 "), 3);
  EXPECT_EQ(threads_per_rank(16, 4, "6,2"), 6);  // nested: the first level is the rank's
  // Values the OpenMP runtime ignores leave the share.
  for (const char* ignored : {"", "0", "-2", "two", "3x", ",2"})
    EXPECT_EQ(threads_per_rank(16, 4, ignored), 4) << "'" << ignored << "'";
  EXPECT_EQ(omp_num_threads_value(nullptr), std::nullopt);
  EXPECT_EQ(omp_num_threads_value("12"), 12);
}

RankCpus cpus(int node, std::initializer_list<int> list) {
  RankCpus r;
  r.node = node;
  for (int c : list) r.cpus[c / 64] |= std::uint64_t{1} << (c % 64);
  return r;
}

TEST(ThreadShare, RanksShareTheCpusTheirMasksHaveInCommon) {
  // Unbound (mpirun -np 3 on 2 cores, as OpenMPI leaves an oversubscribed run).
  const std::vector<RankCpus> unbound{cpus(0, {0, 1}), cpus(0, {0, 1}), cpus(0, {0, 1})};
  for (std::size_t r = 0; r < 3; ++r) EXPECT_EQ(ranks_sharing_cpus(unbound, r), 3);
  // Bound to a core each (OpenMPI's default for -np 2), and CPU 100 beyond the first word.
  const std::vector<RankCpus> bound{cpus(0, {0}), cpus(0, {100})};
  EXPECT_EQ(ranks_sharing_cpus(bound, 0), 1);
  EXPECT_EQ(bound[1].count(), 1);
  // Two ranks per socket of 4 cores, two sockets; a second node with the same CPU numbers.
  const std::vector<RankCpus> sockets{cpus(0, {0, 1, 2, 3}), cpus(0, {0, 1, 2, 3}),
                                      cpus(0, {4, 5, 6, 7}), cpus(0, {4, 5, 6, 7}),
                                      cpus(4, {0, 1, 2, 3})};
  EXPECT_EQ(ranks_sharing_cpus(sockets, 0), 2);
  EXPECT_EQ(ranks_sharing_cpus(sockets, 3), 2);
  EXPECT_EQ(ranks_sharing_cpus(sockets, 4), 1);
  EXPECT_EQ(threads_per_rank(sockets[0].count(), ranks_sharing_cpus(sockets, 0), nullptr), 2);
}

TEST(ThreadShare, LayoutCountsCoresAndFindsOversubscription) {
  const std::vector<RankCpus> unbound{cpus(0, {0, 1}), cpus(0, {0, 1}), cpus(0, {0, 1})};
  const ThreadLayout three = thread_layout(unbound, std::vector<int>{1, 1, 1}, 0);
  EXPECT_EQ(three.cores, 2);
  EXPECT_EQ(three.node_ranks, 3);
  ASSERT_TRUE(three.oversubscribed);  // three ranks on two cores, however few threads
  EXPECT_EQ(three.oversubscribed->threads, 3);
  EXPECT_EQ(three.describe(), "3 ranks x 1 thread on 2 cores");
  EXPECT_NE(three.warning().find("3 ranks start 3 threads on the 2 cores"), std::string::npos);

  // 2 ranks bound to a core each: 1 thread each fits, OMP_NUM_THREADS=2 does not.
  const std::vector<RankCpus> bound{cpus(0, {0}), cpus(0, {1})};
  const ThreadLayout fits = thread_layout(bound, std::vector<int>{1, 1}, 1);
  EXPECT_FALSE(fits.oversubscribed);
  EXPECT_EQ(fits.warning(), "");
  EXPECT_EQ(fits.describe(), "2 ranks x 1 thread on 2 cores");
  const ThreadLayout doubled = thread_layout(bound, std::vector<int>{2, 2}, 0);
  ASSERT_TRUE(doubled.oversubscribed);
  EXPECT_EQ(doubled.oversubscribed->threads, 4);
  EXPECT_EQ(doubled.oversubscribed->cores, 2);

  // Two nodes: cores add up; the crowded one is named.
  const std::vector<RankCpus> nodes{cpus(0, {0, 1, 2, 3}), cpus(1, {0, 1}), cpus(1, {0, 1})};
  const ThreadLayout two_nodes = thread_layout(nodes, std::vector<int>{4, 2, 1}, 2);
  EXPECT_EQ(two_nodes.cores, 6);
  EXPECT_EQ(two_nodes.node_ranks, 2);
  EXPECT_EQ(two_nodes.describe(), "3 ranks x 1-4 threads on 6 cores");
  ASSERT_TRUE(two_nodes.oversubscribed);
  EXPECT_EQ(two_nodes.oversubscribed->ranks, 2);
  EXPECT_EQ(two_nodes.oversubscribed->threads, 3);

  const ThreadLayout serial =
      thread_layout(std::vector<RankCpus>{cpus(0, {0, 1})}, std::vector<int>{2}, 0);
  EXPECT_EQ(serial.describe(), "1 rank x 2 threads on 2 cores");
  EXPECT_FALSE(serial.oversubscribed);
}

}  // namespace
}  // namespace kilonova
