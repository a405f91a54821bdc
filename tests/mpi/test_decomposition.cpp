// Splitters and the exchange to owners on K ranks, against brute-force
// references from the whole particle set: every rank generates the same
// global sample and takes its share by one of several distributions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "mpi_test_helpers.hpp"
#include "parallel/decomposition.hpp"
#include "tree/morton.hpp"

namespace kilonova {
namespace {

struct Sample {
  std::vector<std::uint64_t> keys;
  std::vector<double> costs;
};

enum class Keys { morton_clustered, few_distinct, all_equal };
enum class Costs { uniform, lognormal_with_outliers };

// Keys of clustered 3D points (Morton), or drawn from a handful of values.
Sample make_sample(std::size_t n, Keys keys, Costs costs, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  Sample s;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 12345;
    if (keys == Keys::morton_clustered) {
      Vec<3> x;
      const double centre = i % 3 == 0 ? 0.2 : 0.7;
      for (int a = 0; a < 3; ++a) x[a] = std::clamp(centre + 0.05 * normal(rng), 0.0, 0.999);
      key = morton_key<3>(x, Vec<3>{}, 1.0);
    } else if (keys == Keys::few_distinct) {
      key = (rng() % 7) * 1000003;
    }
    s.keys.push_back(key);
    double c = 1.0;
    if (costs == Costs::lognormal_with_outliers)
      c = i % 97 == 5 ? 300.0 : (i % 13 == 0 ? 0.0 : std::exp(2.0 * normal(rng)));
    s.costs.push_back(c);
  }
  return s;
}

enum class Spread { round_robin, all_on_rank_0, random, blocks_reversed };

// The rank that starts with particle i.
int start_rank(Spread spread, std::size_t i, std::size_t n, int k, std::mt19937& rng) {
  switch (spread) {
    case Spread::round_robin:
      return int(i % std::size_t(k));
    case Spread::all_on_rank_0:
      return 0;
    case Spread::random:
      return int(rng() % unsigned(k));
    case Spread::blocks_reversed:
      return k - 1 - int(i * std::size_t(k) / n);
  }
  return 0;
}

std::vector<std::uint64_t> splitters_for(const Sample& s, Spread spread, const Communicator& comm) {
  std::mt19937 rng(99);  // the same draws on every rank
  std::vector<std::uint64_t> keys;
  std::vector<double> costs;
  for (std::size_t i = 0; i < s.keys.size(); ++i)
    if (start_rank(spread, i, s.keys.size(), comm.size(), rng) == comm.rank())
      keys.push_back(s.keys[i]), costs.push_back(s.costs[i]);
  return choose_splitters(keys, costs, comm);
}

// The splitters against the whole sample: a partition of [0, max key + 1),
// bounds at a key or just past one, each bound's cost prefix within half the
// largest one-key cost of its target, so each rank's cost within total/K +
// that cost.
void check_splitters(const Sample& s, const std::vector<std::uint64_t>& b, int k,
                     const char* label) {
  ASSERT_EQ(b.size(), std::size_t(k) + 1);
  const std::uint64_t max_key = *std::max_element(s.keys.begin(), s.keys.end());
  EXPECT_EQ(b.front(), 0u);
  EXPECT_EQ(b.back(), max_key + 1);
  for (int r = 0; r < k; ++r) EXPECT_LE(b[r], b[r + 1]);

  std::vector<std::pair<std::uint64_t, double>> sorted;
  for (std::size_t i = 0; i < s.keys.size(); ++i) sorted.push_back({s.keys[i], s.costs[i]});
  std::sort(sorted.begin(), sorted.end());
  const std::set<std::uint64_t> key_set(s.keys.begin(), s.keys.end());
  double total = 0.0, max_key_cost = 0.0;
  for (std::size_t i = 0; i < sorted.size();) {
    double group = 0.0;
    const std::uint64_t key = sorted[i].first;
    for (; i < sorted.size() && sorted[i].first == key; ++i) group += sorted[i].second;
    total += group, max_key_cost = std::max(max_key_cost, group);
  }
  const double tolerance = 1e-9 * total;
  // Cost of keys below b.
  const auto prefix = [&](std::uint64_t bound) {
    double c = 0.0;
    for (const auto& [key, cost] : sorted)
      if (key < bound) c += cost;
    return c;
  };
  double max_rank = 0.0;
  for (int r = 0; r < k; ++r) {
    if (r > 0) {
      EXPECT_TRUE(key_set.count(b[r]) || key_set.count(b[r] - 1)) << label << " bound " << r;
      EXPECT_LE(std::abs(prefix(b[r]) - total * r / k), 0.5 * max_key_cost + tolerance)
          << label << " bound " << r;
    }
    const double rank_cost = prefix(b[r + 1]) - prefix(b[r]);
    EXPECT_LE(rank_cost, total / k + max_key_cost + tolerance) << label << " rank " << r;
    max_rank = std::max(max_rank, rank_cost);
  }
  if (Communicator().rank() == 0 && k > 1)
    std::printf("  balance %-28s K=%d: max/mean cost %.4f (largest one-key cost / mean %.4f)\n",
                label, k, max_rank / (total / k), max_key_cost / (total / k));
}

struct Case {
  const char* label;
  Keys keys;
  Costs costs;
};

TEST(MpiDecomposition, SplittersBalanceAndIgnoreTheStartingSpread) {
  const Communicator comm;
  const Case cases[] = {
      {"morton, uniform cost", Keys::morton_clustered, Costs::uniform},
      {"morton, lognormal cost", Keys::morton_clustered, Costs::lognormal_with_outliers},
      {"7 distinct keys, uniform", Keys::few_distinct, Costs::uniform},
      {"7 distinct keys, lognormal", Keys::few_distinct, Costs::lognormal_with_outliers},
      {"one key", Keys::all_equal, Costs::lognormal_with_outliers}};
  for (const Case& c : cases) {
    const Sample s = make_sample(5000, c.keys, c.costs, 7);
    const std::vector<std::uint64_t> b = splitters_for(s, Spread::round_robin, comm);
    check_splitters(s, b, comm.size(), c.label);
    for (Spread spread : {Spread::all_on_rank_0, Spread::random, Spread::blocks_reversed})
      EXPECT_EQ(splitters_for(s, spread, comm), b) << c.label << " spread " << int(spread);
  }
}

TEST(MpiDecomposition, ZeroCostsBalanceCountsAndNoParticlesGiveEmptyRanges) {
  const Communicator comm;
  Sample s = make_sample(1000, Keys::morton_clustered, Costs::uniform, 3);
  Sample zero = s;
  std::fill(zero.costs.begin(), zero.costs.end(), 0.0);
  EXPECT_EQ(splitters_for(zero, Spread::random, comm), splitters_for(s, Spread::round_robin, comm));
  const std::vector<std::uint64_t> none = choose_splitters({}, {}, comm);
  EXPECT_EQ(none, std::vector<std::uint64_t>(std::size_t(comm.size()) + 1, 0));
}

struct Record {
  std::uint64_t key, id;
  double payload[2];
};

TEST(MpiDecomposition, ExchangeToOwnersMovesEveryRecordOnceInSerialOrder) {
  const Communicator comm;
  const int k = comm.size(), me = comm.rank();
  // With few distinct keys, the order within a key is the id order.
  for (Keys keys : {Keys::morton_clustered, Keys::few_distinct}) {
    const Sample s = make_sample(3000, keys, Costs::lognormal_with_outliers, 11);
    std::vector<Record> all(s.keys.size()), mine;
    std::vector<std::uint64_t> my_keys;
    std::vector<double> my_costs;
    std::mt19937 rng(5);
    for (std::size_t i = 0; i < all.size(); ++i) {
      // Ids are a permutation of 0..n-1, unrelated to the key order.
      all[i] = {s.keys[i], (i * 7919) % all.size(), {double(i), -s.costs[i]}};
      if (start_rank(Spread::random, i, all.size(), k, rng) == me)
        mine.push_back(all[i]), my_keys.push_back(s.keys[i]), my_costs.push_back(s.costs[i]);
    }
    const std::vector<std::uint64_t> b = choose_splitters(my_keys, my_costs, comm);
    const std::vector<Record> owned = exchange_to_owners<Record>(mine, b, comm);

    for (std::size_t i = 0; i < owned.size(); ++i) {
      EXPECT_GE(owned[i].key, b[me]);
      EXPECT_LT(owned[i].key, b[me + 1]);
      EXPECT_TRUE(i == 0 || key_id_less(owned[i - 1], owned[i]));
    }
    // Gathered in rank order, the owned records are the whole set in (key,
    // id) order: each id once, records unchanged.
    const std::vector<Record> gathered = testing::allgather_records(owned, comm);
    std::vector<Record> expected = all;
    sort_by_key_id(expected);
    ASSERT_EQ(gathered.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(gathered[i].id, expected[i].id);
      EXPECT_EQ(gathered[i].key, expected[i].key);
      EXPECT_EQ(gathered[i].payload[0], expected[i].payload[0]);
      EXPECT_EQ(gathered[i].payload[1], expected[i].payload[1]);
    }
  }
}

}  // namespace
}  // namespace kilonova
