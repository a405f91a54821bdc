"""Runs are not distributed yet: started by mpirun on several ranks, `kilonova
run` must refuse with one line (exit 2) and write nothing, rather than run the
whole problem once per rank into the same files."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

from conftest import ENGINE, PROBLEMS

MPIRUN = shutil.which("mpirun")


@pytest.mark.skipif(MPIRUN is None, reason="no mpirun (MPI not installed)")
def test_several_ranks_are_refused_with_one_line(tmp_path):
    environment = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                       OMP_NUM_THREADS="1")
    out = tmp_path / "out"
    result = subprocess.run(
        [MPIRUN, "--oversubscribe", "-np", "2", str(ENGINE), "run", str(PROBLEMS / "sod.yaml"),
         "-P", f"Output:directory={out}", "--quiet"],
        capture_output=True, text=True, timeout=120, env=environment)
    assert result.returncode != 0
    errors = [line for line in result.stderr.splitlines() if line.startswith("kilonova: error:")]
    assert len(errors) == 1, result.stderr  # rank 0 only
    assert "2 MPI ranks" in errors[0] and "docs/parallel.md" in errors[0]
    assert not out.exists(), "nothing may be written"

