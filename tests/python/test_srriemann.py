"""Exact special-relativistic Riemann solver against published values and physics.

References: Marti & Mueller problem 1 (Rosswog's SR shock tube), whose exact
values REFERENCES.md section 3 lists (they match the r3d2 test suite); the
rounded initial data of Marti & Mueller's paper.  The other tests check what
any exact solution must satisfy and do not reuse the solver's formulas: the
conservation laws in integral form over the whole tube and across each shock
(in the shock's frame), mirror symmetry, invariance under Lorentz boosts, and
the Newtonian limit given by the independent solver in riemann.py.
"""

from decimal import Decimal

import numpy as np
import pytest

from kilonova import KilonovaError, VacuumError
from kilonova.riemann import solve as newtonian_solve
from kilonova.srriemann import (
    ExactSRRiemannSolver,
    RelativisticState,
    lorentz_factor,
    solve,
)

GAMMA = 5.0 / 3.0
PROBLEM1_LEFT = (10.0, 0.0, 40.0 / 3.0)  # (rest density, velocity, pressure)
PROBLEM1_RIGHT = (1.0, 0.0, 1e-6)
INTERFACE = 0.5
TIME = 0.4


def assert_quoted(value, quoted: str):
    """Assert that value rounds to the quoted decimal text, e.g. "1.447945"."""
    decimals = -Decimal(quoted).as_tuple().exponent
    tolerance = 0.5 * 10.0 ** (-decimals)
    assert abs(value - float(quoted)) <= tolerance, f"{value} does not round to {quoted}"


def add_velocities(u, w):
    return (u + w) / (1.0 + u * w)


@pytest.fixture(scope="module")
def problem1():
    return solve(PROBLEM1_LEFT, PROBLEM1_RIGHT, GAMMA)


def test_problem1_star_state(problem1):
    """REFERENCES.md section 3: every quoted digit, i.e. better than 1e-6 relative."""
    assert problem1.left_wave.kind == "rarefaction"
    assert problem1.right_wave.kind == "shock"
    assert_quoted(problem1.pressure_star, "1.447945")
    assert_quoted(problem1.velocity_star, "0.714021")
    assert_quoted(lorentz_factor(problem1.velocity_star), "1.42832")
    assert_quoted(problem1.density_star_left, "2.639296")
    assert_quoted(problem1.density_star_right, "5.070776")
    assert_quoted(problem1.right_wave.shock_speed, "0.828398")
    assert_quoted(problem1.left_wave.head_speed, "-0.716115")
    assert_quoted(problem1.left_wave.tail_speed, "0.167236")
    for value, quoted in (
        (problem1.pressure_star, 1.447945),
        (problem1.density_star_right, 5.070776),
        (problem1.right_wave.shock_speed, 0.828398),
    ):
        assert value == pytest.approx(quoted, rel=1e-6)


def test_problem1_sampled_star_states(problem1):
    """Internal energies and the shell's computing-frame density, sampled."""
    left_star, shell = 0.7, 0.81  # between tail and contact, contact and shock
    profiles = problem1.sample(np.array([left_star, shell]), TIME, INTERFACE)
    assert_quoted(profiles.internal_energy[0], "0.822916")
    assert_quoted(profiles.internal_energy[1], "0.428321")
    assert_quoted(profiles.computing_frame_density[1], "7.2427")
    assert_quoted(profiles.density[1], "5.070776")
    np.testing.assert_allclose(profiles.pressure, problem1.pressure_star, rtol=1e-15)
    np.testing.assert_allclose(profiles.velocity, problem1.velocity_star, rtol=1e-15)


def test_problem1_wave_positions_at_t_0_4(problem1):
    positions = problem1.wave_positions(TIME, INTERFACE)
    assert_quoted(positions["left_head"], "0.21355")
    assert_quoted(positions["left_tail"], "0.56689")
    assert_quoted(positions["contact"], "0.78561")
    assert_quoted(positions["right_head"], "0.83136")
    assert positions["right_tail"] == positions["right_head"]


def test_marti_mueller_rounded_data():
    """The paper's rounded data p_L = 13.33, p_R = 0.66e-6 give p* = 1.44769.

    The solver gives 1.4476847, 3.6e-6 relative from the quoted value, which
    would round to 1.44768 (p_R = 1e-6 instead gives 1.4476858, which rounds
    to 1.44769), so the quoted value is checked to 1e-5 relative, not to its
    last digit.  The change from p_L = 40/3 (2.6e-4 relative) is far larger.
    """
    solver = solve((10.0, 0.0, 13.33), (1.0, 0.0, 0.66e-6), GAMMA)
    assert solver.pressure_star == pytest.approx(1.44769, rel=1e-5)
    assert solver.pressure_star == pytest.approx(1.4476847, rel=1e-7)


def test_initial_states_at_t_0(problem1):
    profiles = problem1.sample(np.array([0.2, 0.5, 0.8]), 0.0, INTERFACE)
    np.testing.assert_array_equal(profiles.density, [10.0, 1.0, 1.0])
    np.testing.assert_array_equal(profiles.pressure, [40.0 / 3.0, 1e-6, 1e-6])
    np.testing.assert_array_equal(profiles.velocity, 0.0)


def test_derived_quantities_follow_their_definitions(problem1):
    x = np.linspace(0.0, 1.0, 401)
    p = problem1.sample(x, TIME, INTERFACE)
    w = 1.0 / np.sqrt(1.0 - p.velocity**2)
    h = 1.0 + GAMMA / (GAMMA - 1.0) * p.pressure / p.density
    np.testing.assert_allclose(p.lorentz_factor, w, rtol=1e-14)
    np.testing.assert_allclose(p.computing_frame_density, w * p.density, rtol=1e-14)
    np.testing.assert_allclose(p.internal_energy, p.pressure / (2.0 / 3.0 * p.density))
    np.testing.assert_allclose(p.canonical_momentum, w * h * p.velocity, rtol=1e-14)
    np.testing.assert_allclose(
        p.canonical_energy, w * h - p.pressure / (w * p.density), rtol=1e-14
    )


# --------------------------------------------------------------------------
# The Newtonian limit.
#
# Sod's states with both pressures scaled by eps keep the densities and have
# sound speeds and velocities of order sqrt(eps).  Measuring velocities in
# units of sqrt(eps), pressures in units of eps and time in units of
# 1/sqrt(eps), the relativistic solution tends to Sod's.  The leading
# corrections are of relative order h - 1 = Gamma P / ((Gamma - 1) n) (at
# most 4 eps here) and v^2 (about eps), with coefficients of order one, so
# the tolerance is 5 eps against the scale of each quantity (density 1,
# pressure 1, speeds the left sound speed).  With eps = 1e-6 round-off
# (1e-16 / eps in h - 1) stays far below that; the second test checks that
# the deviation is a genuine first-order correction, shrinking as eps.
# --------------------------------------------------------------------------

SOD_LEFT = (1.0, 0.0, 1.0)
SOD_RIGHT = (0.125, 0.0, 0.1)
SOD_GAMMA = 1.4
SOD_TIME = 0.2
NEWTONIAN_EPS = 1e-6


def scaled_sod(eps):
    left = (SOD_LEFT[0], 0.0, SOD_LEFT[2] * eps)
    right = (SOD_RIGHT[0], 0.0, SOD_RIGHT[2] * eps)
    return solve(left, right, SOD_GAMMA)


def newtonian_deviations(eps):
    """Relative deviations of star values and wave speeds from Sod's exact ones."""
    relativistic = scaled_sod(eps)
    sod = newtonian_solve(SOD_LEFT, SOD_RIGHT, SOD_GAMMA)
    root = np.sqrt(eps)
    speed_scale = np.sqrt(SOD_GAMMA)  # c_L of Sod's left state
    return np.array([
        relativistic.pressure_star / eps - sod.pressure_star,
        relativistic.density_star_left - sod.density_star_left,
        relativistic.density_star_right - sod.density_star_right,
        (relativistic.velocity_star / root - sod.velocity_star) / speed_scale,
        (relativistic.right_wave.shock_speed / root - sod.right_wave.shock_speed)
        / speed_scale,
        (relativistic.left_wave.head_speed / root - sod.left_wave.head_speed) / speed_scale,
        (relativistic.left_wave.tail_speed / root - sod.left_wave.tail_speed) / speed_scale,
    ])


def test_newtonian_limit_star_state_and_waves():
    deviations = newtonian_deviations(NEWTONIAN_EPS)
    assert np.all(np.abs(deviations) < 5.0 * NEWTONIAN_EPS), deviations
    assert np.any(np.abs(deviations) > 1e-2 * NEWTONIAN_EPS), "suspiciously exact"


def test_newtonian_limit_deviation_is_first_order():
    """deviation / eps is the same at eps = 1e-4 and 1e-6: an O(eps) correction."""
    coarse = newtonian_deviations(1e-4) / 1e-4
    fine = newtonian_deviations(NEWTONIAN_EPS) / NEWTONIAN_EPS
    np.testing.assert_allclose(coarse, fine, rtol=2e-3, atol=2e-3)


def test_newtonian_limit_profiles():
    """Profiles away from the discontinuities, fan included, match Sod's."""
    eps = NEWTONIAN_EPS
    relativistic = scaled_sod(eps)
    sod = newtonian_solve(SOD_LEFT, SOD_RIGHT, SOD_GAMMA)
    x = np.linspace(0.0, 1.0, 2001)
    edges = [
        INTERFACE + speed * SOD_TIME
        for speed in (sod.left_wave.head_speed, sod.left_wave.tail_speed,
                      sod.contact_speed, sod.right_wave.shock_speed)
    ]
    away = np.all([np.abs(x - edge) > 2e-3 for edge in edges], axis=0)
    x = x[away]
    density, velocity, pressure = sod.sample(x, SOD_TIME, INTERFACE)
    profiles = relativistic.sample(x, SOD_TIME / np.sqrt(eps), INTERFACE)
    in_fan = (x > edges[0]) & (x < edges[1])
    assert np.count_nonzero(in_fan) > 100
    tolerance = 5.0 * eps
    assert np.max(np.abs(profiles.density - density)) < tolerance
    assert np.max(np.abs(profiles.pressure / eps - pressure)) < tolerance
    assert np.max(np.abs(profiles.velocity / np.sqrt(eps) - velocity)) < (
        tolerance * np.sqrt(SOD_GAMMA)
    )
    internal_energy = pressure / ((SOD_GAMMA - 1.0) * density)
    np.testing.assert_allclose(
        profiles.internal_energy / eps, internal_energy, rtol=10.0 * eps
    )


def test_newtonian_counterpart_has_the_same_states(problem1):
    counterpart = problem1.newtonian_counterpart()
    assert counterpart.left_state.pressure == PROBLEM1_LEFT[2]
    assert counterpart.right_state.density == PROBLEM1_RIGHT[0]
    assert counterpart.gamma == GAMMA


# --------------------------------------------------------------------------
# Symmetries and conservation laws.
# --------------------------------------------------------------------------

TWO_SHOCKS = ((1.0, 0.5, 1.0), (1.0, -0.5, 1.0))
ASYMMETRIC_TWO_SHOCKS = ((1.0, 0.9, 1.0), (3.0, -0.3, 10.0))
BOOSTED_PROBLEM1 = ((10.0, 0.6, 40.0 / 3.0), (1.0, 0.6, 1e-6))
TWO_RAREFACTIONS = ((1.0, -0.4, 2.0), (0.5, 0.3, 1.0))
CASES = {
    "problem1": (PROBLEM1_LEFT, PROBLEM1_RIGHT),
    "mirrored_problem1": ((1.0, 0.0, 1e-6), (10.0, 0.0, 40.0 / 3.0)),
    "two_shocks": TWO_SHOCKS,
    "asymmetric_two_shocks": ASYMMETRIC_TWO_SHOCKS,
    "boosted_problem1": BOOSTED_PROBLEM1,
    "two_rarefactions": TWO_RAREFACTIONS,
    "marti_mueller_2": ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
}


def mirrored(state):
    density, velocity, pressure = state
    return (density, -velocity, pressure)


@pytest.mark.parametrize("name", sorted(CASES))
def test_mirror_symmetry(name, away_from_discontinuities):
    """Reflecting x -> -x swaps the states and reverses the velocities."""
    left, right = CASES[name]
    x0, t = 0.3, 0.25
    original = solve(left, right, GAMMA)
    reflected = solve(mirrored(right), mirrored(left), GAMMA)
    x = away_from_discontinuities(np.linspace(-0.7, 1.3, 1013), original, t, x0)
    a = original.sample(x, t, x0)
    b = reflected.sample(2.0 * x0 - x, t, x0)
    np.testing.assert_allclose(b.density, a.density, rtol=1e-12)
    np.testing.assert_allclose(b.velocity, -a.velocity, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(b.pressure, a.pressure, rtol=1e-12)
    assert reflected.pressure_star == pytest.approx(original.pressure_star, rel=1e-13)
    assert reflected.left_wave.kind == original.right_wave.kind
    assert reflected.right_wave.kind == original.left_wave.kind


def test_other_orientation_left_shock_right_rarefaction(problem1):
    solver = solve(*CASES["mirrored_problem1"], GAMMA)
    assert solver.left_wave.kind == "shock"
    assert solver.right_wave.kind == "rarefaction"
    assert_quoted(solver.pressure_star, "1.447945")
    assert_quoted(solver.velocity_star, "-0.714021")
    assert_quoted(solver.density_star_left, "5.070776")
    assert_quoted(solver.density_star_right, "2.639296")
    assert_quoted(solver.left_wave.shock_speed, "-0.828398")
    assert_quoted(solver.right_wave.head_speed, "0.716115")
    assert_quoted(solver.right_wave.tail_speed, "-0.167236")


def test_symmetric_collision_gives_two_shocks_and_a_resting_contact():
    solver = solve(*TWO_SHOCKS, GAMMA)
    assert solver.left_wave.is_shock and solver.right_wave.is_shock
    assert abs(solver.velocity_star) < 1e-14
    assert solver.pressure_star > 1.0
    assert solver.left_wave.shock_speed == pytest.approx(
        -solver.right_wave.shock_speed, rel=1e-13
    )
    assert solver.density_star_left == pytest.approx(solver.density_star_right, rel=1e-13)


def test_asymmetric_two_shocks():
    solver = solve(*ASYMMETRIC_TWO_SHOCKS, GAMMA)
    assert solver.left_wave.is_shock and solver.right_wave.is_shock
    assert solver.pressure_star > 10.0
    assert solver.left_wave.shock_speed < solver.velocity_star < solver.right_wave.shock_speed


def test_two_rarefactions():
    solver = solve(*TWO_RAREFACTIONS, GAMMA)
    assert solver.left_wave.kind == solver.right_wave.kind == "rarefaction"
    assert solver.pressure_star < 1.0


def boost(state, u):
    density, velocity, pressure = state
    return (density, add_velocities(velocity, u), pressure)


@pytest.mark.parametrize("u", [0.6, -0.9])
def test_lorentz_boost_invariance(problem1, u):
    """Boosting both states by u boosts every wave speed; rest-frame values stay."""
    boosted = solve(boost(PROBLEM1_LEFT, u), boost(PROBLEM1_RIGHT, u), GAMMA)
    assert boosted.pressure_star == pytest.approx(problem1.pressure_star, rel=1e-12)
    assert boosted.density_star_left == pytest.approx(problem1.density_star_left, rel=1e-12)
    assert boosted.density_star_right == pytest.approx(problem1.density_star_right, rel=1e-12)
    for name, speed in problem1.wave_speeds().items():
        assert boosted.wave_speeds()[name] == pytest.approx(
            add_velocities(speed, u), rel=1e-11, abs=1e-13
        ), name
    # A point of the fan maps to the boosted point on the same characteristic.
    xi = np.array([-0.5, 0.0, 0.1])
    rest = problem1.sample_similarity(xi)
    moved = boosted.sample_similarity(add_velocities(xi, u))
    np.testing.assert_allclose(moved.density, rest.density, rtol=1e-11)
    np.testing.assert_allclose(moved.velocity, add_velocities(rest.velocity, u), rtol=1e-11)


SHOCKS = [
    ("problem1", "right"),
    ("mirrored_problem1", "left"),
    ("two_shocks", "left"),
    ("two_shocks", "right"),
    ("asymmetric_two_shocks", "left"),
    ("asymmetric_two_shocks", "right"),
    ("boosted_problem1", "right"),
    ("marti_mueller_2", "right"),
]


@pytest.mark.parametrize("name, side", SHOCKS)
def test_jump_conditions_across_shock(name, side):
    """F - V_s U of N, S, tau is the same on both sides of a shock moving at V_s.

    U = (N, n h W^2 v, n h W^2 - P - N) and F = (N v, n h W^2 v^2 + P,
    n h W^2 v - N v) are built here from the sampled primitives, not taken
    from the solver.
    """
    solver = solve(*CASES[name], GAMMA)
    wave = solver.left_wave if side == "left" else solver.right_wave
    speed = wave.shock_speed
    offset = 1e-9
    p = solver.sample_similarity(np.array([speed - offset, speed + offset]))
    assert abs(p.density[0] - p.density[1]) > 1e-3 * p.density.max(), "no jump sampled"
    w = 1.0 / np.sqrt(1.0 - p.velocity**2)
    h = 1.0 + GAMMA / (GAMMA - 1.0) * p.pressure / p.density
    n_lab = w * p.density
    momentum = p.density * h * w**2 * p.velocity
    energy = p.density * h * w**2 - p.pressure - n_lab
    densities = np.array([n_lab, momentum, energy])
    fluxes = np.array([n_lab * p.velocity, momentum * p.velocity + p.pressure,
                       momentum - n_lab * p.velocity])
    through = fluxes - speed * densities
    scale = np.max(np.abs(fluxes) + np.abs(speed * densities), axis=1)
    np.testing.assert_array_less(np.abs(through[:, 0] - through[:, 1]), 1e-10 * scale)


@pytest.mark.parametrize("name", sorted(CASES))
def test_integral_conservation_over_the_tube(name):
    """d/dt of the integral of U over [a, b] is F(a) - F(b) (waves inside).

    The solution is integrated piecewise between its wave edges with
    Gauss-Legendre nodes, exact for the constant states and converged for
    the smooth fans, so this checks shocks, fans and the contact together.
    """
    solver = solve(*CASES[name], GAMMA)
    t, x0 = 1.0, 0.0
    a, b = -1.5, 1.5  # every signal speed is below 1
    edges = np.unique(np.clip([a, b, *solver.wave_positions(t, x0).values()], a, b))
    nodes, weights = np.polynomial.legendre.leggauss(64)
    total = np.zeros(3)
    for low, high in zip(edges[:-1], edges[1:]):
        x = 0.5 * (high - low) * nodes + 0.5 * (high + low)
        total += 0.5 * (high - low) * solver.sample(x, t, x0).conserved() @ weights
    ends = solver.sample(np.array([a, b]), t, x0)
    initial = (x0 - a) * ends.conserved()[:, 0] + (b - x0) * ends.conserved()[:, 1]
    expected = initial + t * (ends.fluxes()[:, 0] - ends.fluxes()[:, 1])
    scale = np.abs(initial) + t * np.max(np.abs(ends.fluxes()), axis=1)
    np.testing.assert_array_less(np.abs(total - expected), 1e-11 * scale)


@pytest.mark.parametrize("name", ["problem1", "two_rarefactions", "marti_mueller_2"])
def test_fan_is_isentropic_and_follows_characteristics(name):
    """In a fan P/n^Gamma is the outer state's and xi = (v - c_s)/(1 - v c_s)
    (left wave) or (v + c_s)/(1 + v c_s) (right wave); the fan joins the
    undisturbed and the star states continuously."""
    solver = solve(*CASES[name], GAMMA)
    for wave in (solver.left_wave, solver.right_wave):
        if wave.is_shock:
            continue
        low, high = sorted((wave.head_speed, wave.tail_speed))
        xi = np.linspace(low, high, 203)[1:-1]
        p = solver.sample_similarity(xi)
        outer = wave.outer
        np.testing.assert_allclose(
            p.pressure / p.density**GAMMA, outer.pressure / outer.density**GAMMA, rtol=1e-12
        )
        c = p.sound_speed
        s = wave.side
        np.testing.assert_allclose((p.velocity + s * c) / (1.0 + s * p.velocity * c), xi,
                                   rtol=1e-12, atol=1e-11)
        delta = 1e-10
        edges = solver.sample_similarity(np.array([
            wave.head_speed - s * delta, wave.tail_speed + s * delta
        ]))
        assert edges.density[0] == pytest.approx(outer.density, rel=1e-8)
        assert edges.density[1] == pytest.approx(wave.density_star, rel=1e-8)
        assert edges.velocity[1] == pytest.approx(wave.velocity_star, rel=1e-8, abs=1e-9)


# --------------------------------------------------------------------------
# Bad input.
# --------------------------------------------------------------------------


def test_receding_cold_states_generate_vacuum():
    with pytest.raises(VacuumError):
        solve((1.0, -0.99, 0.01), (1.0, 0.99, 0.01), GAMMA)


@pytest.mark.parametrize("state", [
    (1.0, 1.0, 1.0), (1.0, -1.2, 1.0), (0.0, 0.0, 1.0), (1.0, 0.0, -1.0),
    (1.0, np.nan, 1.0),
])
def test_bad_states_are_refused(state):
    with pytest.raises(KilonovaError):
        solve(state, PROBLEM1_RIGHT, GAMMA)


def test_bad_gamma_is_refused():
    with pytest.raises(KilonovaError, match="gamma"):
        ExactSRRiemannSolver(RelativisticState(*PROBLEM1_LEFT),
                             RelativisticState(*PROBLEM1_RIGHT), 1.0)


def test_negative_time_is_refused(problem1):
    with pytest.raises(ValueError):
        problem1.sample(np.array([0.5]), -1.0, INTERFACE)
