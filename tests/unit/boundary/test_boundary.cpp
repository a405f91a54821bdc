// Boundaries: which particles mark_frozen_layers freezes (per-particle kernel
// reach or a fixed width, on frozen axes only), and the periodicity of the
// box make_box builds.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "boundary/boundary.hpp"

namespace kilonova {
namespace {

constexpr double support = 2.0;  // M4

template <int D>
Box<D> box_of(const BoundaryConfig& config) {
  Vec<D> length;
  const double lengths[3] = {1.0, 0.3, 0.6};
  for (int i = 0; i < D; ++i) length[i] = lengths[i];
  return make_box<D>(length, config);
}

// Random particles with random smoothing lengths, none frozen yet.
template <int D>
Particles<D> random_particles(const Box<D>& box, std::size_t n, unsigned seed) {
  Particles<D> p;
  p.resize(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t a = 0; a < n; ++a) {
    for (int i = 0; i < D; ++i) p.x[a][i] = unit(rng) * box.length[i];
    p.h[a] = 0.005 + 0.03 * unit(rng);
    p.frozen[a] = 0;
  }
  return p;
}

// Independent expectation: the distance to the nearest frozen face is below
// the width (the fixed one, or 1.1 times the particle's kernel reach).
template <int D>
bool should_freeze(const Particles<D>& p, std::size_t a, const Box<D>& box,
                   const BoundaryConfig& config) {
  const double width = config.frozen_width > 0.0 ? config.frozen_width : 1.1 * support * p.h[a];
  for (int i = 0; i < D; ++i) {
    if (config.face[i][lower] != BoundaryKind::Frozen) continue;
    const double to_face = std::min(p.x[a][i], box.length[i] - p.x[a][i]);
    if (to_face < width) return true;
  }
  return false;
}

template <int D>
void check_frozen(const BoundaryConfig& config, unsigned seed) {
  const Box<D> box = box_of<D>(config);
  Particles<D> p = random_particles(box, 4000, seed);
  mark_frozen_layers(p, box, config, support);
  std::size_t frozen = 0, expected_frozen = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    const bool expected = should_freeze(p, a, box, config);
    EXPECT_EQ(p.frozen[a] != 0, expected) << "particle " << a << " at x = " << p.x[a][0];
    frozen += p.frozen[a] != 0;
    expected_frozen += expected;
  }
  EXPECT_EQ(p.count_active(), p.size() - expected_frozen);
  bool any_frozen_axis = false;
  for (int i = 0; i < D; ++i) any_frozen_axis |= config.face[i][lower] == BoundaryKind::Frozen;
  if (any_frozen_axis)
    EXPECT_GT(frozen, 0u);  // the test must exercise something
  else
    EXPECT_EQ(frozen, 0u);
  EXPECT_LT(frozen, p.size());
}

BoundaryConfig config_of(BoundaryKind x, BoundaryKind y, BoundaryKind z, double width = 0.0) {
  BoundaryConfig config;
  config.set_axis(0, x), config.set_axis(1, y), config.set_axis(2, z);
  config.frozen_width = width;
  return config;
}

using K = BoundaryKind;

TEST(Boundary, FrozenLayersPerParticleReach) {
  check_frozen<1>(config_of(K::Frozen, K::Periodic, K::Periodic), 1);
  check_frozen<2>(config_of(K::Frozen, K::Periodic, K::Periodic), 2);
  check_frozen<2>(config_of(K::Open, K::Frozen, K::Periodic), 3);
  check_frozen<3>(config_of(K::Frozen, K::Periodic, K::Frozen), 4);
  check_frozen<3>(config_of(K::Frozen, K::Frozen, K::Frozen), 5);
}

TEST(Boundary, FrozenLayersFixedWidth) {
  check_frozen<1>(config_of(K::Frozen, K::Periodic, K::Periodic, 0.07), 6);
  check_frozen<2>(config_of(K::Periodic, K::Frozen, K::Periodic, 0.02), 7);
  check_frozen<3>(config_of(K::Frozen, K::Open, K::Frozen, 0.05), 8);
}

TEST(Boundary, NoFrozenAxisFreezesNothing) {
  check_frozen<3>(config_of(K::Periodic, K::Open, K::Periodic), 9);
  check_frozen<2>(config_of(K::Open, K::Open, K::Open, 0.1), 10);
  // A frozen z is no axis of a 2D run.
  check_frozen<2>(config_of(K::Periodic, K::Periodic, K::Frozen), 11);
}

TEST(Boundary, FrozenLayerEdges) {
  // One particle per case, h = 0.01: reach 1.1 * 2 * 0.01 = 0.022.
  BoundaryConfig config = config_of(K::Frozen, K::Periodic, K::Periodic);
  const Box<2> box = box_of<2>(config);
  const double reach = 1.1 * support * 0.01;
  struct Case {
    double x, y;
    bool frozen;
  };
  const Case cases[] = {
      {0.5 * reach, 0.15, true},
      {reach * (1 - 1e-9), 0.15, true},
      {reach * (1 + 1e-9), 0.15, false},
      {1.0 - reach * (1 - 1e-9), 0.15, true},
      {1.0 - reach * (1 + 1e-9), 0.15, false},
      {0.5, 0.0, false},  // y is periodic
      {0.5, 0.2999, false},
      {0.999, 0.15, true},
  };
  for (const Case& c : cases) {
    Particles<2> p;
    p.resize(1);
    p.x[0] = Vec<2>{{c.x, c.y}};
    p.h[0] = 0.01;
    p.frozen[0] = 0;
    mark_frozen_layers(p, box, config, support);
    EXPECT_EQ(p.frozen[0] != 0, c.frozen) << "x = " << c.x << ", y = " << c.y;
  }
  // A larger h reaches further.
  Particles<2> p;
  p.resize(1);
  p.x[0] = Vec<2>{{0.03, 0.15}};
  p.h[0] = 0.01;
  mark_frozen_layers(p, box, config, support);
  EXPECT_EQ(p.frozen[0], 0);
  p.h[0] = 0.02;
  mark_frozen_layers(p, box, config, support);
  EXPECT_EQ(p.frozen[0], 1);
  // A set frozen_width replaces the per-particle reach.
  Particles<2> q;
  q.resize(2);
  q.x[0] = Vec<2>{{0.03, 0.15}}, q.x[1] = Vec<2>{{0.96, 0.15}};
  q.h[0] = q.h[1] = 0.001;
  config.frozen_width = 0.05;
  mark_frozen_layers(q, box, config, support);
  EXPECT_EQ(q.frozen[0], 1);
  EXPECT_EQ(q.frozen[1], 1);
  config.frozen_width = 0.035;
  q.frozen[0] = q.frozen[1] = 0;
  mark_frozen_layers(q, box, config, support);
  EXPECT_EQ(q.frozen[0], 1);
  EXPECT_EQ(q.frozen[1], 0);
}

TEST(Boundary, MakeBoxSetsPeriodicityPerAxis) {
  const K kinds[3] = {K::Periodic, K::Frozen, K::Open};
  for (K x : kinds)
    for (K y : kinds)
      for (K z : kinds) {
        const BoundaryConfig config = config_of(x, y, z);
        const Box<3> box3 = box_of<3>(config);
        EXPECT_EQ(box3.periodic[0], x == K::Periodic);
        EXPECT_EQ(box3.periodic[1], y == K::Periodic);
        EXPECT_EQ(box3.periodic[2], z == K::Periodic);
        EXPECT_EQ(box3.length[0], 1.0);
        EXPECT_EQ(box3.length[1], 0.3);
        EXPECT_EQ(box3.length[2], 0.6);
        const Box<2> box2 = box_of<2>(config);
        EXPECT_EQ(box2.periodic[0], x == K::Periodic);
        EXPECT_EQ(box2.periodic[1], y == K::Periodic);
        const Box<1> box1 = box_of<1>(config);
        EXPECT_EQ(box1.periodic[0], x == K::Periodic);
        EXPECT_EQ(box1.length[0], 1.0);
      }
}

TEST(Boundary, DefaultConfigIsPeriodicWithPerParticleWidth) {
  const BoundaryConfig config;
  for (const auto& faces : config.face)
    for (K kind : faces) EXPECT_EQ(kind, K::Periodic);
  EXPECT_EQ(config.frozen_width, 0.0);
}

}  // namespace
}  // namespace kilonova
