// Primitive recovery of special-relativistic SPH (Rosswog 2010): random
// primitive states -> conserved -> recovered for ideal gases and a hybrid
// piecewise polytrope in 1D/2D/3D, against a tolerance that is 1e-10 plus the
// conditioning of u in the conserved variables; the Newtonian limit of the
// conserved variables; the shock-tube states at rest; and the inputs with no
// physical solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "eos/ideal_gas.hpp"
#include "eos/piecewise_polytrope.hpp"
#include "relativity/primitive_recovery.hpp"

namespace kilonova {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();

double relative(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

// A two-piece hybrid polytrope in code units (c = 1): Gamma = 2 below n = 1,
// 2.5 above, K0 = 1e-4, thermal Gamma_th = 1.75. Its cold curve is causal for
// n < ~500; the states below have n <= 20, so every trial density between n
// and N = gamma n <= 400 is causal and the root is unique (an EOS that turns
// acausal between n and N can give f(P) further, unphysical roots).
std::unique_ptr<EquationOfState> hybrid_polytrope() {
  const double gammas[] = {2.0, 2.5}, breaks[] = {1.0};
  return std::make_unique<PiecewisePolytrope>("hybrid", polytrope_pieces(1e-4, gammas, breaks),
                                              1.75);
}

struct Case {
  std::string name;
  std::function<std::unique_ptr<EquationOfState>()> make;
  bool cold_curve;   // u = u_cold(n) + u_th for the hybrid
  double log_n_max;  // n in [1e-4, 10^log_n_max]
};

std::vector<Case> cases() {
  return {{"ideal 5/3", [] { return std::make_unique<IdealGas>(5.0 / 3.0); }, false, 2.0},
          {"ideal 4/3", [] { return std::make_unique<IdealGas>(4.0 / 3.0); }, false, 2.0},
          {"hybrid polytrope", hybrid_polytrope, true, std::log10(20.0)}};
}

struct Worst {
  double v = 0.0, n = 0.0, gamma = 0.0;  // relative errors
  double u = 0.0, P = 0.0;               // relative errors
  double conserved = 0.0;                // of (N, S, epsilon) recomputed from the result
  double u_ratio = 0.0, P_ratio = 0.0;   // error / (eps * conditioning)
  double u_well = 0.0, P_well = 0.0;     // worst where eps * conditioning < 1e-12
  int iterations_exact_guess = 0, iterations_exact_guess_well = 0, iterations = 0;
  int states = 0;
};

template <int D>
Vec<D> random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Vec<D> e;
  double r2 = 0.0;
  while (!(r2 > 1e-6)) {
    for (int i = 0; i < D; ++i) e[i] = normal(rng);
    r2 = norm2(e);
  }
  return e * (1.0 / std::sqrt(r2));
}

// Draws primitive states, maps them to conserved variables and back. The
// conserved variables fix u only to ~ eps gamma^2 w absolute (epsilon carries
// 1 + u, and q^2 - S^2 = w^2 cancels by gamma^2), so the bound on u and P is
// 1e-10 plus a multiple of that conditioning.
template <int D>
void round_trip(const Case& cs, int count, std::uint64_t seed, Worst& worst) {
  const auto eos = cs.make();
  const auto* hybrid = dynamic_cast<const PiecewisePolytrope*>(eos.get());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  constexpr double bound_factor = 16.0;
  for (int k = 0; k < count; ++k) {
    double gamma;
    if (k % 50 == 0) {
      gamma = 1.0 + 1e-12;  // v -> 0
    } else if (k % 10 == 0) {
      gamma = 1.0 + std::pow(10.0, -12.0 + 9.0 * uniform(rng));  // gamma - 1 in [1e-12, 1e-3]
    } else {
      gamma = std::pow(20.0, uniform(rng));  // up to 20
    }
    const double speed = std::sqrt((gamma - 1.0) * (gamma + 1.0)) / gamma;
    const Vec<D> v = random_direction<D>(rng) * speed;
    const double n = std::pow(10.0, -4.0 + (cs.log_n_max + 4.0) * uniform(rng));
    const double u_th = std::pow(10.0, -8.0 + 11.0 * uniform(rng));
    const double u = cs.cold_curve ? hybrid->cold_energy(n) + u_th : u_th;
    const EosState truth = eos->evaluate(n, u);
    const double P = truth.pressure;
    const double w = 1.0 + u + P / n;
    const double gamma_v = 1.0 / std::sqrt(1.0 - norm2(v));

    const Conserved<D> c = conserved_from_primitive(n, u, v, *eos);
    const double guesses[] = {P, P * std::pow(2.0, 2.0 * uniform(rng) - 1.0),
                              std::numeric_limits<double>::quiet_NaN()};
    for (int g = 0; g < 3; ++g) {
      const Primitive<D> p = recover_primitive(c, *eos, guesses[g]);
      double dv = 0.0;
      for (int i = 0; i < D; ++i) dv = std::max(dv, std::abs(p.velocity[i] - v[i]));
      const double err_v = speed > 0.0 ? dv / speed : dv;
      const double err_n = relative(p.density, n), err_gamma = relative(p.lorentz_factor, gamma_v);
      const double err_u = relative(p.internal_energy, u), err_P = relative(p.pressure, P);
      const double kappa_u = gamma_v * gamma_v * w / u;
      const double kappa_P =
          gamma_v * gamma_v * (w * truth.dP_du_at_rho + n * truth.dP_drho_at_u) / P;
      const std::string where = cs.name + ", D = " + std::to_string(D) + ", state " +
                                std::to_string(k) + ", guess " + std::to_string(g) +
                                ": gamma = " + std::to_string(gamma_v) +
                                ", n = " + std::to_string(n) + ", u = " + std::to_string(u);
      EXPECT_LE(err_v, 1e-10) << where;
      EXPECT_LE(err_n, 1e-10) << where;
      EXPECT_LE(err_gamma, 1e-10) << where;
      EXPECT_LE(err_u, 1e-10 + bound_factor * eps * kappa_u) << where;
      EXPECT_LE(err_P, 1e-10 + bound_factor * eps * kappa_P) << where;
      EXPECT_NEAR(p.enthalpy, 1.0 + p.internal_energy + p.pressure / p.density, 1e-13 * w) << where;
      // The conserved variables of the recovered state: the quantities the
      // data fix, to 1e-10 whatever the conditioning of u and P.
      const Conserved<D> back =
          conserved_from_primitive(p.density, p.internal_energy, p.velocity, *eos);
      const double err_conserved =
          std::max({relative(back.N, c.N), relative(back.epsilon, c.epsilon),
                    norm(c.S) > 0.0 ? norm(back.S - c.S) / norm(c.S) : norm(back.S)});
      EXPECT_LE(err_conserved, 1e-10) << where;
      worst.conserved = std::max(worst.conserved, err_conserved);
      worst.v = std::max(worst.v, err_v);
      worst.n = std::max(worst.n, err_n);
      worst.gamma = std::max(worst.gamma, err_gamma);
      worst.u = std::max(worst.u, err_u);
      worst.P = std::max(worst.P, err_P);
      worst.u_ratio = std::max(worst.u_ratio, err_u / (eps * kappa_u));
      worst.P_ratio = std::max(worst.P_ratio, err_P / (eps * kappa_P));
      if (eps * kappa_u < 1e-12) worst.u_well = std::max(worst.u_well, err_u);
      if (eps * kappa_P < 1e-12) worst.P_well = std::max(worst.P_well, err_P);
      if (g == 0)
        worst.iterations_exact_guess = std::max(worst.iterations_exact_guess, p.iterations);
      worst.iterations = std::max(worst.iterations, p.iterations);
      ++worst.states;
    }
  }
}

TEST(PrimitiveRecovery, RandomStatesRoundTrip) {
  std::uint64_t seed = 20100907;
  for (const Case& cs : cases()) {
    Worst worst;
    round_trip<1>(cs, 1000, seed++, worst);
    round_trip<2>(cs, 1000, seed++, worst);
    round_trip<3>(cs, 1000, seed++, worst);
    std::printf(
        "[ recovery ] %-16s %d recoveries: worst relative error v %.1e n %.1e gamma %.1e "
        "u %.1e P %.1e; u, P over eps*conditioning %.2f, %.2f; u, P where "
        "well conditioned (<1e-12) %.1e, %.1e; conserved round trip %.1e; EOS calls max %d "
        "(exact guess %d)\n",
        cs.name.c_str(), worst.states, worst.v, worst.n, worst.gamma, worst.u, worst.P,
        worst.u_ratio, worst.P_ratio, worst.u_well, worst.P_well, worst.conserved, worst.iterations,
        worst.iterations_exact_guess);
    EXPECT_EQ(worst.states, 9000);
    EXPECT_LE(worst.u_well, 1e-10) << cs.name;
    EXPECT_LE(worst.P_well, 1e-10) << cs.name;
    // A guess at the root of a well-conditioned state converges with one Newton
    // step and the final evaluation (ill-conditioned ones bisect through the noise).
    EXPECT_LE(worst.iterations_exact_guess_well, 3) << cs.name;
    EXPECT_LE(worst.iterations, 40) << cs.name;
  }
}

// c_s^2 = (dP/drho + P/rho^2 dP/du) / w is Gamma P / (n w) for the ideal gas
// (Marti & Mueller's c_s^2 = Gamma P / (rho h)), and below 1.
TEST(PrimitiveRecovery, IdealGasSoundSpeed) {
  for (double Gamma : {5.0 / 3.0, 4.0 / 3.0}) {
    const IdealGas eos(Gamma);
    for (double u : {1e-6, 0.1, 2.0, 1e3}) {
      const Vec<3> v{{0.3, -0.5, 0.6}};
      const Primitive<3> p = recover_primitive(conserved_from_primitive(3.0, u, v, eos), eos, 1.0);
      const double expected2 = Gamma * p.pressure / (p.density * p.enthalpy);
      EXPECT_NEAR(p.sound_speed * p.sound_speed, expected2, 1e-12 * expected2) << u;
      EXPECT_LT(p.sound_speed, std::sqrt(Gamma - 1.0));
    }
  }
}

// v << 1, u << 1: S = v (1 + u + P/n + v^2/2 + ...), and
// epsilon = 1 + u + v^2/2 + [v^2 (u/2 + P/n) + 3 v^4 / 8] + ...
TEST(PrimitiveRecovery, NewtonianLimit) {
  const IdealGas eos(5.0 / 3.0);
  for (double speed : {1e-3, 3e-4, 1e-4}) {
    for (double u : {1e-3, 1e-4}) {
      const Vec<3> e{{2.0 / 3.0, -1.0 / 3.0, 2.0 / 3.0}};
      const Vec<3> v = e * speed;
      const double n = 2.5, P = eos.evaluate(n, u).pressure, x = P / n, v2 = speed * speed;
      const Conserved<3> c = conserved_from_primitive(n, u, v, eos);
      const double first = u + x + v2 / 2.0;  // S/v - 1 to leading order
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(c.S[i] / v[i] - 1.0, first, 1e-5 * first) << speed << " " << u;
      }
      EXPECT_NEAR(c.N, n * (1.0 + v2 / 2.0), 1e-6 * n * v2);
      const double newtonian = 1.0 + u + v2 / 2.0;
      const double second = v2 * (u / 2.0 + x) + 3.0 / 8.0 * v2 * v2;
      EXPECT_LE(std::abs(c.epsilon - newtonian), 2.0 * second) << speed << " " << u;
      EXPECT_NEAR(c.epsilon - newtonian, second, 1e-3 * second) << speed << " " << u;
      const Primitive<3> p = recover_primitive(c, eos, 0.5 * P);
      EXPECT_NEAR(p.internal_energy, u, 1e-11 * u);
      EXPECT_NEAR(p.pressure, P, 1e-11 * P);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.velocity[i], v[i], 1e-13 * speed);
    }
  }
}

// Rosswog's shock tube (Marti & Mueller problem 1), Gamma = 5/3, at rest:
// [P, N] = [40/3, 10] (u = 2) and [1e-6, 1] (u = 1.5e-6).
TEST(PrimitiveRecovery, ShockTubeStatesAtRest) {
  const IdealGas eos(5.0 / 3.0);
  const Vec<2> rest{};
  {
    const double u = 2.0;
    EXPECT_DOUBLE_EQ(eos.internal_energy(10.0, 40.0 / 3.0), u);
    const Conserved<2> c = conserved_from_primitive(10.0, u, rest, eos);
    EXPECT_EQ(c.N, 10.0);
    EXPECT_EQ(c.S[0], 0.0);
    EXPECT_EQ(c.epsilon, 1.0 + u);
    for (double guess : {40.0 / 3.0, 1.0, 1e3, std::numeric_limits<double>::quiet_NaN()}) {
      const Primitive<2> p = recover_primitive(c, eos, guess);
      EXPECT_EQ(p.density, 10.0);
      EXPECT_EQ(p.internal_energy, u);
      EXPECT_EQ(p.lorentz_factor, 1.0);
      EXPECT_EQ(p.velocity[0], 0.0);
      EXPECT_EQ(p.velocity[1], 0.0);
      EXPECT_EQ(p.pressure, ideal_gas_pressure(10.0, u, 5.0 / 3.0));
      EXPECT_DOUBLE_EQ(p.pressure, 40.0 / 3.0);
      EXPECT_DOUBLE_EQ(p.enthalpy, 1.0 + 2.0 + 4.0 / 3.0);
    }
  }
  {
    const double u = eos.internal_energy(1.0, 1e-6);
    const Conserved<2> c = conserved_from_primitive(1.0, u, rest, eos);
    for (double guess : {1e-6, 1.0, 1e-12, std::numeric_limits<double>::quiet_NaN()}) {
      const Primitive<2> p = recover_primitive(c, eos, guess);
      EXPECT_EQ(p.density, 1.0);
      EXPECT_EQ(p.lorentz_factor, 1.0);
      // Exact up to what epsilon = 1 + u holds: u = epsilon - 1 exactly.
      EXPECT_EQ(p.internal_energy, c.epsilon - 1.0);
      EXPECT_EQ(p.pressure, ideal_gas_pressure(1.0, c.epsilon - 1.0, 5.0 / 3.0));
      EXPECT_NEAR(p.pressure, 1e-6, eps * c.epsilon / u * 1e-6);
    }
  }
}

// Cold matter at rest (u = 0, P = 0) is a valid state.
TEST(PrimitiveRecovery, ColdStateAtRest) {
  const IdealGas eos(5.0 / 3.0);
  const Conserved<1> c = conserved_from_primitive(2.0, 0.0, Vec<1>{}, eos);
  const Primitive<1> p = recover_primitive(c, eos, 1.0);
  EXPECT_EQ(p.pressure, 0.0);
  EXPECT_EQ(p.internal_energy, 0.0);
  EXPECT_EQ(p.density, 2.0);
}

template <int D>
void expect_failure(const Conserved<D>& c, const EquationOfState& eos, const std::string& fragment,
                    double guess = 1.0, int max_iterations = 100) {
  try {
    const Primitive<D> p = recover_primitive(c, eos, guess, 1e-14, max_iterations);
    ADD_FAILURE() << "no exception for N = " << c.N << ", epsilon = " << c.epsilon
                  << "; returned P = " << p.pressure << ", u = " << p.internal_energy;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("primitive recovery failed: N = "), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(PrimitiveRecovery, UnphysicalInputThrows) {
  const IdealGas eos(5.0 / 3.0);
  const auto hybrid = hybrid_polytrope();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const EquationOfState* eoses[] = {&eos, hybrid.get()};
  for (const EquationOfState* e : eoses) {
    expect_failure(Conserved<1>{0.0, Vec<1>{{0.1}}, 2.0}, *e, "N must be positive");
    expect_failure(Conserved<2>{-1.0, Vec<2>{{0.1, 0.0}}, 2.0}, *e, "N must be positive");
    expect_failure(Conserved<3>{nan, Vec<3>{{0.1, 0.0, 0.0}}, 2.0}, *e, "non-finite");
    expect_failure(Conserved<3>{1.0, Vec<3>{{0.1, nan, 0.0}}, 2.0}, *e, "non-finite");
    expect_failure(Conserved<2>{1.0, Vec<2>{{0.1, 0.0}}, inf}, *e, "non-finite");
    expect_failure(Conserved<1>{1.0, Vec<1>{{inf}}, 2.0}, *e, "non-finite");
    // Negative u implied: epsilon < 1 at rest and moving, epsilon = 1 moving.
    expect_failure(Conserved<1>{1.0, Vec<1>{}, 0.9}, *e, "negative internal energy");
    expect_failure(Conserved<3>{1.0, Vec<3>{{0.2, 0.1, 0.0}}, 0.99}, *e,
                   "negative internal energy");
    expect_failure(Conserved<2>{1.0, Vec<2>{{1e-3, 0.0}}, 1.0}, *e, "negative internal energy");
    // |S| so large that no |v| < 1 state with u >= 0 satisfies P = P_eos.
    expect_failure(Conserved<1>{1.0, Vec<1>{{100.0}}, 2.0}, *e, "no pressure gives");
    expect_failure(Conserved<3>{1.0, Vec<3>{{30.0, -40.0, 0.0}}, 2.0}, *e, "no pressure gives",
                   nan);
    expect_failure(Conserved<2>{5.0, Vec<2>{{0.0, 3.0}}, 1.01}, *e, "no pressure gives", 1e-3);
  }
  // A root exists, but one iteration from a poor guess cannot reach it.
  const Conserved<3> c = conserved_from_primitive(1.0, 1.0, Vec<3>{{0.5, 0.5, 0.5}}, eos);
  expect_failure(c, eos, "no convergence in 1 iterations", 1e3, 1);
  EXPECT_NO_THROW(recover_primitive(c, eos, 1e3));
}

TEST(PrimitiveRecovery, ConservedFromPrimitiveRejectsUnphysicalStates) {
  const IdealGas eos(5.0 / 3.0);
  EXPECT_THROW(conserved_from_primitive(0.0, 1.0, Vec<1>{{0.1}}, eos), std::runtime_error);
  EXPECT_THROW(conserved_from_primitive(1.0, -1e-3, Vec<1>{{0.1}}, eos), std::runtime_error);
  EXPECT_THROW(conserved_from_primitive(1.0, 1.0, Vec<2>{{0.6, 0.8}}, eos), std::runtime_error);
  EXPECT_THROW(conserved_from_primitive(1.0, std::nan(""), Vec<1>{{0.1}}, eos), std::runtime_error);
}

}  // namespace
}  // namespace kilonova
