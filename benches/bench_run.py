#!/usr/bin/env python
"""Benchmark: `graspy bench` over every shipped object (objects/*.obj) and, when present,
../shared/objects-real/: objects per second and scaling efficiency on the local thread pool at 1
and 2 workers and on a local Dask cluster, in the same run.

Run: python benches/bench_run.py [--samples 2000] [--top 20] [--repeats 3] [--no-dask] [--json FILE]

What it does:

1. Lists the set with `graspy.benchrun.discover` (the shipped objects, plus the real scanned meshes
   of ../shared/objects-real/ when that folder exists; it is skipped, and said so, when it does
   not).
2. Runs `graspy.benchrun.run_bench` over the whole set, each configuration in a fresh child
   interpreter (cold, the same for all) with a fresh run directory, --repeats times, in turn:
   - `serial`: the local executor, 1 worker, with the core on one thread (RAYON_NUM_THREADS=1):
     one core, the baseline of the scaling efficiency;
   - `local x1`: 1 worker, the core's thread pool on every core (what --workers 1 gives);
   - `local x2`: 2 workers (threads; the Rust calls release the GIL and share the core's pool);
   - `dask x1`, `dask x2` (if dask.distributed is importable, unless --no-dask): a LocalCluster
     of 1 or 2 worker processes, one thread each, the core on one thread per worker.
   The figure is the median over repeats of the objects per second from the first object
   submitted to the last record written (`run_bench`'s wall time less the executor's start-up,
   which for Dask is the cluster's start and is reported apart).
3. Scaling efficiency = objects/s / (workers x serial objects/s): 1.0 is perfect use of the
   workers' cores. On a 2-CPU machine 2 workers are the most that can scale.
4. Checks that every configuration gave the same records (timings aside): the parallel runs are
   the serial one, record for record.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
REAL = REPO.parent / "shared" / "objects-real"

CONFIGS = {
    "serial": {"executor": "local", "workers": 1, "rayon": "1"},
    "local x1": {"executor": "local", "workers": 1, "rayon": None},
    "local x2": {"executor": "local", "workers": 2, "rayon": None},
    "dask x1": {"executor": "dask", "workers": 1, "rayon": None},
    "dask x2": {"executor": "dask", "workers": 2, "rayon": None},
}


def sources() -> list[str]:
    out = [str(REPO / "objects")]
    if REAL.is_dir():
        out.append(str(REAL))
    return out


def child(config: dict[str, Any], run_dir: str, samples: int, top: int) -> None:
    """One run in this (fresh) interpreter; prints its figures as JSON."""
    from graspy import benchrun

    settings = benchrun.BenchSettings()
    settings.plan.samples = samples
    settings.plan.top = top
    objects = benchrun.discover(sources())
    result = benchrun.run_bench(objects, run_dir, settings, workers=config["workers"], executor=config["executor"])
    busy = result.wall_time - result.startup_time
    print(
        json.dumps(
            {
                "objects": len(objects),
                "ran": len(result.ran),
                "failed": len(result.failed),
                "wall": result.wall_time,
                "startup": result.startup_time,
                "busy": busy,
                "objects_per_second": len(result.ran) / busy,
                "cpu_seconds_per_object": sum(r["timings"]["total"] for r in result.records) / len(result.records),
                "records": [benchrun.comparable(r) for r in result.records],
            }
        )
    )


def run_config(name: str, samples: int, top: int, work: Path, repeat: int) -> dict[str, Any]:
    config = CONFIGS[name]
    env = dict(os.environ)
    env.pop("RAYON_NUM_THREADS", None)
    if config["rayon"]:
        env["RAYON_NUM_THREADS"] = config["rayon"]
    run_dir = work / f"{name.replace(' ', '_')}-{repeat}"
    proc = subprocess.run(
        [sys.executable, __file__, "--child", json.dumps(config), str(run_dir), str(samples), str(top)],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        timeout=1800,
    )
    if proc.returncode != 0:
        raise SystemExit(f"{name}: the child failed:\n{proc.stderr}")
    result: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=2000, help="plan samples per object (graspy's default)")
    ap.add_argument("--top", type=int, default=20, help="grasps kept per object (graspy's default)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask configurations")
    ap.add_argument("--json", type=Path, default=None, help="also write every raw figure here")
    ap.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        config, run_dir, samples, top = args.child
        child(json.loads(config), run_dir, int(samples), int(top))
        return

    import graspy

    names = ["serial", "local x1", "local x2"]
    try:
        import dask.distributed  # noqa: F401

        has_dask = True
    except ImportError:
        has_dask = False
    if has_dask and not args.no_dask:
        names += ["dask x1", "dask x2"]
    elif not has_dask:
        print("dask.distributed is not installed: the Dask configurations are skipped (pip install 'dask[distributed]')")
    if not REAL.is_dir():
        print(f"{REAL} is not present: only the shipped objects are run")
    print(
        f"graspy {graspy.__version__}, Python {platform.python_version()}, {os.cpu_count()} CPUs, "
        f"{platform.processor() or platform.machine()}; sets: {', '.join(sources())}; "
        f"-n {args.samples} --top {args.top}, {args.repeats} repeats"
    )

    raw: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory(prefix="graspy-bench-run-") as tmp:
        for repeat in range(args.repeats):
            for name in names:  # interleaved, so drifting machine load hits every configuration alike
                raw[name].append(run_config(name, args.samples, args.top, Path(tmp), repeat))

    reference = raw["serial"][0]["records"]
    same = {n: all(r["records"] == reference for r in runs) for n, runs in raw.items()}
    base = statistics.median(r["objects_per_second"] for r in raw["serial"])
    print()
    print("| configuration | objects | objects/s (median) | range | start-up s | efficiency vs serial | records = serial |")
    print("|---|---:|---:|---|---:|---:|---|")
    summary = {}
    for name in names:
        runs = raw[name]
        rates = [r["objects_per_second"] for r in runs]
        rate = statistics.median(rates)
        workers = CONFIGS[name]["workers"]
        efficiency = rate / (workers * base)
        startup = statistics.median(r["startup"] for r in runs)
        summary[name] = {
            "objects_per_second": rate,
            "range": [min(rates), max(rates)],
            "startup": startup,
            "efficiency": efficiency,
            "speedup": rate / base,
            "same_records": same[name],
            "objects": runs[0]["objects"],
            "failed": runs[0]["failed"],
            "wall": statistics.median(r["wall"] for r in runs),
        }
        print(
            f"| {name} | {runs[0]['objects']} | {rate:.2f} | {min(rates):.2f}-{max(rates):.2f} | {startup:.2f} | "
            f"{efficiency:.2f} ({rate / base:.2f}x) | {'yes' if same[name] else 'NO'} |"
        )
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {"summary": summary, "raw": {n: [{k: v for k, v in r.items() if k != "records"} for r in runs] for n, runs in raw.items()}},
                indent=2,
            )
        )
    if not all(same.values()):
        raise SystemExit("some configuration gave other records than the serial run")


if __name__ == "__main__":
    main()
