"""Benchmark: the whole `graspy score` command (a subprocess) on random 3-contact grasps on a
5 cm cube, as a JSON document and as JSON Lines, against the numpy + scipy (qhull) reference of
tests/quality_reference.py on a subsample in the same run; peak memory on a JSON Lines file of
1,000,000 grasps; `graspy plan objects/cup.obj ... --json | graspy score -` for 1,000 grasps.
Run: python benches/bench_score.py [--grasps 100000] [--reference 300] [--memory-grasps 1000000]
[--pipeline-grasps 1000] [--repeats 3] [--kernel-grasps 20000] [--json FILE]
(about 15 minutes on the 2-CPU machine of benches/README.md, most of it the million-grasp run).

The grasps: three contacts each, on faces of objects/block.obj (x, y in [-0.025, 0.025], z in
[0, 0.05]) drawn at random (seeded), a uniform point on each face, the face's inward normal:
`{"grasps": [{"contacts": [...], "normals": [...]}]}` or one such grasp per line. Per-grasp
times of the command are its wall time (interpreter start, imports, reading, validation,
scoring, writing) over the grasp count; peak memory is the child's ru_maxrss from os.wait4.
The per-metric kernel costs are `graspy.quality.evaluate` calls in a fresh interpreter on one
thread (RAYON_NUM_THREADS=1) and on all threads.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "tests"))

BLOCK = ROOT / "objects" / "block.obj"
CUP = ROOT / "objects" / "cup.obj"
CENTER = np.array([0.0, 0.0, 0.025])
# GraspIt!'s torque radius of the cube about its centre: the distance to a corner.
RADIUS = float(np.sqrt(3) * 0.025)
#: Face centres' offsets and inward normals of the 5 cm cube.
FACES = [
    (0, +1),
    (0, -1),
    (1, +1),
    (1, -1),
    (2, +1),
    (2, -1),
]


def random_grasps(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3, 3) contacts and inward normals on random faces of the cube."""
    rng = np.random.default_rng(seed)
    face = rng.integers(0, 6, size=(n, 3))
    uv = rng.uniform(-0.025, 0.025, size=(n, 3, 3))
    axis = np.array([f[0] for f in FACES])[face]
    sign = np.array([f[1] for f in FACES], float)[face]
    p = uv.copy()
    p[..., 2] += 0.025  # the cube's centre is at z = 0.025
    idx = np.indices(axis.shape)
    p[idx[0], idx[1], axis] = CENTER[axis] + 0.025 * sign
    nrm = np.zeros_like(p)
    nrm[idx[0], idx[1], axis] = -sign
    return p, nrm


def grasp_line(p: np.ndarray, n: np.ndarray) -> str:
    return json.dumps({"contacts": p.tolist(), "normals": n.tolist()})


def write_json(path: Path, p: np.ndarray, n: np.ndarray) -> None:
    with path.open("w") as f:
        f.write('{"grasps": [\n')
        f.write(",\n".join(grasp_line(p[i], n[i]) for i in range(len(p))))
        f.write("\n]}\n")


def write_jsonl(path: Path, count: int, seed: int, chunk: int = 50_000) -> None:
    """JSON Lines in chunks, so that writing a million grasps takes no memory to speak of."""
    with path.open("w") as f:
        for start in range(0, count, chunk):
            p, n = random_grasps(min(chunk, count - start), seed + start)
            f.write("".join(grasp_line(p[i], n[i]) + "\n" for i in range(len(p))))


def graspy_exe() -> str:
    exe = Path(sys.executable).parent / "graspy"
    return str(exe) if exe.exists() else shutil.which("graspy") or "graspy"


def run_measured(argv: list[str], *, shell: bool = False, stdout: int | None = subprocess.DEVNULL) -> dict:
    """Wall time, peak RSS (MB) and CPU seconds of one child."""
    t = time.perf_counter()
    proc = subprocess.Popen(argv if not shell else argv[0], shell=shell, stdout=stdout, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    stderr = proc.stderr.read().decode() if proc.stderr else ""
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {argv}\n{stderr}")
    return {"seconds": wall, "peak_mb": usage.ru_maxrss / 1024, "cpu": usage.ru_utime + usage.ru_stime}


def kernel_child(n: int, seed: int) -> None:
    """Per-metric costs of the core's batch, in this (fresh) interpreter."""
    from graspy import _core
    from graspy.quality import evaluate

    p, nrm = random_grasps(n, seed)
    common = dict(center=CENTER, torque_radius=RADIUS)
    evaluate(p[:50], nrm[:50], linf=True, **common)  # warm-up

    def timed(**kw: object) -> float:
        t = time.perf_counter()
        evaluate(p, nrm, **common, **kw)
        return (time.perf_counter() - t) / n

    out = {
        "epsilon": timed(volume=False),
        "volume": timed(volume=True),
        "linf": timed(volume=False, linf=True),
    }
    t = time.perf_counter()
    _core.visual_criteria(np.ascontiguousarray(p.reshape(-1, 3)), 3, [float(x) for x in CENTER], np.eye(3))
    out["visual"] = (time.perf_counter() - t) / n
    q = evaluate(p, nrm, linf=True, volume=False, **common)
    out["fc_share"] = float(q.force_closure.mean())
    print(json.dumps(out))


def run_kernel(n: int, seed: int, threads: int | None) -> dict:
    env = dict(os.environ)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    else:
        env.pop("RAYON_NUM_THREADS", None)
    proc = subprocess.run(
        [sys.executable, __file__, "--kernel-child", str(n), str(seed)], capture_output=True, text=True, env=env, check=True
    )
    return json.loads(proc.stdout)


def phases(n: int, seed: int) -> dict:
    """Where the command's time goes, in this interpreter: json.loads, the validation (the core's, on the text read),
    scoring (graspy.score.score_grasps) and writing (graspy.io.dumps), per grasp."""
    from graspy import load_mesh
    from graspy.grasps import GraspSet, _validate
    from graspy.io import dumps
    from graspy.score import score_grasps

    p, nrm = random_grasps(n, seed)
    text = '{"grasps": [' + ",".join(grasp_line(p[i], nrm[i]) for i in range(n)) + "]}"
    mesh = load_mesh(BLOCK)
    out = {}
    t = time.perf_counter()
    data = json.loads(text)
    out["json.loads"] = time.perf_counter() - t
    t = time.perf_counter()
    _validate(data, "bench", text=text)
    out["schema validation"] = time.perf_counter() - t
    t = time.perf_counter()
    scored = score_grasps(GraspSet(document=data, source="bench"), mesh)
    out["scoring (default metrics)"] = time.perf_counter() - t
    t = time.perf_counter()
    dumps(scored)
    out["writing JSON"] = time.perf_counter() - t
    return {k: v / n for k, v in out.items()}


def goal(ok: bool) -> str:
    return "MET" if ok else "NOT MET"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=100_000)
    ap.add_argument("--reference", type=int, default=300, help="grasps timed with the scipy reference")
    ap.add_argument("--memory-grasps", type=int, default=1_000_000, help="JSON Lines grasps of the memory run (0: skip)")
    ap.add_argument("--pipeline-grasps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3, help="runs of the pipeline (median)")
    ap.add_argument("--kernel-grasps", type=int, default=20_000, help="grasps of the per-metric kernel timings (0: skip)")
    ap.add_argument("--phases", type=int, default=20_000, help="grasps of the in-process breakdown of the command's time (0: skip)")
    ap.add_argument("--phases-only", action="store_true", help="only the breakdown")
    ap.add_argument("--json", dest="json_out", default=None, help="write every figure to this file")
    ap.add_argument("--kernel-child", nargs=2, type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.kernel_child:
        kernel_child(*args.kernel_child)
        return
    import quality_reference as ref

    if args.phases_only:
        for k, v in phases(args.phases, 2020).items():
            print(f"{k:>28} {v * 1e6:>8.1f} us per grasp")
        return
    graspy = graspy_exe()
    record: dict = {"cpus": os.cpu_count(), "load_before": os.getloadavg()}
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at the start; numpy {np.__version__}")
    seed = 2020
    with tempfile.TemporaryDirectory(prefix="bench-score-") as tmp_name:
        tmp = Path(tmp_name)

        # --- the reference on a subsample: per-grasp time and values ---
        p, nrm = random_grasps(args.grasps, seed)
        t = time.perf_counter()
        reference = [ref.hull_metrics(ref.wrenches(p[i], nrm[i], 0.5, CENTER, RADIUS)) for i in range(args.reference)]
        ref_per = (time.perf_counter() - t) / args.reference
        record["reference_per_grasp"] = ref_per
        print(
            f"scipy reference (numpy wrenches + ConvexHull: FC, epsilon, volume), {args.reference} grasps: {ref_per * 1e3:.2f} ms per grasp"
        )

        # --- the whole command, JSON and JSONL ---
        doc, lines = tmp / "grasps.json", tmp / "grasps.jsonl"
        write_json(doc, p, nrm)
        with lines.open("w") as f:
            f.write("".join(grasp_line(p[i], nrm[i]) + "\n" for i in range(len(p))))
        rows = []
        for label, path, flag, metrics in (
            ("JSON", doc, "--json", None),
            ("JSONL", lines, "--jsonl", None),
            ("JSON, --metrics all", doc, "--json", "all"),
        ):
            out = tmp / ("out" + path.suffix)
            argv = [graspy, "score", str(path), "--object", str(BLOCK), flag, "-o", str(out), "-q"]
            if metrics:
                argv += ["--metrics", metrics]
            m = run_measured(argv)
            per = m["seconds"] / args.grasps
            rows.append((label, m, per))
            record[f"command_{label}"] = {**m, "per_grasp": per, "ratio": ref_per / per}
            if label == "JSON":
                # Values against the reference on the subsample.
                scored = json.loads(out.read_text())["grasps"][: args.reference]
                mismatches, worst = 0, 0.0
                for (fc, eps, _vol), g in zip(reference, scored):
                    if fc and eps < 1e-12:
                        continue  # origin on the boundary: qhull's sign is noise
                    mismatches += int(g["scores"]["force_closure"] != fc)
                    if fc:
                        worst = max(worst, abs(g["scores"]["epsilon"] - eps) / eps)
                record["agreement"] = {"fc_mismatches": mismatches, "worst_relative_epsilon": worst}
                print(f"agreement on the subsample: {mismatches} force-closure mismatches, worst relative epsilon {worst:.1e}")
        print(f"\nwhole `graspy score` command, {args.grasps:,} random 3-contact grasps on the 5 cm cube:")
        print(f"{'input':>20} {'wall':>8} {'per grasp':>10} {'peak RSS':>9} {'CPU':>7} {'vs scipy':>9}")
        for label, m, per in rows:
            print(
                f"{label:>20} {m['seconds']:>7.2f}s {per * 1e6:>7.1f} us {m['peak_mb']:>6.0f} MB {m['cpu']:>6.1f}s {ref_per / per:>8.1f}x"
            )
        default_ratio = min(ref_per / per for label, _m, per in rows if "--metrics" not in label)
        print(
            f"goal: whole command >= 100x the scipy reference per grasp, default metrics: {goal(default_ratio >= 100)} ({default_ratio:.1f}x)"
        )

        # --- per-metric kernel costs ---
        if args.kernel_grasps:
            one = run_kernel(args.kernel_grasps, seed, threads=1)
            both = run_kernel(args.kernel_grasps, seed, threads=None)
            record["kernel_one_thread"], record["kernel_all_threads"] = one, both
            print(f"\ncore's cost per grasp by metric, {args.kernel_grasps:,} grasps (FC share {one['fc_share']:.2f}):")
            print(f"{'metric':>34} {'1 thread':>10} {'all threads':>12}")
            for name, key, base in (
                ("force_closure, epsilon, rank", "epsilon", None),
                ("volume (whole hull; epsilon too)", "volume", None),
                ("epsilon_linf (on top of epsilon)", "linf", "epsilon"),
                ("com_distance, axis_alignment", "visual", None),
            ):
                a = one[key] - (one[base] if base else 0.0)
                b = both[key] - (both[base] if base else 0.0)
                print(f"{name:>34} {a * 1e6:>7.1f} us {b * 1e6:>9.1f} us")

        # --- peak memory on a million JSON Lines grasps ---
        if args.memory_grasps:
            big = tmp / "big.jsonl"
            write_jsonl(big, args.memory_grasps, seed + 1)
            size = big.stat().st_size / 2**20
            m = run_measured([graspy, "score", str(big), "--object", str(BLOCK), "--jsonl", "-o", str(tmp / "big.out.jsonl"), "-q"])
            written = sum(1 for _ in (tmp / "big.out.jsonl").open())
            record["memory"] = {**m, "grasps": args.memory_grasps, "file_mb": size, "lines_written": written}
            print(
                f"\nJSON Lines, {args.memory_grasps:,} grasps ({size:.0f} MiB in, {written:,} lines out): "
                f"peak RSS {m['peak_mb']:.0f} MB, {m['seconds']:.1f} s ({m['seconds'] / args.memory_grasps * 1e6:.1f} us per grasp); "
                f"{args.grasps:,} grasps: {rows[1][1]['peak_mb']:.0f} MB"
            )
            print(f"goal: JSON Lines memory flat, {args.memory_grasps:,} grasps under 300 MB peak: {goal(m['peak_mb'] < 300)}")
            big.unlink()

        # --- plan | score, 1,000 grasps ---
        plan_args = "-n 2000 --rotations 8"  # 1,000 feasible grasps of the cup (of about 1,900)
        plan = f"{graspy} plan {CUP} {plan_args} --top {args.pipeline_grasps} --json -q"
        planned = tmp / "planned.json"
        planned.write_text(subprocess.run(plan, shell=True, capture_output=True, text=True, check=True).stdout)
        count = len(json.loads(planned.read_text())["grasps"])
        pipe = f"{plan} | {graspy} score - --object {CUP} --json -q > /dev/null"
        score_alone = f"{graspy} score {planned} --object {CUP} --json -q > /dev/null"
        walls, plans, scores = [], [], []
        for _ in range(args.repeats):
            walls.append(run_measured([pipe], shell=True)["seconds"])
            plans.append(run_measured([plan], shell=True)["seconds"])
            scores.append(run_measured([score_alone], shell=True)["seconds"])
        wall, plan_wall, score_wall = (float(np.median(x)) for x in (walls, plans, scores))
        record["pipeline"] = {"grasps": count, "seconds": walls, "plan_alone": plans, "score_alone": scores}
        print(
            f"\n`graspy plan objects/cup.obj {plan_args} --top {args.pipeline_grasps} --json | graspy score - --object objects/cup.obj --json`, "
            f"{count} grasps: median {wall:.3f} s of {args.repeats} (best {min(walls):.3f} s); "
            f"plan alone {plan_wall:.3f} s, score of its file alone {score_wall:.3f} s"
        )
        print(f"goal: the pipeline of 1,000 grasps under 0.3 s: {goal(wall < 0.3 and count >= args.pipeline_grasps)}")
    if args.phases:
        record["phases"] = phases(args.phases, seed)
        print(f"\nwhere the time goes, in-process, {args.phases:,} grasps (JSON document, default metrics):")
        for k, v in record["phases"].items():
            print(f"{k:>28} {v * 1e6:>8.1f} us per grasp")
    record["load_after"] = os.getloadavg()
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    if args.json_out:
        Path(args.json_out).write_text(json.dumps(record, indent=2) + "\n")


if __name__ == "__main__":
    main()
