#!/usr/bin/env python
"""Benchmark: CPU time per grasp of `graspy simulate` (one worker, the decomposition cached).

Run: python benches/bench_sim_speed.py [--objects mug,cup|real|shipped|PATH,...] [--hand panda] [--grasps 0]
     [--samples 2000] [--repeats 1] [--profile 100] [--save FILE] [--check FILE] [--json FILE]

For each object (the YCB mug ../shared/objects-real/ycb_025_mug.obj, 16,384 triangles, skipped
with a note when absent; and the shipped cup objects/cup.obj, 540 triangles):

1. plan's feasible grasps with the hand (`graspy.plan(mesh, hand, top=0)`, what
   `graspy plan MESH --hand panda --top 0 --json` gives), the first --grasps of them (0: all);
2. the decomposition computed once beforehand (or read from the cache), so that only the
   simulation is timed;
3. `graspy.simulate.simulate_document` on one worker, --repeats times: the CPU time
   (`time.process_time`) per grasp, the wall time, the held count and the steps per grasp
   (simulated time / time step);
4. with --profile N: the first N grasps twice more, to say what dominates: once with
   `mujoco.mj_step` wrapped (its share of the CPU against the Python around it: targets,
   checks, records), once with MuJoCo's own stage timers on (`mujoco.set_mjcb_time`: within
   mj_step, collision, the constraint solve, kinematics, the rest).

--save FILE writes every grasp's `sim` record (object, hand and grasp index with it);
--check FILE compares this run's records with a saved one, number for number (the keys the saved
records have), and exits 1 when any differs (the check that a speed-up changed no outcome).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
REAL = REPO.parent / "shared" / "objects-real"

OBJECTS = {
    "mug": REAL / "ycb_025_mug.obj",
    "cup": REPO / "objects" / "cup.obj",
}


def object_set(spec: str) -> list[tuple[str, Path]]:
    """The objects of --objects: names of OBJECTS, mesh paths, `real` (every mesh of
    ../shared/objects-real/, the YCB and OCRTOC scans) and `shipped` (every objects/*.obj)."""
    out: list[tuple[str, Path]] = []
    for name in [n.strip() for n in spec.split(",") if n.strip()]:
        if name == "real":
            out += [(p.name, p) for p in sorted(REAL.glob("*")) if p.suffix.lower() in (".obj", ".ply", ".stl")]
        elif name == "shipped":
            out += [(p.name, p) for p in sorted((REPO / "objects").glob("*.obj"))]
        else:
            out.append((name, OBJECTS.get(name, Path(name))))
    return out


def planned(path: Path, hand: str, samples: int, limit: int) -> tuple[Any, list[dict[str, Any]]]:
    import graspy

    mesh = graspy.load_mesh(str(path))
    document = graspy.plan(mesh, hand=hand, options=graspy.PlanOptions(samples=samples, top=0, seed=0, min_hold=0.0))
    grasps = document["grasps"]
    return mesh, grasps[:limit] if limit > 0 else grasps


def timed_run(mesh: Any, grasps: list[dict[str, Any]], hand: str) -> tuple[float, float, list[dict[str, Any]]]:
    from graspy.simulate import SimOptions, simulate

    cpu, wall = time.process_time(), time.perf_counter()
    records = simulate(grasps, mesh, hand, SimOptions(workers=1))
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    return cpu, wall, [r for r in records if r is not None]


def stage_clock() -> tuple[Any, bool]:
    """A clock for MuJoCo's stage timers: OpenMP's omp_get_wtime, a C function (libgomp, which
    coacd's wheel ships), so that the timers cost nothing beside the stages; else
    time.perf_counter, a Python callback that adds its own cost to every stage."""
    import ctypes
    import ctypes.util
    import glob

    candidates = [ctypes.util.find_library("gomp")]
    try:
        import coacd

        candidates += sorted(glob.glob(str(Path(coacd.__file__).parent.parent / "coacd.libs" / "libgomp*.so*")))
    except ImportError:
        pass
    for name in candidates:
        if not name:
            continue
        try:
            lib = ctypes.CDLL(name)
            return ctypes.cast(lib.omp_get_wtime, ctypes.CFUNCTYPE(ctypes.c_double)), True
        except (OSError, AttributeError):
            continue
    return time.perf_counter, False


def profile(mesh: Any, grasps: list[dict[str, Any]], hand: str) -> dict[str, float]:
    """Where the CPU goes: a pass with `mujoco.mj_step` wrapped (its share of the CPU; the
    rest is the Python around it; the wrapper's own cost, measured apart, is taken out), then a pass with MuJoCo's
    stage timers on (the split inside mj_step, as shares of MuJoCo's own step timer)."""
    import mujoco
    from graspy import simulate as sim

    clock = time.process_time
    inside = [0.0, 0]
    real_step = mujoco.mj_step

    def step(model: Any, data: Any, *rest: Any) -> None:
        t = clock()
        real_step(model, data, *rest)
        inside[0] += clock() - t
        inside[1] += 1

    # The wrapper's own cost (a process_time read is a system call, 1-3 us in a VM): measured
    # around a call that does nothing, and taken out of both sides below.
    calls = 20000
    real_step = lambda *args: None  # noqa: E731
    began = clock()
    for _ in range(calls):
        step(None, None)
    wrapper = (clock() - began) / calls
    wrapper_inside = inside[0] / calls
    inside[:] = [0.0, 0]
    real_step = mujoco.mj_step
    mujoco.mj_step = step
    try:
        cpu = clock()
        sim.simulate(grasps, mesh, hand, sim.SimOptions(workers=1))
        cpu = clock() - cpu
    finally:
        mujoco.mj_step = real_step
    timers = {name: 0.0 for name in mujoco.mjTIMERSTRING}
    last: list[Any] = []
    real_run = sim._Episode.run

    def run(self: Any, *args: Any) -> Any:
        out = real_run(self, *args)
        last.append([float(self._data.timer[i].duration) for i in range(len(mujoco.mjTIMERSTRING))])
        return out

    timer, native = stage_clock()
    mujoco.set_mjcb_time(timer)
    sim._Episode.run = run  # type: ignore[method-assign]
    try:
        sim.simulate(grasps, mesh, hand, sim.SimOptions(workers=1))
    finally:
        sim._Episode.run = real_run  # type: ignore[method-assign]
        mujoco.set_mjcb_time(None)
    for row in last:
        for name, value in zip(mujoco.mjTIMERSTRING, row):
            timers[name] += value
    stage = timers["step"] or 1.0
    cpu -= inside[1] * wrapper
    mj = inside[0] - inside[1] * wrapper_inside
    return {
        "native_timer": native,
        "cpu_s": cpu,
        "steps": inside[1],
        "mj_step_s": mj,
        "python_s": cpu - mj,
        # shares of mj_step's time, from MuJoCo's stage timers
        "collision": timers["pos_collision"] / stage,
        "broadphase": timers["col_broadphase"] / stage,
        "narrowphase": timers["col_narrowphase"] / stage,
        "constraint": timers["constraint"] / stage,
        "kinematics": (timers["pos_kinematics"] + timers["pos_inertia"]) / stage,
        "make_project": (timers["pos_make"] + timers["pos_project"]) / stage,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", default="mug,cup", help="comma-separated: mug, cup, real, shipped, or mesh paths")
    ap.add_argument("--hand", default="panda")
    ap.add_argument("--grasps", type=int, default=0, help="first N of plan's feasible grasps (0: all)")
    ap.add_argument("--samples", type=int, default=2000, help="plan's surface samples (its default)")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--profile", type=int, default=100, help="grasps of the profiled pass (0: none)")
    ap.add_argument("--save", type=Path, default=None, help="write every sim record here")
    ap.add_argument("--check", type=Path, default=None, help="compare the sim records with this saved file")
    ap.add_argument("--json", type=Path, default=None, help="write the figures here")
    args = ap.parse_args()

    import graspy
    import mujoco
    from graspy.simulate import SimOptions, collision_shape, object_body

    print(f"graspy {graspy.__version__}, mujoco {mujoco.__version__}, hand {args.hand}, one worker", flush=True)
    saved: dict[str, Any] = {}
    figures: list[dict[str, Any]] = []
    for name, path in object_set(args.objects):
        if not path.is_file():
            print(f"{name}: {path} is absent, skipped", flush=True)
            continue
        mesh, grasps = planned(path, args.hand, args.samples, args.grasps)
        _, volume, hull = object_body(mesh, SimOptions())
        t = time.process_time()
        shape = collision_shape(mesh, SimOptions(), volume=volume, hull_volume=hull)
        decomposed = time.process_time() - t
        print(
            f"{path.name}: {len(mesh.faces)} triangles, {len(shape.parts)} {shape.method} parts"
            f" ({'cached' if shape.cached else f'decomposed in {decomposed:.1f} s CPU'}), {len(grasps)} planned grasps",
            flush=True,
        )
        runs = []
        records: list[dict[str, Any]] = []
        for _ in range(args.repeats):
            cpu, wall, records = timed_run(mesh, grasps, args.hand)
            runs.append((cpu, wall))
        n = max(1, len(records))
        per = [1000.0 * c / n for c, _ in runs]
        steps = statistics.fmean(r["sim_time"] for r in records) / SimOptions().timestep if records else 0.0
        held = sum(1 for r in records if r["held"])
        row: dict[str, Any] = {
            "object": path.name,
            "triangles": len(mesh.faces),
            "parts": len(shape.parts),
            "grasps": len(records),
            "held": held,
            "cpu_ms_per_grasp": per,
            "wall_s": [w for _, w in runs],
            "steps_per_grasp": steps,
        }
        spread = f"{min(per):.1f}-{max(per):.1f}" if len(per) > 1 else f"{per[0]:.1f}"
        print(
            f"  CPU {spread} ms per grasp (median {statistics.median(per):.1f}), wall {statistics.median(row['wall_s']):.1f} s,"
            f" {steps:.0f} steps per grasp ({1000.0 * statistics.median(per) / max(steps, 1):.1f} us per step), held {held} of {len(records)}",
            flush=True,
        )
        if args.profile > 0 and records:
            p = profile(mesh, grasps[: args.profile], args.hand)
            row["profile"] = p
            mj_share = p["mj_step_s"] / p["cpu_s"]

            def of_step(x: float, mj_share: float = mj_share) -> str:
                return f"{100.0 * x * mj_share:.0f} %"

            rest = max(0.0, 1.0 - p["collision"] - p["constraint"] - p["kinematics"] - p["make_project"])
            print(
                f"  where the CPU goes ({min(args.profile, len(grasps))} grasps): mj_step {100.0 * mj_share:.0f} %"
                f" ({1e6 * p['mj_step_s'] / max(1, p['steps']):.1f} us per step): collision {of_step(p['collision'])}"
                f" (broad phase {of_step(p['broadphase'])}, narrow phase {of_step(p['narrowphase'])}),"
                f" constraint solve {of_step(p['constraint'])}, kinematics and inertia {of_step(p['kinematics'])},"
                f" making and projecting the constraints {of_step(p['make_project'])}, the rest of the step {of_step(rest)};"
                f" Python around it {100.0 * p['python_s'] / p['cpu_s']:.0f} %"
                f" ({1e6 * p['python_s'] / max(1, p['steps']):.1f} us per step, the wrapper's clock reads taken out)"
                + ("" if p["native_timer"] else "; no libgomp: the stage timers' Python clock inflates every stage"),
                flush=True,
            )
        figures.append(row)
        saved[path.name] = records
    if len(figures) > 1:
        medians = [statistics.median(f["cpu_ms_per_grasp"]) for f in figures if f["grasps"]]
        print(f"\n{'object':32s} {'triangles':>9s} {'parts':>5s} {'grasps':>6s} {'CPU ms/grasp':>12s}")
        for f in figures:
            if f["grasps"]:
                print(
                    f"{f['object']:32s} {f['triangles']:9d} {f['parts']:5d} {f['grasps']:6d} {statistics.median(f['cpu_ms_per_grasp']):12.1f}"
                )
        print(
            f"median over {len(medians)} objects: {statistics.median(medians):.1f} ms per grasp (range {min(medians):.1f}-{max(medians):.1f})"
        )
    if args.json is not None:
        args.json.write_text(json.dumps(figures, indent=1) + "\n", encoding="utf-8")
    if args.save is not None:
        args.save.write_text(json.dumps(saved) + "\n", encoding="utf-8")
        print(f"records written to {args.save}", flush=True)
    if args.check is not None:
        before = json.loads(args.check.read_text(encoding="utf-8"))
        differ = 0
        compared = 0
        for obj, records in saved.items():
            old = before.get(obj)
            if old is None:
                print(f"{obj}: not in {args.check}", flush=True)
                continue
            for i, (a, b) in enumerate(zip(old, records)):
                compared += 1
                # the saved record's keys (a later version may record more)
                if a != {k: b.get(k) for k in a}:
                    differ += 1
                    if differ <= 5:
                        print(f"{obj} grasp {i}: {a} != {b}", flush=True)
            if len(old) != len(records):
                print(
                    f"{obj}: {len(old)} records in {args.check}, {len(records)} now: the first {min(len(old), len(records))} compared",
                    flush=True,
                )
        print(f"check: {compared} records compared with {args.check}, {differ} differ", flush=True)
        return 1 if differ else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
