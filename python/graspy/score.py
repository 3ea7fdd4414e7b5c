"""``graspy score``: the quality metrics of every grasp in a grasps file.

Contacts come from the file; missing normals come from the mesh at the closest surface point; a
grasp given only as a parallel-jaw pose gets its contacts by closing the jaws against the mesh.
All geometry and metrics run in the Rust core.
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspy import _core
from graspy.analysis import Analysis, analyze
from graspy.errors import InputError
from graspy.grasps import SCHEMA_NAME, SCHEMA_VERSION, GraspSet, grasp_opening, grasp_pose, object_mesh
from graspy.hands import Hand, load_hand
from graspy.mesh import Mesh
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU, evaluate, object_wrench_space
from graspy.robustness import RobustnessOptions, RobustQualityOptions, evaluate_robustness

#: Metric keys written into each grasp's ``scores``.
METRICS = (
    "force_closure",
    "epsilon",
    "volume",
    "epsilon_linf",
    "rank",
    "com_distance",
    "axis_alignment",
    "margin",
    "concavity",
    "balance",
    "pad_offset",
    "contact_patch",
    "edge_contacts",
    "depth",
    "load_ratio",
    "squeeze_angle",
    "score",
)


@dataclass
class ScoreOptions:
    mu: float = DEFAULT_MU
    cone_edges: int = DEFAULT_CONE_EDGES
    #: Soft-finger torsion, m; default: the hand's ``contact_torsion`` for grasps the hand closes
    #: (posed) or when a hand is named (``hand`` or the document's ``gripper``), else 0 (hard
    #: point contacts of unknown fingers).
    torsion: float | None = None
    #: Overrides of the ranking weights, by name (the rest: the hand file's, else the core's).
    weights: dict[str, float] | None = None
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
    #: Dex-Net 2.0's robust quality of grasps with poses (None: not computed).
    robust: RobustQualityOptions | None = None
    #: ``graspy`` or a peer's: ``graspit``, ``dexnet``, ``simox`` (see docs/quality.md).
    convention: str = "graspy"


def document_defaults(grasp_set: GraspSet) -> dict[str, Any]:
    """The friction model a grasps document was scored or planned with (its ``scoring``
    block): ``mu``, ``cone_edges`` and ``torsion``, for the options a user did not set, so that
    ``graspy plan --json | graspy score -`` scores as the planner did."""
    scoring = grasp_set.document.get("scoring")
    if not isinstance(scoring, dict) and grasp_set.grasps:
        # JSON Lines carry it on every grasp (graspy score --jsonl).
        scoring = grasp_set.grasps[0].get("scoring")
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


#: How far given contacts may lie from where the hand closes at the grasp's pose before
#: score says so, m (docs/grasps.md: the pose wins).
CONTACT_AGREEMENT = 1e-3


def _close_posed(
    grasps: list[dict[str, Any]],
    posed: list[int],
    mesh: Mesh,
    hand: Hand,
    analysis: Analysis,
    center: np.ndarray,
    r: float,
    options: ScoreOptions,
    torsion: float,
    source: str,
) -> tuple[dict[int, dict[str, Any]], list[int], int]:
    """Closes the hand at every posed grasp with the core's one closing model and scores it as
    plan scores its candidates. Returns the per-grasp pose scores (plan's terms and its ranking
    ``score``), the grasps where the hand closed on nothing, and how many grasps carried
    contacts that disagree with the closing by more than CONTACT_AGREEMENT."""
    poses = np.array([np.asarray(grasp_pose(grasps[i]), float).reshape(16) for i in posed])
    openings = np.array([grasp_opening(grasps[i], hand.max_opening) for i in posed], float)
    spreads = np.array([float(grasps[i].get("finger_spread", 0.0) or 0.0) for i in posed], float)
    if not np.all(np.isfinite(openings) & (openings >= 0)):
        bad = openings[~(np.isfinite(openings) & (openings >= 0))][0]
        raise InputError(f"{source}: grasp openings (width) must be lengths >= 0, got {bad}")
    weights = grasp_weights(options.weights)
    out = _core.score_poses(
        mesh._core,
        hand.to_json(),
        np.ascontiguousarray(poses),
        np.ascontiguousarray(openings),
        np.ascontiguousarray(spreads),
        center=[float(x) for x in analysis.center_of_mass],
        principal_axes=np.ascontiguousarray(analysis.principal_axes, dtype=float),
        torque_radius=r,
        mu=options.mu,
        cone_edges=options.cone_edges,
        torsion=torsion,
        mass=float(analysis.mass),
        weights_json=json.dumps(weights) if weights else None,
        presses=np.array([bool(grasps[i].get("press", False)) for i in posed]),
    )
    pose_scores: dict[int, dict[str, Any]] = {}
    missed: list[int] = []
    robust = None
    if options.robust is not None:
        noise = options.robust
        robust = _core.robust_quality(
            mesh._core,
            hand.to_json(),
            np.ascontiguousarray(poses),
            np.ascontiguousarray(openings),
            np.ascontiguousarray(spreads),
            center=[float(x) for x in analysis.center_of_mass],
            torque_radius=r,
            mu=options.mu,
            cone_edges=options.cone_edges,
            torsion=torsion,
            samples=int(noise.samples),
            translation=float(noise.translation),
            rotation=float(noise.rotation),
            friction=float(noise.friction),
            center_of_mass=float(noise.center_of_mass),
            seed=int(noise.seed),
            presses=np.array([bool(grasps[i].get("press", False)) for i in posed]),
        )
    disagree = 0
    for k, i in enumerate(posed):
        g = grasps[i]
        if not out["closed"][k]:
            missed.append(i)
            pose_scores[i] = {"open_collision": bool(out["open_collision"][k])}
            if robust is not None:
                pose_scores[i]["robust"] = {
                    key: float(robust[key][k]) for key in ("probability_force_closure", "mean_epsilon", "epsilon_p10")
                }
            continue
        contacts = out["contacts"][k]
        given = g.get("contacts")
        if given is not None:
            given_array = np.asarray(given, float)
            if given_array.shape != contacts.shape or float(np.max(np.linalg.norm(given_array - contacts, axis=-1))) > CONTACT_AGREEMENT:
                disagree += 1
        g["contacts"] = contacts.tolist()
        g["normals"] = out["normals"][k].tolist()
        g.pop("tangents", None)
        g["pads"] = [
            {"position": p.tolist(), "patch_area": float(a), "on_edge": bool(e), "travel": float(t)}
            for p, a, e, t in zip(out["pad_position"][k], out["patch_area"][k], out["on_edge"][k], out["travel"][k])
        ]
        record: dict[str, Any] = {"open_collision": bool(out["open_collision"][k])}
        for name in POSE_SCORES:
            value = out[name][k]
            record[name] = int(value) if name == "edge_contacts" else float(value)
        if robust is not None:
            record["robust"] = {key: float(robust[key][k]) for key in ("probability_force_closure", "mean_epsilon", "epsilon_p10")}
        pose_scores[i] = record
    return pose_scores, missed, disagree


#: The scores only a grasp with a pose has (the hand closed at it): plan's terms and its ranking.
POSE_SCORES = (
    "margin",
    "concavity",
    "balance",
    "pad_offset",
    "contact_patch",
    "edge_contacts",
    "depth",
    "load_ratio",
    "squeeze_angle",
    "score",
)


def grasp_weights(overrides: dict[str, float] | None) -> dict[str, float]:
    """The ranking weights' overrides, checked by name (the defaults are the core's)."""
    names = _core.default_weights()
    out = dict(overrides or {})
    for name in out:
        if name not in names:
            raise InputError(f"unknown weight '{name}' (weights: {', '.join(names)})")
    return out


def score_grasps(
    grasp_set: GraspSet,
    mesh: Mesh | None,
    options: ScoreOptions | None = None,
    *,
    on_warning: Callable[[str], object] | None = None,
) -> dict[str, Any]:
    """A copy of the grasps document with a ``scores`` map added to every grasp.

    A grasp with a pose is closed with the hand (the core's closing model, the one plan uses),
    whether or not it also carries contacts: the pose is what a robot executes. Where given
    contacts lie more than 1 mm from where the hand closes, one warning names the count. A grasp
    with contacts only is scored from them (plan's pad-aware terms and ranking need a pose).
    The document's ``object.scale`` is applied to `mesh` when it is the document's own mesh file
    loaded without a scale (:func:`graspy.grasps.object_mesh`).
    Warnings go to `on_warning` (default: Python's ``warnings``)."""
    options = options or ScoreOptions()
    if mesh is not None:
        # The document's object.scale (ACRONYM's object/scale) on its own mesh file.
        mesh = object_mesh(grasp_set, mesh)
    center, r, analysis = _frame(grasp_set, mesh, options)
    hand = options.hand if isinstance(options.hand, Hand) else load_hand(options.hand or grasp_set.document.get("gripper"))
    hand_named = options.hand is not None or grasp_set.document.get("gripper") is not None
    torsion = hand.contact_torsion if options.torsion is None else float(options.torsion)
    # Contacts of fingers nobody named are hard points unless the user says otherwise.
    contacts_torsion = torsion if (hand_named or options.torsion is not None) else 0.0
    # Shallow copies: every key score changes is replaced, never mutated in place.
    grasps = [dict(g) for g in grasp_set.grasps]
    found = [True] * len(grasps)
    source = grasp_set.source
    warnings: list[str] = []

    # Seed 002's planar grasps (plan --planar) place curling fingertips, not closing boxes:
    # their contacts are the planar model's and are kept.
    posed = [i for i, g in enumerate(grasps) if grasp_pose(g) is not None and not ("planar" in g and "contacts" in g)]
    pose_scores: dict[int, dict[str, Any]] = {}
    on_edge: dict[int, list[bool]] = {}
    if posed and mesh is not None and analysis is not None:
        pose_scores, missed, disagree = _close_posed(grasps, posed, mesh, hand, analysis, center, r, options, torsion, source)
        for i in missed:
            found[i] = False
        on_edge = {i: [bool(p["on_edge"]) for p in grasps[i]["pads"]] for i in posed if found[i]}
        if disagree:
            warnings.append(
                f"{source}: {disagree} grasp(s) carry contacts more than {CONTACT_AGREEMENT * 1e3:g} mm from where the hand "
                "closes at their pose; the pose wins (docs/grasps.md)"
            )
    elif any("contacts" not in grasps[i] for i in posed):
        raise InputError(f"{source}: grasps given as poses need the object's mesh (--object)")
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
        # A finger's edge contact resists no torsion (docs/quality.md); contacts without pads, the
        # model's.
        contact_torsion = np.array(
            [[0.0 if edge else torsion for edge in on_edge[i]] if i in on_edge else [contacts_torsion] * count for i in members],
            float,
        )
        peer = None
        if options.convention == "graspy":
            q = evaluate(
                p,
                n,
                center=center,
                torque_radius=r,
                mu=mu,
                cone_edges=options.cone_edges,
                torsion=contacts_torsion,
                tangents=tangents,
                linf=options.linf,
                volume=options.volume,
                ows=ows,
                contact_torsion=contact_torsion,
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
    # GraspIt! scores a grasp without force closure -1; one whose fingers met nothing must not
    # rank above it.
    no_grasp = -1.0 if options.convention == "graspit" else 0.0
    for i in range(len(grasps)):
        if not found[i]:
            scores[i] = {"force_closure": False, "epsilon": no_grasp, "rank": 0, "contacts_found": False}
        if i in pose_scores:
            scores[i].update(pose_scores[i])
    if options.robustness is not None:
        if mesh is None or analysis is None:
            raise InputError(f"{source}: robustness needs the object's mesh (--object)")
        records = evaluate_robustness(
            mesh,
            grasp_set.grasps,
            hand,
            center=center,
            torque_radius=r,
            extents=analysis.extents,
            mu=options.mu,
            cone_edges=options.cone_edges,
            torsion=torsion,
            options=options.robustness,
            principal_axes=analysis.principal_axes,
            mass=analysis.mass,
        )
        for i, record in enumerate(records):
            if record is not None:
                scores[i]["robustness"] = record
    for i, g in enumerate(grasps):
        g["scores"] = {**g.get("scores", {}), **scores[i]}

    for message in warnings:
        if on_warning is not None:
            on_warning(message)
        else:
            import warnings as _warnings

            _warnings.warn(message, UserWarning, stacklevel=2)
    out = dict(grasp_set.document)
    out["schema"] = SCHEMA_NAME
    out["schema_version"] = SCHEMA_VERSION
    out["grasps"] = grasps
    out["scoring"] = {
        "mu": options.mu,
        "cone_edges": options.cone_edges,
        "torsion": torsion if posed or hand_named else contacts_torsion,
        "gripper": hand.name,
        "weights": {**_core.default_weights(), **(hand.weights or {}), **grasp_weights(options.weights)},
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
