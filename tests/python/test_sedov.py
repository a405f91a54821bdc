"""Exact Sedov-Taylor solution against published numbers and physical laws.

The quoted numbers are those of REFERENCES section 2 (Kamm & Timmes'
parametric solution, checked there against ExactPack and an ODE
integration).  The remaining tests are independent of those tables: the
profiles must hold the blast energy and the swept-up mass, meet the
strong-shock jump conditions at the shock and satisfy the Euler equations
in between.
"""

import math
from decimal import Decimal

import numpy as np
import pytest
from scipy import integrate

from kilonova import KilonovaError
from kilonova.sedov import SedovSolution

GAMMA_53 = 5.0 / 3.0


def assert_quoted(value, quoted: str):
    """Assert that value rounds to the quoted decimal text, e.g. "1.151666"."""
    decimals = -Decimal(quoted).as_tuple().exponent
    tolerance = 0.5 * 10.0 ** (-decimals)
    assert abs(value - float(quoted)) <= tolerance, f"{value} does not round to {quoted}"


def surface_factor(dimension):
    """Area of the unit sphere, circle, or of the two faces x = +-1 in 1D.

    In 1D both sides of the plane source count, because the solution's
    ``energy`` is the energy of the whole slab.
    """
    return {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[dimension]


@pytest.mark.parametrize(
    "dimension, gamma, alpha, xi0",
    [
        (3, 1.4, "0.851072", "1.032777"),
        (3, GAMMA_53, "0.493590", "1.151666"),
        (2, 1.4, "0.984074", "1.004022"),
        (2, GAMMA_53, "0.564283", "1.153787"),
        (1, 1.4, "0.538743", "1.228965"),
        (1, GAMMA_53, "0.301468", "1.491374"),
    ],
)
def test_energy_integral_and_similarity_constant(dimension, gamma, alpha, xi0):
    solution = SedovSolution(dimension, gamma)
    assert_quoted(solution.alpha, alpha)
    assert_quoted(solution.xi0, xi0)
    assert solution.xi0 == pytest.approx(solution.alpha ** (-1.0 / (dimension + 2)))


@pytest.mark.parametrize(
    "dimension, time, radius, velocity, pressure",
    [
        (3, 0.1, "0.45849", "1.37546", "2.52252"),
        (3, 0.05, "0.34747", "2.0848", "5.7952"),
        (2, 0.1, "0.36486", "1.36822", "2.49605"),
    ],
)
def test_shock_radius_and_post_shock_state(dimension, time, radius, velocity, pressure):
    solution = SedovSolution(dimension, GAMMA_53)
    assert_quoted(solution.shock_radius(time), radius)
    jump = solution.post_shock(time)
    assert jump.density == pytest.approx(4.0, rel=1e-14)
    assert_quoted(jump.velocity, velocity)
    assert_quoted(jump.pressure, pressure)


def test_scaling_with_energy_density_and_time():
    """R = xi0 (E t^2/rho0)^(1/(d+2)): R^5 scales as E t^2 / rho0 in 3D."""
    reference = SedovSolution(3, GAMMA_53)
    scaled = SedovSolution(3, GAMMA_53, energy=8.0, density=0.5)
    ratio = scaled.shock_radius(0.3) / reference.shock_radius(0.1)
    assert ratio**5 == pytest.approx(8.0 / 0.5 * 9.0, rel=1e-12)
    assert reference.shock_radius(0.0) == 0.0
    assert reference.shock_speed(0.1) == pytest.approx(0.4 * reference.shock_radius(0.1) / 0.1)


def test_one_dimensional_energy_counts_both_sides():
    """Kamm's 1D alpha is for x > 0: the slab energy E = 2 alpha rho0 R^3 / t^2."""
    solution = SedovSolution(1, 1.4, energy=0.3)
    radius = solution.shock_radius(0.7)
    assert 2.0 * solution.alpha * radius**3 / 0.7**2 == pytest.approx(0.3, rel=1e-13)


# lambda: value, from REFERENCES section 2 ("Profile").
PROFILES = {
    (3, GAMMA_53): {
        "density": {0.2: "0.0002", 0.4: "0.0056", 0.5: "0.0153", 0.6: "0.0356",
                    0.7: "0.0756", 0.8: "0.1578", 0.85: "0.2330", 0.9: "0.3563",
                    0.95: "0.5747", 0.98: "0.7928", 1.0: "1"},
        "pressure": {0.0: "0.306", 0.8: "0.3962", 0.9: "0.5447", 0.95: "0.7055"},
        "velocity": {0.9: "0.8203"},
    },
    (3, 1.4): {
        "density": {0.6: "0.0068", 0.7: "0.0221", 0.8: "0.0654", 0.9: "0.2054",
                    0.95: "0.4106", 0.98: "0.6777"},
        "pressure": {0.0: "0.3655"},
    },
    (2, GAMMA_53): {
        "density": {0.5: "0.0474", 0.7: "0.1475", 0.8: "0.2567", 0.9: "0.4762",
                    0.95: "0.6768"},
        # REFERENCES quotes p(0)/p2 = 0.3216; the solution gives 0.321502 at
        # the centre (and 0.32161 at lambda = 0.2), see test_central_pressure.
        "pressure": {0.2: "0.3216"},
    },
    (2, 1.4): {
        "density": {0.7: "0.0593", 0.8: "0.1311", 0.9: "0.3140", 0.95: "0.5304"},
    },
}


@pytest.mark.parametrize("case", sorted(PROFILES))
def test_profiles_match_quoted_values(case):
    solution = SedovSolution(*case)
    index = {"density": 0, "velocity": 1, "pressure": 2}
    for quantity, table in PROFILES[case].items():
        lam = np.array(sorted(table))
        values = solution.similarity_profiles(lam)[index[quantity]]
        for x, value in zip(lam, values):
            assert_quoted(value, table[x])


def test_central_pressure():
    """p(0)/p2 is the pressure formula at v = v0, approached smoothly from inside.

    The 2D gamma = 5/3 value is 0.32150, not REFERENCES' 0.3216 (which is
    the value near lambda = 0.2): the profile that gives it conserves energy
    and mass and satisfies the Euler equations (tests below).
    """
    expected = {(3, GAMMA_53): "0.30620", (3, 1.4): "0.36546", (2, GAMMA_53): "0.32150",
                (2, 1.4): "0.37292"}
    for case, quoted in expected.items():
        solution = SedovSolution(*case)
        _, _, pressure = solution.similarity_profiles(np.array([0.0, 1e-8, 1e-3]))
        assert_quoted(pressure[0], quoted)
        assert pressure[1] == pytest.approx(pressure[0], rel=1e-12)
        assert pressure[2] == pytest.approx(pressure[0], rel=1e-6)


@pytest.mark.parametrize("gamma", [1.4, GAMMA_53])
def test_velocity_is_linear_near_the_centre(gamma):
    """u/u2 -> a v0 lambda = (gamma + 1)/(2 gamma) lambda: 0.8 lambda for gamma 5/3."""
    solution = SedovSolution(3, gamma)
    lam = np.array([1e-6, 1e-3])
    _, velocity, _ = solution.similarity_profiles(lam)
    np.testing.assert_allclose(velocity / lam, (gamma + 1.0) / (2.0 * gamma), rtol=1e-5)


CASES = [(3, GAMMA_53), (3, 1.4), (2, GAMMA_53), (2, 1.4), (1, 1.4), (1, GAMMA_53),
         (3, 1.1), (2, 3.0)]


def radial_integral(solution, time, density_of):
    """Integral over the blast of density_of(rho, u, p) dV, by adaptive quadrature."""
    radius = solution.shock_radius(time)
    area = surface_factor(solution.dimension)

    def integrand(r):
        rho, u, p = solution.profiles(np.array([r]), time)
        return density_of(rho[0], u[0], p[0]) * area * r ** (solution.dimension - 1)

    value, _ = integrate.quad(integrand, 0.0, radius, epsabs=0.0, epsrel=1e-10, limit=200)
    return value


@pytest.mark.parametrize("dimension, gamma", CASES)
def test_profile_holds_the_blast_energy(dimension, gamma):
    solution = SedovSolution(dimension, gamma, energy=2.5, density=0.7)
    energy = radial_integral(
        solution, 0.1, lambda rho, u, p: 0.5 * rho * u**2 + p / (gamma - 1.0)
    )
    assert energy == pytest.approx(2.5, rel=1e-6)


@pytest.mark.parametrize("dimension, gamma", CASES)
def test_profile_holds_the_swept_up_mass(dimension, gamma):
    solution = SedovSolution(dimension, gamma, energy=2.5, density=0.7)
    radius = solution.shock_radius(0.1)
    mass = radial_integral(solution, 0.1, lambda rho, u, p: rho)
    swept_volume = surface_factor(dimension) * radius**dimension / dimension
    assert mass == pytest.approx(0.7 * swept_volume, rel=1e-6)


@pytest.mark.parametrize("dimension, gamma", CASES)
def test_rankine_hugoniot_at_the_shock(dimension, gamma):
    """The profile just inside R is the post-shock state, which conserves
    mass, momentum and energy flux across the shock into gas at rest (P0 = 0)."""
    rho0, time = 1.3, 0.2
    solution = SedovSolution(dimension, gamma, energy=0.9, density=rho0)
    radius, speed = solution.shock_radius(time), solution.shock_speed(time)
    jump = solution.post_shock(time)
    rho, u, p = solution.profiles(radius * np.array([1.0, 1.0 - 1e-10]), time)
    for values in zip(rho, u, p):
        np.testing.assert_allclose(values, (jump.density, jump.velocity, jump.pressure),
                                   rtol=1e-8)

    relative = speed - jump.velocity  # post-shock gas speed in the shock frame
    assert jump.density * relative == pytest.approx(rho0 * speed, rel=1e-13)
    assert jump.density * relative**2 + jump.pressure == pytest.approx(
        rho0 * speed**2, rel=1e-13
    )
    enthalpy = gamma * jump.pressure / ((gamma - 1.0) * jump.density)
    assert enthalpy + 0.5 * relative**2 == pytest.approx(0.5 * speed**2, rel=1e-13)


@pytest.mark.parametrize("dimension, gamma", [(3, GAMMA_53), (3, 1.4), (2, GAMMA_53),
                                              (2, 1.4), (1, 1.4), (2, 3.0)])
def test_profiles_satisfy_the_euler_equations(dimension, gamma):
    """Continuity, radial momentum and entropy along flow lines, by central
    differences in r and t, vanish to the differencing error.

    The points avoid the core, where rho -> 0 leaves the pressure gradient
    below round-off.
    """
    solution = SedovSolution(dimension, gamma)
    time = 0.1
    radius = solution.shock_radius(time)
    r = radius * np.linspace(0.4, 0.97, 12)
    dr, dt = 1e-6 * radius, 1e-6 * time

    def fields(rr, tt):
        rho, u, p = solution.profiles(rr, tt)
        return rho, u, p, np.log(p) - gamma * np.log(rho)

    rho, u, p, _ = fields(r, time)
    outer, inner = fields(r + dr, time), fields(r - dr, time)
    later, earlier = fields(r, time + dt), fields(r, time - dt)
    d_dr = [(a - b) / (2.0 * dr) for a, b in zip(outer, inner)]
    d_dt = [(a - b) / (2.0 * dt) for a, b in zip(later, earlier)]

    continuity = d_dt[0] + u * d_dr[0] + rho * d_dr[1] + (dimension - 1) * rho * u / r
    momentum = d_dt[1] + u * d_dr[1] + d_dr[2] / rho
    entropy = d_dt[3] + u * d_dr[3]
    # Scale each by its natural size: rho / t, (R/t) / t and 1 / t.
    assert np.max(np.abs(continuity * time / rho)) < 1e-6
    assert np.max(np.abs(momentum * time**2 / radius)) < 1e-6
    assert np.max(np.abs(entropy * time)) < 1e-6


@pytest.mark.parametrize("gamma", [1.01, 1.2, 1.4, GAMMA_53, 1.99, 2.01, 3.0, 6.5])
def test_inversion_of_lambda_is_monotone_and_exact(gamma):
    """lambda(v) increases from the centre to the shock, and the bisection
    finds v to round-off, even for gamma near 1 where v - v0 ~ 1e-300."""
    solution = SedovSolution(3, gamma)
    lam = np.concatenate([[1e-12, 1e-6], np.linspace(0.01, 1.0, 400)])
    log_t = solution._invert_lambda(lam)
    assert np.all(np.diff(log_t) > 0.0)
    np.testing.assert_allclose(np.exp(solution._log_lambda(log_t)), lam, rtol=1e-12)
    rho, u, p = solution.similarity_profiles(lam)
    assert np.all(np.isfinite(rho) & np.isfinite(u) & np.isfinite(p))
    assert np.all(np.diff(rho) >= 0.0) and np.all(np.diff(u) > 0.0)


def test_outside_the_shock_is_ambient():
    solution = SedovSolution(3, GAMMA_53, density=2.0, ambient_pressure=1e-5)
    radius = solution.shock_radius(0.1)
    rho, u, p = solution.profiles(radius * np.array([1.0 + 1e-12, 1.5, 10.0]), 0.1)
    np.testing.assert_array_equal(rho, 2.0)
    np.testing.assert_array_equal(u, 0.0)
    np.testing.assert_array_equal(p, 1e-5)


def test_profiles_at_the_centre():
    solution = SedovSolution(2, 1.4)
    rho, u, p = solution.profiles(np.array([0.0]), 0.1)
    assert rho[0] == 0.0 and u[0] == 0.0 and p[0] > 0.0


@pytest.mark.parametrize(
    "dimension, gamma, fragment",
    [
        (3, 7.0, "singular"),
        (3, 8.0, "vacuum"),
        (2, 2.0, "gamma = 2"),
        (3, 1.0, "exceed 1"),
        (4, 1.4, "dimension"),
    ],
)
def test_cases_outside_the_standard_solution_are_refused(dimension, gamma, fragment):
    with pytest.raises(KilonovaError, match=fragment):
        SedovSolution(dimension, gamma)


def test_bad_arguments():
    with pytest.raises(KilonovaError, match="positive"):
        SedovSolution(3, 1.4, energy=0.0)
    solution = SedovSolution(3, 1.4)
    with pytest.raises(ValueError, match="t > 0"):
        solution.profiles(np.array([0.1]), 0.0)
    with pytest.raises(ValueError, match="r >= 0"):
        solution.profiles(np.array([-0.1]), 0.1)
    with pytest.raises(ValueError, match="lambda"):
        solution.similarity_profiles(np.array([1.5]))


def test_solution_is_continuous_through_gamma_2():
    """gamma = 2 itself is refused (0/0 in the exponents), but the solution on
    either side joins up: alpha and the density profile differ by O(2e-4)."""
    below, above = SedovSolution(3, 2.0 - 1e-4), SedovSolution(3, 2.0 + 1e-4)
    assert above.alpha == pytest.approx(below.alpha, rel=1e-3)
    lam = np.linspace(0.3, 1.0, 8)
    np.testing.assert_allclose(
        above.similarity_profiles(lam)[0], below.similarity_profiles(lam)[0], rtol=2e-3
    )
