#!/usr/bin/env python
"""Benchmark: graspy.load_mesh + graspy.analyze against trimesh.load + mass_properties.

Run as a script (not a pytest test)::

    python benches/bench_analyze.py                 # ~1,000,000 triangles, OBJ and STL, 3 repeats
    python benches/bench_analyze.py --quick         # ~100,000 triangles: a fast smoke run
    python benches/bench_analyze.py --triangles 500000 --out /tmp/bench --repeats 5

What it does:

1. Generates a seeded, deterministic "bumpy sphere": a UV sphere whose radius is modulated by a
   smooth function of the direction, r = R (1 + 0.15 s(d)) with s a normalised sum of a few
   sines of d . w_k (|s| <= 1, so the surface stays star-shaped and never self-intersects). It is
   closed, manifold and consistently wound outward, and most of its vertices lie in the hollows,
   NOT on the convex hull (so the hull is not trivially the whole mesh). It is written both as an
   ASCII OBJ (``v``/``f`` lines) and as a binary STL.
2. Measures each tool on each file in a FRESH subprocess per repetition, so the peak memory
   (VmHWM from /proc/self/status, cross-checked with the child's ru_maxrss from wait4) belongs to
   that one tool and run. The baseline is the RSS after importing the tool (and numpy); the
   increment is peak minus baseline.
3. Prints the median wall times (load, analysis, total), peak and incremental memory, the
   trimesh/graspy ratios, and the volume, centre of mass and inertia both tools found (they
   must agree; the relative differences are printed) so the comparison is of equal work.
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

# The foundation issue's goal: total time at least this many times faster than trimesh, and no
# more peak memory.
GOAL_SPEEDUP = 5.0

SEED = 20261213
RADIUS = 0.05  # metres: a 10 cm object, well inside graspy's "probably metres" range
AMPLITUDE = 0.15


# --------------------------------------------------------------------------------------------
# Child side: one tool, one file, one fresh interpreter.
# --------------------------------------------------------------------------------------------


def _proc_status_kb(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"{field} not in /proc/self/status")


def _child(tool: str, path: str) -> None:
    """Runs one measurement and prints one JSON line on stdout."""
    import gc

    t_import = time.perf_counter()
    import numpy as np

    if tool == "graspy":
        import graspy
    elif tool == "trimesh":
        import trimesh
    else:
        raise SystemExit(f"unknown tool {tool}")
    import_s = time.perf_counter() - t_import
    gc.collect()
    baseline_kb = _proc_status_kb("VmRSS")
    import_hwm_kb = _proc_status_kb("VmHWM")

    t0 = time.perf_counter()
    if tool == "graspy":
        m = graspy.load_mesh(path)
        t1 = time.perf_counter()
        a = graspy.analyze(m)
        t2 = time.perf_counter()
        volume = float(a.volume)
        com = [float(x) for x in a.center_of_mass]
        # graspy reports kg m^2 at its density; divide by the mass for a density-free tensor.
        inertia_per_mass = (np.asarray(a.inertia) / a.mass).tolist()
        extra = {
            "vertices": m.report.vertices,
            "faces": m.report.faces,
            "watertight": bool(m.report.watertight),
            "mass_source": a.mass_source,
            "shape_class": a.shape_class,
            "strategy": a.support.strategy,
            "box_fill": a.box_fill,
            "non_convexity": a.support.non_convexity,
            "warnings": [w.code for w in a.warnings],
        }
    else:
        t = trimesh.load(path, force="mesh", process=True)
        t1 = time.perf_counter()
        volume = float(t.volume)
        com = [float(x) for x in t.center_mass]
        inertia = np.asarray(t.moment_inertia)  # about the centre of mass, density t.density
        t2 = time.perf_counter()
        inertia_per_mass = (inertia / t.mass).tolist()
        extra = {"vertices": len(t.vertices), "faces": len(t.faces)}
    peak_kb = _proc_status_kb("VmHWM")

    print(
        json.dumps(
            {
                "tool": tool,
                "import_s": import_s,
                "load_s": t1 - t0,
                "analysis_s": t2 - t1,
                "total_s": t2 - t0,
                "baseline_kb": baseline_kb,
                "import_hwm_kb": import_hwm_kb,
                "peak_kb": peak_kb,
                "volume": volume,
                "center_of_mass": com,
                "inertia_per_mass": inertia_per_mass,
                **extra,
            }
        ),
        flush=True,
    )


def _run_child(tool: str, path: Path, retries: int = 5) -> dict:
    """Runs `_child` in a fresh interpreter; returns its record plus wait4's rusage."""
    last_err = ""
    for attempt in range(retries):
        with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
            start = time.perf_counter()
            p = subprocess.Popen(
                [sys.executable, os.path.abspath(__file__), "--child", tool, str(path)],
                stdout=out,
                stderr=err,
            )
            # wait4 gives this one child's rusage (RUSAGE_CHILDREN would accumulate the max
            # over every child so far).
            _, status, ru = os.wait4(p.pid, 0)
            p.returncode = os.waitstatus_to_exitcode(status)
            wall = time.perf_counter() - start
            out.seek(0)
            err.seek(0)
            stdout, stderr = out.read(), err.read()
        if p.returncode == 0:
            rec = json.loads(stdout.strip().splitlines()[-1])
            rec["ru_maxrss_kb"] = ru.ru_maxrss  # kB on Linux
            rec["cpu_s"] = ru.ru_utime + ru.ru_stime
            rec["process_wall_s"] = wall
            return rec
        last_err = stderr
        # Another engineer may be rebuilding graspy's extension: wait and retry.
        print(f"  ({tool} run failed, attempt {attempt + 1}/{retries}; retrying in 10 s)", file=sys.stderr)
        time.sleep(10)
    raise RuntimeError(f"{tool} on {path} failed {retries} times:\n{last_err}")


# --------------------------------------------------------------------------------------------
# The test mesh.
# --------------------------------------------------------------------------------------------


def bumpy_sphere(triangles: int, seed: int = SEED):
    """A closed, outward-wound UV sphere of about `triangles` triangles with a bumpy radius.

    Returns (vertices (n, 3) float64, faces (m, 3) int64, 0-based).
    """
    import numpy as np

    # A UV sphere with `nlat` latitude bands and `nlon` meridians has 2 nlon (nlat - 1)
    # triangles; nlon ~ 2 nlat keeps the quads near the equator square.
    nlat = max(3, round((triangles / 4) ** 0.5))
    nlon = max(3, round(triangles / (2 * (nlat - 1))))

    theta = np.linspace(0.0, np.pi, nlat + 1)[1:-1]  # interior latitudes (poles separate)
    phi = np.linspace(0.0, 2.0 * np.pi, nlon, endpoint=False)
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack(
        [
            (st * np.cos(phi)[None, :]).ravel(),
            (st * np.sin(phi)[None, :]).ravel(),
            np.broadcast_to(ct, (nlat - 1, nlon)).ravel(),
        ],
        axis=1,
    )
    d = np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])  # unit directions

    # r = R (1 + A s(d)), s a sum of sines of d . w_k normalised so |s| <= 1: smooth, seeded.
    rng = np.random.default_rng(seed)
    k = 6
    w = rng.normal(size=(k, 3))
    w *= (rng.uniform(4.0, 10.0, size=k) / np.linalg.norm(w, axis=1))[:, None]
    phase = rng.uniform(0.0, 2.0 * np.pi, size=k)
    amp = rng.uniform(0.5, 1.0, size=k)
    amp /= amp.sum()
    s = (amp[None, :] * np.sin(d @ w.T + phase[None, :])).sum(axis=1)
    v = d * (RADIUS * (1.0 + AMPLITUDE * s))[:, None]

    north, south = 0, len(d) - 1
    idx = 1 + np.arange((nlat - 1) * nlon).reshape(nlat - 1, nlon)
    nxt = np.roll(idx, -1, axis=1)
    # Seen from outside, increasing phi runs counter-clockwise around +z, and theta runs
    # from the north pole down; these windings put the normals outward.
    cap_n = np.stack([np.full(nlon, north), idx[0], nxt[0]], axis=1)
    cap_s = np.stack([np.full(nlon, south), nxt[-1], idx[-1]], axis=1)
    a, b = idx[:-1], nxt[:-1]  # upper ring
    c, e = idx[1:], nxt[1:]  # lower ring
    quads_1 = np.stack([a, c, e], axis=-1).reshape(-1, 3)
    quads_2 = np.stack([a, e, b], axis=-1).reshape(-1, 3)
    f = np.vstack([cap_n, quads_1, quads_2, cap_s]).astype(np.int64)

    # Sanity: outward (positive signed volume) and genuinely non-convex.
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    signed = np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum() / 6.0
    assert signed > 0, "faces are wound inward"
    return v, f


def write_obj(path: Path, v, f) -> None:
    import numpy as np

    with open(path, "w") as fh:
        fh.write(f"# graspy benchmark bumpy sphere, seed {SEED}: {len(v)} vertices, {len(f)} faces\n")
        np.savetxt(fh, v, fmt="v %.10g %.10g %.10g")
        np.savetxt(fh, f + 1, fmt="f %d %d %d")


def write_stl(path: Path, v, f) -> None:
    import numpy as np

    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    rec = np.zeros(len(f), dtype=[("n", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"] = n
    rec["v"] = tri
    with open(path, "wb") as fh:
        fh.write(b"graspy benchmark bumpy sphere".ljust(80, b" "))
        fh.write(np.uint32(len(f)).tobytes())
        fh.write(rec.tobytes())


def hull_share(v) -> float:
    """Share of the vertices that lie on the convex hull (scipy; for the description only)."""
    try:
        from scipy.spatial import ConvexHull
    except ImportError:
        return float("nan")
    return len(ConvexHull(v).vertices) / len(v)


# --------------------------------------------------------------------------------------------
# Parent side.
# --------------------------------------------------------------------------------------------


def machine_info() -> dict:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem_mb = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    mem_mb = int(line.split()[1]) // 1024
    except OSError:
        pass
    return {
        "nproc": os.cpu_count(),
        "affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "cpu": cpu,
        "mem_mb": mem_mb,
        "python": platform.python_version(),
        "platform": platform.platform(),
    }


def package_versions() -> dict:
    out = {}
    code = (
        "import json, numpy, scipy, trimesh, graspy, graspy._core as c, os, time;"
        "so = c.__file__;"
        "print(json.dumps({'graspy': graspy.__version__, 'trimesh': trimesh.__version__,"
        " 'numpy': numpy.__version__, 'scipy': scipy.__version__,"
        " 'graspy_core': os.path.basename(so),"
        " 'graspy_core_mtime': time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(os.path.getmtime(so)))}))"
    )
    for _ in range(5):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if r.returncode == 0:
            out = json.loads(r.stdout)
            break
        time.sleep(10)
    return out


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def _rel_vec(a, b) -> float:
    import numpy as np

    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(a), np.linalg.norm(b), 1e-300))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--triangles", type=int, default=None, help="about this many triangles (default 1,000,000)")
    ap.add_argument("--quick", action="store_true", help="about 100,000 triangles (smoke run)")
    ap.add_argument("--out", type=Path, default=None, help="write the meshes here and keep them")
    ap.add_argument("--repeats", type=int, default=3, help="fresh-process runs per tool and format")
    ap.add_argument("--formats", default="obj,stl", help="comma-separated: obj, stl")
    ap.add_argument("--json", type=Path, default=None, help="also write every raw record here")
    ap.add_argument("--child", nargs=2, metavar=("TOOL", "PATH"), help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.child:
        _child(*args.child)
        return

    import numpy as np

    triangles = args.triangles or (100_000 if args.quick else 1_000_000)
    formats = [x.strip().lower() for x in args.formats.split(",") if x.strip()]
    tmp = None
    if args.out is None:
        tmp = tempfile.TemporaryDirectory(prefix="graspy-bench-")
        out_dir = Path(tmp.name)
    else:
        out_dir = args.out
        out_dir.mkdir(parents=True, exist_ok=True)

    bench_start = time.perf_counter()
    mi = machine_info()
    pv = package_versions()
    print(f"machine : {mi['nproc']} CPUs (affinity {mi['affinity']}), {mi['cpu']}, {mi['mem_mb']} MB RAM")
    print(f"          Python {mi['python']} on {mi['platform']}")
    print("packages: " + ", ".join(f"{k} {v}" for k, v in pv.items()))

    t = time.perf_counter()
    v, f = bumpy_sphere(triangles)
    gen_s = time.perf_counter() - t
    share = hull_share(v)
    paths = {}
    for fmt in formats:
        p = out_dir / f"bumpy_sphere_{len(f)}.{fmt}"
        t = time.perf_counter()
        {"obj": write_obj, "stl": write_stl}[fmt](p, v, f)
        paths[fmt] = p
        print(f"wrote   : {p} ({p.stat().st_size / 2**20:.1f} MiB, {time.perf_counter() - t:.1f} s)")
    print(
        f"mesh    : bumpy sphere, seed {SEED}, R = {RADIUS} m, amplitude {AMPLITUDE}: "
        f"{len(v):,} vertices, {len(f):,} triangles, closed, outward; "
        f"{100 * share:.1f}% of the vertices on the convex hull (generated in {gen_s:.1f} s)"
    )
    del v, f

    results: dict[str, dict[str, list[dict]]] = {}
    for fmt, p in paths.items():
        results[fmt] = {"graspy": [], "trimesh": []}
        for rep in range(args.repeats):
            # Alternate the order so neither tool always runs on a warm page cache first.
            order = ("graspy", "trimesh") if rep % 2 == 0 else ("trimesh", "graspy")
            for tool in order:
                rec = _run_child(tool, p)
                results[fmt][tool].append(rec)
                print(
                    f"  {fmt} {tool:7s} run {rep + 1}: load {rec['load_s']:.3f} s, "
                    f"analysis {rec['analysis_s']:.3f} s, total {rec['total_s']:.3f} s, "
                    f"peak {rec['peak_kb'] / 1024:.0f} MB, cpu {rec['cpu_s']:.1f} s",
                    flush=True,
                )

    # ---- the table ----
    print()
    print(f"median of {args.repeats} fresh-process runs, {triangles:,} requested triangles")
    hdr = f"{'tool':8s} {'format':6s} {'load s':>8s} {'analysis s':>10s} {'total s':>8s} {'peak MB':>8s} {'incr MB':>8s} {'base MB':>8s} {'cpu s':>6s}"
    print(hdr)
    print("-" * len(hdr))
    summary = {}
    for fmt, by_tool in results.items():
        for tool, runs in by_tool.items():
            row = {
                "load_s": _median(runs, "load_s"),
                "analysis_s": _median(runs, "analysis_s"),
                "total_s": _median(runs, "total_s"),
                "peak_mb": _median(runs, "peak_kb") / 1024,
                "incr_mb": statistics.median((r["peak_kb"] - r["baseline_kb"]) for r in runs) / 1024,
                "base_mb": _median(runs, "baseline_kb") / 1024,
                "cpu_s": _median(runs, "cpu_s"),
                "ru_maxrss_mb": _median(runs, "ru_maxrss_kb") / 1024,
            }
            summary.setdefault(fmt, {})[tool] = row
            print(
                f"{tool:8s} {fmt:6s} {row['load_s']:8.3f} {row['analysis_s']:10.3f} {row['total_s']:8.3f} "
                f"{row['peak_mb']:8.0f} {row['incr_mb']:8.0f} {row['base_mb']:8.0f} {row['cpu_s']:6.1f}"
            )
    print()
    print("ratios trimesh / graspy (> 1: graspy is faster / smaller)")
    print(f"{'format':6s} {'total time':>10s} {'peak MB':>8s} {'incr MB':>8s}  goal (>= {GOAL_SPEEDUP:g}x faster, <= memory)")
    verdicts = {}
    for fmt, s in summary.items():
        g, tm = s["graspy"], s["trimesh"]
        rt = tm["total_s"] / g["total_s"]
        rp = tm["peak_mb"] / g["peak_mb"]
        ri = tm["incr_mb"] / g["incr_mb"] if g["incr_mb"] > 0 else float("inf")
        met = rt >= GOAL_SPEEDUP and g["peak_mb"] <= tm["peak_mb"]
        verdicts[fmt] = met
        why = []
        if rt < GOAL_SPEEDUP:
            why.append(f"time {rt:.2f}x < {GOAL_SPEEDUP:g}x")
        if g["peak_mb"] > tm["peak_mb"]:
            why.append(f"peak {g['peak_mb']:.0f} MB > {tm['peak_mb']:.0f} MB")
        print(f"{fmt:6s} {rt:9.2f}x {rp:7.2f}x {ri:7.2f}x  {'MET' if met else 'NOT MET: ' + ', '.join(why)}")

    print()
    print("agreement (same file, graspy vs trimesh; relative differences)")
    for fmt, by_tool in results.items():
        g, tm = by_tool["graspy"][0], by_tool["trimesh"][0]
        dv = _rel(g["volume"], tm["volume"])
        dc = _rel_vec(g["center_of_mass"], tm["center_of_mass"]) if max(map(abs, tm["center_of_mass"])) > 0 else 0.0
        # The centre of mass is ~0 for a near-symmetric shape: compare it in units of the size.
        dc_abs = float(np.linalg.norm(np.subtract(g["center_of_mass"], tm["center_of_mass"]))) / RADIUS
        di = _rel_vec(g["inertia_per_mass"], tm["inertia_per_mass"])
        ok = dv < 1e-9
        print(
            f"{fmt:6s} volume graspy {g['volume']:.12e} m^3, trimesh {tm['volume']:.12e} m^3, "
            f"rel diff {dv:.1e} {'(ok)' if ok else '(DISAGREE > 1e-9)'}"
        )
        print(
            f"{'':6s} centre of mass |diff|/R {dc_abs:.1e} (rel {dc:.1e}); inertia/mass rel diff {di:.1e}; "
            f"faces graspy {g['faces']:,} / trimesh {tm['faces']:,}, vertices {g['vertices']:,} / {tm['vertices']:,}"
        )
        print(
            f"{'':6s} graspy: watertight {g['watertight']}, mass from {g['mass_source']}, shape {g['shape_class']}, "
            f"strategy {g['strategy']}, box fill {g['box_fill']:.3f}, non-convexity {g['non_convexity']:.3f}, "
            f"warnings {g['warnings'] or 'none'}"
        )

    print()
    print(f"benchmark wall time {time.perf_counter() - bench_start:.0f} s")
    if args.json:
        args.json.write_text(
            json.dumps(
                {"machine": mi, "packages": pv, "triangles": triangles, "summary": summary, "runs": results},
                indent=2,
            )
        )
        print(f"raw records: {args.json}")
    if tmp is not None:
        tmp.cleanup()


if __name__ == "__main__":
    main()
