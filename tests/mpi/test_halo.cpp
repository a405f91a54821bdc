// Halo identification and exchange on K ranks, against brute force over all
// particles: the halo a rank receives must hold every other-rank particle
// within max(support margin h_i, its held radius, support margin h_j) of
// one of its own particles i (the held radius is what halo_send_lists
// promises for i; support margin h_i at least) (true
// minimum-image distances, by trying the images), and nothing beyond
// support margin max(largest h_i, h_j) from its bounding box. 1D-3D, periodic, open and mixed boxes,
// uniform and clustered points, varied h.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "mpi_test_helpers.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/halo.hpp"
#include "tree/morton.hpp"

namespace kilonova {
namespace {

template <int D>
struct Particle {
  std::uint64_t key, id;
  Vec<D> x;
  double h;
};

// Offset a - b on axis i with the shortest periodic image (positions lie in
// [0, L), so the images at -L, 0, +L are enough).
template <int D>
double nearest_image_offset(const Box<D>& box, double a, double b, int i) {
  double best = a - b;
  if (box.periodic[i])
    for (double shift : {-box.length[i], box.length[i]})
      if (std::abs(a - b + shift) < std::abs(best)) best = a - b + shift;
  return best;
}

template <int D>
double distance2(const Box<D>& box, const Vec<D>& a, const Vec<D>& b) {
  double d2 = 0.0;
  for (int i = 0; i < D; ++i) d2 += std::pow(nearest_image_offset(box, a[i], b[i], i), 2);
  return d2;
}

// Squared distance from x to the nearest image of [lo, hi]: per axis the
// smallest gap over the images of x.
template <int D>
double distance2_to_box(const Box<D>& box, const Vec<D>& x, const Vec<D>& lo, const Vec<D>& hi) {
  double d2 = 0.0;
  for (int i = 0; i < D; ++i) {
    double gap = std::max({0.0, lo[i] - x[i], x[i] - hi[i]});
    if (box.periodic[i])
      for (double shift : {-box.length[i], box.length[i]})
        gap = std::min(gap, std::max({0.0, lo[i] - x[i] - shift, x[i] + shift - hi[i]}));
    d2 += gap * gap;
  }
  return d2;
}

// Smoothing lengths: base x spacing x exp(spread x normal), and every
// outlier_every-th particle outlier times larger (its reach is the scatter case).
struct HSpread {
  double base, spread, outlier;
  std::size_t outlier_every;
};
constexpr HSpread varied_h{1.3, 0.4, 4.0, 50}, narrow_h{0.7, 0.1, 2.0, 300};

template <int D>
std::vector<Particle<D>> make_particles(const Box<D>& box, std::size_t n, bool clustered,
                                        HSpread hs, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform;
  std::normal_distribution<double> normal;
  double volume = 1.0, size = 0.0;
  for (int i = 0; i < D; ++i) volume *= box.length[i], size = std::max(size, box.length[i]);
  const double spacing = std::pow(volume / double(n), 1.0 / D);
  // Clusters: one at a corner (so that it wraps on periodic axes), two inside.
  const double centres[3][3] = {{0.02, 0.97, 0.01}, {0.4, 0.3, 0.6}, {0.75, 0.6, 0.2}};
  std::vector<Particle<D>> p(n);
  for (std::size_t j = 0; j < n; ++j) {
    Vec<D> x;
    for (int i = 0; i < D; ++i) {
      x[i] = clustered ? (centres[j % 3][i] + 0.08 * normal(rng)) * box.length[i]
                       : uniform(rng) * box.length[i];
      if (!box.periodic[i]) x[i] = std::clamp(x[i], 0.0, box.length[i]);
    }
    x = box.wrap(x);
    const double h = hs.base * spacing * std::exp(hs.spread * normal(rng)) *
                     (j % hs.outlier_every == 7 ? hs.outlier : 1.0);
    p[j] = {morton_key<D>(x, Vec<D>{}, size), j, x, h};
  }
  return p;
}

template <int D>
void check_halo(const Box<D>& box, bool clustered, HSpread hs, std::size_t n, const char* label) {
  const Communicator comm;
  const int me = comm.rank();
  const HaloReach reach{2.0, 1.1};
  const double factor = reach.support * reach.margin;

  // Round-robin start, then decomposed along the curve as a run would be.
  const std::vector<Particle<D>> all = make_particles<D>(box, n, clustered, hs, 17 + D);
  std::vector<Particle<D>> start;
  for (std::size_t j = me; j < all.size(); j += std::size_t(comm.size())) start.push_back(all[j]);
  std::vector<std::uint64_t> keys;
  for (const auto& q : start) keys.push_back(q.key);
  const std::vector<double> costs(keys.size(), 1.0);
  const std::vector<Particle<D>> owned =
      exchange_to_owners<Particle<D>>(start, choose_splitters(keys, costs, comm), comm);

  std::vector<Vec<D>> x;
  std::vector<double> h;
  for (const auto& q : owned) x.push_back(q.x), h.push_back(q.h);
  std::vector<double> held;  // per owned particle: the halo holds everything this close
  const auto lists = halo_send_lists<D>(x, h, box, reach, comm, &held);
  ASSERT_EQ(held.size(), owned.size());
  EXPECT_TRUE(lists[me].empty());
  const std::vector<Particle<D>> halo = exchange_halo<Particle<D>>(owned, lists, comm);

  // The references, from every rank's owned particles.
  std::vector<int> owner;
  const std::vector<Particle<D>> everyone = testing::allgather_records(owned, comm, &owner);
  double my_max_h = 0.0;
  Vec<D> lo, hi;
  for (int i = 0; i < D; ++i) lo[i] = 1e300, hi[i] = -1e300;
  for (const auto& q : owned) {
    my_max_h = std::max(my_max_h, q.h);
    for (int i = 0; i < D; ++i) lo[i] = std::min(lo[i], q.x[i]), hi[i] = std::max(hi[i], q.x[i]);
  }
  std::vector<char> exact(n, 0), by_box(n, 0);
  std::size_t others = 0, exact_count = 0;
  for (std::size_t j = 0; j < everyone.size(); ++j) {
    if (owner[j] == me || owned.empty()) continue;
    ++others;
    const Particle<D>& q = everyone[j];
    for (std::size_t i = 0; i < owned.size(); ++i) {
      const Particle<D>& mine = owned[i];
      const double radius = std::max(std::max(factor * mine.h, held[i]), factor * q.h);
      if (distance2(box, q.x, mine.x) < radius * radius) {
        exact[q.id] = 1, ++exact_count;
        break;
      }
    }
    // The rank's box criterion (the boxes of the halo test lie inside the
    // rank's box and their h below its largest), with room for the rounding pad.
    const double loose = std::max(factor * my_max_h, factor * q.h) * (1.0 + 1e-9);
    by_box[q.id] = distance2_to_box(box, q.x, lo, hi) < loose * loose;
  }

  std::vector<char> received(n, 0);
  for (std::size_t i = 0; i < halo.size(); ++i) {
    const Particle<D>& q = halo[i];
    if (q.id >= n) {  // no ASSERT: every rank must reach the reductions below
      ADD_FAILURE() << label << ": unknown id " << q.id;
      continue;
    }
    EXPECT_FALSE(received[q.id]) << label << ": id " << q.id << " twice";
    received[q.id] = 1;
    EXPECT_TRUE(by_box[q.id]) << label << ": id " << q.id << " beyond the box criterion";
    EXPECT_EQ(q.x, all[q.id].x);
    EXPECT_EQ(q.h, all[q.id].h);
    EXPECT_TRUE(i == 0 || key_id_less(halo[i - 1], q));
  }
  for (std::size_t id = 0; id < n; ++id)
    EXPECT_TRUE(!exact[id] || received[id]) << label << ": rank " << me << " misses id " << id;

  const auto total = [&](std::size_t v) { return comm.allreduce_sum<std::uint64_t>(v); };
  const std::uint64_t sum_halo = total(halo.size()), sum_exact = total(exact_count),
                      sum_others = total(others);
  if (me == 0 && comm.size() > 1)
    std::printf("  halo %-34s K=%d: received %llu, exact %llu, of %llu other-rank particles\n",
                label, comm.size(), (unsigned long long)sum_halo, (unsigned long long)sum_exact,
                (unsigned long long)sum_others);
}

template <int D>
Box<D> make_box(bool periodic, bool mixed) {
  Box<D> box;
  const double lengths[3] = {1.0, 0.7, 1.3};
  for (int i = 0; i < D; ++i) box.length[i] = lengths[i], box.periodic[i] = periodic;
  if (mixed && D > 1) box.periodic[1] = !periodic;
  return box;
}

template <int D>
void check_boxes(std::size_t n) {
  const char* kinds[] = {"periodic", "open", "mixed"};
  for (bool narrow : {false, true})
    for (bool clustered : {false, true})
      for (int kind = 0; kind < (D > 1 ? 3 : 2); ++kind) {
        char label[64];
        std::snprintf(label, sizeof label, "%dD %s %s %s-h", D, kinds[kind],
                      clustered ? "clustered" : "uniform", narrow ? "narrow" : "varied");
        check_halo<D>(make_box<D>(kind != 1, kind == 2), clustered, narrow ? narrow_h : varied_h, n,
                      label);
      }
}

TEST(MpiHalo, OneDimensional) {
  check_boxes<1>(400);
}
TEST(MpiHalo, TwoDimensional) {
  check_boxes<2>(1600);
}
TEST(MpiHalo, ThreeDimensional) {
  check_boxes<3>(4000);
}

}  // namespace
}  // namespace kilonova
