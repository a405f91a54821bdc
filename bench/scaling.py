#!/usr/bin/env python3
"""kilonova MPI scaling: strong scaling of the 3D Sedov blast at 64^3 from 1 to
2 ranks, weak scaling at 32^3 particles per rank on 1, 2 and 4 ranks (more
ranks than cores is labelled oversubscribed), with the engine's breakdown
(slowest rank per phase), the time inside MPI calls (waiting included) and the
bytes sent per step; writes bench/results/scaling_<date>_<commit>.json.

    .venv/bin/python bench/scaling.py [--steps 10] [--strong-size 64] [--weak-size 32]
                                      [--figure docs/figures/scaling.png]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_bench import ENGINE, ROOT, commit, machine  # noqa: E402

MPIRUN = shutil.which("mpirun")


def run_mpi(ranks, threads, side, steps, directory) -> dict:
    """One run of problems/sedov3d.yaml with side^3 particles; its timings.json."""
    environment = dict(os.environ, OMP_NUM_THREADS=str(threads),
                       OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    # One rank: its threads pinned as bench/run_bench.py pins them. Several:
    # mpirun pins each rank to a core (none when oversubscribed); pinning the
    # threads too would put every rank's first thread on the same core.
    binding = ["--bind-to", "none"] if ranks == 1 else []
    if ranks == 1:
        environment["OMP_PROC_BIND"] = "close"
    else:
        environment.pop("OMP_PROC_BIND", None)
    command = [MPIRUN, "--oversubscribe", *binding, "-np", str(ranks), str(ENGINE),
               "run", str(ROOT / "problems" / "sedov3d.yaml"), "--quiet",
               "-P", f"Output:directory={directory}", "-P", "Output:write_initial=false",
               "-P", "Output:times=[]", "-P", f"Problem:particles_per_side={side}",
               "-P", f"TimeIntegration:stop_after_steps={steps}"]
    subprocess.run(command, check=True, env=environment)
    return json.loads((Path(directory) / "timings.json").read_text())


def record(label, ranks, threads, side, t) -> dict:
    cores = os.cpu_count() or 1
    communication = t["communication"]
    out = {"case": label, "ranks": ranks, "threads": threads, "particles": t["particles"],
           "oversubscribed": ranks * threads > cores, "steps": t["steps"],
           "loop_seconds": t["loop_seconds"],
           "updates_per_second": t["particle_updates_per_second"],
           "breakdown_seconds": t["breakdown_seconds"],
           "communication_seconds": communication["seconds"],
           "bytes_per_step": communication["bytes_per_step"],
           "collectives_per_step": communication["collectives_per_step"],
           "halo_copies": communication["halo_copies"], "timings": t}
    b = t["breakdown_seconds"]
    print(f"{label:<28} {ranks} rank(s) x {threads} thread(s){' (oversubscribed)' if out['oversubscribed'] else '':<17}"
          f" {t['particles']:>8} particles: {out['updates_per_second']:10.4g} updates/s; "
          f"tree+decomposition {b['tree']:.2f} s, density {b['density']:.2f} s, forces "
          f"{b['forces']:.2f} s; in MPI {communication['seconds']:.2f} s, "
          f"{communication['bytes_per_step'] / 1e6:.2f} MB/step, "
          f"{communication['collectives_per_step']:.0f} collectives/step, "
          f"{communication['halo_copies']} halo copies", flush=True)
    return out


def plot(results, path: Path) -> None:
    """Updates per second (strong) and efficiency (weak) against ranks."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6))
    ranks_only = [r for r in results["strong"] if r["threads"] == 1]
    left.plot([r["ranks"] for r in ranks_only], [r["updates_per_second"] / 1e3 for r in ranks_only],
              "o-", label="ranks x 1 thread")
    base = ranks_only[0]["updates_per_second"] / 1e3
    left.plot([1, 2], [base, 2 * base], "k:", label="ideal")
    for r in results["strong"]:
        if r["threads"] > 1:
            left.plot([r["threads"]], [r["updates_per_second"] / 1e3], "s", label="1 rank x 2 threads")
    left.set(xlabel="cores", ylabel="particle updates / s (thousands)",
             title=f"strong: {results['strong'][0]['case'].split()[-1]} Sedov", xticks=[1, 2])
    left.legend(fontsize=8)
    weak = results["weak"]
    right.plot([r["ranks"] for r in weak], [r.get("efficiency", 1.0) for r in weak], "o-",
               label="measured")
    cores = os.cpu_count() or 1
    right.plot([r["ranks"] for r in weak], [min(r["ranks"], cores) / r["ranks"] for r in weak],
               "k:", label=f"ideal on {cores} cores")
    right.legend(fontsize=8, loc="lower left")
    for r in weak:
        if r["oversubscribed"]:
            right.annotate(f"oversubscribed\n({r['ranks']} ranks, {cores} cores)",
                           (r["ranks"], r["efficiency"]), textcoords="offset points",
                           xytext=(-60, 10), fontsize=8)
    right.set(xlabel="ranks", ylabel="weak-scaling efficiency", ylim=(0, 1.1),
              title=f"weak: {weak[0]['particles']} particles per rank", xticks=[1, 2, 4])
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--strong-size", type=int, default=64)
    parser.add_argument("--weak-size", type=int, default=32)
    parser.add_argument("--figure", type=Path, default=None)
    args = parser.parse_args()
    if MPIRUN is None:
        print("bench/scaling.py: no mpirun (scripts/setup.sh installs openmpi-bin)", file=sys.stderr)
        return 2
    results = {"machine": machine(), "commit": commit(), "steps": args.steps,
               "date": datetime.datetime.now(datetime.timezone.utc).isoformat(),
               "strong": [], "weak": []}
    with tempfile.TemporaryDirectory() as scratch:
        n = args.strong_size
        for ranks, threads in ((1, 1), (2, 1), (1, 2)):
            t = run_mpi(ranks, threads, n, args.steps, Path(scratch) / f"strong_{ranks}x{threads}")
            results["strong"].append(record(f"strong sedov3d {n}^3", ranks, threads, n, t))
        base = results["strong"][0]["updates_per_second"]
        for r in results["strong"][1:]:
            r["speedup"] = r["updates_per_second"] / base
            r["efficiency"] = r["speedup"] / (r["ranks"] * r["threads"])
            print(f"strong {r['ranks']}x{r['threads']}: speed-up {r['speedup']:.3f}, "
                  f"efficiency {r['efficiency']:.3f}")
        # Weak: the same particles per rank (cube sides rounded: 32^3, 40^3, 51^3).
        for ranks in (1, 2, 4):
            side = round(args.weak_size * ranks ** (1.0 / 3.0))
            t = run_mpi(ranks, 1, side, args.steps, Path(scratch) / f"weak_{ranks}")
            results["weak"].append(record(f"weak sedov3d {side}^3", ranks, 1, side, t))
        base = results["weak"][0]
        per_rank = base["updates_per_second"] / base["particles"]
        for r in results["weak"][1:]:
            # Time per step per particle-per-rank, against one rank's.
            r["efficiency"] = (r["updates_per_second"] / r["particles"]) / per_rank
            print(f"weak {r['ranks']} ranks: efficiency {r['efficiency']:.3f} "
                  f"({r['particles'] / r['ranks']:.0f} particles per rank)")
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    out = ROOT / "bench" / "results" / f"scaling_{stamp}_{results['commit']}.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out.relative_to(ROOT)}")
    if args.figure:
        plot(results, args.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
