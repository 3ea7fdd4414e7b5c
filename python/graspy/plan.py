"""``graspy plan``: ranked grasp candidates for a hand on a mesh, as a grasps document.

Candidates: antipodal sampling (surface points by area, a ray along the inward normal jittered
inside the friction cone to the opposite side), the seed 000 grip rule for the object's shape
class, and the seed 004 initial grasp poses of the flat-object strategy ``analyze`` picks.
Each is checked for feasibility (opening, approach, collisions of fingers and palm with the
object and the support plane), scored (force closure, epsilon, seed 000 criteria) and ranked by a
weighted score. Everything runs in the Rust core (``rust/graspy-core/src/plan``); see
``docs/plan.md``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from graspy import __version__, _core
from graspy.errors import InputError
from graspy.grasps import new_document
from graspy.hands import Hand, load_hand
from graspy.mesh import Mesh
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU

#: Ranking weights (docs/plan.md), the core's: a hand file's ``[weights]`` table overrides them,
#: and ``PlanOptions.weights`` (``--weights``) overrides both.
DEFAULT_WEIGHTS: dict[str, float] = dict(_core.default_weights())


@dataclass
class PlanOptions:
    #: Surface samples for antipodal candidates.
    samples: int = 2000
    #: Approach directions per antipodal contact pair.
    rotations: int = 4
    mu: float = DEFAULT_MU
    cone_edges: int = DEFAULT_CONE_EDGES
    #: Soft-finger torsion, m; default: the hand's ``contact_torsion``.
    torsion: float | None = None
    seed: int = 0
    #: Grasps kept, best first (0: all feasible).
    top: int = 20
    torque_radius: float | None = None
    #: Grasps whose contacts all lie within this distance of a better grasp's are collapsed
    #: into it, m (0 keeps every grasp).
    diverse: float = float(_core.core_defaults()["diverse"])
    #: Feasible grasps less likely than this to hold (their ``p_hold``) are left out, counted in
    #: ``planning.stats.unlikely`` (0 keeps them all). Grasps ranked by other weights than the
    #: fitted defaults have no ``p_hold`` and are always kept (docs/plan.md).
    min_hold: float = float(_core.core_defaults()["min_hold"])
    #: Overrides of the ranking weights, by name.
    weights: dict[str, float] = field(default_factory=dict)
    #: analyze's options that shape the rules: support_normal, top_reachable, deformable, ...
    analysis: dict[str, Any] = field(default_factory=dict)


def parse_weights(text: str) -> dict[str, float]:
    """``"epsilon=2,com_distance=0.5"`` as a dict, checking the names."""
    out: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        name, _, value = item.partition("=")
        name = name.strip()
        if name not in DEFAULT_WEIGHTS:
            raise InputError(f"unknown weight '{name}' (weights: {', '.join(DEFAULT_WEIGHTS)})")
        try:
            out[name] = float(value)
        except ValueError:
            raise InputError(f"weight '{name}' needs a number, got '{value}'") from None
        if not math.isfinite(out[name]):
            raise InputError(f"weight '{name}' must be finite")
    return out


def plan(
    mesh: Mesh,
    *,
    hand: Hand | str | None = None,
    options: PlanOptions | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, Any]:
    """Plans grasps on `mesh` and returns a grasps document (schema graspy.grasps v1).

    `progress(done, total)` is called about every 0.1 s while candidates are evaluated (total
    is 0 until they exist); an exception it raises (or Ctrl-C) stops the run and propagates.
    """
    options = options or PlanOptions()
    hand = hand if isinstance(hand, Hand) else load_hand(hand)
    if options.samples < 1 or options.rotations < 1:
        raise InputError("the number of samples and of rotations must be at least 1")
    if options.top < 0:
        raise InputError("--top must be >= 0")
    torsion = hand.contact_torsion if options.torsion is None else options.torsion
    request = _core.PlanOptions(
        samples=int(options.samples),
        rotations=int(options.rotations),
        mu=float(options.mu),
        cone_edges=int(options.cone_edges),
        torsion=float(torsion),
        seed=int(options.seed),
        top=int(options.top),
        torque_radius=None if options.torque_radius is None else float(options.torque_radius),
        weights=dict(options.weights),
        diverse=float(options.diverse),
        min_hold=float(options.min_hold),
    )
    analysis = _core.AnalysisOptions(**options.analysis)
    result = _core.plan_record(mesh._core, hand.core, request, analysis, progress=progress)
    obj: dict[str, Any] = {
        "mesh": os.path.abspath(mesh.source) if os.path.exists(mesh.source) else mesh.source,
        "center_of_mass": result["center_of_mass"],
        "torque_radius": result["torque_radius"],
        "shape_class": result["shape_class"],
        "strategy": result["strategy"],
    }
    if mesh.units:
        obj["units"] = mesh.units
    grasps = result["grasps"]
    for g in grasps:
        g["gripper"] = hand.name
    return new_document(
        grasps,
        obj,
        gripper=hand.name,
        scoring={
            "mu": options.mu,
            "cone_edges": options.cone_edges,
            "torsion": torsion,
            "torque_radius": result["torque_radius"],
            "center": result["center_of_mass"],
            "convention": "graspy",
        },
        planning={
            "graspy_version": __version__,
            "seed": options.seed,
            "samples": options.samples,
            "rotations": options.rotations,
            "top": options.top,
            "weights": result["weights"],
            "stats": result["stats"],
            "options": {k: v for k, v in asdict(options).items() if k not in ("weights", "analysis")},
            "analysis_options": options.analysis,
        },
    )
