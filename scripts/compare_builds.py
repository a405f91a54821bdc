#!/usr/bin/env python3
"""Bitwise comparison of two kilonova builds (issue 14): runs a fixed list of
short cases with each build and compares what they wrote, byte for byte.

    scripts/compare_builds.py record BINARY OUTDIR [--only NAME ...] [--jobs N] [--label TEXT]
    scripts/compare_builds.py compare DIR_A DIR_B
    scripts/compare_builds.py run BIN_A BIN_B OUTDIR [--only NAME ...] [--jobs N]
    scripts/compare_builds.py list

`record` runs every case (or the --only ones) with BINARY and keeps each
case's output folder as OUTDIR/<case>/ (snapshots, conserved.csv,
used_parameters.yaml), plus OUTDIR/record.json (binary, version, commands,
runtimes). `compare` exits 0
only if every case of DIR_A is in DIR_B with identical results, printing one
line per case; `run` records both builds into OUTDIR/a and OUTDIR/b and
compares them. docs/bitwise.md describes the rules. Needs numpy, h5py and
pyyaml: without them it runs itself again with the project's .venv.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

try:
    import h5py
    import numpy as np
    import yaml
except ImportError:  # run by a Python without them: use the project's .venv
    VENV = ROOT / ".venv"
    if (VENV / "bin" / "python").exists() and Path(sys.prefix).resolve() != VENV.resolve():
        os.execv(VENV / "bin" / "python", [str(VENV / "bin" / "python"), __file__, *sys.argv[1:]])
    raise

PROBLEMS = ROOT / "problems"

# --------------------------------------------------------------------------
# The cases, defined once. Every shipped problem: the small ones as they are,
# the large ones shortened (fewer particles or an earlier end time) to run in
# about a second on one core (sod3d: 3 s).


@dataclass(frozen=True)
class Case:
    name: str
    problem: str                       # file in problems/
    overrides: tuple[str, ...] = ()    # -P items
    ranks: int = 0                     # 0: no mpirun; K: mpirun -np K
    threads: int = 1                   # OMP_NUM_THREADS
    stop_after: int = 0                # >0: run stop_after steps, then --restart to the end
    restart_ranks: int = 0             # ranks of the restarted run (0: the same as `ranks`)


BLOCK = "TimeIntegration:time_steps=block"
SMALL = {  # name: (problem file, overrides)
    "sod1d": ("sod.yaml", ()),                                    # 444 particles, 1079 steps
    "sod2d": ("sod2d.yaml", ()),                                  # 2171 particles, 271 steps
    "sod3d": ("sod3d.yaml", ("TimeIntegration:end_time=0.05",     # 10290 particles, 39 steps
                             "Output:times=[0.025]")),
    "sedov2d": ("sedov2d.yaml", ("Problem:particles_per_side=48",  # 97 steps
                                 "TimeIntegration:end_time=0.05", "Output:times=[0.025]")),
    "sedov3d": ("sedov3d.yaml", ("Problem:particles_per_side=20",  # 26 steps
                                 "TimeIntegration:end_time=0.03", "Output:times=[0.015]")),
    "sedov_octant": ("sedov_octant.yaml", ("Problem:particles_per_side=14",  # 45 steps
                                           "TimeIntegration:end_time=0.03",
                                           "Output:times=[0.015]")),
    "srshock1d": ("srshock1d.yaml", ()),                          # 874 particles, 1341 steps
    "srshock2d": ("srshock2d.yaml", ("TimeIntegration:end_time=0.1",  # 4324 particles, 90 steps
                                     "Output:times=[0.05]")),
}
NEWTONIAN_BLOCK = ("sod1d", "sedov2d", "sedov3d", "sedov_octant")
MPI_BASES = ("sod1d", "sedov2d", "sedov3d", "sedov_octant")  # with global and block steps
MPI_SR = ("srshock1d", "srshock2d")                          # SR refuses block steps
RESTARTS = {  # case: steps before the stop (about 40% of the run)
    "sod1d": 400, "sod1d_block": 800, "sedov2d_block": 50, "sedov3d_block": 15,
    "sedov_octant_block": 25,
}


def build_cases() -> list[Case]:
    cases = []
    for name, (problem, overrides) in SMALL.items():
        cases.append(Case(name, problem, overrides))
    for name in NEWTONIAN_BLOCK:
        problem, overrides = SMALL[name]
        cases.append(Case(f"{name}_block", problem, (*overrides, BLOCK)))
    problem, overrides = SMALL["sedov2d"]
    cases.append(Case("sedov2d_2threads", problem, overrides, threads=2))
    by_name = {c.name: c for c in cases}
    for name, steps in RESTARTS.items():
        base = by_name[name]
        cases.append(Case(f"{name}_restart", base.problem, base.overrides, stop_after=steps))
    for ranks in (2, 3):
        for name in MPI_BASES:
            for suffix in ("", "_block"):
                base = by_name[name + suffix]
                cases.append(Case(f"mpi{ranks}_{base.name}", base.problem, base.overrides,
                                  ranks=ranks))
        for name in MPI_SR:
            base = by_name[name]
            cases.append(Case(f"mpi{ranks}_{name}", base.problem, base.overrides, ranks=ranks))
    base = by_name["sedov2d_block"]
    cases.append(Case("mpi2_2threads_sedov2d_block", base.problem, base.overrides, ranks=2,
                      threads=2))
    cases.append(Case("mpi2to3_sedov2d_block_restart", base.problem, base.overrides, ranks=2,
                      stop_after=RESTARTS["sedov2d_block"], restart_ranks=3))
    names = [c.name for c in cases]
    assert len(names) == len(set(names)), "case names must be unique"
    return cases


CASES = build_cases()

# --------------------------------------------------------------------------
# record


class CaseFailed(Exception):
    pass


def engine_command(binary: str, case: Case, directory: Path, ranks: int,
                   extra: list[str]) -> list[str]:
    command = []
    if ranks:
        command = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np", str(ranks)]
    command += [binary, "run", str(PROBLEMS / case.problem), "-P",
                f"Output:directory={directory}"]
    for item in case.overrides:
        command += ["-P", item]
    return [*command, "--quiet", *extra]


def environment(case: Case) -> dict[str, str]:
    return {**os.environ, "OMP_NUM_THREADS": str(case.threads), "OMP_WAIT_POLICY": "passive",
            "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def run_case(binary: str, case: Case, outdir: Path) -> dict:
    directory = (outdir / case.name).resolve()
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)
    if case.stop_after:
        stop = f"TimeIntegration:stop_after_steps={case.stop_after}"
        phases = [
            engine_command(binary, case, directory, case.ranks, ["-P", stop]),
            engine_command(binary, case, directory, case.restart_ranks or case.ranks,
                           ["--restart", str(directory / "checkpoint.hdf5")]),
        ]
    else:
        phases = [engine_command(binary, case, directory, case.ranks, [])]
    start = time.perf_counter()
    for command in phases:
        result = subprocess.run(command, check=False, capture_output=True, text=True,
                                env=environment(case), timeout=900)
        (directory / "stderr.txt").write_text(result.stderr)
        if result.returncode != 0:
            raise CaseFailed(f"compare_builds: case {case.name} failed (exit {result.returncode}, "
                             f"stderr in {directory / 'stderr.txt'}): {' '.join(command)}")
        if case.stop_after and command is phases[0] \
                and not (directory / "checkpoint.hdf5").exists():
            raise CaseFailed(f"compare_builds: case {case.name} wrote no checkpoint: "
                             f"{' '.join(command)}")
    seconds = time.perf_counter() - start
    # Keep the results only: snapshots, conserved.csv, used_parameters.yaml.
    # Not timings.json, stderr.txt, nor the checkpoint of a restart case (its
    # RunState holds ConservedLogBytes, which a new conserved.csv column
    # changes; the restarted run's outputs test what it held).
    for path in directory.iterdir():
        keep = (path.name.startswith("snapshot_") and path.suffix == ".hdf5") \
            or path.name in ("conserved.csv", "used_parameters.yaml")
        if not keep:
            path.unlink()
    if not list(directory.glob("snapshot_*.hdf5")):
        raise CaseFailed(f"compare_builds: case {case.name} wrote no snapshot: "
                         f"{' '.join(phases[-1])}")
    return {"seconds": round(seconds, 3), "commands": [" ".join(c) for c in phases]}


def select(names: list[str] | None) -> list[Case]:
    if not names:
        return CASES
    by_name = {c.name: c for c in CASES}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        sys.exit(f"compare_builds: unknown case(s) {', '.join(unknown)}; see "
                 f"`compare_builds.py list`")
    return [by_name[n] for n in names]


def record(binary: str, outdir: Path, names: list[str] | None, jobs: int,
           label: str = "") -> int:
    binary = str(Path(binary).resolve())
    if not os.access(binary, os.X_OK):
        sys.exit(f"compare_builds: {binary} is not an executable")
    cases = select(names)
    if any(c.ranks for c in cases) and shutil.which("mpirun") is None:
        sys.exit("compare_builds: mpirun not found (needed by the mpi* cases; use --only)")
    version = subprocess.run([binary, "--version"], check=False, capture_output=True,
                             text=True).stdout.strip()
    outdir.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict] = {}
    start = time.perf_counter()

    def one(case: Case) -> None:
        results[case.name] = run_case(binary, case, outdir)
        print(f"{case.name:36s} {results[case.name]['seconds']:7.2f} s", flush=True)

    try:
        pool = ThreadPoolExecutor(max_workers=max(1, jobs))
        try:
            for future in [pool.submit(one, c) for c in cases if not c.ranks]:
                future.result()
        finally:  # after a failure, start no further case
            pool.shutdown(wait=True, cancel_futures=True)
        for case in cases:  # MPI cases one at a time
            if case.ranks:
                one(case)
    except CaseFailed as e:
        print(e, file=sys.stderr)
        return 1
    except subprocess.TimeoutExpired as e:
        print(f"compare_builds: timed out after {e.timeout} s: {' '.join(e.cmd)}",
              file=sys.stderr)
        return 1
    total = time.perf_counter() - start
    problems = {c.problem: hashlib.sha256((PROBLEMS / c.problem).read_bytes()).hexdigest()
                for c in cases}
    manifest_path = outdir / "record.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    manifest.update({"binary": binary, "version": version, "jobs": jobs})
    if label:
        manifest["label"] = label
    manifest.setdefault("cases", {}).update({c.name: results[c.name] for c in cases})
    manifest.setdefault("problems_sha256", {}).update(problems)
    manifest["last_record_seconds"] = round(total, 2)
    manifest_path.write_text(json.dumps(manifest, indent=1) + "\n")
    print(f"recorded {len(cases)} cases with {binary} ({version}) in {outdir} in {total:.1f} s")
    return 0


# --------------------------------------------------------------------------
# compare

# /Header attributes that legitimately differ between two builds (or, for
# RunIdentifier, between any two runs).
BUILD_ATTRIBUTES = {"Code", "RunIdentifier", "CodeVersion", "CodeCommit", "Version", "GitCommit",
                    "Commit", "CompileFlags", "Compiler", "BuildType"}
# Parameters that name where the run wrote, not what it computed.
PLACE_PARAMETERS = {"Output:directory"}


def is_build_attribute(name: str) -> bool:
    lowered = name.lower()
    return name in BUILD_ATTRIBUTES or "version" in lowered or "commit" in lowered


@dataclass
class Findings:
    failures: list[str] = field(default_factory=list)
    added: list[str] = field(default_factory=list)


def show(value) -> str:
    """A value with every digit (repr of floats is exact: shortest round trip)."""
    if isinstance(value, np.ndarray):
        return "[" + ", ".join(show(v) for v in value.ravel().tolist()) + "]"
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bytes):
        value = value.decode(errors="backslashreplace")
    return repr(value)


def raw(value):
    """An attribute value as comparable bytes: type and content. A single
    value compares equal to a one-element array of it (SWIFT writes unit
    exponents as arrays of one)."""
    if isinstance(value, (np.ndarray, np.generic)):
        a = np.asarray(value)
        shape = () if a.size == 1 else a.shape
        if a.dtype.kind == "O":
            return ("O", shape, tuple(a.ravel().tolist()))
        return (a.dtype.str, shape, a.tobytes())
    return (type(value).__name__, value)


def compare_attributes(where: str, attrs_a, attrs_b, findings: Findings, skip=lambda n: False):
    for name in attrs_a:
        if skip(name):
            continue
        if name not in attrs_b:
            findings.failures.append(f"{where} attribute {name} missing")
        elif raw(attrs_a[name]) != raw(attrs_b[name]):
            findings.failures.append(f"{where} attribute {name}: {show(attrs_a[name])} vs "
                                     f"{show(attrs_b[name])}")
    for name in attrs_b:
        if name not in attrs_a and not skip(name):
            findings.added.append(f"{where} attribute {name}")


def compare_dataset(where: str, a: h5py.Dataset, b: h5py.Dataset, findings: Findings):
    if a.dtype != b.dtype or a.shape != b.shape:
        findings.failures.append(f"{where}: dtype/shape {a.dtype.str}{a.shape} vs "
                                 f"{b.dtype.str}{b.shape}")
        return
    compare_attributes(where, a.attrs, b.attrs, findings)
    va, vb = a[()], b[()]
    rows = a.shape[0] if a.shape else 1
    if a.dtype.kind == "O":  # variable-length strings: compare the values
        flat_a = np.asarray(va, dtype=object).reshape(rows, -1)
        flat_b = np.asarray(vb, dtype=object).reshape(rows, -1)
        per_row = np.array([[x != y for x, y in zip(ra, rb, strict=True)]
                            for ra, rb in zip(flat_a, flat_b, strict=True)],
                           dtype=bool).reshape(rows, -1)
    else:  # raw bytes: NaN-safe, and -0.0 differs from 0.0
        bytes_a = np.frombuffer(np.ascontiguousarray(va).tobytes(), dtype=np.uint8)
        bytes_b = np.frombuffer(np.ascontiguousarray(vb).tobytes(), dtype=np.uint8)
        if np.array_equal(bytes_a, bytes_b):
            return
        per_row = bytes_a.reshape(rows, -1) != bytes_b.reshape(rows, -1)
    bad = np.flatnonzero(per_row.any(axis=1))
    if not len(bad):
        return
    first = int(bad[0])
    row_a = va[first] if a.shape else va
    row_b = vb[first] if a.shape else vb
    findings.failures.append(f"{where}: {len(bad)} of {rows} rows differ, first row {first}: "
                             f"{show(row_a)} vs {show(row_b)}")


def compare_group(where: str, ga: h5py.Group, gb: h5py.Group, findings: Findings):
    skip_attrs = is_build_attribute if where.endswith("/Header") else (
        (lambda n: n in PLACE_PARAMETERS) if where.endswith("/Parameters") else (lambda n: False))
    compare_attributes(where, ga.attrs, gb.attrs, findings, skip_attrs)
    for name, item in ga.items():
        path = f"{where}/{name}"
        if name not in gb:
            findings.failures.append(f"{path} missing")
        elif isinstance(item, h5py.Group) != isinstance(gb[name], h5py.Group):
            findings.failures.append(f"{path}: a group in one file, a dataset in the other")
        elif isinstance(item, h5py.Group):
            compare_group(path, item, gb[name], findings)
        else:
            compare_dataset(path, item, gb[name], findings)
    for name in gb:
        if name not in ga:
            findings.added.append(f"{where}/{name}")


def compare_hdf5(name: str, a: Path, b: Path, findings: Findings):
    """Every group, dataset and attribute of A is in B, equal byte for byte
    (the build attributes of /Header excepted); what only B holds is 'added'."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        compare_group(name, fa["/"], fb["/"], findings)


def read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def compare_conserved(a: Path, b: Path, findings: Findings):
    header_a, rows_a = read_csv(a)
    header_b, rows_b = read_csv(b)
    if len(rows_a) != len(rows_b):
        findings.failures.append(f"conserved.csv: {len(rows_a)} vs {len(rows_b)} rows")
    index_b = {name: i for i, name in enumerate(header_b)}
    for i, column in enumerate(header_a):
        if column not in index_b:
            findings.failures.append(f"conserved.csv column {column} missing")
            continue
        j = index_b[column]
        texts_a = [row[i] if i < len(row) else None for row in rows_a]
        texts_b = [row[j] if j < len(row) else None for row in rows_b]
        bad = [k for k, (x, y) in enumerate(zip(texts_a, texts_b, strict=False)) if x != y]
        if bad:
            findings.failures.append(f"conserved.csv column {column}: {len(bad)} of "
                                     f"{len(rows_a)} rows differ, first row {bad[0]} (line "
                                     f"{bad[0] + 2}): "
                                     f"{texts_a[bad[0]]} vs {texts_b[bad[0]]}")
    for column in header_b:
        if column not in header_a:
            findings.added.append(f"conserved.csv column {column}")


def flatten(tree, prefix="") -> dict:
    if not isinstance(tree, dict):
        return {prefix: tree}
    items = {}
    for key, value in tree.items():
        items.update(flatten(value, f"{prefix}:{key}" if prefix else str(key)))
    return items


def compare_parameters(a: Path, b: Path, findings: Findings):
    pa = flatten(yaml.safe_load(a.read_text()) or {})
    pb = flatten(yaml.safe_load(b.read_text()) or {})
    for key, value in pa.items():
        if key in PLACE_PARAMETERS:
            continue
        if key not in pb:
            findings.failures.append(f"used_parameters.yaml {key} missing")
        elif pb[key] != value or type(pb[key]) is not type(value):
            findings.failures.append(f"used_parameters.yaml {key}: {value!r} vs {pb[key]!r}")
    for key in pb:
        if key not in pa:
            findings.added.append(f"used_parameters.yaml {key}")


def compare_case(a: Path, b: Path) -> Findings:
    findings = Findings()
    hdf5_a = sorted(p.name for p in a.glob("*.hdf5"))
    hdf5_b = sorted(p.name for p in b.glob("*.hdf5"))
    for name in sorted(set(hdf5_a) ^ set(hdf5_b)):
        findings.failures.append(f"{name} only in {'A' if name in hdf5_a else 'B'}")
    for name in hdf5_a:
        if name in hdf5_b:
            compare_hdf5(name, a / name, b / name, findings)
    for name, compare in (("conserved.csv", compare_conserved),
                          ("used_parameters.yaml", compare_parameters)):
        if not (a / name).exists():
            findings.failures.append(f"{name} missing in A")
        elif not (b / name).exists():
            findings.failures.append(f"{name} missing in B")
        else:
            compare(a / name, b / name, findings)
    return findings


def recorded_cases(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir()
                  if p.is_dir() and (p / "used_parameters.yaml").exists())



def summarise_added(added):
    """The items only B holds, once each: the same attribute of every snapshot
    is named once, with the number of files it was added to."""
    counts = {}
    for item in added:
        key = re.sub(r"^snapshot_\d+\.hdf5", "snapshot_*.hdf5", item)
        counts[key] = counts.get(key, 0) + 1
    return ", ".join(key if n == 1 else f"{key} ({n} files)" for key, n in counts.items())

def compare(dir_a: Path, dir_b: Path) -> int:
    for d in (dir_a, dir_b):
        if not d.is_dir():
            sys.exit(f"compare_builds: {d} is not a directory")
    cases_a, cases_b = recorded_cases(dir_a), recorded_cases(dir_b)
    if not cases_a:
        sys.exit(f"compare_builds: no recorded case in {dir_a}")
    order = [c.name for c in CASES]
    cases_a.sort(key=lambda n: (order.index(n) if n in order else len(order), n))
    failed = 0
    width = max(map(len, cases_a + cases_b))
    for name in cases_a:
        if name not in cases_b:
            print(f"{name:{width}s}  DIFFERENT: not recorded in B")
            failed += 1
            continue
        findings = compare_case(dir_a / name, dir_b / name)
        added = f" (added: {summarise_added(findings.added)})" if findings.added else ""
        if findings.failures:
            failed += 1
            # Particle data first, then the conserved log, then the rest.
            findings.failures.sort(key=lambda f: 0 if "/PartType0/" in f else
                                   1 if f.startswith("conserved.csv") else 2)
            shown = findings.failures[:6]
            more = len(findings.failures) - len(shown)
            print(f"{name:{width}s}  DIFFERENT: {'; '.join(shown)}"
                  f"{f'; and {more} more' if more else ''}{added}")
        else:
            print(f"{name:{width}s}  identical{added}")
    for name in cases_b:
        if name not in cases_a:
            print(f"{name:{width}s}  only in B (not compared)")
    versions = []
    for d in (dir_a, dir_b):
        manifest = d / "record.json"
        versions.append(json.loads(manifest.read_text()) if manifest.exists() else {})
    hashes = [v.get("problems_sha256", {}) for v in versions]
    changed = [p for p in hashes[0] if p in hashes[1] and hashes[0][p] != hashes[1][p]]
    if changed:
        print(f"note: problem files changed between the records: {', '.join(changed)}")
    a_version, b_version = (" ".join(filter(None, (v.get("version", "?"), v.get("label"))))
                            for v in versions)
    verdict = "identical" if not failed else f"{failed} of {len(cases_a)} cases differ"
    print(f"{verdict}: A = {dir_a} ({a_version}), B = {dir_b} ({b_version})")
    return 1 if failed else 0


# --------------------------------------------------------------------------


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("record", help="run the cases with BINARY into OUTDIR/<case>/")
    p.add_argument("binary")
    p.add_argument("outdir", type=Path)
    p.add_argument("--only", nargs="+", metavar="NAME")
    p.add_argument("--jobs", type=int, default=1, help="serial cases run at once (MPI: one)")
    p.add_argument("--label", default="", help="stored in record.json, e.g. the commit built")
    p = sub.add_parser("compare", help="compare two recorded trees; exit 0 if identical")
    p.add_argument("dir_a", type=Path)
    p.add_argument("dir_b", type=Path)
    p = sub.add_parser("run", help="record BIN_A and BIN_B into OUTDIR/a, OUTDIR/b and compare")
    p.add_argument("bin_a")
    p.add_argument("bin_b")
    p.add_argument("outdir", type=Path)
    p.add_argument("--only", nargs="+", metavar="NAME")
    p.add_argument("--jobs", type=int, default=1)
    sub.add_parser("list", help="print the cases and their commands")
    args = parser.parse_args(argv)
    if args.command == "record":
        return record(args.binary, args.outdir, args.only, args.jobs, args.label)
    if args.command == "compare":
        return compare(args.dir_a, args.dir_b)
    if args.command == "run":
        for binary, sub_dir in ((args.bin_a, "a"), (args.bin_b, "b")):
            if record(binary, args.outdir / sub_dir, args.only, args.jobs):
                return 1
        return compare(args.outdir / "a", args.outdir / "b")
    for case in CASES:
        launch = f"mpirun -np {case.ranks} " if case.ranks else ""
        extra = f"  OMP_NUM_THREADS={case.threads}" if case.threads != 1 else ""
        restart = (f"  stop after {case.stop_after} steps, --restart"
                   f"{f' on {case.restart_ranks} ranks' if case.restart_ranks else ''}"
                   if case.stop_after else "")
        print(f"{case.name:32s} {launch}{case.problem} {' '.join(case.overrides)}{extra}{restart}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
