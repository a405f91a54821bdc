// Special-relativistic SPH bodies and loops against independent references:
// characteristic speeds against velocity addition and the boosted sound
// front, the pair rates against the Newtonian pair force in the limit v, P
// << 1, N summation on a moving lattice, and exact conservation of the
// summed nu S and nu epsilon by the force loop on a random particle set.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "eos/ideal_gas.hpp"
#include "hydro/density.hpp"
#include "hydro/forces.hpp"
#include "problems/lattice.hpp"
#include "relativity/sr_forces.hpp"
#include "relativity/sr_physics.hpp"
#include "relativity/sr_state.hpp"

namespace kilonova {
namespace {

TEST(CharacteristicSpeeds, OneDimensionalAreVelocityAdditions) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const double v = 2.0 * uniform(rng) - 1.0, cs = uniform(rng) / std::sqrt(3.0);
    const CharacteristicSpeeds l = characteristic_speeds(v, v * v, cs);
    EXPECT_NEAR(l.plus, (v + cs) / (1.0 + v * cs), 1e-14);
    EXPECT_NEAR(l.minus, (v - cs) / (1.0 - v * cs), 1e-14);
    EXPECT_NEAR(particle_signal_speed(v, v * v, cs),
                std::max((v + cs) / (1.0 + v * cs), (cs - v) / (1.0 - v * cs)), 1e-14);
  }
}

// A plane wave with normal e travels at the support function of the sound
// front: the rest-frame circle of radius c_s, boosted by v (relativistic
// velocity addition), and its largest projection on e.
double boosted_front_speed(const Vec<2>& v, double cs, const Vec<2>& e) {
  const double speed = norm(v), gamma = 1.0 / std::sqrt(1.0 - speed * speed);
  const Vec<2> along = v * (1.0 / speed);
  const Vec<2> across{{-along[1], along[0]}};
  // The projection is smooth in the rest-frame angle: a fine scan, then
  // golden-section refinement around the best sample.
  auto projection = [&](double theta) {
    const double c_par = cs * std::cos(theta), c_perp = cs * std::sin(theta);
    const double denominator = 1.0 + speed * c_par;
    const Vec<2> w =
        along * ((c_par + speed) / denominator) + across * (c_perp / (gamma * denominator));
    return dot(w, e);
  };
  const int samples = 4096;
  int best = 0;
  for (int i = 1; i < samples; ++i)
    if (projection(2 * std::numbers::pi * i / samples) >
        projection(2 * std::numbers::pi * best / samples))
      best = i;
  double lo = 2 * std::numbers::pi * (best - 1) / samples;
  double hi = 2 * std::numbers::pi * (best + 1) / samples;
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 200; ++it) {
    const double m1 = hi - ratio * (hi - lo), m2 = lo + ratio * (hi - lo);
    (projection(m1) < projection(m2) ? lo : hi) = projection(m1) < projection(m2) ? m1 : m2;
  }
  return projection(0.5 * (lo + hi));
}

TEST(CharacteristicSpeeds, MatchTheBoostedSoundFrontInTwoDimensions) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const double speed = 0.995 * uniform(rng), angle = 2 * std::numbers::pi * uniform(rng);
    const Vec<2> v{{speed * std::cos(angle), speed * std::sin(angle)}};
    const double e_angle = 2 * std::numbers::pi * uniform(rng);
    const Vec<2> e{{std::cos(e_angle), std::sin(e_angle)}};
    const double cs = 0.05 + 0.5 * uniform(rng);
    const CharacteristicSpeeds l = characteristic_speeds(dot(v, e), norm2(v), cs);
    EXPECT_NEAR(l.plus, boosted_front_speed(v, cs, e), 1e-9) << speed << " " << cs;
    EXPECT_NEAR(l.minus, -boosted_front_speed(v, cs, e * -1.0), 1e-9) << speed << " " << cs;
    EXPECT_LT(sr_signal_velocity<2>(v, cs, Vec<2>{}, cs, e), 1.0);
  }
}

TEST(CharacteristicSpeeds, NewtonianLimitIsVPlusMinusCs) {
  const double v_par = 2e-4, v2 = 5e-8, cs = 1e-3;
  const CharacteristicSpeeds l = characteristic_speeds(v_par, v2, cs);
  // The corrections are third order in the speeds (-v c (v + c) in 1D).
  const double third_order = std::pow(std::sqrt(v2) + cs, 3);
  EXPECT_NEAR(l.plus, v_par + cs, third_order);
  EXPECT_NEAR(l.minus, v_par - cs, third_order);
  EXPECT_GT(std::abs(l.plus - (v_par + cs)), 0.0);
}

// The inviscid pair rates are exactly the Newtonian pair force's dv/dt and
// d(u + v^2/2)/dt when S -> v and P/N^2 -> P/rho^2 (same kernel gradients).
TEST(SrPairRates, EqualNewtonianMomentumAndTotalEnergyRates) {
  const Vec<3> v_a{{0.3, -0.1, 0.2}}, v_b{{-0.2, 0.4, 0.1}};
  const Vec<3> g_a{{0.7, -1.1, 0.4}}, g_b{{0.5, -0.9, 0.3}};
  const double m_b = 0.37, term_a = 1.3, term_b = 0.8;
  // Newtonian grad-h pair terms (Price 2012, eqs. 84-85) without viscosity.
  const Vec<3> dv_dt = (g_a * term_a + g_b * term_b) * (-m_b);
  const double du_dt = m_b * term_a * dot(v_a - v_b, g_a);
  const CanonicalRates<3> r = sr_pressure_rates<3>(m_b, term_a, term_b, v_a, v_b, g_a, g_b);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.dS[i], dv_dt[i], 1e-15);
  EXPECT_NEAR(r.depsilon, du_dt + dot(v_a, dv_dt), 1e-15);
}

TEST(SrDissipation, ActsOnApproachingPairsOnlyAndIsSymmetric) {
  const Vec<2> e{{0.6, 0.8}}, grad{{-0.9, -1.2}};  // grad_a W along e, dW/dr < 0
  const DissipationState<2> a{{{-0.5, 0.1}}, 2.1, 0.3}, b{{{0.4, -0.2}}, 1.4, 0.05};
  const double nu = 0.01, K = 0.5, vsig = 0.9, N_bar = 3.0;
  const CanonicalRates<2> ab = sr_dissipation_rates<2>(nu, K, vsig, N_bar, e, a, b, grad);
  const CanonicalRates<2> ba =
      sr_dissipation_rates<2>(nu, K, vsig, N_bar, e * -1.0, b, a, grad * -1.0);
  // (v_a - v_b).e < 0: approaching; the momentum change brakes the approach.
  EXPECT_LT(dot(a.v - b.v, e), 0.0);
  EXPECT_GT(dot(ab.dS, e), 0.0);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(ab.dS[i] + ba.dS[i], 0.0, 1e-16);
  EXPECT_NEAR(ab.depsilon + ba.depsilon, 0.0, 1e-16);
  EXPECT_NE(ab.depsilon, 0.0);
  // Receding (swap the velocities): nothing.
  const DissipationState<2> a2{b.v, a.enthalpy, a.pressure_over_N},
      b2{a.v, b.enthalpy, b.pressure_over_N};
  const CanonicalRates<2> receding = sr_dissipation_rates<2>(nu, K, vsig, N_bar, e, a2, b2, grad);
  EXPECT_EQ(receding.depsilon, 0.0);
  EXPECT_EQ(norm(receding.dS), 0.0);
}

template <int D>
struct SrGas {
  Particles<D> p;
  Box<D> box;
  Octree<D> tree;
  std::vector<std::uint64_t> keys;
};

template <int D>
void build_tree(SrGas<D>& g) {
  g.p.store_groups(field_group::relativistic);
  const auto order = Octree<D>::morton_order(g.p.x, g.keys);
  g.p.permute(order);
  g.tree.build(g.p.x, g.keys, g.box);
}

// A 1D lattice of rest-frame spacing s moving at v is contracted to s / gamma:
// the summed N is gamma times the summed density at rest (which is nu / s up
// to the kernel's lattice error, 0.18% for M4 at eta = 1.2), and a particle
// of that N with the moving state's S and epsilon recovers the rest density.
TEST(SrDensity, MovingLatticeGivesGammaTimesRestDensity) {
  const IdealGas eos(5.0 / 3.0);
  double at_rest = 0.0;
  for (double v : {0.0, 0.6, 0.99}) {
    const double gamma = 1.0 / std::sqrt(1.0 - v * v);
    const long count = 200;
    const double s = 1.0 / count, nu = 0.01, n = nu / s;
    SrGas<1> g;
    g.box.length = Vec<1>{{1.0 / gamma}};
    g.box.periodic = {true};
    const auto x = cubic_lattice<1>(Vec<1>{}, Vec<1>{{s / gamma}}, {count});
    g.p.resize(x.size());
    for (std::size_t a = 0; a < x.size(); ++a) {
      g.p.x[a] = x[a], g.p.m[a] = nu, g.p.h[a] = 1.2 * s, g.p.v[a] = Vec<1>{{v}};
      g.p.id[a] = a + 1;
    }
    build_tree(g);
    SphConfig config;
    compute_density<CubicSplineM4, 1>(g.p, g.tree, config);
    if (v == 0.0) at_rest = g.p.rho[0];
    EXPECT_NEAR(at_rest, n, 2e-3 * n);
    for (std::size_t a = 0; a < g.p.size(); ++a) {
      EXPECT_NEAR(g.p.rho[a], gamma * at_rest, 1e-12 * gamma * n) << v;
      const Conserved<1> c = conserved_from_primitive<1>(at_rest, 0.1, g.p.v[a], eos);
      const Primitive<1> p = recover_primitive<1>({g.p.rho[a], c.S, c.epsilon}, eos, 0.0);
      EXPECT_NEAR(p.density, at_rest, 1e-12 * n) << v;
      EXPECT_NEAR(p.lorentz_factor, gamma, 1e-12 * gamma) << v;
    }
  }
}

// Random 2D periodic gas with relativistic velocities and a range of
// pressures: the force loop and the pressure work conserve sum nu S and
// sum nu epsilon to round-off, with and without grad-h.
TEST(SrForces, ConserveMomentumAndEnergyToRoundOff) {
  for (bool grad_h : {false, true}) {
    SrGas<2> g;
    const long per_axis = 20;
    g.box.length = Vec<2>{{1.0, 1.0}};
    g.box.periodic = {true, true};
    const double s = 1.0 / per_axis;
    auto x = cubic_lattice<2>(Vec<2>{}, Vec<2>{{s, s}}, {per_axis, per_axis});
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    g.p.resize(x.size());
    for (std::size_t a = 0; a < x.size(); ++a) {
      for (int i = 0; i < 2; ++i) x[a][i] += 0.3 * s * u(rng);
      g.p.x[a] = g.box.wrap(x[a]);
      g.p.m[a] = 1e-3 * (1.0 + 0.3 * u(rng));
      g.p.h[a] = 1.2 * s;
      g.p.id[a] = a + 1;
    }
    build_tree(g);
    SphConfig config;
    config.grad_h = grad_h;
    compute_density<CubicSplineM4, 2>(g.p, g.tree, config);
    const IdealGas eos(5.0 / 3.0);
    std::vector<Vec<2>> velocity(g.p.size());
    for (std::size_t a = 0; a < g.p.size(); ++a) {
      g.p.N[a] = g.p.rho[a];
      const Vec<2> v{{0.6 * u(rng), 0.6 * u(rng)}};
      const double gamma = 1.0 / std::sqrt(1.0 - norm2(v));
      const double n = g.p.N[a] / gamma, internal = std::pow(10.0, 2.0 * u(rng));
      const EosState st = eos.evaluate(n, internal);
      velocity[a] = v;
      g.p.P[a] = st.pressure;
      g.p.enthalpy[a] = 1.0 + internal + st.pressure / n;
      g.p.cs[a] = relativistic_sound_speed(st, st.pressure, g.p.enthalpy[a]);
    }
    g.tree.update_h_max(g.p.h);
    const auto all = evolved_particles(g.p);
    compute_sr_forces<CubicSplineM4, 2>(g.p, velocity, g.tree, config, all);
    std::vector<double> work;
    sr_pressure_work<CubicSplineM4, 2>(g.p, velocity, g.tree, config, all, work);
    Vec<2> momentum{}, momentum_scale{};
    double energy = 0.0, energy_scale = 0.0;
    for (std::size_t a = 0; a < g.p.size(); ++a) {
      momentum += g.p.a[a] * g.p.m[a];  // dS/dt
      for (int i = 0; i < 2; ++i) momentum_scale[i] += std::abs(g.p.a[a][i] * g.p.m[a]);
      energy += g.p.m[a] * (work[a] + g.p.depsilon[a]);
      energy_scale += g.p.m[a] * (std::abs(work[a]) + std::abs(g.p.depsilon[a]));
    }
    for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(momentum[i]), 1e-13 * momentum_scale[i]);
    EXPECT_LT(std::abs(energy), 1e-13 * energy_scale);
    EXPECT_GT(energy_scale, 0.0);
  }
}

}  // namespace
}  // namespace kilonova
