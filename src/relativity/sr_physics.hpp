#pragma once
// Per-pair bodies of special-relativistic SPH (Rosswog 2010, J. Comput.
// Phys. 229, 8591, arXiv:0907.4890; c = 1), free functions of plain values:
// the extreme characteristic speeds and the pair signal velocity, the
// inviscid momentum and energy rates (with grad-h terms), and the
// Chow & Monaghan (1997) style dissipation. The loop that drives them is
// relativity/sr_forces.hpp; docs/relativity.md states the equations.
#include <algorithm>
#include <cmath>

#include "core/vec.hpp"

namespace kilonova {

struct CharacteristicSpeeds {
  double minus = 0.0, plus = 0.0;  // lambda_-, lambda_+
};

// The extreme eigenvalues of the special-relativistic Euler equations along a
// unit direction e (Marti & Mueller 2003, Living Rev. Relativ. 6, 7),
// with v_par = v.e and v2 = |v|^2:
//   lambda_+- = [v_par (1 - c^2) +- c sqrt((1 - v^2)(1 - v^2 c^2 - v_par^2 (1 - c^2)))]
//               / (1 - v^2 c^2).
// In 1D (v2 = v_par^2) they are the velocity additions (v +- c)/(1 +- v c).
inline CharacteristicSpeeds characteristic_speeds(double v_par, double v2, double cs) {
  const double c2 = cs * cs;
  const double radicand = (1.0 - v2) * (1.0 - v2 * c2 - v_par * v_par * (1.0 - c2));
  const double root = cs * std::sqrt(std::max(radicand, 0.0));
  const double denominator = 1.0 - v2 * c2;
  return {(v_par * (1.0 - c2) - root) / denominator, (v_par * (1.0 - c2) + root) / denominator};
}

// A particle's signal speed along e: alpha = max(0, lambda_+, -lambda_-).
inline double particle_signal_speed(double v_par, double v2, double cs) {
  const CharacteristicSpeeds l = characteristic_speeds(v_par, v2, cs);
  return std::max({0.0, l.plus, -l.minus});
}

// The pair's signal velocity v_sig,ab = max(alpha_a, alpha_b) (Rosswog 2010),
// the speeds taken along the pair's unit separation e.
template <int D>
inline double sr_signal_velocity(const Vec<D>& v_a, double cs_a, const Vec<D>& v_b, double cs_b,
                                 const Vec<D>& e) {
  return std::max(particle_signal_speed(dot(v_a, e), norm2(v_a), cs_a),
                  particle_signal_speed(dot(v_b, e), norm2(v_b), cs_b));
}

template <int D>
struct CanonicalRates {
  Vec<D> dS{};            // d S_a / dt
  double depsilon = 0.0;  // d epsilon_a / dt
};

// The pair's inviscid terms (Rosswog 2010, with grad-h terms):
//   dS_a/dt   -= nu_b [P_a/(Omega_a N_a^2) g_a + P_b/(Omega_b N_b^2) g_b],
//   deps_a/dt -= nu_b [P_a/(Omega_a N_a^2) v_b.g_a + P_b/(Omega_b N_b^2) v_a.g_b],
// g_x = grad_a W(r_ab, h_x); term_x = P_x / (Omega_x N_x^2). Without grad-h,
// Omega = 1 and g_a = g_b = grad_a W(r_ab, (h_a + h_b)/2).
template <int D>
inline CanonicalRates<D> sr_pressure_rates(double nu_b, double term_a, double term_b,
                                           const Vec<D>& v_a, const Vec<D>& v_b,
                                           const Vec<D>& grad_a, const Vec<D>& grad_b) {
  return {(grad_a * term_a + grad_b * term_b) * (-nu_b),
          -nu_b * (term_a * dot(v_b, grad_a) + term_b * dot(v_a, grad_b))};
}

// What the dissipation needs of one particle of the pair.
template <int D>
struct DissipationState {
  Vec<D> v{};
  double enthalpy = 1.0;         // w = 1 + u + P/n
  double pressure_over_N = 0.0;  // P / N
};

// Chow & Monaghan (1997) dissipation in the form of Rosswog (2010),
// for an approaching pair (v_ab . e < 0; zero otherwise):
//   dS_a/dt   -= nu_b Pi_ab grad W,     Pi_ab = -(K v_sig / N_ab) (S*_a - S*_b) . e,
//   deps_a/dt -= nu_b Omega_ab . grad W, Omega_ab = -(K v_sig / N_ab) (eps*_a - eps*_b) e,
// with S* = gamma* w v, eps* = gamma* w - P/N, gamma* = (1 - (v.e)^2)^(-1/2),
// e = (r_a - r_b)/|r_a - r_b|, N_ab = (N_a + N_b)/2, grad W = grad_a W(r_ab, h_ab).
// Pi_ab and Omega_ab are symmetric in a <-> b, so the pair conserves the sum
// of nu S and of nu eps exactly.
template <int D>
inline CanonicalRates<D> sr_dissipation_rates(double nu_b, double K, double v_sig, double N_bar,
                                              const Vec<D>& e, const DissipationState<D>& a,
                                              const DissipationState<D>& b,
                                              const Vec<D>& grad_bar) {
  const double va_e = dot(a.v, e), vb_e = dot(b.v, e);
  if (va_e - vb_e >= 0.0) return {};
  const double gamma_a = 1.0 / std::sqrt((1.0 - va_e) * (1.0 + va_e));
  const double gamma_b = 1.0 / std::sqrt((1.0 - vb_e) * (1.0 + vb_e));
  const double factor = K * v_sig / N_bar;
  const double Pi = -factor * (gamma_a * a.enthalpy * va_e - gamma_b * b.enthalpy * vb_e);
  const double eps_a = gamma_a * a.enthalpy - a.pressure_over_N;
  const double eps_b = gamma_b * b.enthalpy - b.pressure_over_N;
  const double Omega = -factor * (eps_a - eps_b);  // times e
  return {grad_bar * (-nu_b * Pi), -nu_b * Omega * dot(e, grad_bar)};
}

}  // namespace kilonova
