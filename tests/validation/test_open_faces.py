"""Open faces (issue 15, item 8): a particle that crosses an open face leaves
the run. It is removed before the next force evaluation, what it carried is
added to that face's outflow columns of conserved.csv, and no snapshot holds
a coordinate outside [0, BoxSize). A tube streaming at v = 1 through open
ends: the gas plus the outflow keeps its mass exactly and, with global
steps, its momentum to round-off; restarts and ranks change no bit."""

import h5py
import numpy as np
import pytest

from conftest import run_engine, run_problem, PROBLEMS
from kilonova.snapshot import list_snapshots, read_conserved_log
from test_mpi_runs import MPIRUN, mpi_run, particle_bytes

STREAM = ("Problem:resolution=200", "Problem:left_velocity=1", "Problem:right_velocity=1",
          "Boundary:x=open", "TimeIntegration:end_time=0.3", "Output:times=[0.1, 0.2]")
FACES = ("x_lower", "x_upper")


def with_outflow(log, quantity, gas_column=None):
    total = log[gas_column or quantity].copy()
    for face in FACES:
        total += log[f"outflow_{face}_{quantity}"]
    return total


@pytest.fixture(scope="module", params=["global", "block"])
def stream(request, tmp_path_factory):
    directory = tmp_path_factory.mktemp(f"open_{request.param}")
    run_problem("sod", directory, *STREAM, f"TimeIntegration:time_steps={request.param}")
    return request.param, directory


def test_no_snapshot_holds_a_particle_outside_the_box(stream):
    _, directory = stream
    counts = []
    for path in list_snapshots(directory):
        with h5py.File(path, "r") as f:
            x = f["PartType0/Coordinates"][:, 0]
            box = f["Header"].attrs["BoxSize"]
            ids = f["PartType0/ParticleIDs"][()]
        assert x.min() >= 0.0 and x.max() < box
        assert len(np.unique(ids)) == len(ids)
        counts.append(len(x))
    assert counts[-1] < counts[0] - 20  # real outflow: a fifth of the tube leaves


def test_mass_and_momentum_are_those_of_gas_plus_outflow(stream):
    steps, directory = stream
    log = read_conserved_log(directory)
    mass = with_outflow(log, "mass")
    assert log["outflow_x_upper_mass"][-1] > 0.15 * mass[0]
    # The trailing edge expands into the vacuum behind it: some gas leaves there too.
    assert log["outflow_x_lower_mass"][-1] < log["outflow_x_upper_mass"][-1]
    np.testing.assert_allclose(mass, mass[0], rtol=1e-14, atol=0)
    momentum = with_outflow(log, "momentum_x")
    energy = with_outflow(log, "energy", "total_energy")
    if steps == "global":
        np.testing.assert_allclose(momentum, momentum[0], rtol=1e-13, atol=0)
        assert np.abs(energy / energy[0] - 1).max() < 2e-4
    else:
        # Block steps: a particle leaves in the middle of its inactive
        # neighbours' steps, whose kicks keep its force (docs/validation.md).
        assert np.abs(momentum / momentum[0] - 1).max() < 1e-2
        assert np.abs(energy / energy[0] - 1).max() < 1e-2


def test_an_open_run_restarts_bitwise(stream, tmp_path):
    steps, reference = stream
    run_problem("sod", tmp_path, *STREAM, f"TimeIntegration:time_steps={steps}",
                "TimeIntegration:stop_after_steps=150")
    arguments = ["run", PROBLEMS / "sod.yaml", "-P", f"Output:directory={tmp_path}", "--quiet",
                 "--restart", tmp_path / "checkpoint.hdf5"]
    for item in (*STREAM, f"TimeIntegration:time_steps={steps}"):
        arguments += ["-P", item]
    run_engine(arguments)
    assert (tmp_path / "conserved.csv").read_bytes() == (reference / "conserved.csv").read_bytes()
    for a, b in zip(list_snapshots(reference), list_snapshots(tmp_path), strict=True):
        assert particle_bytes(a) == particle_bytes(b)


@pytest.mark.skipif(MPIRUN is None, reason="no mpirun (MPI not installed)")
@pytest.mark.parametrize("ranks", [3])
def test_an_open_run_is_bitwise_on_several_ranks(stream, tmp_path, ranks):
    steps, reference = stream
    mpi_run(ranks, 1, "sod.yaml", tmp_path, [*STREAM, f"TimeIntegration:time_steps={steps}"])
    assert (tmp_path / "conserved.csv").read_bytes() == (reference / "conserved.csv").read_bytes()
    for a, b in zip(list_snapshots(reference), list_snapshots(tmp_path), strict=True):
        assert particle_bytes(a) == particle_bytes(b)
