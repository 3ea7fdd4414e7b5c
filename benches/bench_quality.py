"""Benchmark: graspy's epsilon (L1 Ferrari-Canny) for many random 3- and 4-contact grasps, against
the plain numpy + scipy (qhull) reference of tests/quality_reference.py on the same grasps, in the
same run. Run: python benches/bench_quality.py [--grasps 100000] [--reference 300]

graspy runs the whole batch on one thread (RAYON_NUM_THREADS=1, a fresh process) and on all
threads; the reference runs on a subsample (it takes milliseconds per grasp) and its per-grasp
time is compared with graspy's. Values are compared on the subsample.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


def grasps(n: int, contacts: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, contacts, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=2, keepdims=True)
    nrm = -p / np.linalg.norm(p, axis=2, keepdims=True) + 0.35 * rng.normal(size=(n, contacts, 3))
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    return p, nrm


def child(n: int, contacts: int, seed: int) -> None:
    """Runs in a subprocess so that RAYON_NUM_THREADS takes effect."""
    from graspy.quality import evaluate

    p, nrm = grasps(n, contacts, seed)
    evaluate(p[:10], nrm[:10], center=np.zeros(3), torque_radius=0.06)  # warm-up
    t = time.perf_counter()
    out = evaluate(p, nrm, center=np.zeros(3), torque_radius=0.06, volume=False)
    dt = time.perf_counter() - t
    print(json.dumps({"seconds": dt, "fc": float(out.force_closure.mean())}))


def run_graspy(n: int, contacts: int, seed: int, threads: int | None) -> dict:
    env = dict(os.environ)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    proc = subprocess.run(
        [sys.executable, __file__, "--child", str(n), str(contacts), str(seed)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(proc.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=100_000)
    ap.add_argument("--reference", type=int, default=300, help="grasps timed with the scipy reference")
    ap.add_argument("--child", nargs=3, type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(*args.child)
        return
    import quality_reference as ref
    from graspy.quality import evaluate

    print(f"machine: {os.cpu_count()} CPUs; numpy {np.__version__}")
    rows = []
    for contacts in (3, 4):
        seed = 1000 + contacts
        one = run_graspy(args.grasps, contacts, seed, threads=1)
        allt = run_graspy(args.grasps, contacts, seed, threads=None)
        p, nrm = grasps(args.reference, contacts, seed)
        t = time.perf_counter()
        reference = [ref.hull_metrics(ref.wrenches(p[i], nrm[i], 0.5, np.zeros(3), 0.06)) for i in range(len(p))]
        ref_dt = (time.perf_counter() - t) / len(p)
        mine = evaluate(p, nrm, center=np.zeros(3), torque_radius=0.06, volume=False)
        worst, mismatches = 0.0, 0
        for i, (fc, eps, _vol) in enumerate(reference):
            if fc and eps < 1e-12:
                continue  # origin on the boundary: qhull's sign is noise
            mismatches += int(bool(mine.force_closure[i]) != fc)
            if fc:
                worst = max(worst, abs(mine.epsilon[i] - eps) / eps)
        per_one = one["seconds"] / args.grasps
        per_all = allt["seconds"] / args.grasps
        rows.append((contacts, per_one, per_all, ref_dt, mismatches, worst, one["fc"]))
    print(
        f"{'contacts':>8} {'graspy 1 thread':>16} {'graspy all':>11} {'scipy ref':>10} {'ratio (1 thread)':>17} {'FC mismatches':>14} {'worst rel eps':>14} {'FC share':>9}"
    )
    for c, one, allt, r, mm, worst, fc in rows:
        print(
            f"{c:>8} {one * 1e6:>13.1f} us {allt * 1e6:>8.1f} us {r * 1e3:>7.2f} ms {r / one:>16.1f}x {mm:>14d} {worst:>14.1e} {fc:>9.2f}"
        )


if __name__ == "__main__":
    main()
