"""Issue 22's varied synthetic stereo test set, shared by ``tests/test_stereo_testset.py`` and
``benches/bench_stereo.py``: seeded scenes that look more like real images than the notes'
design (notes/stereo-cns.md 6.1), all drawn by graspy's own renderer
(``_core.stereo_render_styled``):

* every shipped object (``objects/*.obj``) and, when ``../shared/objects-real`` exists, several
  real scanned meshes (``REAL_MESHES``), each resting upright at a uniform yaw;
* distances over the whole range: the object's image radius uniform between the radius at
  which it still fits well inside both images (``MAX_FILL`` of the half image height) and
  ``MIN_RADIUS_PX`` or the radius at the depth where 1 cm is ``DISPARITY_PRECISION_PX`` of
  disparity (0.81 m on the default rig), whichever is larger, at a uniform pixel with every
  vertex at least ``MARGIN`` px inside both images;
* a value-noise texture on the object (5-25 % of its albedo, 1-4 cm cells) and on the
  background plane (5-35 grey levels, 0.5-3 cm cells), the plane 0.25-1.0 m behind the object
  with moderate to dense clutter;
* the light's direction (anywhere in front of the camera) and strength (gain 0.6-1.2, ambient
  0.2-0.5), sensor noise (sigma 1-6 grey levels) and Gaussian blur (sigma 0.4-1.2 px);
* two or three clutter solids (shipped meshes other than the object) elsewhere in the image at depths around the
  object's, and in half of the scenes an occluder (a 4 cm bar standing upright) in front of the
  object covering a strip of it.

The rig is ``stereo.default_calibration()`` (the notes' 320 x 240 NAO-like pair).

Errors count symmetric twins as the same pose: the symmetries of each mesh are found here, from
the mesh alone, independently of the detector (``symmetries``): rotations about the vertex mean
that map the surface onto itself (half and quarter turns about the object's axes, and continuous
turns about an axis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from conftest import OBJECTS, REAL
from graspy import _core, load_mesh, stereo

SEED = 2222
MIN_RADIUS_PX = 16.0
#: The largest depth's disparity precision: 1 cm of depth is this many px of disparity there
#: (the refinement's precision on the notes' design is about 0.2 px, notes 6.3), so that the
#: goal of 1 cm can be met anywhere in the range.
DISPARITY_PRECISION_PX = 0.25
MAX_FILL = 0.4
MARGIN = 4.0
#: Real scans used when ../shared/objects-real exists (a can, a flat box, a mug, a bottle, a book).
REAL_MESHES = (
    "ycb_007_tuna_fish_can.obj",
    "ycb_008_pudding_box.obj",
    "ycb_025_mug.obj",
    "ycb_021_bleach_cleanser.obj",
    "ocrtoc_book_1.ply",
)
CLUTTER_MESHES = ("block.obj", "box_d.obj", "cyl_short_i.obj", "bottle.obj", "sphere.obj")
SCENES_PER_OBJECT = 3
#: The goals of issue 22: within 1 cm and 5 degrees.
POSITION_TOLERANCE = 0.01
ANGLE_TOLERANCE_DEG = 5.0


def object_paths() -> list[Path]:
    """Every shipped object, then the real meshes that are present."""
    paths = sorted(OBJECTS.glob("*.obj"))
    if REAL.is_dir():
        paths += [REAL / name for name in REAL_MESHES if (REAL / name).exists()]
    return paths


@cache
def mesh_of(path: Path) -> Any:
    return load_mesh(path)


def rot_axis_angle(axis: Any, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def project(camera: dict[str, Any], points_world: np.ndarray) -> np.ndarray:
    t = np.asarray(camera["T_world_camera"], dtype=float)
    p = (points_world - t[:3, 3]) @ t[:3, :3]
    return np.stack([camera["fx"] * p[:, 0] / p[:, 2] + camera["cx"], camera["fy"] * p[:, 1] / p[:, 2] + camera["cy"], p[:, 2]], axis=1)


def inside(calibration: stereo.Calibration, points_world: np.ndarray, margin: float) -> bool:
    for c in calibration.cameras:
        p = project(c, points_world)
        if not (
            np.all(p[:, 2] > 0.05)
            and np.all(p[:, 0] >= margin)
            and np.all(p[:, 0] <= c["width"] - 1 - margin)
            and np.all(p[:, 1] >= margin)
            and np.all(p[:, 1] <= c["height"] - 1 - margin)
        ):
            return False
    return True


def place(calibration: stereo.Calibration, vertices: np.ndarray, rotation: np.ndarray, u: float, v: float, depth: float) -> np.ndarray:
    """The pose (4x4, world) with the given rotation whose vertex mean lies at pixel (u, v) of the
    first camera, `depth` m along its axis."""
    cam = calibration.cameras[0]
    t = np.asarray(cam["T_world_camera"], dtype=float)
    ray = np.array([(u - cam["cx"]) / cam["fx"], (v - cam["cy"]) / cam["fy"], 1.0])
    centre_world = t[:3, :3] @ (ray * depth) + t[:3, 3]
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = centre_world - rotation @ vertices.mean(axis=0)
    return pose


@dataclass
class Scene:
    path: Path
    index: int
    pose: np.ndarray
    images: list[np.ndarray]
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.path.stem}#{self.index}"


def make_scene(path: Path, index: int, calibration: stereo.Calibration | None = None, *, empty: bool = False) -> Scene:
    """Scene `index` of the object at `path`: every random choice from
    ``numpy.random.default_rng([SEED, hash of the name, index])``; with `empty`, the same scene
    without the object (for false alarms)."""
    calibration = calibration or stereo.default_calibration()
    rng = np.random.default_rng([SEED, sum(path.stem.encode()) * 131 + len(path.stem), index])
    mesh = mesh_of(path)
    vertices = np.asarray(mesh.vertices, dtype=float)
    centre = vertices.mean(axis=0)
    radius = float(np.linalg.norm(vertices - centre, axis=1).max())
    cam = calibration.cameras[0]
    f = 0.5 * (cam["fx"] + cam["fy"])
    baseline = float(np.linalg.norm(np.asarray(calibration.cameras[1]["T_world_camera"])[:3, 3] - np.asarray(cam["T_world_camera"])[:3, 3]))
    far = min(radius * f / MIN_RADIUS_PX, math.sqrt(POSITION_TOLERANCE * baseline * f / DISPARITY_PRECISION_PX))
    # A large object (the 30 cm bar) fills more of the image at the far end already.
    near = min(radius * f / (MAX_FILL * cam["height"] / 2), 0.75 * far)
    pose = None
    for _ in range(200):
        rho = rng.uniform(radius * f / far, radius * f / near)
        depth = radius * f / rho
        yaw = rng.uniform(0, 2 * math.pi)
        rotation = rot_axis_angle([0, 0, 1], yaw)
        u = rng.uniform(rho, cam["width"] - 1 - rho)
        v = rng.uniform(rho, cam["height"] - 1 - rho)
        candidate = place(calibration, vertices, rotation, u, v, depth)
        if inside(calibration, vertices @ candidate[:3, :3].T + candidate[:3, 3], MARGIN):
            pose = candidate
            break
    assert pose is not None, f"{path.name}: no pose inside both images"
    extras: list[tuple[Any, np.ndarray, float]] = []
    # Clutter solids away from the object, at depths around its own.
    for _ in range(int(rng.integers(2, 4))):
        # Other objects than the one sought (a second copy of it would be a second answer).
        others = [c for c in CLUTTER_MESHES if c != path.name]
        cpath = OBJECTS / others[int(rng.integers(len(others)))]
        cmesh = mesh_of(cpath)
        cv = np.asarray(cmesh.vertices, dtype=float)
        crad = float(np.linalg.norm(cv - cv.mean(axis=0), axis=1).max())
        for _ in range(50):
            cdepth = depth * rng.uniform(0.8, 1.4)
            cu, cvv = rng.uniform(0, cam["width"]), rng.uniform(0, cam["height"])
            gap = (radius * f / depth + crad * f / cdepth) * 1.15
            if math.hypot(cu - u, cvv - v) > gap:
                extras.append(
                    (cmesh, place(calibration, cv, rot_axis_angle([0, 0, 1], rng.uniform(0, 6.3)), cu, cvv, cdepth), rng.uniform(0.5, 1.0))
                )
                break
    occluded = bool(rng.random() < 0.5)
    if occluded:
        # A 4 cm bar standing upright in front of the object, over a strip of it.
        bar = mesh_of(OBJECTS / "cyl_long_k.obj")
        bv = np.asarray(bar.vertices, dtype=float)
        odepth = depth - radius - rng.uniform(0.03, 0.12)
        if odepth > 0.12:
            side = rng.choice([-1.0, 1.0])
            ou = u + side * rng.uniform(0.45, 0.85) * radius * f / depth
            extras.append((bar, place(calibration, bv, np.eye(3), ou, v, odepth), rng.uniform(0.5, 1.0)))
        else:
            occluded = False
    theta, phi = rng.uniform(0, 2 * math.pi), rng.uniform(0.2, 1.2)
    light = [math.sin(phi) * math.cos(theta), math.sin(phi) * math.sin(theta), math.cos(phi)]
    params = {
        "depth": float(depth),
        "radius_px": float(radius * f / depth),
        "light": light,
        "ambient": float(rng.uniform(0.2, 0.5)),
        "gain": float(rng.uniform(0.6, 1.2)),
        "object_texture": float(rng.uniform(0.05, 0.25)),
        "texture_cell": float(rng.uniform(0.01, 0.04)),
        "background_texture": float(rng.uniform(5, 35)),
        "background_cell": float(rng.uniform(0.005, 0.03)),
        "blur": float(rng.uniform(0.4, 1.2)),
        "noise": float(rng.uniform(1, 6)),
        "clutter": [int(rng.integers(8, 26)), int(rng.integers(4, 16)), int(rng.integers(3, 9))],
        "background": float(depth + rng.uniform(0.25, 1.0)),
        "occluded": occluded,
        "solids": len(extras),
    }
    drawn = pose.copy()
    if empty:
        # Behind the cameras, where the renderer draws nothing.
        drawn[:3, 3] = np.asarray(cam["T_world_camera"])[:3, :3] @ [0.0, 0.0, -10.0] + np.asarray(cam["T_world_camera"])[:3, 3]
    images = _core.stereo_render_styled(
        mesh._core,
        calibration.to_json(),
        np.ascontiguousarray(drawn),
        [(m._core, np.ascontiguousarray(p), a) for m, p, a in extras],
        params["clutter"],
        params["background"],
        int(rng.integers(2**31)),
        light,
        params["ambient"],
        params["gain"],
        params["object_texture"],
        params["texture_cell"],
        params["background_texture"],
        params["background_cell"],
        params["blur"],
        params["noise"],
    )
    return Scene(path, index, pose, [im.astype(np.float32) for im in images], params)


def scenes(per_object: int = SCENES_PER_OBJECT) -> list[Scene]:
    return [make_scene(p, k) for p in object_paths() for k in range(per_object)]


# --- symmetric twins, from the mesh alone -------------------------------------------------------


@cache
def surface_samples(path: Path, n: int = 20000) -> np.ndarray:
    mesh = mesh_of(path)
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces, dtype=np.int64)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    rng = np.random.default_rng(7)
    k = rng.choice(len(f), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    return (1 - s)[:, None] * a[k] + (s * (1 - r2))[:, None] * b[k] + (s * r2)[:, None] * c[k]


def _maps_onto_itself(path: Path, rotation: np.ndarray) -> bool:
    from scipy.spatial import cKDTree

    pts = surface_samples(path)
    centre = np.asarray(mesh_of(path).vertices, dtype=float).mean(axis=0)
    radius = float(np.linalg.norm(pts - centre, axis=1).max())
    moved = (pts[::10] - centre) @ rotation.T + centre
    d, _ = cKDTree(pts).query(moved)
    return bool(np.mean(d) < 0.02 * radius and np.quantile(d, 0.95) < 0.05 * radius)


@cache
def symmetries(path: Path) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """(discrete rotations, continuous axes) of the mesh about its vertex mean, in object
    coordinates: the identity and every half or quarter turn about x, y, z that maps the surface
    onto itself; and each of x, y, z about which turns of 10, 25 and 50 degrees all do."""
    axes = [np.eye(3)[k] for k in range(3)]
    continuous = [a for a in axes if all(_maps_onto_itself(path, rot_axis_angle(a, math.radians(t))) for t in (10, 25, 50))]
    discrete = [np.eye(3)]
    for a in axes:
        for angle in (math.pi / 2, math.pi, 3 * math.pi / 2):
            r = rot_axis_angle(a, angle)
            if _maps_onto_itself(path, r):
                discrete.append(r)
    # Close the set under composition (a box's half turns form a group of four already).
    closed = list(discrete)
    for r1 in discrete:
        for r2 in discrete:
            r = r1 @ r2
            if all(np.abs(r - q).max() > 1e-6 for q in closed) and _maps_onto_itself(path, r):
                closed.append(r)
    return closed, continuous


def pose_error(path: Path, truth: np.ndarray, found: np.ndarray) -> tuple[float, float]:
    """(position error of the vertex mean, m; rotation error, degrees), the smallest over the
    mesh's symmetric twins."""
    centre = np.asarray(mesh_of(path).vertices, dtype=float).mean(axis=0)
    position = float(np.linalg.norm((found[:3, :3] @ centre + found[:3, 3]) - (truth[:3, :3] @ centre + truth[:3, 3])))
    discrete, continuous = symmetries(path)
    if len(continuous) >= 2:
        return position, 0.0
    best = math.inf
    for g in discrete:
        rt = truth[:3, :3] @ g
        if continuous:
            a = continuous[0]
            cos = float(np.clip((rt @ a) @ (found[:3, :3] @ a), -1, 1))
            angle = math.degrees(math.acos(cos))
        else:
            cos = float(np.clip((np.trace(rt.T @ found[:3, :3]) - 1) / 2, -1, 1))
            angle = math.degrees(math.acos(cos))
        best = min(best, angle)
    return position, best


def correct(scene: Scene, found: np.ndarray) -> bool:
    position, angle = pose_error(scene.path, scene.pose, found)
    return position <= POSITION_TOLERANCE and angle <= ANGLE_TOLERANCE_DEG


@dataclass
class Outcome:
    scene: str
    correct: bool
    #: Whether ``graspy detect`` would exit 0 (a pose reported as found).
    accepted: bool
    seconds: float
    position_error: float
    angle_error: float
    detail: dict[str, Any] = field(default_factory=dict)


def run(scene: Scene, options: stereo.DetectOptions | None = None) -> Outcome:
    """``stereo.detect`` at `options` (default: the defaults of ``graspy detect``) on one scene,
    with ``graspy detect``'s exit rule (``stereo.accepted``)."""
    import time

    mesh = mesh_of(scene.path)
    calibration = stereo.default_calibration()
    t = time.perf_counter()
    result = stereo.detect(mesh, calibration, scene.images, options or stereo.DetectOptions())
    seconds = time.perf_counter() - t
    best = np.asarray(result[0]["T_world_object"]) if result else np.eye(4)
    position, angle = pose_error(scene.path, scene.pose, best) if result else (math.inf, math.inf)
    ok = position <= POSITION_TOLERANCE and angle <= ANGLE_TOLERANCE_DEG
    accepted = stereo.accepted(result, stereo.DEFAULT_THRESHOLD)
    detail = {
        "response": result[0]["response"] if result else None,
        "confidence": result.confidence,
        "scores": [c["score"] for c in result.candidates],
    }
    return Outcome(scene.name, ok, accepted, seconds, position, angle, detail)


def summary(outcomes: list[Outcome]) -> dict[str, float]:
    n = max(len(outcomes), 1)
    return {
        "scenes": len(outcomes),
        "detection_rate": sum(o.correct for o in outcomes) / n,
        "wrong_accepted_rate": sum((not o.correct) and o.accepted for o in outcomes) / n,
        "median_seconds": float(np.median([o.seconds for o in outcomes])) if outcomes else 0.0,
    }
