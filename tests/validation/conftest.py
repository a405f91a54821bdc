"""Shared helpers for the validation tests: run the engine on a problem file
and read back what it wrote.

KILONOVA_ENGINE names another binary to run instead of build/bin/kilonova
(a second build directory, say)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from kilonova.comparison import compare_snapshot
from kilonova.snapshot import find_snapshot, read_snapshot

ROOT = Path(__file__).resolve().parents[2]
ENGINE = Path(os.environ.get("KILONOVA_ENGINE", ROOT / "build" / "bin" / "kilonova"))
PROBLEMS = ROOT / "problems"


def run_engine(arguments, check=True, timeout=900):
    """Runs the engine (build/bin/kilonova or KILONOVA_ENGINE) with the given arguments."""
    if not ENGINE.exists():
        pytest.fail(f"{ENGINE} is missing: run `make build` first")
    result = subprocess.run([str(ENGINE), *map(str, arguments)], capture_output=True, text=True,
                            timeout=timeout)
    if check and result.returncode != 0:
        pytest.fail(f"kilonova {' '.join(map(str, arguments))} exited {result.returncode}:\n"
                    f"{result.stdout[-2000:]}\n{result.stderr[-2000:]}")
    return result


def run_problem(problem, directory, *overrides, quiet=True):
    """Runs problems/<problem>.yaml with its output in `directory`."""
    arguments = ["run", PROBLEMS / f"{problem}.yaml", "-P", f"Output:directory={directory}"]
    for item in overrides:
        arguments += ["-P", item]
    if quiet:
        arguments.append("--quiet")
    return run_engine(arguments)


def final_l1(directory):
    """L1 errors of the last snapshot in `directory` against the exact solution."""
    return compare_snapshot(read_snapshot(find_snapshot(directory))).l1


@pytest.fixture(scope="session")
def sod_runs(tmp_path_factory):
    """Cached 1D Sod runs keyed by (resolution, kernel): several tests share them."""
    cache = {}

    def run(resolution=800, kernel="M4"):
        key = (resolution, kernel)
        if key not in cache:
            directory = tmp_path_factory.mktemp(f"sod_{resolution}_{kernel}")
            run_problem("sod", directory, f"Problem:resolution={resolution}",
                        f"SPH:kernel={kernel}", "SPH:eta=0" if kernel != "M4" else "SPH:eta=1.2")
            cache[key] = directory
        return cache[key]

    return run


@pytest.fixture(scope="session")
def full_box_32(tmp_path_factory):
    """The 3D Sedov blast at 32^3 with global time steps (shared by the
    Sedov and block-step tests)."""
    directory = tmp_path_factory.mktemp("sedov32")
    run_problem("sedov3d", directory, "Problem:particles_per_side=32")
    return directory
