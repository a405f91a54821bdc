// src/parallel/ on one rank (Communicator::single(), no MPI calls, the same
// code as a build without MPI): collectives are the identity, the splitters
// are the whole key range, nothing is a halo, records come back sorted.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "parallel/communicator.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/halo.hpp"

namespace kilonova {
namespace {

TEST(SingleRank, CollectivesAreTheIdentity) {
  const Communicator comm = Communicator::single();
  EXPECT_EQ(comm.rank(), 0);
  EXPECT_EQ(comm.size(), 1);
  comm.barrier();
  EXPECT_EQ(comm.allreduce_min(-2.5), -2.5);
  EXPECT_EQ(comm.allreduce_sum(long{-3}), -3L);
  EXPECT_EQ(comm.allreduce_max(std::uint64_t{7}), 7u);
  EXPECT_EQ(comm.allgather(3.25), std::vector<double>{3.25});

  std::vector<std::size_t> counts;
  EXPECT_EQ(comm.alltoallv(std::vector<std::vector<int>>{{4, 5, 6}}, &counts),
            (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(counts, std::vector<std::size_t>{3});
  EXPECT_THROW(comm.alltoallv(std::vector<std::vector<int>>(2)), std::invalid_argument);

  std::vector<double> values{1.0, 2.0};
  comm.broadcast(values);
  EXPECT_EQ(values, (std::vector<double>{1.0, 2.0}));
  int value = 9;
  EXPECT_THROW(comm.broadcast(value, 1), std::invalid_argument);
}

TEST(SingleRank, SplittersCoverTheKeysAndCostsAreChecked) {
  const Communicator comm = Communicator::single();
  const std::vector<std::uint64_t> keys{40, 3, 17};
  EXPECT_EQ(choose_splitters(keys, std::vector<double>{1.0, 2.0, 0.5}, comm),
            (std::vector<std::uint64_t>{0, 41}));
  EXPECT_THROW(choose_splitters(keys, std::vector<double>{1.0, -1.0, 0.5}, comm),
               std::invalid_argument);
  EXPECT_THROW(choose_splitters(keys, std::vector<double>{1.0}, comm), std::invalid_argument);
  EXPECT_THROW(choose_splitters(std::vector<std::uint64_t>{std::uint64_t{1} << 63},
                                std::vector<double>{1.0}, comm),
               std::invalid_argument);
}

struct Record {
  std::uint64_t key, id;
  int payload;
};

TEST(SingleRank, OwnersGetEverythingSortedAndThereIsNoHalo) {
  const Communicator comm = Communicator::single();
  const std::vector<Record> records{{5, 2, 0}, {1, 9, 1}, {5, 1, 2}};
  const std::vector<Record> owned =
      exchange_to_owners<Record>(records, std::vector<std::uint64_t>{0, 6}, comm);
  ASSERT_EQ(owned.size(), 3u);
  EXPECT_EQ(owned[0].payload, 1);
  EXPECT_EQ(owned[1].payload, 2);
  EXPECT_EQ(owned[2].payload, 0);

  Box<2> box{{1.0, 1.0}, {true, true}};
  const std::vector<Vec<2>> x{{0.01, 0.5}, {0.99, 0.5}};
  const std::vector<double> h{0.1, 0.1};
  const auto lists = halo_send_lists<2>(x, h, box, HaloReach{}, comm);
  ASSERT_EQ(lists.size(), 1u);
  EXPECT_TRUE(lists[0].empty());
}

TEST(SingleRank, OwnerOfSkipsEmptyRanges) {
  const std::vector<std::uint64_t> b{0, 10, 10, 20, 31};
  EXPECT_EQ(owner_of(0, b), 0);
  EXPECT_EQ(owner_of(9, b), 0);
  EXPECT_EQ(owner_of(10, b), 2);
  EXPECT_EQ(owner_of(19, b), 2);
  EXPECT_EQ(owner_of(20, b), 3);
  EXPECT_EQ(owner_of(30, b), 3);
}

TEST(SingleRank, DistanceToAnExtentFoldsPeriodicAxes) {
  const Box<2> box{{1.0, 2.0}, {true, false}};
  RankExtent<2> e;
  e.lo = {0.1, 0.5}, e.hi = {0.2, 0.6}, e.count = 1;
  // Inside; across the periodic x edge; beyond the open y edge (no wrap).
  // The tolerance allows for the box's rounding pad (~1e-12 relative).
  EXPECT_EQ(distance2_to_extent(box, Vec<2>{0.15, 0.55}, e), 0.0);
  EXPECT_NEAR(distance2_to_extent(box, Vec<2>{0.95, 0.55}, e), 0.15 * 0.15, 1e-10);
  EXPECT_NEAR(distance2_to_extent(box, Vec<2>{0.15, 1.9}, e), 1.3 * 1.3, 1e-10);
}

}  // namespace
}  // namespace kilonova
