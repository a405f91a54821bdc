// Lattices tile their periodic box without seams, at the requested density.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/box.hpp"
#include "problems/lattice.hpp"

namespace kilonova {
namespace {

// Every point's nearest periodic neighbour distance, by brute force.
template <int D>
std::vector<double> nearest_distances(const std::vector<Vec<D>>& points, const Box<D>& box) {
  std::vector<double> nearest(points.size(), HUGE_VAL);
  for (std::size_t a = 0; a < points.size(); ++a)
    for (std::size_t b = 0; b < points.size(); ++b)
      if (a != b) nearest[a] = std::min(nearest[a], norm(box.separation(points[a], points[b])));
  return nearest;
}

template <int D>
void check_lattice(LatticeKind kind, const Vec<D>& length, double density, double stretch) {
  Box<D> box;
  box.length = length;
  box.periodic.fill(true);
  const auto points = fill_box<D>(kind, length, density);
  double volume = 1.0;
  for (int i = 0; i < D; ++i) volume *= length[i];
  // Whole counts per axis move the density by at most the allowed stretch.
  EXPECT_NEAR(points.size() / volume / density, 1.0, D * stretch);
  for (const auto& x : points)
    for (int i = 0; i < D; ++i) {
      EXPECT_GE(x[i], 0.0);
      EXPECT_LT(x[i], length[i]);
    }
  // A perfect lattice: every point has the same nearest-neighbour distance,
  // also across the periodic faces (no seam), and no two points coincide.
  const auto nearest = nearest_distances(points, box);
  const auto [lo, hi] = std::minmax_element(nearest.begin(), nearest.end());
  EXPECT_GT(*lo, 0.0);
  EXPECT_NEAR(*hi / *lo, 1.0, 1e-9);
}

TEST(Lattice, CubicTilesTheBoxInEveryDimension) {
  check_lattice<1>(LatticeKind::Cubic, Vec<1>{{1.0}}, 50.0, 0.02);
  check_lattice<2>(LatticeKind::Cubic, Vec<2>{{1.0, 0.5}}, 400.0, 0.05);
  check_lattice<3>(LatticeKind::Cubic, Vec<3>{{1.0, 0.5, 0.5}}, 4096.0, 0.07);
}

TEST(Lattice, HexagonalTilesThePeriodicSquare) {
  check_lattice<2>(LatticeKind::Hexagonal, Vec<2>{{1.0, 1.0}}, 32.0 * 32.0, 0.05);
  // Triangular packing: six neighbours at the nearest distance.
  Box<2> box{Vec<2>{{1.0, 1.0}}, {true, true}};
  const auto points = fill_box<2>(LatticeKind::Hexagonal, box.length, 20.0 * 20.0);
  const double d = nearest_distances(points, box)[0];
  int count = 0;
  for (const auto& x : points) count += norm(box.separation(points[0], x)) < 1.05 * d;
  EXPECT_EQ(count, 1 + 6);
}

TEST(Lattice, ClosePackedTilesThePeriodicCube) {
  check_lattice<3>(LatticeKind::ClosePacked, Vec<3>{{1.0, 1.0, 1.0}}, 12.0 * 12.0 * 12.0, 0.08);
  // Close packing: twelve neighbours within a few per cent of the nearest distance.
  Box<3> box{Vec<3>{{1.0, 1.0, 1.0}}, {true, true, true}};
  const auto points = fill_box<3>(LatticeKind::ClosePacked, box.length, 10.0 * 10.0 * 10.0);
  const double d = nearest_distances(points, box)[0];
  int count = 0;
  for (const auto& x : points) count += norm(box.separation(points[0], x)) < 1.1 * d;
  EXPECT_EQ(count, 1 + 12);
}

TEST(Lattice, PackingsExistOnlyInTheirDimension) {
  EXPECT_THROW(fill_box<3>(LatticeKind::Hexagonal, Vec<3>{{1, 1, 1}}, 1000.0),
               std::invalid_argument);
  EXPECT_THROW(fill_box<2>(LatticeKind::ClosePacked, Vec<2>{{1, 1}}, 100.0), std::invalid_argument);
}

}  // namespace
}  // namespace kilonova
