"""Benchmark: seed 003's reachability map of a 6-joint arm (50^3 cells) and one A* approach plan
plus least-squares Bezier fit on it, in graspy's Rust core against the plain Python / numpy
reference of tests/approach_reference.py, in the same run.

Run: python benches/bench_approach.py [--cells 50] [--samples 1000000] [--bins 128]
     [--python-samples 20000] [--repeats 3] [--plan-repeats 200] [--reference-repeats 3]
     [--json FILE]

What it does:

1. The arm is graspy's `ur5` preset (Universal Robots UR5, standard DH, 6 revolute joints with
   limits +-2 pi). The map: --cells^3 cubes spanning +-1.02 x the arm's reach around the
   shoulder (graspy's default), --bins approach directions (a Fibonacci sphere), --samples joint
   configurations, seed 0.
2. graspy: `graspy.approach.build_map(...)` (the Python API: one core call, rayon on every core),
   best and median of --repeats, after a small warm-up build.
3. The reference builds the same map from the same joint configurations: the core's PCG64
   stream is reproduced (tests/approach_reference.py), so the maps can be compared bit for bit.
   Two references, both in this process:
   - numpy (`build_map_numpy`): the joint samples from numpy's PCG64 set to the core's states,
     batched 4x4 DH products, argmax over the bins, `bitwise_or.at`; on all --samples.
   - plain Python (`build_map`): one configuration at a time, 4x4 numpy products per joint,
     a Python loop for the nearest bin; on the first --python-samples configurations only, its
     time SCALED linearly to --samples (printed as such). Its map is compared with graspy's map
     of the same --python-samples configurations.
4. The plan on graspy's map: from the hand at (0.40, -0.30, 0.30) m to a pre-grasp at
   (-0.30, 0.40, 0.20) m, approach straight down at the goal, turn weight 0.05 m/rad (the `graspy
   path` default), around one box obstacle (centre (0.05, 0.05, 0.25), half extents
   (0.05, 0.40, 0.30) m, clearance 0.02 m), and the same without the box. graspy, best and median
   of --plan-repeats:
   - "API": `plan_path(...)` (obstacle cells with parry + A*) then `fit_trajectory(waypoints)`
     (the fit, its length and duration): what `graspy path` does in-process;
   - "A* + fit": the core's `ReachMap.plan` with the obstacle cells computed beforehand, then
     `bezier_fit` on its waypoints: the per-frame cost the seed means when the obstacles do not
     move;
   - the obstacle cells alone, and a trivial 2-cell plan (the fixed cost of one A* call).
   The reference: the box cells (numpy), A* with heapq over lazily evaluated cells (each cell's
   direction worked out when first touched, as the core does) and the fit by numpy's lstsq.
   Costs must agree (the core's path and the reference's cost the same to 1e-9) and the fits
   of the same waypoints to 1e-9.
5. Prints the figures, the reference / graspy ratios and the goal of issue 8 item 7: a plan plus
   fit under 5 ms (the seed's whole planner ran at 21 ms per frame on a 1.6 GHz Atom).

Exit status 1 if a map, a path cost or a fit disagrees.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO / "tests"))

GOAL_PLAN_MS = 5.0
START = (0.40, -0.30, 0.30)
GOAL = (-0.30, 0.40, 0.20)
DIRECTION = (0.0, 0.0, -1.0)
TURN_WEIGHT = 0.05
BOX = np.array([[0.05, 0.05, 0.25, 0.05, 0.40, 0.30]])
CLEARANCE = 0.02
#: a goal one cell diagonal from the start: the fixed cost of an A* call
NEAR_GOAL = (0.45, -0.25, 0.30)


def timed(f, repeats: int) -> tuple[float, float, object]:
    """(best, median) seconds of `repeats` calls, and the last result."""
    times = []
    out = None
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times), out


def machine_line() -> str:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), cpu)
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{os.cpu_count()} CPUs ({cpu}), Python {platform.python_version()} on {platform.platform()}; load average at start {load:.2f}"


def ms(x: float) -> str:
    return f"{x * 1e3:.3f} ms"


def cell_index(p, low, size, cells) -> int:
    ijk = np.floor((np.asarray(p) - np.asarray(low)) / size).astype(int)
    return int((ijk[0] * cells + ijk[1]) * cells + ijk[2])


def reference_plan(ref, bits, bins, cells, size, low, centres, boxes, start, goal):
    """The reference's obstacle cells, A* and fit: (waypoints, cost, control points)."""
    blocked = ref.blocked_by_boxes(centres, size, boxes, CLEARANCE) if len(boxes) else np.zeros(len(centres), bool)
    grid = ref.Grid(bits, bins, cells, size, low, DIRECTION)
    found = ref.astar(grid, blocked, cell_index(start, low, size, cells), cell_index(goal, low, size, cells), TURN_WEIGHT)
    if found is None:
        return None
    path, cost = found
    w = np.array([grid.centre(c) for c in path])
    w[0], w[-1] = start, goal
    control = ref.fit_cubic(w) if len(w) >= 4 else None
    return w, cost, control, grid, blocked


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", type=int, default=50)
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--bins", type=int, default=128)
    ap.add_argument("--python-samples", type=int, default=20_000, help="configurations for the plain Python builder")
    ap.add_argument("--repeats", type=int, default=3, help="timed builds by graspy")
    ap.add_argument("--plan-repeats", type=int, default=200, help="timed plans by graspy")
    ap.add_argument("--reference-repeats", type=int, default=3, help="timed numpy builds and reference plans")
    ap.add_argument("--json", type=Path, default=None, help="also write every raw figure here")
    args = ap.parse_args()

    import approach_reference as ref
    import graspy
    from graspy import _core
    from graspy import approach as A

    so = Path(_core.__file__)
    print(f"machine : {machine_line()}")
    print(
        f"packages: graspy {graspy.__version__} (core {so.name}, built "
        f"{time.strftime('%Y-%m-%d %H:%M', time.localtime(so.stat().st_mtime))}), numpy {np.__version__}; "
        f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}"
    )
    arm = A.load_arm("ur5")
    joints = list(arm.joints)
    half = arm.reach * 1.02
    cells, bins, samples = args.cells, args.bins, args.samples
    print(
        f"arm     : {arm.name}, {len(joints)} joints, reach {arm.reach:.4f} m; map {cells}^3 cells of "
        f"{2 * half / cells * 100:.2f} cm (+-{half:.4f} m), {bins} bins, {samples:,} samples, seed 0"
    )
    ok = True
    rec: dict = {"cells": cells, "bins": bins, "samples": samples, "python_samples": args.python_samples}

    # ---- the map ----
    A.build_map(arm, cells=cells, bins=bins, samples=1000, seed=0)  # warm-up: rayon's pool
    g_best, g_median, reach_map = timed(lambda: A.build_map(arm, cells=cells, bins=bins, samples=samples, seed=0), args.repeats)
    bits = reach_map.core.bits()
    r = reach_map.reachability()
    print(
        f"\nmap: graspy build_map          best {g_best:8.3f} s   median {g_median:8.3f} s   "
        f"({samples / g_best / 1e6:.1f} M samples/s; {int((r > 0).sum()):,} reachable cells, "
        f"mean reachability {r[r > 0].mean():.3f})"
    )

    t = time.perf_counter()
    q = ref.joint_samples(joints, samples, 0)
    q_s = time.perf_counter() - t
    n_best, n_median, want = timed(lambda: ref.build_map_numpy(joints, cells, half, bins, q), args.reference_repeats)
    numpy_total = q_s + n_best
    same_numpy = bool(np.array_equal(want, bits))
    ok &= same_numpy
    print(
        f"map: numpy reference           best {numpy_total:8.3f} s   (samples {q_s:.3f} s + map best {n_best:.3f} s, "
        f"median {n_median:.3f} s); same bits as graspy: {'yes' if same_numpy else 'NO'}"
    )

    k = min(args.python_samples, samples)
    t = time.perf_counter()
    qp = ref.joint_samples_python(joints, k, 0)
    p_build = ref.build_map(joints, cells, half, bins, qp)
    py_s = time.perf_counter() - t
    py_scaled = py_s * samples / k
    small = A.build_map(arm, cells=cells, bins=bins, samples=k, seed=0).core.bits()
    same_python = bool(np.array_equal(p_build, small))
    ok &= same_python
    print(
        f"map: plain Python reference    {py_s:8.3f} s for {k:,} samples (stream + FK + bins) -> SCALED to "
        f"{samples:,}: {py_scaled:8.1f} s; same bits as graspy's {k:,}-sample map: {'yes' if same_python else 'NO'}"
    )
    print(f"map ratios: numpy / graspy {numpy_total / g_best:.1f}x, plain Python (scaled) / graspy {py_scaled / g_best:.0f}x")
    rec.update(
        build_best_s=g_best,
        build_median_s=g_median,
        numpy_samples_s=q_s,
        numpy_map_best_s=n_best,
        numpy_map_median_s=n_median,
        numpy_same_bits=same_numpy,
        python_s=py_s,
        python_scaled_s=py_scaled,
        python_same_bits=same_python,
        reachable_cells=int((r > 0).sum()),
    )

    # ---- the plan and the fit ----
    core = reach_map.core
    low, size = list(core.low), reach_map.cell
    centres = core.centres()
    directions = core.bins()
    plans = {}
    for name, boxes in (("around a box", BOX), ("free", np.zeros((0, 6)))):

        def api(boxes=boxes):
            path = A.plan_path(
                reach_map, START, GOAL, DIRECTION, boxes=boxes if len(boxes) else None, clearance=CLEARANCE, turn_weight=TURN_WEIGHT
            )
            return path, A.fit_trajectory(path.waypoints)

        api()
        a_best, a_median, (_, trajectory) = timed(api, args.plan_repeats)
        blocked = core.blocked(boxes, CLEARANCE, None, None)
        b_best, _, _ = timed(lambda b=boxes: core.blocked(b, CLEARANCE, None, None), args.plan_repeats)

        def raw(blocked=blocked):
            found = core.plan(list(START), list(GOAL), list(DIRECTION), blocked, TURN_WEIGHT)
            return found, _core.bezier_fit(found[0])["control"]

        r_best, r_median, (found, control) = timed(raw, args.plan_repeats)
        s_best, _, _ = timed(lambda b=blocked: core.plan(list(START), list(NEAR_GOAL), list(DIRECTION), b, TURN_WEIGHT), args.plan_repeats)
        f_best, _, _ = timed(lambda w=found[0]: _core.bezier_fit(w), args.plan_repeats)
        ref_best, ref_median, out = timed(
            lambda b=boxes: reference_plan(ref, bits, directions, cells, size, low, centres, b, START, GOAL), args.reference_repeats
        )
        w_ref, cost_ref, _, grid, blocked_ref = out
        cells_got = [cell_index(p, low, size, cells) for p in found[0]]
        cost_got = grid.path_cost(cells_got, TURN_WEIGHT)
        same_cost = abs(cost_got - cost_ref) < 1e-9 and bool(np.array_equal(blocked_ref, blocked))
        fit_diff = float(np.abs(control - ref.fit_cubic(found[0])).max())
        same_fit = fit_diff < 1e-9
        ok &= same_cost and same_fit
        t = time.perf_counter()
        lsq = ref.fit_cubic(found[0])
        lsq_s = time.perf_counter() - t
        del lsq
        plans[name] = {
            "api_best_s": a_best,
            "api_median_s": a_median,
            "raw_best_s": r_best,
            "raw_median_s": r_median,
            "blocked_best_s": b_best,
            "near_plan_best_s": s_best,
            "fit_best_s": f_best,
            "reference_best_s": ref_best,
            "reference_median_s": ref_median,
            "reference_fit_s": lsq_s,
            "waypoints": len(found[0]),
            "reference_waypoints": len(w_ref),
            "cost": cost_got,
            "reference_cost": cost_ref,
            "fit_max_diff": fit_diff,
            "blocked_cells": int(blocked.sum()),
            "length_m": trajectory.length,
            "rms_mm": trajectory.rms_error() * 1e3,
        }
        p = plans[name]
        print(
            f"\nplan {name}: {p['waypoints']} waypoints, {p['blocked_cells']} blocked cells, cost {cost_got:.6f} "
            f"(reference {cost_ref:.6f}, {p['reference_waypoints']} waypoints): {'same' if same_cost else 'DIFFERENT'}; "
            f"Bezier {trajectory.length:.3f} m, rms {p['rms_mm']:.1f} mm; fits differ by {fit_diff:.1e}"
        )
        print(f"  graspy API plan_path + fit_trajectory  best {ms(a_best):>11}   median {ms(a_median):>11}")
        print(f"  graspy A* + bezier_fit (cells known)   best {ms(r_best):>11}   median {ms(r_median):>11}")
        print(
            f"    of which: obstacle cells alone {ms(b_best)}; a 2-cell plan (fixed cost of a call) {ms(s_best)}; "
            f"bezier_fit alone {ms(f_best)}"
        )
        print(
            f"  reference (numpy cells + heapq A* + lstsq) best {ref_best * 1e3:9.1f} ms   median {ref_median * 1e3:9.1f} ms "
            f"(lstsq fit alone {ms(lsq_s)})"
        )
        print(f"  ratio reference / graspy: {ref_best / a_best:.0f}x (API), {ref_best / r_best:.0f}x (A* + fit)")
    rec["plans"] = plans

    print()
    goals = []
    for name, p in plans.items():
        goals.append(
            (
                f"plan + fit < {GOAL_PLAN_MS:g} ms, {name}",
                p["api_best_s"] * 1e3 < GOAL_PLAN_MS,
                (
                    f"API best {p['api_best_s'] * 1e3:.2f} ms (median {p['api_median_s'] * 1e3:.2f}), "
                    f"A* + fit best {p['raw_best_s'] * 1e3:.2f} ms"
                ),
            )
        )
    for name, met, figure in goals:
        print(f"goal {name:34s} {'MET' if met else 'NOT MET'} ({figure})")
    print(
        f"maps, costs and fits agree: {'yes' if ok else 'NO'}; load average at the end {os.getloadavg()[0]:.2f} "
        + "(a busy machine inflates every figure)"
    )
    if args.json:
        args.json.write_text(
            json.dumps(
                {"machine": machine_line(), "record": rec, "goals": [{"goal": g, "met": m, "figure": f} for g, m, f in goals]}, indent=2
            )
        )
        print(f"raw figures: {args.json}")
    if not ok:
        sys.exit(1)


if __name__ == "__main__":
    main()
