#!/usr/bin/env python3
"""kilonova benchmark harness: runs fixed numbers of steps of the 3D Sedov
blast (M4 with eta = 1.2, and Wendland C4) and the 1D Sod tube on 1 and 2
OpenMP threads, prints particle-updates per second with the time breakdown
the engine records (timings.json), and writes bench/results/<date>_<commit>.json.

    .venv/bin/python bench/run_bench.py [--sizes 32 64 128] [--steps 20]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENGINE = ROOT / "build" / "bin" / "kilonova"
ROOFLINE = ROOT / "build" / "bin" / "kilonova_roofline"


def ceilings(threads) -> dict:
    """FMA peak (GFLOP/s) and STREAM-triad bandwidth (GB/s) per thread count."""
    out = {}
    for n in threads:
        result = subprocess.run([str(ROOFLINE)], check=True, capture_output=True, text=True,
                                env=dict(os.environ, OMP_NUM_THREADS=str(n), OMP_PROC_BIND="close"))
        out[n] = json.loads(result.stdout)
        print(f"machine, {n} thread(s): FMA peak {out[n]['fma_gflops']:.1f} GFLOP/s, "
              f"triad {out[n]['triad_gbytes_per_second']:.1f} GB/s", flush=True)
    return out


def machine() -> dict:
    info = {"machine": platform.machine(), "cores": os.cpu_count()}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    cache = ROOT / "build" / "CMakeCache.txt"
    if cache.exists():
        for line in cache.read_text().splitlines():
            if line.startswith("CMAKE_CXX_COMPILER:"):
                compiler = line.split("=", 1)[1]
                version = subprocess.run([compiler, "--version"], capture_output=True, text=True)
                info["compiler"] = version.stdout.splitlines()[0] if version.stdout else compiler
            if line.startswith("CMAKE_BUILD_TYPE:"):
                info["build_type"] = line.split("=", 1)[1]
    return info


def commit() -> str:
    result = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    return result.stdout.strip() + ("-dirty" if dirty else "")


def cases(sizes, steps):
    for n in sizes:
        for kernel, eta in (("M4", "1.2"), ("WendlandC4", "0")):
            yield (f"sedov3d {n}^3 {kernel}", "sedov3d",
                   [f"Problem:particles_per_side={n}", f"SPH:kernel={kernel}", f"SPH:eta={eta}",
                    f"TimeIntegration:stop_after_steps={steps}"])
    yield ("sod1d 100000/unit M4", "sod",
           ["Problem:resolution=100000", "Output:times=[]", f"TimeIntegration:stop_after_steps={10 * steps}"])


def run_case(problem, overrides, threads, directory) -> dict:
    arguments = [str(ENGINE), "run", str(ROOT / "problems" / f"{problem}.yaml"), "--quiet",
                 "-P", f"Output:directory={directory}", "-P", "Output:write_initial=false"]
    for item in overrides:
        arguments += ["-P", item]
    environment = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="close")
    subprocess.run(arguments, check=True, env=environment)
    return json.loads((Path(directory) / "timings.json").read_text())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[32, 64])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    if not ENGINE.exists():
        sys.exit(f"{ENGINE} is missing: run `make build` first")

    machine_ceilings = ceilings(args.threads)
    results = []
    header = (f"{'case':<26} {'thr':>3} {'N':>9} {'steps':>5} {'updates/s':>11} {'tree':>6} "
              f"{'dens':>6} {'force':>6} {'integ':>6} {'io':>5} {'h it':>5} {'ngb':>6} "
              f"{'B/part':>7} {'start':>6}")
    print(header)
    with tempfile.TemporaryDirectory() as scratch:
        for index, (label, problem, overrides) in enumerate(cases(args.sizes, args.steps)):
            by_threads = {}
            for threads in args.threads:
                t = run_case(problem, overrides, threads, Path(scratch) / f"{index}_{threads}")
                by_threads[threads] = t
                b = t["breakdown_seconds"]
                total = t["loop_seconds"]
                share = {k: 100.0 * v / total for k, v in b.items()}
                print(f"{label:<26} {threads:>3} {t['particles']:>9} {t['steps']:>5} "
                      f"{t['particle_updates_per_second']:>11.4g} {share['tree']:>5.1f}% "
                      f"{share['density']:>5.1f}% {share['forces']:>5.1f}% "
                      f"{share['integration']:>5.1f}% {share['io']:>4.1f}% "
                      f"{t['h_iterations_per_particle_step']:>5.2f} "
                      f"{t['neighbours']['mean']:>6.1f} "
                      f"{t['peak_rss_bytes'] / t['particles']:>7.0f} "
                      f"{t['startup_seconds']:>5.2f}s", flush=True)
            record = {"case": label, "runs": by_threads}
            if 1 in by_threads and 2 in by_threads:
                record["efficiency_1_to_2_threads"] = (
                    by_threads[2]["particle_updates_per_second"]
                    / (2.0 * by_threads[1]["particle_updates_per_second"]))
                print(f"{'':<26} 1->2 thread efficiency {record['efficiency_1_to_2_threads']:.2f}")
            results.append(record)

    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    output = ROOT / "bench" / "results" / f"{stamp}_{commit()}.json"
    output.write_text(json.dumps({"commit": commit(), "date": stamp, "machine": machine(),
                                  "ceilings": machine_ceilings, "steps": args.steps,
                                  "results": results}, indent=2) + "\n")
    print(f"wrote {output.relative_to(ROOT)}")
    print("Percentages are of the step loop's wall time; B/part is peak resident memory per "
          "particle (the whole process).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
