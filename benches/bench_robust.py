#!/usr/bin/env python
"""Benchmark: the robust quality's cost per grasp (Dex-Net 2.0's robust Ferrari-Canny, in the core).

Run: python benches/bench_robust.py [--object PATH] [--hand panda] [--grasps 100] [--samples 100]
     [--repeats 3] [--json FILE]

The object is the YCB mug of ../shared/objects-real/ (16,384 triangles) when present, else the
shipped cup. Its first --grasps feasible planned grasps (`graspy.plan(mesh, hand, top=0)`) are
given to:

1. **graspy**: `_core.robust_quality` with --samples samples per grasp and graspy's default
   noise (3 mm, 3 degrees, sigma_mu 0.1, 2 mm on the centre of mass): each sample re-closes the
   hand with the one closing model and computes epsilon; grasps in parallel on the core's
   thread pool. Also with the pose noise alone (friction and centre-of-mass noise 0), for the
   comparison below.
2. **the reference**: the same Monte Carlo over the pose alone, driven from Python as a user
   without the batch API would write it: for each grasp, --samples poses perturbed with numpy
   and scipy (the same distributions: a rotation vector N(0, sigma_r^2 I) about the gripper's
   origin, a translation N(0, sigma_t^2 I)), closed and scored by one `_core.score_poses` call
   per grasp. Friction and centre-of-mass noise cannot be passed per sample there.

Printed: the time per grasp and per sample of each, their ratio, and the agreement of the
probability of force closure under pose noise (the mean over grasps, which two independent
Monte Carlo runs must match to within their sampling error) and of the nominal epsilon.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
MUG = REPO.parent / "shared" / "objects-real" / "ycb_025_mug.obj"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", type=Path, default=MUG if MUG.exists() else REPO / "objects" / "cup.obj")
    parser.add_argument("--hand", default="panda")
    parser.add_argument("--grasps", type=int, default=100)
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    import graspy
    from graspy import _core

    mesh = graspy.load_mesh(str(args.object))
    hand = graspy.load_hand(args.hand)
    analysis = graspy.analyze(mesh)
    planned = graspy.plan(mesh, hand=args.hand, options=graspy.PlanOptions(top=0, min_hold=0.0))
    grasps = planned["grasps"][: args.grasps]
    scoring = planned["scoring"]
    n = len(grasps)
    print(f"object : {args.object.name}, {len(mesh.faces):,} triangles; hand {args.hand}; {n} planned grasps, {args.samples} samples each")
    poses = np.ascontiguousarray([np.asarray(g["T_object_gripper"], float).reshape(16) for g in grasps])
    openings = np.array([graspy.grasps.grasp_opening(g, hand.max_opening) for g in grasps], float)
    spreads = np.array([float(g.get("finger_spread", 0.0)) for g in grasps], float)
    center = [float(c) for c in analysis.center_of_mass]
    common = dict(
        center=center, torque_radius=float(scoring["torque_radius"]), mu=float(scoring["mu"]), cone_edges=int(scoring["cone_edges"])
    )
    defaults = _core.robust_defaults()
    sigma_t, sigma_r = float(defaults["translation"]), float(defaults["rotation"])

    def core(friction: float, com: float) -> tuple[float, dict]:
        start = time.perf_counter()
        out = _core.robust_quality(
            mesh._core,
            hand.core,
            poses,
            openings,
            spreads,
            torsion=float(scoring["torsion"]),
            samples=args.samples,
            translation=sigma_t,
            rotation=sigma_r,
            friction=friction,
            center_of_mass=com,
            seed=0,
            **common,
        )
        return time.perf_counter() - start, out

    full = [core(float(defaults["friction"]), float(defaults["center_of_mass"])) for _ in range(args.repeats)]
    pose_only = [core(0.0, 0.0) for _ in range(args.repeats)]
    t_full = statistics.median(t for t, _ in full)
    t_pose = statistics.median(t for t, _ in pose_only)

    rng = np.random.default_rng(0)

    def reference() -> tuple[float, np.ndarray, np.ndarray]:
        start = time.perf_counter()
        p_fc = np.zeros(n)
        nominal = np.zeros(n)
        for i in range(n):
            pose = poses[i].reshape(4, 4)
            rot = Rotation.from_rotvec(rng.normal(0.0, sigma_r, (args.samples, 3))).as_matrix()
            shift = rng.normal(0.0, sigma_t, (args.samples, 3))
            moved = np.tile(np.eye(4), (args.samples + 1, 1, 1))
            moved[0] = pose
            # Rotate about the gripper's origin o, then translate: [R R_g, R (p - o) + o + t].
            o = pose[:3, 3]
            moved[1:, :3, :3] = rot @ pose[:3, :3]
            moved[1:, :3, 3] = o + shift
            out = _core.score_poses(
                mesh._core,
                hand.core,
                np.ascontiguousarray(moved.reshape(-1, 16)),
                np.full(args.samples + 1, openings[i]),
                np.full(args.samples + 1, spreads[i]),
                principal_axes=np.ascontiguousarray(analysis.principal_axes),
                torsion=float(scoring["torsion"]),
                mass=float(analysis.mass),
                **common,
            )
            # A sample whose open hand overlaps the object, or that closes on nothing, is not in
            # force closure (as in the core).
            fc = np.nan_to_num(out["force_closure"][1:], nan=0.0) * (~out["open_collision"][1:])
            p_fc[i] = float(np.mean(fc > 0.5))
            nominal[i] = float(np.nan_to_num(out["epsilon"][0]))
        return time.perf_counter() - start, p_fc, nominal

    ref_runs = [reference() for _ in range(max(1, args.repeats - 1))]
    t_ref = statistics.median(t for t, _, _ in ref_runs)
    _, ref_pfc, ref_nominal = ref_runs[0]
    core_pfc = pose_only[0][1]["probability_force_closure"]
    still = _core.robust_quality(
        mesh._core,
        hand.core,
        poses,
        openings,
        spreads,
        torsion=float(scoring["torsion"]),
        samples=1,
        translation=0.0,
        rotation=0.0,
        friction=0.0,
        center_of_mass=0.0,
        **common,
    )["mean_epsilon"]
    per_grasp = lambda t: 1e3 * t / n  # noqa: E731
    print(
        f"graspy robust_quality, default noise : {per_grasp(t_full):7.2f} ms per grasp ({1e6 * t_full / (n * args.samples):.1f} us per sample)"
    )
    print(f"graspy robust_quality, pose noise    : {per_grasp(t_pose):7.2f} ms per grasp")
    print(f"reference (Python loop over grasps)  : {per_grasp(t_ref):7.2f} ms per grasp (pose noise)")
    print(f"ratio reference / graspy (pose noise): {t_ref / t_pose:.1f}x")
    diff = float(np.mean(core_pfc) - np.mean(ref_pfc))
    error = float(np.sqrt(np.mean(core_pfc * (1 - core_pfc)) / (n * args.samples)) * np.sqrt(2))
    print(
        f"mean P(force closure) under pose noise: graspy {np.mean(core_pfc):.3f}, reference {np.mean(ref_pfc):.3f} (difference {diff:+.3f}, sampling error ~{error:.3f})"
    )
    print(f"nominal epsilon, no noise: worst |graspy - score_poses| {np.max(np.abs(still - ref_nominal)):.1e}")
    if args.json is not None:
        record = {
            "object": args.object.name,
            "hand": args.hand,
            "grasps": n,
            "samples": args.samples,
            "ms_per_grasp_default_noise": per_grasp(t_full),
            "ms_per_grasp_pose_noise": per_grasp(t_pose),
            "ms_per_grasp_reference": per_grasp(t_ref),
            "ratio": t_ref / t_pose,
            "p_fc_graspy": float(np.mean(core_pfc)),
            "p_fc_reference": float(np.mean(ref_pfc)),
        }
        args.json.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
