"""Benchmark: seed 002's three-finger planar features and KNN reliability prediction in graspy's
Rust core against the plain numpy implementation of tests/reliability_reference.py, on the same
data in the same run.

Run: python benches/bench_reliability.py [--poses 100000] [--object objects/box_c.obj]
     [--experiences 10000] [--queries 10000] [--k 7] [--t 0.5] [--repeats 5]
     [--reference-repeats 2] [--json FILE]

What it does:

1. Features. Loads the object's contour (`graspy.cops.load_contour`: the mid-height section of
   a mesh, 360 points) and builds --poses hand poses for the `barrett` preset: the candidate
   grid of `graspy plan --planar` (36 angles x 6 spreads x 9 x 5 palm positions = 9,720 poses)
   repeated, every copy after the first perturbed (N(0, 2 mm) in position, N(0, 0.01 rad) in
   angle, seeded). Times, after a warm-up, `graspy.reliability.evaluate` (the Python API:
   descriptors and the nine features, infeasible poses included), the raw
   `_core.planar_evaluate` call (best and median of --repeats), the raw call on one core
   (RAYON_NUM_THREADS=1, a child process), and the numpy reference (`reliability_reference.
   evaluate`, vectorised over chunks of 256 poses; best of --reference-repeats).
2. KNN. --experiences random executed grasps (nine features from Gamma(2, 0.5), classes A-E at
   random, seeded) and --queries random query grasps; times `Model.predict` (posteriors with
   K(d) = 1 / (1 + d / T), the most probable and the least-risk class under table 2a, risks)
   and the raw `_core.knn_posteriors` call on all threads and on one core, against the numpy
   reference: exact distances sqrt(sum (q - x)^2) in chunks of 64 queries, argpartition, ties
   to the lower index (the oracle), and the faster |q|^2 + |x|^2 - 2 q.x expansion (one matrix
   product per chunk; ~1e-8 relative distance error, so it is timed but not the oracle).
3. Checks agreement: the same status for every pose, the features to 1e-9 (relative, or
   absolute below 1), except q2 and q5 where a focus is ill-conditioned (nearly parallel lines:
   pinches, whose spread 0 makes the force lines parallel, and ideal normals on one straight
   side; condition number c >= 1e5, up to ~1e9), which must agree to the rounding that c
   amplifies (1e-13 c absolute + 1e-14 c relative; the reference solves them in extended
   precision); the same posteriors to 1e-12 and the same classes.

Exit status 1 if anything disagrees.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO / "tests"))

SEED = 2002


# --------------------------------------------------------------------------------------------
# The data.
# --------------------------------------------------------------------------------------------


def feature_setup(object_path: str, count: int):
    from graspy.cops import load_contour
    from graspy.hands import load_hand
    from graspy.reliability import candidate_poses

    hand = load_hand("barrett")
    contour = load_contour(object_path)
    grid = candidate_poses(contour.points, hand)
    rng = np.random.default_rng(SEED)
    copies = -(-count // len(grid))
    poses = np.tile(grid, (copies, 1))[:count].copy()
    rest = len(poses) - len(grid)
    if rest > 0:
        poses[len(grid) :, :3] += rng.normal(0.0, [0.002, 0.002, 0.01], (rest, 3))
    return contour, hand, np.ascontiguousarray(poses), len(grid)


def knn_setup(experiences: int, queries: int):
    rng = np.random.default_rng(SEED + 1)
    train = rng.gamma(2.0, 0.5, (experiences, 9))
    labels = rng.integers(0, 5, experiences).astype(np.uint8)
    query = rng.gamma(2.0, 0.5, (queries, 9))
    return train, labels, query


def ms(seconds: float) -> str:
    return f"{seconds * 1e3:9.1f} ms"


def timed(f, repeats: int) -> tuple[float, float]:
    """(best, median) seconds of `repeats` calls."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


# --------------------------------------------------------------------------------------------
# One core, in a child process (RAYON_NUM_THREADS is read when rayon's pool starts).
# --------------------------------------------------------------------------------------------


def child(kind: str, args: argparse.Namespace) -> None:
    from graspy import _core

    if kind == "features":
        contour, hand, poses, _ = feature_setup(args.object, args.poses)
        core_hand = hand.core
        _core.planar_evaluate(contour.points, core_hand, poses[:100])
        best, median = timed(lambda: _core.planar_evaluate(contour.points, core_hand, poses), args.repeats)
    else:
        train, labels, query = knn_setup(args.experiences, args.queries)
        scales = np.ones(9)
        _core.knn_posteriors(train, labels, query[:10], scales, k=args.k, t=args.t)
        best, median = timed(lambda: _core.knn_posteriors(train, labels, query, scales, k=args.k, t=args.t), max(1, args.repeats // 2))
    print(json.dumps({"best_s": best, "median_s": median, "threads": os.environ.get("RAYON_NUM_THREADS")}))


def run_child(kind: str, argv: list[str]) -> dict:
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, __file__, "--child", kind, *argv], capture_output=True, text=True, env=env, check=True)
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


def features_bench(args: argparse.Namespace, argv: list[str]) -> dict:
    import reliability_reference as ref
    from graspy import _core
    from graspy.reliability import evaluate

    contour, hand, poses, grid = feature_setup(args.object, args.poses)
    core_hand = hand.core
    got = evaluate(contour.points, hand, poses)  # warm-up, and the values compared
    api_best, api_median = timed(lambda: evaluate(contour.points, hand, poses), args.repeats)
    raw_best, raw_median = timed(lambda: _core.planar_evaluate(contour.points, core_hand, poses), args.repeats)
    one = run_child("features", argv)
    assert hand.planar is not None
    ref_times = []
    want = None
    for _ in range(args.reference_repeats):
        t = time.perf_counter()
        want = ref.evaluate(contour.points, hand.planar, poses, chunk=256)
        ref_times.append(time.perf_counter() - t)
    assert want is not None
    ref_best = min(ref_times)

    same_status = bool(np.array_equal(got.status, want["status"]))
    ok = got.feasible & (want["status"] == 0)
    cond = want["focus_condition"]
    well = ok & (cond < 1e5)
    ill = ok & ~well
    diff = np.abs(got.features - want["features"])
    rel = diff / np.maximum(np.abs(want["features"]), 1.0)
    worst = float(np.max(rel[well])) if well.any() else 0.0
    exact = [0, 2, 3, 5, 6, 7, 8]
    worst_ill_exact = float(np.max(rel[ill][:, exact])) if ill.any() else 0.0
    worst_ill_focus = float(np.max(rel[ill][:, [1, 4]])) if ill.any() else 0.0
    # q2 and q5 of ill-conditioned foci: within 1e-13 c absolute + 1e-14 c relative (c the
    # condition number; tests/test_reliability.py's assert_features_match).
    c = cond[ill][:, None]
    w = np.abs(want["features"][ill][:, [1, 4]])
    ill_ok = bool((diff[ill][:, [1, 4]] <= 1e-9 + 1e-13 * c + np.maximum(1e-9, 1e-14 * c) * w).all())
    agree = same_status and worst <= 1e-9 and worst_ill_exact <= 1e-9 and ill_ok
    counts = np.bincount(got.status, minlength=5)
    return {
        "object": args.object,
        "contour_points": len(contour.points),
        "poses": len(poses),
        "grid": grid,
        "feasible": int(counts[0]),
        "status_counts": counts.tolist(),
        "ill_conditioned": int(ill.sum()),
        "pinches_feasible": int((ok & (poses[:, 3] == 0)).sum()),
        "api_best_s": api_best,
        "api_median_s": api_median,
        "raw_best_s": raw_best,
        "raw_median_s": raw_median,
        "raw_one_core_best_s": one["best_s"],
        "reference_best_s": ref_best,
        "reference_times_s": ref_times,
        "same_status": same_status,
        "max_rel_diff": worst,
        "max_rel_diff_ill_exact": worst_ill_exact,
        "max_rel_diff_ill_q2_q5": worst_ill_focus,
        "ill_q2_q5_within_condition": ill_ok,
        "agree": bool(agree),
    }


def knn_bench(args: argparse.Namespace, argv: list[str]) -> dict:
    import reliability_reference as ref
    from graspy import _core
    from graspy.reliability import Model

    train, labels, query = knn_setup(args.experiences, args.queries)
    scales = np.ones(9)
    model = Model(train, labels, args.k, args.t, scales)
    got = model.predict(query, table="2a")  # warm-up, and the values compared
    reps = max(1, args.repeats // 2)
    api_best, api_median = timed(lambda: model.predict(query, table="2a"), reps)
    raw_best, raw_median = timed(lambda: _core.knn_posteriors(train, labels, query, scales, k=args.k, t=args.t), reps)
    one = run_child("knn", argv)

    def reference(expand: bool):
        index, distance = ref.neighbours(train, query, scales, args.k, expand=expand)
        p = ref.posteriors_from(index, distance, labels, args.k, args.t)
        return p, ref.least_risk(p, "2a"), ref.most_probable(p)

    exact_times, expand_times = [], []
    want = fast = None
    for _ in range(args.reference_repeats):
        t = time.perf_counter()
        want = reference(False)
        exact_times.append(time.perf_counter() - t)
        t = time.perf_counter()
        fast = reference(True)
        expand_times.append(time.perf_counter() - t)
    assert want is not None and fast is not None
    post_diff = float(np.max(np.abs(got.posteriors - want[0])))
    same_classes = bool(np.array_equal(got.least_risk, want[1]) and np.array_equal(got.most_probable, want[2]))
    expand_diff = float(np.max(np.abs(fast[0] - want[0])))
    return {
        "experiences": len(train),
        "queries": len(query),
        "k": args.k,
        "t": args.t,
        "api_best_s": api_best,
        "api_median_s": api_median,
        "raw_best_s": raw_best,
        "raw_median_s": raw_median,
        "raw_one_core_best_s": one["best_s"],
        "reference_best_s": min(exact_times),
        "reference_expand_best_s": min(expand_times),
        "max_posterior_diff": post_diff,
        "same_classes": same_classes,
        "expand_max_posterior_diff": expand_diff,
        "expand_same_classes": float(np.mean(fast[1] == want[1])),
        "agree": bool(post_diff <= 1e-12 and same_classes),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--poses", type=int, default=100_000, help="hand poses whose features are computed")
    ap.add_argument("--object", default=str(REPO / "objects" / "box_c.obj"), help="mesh or contour file")
    ap.add_argument("--experiences", type=int, default=10_000, help="executed grasps the KNN searches")
    ap.add_argument("--queries", type=int, default=10_000, help="grasps whose reliability is predicted")
    ap.add_argument("--k", type=int, default=7, help="KNN K")
    ap.add_argument("--t", type=float, default=0.5, help="kernel T")
    ap.add_argument("--repeats", type=int, default=5, help="timed calls of graspy (best and median)")
    ap.add_argument("--reference-repeats", type=int, default=2, help="timed calls of the numpy reference")
    ap.add_argument("--json", type=Path, default=None, help="also write every raw figure here")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child, args)
        return
    child_argv = [
        "--poses",
        str(args.poses),
        "--object",
        args.object,
        "--experiences",
        str(args.experiences),
        "--queries",
        str(args.queries),
        "--k",
        str(args.k),
        "--t",
        str(args.t),
        "--repeats",
        str(args.repeats),
    ]

    import graspy
    from graspy import _core

    so = Path(_core.__file__)
    print(f"machine : {machine_line()}")
    print(
        f"packages: graspy {graspy.__version__} (core {so.name}, built "
        f"{time.strftime('%Y-%m-%d %H:%M', time.localtime(so.stat().st_mtime))}), numpy {np.__version__}; "
        f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}"
    )

    f = features_bench(args, child_argv)
    n = f["poses"]
    print(
        f"\nfeatures: {n:,} barrett poses on {Path(f['object']).name} ({f['contour_points']} contour points; "
        f"the {f['grid']:,}-pose candidate grid, repeated and perturbed): {f['feasible']:,} grasps, "
        f"status counts {f['status_counts']}"
    )
    print(
        f"  graspy.reliability.evaluate    best {ms(f['api_best_s'])}   median {ms(f['api_median_s'])}"
        f"   ({f['api_best_s'] / n * 1e6:.2f} us per pose)"
    )
    print(f"  _core.planar_evaluate          best {ms(f['raw_best_s'])}   median {ms(f['raw_median_s'])}")
    print(
        f"  _core.planar_evaluate, 1 core  best {ms(f['raw_one_core_best_s'])}"
        f"   (parallel speed-up {f['raw_one_core_best_s'] / f['raw_best_s']:.2f}x)"
    )
    print(f"  numpy reference                best {ms(f['reference_best_s'])}   ({f['reference_best_s'] / n * 1e6:.1f} us per pose)")
    print(
        f"  ratio numpy / graspy: {f['reference_best_s'] / f['api_best_s']:.1f}x (API, all cores), "
        f"{f['reference_best_s'] / f['raw_one_core_best_s']:.1f}x (one core)"
    )
    well = f["feasible"] - f["ill_conditioned"]
    print(
        f"  agreement: same status {'yes' if f['same_status'] else 'NO'}; features max relative difference "
        f"{f['max_rel_diff']:.1e} on the {well:,} grasps with well-conditioned foci;"
    )
    within = "within" if f["ill_q2_q5_within_condition"] else "NOT within"
    print(
        f"             {f['ill_conditioned']:,} grasps ({f['pinches_feasible']:,} pinches) with nearly parallel "
        f"lines (focus condition number >= 1e5): q2/q5 {f['max_rel_diff_ill_q2_q5']:.1e} ({within} rounding x "
        f"condition), the other features {f['max_rel_diff_ill_exact']:.1e}: {'OK' if f['agree'] else 'FAIL'}"
    )

    k = knn_bench(args, child_argv)
    m = k["queries"]
    print(f"\nKNN: {m:,} queries against {k['experiences']:,} experiences (9 random features), K = {k['k']}, T = {k['t']:g}, table 2a")
    print(
        f"  Model.predict                  best {ms(k['api_best_s'])}   median {ms(k['api_median_s'])}"
        f"   ({k['api_best_s'] / m * 1e6:.1f} us per query)"
    )
    print(f"  _core.knn_posteriors           best {ms(k['raw_best_s'])}   median {ms(k['raw_median_s'])}")
    print(
        f"  _core.knn_posteriors, 1 core   best {ms(k['raw_one_core_best_s'])}"
        f"   (parallel speed-up {k['raw_one_core_best_s'] / k['raw_best_s']:.2f}x)"
    )
    print(f"  numpy reference (exact)        best {ms(k['reference_best_s'])}")
    print(
        f"  numpy, |q|^2 + |x|^2 - 2 q.x   best {ms(k['reference_expand_best_s'])}   (posteriors within "
        f"{k['expand_max_posterior_diff']:.0e} of the exact ones, {100 * k['expand_same_classes']:.2f} % same class)"
    )
    exact_api, expand_api = k["reference_best_s"] / k["api_best_s"], k["reference_expand_best_s"] / k["api_best_s"]
    one = k["raw_one_core_best_s"]
    print(
        f"  ratio numpy / graspy: {exact_api:.1f}x exact, {expand_api:.1f}x expanded (API, all cores); "
        f"{k['reference_best_s'] / one:.1f}x / {k['reference_expand_best_s'] / one:.1f}x (one core)"
    )
    print(
        f"  agreement: posteriors max difference {k['max_posterior_diff']:.1e}, classes "
        f"{'identical' if k['same_classes'] else 'DIFFERENT'}: {'OK' if k['agree'] else 'FAIL'}"
    )

    ok = f["agree"] and k["agree"]
    print(f"\nall agree: {'yes' if ok else 'NO'}; load average at the end {os.getloadavg()[0]:.2f} (a busy machine inflates every figure)")
    if args.json:
        args.json.write_text(json.dumps({"machine": machine_line(), "features": f, "knn": k}, indent=2))
        print(f"raw figures: {args.json}")
    if not ok:
        sys.exit(1)


if __name__ == "__main__":
    main()
