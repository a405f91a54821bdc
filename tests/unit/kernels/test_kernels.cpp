// Kernels: normalisation, compact support, positivity and derivatives
// against numerical differentiation, for every kernel in 1D/2D/3D.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kernels/kernels.hpp"

namespace kilonova {
namespace {

// Composite Simpson rule on [a, b] with n (even) intervals.
template <class F>
double simpson(F&& f, double a, double b, int n) {
  const double dx = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += f(a + i * dx) * (i % 2 ? 4.0 : 2.0);
  return sum * dx / 3.0;
}

// Integral of W over all space, as a radial integral split at integer q so
// that each piece of the piecewise polynomial is integrated smoothly.
template <class Kernel, int D>
double kernel_volume_integral(double h) {
  auto integrand = [h](double r) {
    const double shell =
        D == 1 ? 2.0 : (D == 2 ? 2.0 * std::numbers::pi * r : 4.0 * std::numbers::pi * r * r);
    return shell * kernel_value<Kernel, D>(r, h);
  };
  double total = 0.0;
  for (int piece = 0; piece < static_cast<int>(Kernel::support); ++piece)
    total += simpson(integrand, piece * h, (piece + 1) * h, 4000);
  return total;
}

template <class Kernel>
class KernelTest : public ::testing::Test {};

using AllKernels =
    ::testing::Types<CubicSplineM4, QuinticSplineM6, WendlandC2, WendlandC4, WendlandC6>;
TYPED_TEST_SUITE(KernelTest, AllKernels);

template <class Kernel, int D>
void check_normalisation() {
  for (double h : {0.37, 1.0, 2.5})
    EXPECT_NEAR((kernel_volume_integral<Kernel, D>(h)), 1.0, 1e-8) << Kernel::name << " D=" << D;
}

TYPED_TEST(KernelTest, NormalisedInEveryDimension) {
  check_normalisation<TypeParam, 1>();
  check_normalisation<TypeParam, 2>();
  check_normalisation<TypeParam, 3>();
}

template <class Kernel, int D>
void check_support_and_sign() {
  const double h = 0.8, reach = Kernel::support * h;
  EXPECT_EQ((kernel_value<Kernel, D>(reach, h)), 0.0);
  EXPECT_EQ((kernel_value<Kernel, D>(1.5 * reach, h)), 0.0);
  EXPECT_EQ((kernel_dr<Kernel, D>(reach * 1.001, h)), 0.0);
  EXPECT_NEAR((kernel_value<Kernel, D>(reach * (1 - 1e-6), h)), 0.0, 1e-12);
  for (int i = 0; i < 1000; ++i) {
    const double r = reach * i / 1000.0;
    EXPECT_GT((kernel_value<Kernel, D>(r, h)), 0.0) << Kernel::name << " r=" << r;
    EXPECT_LE((kernel_dr<Kernel, D>(r, h)), 0.0) << Kernel::name << " r=" << r;
  }
}

TYPED_TEST(KernelTest, CompactSupportPositiveAndDecreasing) {
  check_support_and_sign<TypeParam, 1>();
  check_support_and_sign<TypeParam, 2>();
  check_support_and_sign<TypeParam, 3>();
}

template <class Kernel, int D>
void check_derivatives() {
  const double h = 1.3, step = 1e-6;
  for (int i = 1; i < 200; ++i) {
    const double r = Kernel::support * h * i / 200.0;
    const double dr_numeric =
        (kernel_value<Kernel, D>(r + step, h) - kernel_value<Kernel, D>(r - step, h)) / (2 * step);
    const double dh_numeric =
        (kernel_value<Kernel, D>(r, h + step) - kernel_value<Kernel, D>(r, h - step)) / (2 * step);
    const double scale = kernel_value<Kernel, D>(0.0, h) / h;
    EXPECT_NEAR((kernel_dr<Kernel, D>(r, h)), dr_numeric, 1e-7 * scale)
        << Kernel::name << " D=" << D;
    EXPECT_NEAR((kernel_dh<Kernel, D>(r, h)), dh_numeric, 1e-7 * scale)
        << Kernel::name << " D=" << D;
  }
}

TYPED_TEST(KernelTest, DerivativesMatchFiniteDifferences) {
  check_derivatives<TypeParam, 1>();
  check_derivatives<TypeParam, 2>();
  check_derivatives<TypeParam, 3>();
}

TEST(KernelTest, M4MatchesTheCorrectedSeedFormula) {
  // w(q) = 1 - 3/2 q^2 + 3/4 q^3 on [0,1), 1/4 (2-q)^3 on [1,2); sigma_3D = 1/pi.
  const double h = 1.0;
  EXPECT_DOUBLE_EQ((kernel_value<CubicSplineM4, 3>(0.0, h)), 1.0 / std::numbers::pi);
  EXPECT_DOUBLE_EQ((kernel_value<CubicSplineM4, 3>(0.5, h)),
                   (1.0 - 1.5 * 0.25 + 0.75 * 0.125) / std::numbers::pi);
  EXPECT_DOUBLE_EQ((kernel_value<CubicSplineM4, 1>(1.5, h)), 2.0 / 3.0 * 0.25 * 0.125);
}

TEST(KernelTest, DispatchByName) {
  for (const auto& name : kernel_names())
    EXPECT_EQ(with_kernel(name, [](auto k) { return std::string(k.name); }), name);
  EXPECT_THROW(with_kernel("M5", [](auto) { return 0; }), InputError);
}

}  // namespace
}  // namespace kilonova
