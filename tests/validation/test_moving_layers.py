"""Frozen layers that move (issue 15, item 7): frozen particles drift with
their prescribed velocity; the inflow layer feeds the gas and is refilled by
new rows at its face, the outflow layer takes up the gas and retires past
its face. A Galilean-boosted Sod tube (v = 0.2 and v = 1, frozen ends, 800
particles per unit length) then gives the L1 errors of the tube at rest,
measured over the same stretch of the flow moved with it."""

import numpy as np
import pytest

from conftest import PROBLEMS, run_engine, run_problem
from kilonova.comparison import compare_snapshot
from kilonova.snapshot import list_snapshots, read_conserved_log, read_snapshot
from test_mpi_runs import MPIRUN, mpi_run, particle_bytes

END = 0.2
WINDOW = (0.2, 0.9)  # the waves of the tube at rest at t = 0.2, with some quiet gas


def boosted(directory, speed, *more):
    run_problem("sod", directory, f"Problem:left_velocity={speed}",
                f"Problem:right_velocity={speed}", "Problem:x_max=1.5", "Output:times=[0.1]",
                *more)


@pytest.fixture(scope="module")
def tubes(tmp_path_factory):
    runs = {}
    for speed in (0.0, 0.2, 1.0):
        runs[speed] = tmp_path_factory.mktemp(f"boost_{speed}")
        boosted(runs[speed], speed)
    return runs


def errors(directory, speed):
    snapshot = read_snapshot(list_snapshots(directory)[-1])
    assert snapshot.time == END
    shift = speed * END
    l1 = compare_snapshot(snapshot, WINDOW[0] + shift, WINDOW[1] + shift).l1
    # L1(v) is normalised by max |v_exact|, which the boost raises: compare
    # the unnormalised error.
    return {"density": l1["density"], "pressure": l1["pressure"],
            "internal_energy": l1["internal_energy"],
            "velocity": l1["velocity"] * (0.92745 + speed)}


@pytest.mark.parametrize("speed", [0.2, 1.0])
def test_boosted_tube_has_the_errors_of_the_tube_at_rest(tubes, speed):
    rest, moving = errors(tubes[0.0], 0.0), errors(tubes[speed], speed)
    for quantity, value in rest.items():
        assert moving[quantity] == pytest.approx(value, rel=0.10), (quantity, moving, rest)
    assert rest["density"] < 0.01


def test_layers_move_and_exchange_particles_with_the_gas(tubes):
    log = read_conserved_log(tubes[1.0])
    # 0.2 of left-state gas (rho 1) entered, 0.025 of right-state gas left.
    assert -log["outflow_x_lower_mass"][-1] == pytest.approx(0.2, rel=0.02)
    assert log["outflow_x_upper_mass"][-1] == pytest.approx(0.025, rel=0.1)
    mass = log["mass"] + log["outflow_x_lower_mass"] + log["outflow_x_upper_mass"]
    np.testing.assert_allclose(mass, mass[0], rtol=1e-14, atol=0)
    for path in list_snapshots(tubes[1.0]):
        s = read_snapshot(path)
        assert s.coordinates[:, 0].min() >= 0.0 and s.coordinates[:, 0].max() < 1.5
        assert len(np.unique(s.ids)) == len(s.ids)


def test_a_layer_at_rest_is_the_frozen_boundary_as_before(tubes):
    log = read_conserved_log(tubes[0.0])
    assert "outflow_x_lower_mass" not in log  # nothing moves through it


CASE = ("Problem:left_velocity=1", "Problem:right_velocity=1", "Problem:x_max=1.5",
        "Problem:resolution=400", "Output:times=[0.1]")


@pytest.fixture(scope="module", params=["global", "block"])
def reference(request, tmp_path_factory):
    directory = tmp_path_factory.mktemp(f"layers_{request.param}")
    run_problem("sod", directory, *CASE, f"TimeIntegration:time_steps={request.param}")
    return request.param, directory


def same_run(a, b):
    assert (a / "conserved.csv").read_bytes() == (b / "conserved.csv").read_bytes()
    for x, y in zip(list_snapshots(a), list_snapshots(b), strict=True):
        assert particle_bytes(x) == particle_bytes(y)


def test_moving_layers_restart_bitwise(reference, tmp_path):
    steps, directory = reference
    overrides = (*CASE, f"TimeIntegration:time_steps={steps}")
    run_problem("sod", tmp_path, *overrides, "TimeIntegration:stop_after_steps=100")
    arguments = ["run", PROBLEMS / "sod.yaml", "-P", f"Output:directory={tmp_path}", "--quiet",
                 "--restart", tmp_path / "checkpoint.hdf5"]
    for item in overrides:
        arguments += ["-P", item]
    run_engine(arguments)
    same_run(directory, tmp_path)


@pytest.mark.skipif(MPIRUN is None, reason="no mpirun (MPI not installed)")
def test_moving_layers_are_bitwise_on_three_ranks(reference, tmp_path):
    steps, directory = reference
    mpi_run(3, 1, "sod.yaml", tmp_path, [*CASE, f"TimeIntegration:time_steps={steps}"])
    same_run(directory, tmp_path)
