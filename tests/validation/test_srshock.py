"""The special-relativistic scheme (SPH:scheme special_relativistic, Rosswog
2010) on the relativistic shock tube (Marti & Mueller problem 1) against the
exact SR Riemann solution, in 1D and 2D; its conservation; and its Newtonian
limit on the Sod states against the Newtonian exact solution."""

import numpy as np
import pytest

from conftest import final_l1, run_problem
from kilonova.comparison import compare_snapshot
from kilonova.snapshot import find_snapshot, read_conserved_log, read_snapshot

# Issue 6, problems/srshock1d.yaml at 1600 particles per unit length, t = 0.4,
# over 0 < x < 1; the shell's rest-frame density within 5% of 5.0708.
SRSHOCK_1D_TARGETS = {"velocity": 0.011, "pressure": 0.007, "computing_frame_density": 0.009}


@pytest.fixture(scope="module")
def srshock_runs(tmp_path_factory):
    cache = {}

    def run(resolution=1600):
        if resolution not in cache:
            directory = tmp_path_factory.mktemp(f"srshock_{resolution}")
            run_problem("srshock1d", directory, f"Problem:resolution={resolution}")
            cache[resolution] = directory
        return cache[resolution]

    return run


def test_srshock_1d_meets_the_targets(srshock_runs):
    comparison = compare_snapshot(read_snapshot(find_snapshot(srshock_runs(1600))))
    assert comparison.time == pytest.approx(0.4)
    for quantity, bound in SRSHOCK_1D_TARGETS.items():
        value = comparison.l1[quantity]
        assert value <= bound, f"L1({quantity}) = {value:.5f} > {bound}"
    assert comparison.shell_density_exact == pytest.approx(5.0708, abs=1e-4)
    assert comparison.shell_count >= 20
    assert abs(comparison.shell_density_error) <= 0.05, (
        f"shell n = {comparison.shell_density:.4f}, {100 * comparison.shell_density_error:+.2f}%")


def test_srshock_1d_errors_fall_as_resolution_doubles(srshock_runs):
    errors = [final_l1(srshock_runs(n)) for n in (400, 800, 1600)]
    for quantity in SRSHOCK_1D_TARGETS:
        series = [e[quantity] for e in errors]
        assert series[0] > series[1] > series[2], f"L1({quantity}) over 400/800/1600: {series}"


def test_srshock_snapshot_carries_the_scheme_fields(srshock_runs):
    snapshot = read_snapshot(find_snapshot(srshock_runs(400)))
    assert snapshot.scheme == "special_relativistic"
    N = snapshot.scheme_field("ComputingFrameDensity")
    gamma = snapshot.scheme_field("LorentzFactor")
    S = snapshot.scheme_field("CanonicalMomentum")
    epsilon = snapshot.scheme_field("CanonicalEnergy")
    v = snapshot.velocities
    # The datasets are one state: N = gamma n, gamma = (1 - v^2)^-1/2,
    # S = gamma w v and epsilon = gamma w - P/N with w = 1 + u + P/n.
    n, u, P = snapshot.density, snapshot.internal_energy, snapshot.pressure
    w = 1.0 + u + P / n
    np.testing.assert_allclose(N, gamma * n, rtol=1e-12)
    np.testing.assert_allclose(gamma, 1.0 / np.sqrt(1.0 - np.sum(v**2, axis=1)), rtol=1e-10)
    np.testing.assert_allclose(S[:, 0], gamma * w * v[:, 0], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(epsilon, gamma * w - P / N, rtol=1e-10)
    assert gamma.max() > 1.4  # the shell moves at v* = 0.714, gamma* = 1.43


def test_periodic_srshock_conserves_momentum_and_energy_to_round_off(tmp_path):
    # Both interfaces evolve and nothing is frozen: the pair terms (pressure
    # work with kick-centred velocities, dissipation) are antisymmetric, so
    # sum nu S and sum nu (epsilon - 1) keep their initial values.
    run_problem("srshock1d", tmp_path, "Boundary:x=periodic", "Problem:resolution=400",
                "TimeIntegration:end_time=0.2")
    log = read_conserved_log(tmp_path)
    assert np.all(log["mass"] == log["mass"][0])
    energy = log["total_energy"]
    assert np.max(np.abs(energy - energy[0])) <= 1e-13 * energy[0]
    assert np.max(log["kinetic_energy"]) > 1.0  # the flow is relativistic
    assert np.max(np.abs(log["momentum_x"])) <= 1e-13 * energy[0]


def test_srshock_2d_matches_the_1d_solution(tmp_path):
    run_problem("srshock2d", tmp_path)
    comparison = compare_snapshot(read_snapshot(find_snapshot(tmp_path)))
    assert comparison.l1["velocity"] <= 0.03, f"2D L1(v) = {comparison.l1['velocity']:.4f}"
    snapshot = read_snapshot(find_snapshot(tmp_path))
    assert snapshot.dimension == 2
    # The flow stays planar: the lattice rearranges in the shock front only.
    transverse = np.sqrt(np.mean(snapshot.velocities[:, 1] ** 2))
    assert transverse < 0.02, f"rms transverse velocity {transverse:.4f}"


# Sod's states with the pressures scaled by 1e-6 (speeds by 1e-3, times by
# 1e3): the SR scheme must match the Newtonian exact solution as well as the
# Newtonian scheme does at the same resolution (their dissipation differs:
# Chow-Monaghan K = 0.5 with its energy term vs Monaghan alpha = 1, beta = 2).
NEWTONIAN_LIMIT = ["Problem:left_pressure=1e-6", "Problem:right_pressure=1e-7",
                   "TimeIntegration:end_time=200", "Output:times=[]", "Problem:resolution=400"]


def test_newtonian_limit_matches_the_newtonian_exact_solution(tmp_path):
    run_problem("sod", tmp_path / "sr", "SPH:scheme=special_relativistic", *NEWTONIAN_LIMIT)
    run_problem("sod", tmp_path / "newtonian", *NEWTONIAN_LIMIT)
    relativistic = compare_snapshot(read_snapshot(find_snapshot(tmp_path / "sr")))
    newtonian = compare_snapshot(read_snapshot(find_snapshot(tmp_path / "newtonian")))
    assert read_snapshot(find_snapshot(tmp_path / "sr")).scheme == "special_relativistic"
    assert np.abs(read_snapshot(find_snapshot(tmp_path / "sr")).velocities).max() < 2e-3
    for quantity in ("density", "velocity", "pressure"):
        sr, nw = relativistic.l1[quantity], newtonian.l1[quantity]
        assert sr <= 1.25 * nw, f"L1({quantity}): SR {sr:.5f} vs Newtonian {nw:.5f}"
    # The Sod targets of issue 2 hold at 400/unit length already for v and P.
    assert relativistic.l1["velocity"] <= 0.015 and relativistic.l1["pressure"] <= 0.007
