"""``graspy score``: the quality metrics of every grasp in a grasps file.

Contacts come from the file; missing normals come from the mesh at the closest surface point; a
grasp given only as a parallel-jaw pose gets its contacts by closing the jaws against the mesh.
All geometry and metrics run in the Rust core.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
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
    "p_hold",
)

#: Other names ``--metrics`` takes: ``linf`` for ``epsilon_linf``; ``default`` and ``all`` for
#: those sets.
METRIC_ALIASES = {"linf": "epsilon_linf"}

#: What score computes unless told otherwise: every metric but the two that cost far more than
#: the rest, the whole 6-D hull's ``volume`` (about 6x the time of epsilon) and the L-infinity
#: ``epsilon_linf`` (docs/quality.md, "Choosing metrics", has each one's cost per grasp).
DEFAULT_METRICS = frozenset(METRICS) - {"volume", "epsilon_linf"}

#: The metrics that need the grasp's wrenches (one call of the core's quality batch).
WRENCH_METRICS = frozenset({"force_closure", "epsilon", "rank", "volume", "epsilon_linf"})


def resolve_metrics(names: str | Iterable[str] | None = None, *, linf: bool = False, volume: bool | None = None) -> frozenset[str]:
    """The set of metric keys to compute: `names` (comma-separated text or names; None: the
    default set), ``linf=True`` adding ``epsilon_linf`` and ``volume`` True / False adding or
    removing ``volume`` (the options ``--linf`` and ``--no-volume`` of before ``--metrics``).

    Raises InputError for an unknown name or an empty set."""
    if names is None:
        chosen = set(DEFAULT_METRICS)
    else:
        items = names.split(",") if isinstance(names, str) else list(names)
        chosen = set()
        for item in items:
            name = str(item).strip()
            if name == "default":
                chosen |= DEFAULT_METRICS
            elif name == "all":
                chosen |= set(METRICS)
            elif name in METRICS or name in METRIC_ALIASES:
                chosen.add(METRIC_ALIASES.get(name, name))
            else:
                shown = name if name else "(empty)"
                raise InputError(f"unknown metric '{shown}' (metrics: {', '.join(METRICS)}, linf, default, all)")
    if linf:
        chosen.add("epsilon_linf")
    if volume is True:
        chosen.add("volume")
    elif volume is False:
        chosen.discard("volume")
    if not chosen:
        raise InputError("no metrics chosen (metrics: " + ", ".join(METRICS) + ")")
    return frozenset(chosen)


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
    #: The metric keys of ``scores`` to compute (:data:`METRICS`; ``linf`` for ``epsilon_linf``):
    #: a tuple, a frozenset or comma-separated text; None: :data:`DEFAULT_METRICS` (everything
    #: but ``volume`` and ``epsilon_linf``). Status keys (``contacts_found``, ``open_collision``,
    #: with a mesh ``contacts_on_surface``)
    #: and what ``simox_samples``, ``robustness`` and ``robust`` add are always written.
    metrics: Iterable[str] | str | None = None
    #: Also ``epsilon_linf`` (as if named in ``metrics``).
    linf: bool = False
    #: True: also ``volume``; False: not ``volume`` even if named; None: as ``metrics`` says.
    volume: bool | None = None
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
        hand.core,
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
        weights=weights or None,
        presses=np.array([bool(grasps[i].get("press", False)) for i in posed]),
    )
    pose_scores: dict[int, dict[str, Any]] = {}
    missed: list[int] = []
    robust = None
    if options.robust is not None:
        noise = options.robust
        robust = _core.robust_quality(
            mesh._core,
            hand.core,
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
            if name == "edge_contacts":
                record[name] = int(value)
            elif name == "p_hold":
                # None where the weights are not the fitted ones (no calibration).
                record[name] = float(value) if np.isfinite(value) else None
            else:
                record[name] = float(value)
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
    "p_hold",
)


def grasp_weights(overrides: dict[str, float] | None) -> dict[str, float]:
    """The ranking weights' overrides, checked by name (the defaults are the core's)."""
    names = _core.default_weights()
    out = dict(overrides or {})
    for name in out:
        if name not in names:
            raise InputError(f"unknown weight '{name}' (weights: {', '.join(names)})")
    return out


def _chosen(scores: dict[str, Any], metrics: frozenset[str]) -> dict[str, Any]:
    """`scores` without the metrics that were not asked for (status keys and what other options
    add, such as ``simox_quality`` and ``robust``, stay)."""
    return {key: value for key, value in scores.items() if key in metrics or key not in METRICS_SET}


METRICS_SET = frozenset(METRICS)


class GraspScorer:
    """:func:`score_grasps` in two steps: the object's frame, the hand, the metrics and the object
    wrench space prepared once from a grasps document's header (`grasp_set`: its ``object``,
    ``gripper``; its grasps are not read), then :meth:`score` on batch after batch of grasps
    (``graspy score``'s JSON Lines streaming). Scoring a file in batches gives the lines scoring it
    whole gives, except with ``robustness`` or ``robust``, whose noise is seeded by a grasp's index
    in its batch."""

    def __init__(self, grasp_set: GraspSet, mesh: Mesh | None, options: ScoreOptions | None = None) -> None:
        options = options or ScoreOptions()
        metrics = resolve_metrics(options.metrics, linf=options.linf, volume=options.volume)
        if mesh is not None:
            # The document's object.scale (ACRONYM's object/scale) on its own mesh file.
            mesh = object_mesh(grasp_set, mesh)
        center, r, analysis = _frame(grasp_set, mesh, options)
        hand = options.hand if isinstance(options.hand, Hand) else load_hand(options.hand or grasp_set.document.get("gripper"))
        hand_named = options.hand is not None or grasp_set.document.get("gripper") is not None
        torsion = hand.contact_torsion if options.torsion is None else float(options.torsion)
        # Contacts of fingers nobody named are hard points unless the user says otherwise.
        contacts_torsion = torsion if (hand_named or options.torsion is not None) else 0.0
        source = grasp_set.source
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

        self.options = options
        self.metrics = metrics
        self.mesh = mesh
        self.center = center
        self.r = r
        self.analysis = analysis
        self.hand = hand
        self.hand_named = hand_named
        self.torsion = torsion
        self.contacts_torsion = contacts_torsion
        self.source = source
        self.simox_ows_offset = simox_ows_offset
        self.ows = ows
        #: Some grasp scored so far was closed from its pose.
        self.posed_any = False
        #: Grasps whose given contacts disagree with the closing, so far.
        self.disagree = 0
        #: How far contacts may lie from the mesh and be on it (the core's rule), m; grasps with
        #: a contact farther so far, and the farthest.
        self.contact_tolerance = mesh._core.contact_tolerance() if mesh is not None else float("nan")
        self.off_surface = 0
        self.off_surface_max = 0.0
        self.grasp_count = 0

    def score(self, batch: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Scored copies of `batch` (shallow: every key score changes is replaced, never mutated)."""
        options, metrics, mesh, center, r, analysis, hand = (
            self.options,
            self.metrics,
            self.mesh,
            self.center,
            self.r,
            self.analysis,
            self.hand,
        )
        torsion, contacts_torsion, source, ows = self.torsion, self.contacts_torsion, self.source, self.ows
        simox_ows_offset = self.simox_ows_offset
        # Shallow copies: every key score changes is replaced, never mutated in place.
        grasps = [dict(g) for g in batch]
        found = [True] * len(grasps)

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
            self.disagree += disagree
        elif any("contacts" not in grasps[i] for i in posed):
            raise InputError(f"{source}: grasps given as poses need the object's mesh (--object)")
        # Contacts without normals: the mesh's normal at the closest surface point.
        unnormalled = [i for i, g in enumerate(grasps) if found[i] and "normals" not in g]
        if unnormalled:
            if mesh is None:
                raise InputError(f"{source}: grasps without normals need the object's mesh (--object)")
            points = np.concatenate([np.asarray(grasps[i]["contacts"], float) for i in unnormalled])
            normals = mesh._core.closest_points(np.ascontiguousarray(points))["normals"]
            at = 0
            for i in unnormalled:
                count = len(grasps[i]["contacts"])
                grasps[i]["normals"] = normals[at : at + count].tolist()
                at += count

        by_count: dict[int, list[int]] = defaultdict(list)
        for i, g in enumerate(grasps):
            if found[i]:
                by_count[len(g["contacts"])].append(i)
        scores: list[dict[str, Any]] = [dict() for _ in grasps]
        for count, members in by_count.items():
            p = np.array([grasps[i]["contacts"] for i in members], float)
            n = np.array([grasps[i]["normals"] for i in members], float)
            if any("mu" in grasps[i] for i in members):
                mus = [grasps[i].get("mu", options.mu) for i in members]
                mu = np.array([[m] * count if np.isscalar(m) else m for m in mus], float)
            else:
                mu = np.full((len(members), count), float(options.mu))
            tangents = None
            if any("tangents" in grasps[i] for i in members):
                tangents = np.array([grasps[i].get("tangents", [[np.nan] * 3] * count) for i in members], float)
                if np.isnan(tangents).any():
                    raise InputError(f"{source}: give tangents for all grasps with {count} contacts or for none")
            # A finger's edge contact resists no torsion (docs/quality.md); contacts without pads, the
            # model's.
            if on_edge:
                contact_torsion = np.array(
                    [[0.0 if edge else torsion for edge in on_edge[i]] if i in on_edge else [contacts_torsion] * count for i in members],
                    float,
                )
            else:
                contact_torsion = np.full((len(members), count), float(contacts_torsion))
            peer = None
            q = None
            q_volume = None
            if options.convention == "graspy" and (metrics & WRENCH_METRICS or ows is not None):
                quality_args: dict[str, Any] = dict(
                    center=center,
                    torque_radius=r,
                    mu=mu,
                    cone_edges=options.cone_edges,
                    torsion=contacts_torsion,
                    tangents=tangents,
                    ows=ows,
                    contact_torsion=contact_torsion,
                )
                # Epsilon, force closure and rank always come from the expanding polytope, so that
                # asking for the volume (the whole hull, a second call) changes no other value.
                q = evaluate(p, n, linf="epsilon_linf" in metrics, volume=False, **quality_args)
                if "volume" in metrics:
                    q_volume = evaluate(p, n, volume=True, **{**quality_args, "ows": None})
            elif options.convention != "graspy":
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
            # Contacts off the object (a wrong frame, units or file) score as if on it; flag them.
            off = None
            if mesh is not None:
                distances = mesh._core.contact_distances(np.ascontiguousarray(p.reshape(-1, 3)), count)
                off = distances > self.contact_tolerance
                if off.any():
                    self.off_surface += int(off.sum())
                    self.off_surface_max = max(self.off_surface_max, float(distances[off].max()))
            com_d = align = None
            if metrics & {"com_distance", "axis_alignment"}:
                if analysis is not None:
                    criteria = _core.visual_criteria(
                        np.ascontiguousarray(p.reshape(-1, 3)),
                        count,
                        [float(x) for x in analysis.center_of_mass],
                        np.ascontiguousarray(analysis.principal_axes),
                    )
                else:
                    criteria = _core.visual_criteria(np.ascontiguousarray(p.reshape(-1, 3)), count, [float(x) for x in center], np.eye(3))
                com_d, align = criteria["com_distance"], criteria["axis_alignment"]
            for k, i in enumerate(members):
                s: dict[str, Any] = {}
                if peer is not None:
                    s = {
                        "force_closure": bool(peer["force_closure"][k]),
                        "epsilon": float(peer["epsilon"][k]),
                        "rank": int(peer["rank"][k]),
                    }
                    if np.isfinite(peer["volume"][k]):
                        s["volume"] = float(peer["volume"][k])
                    if options.convention == "simox":
                        s["simox_quality"] = float(peer["quality"][k])
                elif q is not None:
                    s = {
                        "force_closure": bool(q.force_closure[k]),
                        "epsilon": float(q.epsilon[k]),
                        "rank": int(q.rank[k]),
                    }
                    if q_volume is not None:
                        s["volume"] = float(q_volume.volume[k])
                    if "epsilon_linf" in metrics:
                        s["epsilon_linf"] = float(q.epsilon_linf[k])
                    if ows is not None:
                        s["simox_quality"] = float(q.simox_quality[k])
                if off is not None:
                    s["contacts_on_surface"] = not bool(off[k])
                if com_d is not None:
                    s["com_distance"] = float(com_d[k])
                if analysis is not None and align is not None:
                    s["axis_alignment"] = float(align[k])
                scores[i] = _chosen(s, metrics)
        # GraspIt! scores a grasp without force closure -1; one whose fingers met nothing must not
        # rank above it.
        no_grasp = -1.0 if options.convention == "graspit" else 0.0
        for i in range(len(grasps)):
            if not found[i]:
                scores[i] = {**_chosen({"force_closure": False, "epsilon": no_grasp, "rank": 0}, metrics), "contacts_found": False}
            if i in pose_scores:
                scores[i].update(_chosen(pose_scores[i], metrics))
        if options.robustness is not None:
            if mesh is None or analysis is None:
                raise InputError(f"{source}: robustness needs the object's mesh (--object)")
            records = evaluate_robustness(
                mesh,
                batch,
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

        self.posed_any = self.posed_any or bool(posed)
        self.grasp_count += len(grasps)
        return grasps

    def warnings(self) -> list[str]:
        """What scoring the batches so far found to warn about (one message per kind)."""
        out = []
        if self.disagree:
            out.append(
                f"{self.source}: {self.disagree} grasp(s) carry contacts more than {CONTACT_AGREEMENT * 1e3:g} mm from where the "
                "hand closes at their pose; the pose wins (docs/grasps.md)"
            )
        if self.off_surface:
            out.append(
                f"{self.source}: {self.off_surface} grasp(s) have contacts farther than {self.contact_tolerance * 1e3:.3g} mm from "
                f"the object's surface (up to {self.off_surface_max:.3g} m): scored as given, with contacts_on_surface false "
                "(wrong frame or units? docs/grasps.md)"
            )
        return out

    def scoring(self, posed_any: bool | None = None) -> dict[str, Any]:
        """The document's ``scoring`` block: the friction model, hand, weights and frame the
        grasps were scored with. `posed_any`: whether some grasp of the whole file has a pose
        (None: of those scored so far); with no hand named, it decides the torsion reported."""
        options, hand, center, r = self.options, self.hand, self.center, self.r
        posed = self.posed_any if posed_any is None else posed_any
        torsion, contacts_torsion, hand_named = self.torsion, self.contacts_torsion, self.hand_named
        return {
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
    scorer = GraspScorer(grasp_set, mesh, options)
    grasps = scorer.score(grasp_set.grasps)
    for message in scorer.warnings():
        if on_warning is not None:
            on_warning(message)
        else:
            import warnings as _warnings

            _warnings.warn(message, UserWarning, stacklevel=2)
    out = dict(grasp_set.document)
    out["schema"] = SCHEMA_NAME
    out["schema_version"] = SCHEMA_VERSION
    out["grasps"] = grasps
    out["scoring"] = scorer.scoring()
    return out
