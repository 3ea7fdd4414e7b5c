#!/usr/bin/env python
"""Evidence: do graspy's scores predict whether a grasp holds in a physics simulation?

Run: python benches/bench_sim.py [--objects all|shipped|real|NAME,...] [--hands panda,generic]
     [--planned 120] [--perturbed 120] [--samples 1500] [--workers 2] [--out benches/out/sim]
     [--analyze-only] [--json FILE]

For every shipped object (objects/) and every mesh of ../shared/objects-real/ (when present),
with each hand:

1. `graspy.plan(..., top=0)`: every feasible candidate, ranked by plan's current score. Kept:
   plan's top 10 (the share held among them is a goal) and a seeded random sample of the rest,
   --planned in all.
2. Perturbed poses around seeded picks of the planned ones (translation N(0, 5 mm) per axis,
   rotation N(0, 6 deg) about a random axis through the pose's origin): a planner's poses are
   mostly good, and a ranking must see the failures that small errors produce. --perturbed of
   them.
3. Every grasp scored by the core's one closing model (`_core.score_poses`, what `graspy score`
   and plan compute: epsilon, force closure, the seed 000 criteria, the pad-aware terms, the
   ranking terms and plan's score), and simulated (`graspy.simulate`: close, lift, shake).
   Grasps whose open hand already intersects the object (perturbed ones only; plan never
   proposes them) are counted and left out of the ranking figures.
4. Results per object and hand are cached in --out (JSON), so a second run only analyses.

Then, over all kept grasps:

- ROC AUC of each score for `held`, pooled over objects and per object (median and range), with
  the sign a score is meant to have (higher epsilon: better; higher pad offset: worse);
- leave-one-object-out: a logistic regression on plan's ranking terms (the terms plan's score
  weighs) fitted on all objects but one (planned and perturbed grasps, each object weighted
  equally), its log-odds (intercept included) used as the score on the held-out object: the AUC
  there and the share held among that object's top 10 planned grasps re-ranked by it, all of
  them and those plan proposes (held-out probability >= plan's --min-hold); the pairs for which
  plan would propose nothing; the calibration of the held-out probability; the weights fitted
  on all objects, normalised, are what plan's defaults are set to (docs/plan.md), and the
  intercept fitted with the default weights is plan's p_hold intercept;
- the share held among plan's top 10 when the grasps were planned, per object.

Nothing here is tuned to one object: every figure is pooled over objects or held out by object.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
REAL = REPO.parent / "shared" / "objects-real"


def _core_defaults() -> tuple[float, float, dict[str, float]]:
    from graspy import _core

    table = _core.core_defaults()
    return float(table["min_hold"]), float(table["hold_intercept"]), dict(_core.default_weights())


#: plan's --min-hold, the intercept of its p_hold and its default weights (the core's).
MIN_HOLD, HOLD_INTERCEPT, DEFAULT_WEIGHTS = _core_defaults()

#: Scores compared (name, sign: +1 when higher should mean held).
FEATURES = [
    ("score", +1),
    ("force_closure", +1),
    ("epsilon", +1),
    ("com_distance", -1),
    ("axis_alignment", -1),
    ("margin", +1),
    ("concavity", +1),
    ("balance", +1),
    ("pad_offset", -1),
    ("contact_patch", +1),
    ("edge_contacts", -1),
    ("depth", +1),
    ("load_ratio", -1),
    ("squeeze_angle", -1),
    ("probability_force_closure", +1),
    ("mean_epsilon", +1),
    ("epsilon_p10", +1),
]


def object_paths(which: str) -> list[Path]:
    shipped = sorted((REPO / "objects").glob("*.obj"))
    real = sorted(p for p in REAL.glob("*") if p.suffix in (".obj", ".ply", ".stl")) if REAL.is_dir() else []
    if which == "all":
        return shipped + real
    if which == "shipped":
        return shipped
    if which == "real":
        return real
    named = {p.name: p for p in shipped + real} | {p.stem: p for p in shipped + real}
    return [named[n] for n in which.split(",")]


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def perturb(pose: np.ndarray, rng: np.random.Generator, sigma_t: float, sigma_r: float) -> np.ndarray:
    out = np.array(pose, float)
    out[:3, :3] = rotation(rng.normal(size=3), rng.normal(0.0, sigma_r)) @ out[:3, :3]
    out[:3, 3] = out[:3, 3] + rng.normal(0.0, sigma_t, size=3)
    return out


def collect(path: Path, hand_name: str, args: argparse.Namespace) -> dict:
    import graspy
    from graspy.simulate import SimOptions, simulate

    mesh = graspy.load_mesh(str(path))
    hand = graspy.load_hand(hand_name)
    planned = graspy.plan(mesh, hand=hand, options=graspy.PlanOptions(samples=args.samples, top=0, seed=args.seed, min_hold=0.0))
    grasps = [g for g in planned["grasps"] if not g["press"]]
    rng = np.random.default_rng(args.seed)
    top = list(range(min(10, len(grasps))))
    rest = list(range(len(top), len(grasps)))
    picked = top + sorted(rng.choice(rest, size=min(len(rest), max(0, args.planned - len(top))), replace=False).tolist())
    records = []
    for i in picked:
        g = grasps[i]
        records.append(
            {"kind": "planned", "plan_rank": i, "pose": g["T_object_gripper"], "width": g["width"], "spread": g["finger_spread"]}
        )
    for _ in range(args.perturbed if grasps else 0):
        g = grasps[int(rng.integers(len(grasps)))]
        pose = perturb(np.asarray(g["T_object_gripper"]), rng, 0.005, math.radians(6.0))
        records.append({"kind": "perturbed", "plan_rank": -1, "pose": pose.tolist(), "width": g["width"], "spread": g["finger_spread"]})
    if not records:
        return {"object": path.name, "hand": hand_name, "grasps": [], "feasible": 0}
    started = time.process_time()
    t0 = time.perf_counter()
    sims = simulate(
        [{"pose": x["pose"], "width": x["width"], "finger_spread": x["spread"]} for x in records],
        mesh,
        hand,
        SimOptions(workers=args.workers, mu=planned["scoring"]["mu"]),
    )
    wall = time.perf_counter() - t0
    for x, s in zip(records, sims):
        x["held"] = bool(s["held"]) if s else False
        x["reason"] = s.get("reason") if s else "no_pose"
    result = {
        "object": path.name,
        "hand": hand_name,
        "feasible": len(grasps),
        "grasps": records,
        "sim_wall_s": wall,
        "sim_cpu_parent_s": time.process_time() - started,
        "scoring": planned["scoring"],
    }
    rescore(result, path, args)
    return result


def rescore(result: dict, path: Path, args: argparse.Namespace) -> None:
    """Scores every kept grasp of `result` with the core's current closing model and scores (the
    simulated outcomes stay): a change to a score is measured without simulating again."""
    import graspy
    from graspy import _core

    records = result["grasps"]
    if not records:
        return
    mesh = graspy.load_mesh(str(path))
    hand = graspy.load_hand(result["hand"])
    analysis = graspy.analyze(mesh)
    r = float(_core.torque_radius(mesh._core, [float(c) for c in analysis.center_of_mass]))
    planned = {"scoring": result["scoring"]}
    scored = _core.score_poses(
        mesh._core,
        hand.core,
        np.ascontiguousarray([np.asarray(x["pose"]).reshape(16) for x in records]),
        np.array([x["width"] for x in records], float),
        np.array([x["spread"] for x in records], float),
        center=[float(c) for c in analysis.center_of_mass],
        principal_axes=np.ascontiguousarray(analysis.principal_axes),
        torque_radius=r,
        mu=planned["scoring"]["mu"],
        cone_edges=planned["scoring"]["cone_edges"],
        torsion=planned["scoring"]["torsion"],
        mass=float(analysis.mass),
    )
    robust = _core.robust_quality(
        mesh._core,
        hand.core,
        np.ascontiguousarray([np.asarray(x["pose"]).reshape(16) for x in records]),
        np.array([x["width"] for x in records], float),
        np.array([x["spread"] for x in records], float),
        center=[float(c) for c in analysis.center_of_mass],
        torque_radius=r,
        mu=planned["scoring"]["mu"],
        cone_edges=planned["scoring"]["cone_edges"],
        torsion=planned["scoring"]["torsion"],
        samples=args.robust_samples,
        seed=args.seed,
    )
    scored = {**scored, **robust}
    names = list(scored["term_names"])
    for k, x in enumerate(records):
        x["closed"] = bool(scored["closed"][k])
        x["open_collision"] = bool(scored["open_collision"][k])
        x["scores"] = {name: float(scored[name][k]) for name, _ in FEATURES}
        x["terms"] = dict(zip(names, (float(v) for v in scored["terms"][k])))
    result["term_names"] = names


def auc(scores: np.ndarray, labels: np.ndarray) -> float:
    """ROC AUC by the rank statistic (ties count half); NaN with one class."""
    pos, neg = scores[labels], scores[~labels]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    order = np.argsort(np.concatenate([pos, neg]), kind="mergesort")
    ranks = np.empty(len(order))
    values = np.concatenate([pos, neg])[order]
    # average ranks for ties
    i = 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and values[j + 1] == values[i]:
            j += 1
        ranks[order[i : j + 1]] = 0.5 * (i + j) + 1
        i = j + 1
    return float((ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def fit_logistic(x: np.ndarray, y: np.ndarray, w: np.ndarray, l2: float = 1e-2, iterations: int = 200) -> np.ndarray:
    """Weighted, L2-regularised logistic regression by Newton's method: coefficients (intercept
    last) on standardised-free inputs (the ranking terms are already about 0-1)."""
    a = np.hstack([x, np.ones((len(x), 1))])
    beta = np.zeros(a.shape[1])
    reg = l2 * np.eye(a.shape[1])
    reg[-1, -1] = 0.0
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-(a @ beta)))
        grad = a.T @ (w * (p - y)) + reg @ beta
        hess = (a * (w * p * (1 - p))[:, None]).T @ a + reg
        step = np.linalg.solve(hess, grad)
        beta -= step
        if np.abs(step).max() < 1e-10:
            break
    return beta


def fit_nonnegative(x: np.ndarray, y: np.ndarray, w: np.ndarray) -> np.ndarray:
    """fit_logistic with every term's weight >= 0 (each term is oriented so that more should mean
    held): terms whose weight comes out negative are dropped and the rest refitted, until none
    is negative (an active-set method). A negative weight on a physical term is the data's
    confounding of objects, not physics, and would not carry over to other objects."""
    active = list(range(x.shape[1]))
    while True:
        beta = fit_logistic(x[:, active], y, w)
        negative = [k for k, b in zip(active, beta[:-1]) if b < 0]
        if not negative:
            full = np.zeros(x.shape[1] + 1)
            full[active] = beta[:-1]
            full[-1] = beta[-1]
            return full
        worst = min(negative, key=lambda k: beta[active.index(k)])
        active.remove(worst)


def analyse(results: list[dict], out: dict) -> None:
    rows = [(res["object"], res["hand"], g) for res in results for g in res["grasps"] if g["closed"] and not g["open_collision"]]
    if not rows:
        print("no grasps")
        return
    names = results[[i for i, r in enumerate(results) if r.get("term_names")][0]]["term_names"]
    groups = sorted({(o, h) for o, h, _ in rows})
    held = np.array([g["held"] for _, _, g in rows])
    total = sum(len(r["grasps"]) for r in results)
    collisions = sum(1 for r in results for g in r["grasps"] if g["open_collision"])
    missed = sum(1 for r in results for g in r["grasps"] if not g["closed"])
    print(
        f"\n{len(rows)} grasps scored and simulated ({total} kept; {collisions} open-hand collisions, {missed} closed on nothing left out) over {len(groups)} object-hand pairs; held {held.mean():.1%}"
    )
    reasons: dict[str, int] = {}
    for _, _, g in rows:
        reasons[str(g["reason"])] = reasons.get(str(g["reason"]), 0) + 1
    print("outcomes:", ", ".join(f"{k} {v}" for k, v in sorted(reasons.items())))
    # AUC of every score, pooled and per object-hand (both outcomes present).
    print(f"\n{'score':16s} {'pooled AUC':>10s} {'per object: median':>19s} {'min':>6s} {'max':>6s} {'n':>4s}")
    table = {}
    for name, sign in FEATURES:
        v = np.array([sign * g["scores"][name] for _, _, g in rows])
        v = np.where(np.isfinite(v), v, -np.inf)
        pooled = auc(v, held)
        per = []
        for o, h in groups:
            mask = np.array([(oo, hh) == (o, h) for oo, hh, _ in rows])
            a = auc(v[mask], held[mask])
            if math.isfinite(a):
                per.append(a)
        table[name] = {"pooled": pooled, "per_object_median": float(np.median(per)) if per else None, "n_objects": len(per)}
        print(
            f"{name:16s} {pooled:10.3f} {np.median(per) if per else float('nan'):19.3f} {min(per, default=float('nan')):6.3f} {max(per, default=float('nan')):6.3f} {len(per):4d}"
        )
    out["auc"] = table
    # Top 10 of plan's current ranking.
    top_share = []
    for o, h in groups:
        planned = [g for oo, hh, g in rows if (oo, hh) == (o, h) and g["kind"] == "planned" and g["plan_rank"] < 10]
        if planned:
            top_share.append((o, h, sum(g["held"] for g in planned), len(planned)))
    # Leave one object out: fit on the other objects (their grasps weighted so that each object
    # counts equally), score the held-out one.
    x_all = np.array([[g["terms"][n] for n in names] for _, _, g in rows])
    objects = sorted({o for o, _, _ in rows})
    obj_of = np.array([o for o, _, _ in rows])
    weight = np.zeros(len(rows))
    for o, h in groups:
        mask = np.array([(oo, hh) == (o, h) for oo, hh, _ in rows])
        weight[mask] = 1.0 / mask.sum()
    # The held-out prediction is the whole logistic model fitted on the other objects, its
    # intercept included: the log-odds b + w . x, whose probability plan's --min-hold thresholds.
    loo_pred = np.full(len(rows), np.nan)
    for o in objects:
        train = obj_of != o
        beta = fit_nonnegative(x_all[train], held[train].astype(float), weight[train] * train.sum() / weight[train].sum())
        loo_pred[~train] = x_all[~train] @ beta[:-1] + beta[-1]
    loo_p = 1.0 / (1.0 + np.exp(-loo_pred))
    pooled_loo = auc(loo_pred, held)
    per_loo, loo_top, loo_top_all, proposes_none = [], [], [], []
    for o, h in groups:
        mask = np.array([(oo, hh) == (o, h) for oo, hh, _ in rows])
        a = auc(loo_pred[mask], held[mask])
        if math.isfinite(a):
            per_loo.append(a)
        idx = [k for k in np.flatnonzero(mask) if rows[k][2]["kind"] == "planned"]
        idx.sort(key=lambda k: -loo_pred[k])
        if idx:
            best = idx[:10]
            loo_top_all.append((o, h, int(sum(rows[k][2]["held"] for k in best)), len(best)))
        # What plan proposes: the grasps at least MIN_HOLD likely to hold, best first.
        likely = [k for k in idx if loo_p[k] >= MIN_HOLD]
        if likely:
            best = likely[:10]
            loo_top.append((o, h, int(sum(rows[k][2]["held"] for k in best)), len(best)))
        elif idx:
            proposes_none.append((o, h, float(np.mean(held[mask])), float(loo_p[idx[0]])))
    beta_all = fit_nonnegative(x_all, held.astype(float), weight * len(rows) / weight.sum())
    print(f"\nleave-one-object-out logistic regression (weights >= 0) on plan's ranking terms ({', '.join(names)}):")
    print(
        f"  pooled AUC {pooled_loo:.3f}; per object median {np.median(per_loo):.3f} (min {min(per_loo):.3f}, max {max(per_loo):.3f}, {len(per_loo)} with both outcomes)"
    )
    print(
        "  weights fitted on all objects: "
        + ", ".join(f"{n}={b:.3f}" for n, b in zip(names, beta_all[:-1]))
        + f" (intercept {beta_all[-1]:.3f})"
    )
    print(f"\n{'object':30s} {'hand':8s} {'n':>4s} {'held':>5s}  {'plan top10':>10s}  {'LOO top10':>9s}")
    cur = {(o, h): (k, n) for o, h, k, n in top_share}
    loo = {(o, h): (k, n) for o, h, k, n in loo_top_all}
    for o, h in groups:
        n = sum(1 for oo, hh, _ in rows if (oo, hh) == (o, h))
        hh_ = np.mean([g["held"] for oo, hh, g in rows if (oo, hh) == (o, h)])
        c = cur.get((o, h))
        lt = loo.get((o, h))
        print(f"{o:30s} {h:8s} {n:4d} {hh_:5.0%}  {(f'{c[0]}/{c[1]}' if c else '-'):>10s}  {(f'{lt[0]}/{lt[1]}' if lt else '-'):>9s}")
    cur_mean = np.mean([k / n for _, _, k, n in top_share]) if top_share else float("nan")
    loo_all_mean = np.mean([k / n for _, _, k, n in loo_top_all]) if loo_top_all else float("nan")
    loo_mean = np.mean([k / n for _, _, k, n in loo_top]) if loo_top else float("nan")
    print(f"\nmean share held in the top 10: plan's score when planned {cur_mean:.1%}; leave-one-object-out score {loo_all_mean:.1%}")
    print(
        f"what plan proposes (held-out p_hold >= {MIN_HOLD:g}, best first): {loo_mean:.1%} held among the top 10 over the "
        f"{len(loo_top)} pairs with a proposal; none proposed for {len(proposes_none)}:"
    )
    for o, h, share, best in proposes_none:
        print(f"  {o} with {h}: {share:.0%} of all its sampled grasps held; best held-out p_hold {best:.2f}")
    print("\ncalibration of the held-out p_hold (share held per bin):")
    calibration = []
    for lo in np.arange(0.0, 1.0, 0.1):
        m = (loo_p >= lo) & (loo_p < lo + 0.1 if lo < 0.85 else loo_p <= 1.0)
        if m.any():
            calibration.append({"from": float(lo), "to": float(lo + 0.1), "n": int(m.sum()), "held": float(held[m].mean())})
            print(f"  {lo:.1f}-{lo + 0.1:.1f}: {int(m.sum()):5d} grasps, {held[m].mean():.1%} held")
    # The intercept of the default weights (plan's p_hold): the weights held fixed, the
    # intercept alone fitted, each pair counted equally.
    w_default = np.array([DEFAULT_WEIGHTS[n] for n in names])
    s_default = x_all @ w_default
    ww = weight * len(rows) / weight.sum()
    b0 = 0.0
    for _ in range(100):
        p0 = 1.0 / (1.0 + np.exp(-(s_default + b0)))
        b0 += float((ww * (held - p0)).sum() / max((ww * p0 * (1 - p0)).sum(), 1e-12))
    print(f"\nintercept of the default weights: {b0:.3f} (plan's p_hold uses {HOLD_INTERCEPT:g})")
    out["loo"] = {
        "pooled_auc": pooled_loo,
        "per_object_median": float(np.median(per_loo)),
        "per_object_min": float(min(per_loo)),
        "top10_mean_all_planned": loo_all_mean,
        "top10_mean": loo_mean,
        "pairs_with_a_proposal": len(loo_top),
        "proposes_none": [{"object": o, "hand": h, "held_share": sh, "best_p_hold": bp} for o, h, sh, bp in proposes_none],
        "calibration": calibration,
    }
    out["default_weights_intercept"] = b0
    out["current_top10_mean"] = cur_mean
    out["weights_all"] = dict(zip(names, beta_all[:-1].tolist())) | {"intercept": float(beta_all[-1])}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", default="all")
    parser.add_argument("--hands", default="panda,generic")
    parser.add_argument("--planned", type=int, default=120)
    parser.add_argument("--perturbed", type=int, default=120)
    parser.add_argument("--samples", type=int, default=1500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robust-samples", type=int, default=32)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=HERE / "out" / "sim")
    parser.add_argument("--analyze-only", action="store_true")
    parser.add_argument("--rescore", action="store_true", help="score the cached grasps again with the current core (no simulation)")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    results = []
    for path in object_paths(args.objects):
        for hand in args.hands.split(","):
            cache = args.out / f"{path.stem}.{hand}.s{args.seed}.json"
            if cache.exists():
                cached = json.loads(cache.read_text())
                if args.rescore and cached["grasps"]:
                    rescore(cached, path, args)
                    cache.write_text(json.dumps(cached))
                results.append(cached)
                continue
            if args.analyze_only:
                continue
            t0 = time.perf_counter()
            try:
                res = collect(path, hand, args)
            except Exception as error:  # a mesh the simulator cannot take is reported, not fatal
                print(f"{path.name} {hand}: skipped: {error}", file=sys.stderr)
                continue
            cache.write_text(json.dumps(res))
            results.append(res)
            n = len(res["grasps"])
            held = sum(g["held"] for g in res["grasps"])
            per = res.get("sim_wall_s", 0.0) / max(n, 1) * args.workers
            print(
                f"{path.name:30s} {hand:8s} {n:4d} grasps, {held:4d} held, {time.perf_counter() - t0:6.1f} s ({per * 1e3:.0f} ms CPU per grasp)",
                flush=True,
            )
    out: dict = {}
    analyse(results, out)
    if args.json:
        args.json.write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
