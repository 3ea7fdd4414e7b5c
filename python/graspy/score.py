"""``graspy score``: the quality metrics of every grasp in a grasps file.

Contacts come from the file; missing normals come from the mesh at the closest surface point; a
grasp given only as a parallel-jaw pose gets its contacts by closing the jaws against the mesh.
All geometry and metrics run in the Rust core.
"""

from __future__ import annotations

import copy
from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspy import _core
from graspy.analysis import Analysis, analyze
from graspy.errors import InputError
from graspy.grasps import SCHEMA_NAME, SCHEMA_VERSION, GraspSet
from graspy.hands import Hand, load_hand
from graspy.mesh import Mesh
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU, evaluate, object_wrench_space
from graspy.robustness import RobustnessOptions, evaluate_robustness

#: Metric keys written into each grasp's ``scores``.
METRICS = ("force_closure", "epsilon", "volume", "epsilon_linf", "rank", "com_distance", "axis_alignment")


@dataclass
class ScoreOptions:
    mu: float = DEFAULT_MU
    cone_edges: int = DEFAULT_CONE_EDGES
    torsion: float = 0.0
    #: Torque radius r, m; default: the largest distance from the centre of mass to a vertex.
    torque_radius: float | None = None
    #: Torque origin; default: the mesh's centre of mass.
    center: tuple[float, float, float] | None = None
    linf: bool = False
    volume: bool = True
    #: Gripper for grasps given as a pose (its opening when a grasp has no ``width``).
    hand: Hand | str | None = None
    #: Seed 004's OWS-in-GWS factor with this many surface samples (0: not computed).
    simox_samples: int = 0
    #: Seed of the OWS samples and of the robustness noise model.
    seed: int = 0
    #: Robustness to pose errors (None: not computed).
    robustness: RobustnessOptions | None = None
    #: ``graspy`` or a peer's: ``graspit``, ``dexnet``, ``simox`` (see docs/quality.md).
    convention: str = "graspy"


def document_defaults(grasp_set: GraspSet) -> dict[str, Any]:
    """The friction model a grasps document was scored or planned with (its ``scoring``
    block): ``mu``, ``cone_edges`` and ``torsion``, for the options a user did not set, so that
    ``graspy plan --json | graspy score -`` scores as the planner did."""
    scoring = grasp_set.document.get("scoring")
    if not isinstance(scoring, dict):
        return {}
    out: dict[str, Any] = {}
    for key, kind in (("mu", float), ("cone_edges", int), ("torsion", float)):
        value = scoring.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value):
            out[key] = kind(value)
    return out


def _frame(grasp_set: GraspSet, mesh: Mesh | None, options: ScoreOptions) -> tuple[np.ndarray, float, Analysis | None]:
    obj = grasp_set.document.get("object", {})
    analysis = analyze(mesh) if mesh is not None else None
    if options.center is not None:
        center = np.asarray(options.center, dtype=float)
    elif "center_of_mass" in obj:
        center = np.asarray(obj["center_of_mass"], dtype=float)
    elif analysis is not None:
        center = analysis.center_of_mass
    else:
        raise InputError(
            f"{grasp_set.source}: no object: pass --object MESH, or give object.center_of_mass and object.torque_radius in the file"
        )
    if options.torque_radius is not None:
        r = float(options.torque_radius)
    elif "torque_radius" in obj and options.convention == "graspy":
        r = float(obj["torque_radius"])
    elif mesh is not None:
        r = float(_core.convention_torque_radius(mesh._core, [float(x) for x in center], options.convention))
    else:
        raise InputError(f"{grasp_set.source}: the torque radius needs the object's mesh (--object) or --torque-radius")
    if not (np.all(np.isfinite(center)) and np.isfinite(r) and r > 0):
        raise InputError(f"{grasp_set.source}: the torque origin and radius must be finite (radius > 0)")
    return center, r, analysis


def score_grasps(grasp_set: GraspSet, mesh: Mesh | None, options: ScoreOptions | None = None) -> dict[str, Any]:
    """A copy of the grasps document with a ``scores`` map added to every grasp."""
    options = options or ScoreOptions()
    center, r, analysis = _frame(grasp_set, mesh, options)
    hand = options.hand if isinstance(options.hand, Hand) else load_hand(options.hand or grasp_set.document.get("gripper"))
    grasps = [copy.deepcopy(g) for g in grasp_set.grasps]
    found = [True] * len(grasps)
    source = grasp_set.source

    # Poses without contacts: close the hand's fingers against the mesh.
    posed = [i for i, g in enumerate(grasps) if "contacts" not in g]
    if posed:
        if mesh is None:
            raise InputError(f"{source}: grasps given as poses need the object's mesh (--object)")
        by_width: dict[float, list[int]] = defaultdict(list)
        for i in posed:
            by_width[float(grasps[i].get("width", hand.max_opening))].append(i)
        for width, members in by_width.items():
            if not (np.isfinite(width) and width > 0):
                raise InputError(f"{source}: grasp widths must be positive lengths, got {width}")
            fingers = _core.hand_fingers(hand.to_json(), width)
            poses = np.array([np.asarray(grasps[i].get("pose", grasps[i].get("T_object_gripper")), float).reshape(16) for i in members])
            contacts, normals, ok = _core.close_fingers(mesh._core, np.ascontiguousarray(poses), fingers, width)
            for k, i in enumerate(members):
                if ok[k]:
                    grasps[i]["contacts"] = contacts[k].reshape(-1, 3).tolist()
                    grasps[i]["normals"] = normals[k].reshape(-1, 3).tolist()
                else:
                    found[i] = False
    # Contacts without normals: the mesh's normal at the closest surface point.
    unnormalled = [i for i, g in enumerate(grasps) if found[i] and "normals" not in g]
    if unnormalled:
        if mesh is None:
            raise InputError(f"{source}: grasps without normals need the object's mesh (--object)")
        points = np.concatenate([np.asarray(grasps[i]["contacts"], float) for i in unnormalled])
        _, normals, _ = mesh._core.closest_points(np.ascontiguousarray(points))
        at = 0
        for i in unnormalled:
            count = len(grasps[i]["contacts"])
            grasps[i]["normals"] = normals[at : at + count].tolist()
            at += count

    if options.convention not in ("graspy", "graspit", "dexnet", "simox"):
        raise InputError(f"unknown convention '{options.convention}' (graspy, graspit, dexnet or simox)")
    simox_ows_offset = float("nan")
    if options.convention == "simox":
        if mesh is None:
            raise InputError(f"{source}: the simox convention needs the object's mesh (--object) for its object wrench space")
        simox_ows_offset = _core.simox_ows_min_offset(
            mesh._core, [float(x) for x in center], 2.0 * r, options.cone_edges, options.simox_samples or 300, options.seed
        )
    ows = None
    if options.simox_samples > 0 and options.convention == "graspy":
        if mesh is None:
            raise InputError(f"{source}: simox_quality needs the object's mesh (--object)")
        ows = object_wrench_space(
            mesh,
            center=center,
            torque_radius=r,
            mu=options.mu,
            cone_edges=options.cone_edges,
            samples=options.simox_samples,
            seed=options.seed,
        )
    by_count: dict[int, list[int]] = defaultdict(list)
    for i, g in enumerate(grasps):
        if found[i]:
            by_count[len(g["contacts"])].append(i)
    scores: list[dict[str, Any]] = [dict() for _ in grasps]
    for count, members in by_count.items():
        p = np.array([grasps[i]["contacts"] for i in members], float)
        n = np.array([grasps[i]["normals"] for i in members], float)
        mus = [grasps[i].get("mu", options.mu) for i in members]
        mu = np.array([[m] * count if np.isscalar(m) else m for m in mus], float)
        tangents = None
        if any("tangents" in grasps[i] for i in members):
            tangents = np.array([grasps[i].get("tangents", [[np.nan] * 3] * count) for i in members], float)
            if np.isnan(tangents).any():
                raise InputError(f"{source}: give tangents for all grasps with {count} contacts or for none")
        peer = None
        if options.convention == "graspy":
            q = evaluate(
                p,
                n,
                center=center,
                torque_radius=r,
                mu=mu,
                cone_edges=options.cone_edges,
                torsion=options.torsion,
                tangents=tangents,
                linf=options.linf,
                volume=options.volume,
                ows=ows,
            )
        else:
            peer = _core.convention_batch(
                np.ascontiguousarray(p.reshape(-1, 3)),
                np.ascontiguousarray(n.reshape(-1, 3)),
                np.ascontiguousarray(mu.reshape(-1)),
                count,
                [float(x) for x in center],
                r,
                options.convention,
                options.cone_edges,
                None if tangents is None else np.ascontiguousarray(tangents.reshape(-1, 3)),
                simox_ows_offset,
            )
        if analysis is not None:
            com_d, align = _core.visual_criteria(
                np.ascontiguousarray(p.reshape(-1, 3)),
                count,
                [float(x) for x in analysis.center_of_mass],
                np.ascontiguousarray(analysis.principal_axes),
            )
        else:
            com_d, align = _core.visual_criteria(np.ascontiguousarray(p.reshape(-1, 3)), count, [float(x) for x in center], np.eye(3))
        for k, i in enumerate(members):
            if peer is not None:
                s: dict[str, Any] = {
                    "force_closure": bool(peer["force_closure"][k]),
                    "epsilon": float(peer["epsilon"][k]),
                    "rank": int(peer["rank"][k]),
                    "com_distance": float(com_d[k]),
                }
                if np.isfinite(peer["volume"][k]):
                    s["volume"] = float(peer["volume"][k])
                if options.convention == "simox":
                    s["simox_quality"] = float(peer["quality"][k])
            else:
                s = {
                    "force_closure": bool(q.force_closure[k]),
                    "epsilon": float(q.epsilon[k]),
                    "rank": int(q.rank[k]),
                    "com_distance": float(com_d[k]),
                }
                if options.volume:
                    s["volume"] = float(q.volume[k])
                if options.linf:
                    s["epsilon_linf"] = float(q.epsilon_linf[k])
                if ows is not None:
                    s["simox_quality"] = float(q.simox_quality[k])
            if analysis is not None:
                s["axis_alignment"] = float(align[k])
            scores[i] = s
    for i in range(len(grasps)):
        if not found[i]:
            scores[i] = {"force_closure": False, "epsilon": 0.0, "rank": 0, "contacts_found": False}
    if options.robustness is not None:
        if mesh is None or analysis is None:
            raise InputError(f"{source}: robustness needs the object's mesh (--object)")
        originals = [copy.deepcopy(g) for g in grasp_set.grasps]
        records = evaluate_robustness(
            mesh,
            originals,
            hand,
            center=center,
            torque_radius=r,
            extents=analysis.extents,
            mu=options.mu,
            cone_edges=options.cone_edges,
            torsion=options.torsion,
            options=options.robustness,
        )
        for i, record in enumerate(records):
            if record is not None:
                scores[i]["robustness"] = record
    for i, g in enumerate(grasps):
        g["scores"] = {**g.get("scores", {}), **scores[i]}

    out = copy.deepcopy(grasp_set.document)
    out["schema"] = SCHEMA_NAME
    out["schema_version"] = SCHEMA_VERSION
    out["grasps"] = grasps
    out["scoring"] = {
        "mu": options.mu,
        "cone_edges": options.cone_edges,
        "torsion": options.torsion,
        "torque_radius": r,
        "center": [float(x) for x in center],
        "convention": options.convention,
        "seed": options.seed,
        "tangent": {
            "graspy": "least-aligned coordinate axis unless the grasp gives tangents",
            "graspit": "least-aligned coordinate axis unless the grasp gives tangents",
            "dexnet": "Dex-Net's: the tangent-plane direction with the largest x component",
            "simox": "Simox's minimal rotation of +z onto the outward normal",
        }[options.convention],
    }
    return out
