"""Reaching a grasp: seed 003 section 5.1's reachability map, grasp selection against it, A*
approach paths and least-squares Bezier trajectories with splitting and re-planning, and seed
000 section 6.2.4.2's tactile corrections.

The robot comes in as data: an arm file (JSON, Denavit-Hartenberg joints with limits). The
numeric work is in the Rust core (``rust/graspy-core/src/approach``); formats and choices are in
``docs/approach.md``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy import __version__, _core
from graspy.errors import InputError, InputFileNotFoundError
from graspy.io import parse_json, read_text, write_atomic

FloatArray = npt.NDArray[np.float64]
MAP_SCHEMA = "graspy.reach_map"
SCHEMA_VERSION = 1
#: Seed 000 section 6.2.4.2's thresholds.
ALPHA_THRESHOLD = math.radians(2.0)
Z_THRESHOLD = 0.005


# ---- arms and maps ----


@dataclass(frozen=True)
class Arm:
    """A serial arm: name and DH joints (a, alpha, d, offset, lower, upper; m and rad).

    Checked by the core when made: ``core`` is the core's :class:`graspy._core.Arm`, which
    :func:`build_map` is given."""

    name: str
    joints: tuple[dict[str, float], ...]
    description: str = ""
    #: The core's arm, made from the fields above.
    core: _core.Arm = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        data = {"name": self.name, "description": self.description, "joints": list(self.joints)}
        object.__setattr__(self, "core", _core.Arm.from_dict(data))

    def to_json(self) -> str:
        """The arm as an arm file's JSON text."""
        return json.dumps({"name": self.name, "description": self.description, "joints": list(self.joints)})

    @property
    def reach(self) -> float:
        return self.core.reach


def arm_presets() -> list[str]:
    return list(_core.arm_presets())


def load_arm(path: str | os.PathLike[str]) -> Arm:
    """A preset name (:func:`arm_presets`) or an arm file: ``{"name": ..., "joints": [{"a": m,
    "alpha": rad, "d": m, "offset": rad, "lower": rad, "upper": rad}, ...]}`` from the shoulder
    outwards (standard DH)."""
    name = os.fspath(path)
    if name in _core.arm_presets() and not os.path.exists(name):
        data = _core.Arm.preset(name).to_dict()
    else:
        data = parse_json(read_text(name), name)
    if not isinstance(data, dict) or not isinstance(data.get("joints"), list):
        raise InputError(f'{name}: an arm file is {{"name": ..., "joints": [...]}}')
    try:
        return Arm(str(data.get("name", Path(name).stem)), tuple(data["joints"]), str(data.get("description", "")))
    except InputError as error:
        raise InputError(f"{name}: {error}") from None


@dataclass
class ReachMap:
    """Seed 003's reachability map (cells^3 cubes around the shoulder, each a set of reachable
    approach directions); see :func:`build_map`."""

    core: Any
    arm: str = ""
    seed: int = 0
    source: str = ""

    @property
    def cells(self) -> int:
        return int(self.core.cells)

    @property
    def cell(self) -> float:
        return float(self.core.cell)

    def reachability(self) -> FloatArray:
        """Fraction of reachable directions per cell, (cells, cells, cells)."""
        r: FloatArray = self.core.reachability()
        return r.reshape(self.cells, self.cells, self.cells)

    def centres(self) -> FloatArray:
        c: FloatArray = self.core.centres()
        return c

    def reachable(self, points: npt.ArrayLike, directions: npt.ArrayLike, tolerance: float = math.radians(20.0)) -> npt.NDArray[np.bool_]:
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=np.float64)))
        d = np.ascontiguousarray(np.atleast_2d(np.asarray(directions, dtype=np.float64)))
        out: npt.NDArray[np.bool_] = self.core.reachable(p, d, float(tolerance))
        return out

    def save(self, path: str | os.PathLike[str], *, inputs: Sequence[str | os.PathLike[str]] = ()) -> None:
        """An ``.npz`` with the arrays ``bits`` (cells^3 x words, uint64; bit b of a cell = direction
        bin b reachable), ``bins`` (B x 3 unit vectors) and ``header`` (JSON text)."""
        import io

        header = {
            "schema": MAP_SCHEMA,
            "schema_version": SCHEMA_VERSION,
            "graspy_version": __version__,
            "cells": self.cells,
            "cell": self.cell,
            "low": list(self.core.low),
            "samples": int(self.core.samples),
            "arm": self.arm,
            "seed": self.seed,
            "frame": "shoulder (the arm's base frame), metres",
            "index": "cell (i, j, k) is row (i * cells + j) * cells + k; i along x",
        }
        buffer = io.BytesIO()
        np.savez_compressed(buffer, bits=self.core.bits(), bins=self.core.bins(), header=np.array(json.dumps(header)))
        write_atomic(path, buffer.getvalue(), inputs=inputs)


def load_map(path: str | os.PathLike[str]) -> ReachMap:
    name = os.fspath(path)
    not_a_map = f"{name}: not a graspy reachability map (.npz from 'graspy reach build')"
    try:
        with np.load(name, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            bits = np.ascontiguousarray(data["bits"], dtype=np.uint64)
            bins = np.ascontiguousarray(data["bins"], dtype=np.float64)
    except FileNotFoundError:
        raise InputFileNotFoundError(f"{name}: cannot read file: no such file") from None
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as error:
        raise InputError(f"{not_a_map}: {error}") from None
    if not isinstance(header, dict) or header.get("schema") != MAP_SCHEMA or header.get("schema_version") != SCHEMA_VERSION:
        raise InputError(f"{not_a_map}: its header is not schema {MAP_SCHEMA}, schema_version {SCHEMA_VERSION}")
    try:
        cells, cell = int(header["cells"]), float(header["cell"])
        low = [float(v) for v in header["low"]]
        samples = int(header.get("samples", 0))
    except (KeyError, TypeError, ValueError, OverflowError):
        raise InputError(f"{not_a_map}: its header lacks cells, cell or low") from None
    if not (
        1 <= cells <= 400
        and math.isfinite(cell)
        and cell > 0
        and len(low) == 3
        and all(map(math.isfinite, low))
        and bins.ndim == 2
        and bins.shape[1] == 3
        and len(bins) >= 1
        and np.isfinite(bins).all()
        and samples >= 0
    ):
        raise InputError(f"{not_a_map}: cells must be 1..400, the cell size positive, low three finite numbers and bins (B >= 1, 3)")
    try:
        core = _core.ReachMap(cells, cell, low, bins, bits, samples)
    except (InputError, TypeError, ValueError, OverflowError) as error:
        raise InputError(f"{name}: {error}") from None
    return ReachMap(core, str(header.get("arm", "")), int(header.get("seed", 0)), name)


def build_map(
    arm: Arm,
    *,
    cells: int = 50,
    half_size: float | None = None,
    bins: int = 128,
    samples: int = 1_000_000,
    seed: int = 0,
    progress: Callable[[int], None] | None = None,
) -> ReachMap:
    """Samples `samples` joint configurations (uniform within the limits, seeded) into a map of
    cells^3 cubes spanning +-`half_size` (default: the arm's reach) around the shoulder."""
    half = arm.reach * 1.02 if half_size is None else float(half_size)
    if samples < 1:
        raise InputError("--samples must be >= 1")
    core = _core.reach_build(arm.core, cells=cells, half_size=half, bins=bins, samples=samples, seed=seed, progress=progress)
    return ReachMap(core, arm.name, seed)


# ---- grasp selection ----


def _pose(value: Any, what: str) -> FloatArray:
    try:
        m = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a 4x4 matrix") from None
    if m.shape != (4, 4) or not np.isfinite(m).all():
        raise InputError(f"{what} must be a finite 4x4 matrix")
    return m


def select_grasps(
    document: dict[str, Any],
    reach_map: ReachMap,
    object_pose: npt.ArrayLike,
    *,
    offsets: npt.ArrayLike | str | None = None,
    regions: int = 4,
    seed: int = 0,
    tolerance: float = math.radians(20.0),
) -> dict[str, Any]:
    """Seed 003's grasp selection: each grasp's gripper position and approach (the gripper's x
    axis) in the shoulder frame, with the object at `object_pose` (4x4, shoulder frame), is looked
    up in the map; the body is also tried moved by each of `offsets` (k, 3), the first that
    reaches it kept. ``offsets="auto"`` uses the seed's region centres (Fig. 6): for a grasp at G
    and each of `regions` centres C of the best-reachable cells, the offset G - C, smallest body
    move first (no offset is always tried first). Adds ``reach`` to every grasp and returns the
    counts."""
    t = _pose(object_pose, "--object-pose")
    auto = isinstance(offsets, str)
    if auto and offsets != "auto":
        raise InputError(f"--body-offsets must be 'auto' or X,Y,Z;..., got {offsets!r}")
    centres = reach_map.core.region_centres(int(regions), int(seed)) if auto else np.zeros((0, 3))
    shifts = (
        np.zeros((1, 3)) if offsets is None or auto else np.vstack([np.zeros((1, 3)), np.atleast_2d(np.asarray(offsets, dtype=np.float64))])
    )
    grasps = document["grasps"]
    points, dirs, index = [], [], []
    for k, g in enumerate(grasps):
        if "T_object_gripper" not in g:
            continue
        pose = t @ _pose(g["T_object_gripper"], f"grasp {k}: T_object_gripper")
        points.append(pose[:3, 3])
        dirs.append(pose[:3, 0])
        index.append(k)
    reached = 0
    if index:
        p, d = np.asarray(points), np.asarray(dirs)
        # Per grasp, the candidate body offsets in the order they are tried.
        tries = np.repeat(shifts[None, :, :], len(p), axis=0)
        if auto and len(centres):
            moves = p[:, None, :] - centres[None, :, :]
            order = np.argsort(np.linalg.norm(moves, axis=2), axis=1, kind="stable")
            tries = np.concatenate([tries, np.take_along_axis(moves, order[:, :, None], axis=1)], axis=1)
        found = np.full(len(index), -1)
        for s in range(tries.shape[1]):
            ok = reach_map.reachable(p - tries[:, s], d, tolerance)
            found = np.where((found < 0) & ok, s, found)
        cells = reach_map.reachability().ravel()
        for row, k in enumerate(index):
            used = tries[row, max(found[row], 0)]
            cell_index = _cell_index(reach_map, p[row] - used)
            grasps[k]["reach"] = {
                "reachable": bool(found[row] >= 0),
                "body_offset": used.tolist() if found[row] >= 0 else None,
                "cell_reachability": float(cells[cell_index]) if cell_index is not None else 0.0,
                "position_shoulder": p[row].tolist(),
                "approach_shoulder": d[row].tolist(),
            }
            reached += bool(found[row] >= 0)
    return {"grasps": len(grasps), "with_pose": len(index), "reachable": reached}


def _cell_index(reach_map: ReachMap, p: FloatArray) -> int | None:
    ijk = np.floor((p - np.asarray(reach_map.core.low)) / reach_map.cell).astype(int)
    if (ijk < 0).any() or (ijk >= reach_map.cells).any():
        return None
    return int((ijk[0] * reach_map.cells + ijk[1]) * reach_map.cells + ijk[2])


# ---- paths and trajectories ----


@dataclass
class Trajectory:
    """One cubic Bezier (seed 003 eq. 2) through a plan's waypoints."""

    control: FloatArray
    waypoints: FloatArray
    parameters: FloatArray
    duration: float

    @property
    def length(self) -> float:
        return float(_core.bezier_length(self.control))

    def at(self, t: npt.ArrayLike) -> FloatArray:
        out: FloatArray = _core.bezier_eval(self.control, np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=np.float64))))
        return out

    def rms_error(self) -> float:
        return float(np.sqrt(np.mean(np.sum((self.at(self.parameters) - self.waypoints) ** 2, axis=1))))

    def samples(self, count: int) -> tuple[FloatArray, FloatArray]:
        """`count` poses at constant speed: their times (s) and positions."""
        fractions = np.linspace(0.0, 1.0, count)
        t = _core.bezier_parameters_at(self.control, fractions)
        return fractions * self.duration, self.at(t)


def fit_trajectory(waypoints: npt.ArrayLike, *, speed: float = 0.2) -> Trajectory:
    """Seed 003 eqs. (1)-(4): the least-squares cubic through all `waypoints` (n, 3) at their
    cumulative chord-length parameters, timed at `speed` m/s along the curve."""
    p = np.ascontiguousarray(np.asarray(waypoints, dtype=np.float64))
    fit = _core.bezier_fit(p)
    control, ts = fit["control"], fit["parameters"]
    length = float(_core.bezier_length(control))
    if not speed > 0:
        raise InputError("--speed must be positive")
    return Trajectory(control, p, ts, length / speed)


@dataclass
class Replan:
    """Seed 003 Fig. 7: the executed part ae(t), the new remaining curve *be(t) and its duration."""

    executed: FloatArray
    remaining_old: FloatArray
    remaining: FloatArray
    duration: float


def replan(trajectory: Trajectory, t_split: float, new_waypoints: npt.ArrayLike, remaining_duration: float) -> Replan:
    """Splits the current curve at `t_split` (De Casteljau), fits the new plan's waypoints (which
    start at the split point) with the first two control points fixed so the velocity is
    continuous, and scales the remaining duration by eq. (5)."""
    ae, be = _core.bezier_split(trajectory.control, float(t_split))
    p = np.ascontiguousarray(np.asarray(new_waypoints, dtype=np.float64))
    new = _core.bezier_fit_fixed(p, [float(v) for v in be[0]], [float(v) for v in be[1]])
    return Replan(ae, be, new, float(_core.bezier_duration(remaining_duration, be, new)))


@dataclass
class Path3:
    """An A* plan: waypoints (k, 3) and their approach directions (k, 3)."""

    waypoints: FloatArray
    directions: FloatArray
    blocked_cells: int = 0
    extra: dict[str, Any] = field(default_factory=dict)


def plan_path(
    reach_map: ReachMap,
    start: Sequence[float],
    goal: Sequence[float],
    goal_direction: Sequence[float],
    *,
    boxes: npt.ArrayLike | None = None,
    mesh: Any = None,
    mesh_pose: npt.ArrayLike | None = None,
    clearance: float = 0.0,
    turn_weight: float = 0.05,
) -> Path3 | None:
    """Seed 003's A* through the map's cells from `start` to `goal` (shoulder frame, m), ending
    along `goal_direction`, around obstacle `boxes` (b, 6: centre, half extents) and `mesh`
    (placed by `mesh_pose`), cells grown by `clearance`. None when no path exists."""
    b = np.zeros((0, 6)) if boxes is None else np.ascontiguousarray(np.atleast_2d(np.asarray(boxes, dtype=np.float64)))
    pose = None if mesh_pose is None else np.ascontiguousarray(_pose(mesh_pose, "--object-pose"))
    blocked = reach_map.core.blocked(b, float(clearance), None if mesh is None else mesh._core, pose)
    found = reach_map.core.plan(
        [float(v) for v in start], [float(v) for v in goal], [float(v) for v in goal_direction], blocked, float(turn_weight)
    )
    if found is None:
        return None
    return Path3(found[0], found[1], int(blocked.sum()))


# ---- tactile corrections ----


def tactile_correction(extensions: Sequence[float], inter_finger: float) -> tuple[float, float]:
    """Seed 000 eqs. (6.12), (6.13): (alpha rad, z m) from e1 (thumb), e2, e3."""
    alpha, z = _core.tactile_correction([float(v) for v in extensions], float(inter_finger))
    return float(alpha), float(z)


def simulate_corrections(
    polygon: npt.ArrayLike,
    object_pose: Sequence[float],
    *,
    start: Sequence[float] = (0.0, 0.0, 0.0),
    inter_finger: float = 0.05,
    alpha_threshold: float = ALPHA_THRESHOLD,
    z_threshold: float = Z_THRESHOLD,
    max_corrections: int = 10,
) -> dict[str, Any]:
    """Closes a three-finger hand at `start` (x, y, angle) on `polygon` (object frame) lying at
    `object_pose`, corrects by eqs. (6.12)-(6.13) and closes again until both are below their
    thresholds (seed 000 section 6.2.4.2)."""
    run = _core.tactile_simulate(
        np.ascontiguousarray(np.asarray(polygon, dtype=np.float64)),
        object=[float(v) for v in object_pose],
        start=[float(v) for v in start],
        inter_finger=float(inter_finger),
        alpha_threshold=float(alpha_threshold),
        z_threshold=float(z_threshold),
        max_corrections=int(max_corrections),
    )
    return {
        "outcome": run["outcome"],
        "missed_finger": run["missed_finger"],
        "steps": run["steps"],
        "thresholds": {"alpha": alpha_threshold, "z": z_threshold},
        "inter_finger": inter_finger,
    }


__all__ = [
    "Arm",
    "Path3",
    "ReachMap",
    "Replan",
    "Trajectory",
    "arm_presets",
    "build_map",
    "fit_trajectory",
    "load_arm",
    "load_map",
    "plan_path",
    "replan",
    "select_grasps",
    "simulate_corrections",
    "tactile_correction",
]
