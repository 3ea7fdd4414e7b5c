"""Benchmark: seed 001's CoPS penalty map (every ordered pair of contour points, four rules) in
graspy's Rust core against the plain numpy rules of tests/cops_reference.py, on the same contour
in the same run.

Run: python benches/bench_cops.py [--sizes 1000,4000] [--repeats 9] [--reference-repeats 3]
     [--json FILE]

What it does:

1. Writes seed 001's Experiment 2 ellipse (10 x 5 cm, 89 g, barycenter moved 1 cm along the
   major axis) as a dense JSON contour file (4,096 points) into a temporary directory and loads
   it with `graspy.cops.load_contour(path, points=N)` for each N: both sides get the same N
   resampled points and inward normals. All four rules, NGA 90 deg, the default start.
2. Times, in this process, after one warm-up call: `graspy.cops.penalty_map(contour, options)`
   (the Python API: options, mass, rules JSON, the core call) and the raw
   `graspy._core.cops_map(...)` call, best and median of --repeats; the raw call again with
   RAYON_NUM_THREADS=1 in a child process (one core); and the numpy reference
   `cops_reference.penalty_map` (best of --reference-repeats; at the smallest N it is timed with
   row blocks of 32, 64 and 128 and the fastest block is used for every N, so the reference is
   not handicapped by a poor block size).
3. Checks that the two maps agree: +inf on the diagonal, every other entry to 1e-9 relative,
   except entries on alpha's +-pi seam (an axis opposite the NGA to within rounding, where the
   two branches' penalties differ; counted and printed, see `compare`).
4. Measures memory in a fresh child process per N and implementation: the peak RSS growth
   (VmHWM, reset through /proc/self/clear_refs, after a warm-up that starts rayon's threads)
   across one map call, against the map's own N^2 x 8 bytes, and tracemalloc's peak (numpy's
   allocations; the Rust map is not allocated through Python). Also the growth of
   `PenaltyMap.best(5)` + `quality_index` (what `graspy cops` does after the map).
5. Prints the figures, the numpy / graspy ratio and the goals of issue 5, item 7: N = 1,000 in
   10 ms or less on this 2-core machine, at least 20x faster than numpy, memory no more than the
   map plus O(N) (judged here as: growth - map <= 2 MiB + 1 KiB x N).

Exit status 1 if the maps disagree.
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
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO / "tests"))

GOAL_MS_1000 = 10.0
GOAL_SPEEDUP = 20.0
#: "O(N)" beside the map: a generous allowance for allocator and page granularity.
SLACK_BYTES = 2 * 2**20
SLACK_PER_POINT = 1024

NGA_DEG = 90.0
MASS = 0.089
BARYCENTER = (0.01, 0.0)
DENSE = 4096


# --------------------------------------------------------------------------------------------
# The contour and the set-up.
# --------------------------------------------------------------------------------------------


def write_ellipse(directory: Path) -> Path:
    t = 2 * np.pi * np.arange(DENSE) / DENSE
    path = directory / "ellipse.json"
    path.write_text(json.dumps({"points": np.c_[0.05 * np.cos(t), 0.025 * np.sin(t)].tolist(), "height": 0.01}))
    return path


def setup(path: Path, n: int):
    from graspy.cops import CopsOptions, load_contour

    contour = load_contour(path, points=n)
    return contour, CopsOptions(nga_deg=NGA_DEG, mass=MASS, barycenter=BARYCENTER)


def raw_args(result) -> dict:
    """The keyword arguments of `_core.cops_map` for the set-up of a PenaltyMap."""
    c = result.contour
    return {
        "points": c.points,
        "normals": c.normals,
        "nga": result.nga,
        "mass": result.mass,
        "barycenter": [float(x) for x in result.barycenter],
        "start": [float(x) for x in result.start],
        "rules": result.options.core_rules(),
    }


def reference_map(result, block: int) -> np.ndarray:
    import cops_reference as ref

    c = result.contour
    return ref.penalty_map(
        c.points, c.normals, result.nga, result.mass, result.barycenter, result.start, ref.SEED_LAWS, result.options.rules, block=block
    )


def compare(result, want: np.ndarray) -> tuple[float, int, bool]:
    """(largest relative difference, entries on the seam, agreement) of the map and the reference.

    alpha jumps at +-pi (an axis exactly opposite the NGA: the clockwise and counter-clockwise
    penalties differ there). On a contour symmetric about the NGA's line (this ellipse, NGA 90 deg),
    the axis between mirror points is vertical to within rounding, and which side of the seam it
    lands on depends on the last bit of atan2 (the core's SIMD atan2 and numpy's differ in it), so
    entries whose reference |alpha| is within 1e-9 of pi are counted, not compared."""
    import cops_reference as ref

    got = result.map
    n = len(got)
    off = ~np.eye(n, dtype=bool)
    with np.errstate(invalid="ignore"):
        rel = np.where(off, np.abs(got - want) / np.abs(want), 0.0)
    bad = np.argwhere(rel > 1e-9)
    seam = 0
    if len(bad):
        c = result.contour
        alpha = ref.terms(c.points, c.normals, bad, result.nga, result.mass, result.barycenter, result.start)[:, 1]
        on_seam = np.abs(alpha) > np.pi - 1e-9
        seam = int(on_seam.sum())
        rel[tuple(bad[on_seam].T)] = 0.0
    ok = bool(np.all(np.isposinf(np.diag(got))) and np.all(np.isfinite(got[off])) and rel.max() <= 1e-9)
    return float(rel.max()), seam, ok


def timed(f, repeats: int) -> tuple[float, float]:
    """(best, median) seconds of `repeats` calls."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


# --------------------------------------------------------------------------------------------
# Child processes: one core, and memory.
# --------------------------------------------------------------------------------------------


def _status(key: str) -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    return -1


def _reset_peak() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def child(kind: str, path: str, n: int, repeats: int, block: int) -> None:
    import gc
    import tracemalloc

    from graspy import _core
    from graspy.cops import penalty_map

    contour, options = setup(Path(path), n)
    warm_contour, _ = setup(Path(path), 64)
    warm = penalty_map(warm_contour, options)  # starts rayon's pool, loads everything
    warm.best(5)
    warm.quality_index(warm.best(1))
    reference_map(warm, block)
    del warm
    gc.collect()
    out: dict = {"kind": kind, "n": n, "map_bytes": n * n * 8}
    if kind == "one-core":
        result = penalty_map(contour, options)
        args = raw_args(result)
        _core.cops_map(**args)
        best, median = timed(lambda: _core.cops_map(**args), repeats)
        out.update(best_s=best, median_s=median, threads=os.environ.get("RAYON_NUM_THREADS"))
        print(json.dumps(out))
        return
    # memory: one call of `kind`, the peak RSS growth across it (any set-up it needs, such as
    # an earlier map, is made before and counts in the baseline)
    before = None if kind == "api" else penalty_map(contour, options)
    args = None if before is None else raw_args(before)
    gc.collect()
    reset = _reset_peak()
    rss0, hwm0 = _status("VmRSS"), _status("VmHWM")
    tracemalloc.start()
    if kind == "api":
        keep = penalty_map(contour, options)
    elif kind == "raw":
        keep = _core.cops_map(**args)
    elif kind == "reference":
        keep = reference_map(before, block)
    elif kind == "document":
        # what `graspy cops` does after the map: the best grasps and their quality index
        keep = before.best(5)
        before.quality_index(keep)
    else:
        raise SystemExit(f"unknown child kind {kind}")
    _, traced_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    hwm1 = _status("VmHWM")
    out.update(
        peak_growth_bytes=hwm1 - (rss0 if reset else hwm0),
        rss_before=rss0,
        hwm_before=hwm0,
        hwm_after=hwm1,
        traced_peak_bytes=traced_peak,
        peak_reset=reset,
        kept_bytes=int(getattr(keep, "nbytes", 0)),
    )
    print(json.dumps(out))


def run_child(kind: str, path: Path, n: int, repeats: int, block: int, threads: int | None = None) -> dict:
    env = dict(os.environ)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    proc = subprocess.run(
        [sys.executable, __file__, "--child", kind, str(path), str(n), str(repeats), str(block)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------------------------
# Main.
# --------------------------------------------------------------------------------------------


def machine_line() -> str:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), cpu)
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{os.cpu_count()} CPUs ({cpu}), Python {platform.python_version()} on {platform.platform()}; load average at start {load:.2f}"


def mib(x: float) -> str:
    return f"{x / 2**20:.2f} MiB"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="1000,4000", help="contour points N, comma-separated")
    ap.add_argument("--repeats", type=int, default=9, help="timed calls of the Rust map (best and median)")
    ap.add_argument("--reference-repeats", type=int, default=3, help="timed calls of the numpy reference")
    ap.add_argument("--json", type=Path, default=None, help="also write every raw figure here")
    ap.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        kind, path, n, repeats, block = args.child
        child(kind, path, int(n), int(repeats), int(block))
        return

    import graspy
    from graspy import _core
    from graspy.cops import penalty_map

    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    so = Path(_core.__file__)
    print(f"machine : {machine_line()}")
    print(f"kernel  : {_core.cops_kernel_width()} (the widest SIMD kernel this CPU runs; graspy picks it at run time)")
    print(
        f"packages: graspy {graspy.__version__} (core {so.name}, built {time.strftime('%Y-%m-%d %H:%M', time.localtime(so.stat().st_mtime))}), "
        f"numpy {np.__version__}; RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}"
    )
    print(
        f"contour : seed 001 Experiment 2 ellipse 10 x 5 cm, {MASS * 1e3:g} g, barycenter {BARYCENTER} m, "
        f"NGA {NGA_DEG:g} deg, rules gamma,alpha,tau,lambda, resampled from a {DENSE}-point JSON contour"
    )

    tmp = tempfile.TemporaryDirectory(prefix="graspy-bench-cops-")
    path = write_ellipse(Path(tmp.name))
    records = []
    block = None
    ok = True
    for n in sizes:
        contour, options = setup(path, n)
        result = penalty_map(contour, options)  # warm-up
        args_raw = raw_args(result)
        api_best, api_median = timed(lambda c=contour, o=options: penalty_map(c, o), args.repeats)
        raw_best, raw_median = timed(lambda a=args_raw: _core.cops_map(**a), args.repeats)
        one = run_child("one-core", path, n, max(3, args.repeats // 2), 64, threads=1)
        if block is None:
            sweep = {b: timed(lambda r=result, b=b: reference_map(r, b), args.reference_repeats)[0] for b in (32, 64, 128)}
            block = min(sweep, key=lambda b: sweep[b])
            print(f"reference row block at N = {n:,}: " + ", ".join(f"{b}: {t * 1e3:.0f} ms" for b, t in sweep.items()) + f" -> {block}")
        want = reference_map(result, block)
        ref_best, ref_median = timed(lambda r=result, b=block: reference_map(r, b), args.reference_repeats)
        rel, seam, agree = compare(result, want)
        ok &= agree
        memory = {kind: run_child(kind, path, n, 1, block) for kind in ("api", "raw", "reference", "document")}
        rec = {
            "n": n,
            "api_best_s": api_best,
            "api_median_s": api_median,
            "raw_best_s": raw_best,
            "raw_median_s": raw_median,
            "raw_one_core_best_s": one["best_s"],
            "reference_best_s": ref_best,
            "reference_median_s": ref_median,
            "reference_block": block,
            "max_rel_diff": rel,
            "agree": agree,
            "seam_entries": seam,
            "memory": memory,
        }
        records.append(rec)
        print(f"\nN = {n:,} ({n * n:,} grasps, map {mib(n * n * 8)})")
        print(f"  graspy.cops.penalty_map     best {api_best * 1e3:9.2f} ms   median {api_median * 1e3:9.2f} ms")
        print(
            f"  graspy._core.cops_map       best {raw_best * 1e3:9.2f} ms   median {raw_median * 1e3:9.2f} ms "
            f"  ({n * n / raw_best / 1e6:.0f} M grasps/s)"
        )
        print(
            f"  _core.cops_map, one core    best {one['best_s'] * 1e3:9.2f} ms   median {one['median_s'] * 1e3:9.2f} ms "
            f"  (parallel speed-up {one['best_s'] / raw_best:.2f}x)"
        )
        print(f"  numpy reference (block {block:3d}) best {ref_best * 1e3:9.1f} ms   median {ref_median * 1e3:9.1f} ms")
        print(f"  ratio numpy / graspy: {ref_best / api_best:.1f}x (API), {ref_best / raw_best:.1f}x (raw core call)")
        print(
            f"  agreement: max relative difference {rel:.1e} off the diagonal and off the alpha = +-pi seam, "
            f"diagonal +inf: {'OK' if agree else 'FAIL'}; {seam} entries on the seam (not compared: see compare())"
        )
        for kind, m in memory.items():
            extra = m["peak_growth_bytes"] - m["map_bytes"]
            print(
                f"  memory {kind:9s}: peak RSS growth {mib(m['peak_growth_bytes'])} = map {'+' if extra >= 0 else '-'} "
                f"{mib(abs(extra))}; tracemalloc peak {mib(m['traced_peak_bytes'])}"
                + ("" if m["peak_reset"] else " (VmHWM not reset: growth over the previous peak)")
            )

    print()
    goals = []
    by_n = {r["n"]: r for r in records}
    if 1000 in by_n:
        r = by_n[1000]
        goals.append(
            (
                f"N = 1,000 in <= {GOAL_MS_1000:g} ms",
                r["api_best_s"] * 1e3 <= GOAL_MS_1000,
                (
                    f"API best {r['api_best_s'] * 1e3:.2f} ms, median {r['api_median_s'] * 1e3:.2f} ms; "
                    f"raw best {r['raw_best_s'] * 1e3:.2f} ms"
                ),
            )
        )
    for r in records:
        ratio = r["reference_best_s"] / r["api_best_s"]
        goals.append(
            (
                f">= {GOAL_SPEEDUP:g}x numpy at N = {r['n']:,}",
                ratio >= GOAL_SPEEDUP,
                f"{ratio:.1f}x (raw call {r['reference_best_s'] / r['raw_best_s']:.1f}x)",
            )
        )
    for r in records:
        m = r["memory"]["api"]
        extra = m["peak_growth_bytes"] - m["map_bytes"]
        allowed = SLACK_BYTES + SLACK_PER_POINT * r["n"]
        goals.append(
            (
                f"memory <= map + O(N) at N = {r['n']:,}",
                extra <= allowed,
                (f"growth {mib(m['peak_growth_bytes'])}, map {mib(m['map_bytes'])}, extra {mib(extra)} (allowed {mib(allowed)})"),
            )
        )
    for name, met, figure in goals:
        print(f"goal {name:34s} {'MET' if met else 'NOT MET'} ({figure})")
    print(f"maps agree: {'yes' if ok else 'NO'}; load average at the end {os.getloadavg()[0]:.2f} (a busy machine inflates every figure)")
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "machine": machine_line(),
                    "kernel": _core.cops_kernel_width(),
                    "records": records,
                    "goals": [{"goal": g, "met": m, "figure": f} for g, m, f in goals],
                },
                indent=2,
            )
        )
        print(f"raw figures: {args.json}")
    tmp.cleanup()
    if not ok:
        sys.exit(1)


if __name__ == "__main__":
    main()
