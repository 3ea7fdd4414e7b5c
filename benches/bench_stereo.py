"""Stereo contour detection (seed 003 section 4.1, issue 6): the steps of the detector against a
plain numpy implementation of the same steps on the same data, in the same run.

    python benches/bench_stereo.py [--repeats 20]

On a 640 x 480 synthetic pair of the shipped cup (graspy render's clutter, seed 0):

* cns image of one 640 x 480 image: graspy's core vs numpy (whole-image slicing);
* rasterising the cup's contour at one pose in one camera: graspy vs numpy (the same visible-face
  rule, projection and 2 px sampling, vectorised), as seed 003 rasterises it (no occlusion test:
  its contour is the front/back and label rule only, notes section 2), and with graspy's
  occlusion test (the detector's default for refinement; numpy has no counterpart), and
  sparse as seed 003's figure is (one point per contour edge, at its midpoint: spacing inf);
* responses: one 16 x 16 block of shifts, per contour point per shift: graspy vs numpy (gather
  and square, vectorised over points and shifts);
* a full global search of the pair (graspy detect: 64 x 48 blocks, depths 0.3-0.8 m, one upright
  orientation, the cup symmetric about z, refinement of the best): graspy only; the numpy figure
  is SCALED from its per-block cost times the number of blocks the search evaluates (it is too
  slow to run whole), and said so.

With ``--testset`` it runs ``graspy detect``'s default settings on issue 22's varied synthetic
test set instead (``tests/stereo_testset.py``, shared with ``tests/test_stereo_testset.py``):
the detection rate (within 1 cm and 5 degrees, symmetric twins counted the same), the rate of
wrong poses reported as found (exit 0) and the time per detection, for the shipped objects and
for the real scans of ``../shared/objects-real`` when present.

Seed 003's figures on a 1.6 GHz Atom: 1.2 ms per cns image, 28 us per rasterisation, 1 us per
contour evaluated in 8 x 8 blocks, 320 ms per global search; issue 6's goals are 10x better than
each. graspy's timings are measured inside the core (stereo_profile), numpy's in Python.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

from graspy import _core, load_mesh, stereo  # noqa: E402
from graspy.defaults import DEFAULT_CREASE_DEG as CREASE_DEG  # noqa: E402

SEED_FIGURES = {"cns": 1.2e-3, "raster": 28e-6, "contour_8x8": 1e-6, "search": 0.320}


def best_of(f, repeats: int) -> float:
    b = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        b = min(b, time.perf_counter() - t)
    return b


def cns_numpy(grey: np.ndarray, sigma: float) -> np.ndarray:
    g = grey.astype(np.float64)
    a, b, c = g[:-2], g[1:-1], g[2:]
    col = a + 2 * b + c  # [1 2 1] down the rows
    sx = col[:, 2:] - col[:, :-2]
    rd = c - a
    sy = rd[:, :-2] + 2 * rd[:, 1:-1] + rd[:, 2:]
    blur = lambda x: x[:-2] + 2 * x[1:-1] + x[2:]  # noqa: E731
    mu = blur(blur(g).T).T[:, :] / 16.0
    m2 = blur(blur(g * g).T).T / 16.0
    var = np.maximum(m2 - mu * mu, 0.0)
    d = np.sqrt(var + sigma * sigma)
    out = np.zeros(grey.shape + (2,))
    out[1:-1, 1:-1, 0] = math.sqrt(2) / 16 * sx / d
    out[1:-1, 1:-1, 1] = math.sqrt(2) / 16 * sy / d
    return out


def raster_numpy(v: np.ndarray, f: np.ndarray, edges: np.ndarray, pose: np.ndarray, cam: dict, spacing: float):
    camera_object = np.linalg.inv(np.asarray(cam["T_world_camera"])) @ pose
    viewpoint = np.linalg.inv(camera_object)[:3, 3]
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    n = np.cross(p1 - p0, p2 - p0)
    visible = n @ viewpoint > np.einsum("ij,ij->i", n, p0)
    f0, f1 = edges[:, 2], edges[:, 3]
    inner = f1 >= 0
    v0 = visible[f0]
    v1 = inner & visible[np.maximum(f1, 0)]
    # graspy's rule (notes section 2 plus creases): front/back edges, boundary edges of front
    # faces, and edges between front faces bent by more than the crease angle (the cup has one
    # label).
    n0, n1 = n[f0], n[np.maximum(f1, 0)]
    cos = np.einsum("ij,ij->i", n0, n1) / (np.linalg.norm(n0, axis=1) * np.linalg.norm(n1, axis=1))
    sharp = inner & (np.arccos(np.clip(cos, -1.0, 1.0)) > math.radians(CREASE_DEG))
    e = edges[(v0 != v1) | (v0 & v1 & sharp)][:, :2]
    pc = v @ camera_object[:3, :3].T + camera_object[:3, 3]
    uv = np.c_[cam["fx"] * pc[:, 0] / pc[:, 2] + cam["cx"], cam["fy"] * pc[:, 1] / pc[:, 2] + cam["cy"]]
    a, b = uv[e[:, 0]], uv[e[:, 1]]
    d = b - a
    length = np.linalg.norm(d, axis=1)
    count = np.maximum(np.floor(length / spacing), 1).astype(int)
    idx = np.repeat(np.arange(len(e)), count)
    k = np.arange(len(idx)) - np.repeat(np.cumsum(count) - count, count)
    t = (k + 0.5) / count[idx]
    pts = np.rint(a[idx] + t[:, None] * d[idx])
    normals = np.c_[-d[idx, 1], d[idx, 0]] / length[idx, None]
    inside = (pts[:, 0] >= 0) & (pts[:, 1] >= 0) & (pts[:, 0] <= cam["width"] - 1) & (pts[:, 1] <= cam["height"] - 1)
    return pts[inside].astype(int), normals[inside], int((~inside).sum())


def mesh_edges(f: np.ndarray) -> np.ndarray:
    pairs = {}
    for fi, t in enumerate(f):
        for k in range(3):
            a, b = int(t[k]), int(t[(k + 1) % 3])
            pairs.setdefault((min(a, b), max(a, b)), []).append(fi)
    return np.array([(a, b, fs[0], fs[1] if len(fs) > 1 else -1) for (a, b), fs in sorted(pairs.items())])


def block_numpy(points: np.ndarray, normals: np.ndarray, clipped: int, cns: np.ndarray) -> np.ndarray:
    h, w = cns.shape[:2]
    pad = 64
    padded = np.zeros((h + 2 * pad, w + 2 * pad, 2))
    padded[pad:-pad, pad:-pad] = cns
    dy, dx = np.mgrid[-8:8, -8:8]
    u = points[:, 0, None, None] + dx[None] + pad
    v = points[:, 1, None, None] + dy[None] + pad
    c = padded[v, u]
    dots = normals[:, None, None, 0] * c[..., 0] + normals[:, None, None, 1] * c[..., 1]
    return (dots * dots).sum(axis=0) / (len(points) + clipped)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--testset", action="store_true", help="issue 22's test set at default settings instead")
    parser.add_argument("--per-object", type=int, default=3, help="scenes per object in --testset")
    args = parser.parse_args()
    if args.testset:
        testset(args.per_object)
        return
    print(f"machine : {os.cpu_count()} CPUs, Python {platform.python_version()}; load average at start {os.getloadavg()[0]:.2f}")
    calibration = stereo.default_calibration(width=640, height=480, f=544.0)
    mesh = load_mesh(REPO / "objects" / "cup.obj")
    pose = np.eye(4)
    pose[:3, 3] = (0.02, 0.03, 0.0)
    images = [im.astype(np.float32) for im in stereo.render(mesh, calibration, pose, seed=0)]
    t_cns, t_raster, t_block, points, clipped, t_seed_raster, seed_points = _core.stereo_profile(
        mesh._core, calibration.to_json(), images, 10.0, pose, stereo.DEFAULT_SPACING, args.repeats
    )
    # Seed 003's sparse contour: one point per contour edge, at its midpoint (spacing inf).
    *_, t_sparse_raster, sparse_points = _core.stereo_profile(mesh._core, calibration.to_json(), images, 10.0, pose, math.inf, args.repeats)
    # numpy, the same steps on the same data.
    grey = images[0]
    c_np = cns_numpy(grey, 10.0)
    c_core = stereo.cns_image(grey, 10.0)
    agree_cns = float(np.abs(c_np - c_core).max())
    n_cns = best_of(lambda: cns_numpy(grey, 10.0), max(3, args.repeats // 4))
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces, dtype=np.int64)
    edges = mesh_edges(f)
    cam = calibration.cameras[0]
    pts, normals, n_clipped = raster_numpy(v, f, edges, pose, cam, stereo.DEFAULT_SPACING)
    n_raster = best_of(lambda: raster_numpy(v, f, edges, pose, cam, stereo.DEFAULT_SPACING), args.repeats)
    n_sparse_raster = best_of(lambda: raster_numpy(v, f, edges, pose, cam, math.inf), args.repeats)
    core_points, _, core_clipped = stereo.contours(mesh, calibration, pose)[0]
    seed_rule_points = stereo.contours(mesh, calibration, pose, occlusion=False)[0][0]
    same = len(seed_rule_points) == len(pts) and bool(np.all(np.asarray(seed_rule_points) == pts))
    n_block = best_of(lambda: block_numpy(pts, normals, n_clipped, c_np), max(3, args.repeats // 2))
    options = stereo.DetectOptions(depth=(0.3, 0.8), symmetric="z", top=1)
    found = stereo.detect(mesh, calibration, images, options)
    t_search = best_of(lambda: stereo.detect(mesh, calibration, images, options), 5)
    error = float(np.linalg.norm(np.asarray(found[0]["position"]) - pose[:3, 3]))
    # The search's block evaluations: 10 x 10 blocks x depth steps x 2 cameras, each 64 x 48 shifts.
    r_img = 544.0 * 0.064 / 0.5
    depths, z = 0, 0.3
    while z <= 0.8:
        depths += 1
        z *= 1 + 6 * z / (0.064 * 544.0)
    blocks_16 = 100 * depths * 2 * 12
    n_search_scaled = blocks_16 * n_block * (points / max(len(pts), 1))

    rows = [
        ("cns 640x480", t_cns, n_cns, SEED_FIGURES["cns"]),
        (f"rasterise the cup, one camera, seed 003's rule ({seed_points} points)", t_seed_raster, n_raster, SEED_FIGURES["raster"]),
        (f"  with graspy's occlusion test ({points} points, {clipped} clipped)", t_raster, None, SEED_FIGURES["raster"]),
        (f"  sparse, one point per edge as seed 003 ({sparse_points} points)", t_sparse_raster, n_sparse_raster, SEED_FIGURES["raster"]),
        ("16x16 block of responses", t_block, n_block, None),
        ("  per contour point per shift", t_block / (points * 256), n_block / (len(pts) * 256), None),
        ("  per shifted contour (seed 003: 1 us in 8x8 blocks)", t_block / 256, n_block / 256, SEED_FIGURES["contour_8x8"]),
        ("  per whole 8x8 block (64 shifted contours)", t_block / 4, n_block / 4, None),
        (f"global search of the pair (best within {error * 1000:.1f} mm)", t_search, n_search_scaled, SEED_FIGURES["search"]),
    ]
    print(
        f"cns agreement with numpy: max difference {agree_cns:.1e}; seed 003's contour (no occlusion test): "
        f"graspy {len(seed_rule_points)} points, numpy {len(pts)} (+{n_clipped} clipped), "
        f"{'the same points' if same else 'DIFFERENT points'}; with graspy's occlusion test "
        f"{len(core_points)} (+{core_clipped} clipped)"
    )
    print(f"{'step':58s} {'graspy':>11s} {'numpy':>11s} {'ratio':>7s} {'seed 003':>10s} {'10x seed?':>9s}")
    for name, g, n, seed in rows:
        met = "-" if seed is None else ("yes" if g <= seed / 10 else "no")
        seed_text = "-" if seed is None else f"{seed * 1e6:.0f} us"
        fmt = (lambda x: f"{x * 1e9:9.3f}ns") if g < 1e-7 else (lambda x: f"{x * 1e6:9.2f}us")
        numpy_text, ratio = ("-", "-") if n is None else (fmt(n), f"{n / g:6.0f}x")
        print(f"{name:58s} {fmt(g):>11s} {numpy_text:>11s} {ratio:>7s} {seed_text:>10s} {met:>9s}")
    print(
        f"(the numpy global search is SCALED: {blocks_16} 16x16 block evaluations over {depths} depths, not run;"
        f" image radius about {r_img:.0f} px)"
    )
    print(f"load average at the end {os.getloadavg()[0]:.2f} (a busy machine inflates every figure)")


def testset(per_object: int) -> None:
    import stereo_testset as T

    print(f"machine : {os.cpu_count()} CPUs; load average at start {os.getloadavg()[0]:.2f}")
    groups: dict[str, list] = {"shipped": [], "real": []}
    for path in T.object_paths():
        for k in range(per_object):
            o = T.run(T.make_scene(path, k))
            groups["shipped" if path.parent == T.OBJECTS else "real"].append(o)
            flag = "ok   " if o.correct else ("WRONG, exit 0" if o.accepted else "wrong, exit 1")
            print(f"  {o.scene:28s} {flag:14s} {o.position_error * 1000:8.1f} mm {o.angle_error:6.1f} deg {o.seconds * 1000:8.0f} ms")
    print(f"{'objects':10s} {'scenes':>6s} {'found':>7s} {'wrong, exit 0':>14s} {'median ms':>10s} {'mean ms':>8s}")
    for name, outs in [*groups.items(), ("all", groups["shipped"] + groups["real"])]:
        if outs:
            s = T.summary(outs)
            mean = sum(o.seconds for o in outs) / len(outs)
            print(
                f"{name:10s} {len(outs):6d} {s['detection_rate'] * 100:6.1f}% {s['wrong_accepted_rate'] * 100:13.1f}% "
                f"{s['median_seconds'] * 1000:10.0f} {mean * 1000:8.0f}"
            )
    print(f"load average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
