"""An output folder never mixes two runs (issue 15, item 1): every output
carries the run's identifier; a new run refuses a folder holding another
run's outputs unless asked to replace them, which removes exactly the files
kilonova writes; a restart continues only its own run."""

import re
import subprocess

import h5py
import pytest

from conftest import ENGINE, PROBLEMS, run_engine
from kilonova.snapshot import list_snapshots
from test_mpi_runs import MPIRUN, mpi_run

SOD = PROBLEMS / "sod.yaml"
SHORT = ("Problem:resolution=200", "TimeIntegration:end_time=0.1")


def sod(directory, *overrides, check=True):
    arguments = ["run", SOD, "-P", f"Output:directory={directory}", "--quiet"]
    for item in (*SHORT, *overrides):
        arguments += ["-P", item]
    return run_engine(arguments, check=check)


def identifier_of_parameters(directory):
    first = (directory / "used_parameters.yaml").read_text().splitlines()[0]
    match = re.fullmatch(r"# RunIdentifier: ([0-9a-f]{32})", first)
    assert match, first
    return match.group(1)


def header_identifier(path):
    with h5py.File(path, "r") as f:
        return f["Header"].attrs["RunIdentifier"].decode()


def test_every_output_carries_the_run_identifier(tmp_path):
    sod(tmp_path, "Output:times=[0.05]", "TimeIntegration:stop_after_steps=30")
    identifier = identifier_of_parameters(tmp_path)
    assert [header_identifier(p) for p in list_snapshots(tmp_path)] == [identifier] * 2
    assert header_identifier(tmp_path / "checkpoint.hdf5") == identifier
    other = tmp_path / "other"
    sod(other)
    assert identifier_of_parameters(other) != identifier


def test_a_second_run_into_the_folder_is_refused_with_one_line(tmp_path):
    sod(tmp_path, "Output:times=[0.025, 0.05, 0.075]")
    before = sorted(p.name for p in tmp_path.iterdir())
    result = sod(tmp_path, check=False)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Output:directory" in lines[0] and str(tmp_path) in lines[0]
    assert "--overwrite" in lines[0] and "Output:overwrite" in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("how", ["parameter", "flag"])
def test_overwrite_replaces_exactly_kilonova_outputs(tmp_path, how):
    sod(tmp_path, "Output:times=[0.025, 0.05, 0.075]")
    assert len(list_snapshots(tmp_path)) == 5
    (tmp_path / "checkpoint.hdf5.tmp").write_text("left by a killed run")
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "snapshot_old.hdf5").write_text("not kilonova's name pattern")
    old = identifier_of_parameters(tmp_path)
    if how == "parameter":
        sod(tmp_path, "Output:overwrite=true")
    else:
        arguments = ["run", SOD, "-P", f"Output:directory={tmp_path}", "--quiet", "--overwrite"]
        for item in SHORT:
            arguments += ["-P", item]
        run_engine(arguments)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["conserved.csv", "notes.txt", "snapshot_0000.hdf5", "snapshot_0001.hdf5",
                     "snapshot_old.hdf5", "timings.json", "used_parameters.yaml"]
    new = identifier_of_parameters(tmp_path)
    assert new != old
    assert {header_identifier(p) for p in list_snapshots(tmp_path)} == {new}


def test_the_analysis_reports_the_new_runs_last_snapshot(tmp_path):
    sod(tmp_path, "Output:times=[0.025, 0.05, 0.075]", "TimeIntegration:end_time=0.2")
    sod(tmp_path, "Output:overwrite=true")
    result = subprocess.run([str(ENGINE.parents[2] / ".venv" / "bin" / "python"), "-m",
                             "kilonova.analysis", "compare", str(tmp_path)],
                            capture_output=True, text=True, check=True)
    assert "snapshot_0001" in result.stdout and "snapshot_0004" not in result.stdout


def test_a_restart_continues_its_own_run_only(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    sod(first, "TimeIntegration:stop_after_steps=30")
    identifier = identifier_of_parameters(first)
    sod(second)
    # Continuing into the folder of another run is refused ...
    arguments = ["run", SOD, "-P", f"Output:directory={second}", "--quiet", "--restart",
                 first / "checkpoint.hdf5"]
    for item in SHORT:
        arguments += ["-P", item]
    refused = run_engine(arguments, check=False)
    assert refused.returncode == 2 and identifier in refused.stderr
    assert "another run" in refused.stderr
    # ... its own folder it continues, keeping the identifier.
    arguments[3] = f"Output:directory={first}"
    run_engine(arguments)
    assert identifier_of_parameters(first) == identifier
    assert {header_identifier(p) for p in list_snapshots(first)} == {identifier}


@pytest.mark.skipif(MPIRUN is None, reason="no mpirun (MPI not installed)")
def test_distributed_runs_share_one_identifier_and_refuse_together(tmp_path):
    mpi_run(2, 1, "sod.yaml", tmp_path, SHORT)
    identifier = identifier_of_parameters(tmp_path)
    assert {header_identifier(p) for p in list_snapshots(tmp_path)} == {identifier}
    result = mpi_run(2, 1, "sod.yaml", tmp_path, SHORT, check=False)
    assert result.returncode == 2
    assert result.stderr.count("holds the outputs of another run") == 1
