"""Exact Riemann solver against published values and physical laws.

References: the Sod values are the widely quoted exact solution (gamma 1.4
and 5/3); tests 1-5 are Toro, Riemann Solvers and Numerical Methods,
Tables 4.1 and 4.3.  The remaining tests check properties any exact solution
must have: mirror symmetry, the Rankine-Hugoniot conditions across shocks and
the Riemann invariants and characteristics inside rarefaction fans.
"""

from decimal import Decimal

import numpy as np
import pytest

from kilonova import KilonovaError, VacuumError
from kilonova.riemann import ExactRiemannSolver, GasState, solve

SOD_LEFT = (1.0, 0.0, 1.0)
SOD_RIGHT = (0.125, 0.0, 0.1)
SOD_INTERFACE = 0.5
SOD_TIME = 0.2


def assert_quoted(value, quoted: str):
    """Assert that value rounds to the quoted decimal text, e.g. "0.303130"."""
    decimals = -Decimal(quoted).as_tuple().exponent
    tolerance = 0.5 * 10.0 ** (-decimals)
    assert abs(value - float(quoted)) <= tolerance, f"{value} does not round to {quoted}"


def energy(density, pressure, gamma):
    return pressure / ((gamma - 1.0) * density)


@pytest.fixture(scope="module")
def sod():
    return solve(SOD_LEFT, SOD_RIGHT, 1.4)


def test_sod_star_state_gamma_7_5(sod):
    assert_quoted(sod.pressure_star, "0.303130")
    assert_quoted(sod.velocity_star, "0.927453")
    assert_quoted(sod.density_star_left, "0.426319")
    assert_quoted(sod.density_star_right, "0.265574")
    assert_quoted(sod.right_wave.shock_speed, "1.752156")
    assert sod.left_wave.kind == "rarefaction"
    assert sod.right_wave.kind == "shock"


def test_sod_point_inside_rarefaction_fan(sod):
    density, velocity, pressure = sod.sample(np.array([0.4]), SOD_TIME, SOD_INTERFACE)
    assert_quoted(density[0], "0.60294")
    assert_quoted(velocity[0], "0.56935")
    assert_quoted(pressure[0], "0.49247")


def test_sod_wave_positions_at_t_0_2(sod):
    def position(speed):
        return SOD_INTERFACE + speed * SOD_TIME

    assert_quoted(position(sod.left_wave.head_speed), "0.26336")
    assert_quoted(position(sod.left_wave.tail_speed), "0.48595")
    assert_quoted(position(sod.contact_speed), "0.68549")
    assert_quoted(position(sod.right_wave.shock_speed), "0.85043")


def test_sod_star_state_gamma_5_3():
    solver = solve(SOD_LEFT, SOD_RIGHT, 5.0 / 3.0)
    assert_quoted(solver.pressure_star, "0.293945")
    assert_quoted(solver.velocity_star, "0.841195")
    assert_quoted(solver.density_star_left, "0.479689")
    assert_quoted(solver.density_star_right, "0.229806")
    assert_quoted(solver.right_wave.shock_speed, "1.844473")


# Toro Table 4.1 initial data and Table 4.3 star values (gamma = 1.4).
TORO_TESTS = {
    "test1_sod": ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1),
                  ("0.30313", "0.92745", "0.42632", "0.26557")),
    "test2_123": ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4),
                  ("0.00189", "0.00000", "0.02185", "0.02185")),
    "test3_left_blast": ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01),
                         ("460.894", "19.5975", "0.57506", "5.99924")),
    "test4_right_blast": ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0),
                          ("46.0950", "-6.19633", "5.99242", "0.57511")),
}


def assert_star_state(solver, quoted):
    pressure, velocity, density_left, density_right = quoted
    assert_quoted(solver.pressure_star, pressure)
    assert_quoted(solver.velocity_star, velocity)
    assert_quoted(solver.density_star_left, density_left)
    assert_quoted(solver.density_star_right, density_right)


@pytest.mark.parametrize("name", sorted(TORO_TESTS))
def test_toro_table_4_3(name):
    left, right, quoted = TORO_TESTS[name]
    assert_star_state(solve(left, right, 1.4), quoted)


def test_toro_test5_collision_of_the_blast_shocks():
    """Test 5 collides the shocks of tests 3 and 4.

    Toro's Table 4.1 prints its initial data rounded to six digits, but his
    Table 4.3 values follow from the unrounded star states of tests 3 and 4
    (the rounded data give p* = 1691.647, u* = 8.68977), so the states are
    built from the solver's own solutions of those tests.
    """
    test3 = solve((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 1.4)
    test4 = solve((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 1.4)
    left = (test3.density_star_right, test3.velocity_star, test3.pressure_star)
    right = (test4.density_star_left, test4.velocity_star, test4.pressure_star)
    assert_quoted(left[0], "5.99924")
    assert_quoted(right[2], "46.0950")
    solver = solve(left, right, 1.4)
    assert_star_state(solver, ("1691.64", "8.68975", "14.2823", "31.0426"))
    assert solver.left_wave.is_shock and solver.right_wave.is_shock


MIRROR_CASES = [
    (SOD_LEFT, SOD_RIGHT),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
    ((1.0, 0.75, 1.0), (0.125, 0.0, 0.1)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
]


@pytest.mark.parametrize("left, right", MIRROR_CASES)
def test_mirror_symmetry(left, right, away_from_discontinuities):
    """Reflecting x -> -x swaps the states and reverses the velocities."""
    gamma, x0, t = 1.4, 0.3, 0.012
    original = ExactRiemannSolver(GasState(*left), GasState(*right), gamma)
    mirrored = ExactRiemannSolver(
        GasState(*right).mirrored(), GasState(*left).mirrored(), gamma
    )
    x = away_from_discontinuities(np.linspace(-0.7, 1.3, 1013), original, t, x0)
    density, velocity, pressure = original.sample(x, t, x0)
    density_m, velocity_m, pressure_m = mirrored.sample(2.0 * x0 - x, t, x0)
    np.testing.assert_allclose(density_m, density, rtol=1e-12)
    np.testing.assert_allclose(velocity_m, -velocity, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pressure_m, pressure, rtol=1e-12)
    assert mirrored.pressure_star == pytest.approx(original.pressure_star, rel=1e-13)


def shock_frame_fluxes(density, velocity, pressure, shock_speed, gamma):
    """Mass, momentum and energy fluxes through a shock moving at shock_speed."""
    relative = velocity - shock_speed
    mass = density * relative
    momentum = density * relative**2 + pressure
    enthalpy = energy(density, pressure, gamma) + pressure / density
    energy_flux = mass * (enthalpy + 0.5 * relative**2)
    return np.array([mass, momentum, energy_flux])


SHOCK_CASES = [
    ("right", SOD_LEFT, SOD_RIGHT, 1.4),
    ("right", SOD_LEFT, SOD_RIGHT, 5.0 / 3.0),
    ("left", (1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 1.4),
    ("left", (5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 1.4),
    ("right", (5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 1.4),
]


@pytest.mark.parametrize("side, left, right, gamma", SHOCK_CASES)
def test_rankine_hugoniot_conditions_across_shock(side, left, right, gamma):
    """The states sampled just either side of the shock conserve all fluxes."""
    solver = solve(left, right, gamma)
    wave = solver.right_wave if side == "right" else solver.left_wave
    t, x0, offset = 1.0, 0.0, 1e-9
    x_shock = x0 + wave.shock_speed * t
    density, velocity, pressure = solver.sample(
        np.array([x_shock - offset, x_shock + offset]), t, x0
    )
    assert abs(density[0] - density[1]) > 1e-3 * density.max(), "no jump sampled"
    on_left, on_right = (
        shock_frame_fluxes(density[i], velocity[i], pressure[i], wave.shock_speed, gamma)
        for i in (0, 1)
    )
    scale = np.abs(on_left) + np.abs(on_right)
    np.testing.assert_array_less(np.abs(on_left - on_right), 1e-10 * scale)


FAN_CASES = [
    ("left", SOD_LEFT, SOD_RIGHT, 1.4),
    ("left", (1.0, 0.75, 1.0), (0.125, 0.0, 0.1), 1.4),  # transonic fan
    ("left", (1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 1.4),
    ("right", (1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 1.4),
    ("right", (1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 5.0 / 3.0),
]


@pytest.mark.parametrize("side, left, right, gamma", FAN_CASES)
def test_rarefaction_invariants(side, left, right, gamma):
    """Across a fan the entropy and the Riemann invariant of the opposite
    family stay at their undisturbed values, and the fan's characteristics
    are straight lines u -/+ c = x/t."""
    solver = solve(left, right, gamma)
    wave = solver.left_wave if side == "left" else solver.right_wave
    assert wave.kind == "rarefaction"
    direction = -1.0 if side == "left" else 1.0
    outer = GasState(*(left if side == "left" else right))

    xi = np.linspace(wave.head_speed, wave.tail_speed, 51)
    density, velocity, pressure = solver.sample_similarity(xi)
    sound_speed = np.sqrt(gamma * pressure / density)
    invariant = velocity - direction * 2.0 * sound_speed / (gamma - 1.0)
    outer_invariant = outer.velocity - direction * 2.0 * outer.sound_speed(gamma) / (gamma - 1.0)

    np.testing.assert_allclose(invariant, outer_invariant, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        pressure / density**gamma, outer.pressure / outer.density**gamma, rtol=1e-12
    )
    np.testing.assert_allclose(velocity + direction * sound_speed, xi, atol=1e-12)


def test_transonic_fan_is_sonic_at_the_interface():
    """In a fan spanning x/t = 0 the flow at the initial interface is sonic."""
    gamma = 1.4
    solver = solve((1.0, 0.75, 1.0), (0.125, 0.0, 0.1), gamma)
    assert solver.left_wave.head_speed < 0.0 < solver.left_wave.tail_speed
    density, velocity, pressure = solver.sample(np.array([0.5]), 0.1, 0.5)
    assert velocity[0] == pytest.approx(np.sqrt(gamma * pressure[0] / density[0]), rel=1e-12)


def test_solution_is_continuous_at_fan_edges(sod):
    epsilon = 1e-10
    for speed in (sod.left_wave.head_speed, sod.left_wave.tail_speed):
        inside_and_outside = sod.sample_similarity(np.array([speed - epsilon, speed + epsilon]))
        for field in inside_and_outside:
            assert field[0] == pytest.approx(field[1], abs=1e-8)


def test_sample_regions_of_sod(sod):
    """Each region of the Sod solution holds the state it should."""
    x = np.array([0.1, 0.55, 0.75, 0.95])
    density, velocity, pressure = sod.sample(x, SOD_TIME, SOD_INTERFACE)
    np.testing.assert_allclose(density, [1.0, sod.density_star_left, sod.density_star_right, 0.125])
    np.testing.assert_allclose(velocity, [0.0, sod.velocity_star, sod.velocity_star, 0.0])
    np.testing.assert_allclose(pressure, [1.0, sod.pressure_star, sod.pressure_star, 0.1])


def test_initial_time_returns_the_initial_states(sod):
    density, velocity, pressure = sod.sample(np.array([0.2, 0.49, 0.5, 0.8]), 0.0, 0.5)
    np.testing.assert_array_equal(density, [1.0, 1.0, 0.125, 0.125])
    np.testing.assert_array_equal(velocity, [0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(pressure, [1.0, 1.0, 0.1, 0.1])


def test_negative_time_is_refused(sod):
    with pytest.raises(ValueError):
        sod.sample(np.array([0.5]), -0.1, 0.5)


def test_scalar_positions_give_scalar_results(sod):
    density, velocity, pressure = sod.sample(0.4, SOD_TIME, SOD_INTERFACE)
    assert np.shape(density) == ()
    assert_quoted(float(density), "0.60294")


def test_internal_energy_of_ideal_gas(sod):
    assert sod.internal_energy(0.125, 0.1) == pytest.approx(2.0)
    assert sod.internal_energy(np.array([1.0]), np.array([1.0]))[0] == pytest.approx(2.5)


def test_vacuum_generation_is_detected():
    """Strong enough expansion opens a vacuum: 2(cL + cR)/(gamma - 1) <= uR - uL."""
    with pytest.raises(VacuumError):
        solve((1.0, -5.0, 0.4), (1.0, 5.0, 0.4), 1.4)
    assert issubclass(VacuumError, KilonovaError)


def test_strong_expansion_short_of_vacuum_is_solved():
    solver = solve((1.0, -3.5, 0.4), (1.0, 3.5, 0.4), 1.4)
    assert 0.0 < solver.pressure_star < 1e-3
    assert solver.velocity_star == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "left, right, gamma",
    [((0.0, 0.0, 1.0), SOD_RIGHT, 1.4), (SOD_LEFT, (0.125, 0.0, -0.1), 1.4),
     (SOD_LEFT, SOD_RIGHT, 1.0), (SOD_LEFT, (np.nan, 0.0, 0.1), 1.4)],
)
def test_unphysical_input_is_refused(left, right, gamma):
    with pytest.raises(KilonovaError):
        solve(left, right, gamma)


def test_shock_speed_of_a_rarefaction_is_an_error(sod):
    with pytest.raises(ValueError):
        sod.left_wave.shock_speed
