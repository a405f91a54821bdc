"""Reflecting walls (mirror ghosts): gas at rest stays at rest, a shock
reflects at the exact speed, energy is conserved, and a wall is exactly the
mirror-symmetric flow without it."""

import numpy as np
import pytest

from conftest import run_problem
from kilonova.riemann import ExactRiemannSolver, GasState
from kilonova.snapshot import list_snapshots, read_conserved_log, read_snapshot

UNIFORM = ["Problem:right_density=1", "Problem:right_pressure=1"]


@pytest.mark.parametrize("dimension, walls", [(1, "x"), (2, "x"), (2, "xy"), (3, "xy")])
def test_gas_at_rest_against_walls_stays_at_rest(tmp_path, dimension, walls):
    resolution = 200 if dimension == 1 else 40
    overrides = UNIFORM + [f"Problem:dimension={dimension}", f"Problem:resolution={resolution}",
                           "Problem:transverse_width=0.2", "TimeIntegration:end_time=0.4",
                           "Output:times=[]"]
    overrides += [f"Boundary:{axis}=reflecting" for axis in walls]
    run_problem("sod", tmp_path, *overrides)
    steps = read_conserved_log(tmp_path)["step"][-1]
    assert steps >= 100
    final = read_snapshot(list_snapshots(tmp_path)[-1])
    assert np.abs(final.velocities).max() < 1e-10
    assert final.n_particles == read_snapshot(list_snapshots(tmp_path)[0]).n_particles


# Gas streaming at -1 into a wall at x = 0: the reflected shock of the
# symmetric collision (rho, +1, P) | (rho, -1, P).
STREAM = {"density": 1.0, "velocity": -1.0, "pressure": 0.01}
GAMMA = 5.0 / 3.0
TIMES = [0.2, 0.3, 0.4, 0.5, 0.6]


def stream_overrides(state):
    return [f"Problem:{side}_{name}={value}" for side in ("left", "right")
            for name, value in state.items()] + [
        f"EOS:gamma={GAMMA!r}", "Problem:resolution=400",
        f"TimeIntegration:end_time={TIMES[-1]}", f"Output:times={TIMES[:-1]}"]


def exact_reflected_shock():
    solver = ExactRiemannSolver(GasState(1.0, 1.0, 0.01), GasState(1.0, -1.0, 0.01), GAMMA)
    return solver.right_wave.shock_speed, solver.density_star_right


def shock_positions(directory, post_shock_density, mirror_about=None):
    """Where the density crosses half-way between ambient and post-shock,
    walking out from the wall, at each snapshot after the start."""
    half = 0.5 * (1.0 + post_shock_density)
    times, positions = [], []
    for path in list_snapshots(directory)[1:]:
        s = read_snapshot(path)
        x = s.coordinates[:, 0]
        if mirror_about is not None:  # the left half of a symmetric run, seen from its centre
            keep = x < mirror_about
            x, rho = mirror_about - x[keep], s.density[keep]
        else:
            rho = s.density
        order = np.argsort(x)
        x, rho = x[order], rho[order]
        i = np.nonzero((rho[:-1] >= half) & (rho[1:] < half))[0][0]
        positions.append(x[i] + (half - rho[i]) * (x[i + 1] - x[i]) / (rho[i + 1] - rho[i]))
        times.append(s.time)
    return np.array(times), np.array(positions)


@pytest.mark.parametrize("kernel", ["M6", "WendlandC4"])
def test_reflected_shock_moves_at_the_exact_speed(tmp_path, kernel):
    speed, rho2 = exact_reflected_shock()
    run_problem("sod", tmp_path, *stream_overrides(STREAM), "Boundary:x=open",
                "Boundary:x_lower=reflecting", f"SPH:kernel={kernel}", "SPH:eta=0")
    times, positions = shock_positions(tmp_path, rho2)
    assert times.tolist() == TIMES
    measured = np.polyfit(times, positions, 1)[0]
    assert abs(measured / speed - 1.0) < 0.02, f"{kernel}: {measured:.5f} vs exact {speed:.5f}"


def test_wall_equals_the_mirror_symmetric_collision(tmp_path):
    """A reflecting wall must act as the mirror image of the gas: the same
    stream run against walls and as half of a symmetric collision in a
    periodic box twice as long gives the same flow."""
    walls, periodic = tmp_path / "walls", tmp_path / "periodic"
    run_problem("sod", walls, *stream_overrides(STREAM), "Boundary:x=reflecting")
    mirrored = dict(STREAM)
    run_problem("sod", periodic, *stream_overrides(mirrored), "Problem:x_max=2",
                "Problem:interface=1", "Problem:left_velocity=1", "Problem:right_velocity=-1",
                "Boundary:x=periodic")
    for a_path, b_path in zip(list_snapshots(walls), list_snapshots(periodic)):
        a, b = read_snapshot(a_path), read_snapshot(b_path)
        assert a.time == b.time
        # Wall run particle at x  <->  periodic-run particle at 1 - x.
        xa = a.coordinates[:, 0]
        keep = b.coordinates[:, 0] < 1.0
        xb = 1.0 - b.coordinates[keep, 0]
        ia, ib = np.argsort(xa), np.argsort(xb)
        np.testing.assert_allclose(xa[ia], xb[ib], rtol=0, atol=1e-9)
        np.testing.assert_allclose(a.density[ia], b.density[keep][ib], rtol=1e-8)
        np.testing.assert_allclose(a.velocities[ia, 0], -b.velocities[keep, 0][ib], atol=1e-8)
    # The M4 shock speed itself carries the kernel's lattice error (about 2%
    # at eta = 1.2 in 1D); the equality above shows it is not the wall's.


def test_energy_is_conserved_with_walls(tmp_path):
    run_problem("sod", tmp_path, "Boundary:x=reflecting", "TimeIntegration:end_time=0.45",
                "Output:times=[0.3]")
    log = read_conserved_log(tmp_path)
    energy = log["total_energy"]
    assert np.abs(energy - energy[0]).max() / energy[0] < 1e-4
    # The shock has reflected off the right wall by t = 0.3 (it arrives at 0.285).
    final = read_snapshot(list_snapshots(tmp_path)[-1])
    assert final.density[final.coordinates[:, 0] > 0.95].max() > 0.4
