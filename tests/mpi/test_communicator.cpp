// Communicator on K ranks: reductions, allgather, alltoallv and broadcast
// against values every rank can compute for itself.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "parallel/communicator.hpp"

namespace kilonova {
namespace {

TEST(MpiCommunicator, ReductionsOfEachType) {
  const Communicator comm;
  const int k = comm.size(), r = comm.rank();
  EXPECT_EQ(comm.allreduce_min(1.5 * r - 3.0), -3.0);
  EXPECT_EQ(comm.allreduce_max(1.5 * r - 3.0), 1.5 * (k - 1) - 3.0);
  EXPECT_EQ(comm.allreduce_sum(0.5 * r), 0.25 * k * (k - 1));
  EXPECT_EQ(comm.allreduce_min(long{-7} * r), -7L * (k - 1));
  EXPECT_EQ(comm.allreduce_max(long{-7} * r), 0L);
  EXPECT_EQ(comm.allreduce_sum(long{r} - 1), long{k} * (k - 1) / 2 - k);
  // Values beyond 2^63 and 2^53: the unsigned 64-bit type, not a double.
  const std::uint64_t big = (std::uint64_t{1} << 63) + 1;
  EXPECT_EQ(comm.allreduce_min(big + static_cast<std::uint64_t>(r)), big);
  EXPECT_EQ(comm.allreduce_max(big + static_cast<std::uint64_t>(r)), big + k - 1);
  EXPECT_EQ(comm.allreduce_sum((std::uint64_t{1} << 60) + r),
            (std::uint64_t{1} << 60) * k + std::uint64_t(k) * (k - 1) / 2);

  std::vector<std::uint64_t> v{std::uint64_t(r), 1, std::uint64_t(10 * r)};
  comm.allreduce(std::span<std::uint64_t>(v), Reduction::sum);
  EXPECT_EQ(v, (std::vector<std::uint64_t>{std::uint64_t(k) * (k - 1) / 2, std::uint64_t(k),
                                           std::uint64_t(5) * k * (k - 1)}));
}

struct Tagged {
  int rank;
  double value;
  char label[3];
};

TEST(MpiCommunicator, AllgatherIsIndexedByRank) {
  const Communicator comm;
  const Tagged mine{comm.rank(), 0.25 * comm.rank(), {'a', char('a' + comm.rank()), 0}};
  const std::vector<Tagged> all = comm.allgather(mine);
  ASSERT_EQ(all.size(), std::size_t(comm.size()));
  for (int s = 0; s < comm.size(); ++s) {
    EXPECT_EQ(all[s].rank, s);
    EXPECT_EQ(all[s].value, 0.25 * s);
    EXPECT_EQ(all[s].label[1], char('a' + s));
  }
}

// Rank s sends (s + 2 r) % 5 records to rank r, some of them none.
struct Message {
  int from, to, index;
};

std::size_t message_count(int from, int to) {
  return static_cast<std::size_t>((from + 2 * to) % 5);
}

TEST(MpiCommunicator, AlltoallvDeliversInSourceOrder) {
  const Communicator comm;
  const int k = comm.size(), me = comm.rank();
  std::vector<std::vector<Message>> buckets(static_cast<std::size_t>(k));
  for (int r = 0; r < k; ++r)
    for (std::size_t i = 0; i < message_count(me, r); ++i) buckets[r].push_back({me, r, int(i)});
  std::vector<std::size_t> counts;
  const std::vector<Message> got = comm.alltoallv(buckets, &counts);

  std::vector<Message> expected;
  for (int s = 0; s < k; ++s) {
    EXPECT_EQ(counts[s], message_count(s, me));
    for (std::size_t i = 0; i < message_count(s, me); ++i) expected.push_back({s, me, int(i)});
  }
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].from, expected[i].from);
    EXPECT_EQ(got[i].to, me);
    EXPECT_EQ(got[i].index, expected[i].index);
  }
}

TEST(MpiCommunicator, AlltoallvNeedsOneBucketPerRank) {
  const Communicator comm;
  const std::vector<std::vector<int>> buckets(static_cast<std::size_t>(comm.size()) + 1);
  EXPECT_THROW(comm.alltoallv(buckets), std::invalid_argument);
}

TEST(MpiCommunicator, BroadcastFromTheLastRank) {
  const Communicator comm;
  const int root = comm.size() - 1;
  Tagged value{comm.rank(), -1.0, {'x', 0, 0}};
  std::vector<double> values(static_cast<std::size_t>(comm.rank()), 1.0);
  if (comm.rank() == root) value = {root, 42.5, {'r', 'o', 0}}, values = {3.0, 1.0, 4.0, 1.5};
  comm.broadcast(value, root);
  comm.broadcast(values, root);
  EXPECT_EQ(value.rank, root);
  EXPECT_EQ(value.value, 42.5);
  EXPECT_EQ(value.label[1], 'o');
  EXPECT_EQ(values, (std::vector<double>{3.0, 1.0, 4.0, 1.5}));
  comm.barrier();
}

}  // namespace
}  // namespace kilonova
