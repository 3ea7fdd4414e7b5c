"""Grasps in other tools' formats: GraspNet's 17-value rows and Dex-Net's grasp vectors.

Both tools use graspy's gripper frame (x approach, y closing, origin between the fingers), so
a grasp's ``T_object_gripper`` maps onto them without a change of frame:

- GraspNet (graspnetAPI ``GraspGroup``): ``[score, width, height, depth, R (9, row-major),
  t (3), object_id]``. ``score`` lies in [0, 1] as graspnetAPI expects: the grasp's ``p_hold``,
  plan's probability of holding (without one, the logistic of the rank score plus the same
  intercept, :func:`graspnet_score`), ``width`` the hand's opening at the grasp, ``height`` the finger width, ``depth`` how far the pads reach past the origin along the
  approach (half a finger width). ``graspy score`` reads these rows back (``.npy``).
- Dex-Net (``ParallelJawPtGrasp3D.configuration``): ``[center (3), axis (3), width,
  approach_angle, jaw_width, min_width]``. ``axis`` is the closing axis; Dex-Net builds the
  approach from it as ``x0 = (a_y, -a_x, 0)`` normalised (``(1, 0, 0)`` for a vertical axis),
  ``z0 = x0 x a``, then turns it about the axis: ``x = cos(angle) x0 + sin(angle) z0``. The
  angle is recovered from the grasp's approach that way.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from graspy import _core
from graspy.grasps import grasp_opening
from graspy.hands import Hand

FORMATS = ("graspy", "graspnet", "dexnet")

GRASPNET_FIELDS = ["score", "width", "height", "depth"] + [f"r{i}{j}" for i in range(3) for j in range(3)] + ["tx", "ty", "tz", "object_id"]
DEXNET_FIELDS = ["cx", "cy", "cz", "ax", "ay", "az", "width", "approach_angle", "jaw_width", "min_width"]


def _pose(grasp: dict[str, Any]) -> np.ndarray:
    return np.asarray(grasp.get("T_object_gripper", grasp.get("pose")), dtype=float)


#: The intercept of the logistic model whose log-odds are ``intercept + score`` for plan's default
#: weights (the core's ``plan::DEFAULT_HOLD_INTERCEPT``, docs/plan.md): the one plan's ``p_hold``
#: uses.
HOLD_INTERCEPT = float(_core.core_defaults()["hold_intercept"])


def graspnet_score(score: float) -> float:
    """GraspNet's score column, in [0, 1], for graspy's rank `score`: ``1 / (1 + exp(-(score +
    b)))`` with b = :data:`HOLD_INTERCEPT`, the probability of holding plan writes as ``p_hold``
    for its default weights. Monotone, so GraspNet's ranking is plan's; with other weights (a hand
    file's ``[weights]``, ``--weights``) still a monotone map to [0, 1], not a calibrated
    probability. graspy's readers never use the column."""
    z = float(score) + HOLD_INTERCEPT
    if z >= 0:
        return 1.0 / (1.0 + math.exp(-z))
    e = math.exp(z)
    return e / (1.0 + e)


def _graspnet_score(grasp: dict[str, Any]) -> float:
    """The score column for `grasp`: its ``p_hold``; without one, :func:`graspnet_score` of its
    rank score; without that, the GraspNet score it was read with (already in [0, 1]); else 0."""
    p_hold = grasp.get("scores", {}).get("p_hold")
    if isinstance(p_hold, (int, float)) and not isinstance(p_hold, bool) and 0.0 <= p_hold <= 1.0:
        return float(p_hold)
    score = grasp.get("scores", {}).get("score")
    if isinstance(score, (int, float)) and not isinstance(score, bool) and math.isfinite(score):
        return graspnet_score(score)
    kept = (grasp.get("graspnet") or {}).get("score")
    if isinstance(kept, (int, float)) and not isinstance(kept, bool) and 0.0 <= kept <= 1.0:
        return float(kept)
    return 0.0


def to_graspnet(document: dict[str, Any], hand: Hand, object_id: int = -1) -> np.ndarray:
    """The document's grasps as GraspNet's (N, 17) array (the score column:
    :func:`graspnet_score`)."""
    rows = []
    for g in document["grasps"]:
        pose = _pose(g)
        score = _graspnet_score(g)
        opening = grasp_opening(g, hand.max_opening)
        rows.append([score, opening, hand.finger_width, 0.5 * hand.finger_width, *pose[:3, :3].reshape(-1), *pose[:3, 3], object_id])
    return np.asarray(rows, dtype=float).reshape(-1, 17)


def dexnet_unrotated_axes(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dex-Net's approach x0 and third axis z0 for a closing axis at approach angle 0."""
    x0 = np.array([axis[1], -axis[0], 0.0])
    norm = np.linalg.norm(x0)
    x0 = np.array([1.0, 0.0, 0.0]) if norm == 0 else x0 / norm
    return x0, np.cross(x0, axis)


def to_dexnet(document: dict[str, Any], hand: Hand) -> np.ndarray:
    """The document's grasps as Dex-Net's (N, 10) grasp configurations."""
    rows = []
    for g in document["grasps"]:
        pose = _pose(g)
        approach, axis = pose[:3, 0], pose[:3, 1]
        x0, z0 = dexnet_unrotated_axes(axis)
        angle = float(np.arctan2(approach @ z0, approach @ x0))
        opening = grasp_opening(g, hand.max_opening)
        rows.append([*pose[:3, 3], *axis, opening, angle, hand.finger_width, hand.min_opening])
    return np.asarray(rows, dtype=float).reshape(-1, 10)


def export_document(rows: np.ndarray, fmt: str) -> dict[str, Any]:
    """Rows as a JSON record, for text output."""
    fields = GRASPNET_FIELDS if fmt == "graspnet" else DEXNET_FIELDS
    return {"format": fmt, "fields": fields, "rows": rows.tolist()}
