"""The relativistic shock-tube (srshock) comparison on synthetic snapshots.

The snapshots are written here in the layout of the engine's SR scheme
(whose own runs tests/validation/test_srshock.py checks): the usual /PartType0 datasets (Density is the
rest-frame n) plus ComputingFrameDensity (N), LorentzFactor,
CanonicalMomentum and CanonicalEnergy.  Filled with the exact solution, the
L1 errors are round-off; with known perturbations they are known in
advance, with max|exact| from REFERENCES.md section 3: N = 10 on the left,
v* = 0.714021 and P = 40/3.
"""

import json

import h5py
import numpy as np
import pytest

from kilonova.analysis import main
from kilonova.comparison import RelativisticShockComparison, compare_snapshot
from kilonova.snapshot import read_snapshot
from kilonova.srriemann import solve

GAMMA = 5.0 / 3.0
TIME = 0.4
PARTICLES = 2000
SMOOTHING_LENGTH = 0.003
SHELL_DENSITY = 5.070776
VELOCITY_STAR = 0.714021
SRSHOCK_PARAMETERS = {
    "Problem:type": "srshock",
    "Problem:dimension": "1",
    "Problem:left_density": "10.0",
    "Problem:left_pressure": "13.333333333333334",
    "Problem:left_velocity": "0.0",
    "Problem:right_density": "1.0",
    "Problem:right_pressure": "1e-6",
    "Problem:right_velocity": "0.0",
    "Problem:interface": "0.5",
    "EOS:gamma": "1.6666666666666667",
    "Output:directory": "out/srshock",
}
SHELL_KEYS = {"shell_density", "shell_density_exact", "shell_density_error", "shell_particles"}


def tube_positions(count=PARTICLES, length=1.0):
    return (np.arange(count) + 0.5) / count * length


def exact_fields(x, time, left=(10.0, 0.0, 40.0 / 3.0), right=(1.0, 0.0, 1e-6)):
    """Snapshot fields on the exact solution, (rest density, velocity, pressure) states."""
    profiles = solve(left, right, GAMMA).sample(x, time, 0.5)
    velocities = np.zeros((x.size, 3))
    velocities[:, 0] = profiles.velocity
    return {
        "coordinates": np.column_stack([x, np.zeros((x.size, 2))]),
        "velocities": velocities,
        "density": profiles.density,
        "pressure": profiles.pressure,
        "internal_energy": profiles.internal_energy,
        "ComputingFrameDensity": profiles.computing_frame_density,
        "LorentzFactor": profiles.lorentz_factor,
        "CanonicalMomentum": profiles.canonical_momentum,
        "CanonicalEnergy": profiles.canonical_energy,
    }


SCHEME_DATASETS = ("ComputingFrameDensity", "LorentzFactor", "CanonicalMomentum",
                   "CanonicalEnergy")


@pytest.fixture
def srshock_run(tmp_path, write_snapshot):
    """Write snapshot_0000 (t = 0) and snapshot_0001 (t = 0.4) of a run.

    ``srshock_run(modify=, parameters=, fields=, frozen=, length=, omit=)``:
    ``modify`` may change the t = 0.4 fields, ``fields(x, t)`` replaces
    ``exact_fields``, ``omit`` names scheme datasets to leave out.
    """

    def make(modify=None, parameters=None, fields=exact_fields, frozen=None, length=1.0,
             omit=()):
        run = tmp_path / "run"
        run.mkdir(exist_ok=True)
        chosen = dict(SRSHOCK_PARAMETERS, **(parameters or {}))
        x = tube_positions(length=length)
        for number, time in ((0, 0.0), (1, TIME)):
            values = fields(x, time)
            if modify is not None and time > 0.0:
                modify(values)
            scheme = {name: values.pop(name) for name in SCHEME_DATASETS}
            path = write_snapshot(
                run / f"snapshot_{number:04d}.hdf5",
                time=time,
                parameters=chosen,
                smoothing_length=np.full(x.size, SMOOTHING_LENGTH),
                frozen=frozen,
                box_lengths=(length, 1.0, 1.0),
                **values,
            )
            with h5py.File(path, "a") as handle:
                handle["Header"].attrs["Scheme"] = np.bytes_(b"special_relativistic")
                for name, data in scheme.items():
                    if name not in omit:
                        handle["PartType0"][name] = data
        return run

    return make


def compare_json(capsys, *arguments):
    assert main(["compare", *map(str, arguments), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def expected_shell_count(x, margin=3.0 * SMOOTHING_LENGTH):
    """Particles more than ``margin`` inside both shell bounds.

    The count is computed here as x > contact + margin, the comparison as
    x - contact > margin: they can only differ for a particle within
    round-off of a bound, so none may lie within 1e-9 of one.
    """
    solver = solve((10.0, 0.0, 40.0 / 3.0), (1.0, 0.0, 1e-6), GAMMA)
    positions = solver.wave_positions(TIME, 0.5)
    lower, upper = positions["contact"] + margin, positions["right_head"] - margin
    assert np.min(np.abs(x - lower)) > 1e-9 and np.min(np.abs(x - upper)) > 1e-9
    return int(np.count_nonzero((x > lower) & (x < upper)))


def test_snapshot_reader_keeps_the_scheme_datasets(srshock_run):
    snapshot = read_snapshot(srshock_run() / "snapshot_0001.hdf5")
    assert set(SCHEME_DATASETS) <= set(snapshot.scheme_fields)
    assert snapshot.scheme_field("LorentzFactor").shape == (PARTICLES,)


def test_exact_snapshot_has_round_off_errors(capsys, srshock_run):
    result = compare_json(capsys, srshock_run())
    assert result["snapshot"].endswith("snapshot_0001.hdf5")
    assert result["time"] == TIME
    assert result["n_particles"] == PARTICLES
    assert set(result["l1"]) == {"computing_frame_density", "velocity", "pressure",
                                 "rest_density"}
    for name, value in result["l1"].items():
        assert value < 1e-12, name
    assert SHELL_KEYS <= set(result)
    assert result["shell_density_exact"] == pytest.approx(SHELL_DENSITY, abs=5e-7)
    assert result["shell_density"] == pytest.approx(result["shell_density_exact"], rel=1e-14)
    assert result["shell_particles"] == expected_shell_count(tube_positions())
    assert result["shell_particles"] > 40


def test_constant_offsets_give_offset_over_max_exact(capsys, srshock_run):
    def offset(fields):
        fields["ComputingFrameDensity"] += 0.1
        fields["velocities"][:, 0] += 0.01
        fields["pressure"] += 0.02

    l1 = compare_json(capsys, srshock_run(modify=offset))["l1"]
    assert l1["computing_frame_density"] == pytest.approx(0.1 / 10.0, rel=1e-9)
    assert l1["velocity"] == pytest.approx(0.01 / VELOCITY_STAR, rel=1e-5)
    assert l1["pressure"] == pytest.approx(0.02 / (40.0 / 3.0), rel=1e-9)
    assert l1["rest_density"] < 1e-12


def test_shell_density_error_is_measured(capsys, srshock_run):
    """Lowering n by 2% inside the shell shows as a -2% shell error and in L1(n)."""
    x = tube_positions()
    solver = solve((10.0, 0.0, 40.0 / 3.0), (1.0, 0.0, 1e-6), GAMMA)
    positions = solver.wave_positions(TIME, 0.5)
    shell = (x > positions["contact"]) & (x < positions["right_head"])

    def lower_shell(fields):
        fields["density"][shell] *= 0.98

    result = compare_json(capsys, srshock_run(modify=lower_shell))
    assert result["shell_density_error"] == pytest.approx(-0.02, rel=1e-10)
    expected = 0.02 * np.count_nonzero(shell) * solver.density_star_right / (
        PARTICLES * 10.0
    )
    assert result["l1"]["rest_density"] == pytest.approx(expected, rel=1e-10)
    assert result["l1"]["computing_frame_density"] < 1e-12


def test_margin_keeps_smeared_edges_out_of_the_shell_mean(srshock_run):
    """Values spoiled within 3 h of the contact and shock do not enter the mean."""
    x = tube_positions()
    solver = solve((10.0, 0.0, 40.0 / 3.0), (1.0, 0.0, 1e-6), GAMMA)
    positions = solver.wave_positions(TIME, 0.5)
    near = (np.abs(x - positions["contact"]) < 2.9 * SMOOTHING_LENGTH) | (
        np.abs(x - positions["right_head"]) < 2.9 * SMOOTHING_LENGTH
    )

    def smear(fields):
        fields["density"][near] = 3.0

    comparison = compare_snapshot(
        read_snapshot(srshock_run(modify=smear) / "snapshot_0001.hdf5")
    )
    assert isinstance(comparison, RelativisticShockComparison)
    assert comparison.shell_density == pytest.approx(solver.density_star_right, rel=1e-14)
    assert comparison.l1["rest_density"] > 1e-3


def test_initial_snapshot_has_no_shell(capsys, srshock_run):
    result = compare_json(capsys, srshock_run(), "--snapshot", 0)
    assert result["time"] == 0.0
    assert all(value == 0.0 for value in result["l1"].values())
    assert result["shell_particles"] == 0
    assert result["shell_density"] is None
    assert result["shell_density_error"] is None


def test_density_parameters_are_computing_frame_densities(capsys, srshock_run,
                                                         away_from_discontinuities):
    """With moving states the set-up's density N gives the rest density N / W.

    The comparison's solver starts from n = N sqrt(1 - v^2), which may differ
    from this test's n in the last bit, and so may its wave positions: no
    particle may sit within round-off of a contact or shock.
    """
    left = (10.0, 0.3, 40.0 / 3.0)  # rest density, velocity, pressure
    right = (1.0, -0.2, 1e-6)
    x = tube_positions()
    assert away_from_discontinuities(x, solve(left, right, GAMMA), TIME, 0.5).size == x.size

    def boosted(x, time):
        return exact_fields(x, time, left, right)

    def lab(state):
        return float(state[0] / np.sqrt(1.0 - state[1] ** 2))

    parameters = {
        "Problem:left_density": repr(lab(left)),
        "Problem:left_velocity": "0.3",
        "Problem:right_density": repr(lab(right)),
        "Problem:right_velocity": "-0.2",
    }
    result = compare_json(capsys, srshock_run(fields=boosted, parameters=parameters))
    for name, value in result["l1"].items():
        assert value < 1e-12, name
    assert result["shell_density"] == pytest.approx(
        solve(left, right, GAMMA).density_star_right, rel=1e-12
    )


def test_default_region_is_the_unit_tube(capsys, srshock_run):
    """In a longer box only 0 < x < 1 is compared unless Problem:x_max says otherwise."""
    def spoil_beyond_one(fields):
        fields["pressure"][fields["coordinates"][:, 0] > 1.0] = 5.0

    run = srshock_run(modify=spoil_beyond_one, length=1.25)
    x = tube_positions(length=1.25)
    result = compare_json(capsys, run)
    assert result["n_particles"] == np.count_nonzero(x < 1.0)
    assert result["l1"]["pressure"] < 1e-12
    widened = compare_json(capsys, run, "--xmax", 1.25)
    assert widened["l1"]["pressure"] > 0.01


def test_frozen_particles_are_not_compared(capsys, srshock_run):
    frozen = np.zeros(PARTICLES, dtype=np.uint8)
    frozen[:20] = 1
    frozen[-20:] = 1

    def spoil_frozen(fields):
        fields["ComputingFrameDensity"][:20] = 99.0
        fields["velocities"][-20:, 0] = 0.9

    result = compare_json(capsys, srshock_run(modify=spoil_frozen, frozen=frozen))
    assert result["n_particles"] == PARTICLES - 40
    assert all(value < 1e-12 for value in result["l1"].values())


def test_missing_computing_frame_density_exits_with_2(capsys, srshock_run):
    assert main(["compare", str(srshock_run(omit=("ComputingFrameDensity",)))]) == 2
    assert "ComputingFrameDensity" in capsys.readouterr().err


def test_superluminal_parameter_exits_with_2(capsys, srshock_run):
    run = srshock_run(parameters={"Problem:left_velocity": "1.0"})
    assert main(["compare", str(run)]) == 2
    assert "Problem:left_velocity" in capsys.readouterr().err


def test_table_output(capsys, srshock_run):
    run = srshock_run()
    assert main(["compare", str(run)]) == 0
    output = capsys.readouterr().out
    assert "problem:   srshock" in output
    assert "rarefaction | shock" in output
    assert "shell n:   5.07078 mean of" in output
    for name in ("computing_frame_density", "velocity", "pressure", "rest_density"):
        assert name in output


def test_plot_command_writes_a_png(srshock_run, plot_writes_png):
    plot_writes_png(srshock_run())


def test_compare_with_plot_writes_png_and_json(srshock_run, compare_with_plot):
    assert compare_with_plot(srshock_run())["shell_particles"] > 0


def test_exact_curve_jumps_at_the_contact_and_shock(srshock_run):
    """The drawn exact n jumps at both shell bounds: n*_L -> n*_R at the contact,
    n*_R -> n_R at the shock.

    The curve's nearest points below and above each bound must lie within a
    tolerance (1e-6 of the tube's length, far above round-off and far below
    the grid's spacing) and hold the states of either side.  Nothing here
    asks the curve's points and the bound to agree in the last bit.
    """
    comparison = compare_snapshot(read_snapshot(srshock_run() / "snapshot_0001.hdf5"))
    density = next(p for p in comparison.profiles if p.name == "rest_density")
    solver = comparison.solver
    low, high = comparison.shell
    curve = comparison.curve_coordinate
    tolerance = 1e-6 * (curve[-1] - curve[0])
    sides = {
        low: (solver.density_star_left, solver.density_star_right),
        high: (solver.density_star_right, solver.right_state.density),
    }
    for bound, (expected_before, expected_after) in sides.items():
        below = np.flatnonzero(curve < bound)[-1]
        above = np.flatnonzero(curve > bound)[0]
        assert bound - curve[below] < tolerance and curve[above] - bound < tolerance
        before, after = density.exact_on_curve[below], density.exact_on_curve[above]
        assert before == pytest.approx(expected_before, rel=1e-12)
        assert after == pytest.approx(expected_after, rel=1e-12)
        assert abs(after - before) > 1.0
