// Ideal gas: P = (gamma - 1) rho u, the sound speed against the adiabatic
// derivative dP/drho by finite differences, the inverse (rho, P) -> u, and
// the batched call against the scalar functions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "eos/ideal_gas.hpp"

namespace kilonova {
namespace {

const double gammas[] = {5.0 / 3.0, 1.4, 4.0 / 3.0, 1.1, 2.0};

TEST(IdealGas, Pressure) {
  for (double gamma : gammas) {
    EXPECT_DOUBLE_EQ(ideal_gas_pressure(1.0, 1.0, gamma), gamma - 1.0);
    EXPECT_DOUBLE_EQ(ideal_gas_pressure(2.0, 3.0, gamma), 6.0 * (gamma - 1.0));
    EXPECT_EQ(ideal_gas_pressure(0.0, 3.0, gamma), 0.0);
    EXPECT_EQ(ideal_gas_pressure(2.0, 0.0, gamma), 0.0);
  }
  // Sod's left state: rho = 1, P = 1 with gamma = 1.4 has u = 2.5.
  EXPECT_DOUBLE_EQ(ideal_gas_pressure(1.0, 2.5, 1.4), 1.0);
  EXPECT_DOUBLE_EQ(ideal_gas_pressure(0.125, 2.0, 1.4), 0.1);
}

// Along an adiabat P = K rho^gamma, so u = P / ((gamma - 1) rho) scales as
// rho^(gamma - 1). The sound speed is c^2 = (dP/drho) at constant entropy.
TEST(IdealGas, SoundSpeedIsTheAdiabaticDerivative) {
  for (double gamma : gammas) {
    for (double rho0 : {1e-3, 0.125, 1.0, 37.0}) {
      for (double u0 : {1e-2, 1.0, 250.0}) {
        auto u_on_adiabat = [&](double rho) { return u0 * std::pow(rho / rho0, gamma - 1.0); };
        auto P_on_adiabat = [&](double rho) {
          return ideal_gas_pressure(rho, u_on_adiabat(rho), gamma);
        };
        const double step = 1e-5 * rho0;
        const double dP_drho = (P_on_adiabat(rho0 + step) - P_on_adiabat(rho0 - step)) / (2 * step);
        const double c = ideal_gas_sound_speed(u0, gamma);
        EXPECT_NEAR(c * c, dP_drho, 1e-8 * dP_drho) << "gamma " << gamma << " rho " << rho0;
        const double P = ideal_gas_pressure(rho0, u0, gamma);
        EXPECT_NEAR(c * c, gamma * P / rho0, 1e-14 * c * c);
      }
    }
  }
}

TEST(IdealGas, InternalEnergyInvertsPressure) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> log_range(-6.0, 6.0);
  for (double gamma : gammas) {
    for (int n = 0; n < 200; ++n) {
      const double rho = std::pow(10.0, log_range(rng)), u = std::pow(10.0, log_range(rng));
      const double P = ideal_gas_pressure(rho, u, gamma);
      EXPECT_NEAR(ideal_gas_internal_energy(rho, P, gamma), u, 1e-14 * u);
      const double P_given = std::pow(10.0, log_range(rng));
      EXPECT_NEAR(ideal_gas_pressure(rho, ideal_gas_internal_energy(rho, P_given, gamma), gamma),
                  P_given, 1e-14 * P_given);
    }
  }
  EXPECT_DOUBLE_EQ(ideal_gas_internal_energy(1.0, 1.0, 1.4), 2.5);
  EXPECT_DOUBLE_EQ(ideal_gas_internal_energy(0.125, 0.1, 1.4), 2.0);
}

TEST(IdealGas, ClassMatchesTheFunctions) {
  const IdealGas gas(1.4);
  EXPECT_EQ(gas.gamma(), 1.4);
  EXPECT_EQ(gas.name(), "ideal_gas");
  EXPECT_EQ(gas.internal_energy(0.125, 0.1), ideal_gas_internal_energy(0.125, 0.1, 1.4));
  const EquationOfState& eos = gas;  // through the interface, too
  EXPECT_DOUBLE_EQ(eos.internal_energy(1.0, 1.0), 2.5);
}

TEST(IdealGas, BatchedEqualsScalar) {
  for (double gamma : gammas) {
    const IdealGas gas(gamma);
    const EquationOfState& eos = gas;
    for (std::size_t n : {0u, 1u, 7u, 1000u, 4099u}) {
      std::mt19937_64 rng(n + 1);
      std::uniform_real_distribution<double> unit(0.01, 10.0);
      std::vector<double> rho(n), u(n), P(n, -1.0), cs(n, -1.0);
      for (std::size_t i = 0; i < n; ++i) rho[i] = unit(rng), u[i] = unit(rng);
      eos.pressure_and_sound_speed(rho, u, P, cs);
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_DOUBLE_EQ(P[i], ideal_gas_pressure(rho[i], u[i], gamma)) << i;
        EXPECT_DOUBLE_EQ(cs[i], ideal_gas_sound_speed(u[i], gamma)) << i;
        EXPECT_NEAR(cs[i] * cs[i], gamma * P[i] / rho[i], 1e-13 * cs[i] * cs[i]) << i;
      }
    }
  }
}

}  // namespace
}  // namespace kilonova
