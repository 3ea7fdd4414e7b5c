#!/usr/bin/env python
"""Benchmark: the whole `graspy plan` command on a ~100,000-triangle mesh, about 1,000 candidates,
against a plain Python antipodal planner (numpy sampling, trimesh ray casts, the numpy + scipy
epsilon of tests/quality_reference.py) on the same mesh, in the same run.

Run: python benches/bench_plan.py [--triangles 100000] [--samples 425] [--rotations 4]
     [--repeats 3] [--reference-candidates 0] [--out DIR] [--json FILE]

What it does:

1. Generates a seeded, deterministic rounded box: a superellipsoid |x/a|^4 + |y/b|^4 + |z/c|^4 = 1
   (8 x 6 x 5 cm) sampled on a UV sphere (radial, so it is star-shaped, closed, manifold and wound
   outward), its radius modulated by 2 % with a normalised sum of six seeded sines, so it is not a
   perfect primitive. Written as an ASCII OBJ into a temporary directory.
2. Runs `graspy plan MESH -n N --rotations R --top 0 --min-hold 0 --json -o OUT -q` as a subprocess, --repeats
   times, half of them before the reference and half after it (the machine's speed drifts over
   the reference's ~10 s), after compiling graspy's modules to bytecode as an installed wheel
   has them (wall time from outside, the child's peak RSS and CPU time from os.wait4), and reads the
   number of candidates evaluated from the output's planning.stats. One more fresh interpreter
   times the phases inside (imports, load_mesh, plan, JSON) to show where the time goes.
3. Runs the reference in this process on the same file (times exclude imports): trimesh.load,
   centre of mass and torque radius, N area-weighted surface samples (numpy), one ray per sample
   from the far end of the stroke back along the inward normal jittered in the friction cone
   (trimesh `mesh.ray.intersects_location`, its default numpy + rtree engine), the stroke and
   both friction-cone checks, R approach directions per pair, and for every candidate the scipy
   epsilon (L1, k = 8, mu = 0.5, soft-finger torsion of the generic hand, r = the largest vertex
   distance from the centre of mass): `quality_reference.hull_metrics(wrenches(...))`. It does
   no collision checking, no finger closing and no ranking criteria: graspy does strictly more
   work per candidate. `--reference-candidates K` scores only the first K candidates and scales
   the quality time to all of them (said so in the output).
4. Checks the wrench model: the reference's epsilon on graspy's own feasible grasps (their
   contacts and normals, from graspy's output) against graspy's reported epsilon.
5. Prints the figures, reference / graspy ratio and the goals (issue 4, item 8): the whole
   command under 1 s on this 2-core machine, at least 50x faster than the reference, peak memory
   under 200 MB.

trimesh's ray engine needs rtree, which is not a graspy dependency: when it is missing the script
installs it with pip into --deps (default /tmp/graspy-bench-deps, outside the repository) and puts
that on sys.path for the reference only.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

GOAL_SECONDS = 1.0
GOAL_SPEEDUP = 50.0
GOAL_PEAK_MB = 200.0

SEED = 20261214
SEMI_AXES = (0.04, 0.03, 0.025)  # m: an 8 x 6 x 5 cm rounded box
EXPONENT = 4.0
AMPLITUDE = 0.02

# The generic hand's figures (python/graspy/hands/generic), read back from graspy at run time.
MU = 0.5
CONE_EDGES = 8


# --------------------------------------------------------------------------------------------
# The mesh.
# --------------------------------------------------------------------------------------------


def rounded_box(triangles: int, seed: int = SEED) -> tuple[np.ndarray, np.ndarray]:
    """A closed, outward-wound, gently bumpy superellipsoid of about `triangles` triangles."""
    nlat = max(3, round((triangles / 4) ** 0.5))
    nlon = max(3, round(triangles / (2 * (nlat - 1))))
    theta = np.linspace(0.0, np.pi, nlat + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, nlon, endpoint=False)
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack(
        [(st * np.cos(phi)[None, :]).ravel(), (st * np.sin(phi)[None, :]).ravel(), np.broadcast_to(ct, (nlat - 1, nlon)).ravel()],
        axis=1,
    )
    d = np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])
    r = (np.abs(d / np.asarray(SEMI_AXES)) ** EXPONENT).sum(axis=1) ** (-1.0 / EXPONENT)
    rng = np.random.default_rng(seed)
    k = 6
    w = rng.normal(size=(k, 3))
    w *= (rng.uniform(4.0, 10.0, size=k) / np.linalg.norm(w, axis=1))[:, None]
    phase = rng.uniform(0.0, 2.0 * np.pi, size=k)
    amp = rng.uniform(0.5, 1.0, size=k)
    amp /= amp.sum()
    s = (amp[None, :] * np.sin(d @ w.T + phase[None, :])).sum(axis=1)
    v = d * (r * (1.0 + AMPLITUDE * s))[:, None]
    north, south = 0, len(d) - 1
    idx = 1 + np.arange((nlat - 1) * nlon).reshape(nlat - 1, nlon)
    nxt = np.roll(idx, -1, axis=1)
    f = np.vstack(
        [
            np.stack([np.full(nlon, north), idx[0], nxt[0]], axis=1),
            np.stack([idx[:-1], idx[1:], nxt[1:]], axis=-1).reshape(-1, 3),
            np.stack([idx[:-1], nxt[1:], nxt[:-1]], axis=-1).reshape(-1, 3),
            np.stack([np.full(nlon, south), nxt[-1], idx[-1]], axis=1),
        ]
    ).astype(np.int64)
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    assert np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum() > 0, "faces are wound inward"
    return v, f


def write_obj(path: Path, v: np.ndarray, f: np.ndarray) -> None:
    with open(path, "w") as fh:
        fh.write(f"# graspy plan benchmark rounded box, seed {SEED}: {len(v)} vertices, {len(f)} faces\n")
        np.savetxt(fh, v, fmt="v %.10g %.10g %.10g")
        np.savetxt(fh, f + 1, fmt="f %d %d %d")


# --------------------------------------------------------------------------------------------
# graspy: the whole command, and its phases.
# --------------------------------------------------------------------------------------------


def graspy_command() -> list[str]:
    exe = Path(sys.executable).parent / "graspy"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("graspy")
    return [found] if found else [sys.executable, "-m", "graspy"]


def run_graspy(mesh: Path, samples: int, rotations: int, out: Path, retries: int = 3) -> dict:
    """One `graspy plan` subprocess: wall time, peak RSS and CPU of that child (os.wait4)."""
    cmd = [
        *graspy_command(),
        "plan",
        str(mesh),
        "-n",
        str(samples),
        "--rotations",
        str(rotations),
        "--top",
        "0",
        # Every feasible grasp written, as the reference lists every candidate it scored.
        "--min-hold",
        "0",
        "--json",
        "-o",
        str(out),
        "-q",
    ]
    last = ""
    for attempt in range(retries):
        with tempfile.TemporaryFile("w+") as err:
            start = time.perf_counter()
            p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
            # wait4 gives this one child's rusage (RUSAGE_CHILDREN would be the max so far).
            _, status, ru = os.wait4(p.pid, 0)
            wall = time.perf_counter() - start
            err.seek(0)
            last = err.read()
        if os.waitstatus_to_exitcode(status) == 0:
            return {"wall_s": wall, "peak_mb": ru.ru_maxrss / 1024, "cpu_s": ru.ru_utime + ru.ru_stime, "command": " ".join(cmd)}
        # Another engineer may be rebuilding graspy's extension: wait and retry.
        print(f"  (graspy plan failed, attempt {attempt + 1}/{retries}; retrying in 10 s)", file=sys.stderr)
        time.sleep(10)
    raise RuntimeError(f"graspy plan failed {retries} times:\n{last}")


def _phases_child(mesh: str, samples: int, rotations: int) -> None:
    """Fresh interpreter: the plan command's phases, timed from inside."""
    t0 = time.perf_counter()
    import graspy
    from graspy.io import dumps
    from graspy.plan import PlanOptions, plan

    t1 = time.perf_counter()
    m = graspy.load_mesh(mesh)
    t2 = time.perf_counter()
    a = graspy.analyze(m)
    t3 = time.perf_counter()
    doc = plan(m, options=PlanOptions(samples=samples, rotations=rotations, top=0, min_hold=0.0))
    t4 = time.perf_counter()
    text = dumps(doc)  # what the command writes (orjson, indented)
    t5 = time.perf_counter()
    del a, text
    print(
        json.dumps(
            {
                "import_s": t1 - t0,
                "load_s": t2 - t1,
                "analyze_s": t3 - t2,
                "plan_s": t4 - t3,
                "json_s": t5 - t4,
                "stats": doc["planning"]["stats"],
            }
        )
    )


def run_phases(mesh: Path, samples: int, rotations: int) -> dict | None:
    p = subprocess.run(
        [sys.executable, __file__, "--phases-child", str(mesh), str(samples), str(rotations)], capture_output=True, text=True
    )
    if p.returncode != 0:
        print(f"  (phase run failed: {p.stderr.strip()[-300:]})", file=sys.stderr)
        return None
    return json.loads(p.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------------------------
# The reference: a plain Python antipodal planner.
# --------------------------------------------------------------------------------------------


def ensure_rtree(deps: Path) -> str:
    """Makes `import rtree` work (trimesh's ray engine needs it); returns how."""
    try:
        import rtree  # noqa: F401

        return "rtree from the environment"
    except ImportError:
        pass
    if not (deps / "rtree").exists():
        print(f"installing rtree into {deps} (for trimesh's ray casts; not a graspy dependency) ...", flush=True)
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--target", str(deps), "rtree"], check=True)
    sys.path.insert(0, str(deps))
    import rtree  # noqa: F401

    return f"rtree {getattr(rtree, '__version__', '?')} from {deps}"


def default_tangent(n: np.ndarray) -> np.ndarray:
    """Row-wise: the coordinate axis least aligned with n, projected and normalised."""
    e = np.zeros_like(n)
    e[np.arange(len(n)), np.argmin(np.abs(n), axis=1)] = 1.0
    u = e - np.sum(e * n, axis=1, keepdims=True) * n
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def reference_plan(path: Path, samples: int, rotations: int, hand, seed: int, score_limit: int) -> dict:
    """The plain Python planner; returns its timings and counts."""
    import trimesh

    sys.path.insert(0, str(REPO / "tests"))
    import quality_reference as ref

    times: dict[str, float] = {}
    t = time.perf_counter()
    tm = trimesh.load(path, force="mesh", process=True)
    times["load"] = time.perf_counter() - t

    t = time.perf_counter()
    com = np.asarray(tm.center_mass)
    radius = float(np.linalg.norm(tm.vertices - com, axis=1).max())
    _ = tm.face_normals
    times["mass"] = time.perf_counter() - t

    t = time.perf_counter()
    rng = np.random.default_rng(seed)
    cdf = np.cumsum(tm.area_faces)
    tri = np.minimum(np.searchsorted(cdf, rng.random(samples) * cdf[-1], side="right"), len(cdf) - 1)
    r1, r2 = np.sqrt(rng.random(samples)), rng.random(samples)
    a, b, c = (tm.triangles[tri, i] for i in range(3))
    p = (1 - r1)[:, None] * a + (r1 * (1 - r2))[:, None] * b + (r1 * r2)[:, None] * c
    n_in = -tm.face_normals[tri]
    half = np.arctan(MU)
    cos_a = 1.0 - rng.random(samples) * (1.0 - np.cos(half))
    sin_a = np.sqrt(np.maximum(0.0, 1.0 - cos_a**2))
    ph = rng.random(samples) * 2 * np.pi
    u = default_tangent(n_in)
    v = np.cross(n_in, u)
    d = cos_a[:, None] * n_in + sin_a[:, None] * (np.cos(ph)[:, None] * u + np.sin(ph)[:, None] * v)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    stroke = hand.max_opening
    origins = p + stroke * d
    times["sample"] = time.perf_counter() - t

    t = time.perf_counter()
    # The second jaw starts a stroke away and closes back: the first surface it meets.
    locations, index_ray, index_tri = tm.ray.intersects_location(origins, -d, multiple_hits=False)
    times["rays"] = time.perf_counter() - t

    t = time.perf_counter()
    diagonal = float(np.linalg.norm(tm.bounds[1] - tm.bounds[0]))
    down = np.array([0.0, 0.0, -1.0])
    pairs, candidates = [], []
    for loc, i, ti in zip(locations, index_ray, index_tri):
        if np.linalg.norm(loc - origins[i]) > stroke:
            continue
        q, n_q = loc, -tm.face_normals[ti]
        if n_q @ d[i] > 0:
            continue  # a back face: the ray started inside the object (graspy's rays skip these too)
        width = float(np.linalg.norm(q - p[i]))
        if width < max(hand.min_opening, 1e-6 * diagonal) or width > hand.max_opening:
            continue
        axis = (q - p[i]) / width
        if np.arccos(np.clip(n_in[i] @ axis, -1, 1)) > half or np.arccos(np.clip(-n_q @ axis, -1, 1)) > half:
            continue
        pairs.append((p[i], n_in[i], q, n_q))
        y = -axis
        e1 = down - (down @ y) * y
        if np.linalg.norm(e1) > 1e-6:
            e1, arc, start = e1 / np.linalg.norm(e1), np.pi, -np.pi / 2
        else:
            e1, arc, start = default_tangent(y[None])[0], 2 * np.pi, 0.0
        e2 = np.cross(y, e1)
        for r in range(rotations):
            phi = start + arc * (r + 0.5) / rotations
            x = np.cos(phi) * e1 + np.sin(phi) * e2
            candidates.append((len(pairs) - 1, x))
    times["antipodal"] = time.perf_counter() - t

    total = len(candidates)
    scored = total if score_limit <= 0 else min(score_limit, total)
    t = time.perf_counter()
    fc = 0
    eps = []
    for pair_index, _x in candidates[:scored]:
        p1, n1, p2, n2 = pairs[pair_index]
        ok, e, _vol = ref.hull_metrics(ref.wrenches([p1, p2], [n1, n2], MU, com, radius, k=CONE_EDGES, torsion=hand.contact_torsion))
        fc += ok
        if ok:
            eps.append(e)
    q_time = time.perf_counter() - t
    per = q_time / max(scored, 1)
    times["quality"] = per * total
    return {
        "times": times,
        "total_s": sum(times.values()),
        "quality_per_candidate_s": per,
        "scored": scored,
        "samples": samples,
        "hits": int(len(index_ray)),
        "pairs": len(pairs),
        "candidates": total,
        "fc_share": fc / max(scored, 1),
        "median_epsilon": float(np.median(eps)) if eps else 0.0,
        "faces": len(tm.faces),
        "center_of_mass": com.tolist(),
        "torque_radius": radius,
    }


def check_wrench_model(doc: dict, limit: int = 200) -> dict:
    """The reference epsilon on graspy's own feasible grasps against graspy's epsilon."""
    sys.path.insert(0, str(REPO / "tests"))
    import quality_reference as ref

    scoring = doc["scoring"]
    com, r, torsion = np.asarray(scoring["center"]), scoring["torque_radius"], scoring["torsion"]
    worst, mismatches, n = 0.0, 0, 0
    for g in doc["grasps"][:limit]:
        ok, e, _ = ref.hull_metrics(
            ref.wrenches(g["contacts"], g["normals"], scoring["mu"], com, r, k=scoring["cone_edges"], torsion=torsion)
        )
        mine = g["scores"]["epsilon"]
        n += 1
        if ok and e < 1e-12:
            continue  # origin on the hull boundary: qhull's sign is noise
        mismatches += int(ok != bool(g["scores"]["force_closure"]))
        if ok and mine > 0:
            worst = max(worst, abs(mine - e) / e)
    return {"grasps": n, "fc_mismatches": mismatches, "worst_rel_epsilon": worst}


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


def ensure_bytecode(package: Path) -> str:
    """Compiles graspy's modules to bytecode, as installing a wheel does (pip compiles at install
    time). An editable install gets its bytecode on first import, unless PYTHONDONTWRITEBYTECODE
    is set (it is on the benchmark machine): then every `graspy plan` would compile graspy's
    sources again, 30-80 ms that no installed graspy pays."""
    import compileall

    ok = compileall.compile_dir(str(package), quiet=1)
    env = " (PYTHONDONTWRITEBYTECODE is set here)" if os.environ.get("PYTHONDONTWRITEBYTECODE") else ""
    return f"graspy's modules compiled in {package}{env}" if ok else f"compiling {package} failed; graspy's timings include compiling"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--triangles", type=int, default=100_000)
    ap.add_argument("--samples", type=int, default=425, help="graspy plan -n and the reference's samples")
    ap.add_argument("--rotations", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0, help="the reference's sampling seed")
    ap.add_argument("--repeats", type=int, default=3, help="graspy plan subprocess runs")
    ap.add_argument(
        "--reference-candidates", type=int, default=0, help="score only this many candidates with the scipy reference and scale (0: all)"
    )
    ap.add_argument("--no-phases", action="store_true", help="skip the extra run that times graspy's phases")
    ap.add_argument("--deps", type=Path, default=Path("/tmp/graspy-bench-deps"), help="where to pip-install rtree if missing")
    ap.add_argument("--out", type=Path, default=None, help="write the mesh and graspy's output here and keep them")
    ap.add_argument("--json", type=Path, default=None, help="also write every raw figure here")
    ap.add_argument("--phases-child", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.phases_child:
        _phases_child(args.phases_child[0], int(args.phases_child[1]), int(args.phases_child[2]))
        return

    bench_start = time.perf_counter()
    tmp = None
    if args.out is None:
        tmp = tempfile.TemporaryDirectory(prefix="graspy-bench-plan-")
        out_dir = Path(tmp.name)
    else:
        out_dir = args.out
        out_dir.mkdir(parents=True, exist_ok=True)

    import graspy
    import scipy
    import trimesh
    from graspy.hands import load_hand

    hand = load_hand("generic")
    print(f"machine : {machine_line()}")
    print(f"bytecode: {ensure_bytecode(Path(graspy.__file__).parent)}")
    print(
        f"packages: graspy {graspy.__version__}, trimesh {trimesh.__version__}, numpy {np.__version__}, "
        f"scipy {scipy.__version__}; {ensure_rtree(args.deps)}"
    )

    v, f = rounded_box(args.triangles)
    mesh = out_dir / f"rounded_box_{len(f)}.obj"
    write_obj(mesh, v, f)
    extent = v.max(axis=0) - v.min(axis=0)
    print(
        f"mesh    : rounded box (superellipsoid, exponent {EXPONENT:g}, bumps {100 * AMPLITUDE:g} %), seed {SEED}: "
        f"{len(v):,} vertices, {len(f):,} triangles, {extent[0] * 100:.1f} x {extent[1] * 100:.1f} x "
        f"{extent[2] * 100:.1f} cm, closed; {mesh} ({mesh.stat().st_size / 2**20:.1f} MiB)"
    )
    print(f"hand    : {hand.name}, stroke {hand.max_opening * 100:g} cm, mu {MU}, k = {CONE_EDGES}, torsion {hand.contact_torsion} m")

    # ---- graspy ----
    # Half of the runs before the reference and half after it: the machine's speed drifts over
    # the reference's ~10 s, and the median of runs on both sides of it is the fair comparison.
    out_json = out_dir / "plan.json"
    runs = []

    def time_graspy(count: int, memory: bool = True) -> None:
        for _ in range(count):
            rec = run_graspy(mesh, args.samples, args.rotations, out_json)
            rec["memory_valid"] = memory
            runs.append(rec)
            peak_text = f"peak {rec['peak_mb']:.0f} MB" if memory else "(peak RSS not measured)"
            print(f"  graspy plan run {len(runs)}: {rec['wall_s']:.3f} s wall, {rec['cpu_s']:.2f} s CPU, {peak_text}", flush=True)

    after = args.repeats // 2
    time_graspy(args.repeats - after)
    doc = json.loads(out_json.read_text())
    stats = doc["planning"]["stats"]

    # ---- the reference ----
    print("reference (plain Python: numpy sampling, trimesh rays, scipy epsilon) ...", flush=True)
    ref = reference_plan(mesh, args.samples, args.rotations, hand, args.seed, args.reference_candidates)
    rt = ref["times"]
    scaled = ref["scored"] < ref["candidates"]
    print(
        f"  trimesh.load {rt['load']:.3f} s, mass properties {rt['mass']:.3f} s, sampling {rt['sample']:.3f} s, "
        f"{ref['samples']} rays {rt['rays']:.3f} s, antipodal checks {rt['antipodal']:.3f} s, "
        f"epsilon {rt['quality']:.3f} s ({ref['quality_per_candidate_s'] * 1e3:.2f} ms per candidate"
        + (f", timed on {ref['scored']} of {ref['candidates']} and SCALED" if scaled else "")
        + ")"
    )
    print(
        f"  {ref['hits']} rays hit, {ref['pairs']} antipodal pairs (graspy: {stats['antipodal'] // args.rotations}), {ref['candidates']} candidates "
        f"({ref['fc_share'] * 100:.0f} % in force closure, median epsilon {ref['median_epsilon']:.4f})"
    )
    dedup = ref["total_s"] - rt["quality"] + ref["quality_per_candidate_s"] * ref["pairs"]
    if after:
        # The child's ru_maxrss then counts the pages it shared with this process (grown to
        # ~1.4 GB by the reference) until its exec, so these runs give wall and CPU time only.
        print("graspy again, after the reference:", flush=True)
        time_graspy(after, memory=False)
    walls = [r["wall_s"] for r in runs]
    best, median = min(walls), statistics.median(walls)
    peak = max(r["peak_mb"] for r in runs if r["memory_valid"])
    cpu = statistics.median(r["cpu_s"] for r in runs)
    print(f"  command: {runs[0]['command']}")
    print(
        f"  candidates evaluated {stats['candidates']} (antipodal {stats['antipodal']}, rule {stats['rule']}, "
        f"strategy {stats['strategy']}); feasible {stats['feasible']}, hit the object {stats['collides_object']}, "
        f"the support {stats['collides_support']}, missed {stats['missed']}, too wide {stats['too_wide']}"
    )
    phases = None if args.no_phases else run_phases(mesh, args.samples, args.rotations)
    if phases:
        print(
            f"  phases (one fresh interpreter, API calls): imports {phases['import_s']:.3f} s, load_mesh "
            f"{phases['load_s']:.3f} s, analyze {phases['analyze_s']:.3f} s, plan {phases['plan_s']:.3f} s "
            f"(analysis inside it again), JSON {phases['json_s']:.3f} s"
        )

    agree = check_wrench_model(doc)

    # ---- summary ----
    ratio = ref["total_s"] / median
    print()
    print(f"{'':28s} {'wall s':>9s} {'candidates':>11s} {'per candidate':>14s} {'peak MB':>8s} {'CPU s':>7s}")
    print(
        f"{'graspy plan (median)':28s} {median:9.3f} {stats['candidates']:11d} {median / stats['candidates'] * 1e3:11.2f} ms "
        f"{peak:8.0f} {cpu:7.2f}"
    )
    print(f"{'graspy plan (best)':28s} {best:9.3f}")
    print(
        f"{'reference' + (' (scaled)' if scaled else ''):28s} {ref['total_s']:9.3f} {ref['candidates']:11d} "
        f"{ref['total_s'] / ref['candidates'] * 1e3:11.2f} ms"
    )
    print(
        f"ratio reference / graspy (median wall): {ratio:.1f}x; with the reference's epsilon computed once per "
        f"contact pair instead of per candidate ({ref['pairs']} pairs): {dedup / median:.1f}x"
    )
    inproc = None
    if phases:
        inproc = phases["load_s"] + phases["plan_s"]
        print(
            f"ratio reference / graspy in-process (load_mesh + plan = {inproc:.3f} s; imports excluded on both sides): "
            f"{ref['total_s'] / inproc:.1f}x"
        )
    print(
        f"wrench model check: the reference's epsilon on {agree['grasps']} of graspy's feasible grasps: "
        f"{agree['fc_mismatches']} force-closure mismatches, worst relative epsilon difference "
        f"{agree['worst_rel_epsilon']:.1e}"
    )
    print()
    goals = [
        (f"whole command < {GOAL_SECONDS:g} s", median < GOAL_SECONDS, f"median {median:.3f} s, best {best:.3f} s"),
        (f">= {GOAL_SPEEDUP:g}x the reference", ratio >= GOAL_SPEEDUP, f"{ratio:.1f}x"),
        (f"peak memory < {GOAL_PEAK_MB:g} MB", peak < GOAL_PEAK_MB, f"{peak:.0f} MB"),
    ]
    for name, met, figure in goals:
        print(f"goal {name:28s} {'MET' if met else 'NOT MET'} ({figure})")
    print(
        f"benchmark wall time {time.perf_counter() - bench_start:.0f} s; load average at the end "
        f"{os.getloadavg()[0]:.2f} (a busy machine inflates every figure)"
    )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "machine": machine_line(),
                    "samples": args.samples,
                    "rotations": args.rotations,
                    "graspy_runs": runs,
                    "stats": stats,
                    "phases": phases,
                    "reference": ref,
                    "wrench_model_check": agree,
                    "ratio": ratio,
                    "in_process_ratio": None if inproc is None else ref["total_s"] / inproc,
                },
                indent=2,
            )
        )
        print(f"raw figures: {args.json}")
    if tmp is not None:
        tmp.cleanup()


if __name__ == "__main__":
    main()
