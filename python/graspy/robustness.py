"""Robustness of grasps to object pose errors (seed 004 section 3.2).

For each grasp with a gripper pose (or two contacts, from which a jaw pose is made), the object's
pose error delta is sampled from a noise model or taken from (ground truth, estimate) pairs;
the hand closes at ``delta @ T_object_gripper`` against the mesh, and the quality of the contacts
it finds is compared with the nominal one. Per sample: the position error e_p (eq. 1), the
orientation error e_o (eq. 2) and the quality drop dQ in percent; per grasp: the expected
epsilon and the probability of force closure over the samples (Dex-Net's robust metrics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy import _core
from graspy.errors import InputError
from graspy.grasps import grasp_opening, grasp_pose
from graspy.hands import Hand
from graspy.mesh import Mesh


@dataclass
class RobustnessOptions:
    samples: int = 50
    #: Standard deviation of the centre-of-mass displacement per axis, m.
    position_sigma: float = 0.005
    #: Standard deviation of the rotation vector per axis, rad (about the centre of mass).
    rotation_sigma: float = math.radians(5.0)
    #: ``both``, ``position`` or ``orientation`` (seed 004's three experiments).
    kind: str = "both"
    seed: int = 0
    #: (ground truth, estimate) object poses, 4x4 each; replaces the noise model when given.
    pairs: list[tuple[Any, Any]] | None = None


@dataclass
class RobustQualityOptions:
    """Dex-Net 2.0's robust quality (docs/quality.md): the noise on the gripper pose, friction and
    centre of mass, each sample re-closed with the core's closing model. Defaults: the core's."""

    samples: int = int(_core.robust_defaults()["samples"])
    #: Standard deviation of the gripper's translation per axis, m.
    translation: float = float(_core.robust_defaults()["translation"])
    #: Standard deviation of the gripper's rotation vector per axis, rad.
    rotation: float = float(_core.robust_defaults()["rotation"])
    #: Standard deviation of the friction coefficient.
    friction: float = float(_core.robust_defaults()["friction"])
    #: Standard deviation of the centre of mass per axis, m.
    center_of_mass: float = float(_core.robust_defaults()["center_of_mass"])
    seed: int = 0


def face_diagonal(extents: npt.ArrayLike) -> float:
    """Seed 004 eq. (1)'s l: the largest face diagonal of the object's box, sqrt(a^2 + b^2)."""
    e = np.sort(np.asarray(extents, dtype=float))[::-1]
    return float(math.hypot(e[0], e[1]))


def jaw_pose_from_contacts(contacts: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], float] | None:
    """A parallel-jaw pose for a two-contact grasp: origin at the midpoint, y from the second
    contact to the first, x the coordinate axis least aligned with y (projected), and a width
    that leaves 1 cm of travel beyond each contact."""
    c = np.asarray(contacts, dtype=float)
    if c.shape != (2, 3):
        return None
    y = c[0] - c[1]
    length = float(np.linalg.norm(y))
    if length == 0.0:
        return None
    y /= length
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(y)))] = 1.0
    x = axis - (axis @ y) * y
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, np.cross(x, y), 0.5 * (c[0] + c[1])
    return pose, length + 0.02


def evaluate_robustness(
    mesh: Mesh,
    grasps: list[dict[str, Any]],
    hand: Hand,
    *,
    center: npt.ArrayLike,
    torque_radius: float,
    extents: npt.ArrayLike,
    mu: float,
    cone_edges: int,
    torsion: float,
    options: RobustnessOptions,
    principal_axes: npt.ArrayLike | None = None,
    mass: float = 0.0,
) -> list[dict[str, Any] | None]:
    """One robustness record per grasp (None for grasps without a pose or two contacts)."""
    l = face_diagonal(extents)
    c = [float(x) for x in np.asarray(center, dtype=float)]
    if options.pairs is not None:
        truth = np.array([np.asarray(t, float).reshape(16) for t, _ in options.pairs])
        estimate = np.array([np.asarray(e, float).reshape(16) for _, e in options.pairs])
        errors = _core.perturbations_from_pairs(truth, estimate, options.kind, l)
    else:
        if options.samples < 1:
            raise InputError("--samples must be at least 1")
        errors = _core.sample_perturbations(
            int(options.samples),
            position_sigma=float(options.position_sigma),
            rotation_sigma=float(options.rotation_sigma),
            kind=options.kind,
            center=c,
            diagonal=l,
            seed=int(options.seed),
        )
    deltas, e_p, e_o = errors["deltas"], errors["position_errors"], errors["orientation_errors"]
    out: list[dict[str, Any] | None] = []
    axes = np.eye(3) if principal_axes is None else np.asarray(principal_axes, dtype=float)
    for g in grasps:
        pose = grasp_pose(g)
        opening = grasp_opening(g, hand.max_opening)
        if pose is None:
            made = jaw_pose_from_contacts(g["contacts"]) if "contacts" in g else None
            if made is None:
                out.append(None)
                continue
            pose_array, made_opening = made
            opening = float(g["width"]) if isinstance(g.get("width"), (int, float)) else made_opening
        else:
            pose_array = np.asarray(pose, dtype=float)
        poses = np.vstack([pose_array.reshape(1, 16), _core.compose_poses(deltas, pose_array.reshape(16))])
        # The one closing model (plan's): each perturbed pose closed and scored as plan scores.
        closed = _core.score_poses(
            mesh._core,
            hand.core,
            np.ascontiguousarray(poses),
            np.full(len(poses), float(opening)),
            np.full(len(poses), float(g.get("finger_spread", 0.0) or 0.0)),
            center=c,
            principal_axes=np.ascontiguousarray(axes),
            torque_radius=torque_radius,
            mu=mu,
            cone_edges=cone_edges,
            torsion=torsion,
            mass=float(mass),
            presses=np.full(len(poses), bool(g.get("press", False))),
        )
        found = closed["closed"]
        eps = np.where(found, closed["epsilon"], 0.0)
        fc = found & (closed["force_closure"] > 0.5)
        nominal = float(eps[0])
        sampled = eps[1:]
        drop = (100.0 * (nominal - sampled) / nominal) if nominal > 0 else np.full(len(sampled), np.nan)
        out.append(
            {
                "samples": int(len(sampled)),
                "perturbation": options.kind,
                "nominal_epsilon": nominal,
                "expected_epsilon": float(sampled.mean()),
                "probability_force_closure": float(fc[1:].mean()),
                "mean_quality_drop_percent": float(np.nanmean(drop)) if nominal > 0 else None,
                "position_error": e_p.tolist(),
                "orientation_error": e_o.tolist(),
                "epsilon": sampled.tolist(),
                "quality_drop_percent": [None if not math.isfinite(x) else float(x) for x in drop],
            }
        )
    return out
