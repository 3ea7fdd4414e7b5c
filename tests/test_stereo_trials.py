"""Issue 6's statistical acceptance tests for the stereo detector (notes/stereo-cns.md 6.3-6.5),
on seeded synthetic cluttered scenes (``stereo.render``, the notes' 320 x 240 rig).

Scenes. Each trial draws, from ``numpy.random.default_rng([SEED, kind, trial])``, an upright pose
(object z along world z, a uniform yaw) whose centre lies at a depth of 0.33-0.55 m along the
left camera's axis (the notes' design, 6.1) and at a uniform pixel of the left image, redrawn
until every vertex projects at least ``MARGIN`` px inside both images; then a fresh
moderate-clutter background with its own render seed. Objects: cyl_j (the notes' "mug body"
case, a closed cylinder), box_c and the shipped cup (open top, handle, 4 mm walls).

Errors. Position: the distance between the found and the true position of the object's centre
(the mesh's vertex mean, which the detector rotates about; for the cup its projection on the
body axis x = y = 0, so that the yaw, which ``symmetric="z"`` neither searches nor refines and
the handle only weakly constrains, does not count). Rotation: for the cup (``symmetric="z"``) the
angle between the object z axes; for box_c the full rotation angle in refinement, and in the
global search the angle modulo the box's symmetries (identity and the half turns about its x, y,
z axes: the box looks the same after each).

(a) Refinement: from the true pose moved 5 mm in a random direction, or rotated 5 degrees about a
random axis through the centre, ``detect(..., DetectOptions(init_pose=start))`` ends within 5 mm
and 5 degrees in at least 90 % of 20 trials per kind and object.

(b) Global search (upright, 12 yaws unless symmetric): the best detection is within 1 cm and 10
degrees in at least 10 of 12 scenes; and on empty scenes (``with_object=False``) no best pose's
confidence reaches the CLI's default ``--threshold``. The search covers the workspace's depths
(0.28-0.60 m: the scenes' with 5 cm to spare, as a user gives ``--depth``); issue 22's
``tests/test_stereo_testset.py`` tests the default depths.

Runtime: about 40 s for the whole file on 2 CPUs (rendering about 0.15 s a scene,
refinement about 20 ms, a search 0.1-0.4 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
import pytest
from conftest import OBJECTS
from graspy import load_mesh, stereo

SEED = 6006
MARGIN = 6.0  # px: every vertex at least this far inside both images
DEPTHS = (0.33, 0.55)  # m along the left camera's axis: the notes' design, section 6.1
REFINE_TRIALS = 20
SEARCH_SCENES = 12
EMPTY_SEEDS = (101, 102, 103, 104, 105, 106)
#: Objects under test (objects/NAME.obj) and the symmetry passed to the detector.
OBJECTS_UNDER_TEST = {"cup": "z", "box_c": "none", "cyl_j": "z"}
KINDS = {"translation": 1, "rotation": 2, "search": 3}
#: Search depth ranges (m along the left camera's axis): DetectOptions' default and the workspace's.
SEARCH_DEPTHS = {"workspace": (DEPTHS[0] - 0.05, DEPTHS[1] + 0.05)}
REFINE_GOAL = math.ceil(0.9 * REFINE_TRIALS)
SEARCH_GOAL = 10
BOX_SYMMETRIES = [np.diag(d) for d in ([1.0, 1, 1], [1.0, -1, -1], [-1.0, 1, -1], [-1.0, -1, 1])]


@cache
def setup(name: str) -> tuple[Any, stereo.Calibration, np.ndarray]:
    """The mesh, the default rig and the point whose position error counts (object frame)."""
    mesh = load_mesh(OBJECTS / f"{name}.obj")
    centre = np.asarray(mesh.vertices, dtype=float).mean(axis=0)
    point = np.array([0.0, 0.0, centre[2]]) if OBJECTS_UNDER_TEST[name] == "z" else centre
    return mesh, stereo.default_calibration(), point


def rot_axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def project(camera: dict[str, Any], points_world: np.ndarray) -> np.ndarray:
    t = np.asarray(camera["T_world_camera"], dtype=float)
    p = (points_world - t[:3, 3]) @ t[:3, :3]  # into the camera frame
    return np.stack([camera["fx"] * p[:, 0] / p[:, 2] + camera["cx"], camera["fy"] * p[:, 1] / p[:, 2] + camera["cy"], p[:, 2]], axis=1)


def inside_both(calibration: stereo.Calibration, points_world: np.ndarray) -> bool:
    for cam in calibration.cameras:
        uvz = project(cam, points_world)
        if not (
            (uvz[:, 2] > 0.05).all()
            and (uvz[:, 0] >= MARGIN).all()
            and (uvz[:, 1] >= MARGIN).all()
            and (uvz[:, 0] <= cam["width"] - 1 - MARGIN).all()
            and (uvz[:, 1] <= cam["height"] - 1 - MARGIN).all()
        ):
            return False
    return True


def seeded_pose(name: str, rng: np.random.Generator) -> np.ndarray:
    """An upright pose with a uniform yaw, its vertex mean at a uniform pixel of the left image and
    a depth in DEPTHS, fully inside both images (redrawn until it is)."""
    mesh, calibration, _ = setup(name)
    vertices = np.asarray(mesh.vertices, dtype=float)
    centre = vertices.mean(axis=0)
    left = calibration.cameras[0]
    t_wc = np.asarray(left["T_world_camera"], dtype=float)
    for _ in range(1000):
        yaw = rng.uniform(0, 2 * math.pi)
        u, v = rng.uniform(0, left["width"] - 1), rng.uniform(0, left["height"] - 1)
        z = rng.uniform(*DEPTHS)
        c_cam = np.array([(u - left["cx"]) / left["fx"] * z, (v - left["cy"]) / left["fy"] * z, z])
        c_world = t_wc[:3, :3] @ c_cam + t_wc[:3, 3]
        pose = np.eye(4)
        pose[:3, :3] = rot_axis_angle(np.array([0.0, 0, 1]), yaw)
        pose[:3, 3] = c_world - pose[:3, :3] @ centre
        if inside_both(calibration, vertices @ pose[:3, :3].T + pose[:3, 3]):
            return pose
    raise AssertionError("no pose inside both images")


def random_unit(rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


def errors(name: str, truth: np.ndarray, found: np.ndarray, *, modulo_symmetry: bool) -> tuple[float, float]:
    """(position error in mm, rotation error in degrees) as described in the module docstring."""
    _, _, point = setup(name)
    position = float(np.linalg.norm((found[:3, :3] @ point + found[:3, 3]) - (truth[:3, :3] @ point + truth[:3, 3])))
    if OBJECTS_UNDER_TEST[name] == "z":
        angle = math.acos(float(np.clip(truth[:3, 2] @ found[:3, 2], -1.0, 1.0)))
    else:
        relative = truth[:3, :3].T @ found[:3, :3]
        candidates = BOX_SYMMETRIES if modulo_symmetry else BOX_SYMMETRIES[:1]
        angle = min(math.acos(float(np.clip((np.trace(relative @ s) - 1) / 2, -1.0, 1.0))) for s in candidates)
    return 1000 * position, math.degrees(angle)


@dataclass
class Trial:
    name: str
    kind: str
    trial: int
    render_seed: int
    truth: np.ndarray
    start: np.ndarray | None = None
    found: np.ndarray | None = None
    response: float = float("nan")
    responses: list[float] = field(default_factory=list)
    error_mm: float = float("inf")
    error_deg: float = float("inf")
    ok: bool = False

    def judged(self, found: list[dict[str, Any]], *, modulo_symmetry: bool, limits: tuple[float, float]) -> Trial:
        """This trial with the best of `found` and its errors against the truth, ok within `limits`
        (mm, degrees)."""
        self.found = np.asarray(found[0]["T_world_object"], dtype=float)
        self.responses = [float(d["response"]) for d in found]
        self.response = self.responses[0]
        self.error_mm, self.error_deg = errors(self.name, self.truth, self.found, modulo_symmetry=modulo_symmetry)
        self.ok = self.error_mm < limits[0] and self.error_deg < limits[1]
        return self

    def describe(self) -> str:
        t = self.truth
        yaw = math.degrees(math.atan2(t[1, 0], t[0, 0]))
        line = (
            f"{self.name} {self.kind} trial {self.trial} (render seed {self.render_seed}): truth t="
            f"{np.round(t[:3, 3], 4).tolist()} yaw={yaw:.1f}deg"
        )
        if self.found is not None:
            f = self.found
            line += (
                f"; found t={np.round(f[:3, 3], 4).tolist()} z-axis={np.round(f[:3, 2], 3).tolist()} "
                f"yaw={math.degrees(math.atan2(f[1, 0], f[0, 0])):.1f}deg"
            )
        return line + f"; error {self.error_mm:.1f} mm {self.error_deg:.1f} deg; responses {np.round(self.responses, 3).tolist()}"


def scene_images(name: str, truth: np.ndarray, render_seed: int, with_object: bool = True) -> list[np.ndarray]:
    mesh, calibration, _ = setup(name)
    return [im.astype(np.float32) for im in stereo.render(mesh, calibration, truth, seed=render_seed, with_object=with_object)]


def refinement_trial(name: str, kind: str, trial: int) -> Trial:
    rng = np.random.default_rng([SEED, KINDS[kind], trial])
    truth = seeded_pose(name, rng)
    render_seed = int(rng.integers(0, 2**31))
    mesh, calibration, _ = setup(name)
    start = truth.copy()
    if kind == "translation":
        start[:3, 3] += 0.005 * random_unit(rng)
    else:
        centre = np.asarray(mesh.vertices, dtype=float).mean(axis=0)
        about = np.eye(4)
        about[:3, :3] = rot_axis_angle(random_unit(rng), math.radians(5.0))
        about[:3, 3] = centre - about[:3, :3] @ centre  # a rotation about the centre, in object coordinates
        start = truth @ about
    images = scene_images(name, truth, render_seed)
    found = stereo.detect(mesh, calibration, images, stereo.DetectOptions(init_pose=start, symmetric=OBJECTS_UNDER_TEST[name]))
    return Trial(name, kind, trial, render_seed, truth, start).judged(found, modulo_symmetry=False, limits=(5.0, 5.0))


def search_trial(name: str, trial: int, depth: str = "workspace") -> Trial:
    rng = np.random.default_rng([SEED, KINDS["search"], trial])
    truth = seeded_pose(name, rng)
    render_seed = int(rng.integers(0, 2**31))
    mesh, calibration, _ = setup(name)
    images = scene_images(name, truth, render_seed)
    found = stereo.detect(mesh, calibration, images, stereo.DetectOptions(symmetric=OBJECTS_UNDER_TEST[name], depth=SEARCH_DEPTHS[depth]))
    return Trial(name, f"search ({depth} depths)", trial, render_seed, truth).judged(found, modulo_symmetry=True, limits=(10.0, 10.0))


def cli_default_threshold() -> float:
    from graspy.cli.app import detect

    (option,) = [p for p in detect.params if p.name == "threshold"]
    return float(option.default)


def summary(records: list[Trial]) -> str:
    failed = [r for r in records if not r.ok]
    head = f"{len(records) - len(failed)}/{len(records)} succeeded"
    return "\n".join([head, *(r.describe() for r in failed)])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["translation", "rotation"])
@pytest.mark.parametrize("name", list(OBJECTS_UNDER_TEST))
def test_refinement_converges_from_small_perturbations(name: str, kind: str) -> None:
    records = [refinement_trial(name, kind, k) for k in range(REFINE_TRIALS)]
    successes = sum(r.ok for r in records)
    assert successes >= REFINE_GOAL, summary(records)


@pytest.mark.slow
@pytest.mark.parametrize("depth", list(SEARCH_DEPTHS))
@pytest.mark.parametrize("name", list(OBJECTS_UNDER_TEST))
def test_global_search_finds_the_object_in_cluttered_scenes(name: str, depth: str) -> None:
    records = [search_trial(name, k, depth) for k in range(SEARCH_SCENES)]
    successes = sum(r.ok for r in records)
    assert successes >= SEARCH_GOAL, summary(records)


def empty_scene_responses(name: str, depth: str = "workspace") -> dict[int, float]:
    """The confidence of the search's best pose on each empty scene, by render seed (what
    ``graspy detect``'s ``--threshold`` applies to)."""
    mesh, calibration, _ = setup(name)
    best = {}
    for seed in EMPTY_SEEDS:
        images = scene_images(name, np.eye(4), seed, with_object=False)
        found = stereo.detect(
            mesh, calibration, images, stereo.DetectOptions(symmetric=OBJECTS_UNDER_TEST[name], depth=SEARCH_DEPTHS[depth])
        )
        best[seed] = round(found.confidence, 3)
    return best


def test_the_cli_threshold_default_is_the_library_one() -> None:
    assert cli_default_threshold() == stereo.DEFAULT_THRESHOLD


@pytest.mark.slow
@pytest.mark.parametrize("depth", list(SEARCH_DEPTHS))
@pytest.mark.parametrize("name", list(OBJECTS_UNDER_TEST))
def test_empty_scenes_stay_below_the_default_threshold(name: str, depth: str) -> None:
    threshold = cli_default_threshold()
    best = empty_scene_responses(name, depth)
    assert max(best.values()) < threshold, (threshold, best)
