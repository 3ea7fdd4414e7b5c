"""Seed 002's three-finger planar grasps and their reliability learned from experience.

A planar three-finger hand (``[planar]`` in a hand file; the ``barrett`` preset has one) grasps
an extrusion from above; a hand pose (x, y, angle, spread) on the object's contour gives three
contacts and the nine features q1..q9 of seed 002 section 2.2 (:func:`evaluate`). Executed
grasps with their outcome class A (returned) .. E (not lifted) form an *experience* file
(:func:`read_experience`); :func:`learn` keeps what the distance-weighted KNN of section 4 needs,
:meth:`Model.predict` gives the posterior of each class, the most probable class and the class of
least risk under an error table of Table 2, and :func:`validate` runs section 4.3's protocol.
The numeric work is in the Rust core (``rust/graspy-core/src/reliability``); definitions and
choices are in ``docs/reliability.md``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy import __version__, _core
from graspy.errors import InputError
from graspy.hands import Hand
from graspy.io import read_json, read_text

FloatArray = npt.NDArray[np.float64]

#: Seed 002 section 2.2's features, in order (q1 .. q9).
FEATURE_NAMES = (
    "force_line",
    "real_focus_deviation",
    "finger_extension",
    "finger_spread",
    "real_focus_centering",
    "finger_limit",
    "point_arrangement",
    "triangle_size",
    "contact_curvature",
)
FEATURE_KEYS = tuple(f"q{k}" for k in range(1, 10))
#: Reliability classes, best first (seed 002 section 3).
CLASSES = "ABCDE"
#: Seed 002 Table 2's error tables.
ERROR_TABLES = ("2a", "2b", "2c")
#: Why a pose gives no grasp (status codes of the core).
INFEASIBLE = {
    1: "a fingertip starts inside the object",
    2: "a finger closes on nothing",
    3: "the contacts are collinear",
    4: "the spread is out of range",
}
#: The grids section 4.3's leave-one-out search for K and T runs over.
DEFAULT_KS = (1, 3, 5, 7, 9, 11, 15, 21, 31)
DEFAULT_TS = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 100.0)
#: Features enter the KNN distance capped at this value (10 times a middle grasp's): beyond it a
#: feature only says "bad", and an unbounded one (q2 and q5 when the force lines are nearly
#: parallel and their focus runs off to infinity) would otherwise decide every distance.
DEFAULT_FEATURE_CAP = 10.0
MODEL_SCHEMA = "graspy.reliability_model"
EXPERIENCE_SCHEMA = "graspy.experience"
SCHEMA_VERSION = 1


def _planar_hand(hand: Hand) -> _core.Hand:
    if hand.planar is None:
        raise InputError(f"hand '{hand.name}' has no [planar] section (seed 002's planar model); try --hand barrett")
    return hand.core


@dataclass
class PlanarGrasps:
    """Poses on one contour with their descriptors and features; rows without a grasp are NaN.

    Fingers are in Barrett order: 1 and 2 the spreading fingers, 3 the thumb.
    """

    poses: FloatArray
    #: 0 for a grasp; otherwise a key of :data:`INFEASIBLE`.
    status: npt.NDArray[np.int8]
    features: FloatArray
    contacts: FloatArray  # (M, 3, 2)
    forces: FloatArray  # (M, 3, 2)
    normals: FloatArray  # (M, 3, 2)
    extensions: FloatArray  # (M, 3)
    real_focus: FloatArray  # (M, 2)
    ideal_focus: FloatArray  # (M, 2)
    deviations: FloatArray  # (M, 3)
    curvatures: FloatArray  # (M, 3)
    contact_arc: FloatArray  # (M, 3)

    @property
    def feasible(self) -> npt.NDArray[np.bool_]:
        return np.asarray(self.status == 0)


def evaluate(points: npt.ArrayLike, hand: Hand, poses: npt.ArrayLike) -> PlanarGrasps:
    """Seed 002 sections 2.1-2.2 for hand `poses` (M, 4: x, y, angle, spread; m and rad) on a
    counter-clockwise contour `points` (N, 2), in parallel in the core."""
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
    q = np.ascontiguousarray(np.atleast_2d(np.asarray(poses, dtype=np.float64)))
    return PlanarGrasps(q, **_core.planar_evaluate(p, _planar_hand(hand), q))


@dataclass
class PlanarSampling:
    """The grid of hand poses :func:`plan_planar` tries."""

    angles: int = 36
    spreads: int = 6
    across: int = 9
    along: int = 5


def candidate_poses(points: npt.ArrayLike, hand: Hand, sampling: PlanarSampling | None = None) -> FloatArray:
    """The grid of hand poses (M, 4) over a contour."""
    s = sampling or PlanarSampling()
    if min(s.angles, s.spreads, s.across, s.along) < 1:
        raise InputError("the planar sampling counts must be >= 1")
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
    poses: FloatArray = _core.planar_candidates(p, _planar_hand(hand), [s.angles, s.spreads, s.across, s.along])
    return poses


def feature_dict(q: npt.ArrayLike) -> dict[str, float]:
    return {key: float(v) for key, v in zip(FEATURE_KEYS, np.asarray(q, dtype=float))}


def plan_planar(
    contour: Any, hand: Hand, *, top: int | None = 20, sampling: PlanarSampling | None = None, model: Model | None = None, table: str = "2a"
) -> dict[str, Any]:
    """Feasible three-finger grasps of `hand` on `contour` (a :class:`graspy.cops.Contour`),
    ranked, as a grasps document. Without a model the rank is the sum of the nine features
    (each normalised so that a middle grasp scores 1; lower is better); with one, the class of
    least risk first, then the posterior of class A."""
    from graspy.grasps import new_document

    poses = candidate_poses(contour.points, hand, sampling)
    result = evaluate(contour.points, hand, poses)
    ok = np.flatnonzero(result.feasible)
    totals = result.features[ok].sum(axis=1)
    prediction = model.predict(result.features[ok], table=table) if model is not None and len(ok) else None
    if prediction is not None:
        order = np.lexsort((totals, -prediction.posteriors[:, 0], prediction.least_risk))
    else:
        order = np.argsort(totals, kind="stable")
    if top is not None:
        order = order[:top]
    grasps = []
    for rank, k in enumerate(order):
        i = int(ok[k])
        grasp = _planar_grasp(contour, hand, result, i)
        grasp["planar"]["rank"] = rank
        grasp["planar"]["feature_sum"] = float(totals[k])
        if prediction is not None:
            grasp["reliability"] = prediction.record(int(k))
        grasps.append(grasp)
    counts = {INFEASIBLE[c]: int((result.status == c).sum()) for c in INFEASIBLE}
    obj = {
        "mesh" if Path(contour.source).suffix.lower() in (".obj", ".stl", ".ply") else "contour": os.path.abspath(contour.source)
        if os.path.exists(contour.source)
        else contour.source,
        "center_of_mass": contour.to_3d(contour.barycenter)[0].tolist(),
        "area": contour.area,
        "height": contour.height,
    }
    return new_document(
        grasps,
        obj,
        gripper=hand.name,
        planner={
            "graspy_version": __version__,
            "method": "seed 002 planar three-finger grid",
            "candidates": int(len(poses)),
            "feasible": int(len(ok)),
            "rejected": counts,
            "rank": "least-risk class, then P(A)" if prediction is not None else "sum of the nine features (lower is better)",
            "plane": {"u": contour.u.tolist(), "w": contour.w.tolist(), "normal": contour.normal.tolist(), "cut": contour.cut},
        },
    )


def _planar_grasp(contour: Any, hand: Hand, r: PlanarGrasps, i: int) -> dict[str, Any]:
    x, y, angle, spread = (float(v) for v in r.poses[i])
    closing = contour.normals_3d([[-math.sin(angle), math.cos(angle)]])[0]
    approach = -contour.normal
    third = np.cross(approach, closing)
    centre = contour.to_3d([[x, y]])[0]
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = approach, closing, third, centre
    assert hand.planar is not None
    return {
        "contacts": contour.to_3d(r.contacts[i]).tolist(),
        "normals": contour.normals_3d(r.normals[i]).tolist(),
        "T_object_gripper": pose.tolist(),
        "opening": float(np.ptp(r.contacts[i] @ np.array([-math.sin(angle), math.cos(angle)]))),
        "strategy": "planar_three_finger",
        "planar": {
            "pose": {"x": x, "y": y, "angle": angle, "spread": spread},
            "features": feature_dict(r.features[i]),
            "extensions": r.extensions[i].tolist(),
            "force_directions": contour.normals_3d(r.forces[i]).tolist(),
            "real_focus": contour.to_3d(r.real_focus[i : i + 1])[0].tolist(),
            "ideal_focus": contour.to_3d(r.ideal_focus[i : i + 1])[0].tolist(),
            "deviations": r.deviations[i].tolist(),
            "curvatures": r.curvatures[i].tolist(),
            "fingers": ["finger_1", "finger_2", "thumb"],
        },
    }


# ---- experience and the KNN model (seed 002 section 4) ----


@dataclass
class Experience:
    """Executed grasps: their features (n, 9), outcome class indices (0 = A .. 4 = E) and the
    configuration each belongs to."""

    features: FloatArray
    labels: npt.NDArray[np.uint8]
    configurations: list[str]
    conditions: list[dict[str, Any]] = field(default_factory=list)
    source: str = ""

    @property
    def groups(self) -> npt.NDArray[np.int64]:
        index: dict[str, int] = {}
        return np.array([index.setdefault(c, len(index)) for c in self.configurations], dtype=np.int64)

    def __len__(self) -> int:
        return len(self.labels)

    def select(self, conditions: Mapping[str, str]) -> Experience:
        """The samples whose ``conditions`` match all of `conditions` (values compared as text),
        e.g. {"weight": "light", "friction": "high"}: seed 002 keeps one data set per condition.

        Raises
        ------
        InputError : no sample matches.
        """
        if not conditions:
            return self
        keep = [i for i, c in enumerate(self.conditions) if all(str(c.get(k)) == str(v) for k, v in conditions.items())]
        if not keep:
            wanted = ", ".join(f"{k}={v}" for k, v in conditions.items())
            raise InputError(f"{self.source}: no executed grasp has conditions {wanted}")
        return Experience(
            self.features[keep], self.labels[keep], [self.configurations[i] for i in keep], [self.conditions[i] for i in keep], self.source
        )


def _features_of(value: Any, where: str) -> list[float]:
    if isinstance(value, Mapping):
        missing = [k for k in FEATURE_KEYS if k not in value]
        if missing:
            raise InputError(f"{where}: 'features' lacks {', '.join(missing)}")
        value = [value[k] for k in FEATURE_KEYS]
    if not isinstance(value, list) or len(value) != 9:
        raise InputError(f"{where}: 'features' must be nine numbers q1..q9 (a list or an object)")
    try:
        q = [float(v) for v in value]
    except (TypeError, ValueError):
        raise InputError(f"{where}: 'features' must be numbers") from None
    if not all(math.isfinite(v) for v in q):
        raise InputError(f"{where}: 'features' holds NaN or infinite values")
    return q


def _grasp_features(grasp: Any, where: str, base: Path, cache: dict[tuple[str, str], tuple[Any, Hand]]) -> list[float]:
    """Features of an experience line's ``grasp``: {"object": contour or mesh file, "pose":
    [x, y, angle, spread], "hand": name or file (default barrett)}."""
    from graspy.cops import load_contour
    from graspy.hands import load_hand

    if not isinstance(grasp, Mapping) or "object" not in grasp or "pose" not in grasp:
        raise InputError(f'{where}: \'grasp\' must be {{"object": FILE, "pose": [x, y, angle, spread]}}')
    obj = str(grasp["object"])
    path = obj if os.path.isabs(obj) else str(base / obj)
    hand_name = str(grasp.get("hand", "barrett"))
    key = (path, hand_name)
    if key not in cache:
        try:
            cache[key] = (load_contour(path), load_hand(hand_name))
        except Exception as error:  # the loaders' errors already name the file
            raise InputError(f"{where}: {error}") from None
    contour, hand = cache[key]
    try:
        pose = np.asarray(grasp["pose"], dtype=float).reshape(1, 4)
    except (TypeError, ValueError):
        raise InputError(f"{where}: 'pose' must be four numbers x, y, angle, spread") from None
    r = evaluate(contour.points, hand, pose)
    if r.status[0] != 0:
        raise InputError(f"{where}: the grasp is infeasible: {INFEASIBLE[int(r.status[0])]}")
    return [float(v) for v in r.features[0]]


def read_experience(path: str | os.PathLike[str]) -> Experience:
    """An experience file: JSON Lines, one executed grasp per line, ``{"configuration": ID,
    "features": [q1..q9] or {"q1": ..}, "outcome": "A".."E", "conditions": {...}}``; instead
    of ``features`` a line may give ``grasp`` (object file, pose, hand) to compute them. Blank
    lines and lines starting with ``#`` are skipped. Errors name the file and the line.
    """
    name = os.fspath(path)
    text = read_text(name)
    base = Path(name).resolve().parent
    features: list[list[float]] = []
    labels: list[int] = []
    configurations: list[str] = []
    conditions: list[dict[str, Any]] = []
    cache: dict[tuple[str, str], tuple[Any, Hand]] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        where = f"{name}:{number}"
        try:
            row = json.loads(line)
        except ValueError as error:
            raise InputError(f"{where}: not valid JSON: {error}") from None
        if not isinstance(row, dict):
            raise InputError(f"{where}: a line must be a JSON object")
        if row.get("schema") == EXPERIENCE_SCHEMA:
            continue  # a header line
        outcome = row.get("outcome")
        if not isinstance(outcome, str) or outcome.upper() not in CLASSES or len(outcome) != 1:
            raise InputError(f"{where}: 'outcome' must be one of A, B, C, D, E, got {outcome!r}")
        if "configuration" not in row:
            raise InputError(f"{where}: 'configuration' is missing (the grasp configuration this trial executed)")
        if "features" in row:
            q = _features_of(row["features"], where)
        elif "grasp" in row:
            q = _grasp_features(row["grasp"], where, base, cache)
        else:
            raise InputError(f"{where}: a line needs 'features' (q1..q9) or 'grasp'")
        cond = row.get("conditions", {})
        if not isinstance(cond, dict):
            raise InputError(f"{where}: 'conditions' must be an object")
        features.append(q)
        labels.append(CLASSES.index(outcome.upper()))
        configurations.append(str(row["configuration"]))
        conditions.append(cond)
    if not labels:
        raise InputError(f"{name}: no executed grasps in the file")
    return Experience(np.asarray(features, dtype=np.float64), np.asarray(labels, dtype=np.uint8), configurations, conditions, name)


@dataclass
class Prediction:
    """Section 4's output for a set of query grasps."""

    posteriors: FloatArray
    most_probable: npt.NDArray[np.uint8]
    least_risk: npt.NDArray[np.uint8]
    risks: FloatArray
    table: str

    def record(self, i: int) -> dict[str, Any]:
        return {
            "class": CLASSES[int(self.least_risk[i])],
            "most_probable": CLASSES[int(self.most_probable[i])],
            "posterior": {c: float(p) for c, p in zip(CLASSES, self.posteriors[i])},
            "risk": {c: float(r) for c, r in zip(CLASSES, self.risks[i])},
            "error_table": self.table,
        }


@dataclass
class Model:
    """What prediction needs (seed 002 section 4.1): the experience, K, T and the feature scales
    (distances are Euclidean in q / scale; the features carry the seed's normalisation, so the
    scales default to 1)."""

    features: FloatArray
    labels: npt.NDArray[np.uint8]
    k: int
    t: float
    scales: FloatArray
    table: str = "2a"
    loo_error: float | None = None
    source: str = ""
    #: Features enter distances capped at this (:data:`DEFAULT_FEATURE_CAP`).
    cap: float = DEFAULT_FEATURE_CAP

    def predict(self, features: npt.ArrayLike, table: str | None = None) -> Prediction:
        q = np.ascontiguousarray(np.atleast_2d(np.asarray(features, dtype=np.float64)))
        table = table or self.table
        p = _core.knn_posteriors(
            distance_features(self.features, self.cap), self.labels, distance_features(q, self.cap), self.scales, k=self.k, t=self.t
        )
        d = _core.knn_decide(p, table)
        return Prediction(p, d["most_probable"], d["least_risk"], d["risks"], table)

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": MODEL_SCHEMA,
            "schema_version": SCHEMA_VERSION,
            "graspy_version": __version__,
            "k": self.k,
            "t": self.t,
            "error_table": self.table,
            "loo_error": self.loo_error,
            "features": list(FEATURE_KEYS),
            "scales": self.scales.tolist(),
            "feature_cap": self.cap,
            "classes": list(CLASSES),
            "experience": self.source,
            "data": {"features": self.features.tolist(), "outcomes": "".join(CLASSES[c] for c in self.labels)},
        }

    @classmethod
    def from_dict(cls, data: Any, source: str) -> Model:
        try:
            if data.get("schema") != MODEL_SCHEMA:
                raise KeyError("schema")
            if data.get("schema_version") != SCHEMA_VERSION:
                raise InputError(f"{source}: model schema_version {data.get('schema_version')} is not {SCHEMA_VERSION}")
            features = np.asarray(data["data"]["features"], dtype=np.float64)
            labels = np.array([CLASSES.index(c) for c in data["data"]["outcomes"]], dtype=np.uint8)
            model = cls(
                features.reshape(-1, 9),
                labels,
                int(data["k"]),
                float(data["t"]),
                np.asarray(data["scales"], dtype=np.float64),
                str(data.get("error_table", "2a")),
                data.get("loo_error"),
                source,
                float(data.get("feature_cap", DEFAULT_FEATURE_CAP)),
            )
        except (KeyError, TypeError, ValueError, AttributeError):
            raise InputError(f"{source}: not a graspy reliability model (write one with graspy learn)") from None
        if len(model.labels) != len(model.features) or not np.isfinite(model.features).all() or len(model.labels) == 0:
            raise InputError(f"{source}: the model's data is inconsistent (features and outcomes must match, finite)")
        if model.k < 1 or not (math.isfinite(model.t) and model.t > 0):
            raise InputError(f"{source}: the model's K must be >= 1 and T > 0, got K = {model.k}, T = {model.t}")
        if model.table not in ERROR_TABLES:
            raise InputError(f"{source}: unknown error table '{model.table}' (tables: {', '.join(ERROR_TABLES)})")
        if model.scales.shape != (9,) or not (np.isfinite(model.scales).all() and (model.scales > 0).all()):
            raise InputError(f"{source}: the model's scales must be nine positive numbers")
        if not model.cap > 0:
            raise InputError(f"{source}: the model's feature_cap must be positive")
        return model


def load_model(path: str | os.PathLike[str]) -> Model:
    return Model.from_dict(read_json(path), os.fspath(path))


def distance_features(features: npt.ArrayLike, cap: float = DEFAULT_FEATURE_CAP) -> FloatArray:
    """The features as the KNN compares them: each capped at `cap` (:data:`DEFAULT_FEATURE_CAP`)."""
    q = np.ascontiguousarray(np.atleast_2d(np.asarray(features, dtype=np.float64)))
    out: FloatArray = np.minimum(q, cap)
    return out


def _scales(scales: npt.ArrayLike | None) -> FloatArray:
    s = np.ones(9) if scales is None else np.asarray(scales, dtype=np.float64)
    if s.shape != (9,) or not (np.isfinite(s).all() and (s > 0).all()):
        raise InputError("the feature scales must be nine positive numbers")
    return s


def learn(
    experience: Experience,
    *,
    ks: Iterable[int] = DEFAULT_KS,
    ts: Iterable[float] = DEFAULT_TS,
    table: str = "2a",
    scales: Sequence[float] | None = None,
    k: int | None = None,
    t: float | None = None,
    cap: float = DEFAULT_FEATURE_CAP,
) -> Model:
    """A model from `experience`: K and T by leave-one-out on the full set under `table`
    (seed 002 section 4.3), unless both are given; distances use features capped at `cap`."""
    s = _scales(scales)
    if len(experience) < 2:
        raise InputError(f"{experience.source}: learning needs at least 2 executed grasps")
    if table not in ERROR_TABLES:
        raise InputError(f"unknown error table '{table}' (tables: {', '.join(ERROR_TABLES)})")
    kk = [k] if k is not None else [int(v) for v in ks]
    tt = [t] if t is not None else [float(v) for v in ts]
    best = _core.knn_choose(distance_features(experience.features, cap), experience.labels, s, ks=kk, ts=tt, table=table)
    return Model(
        experience.features, experience.labels, int(best["k"]), float(best["t"]), s, table, float(best["error"]), experience.source, cap
    )


def leave_one_grasp_out(
    experience: Experience, k: int, t: float, scales: npt.ArrayLike | None = None, cap: float = DEFAULT_FEATURE_CAP
) -> FloatArray:
    """Posteriors of every sample from the samples of all other configurations."""
    g = experience.groups
    q = distance_features(experience.features, cap)
    p: FloatArray = _core.knn_posteriors(q, experience.labels, q, _scales(scales), k=k, t=t, train_groups=g, query_groups=g)
    return p


def validate(
    experience: Experience,
    *,
    sizes: Sequence[int] | None = None,
    repeats: int = 20,
    seed: int = 0,
    table: str = "2a",
    k: int | None = None,
    t: float | None = None,
    scales: Sequence[float] | None = None,
) -> dict[str, Any]:
    """Seed 002 section 4.3 on `experience`: K and T by leave-one-out (unless given), then
    leave-one-grasp-out error rates under tables 2a/2b/2c (Table 3/4), the error-type
    composition against the random baseline from the class priors (Table 5), the detailed table
    (Table 6) under `table`, and the size-sensitivity curve (Fig. 9)."""
    model = learn(experience, table=table, scales=scales, k=k, t=t)
    g = experience.groups
    if len(np.unique(g)) < 2:
        raise InputError(f"{experience.source}: leave-one-grasp-out needs at least 2 configurations")
    p = leave_one_grasp_out(experience, model.k, model.t, model.scales, model.cap)
    rates = {}
    predictions = {}
    for name in ERROR_TABLES:
        least = _core.knn_decide(p, name)["least_risk"]
        predictions[name] = least
        rates[name] = float(_core.knn_summary(least, experience.labels, name)["mean_error"])
    summary = _core.knn_summary(predictions[table], experience.labels, table)
    types, confusion, random_types, priors = summary["error_types"], summary["confusion"], summary["random_error_types"], summary["priors"]
    n = len(experience)
    largest = n - int(np.bincount(g).min())
    if sizes is None:
        sizes = sorted({s for s in (10, 25, 50, 100, 150, 200, 300, 500, 1000) if s < largest} | {largest})
    sizes = [int(s) for s in sizes]
    if any(s < 1 for s in sizes) or repeats < 1:
        raise InputError("--sizes must be >= 1 and --repeats >= 1")
    curve = _core.knn_size_sensitivity(
        distance_features(experience.features, model.cap),
        experience.labels,
        g,
        model.scales,
        sizes=sizes,
        repeats=repeats,
        seed=seed,
        k=model.k,
        t=model.t,
        tables=list(ERROR_TABLES),
    )
    return {
        "schema": "graspy.validation",
        "schema_version": SCHEMA_VERSION,
        "graspy_version": __version__,
        "experience": experience.source,
        "samples": n,
        "configurations": int(len(np.unique(g))),
        "k": model.k,
        "t": model.t,
        "k_t_table": table,
        "loo_error": model.loo_error,
        "feature_cap": model.cap,
        "class_counts": {c: int((experience.labels == i).sum()) for i, c in enumerate(CLASSES)},
        "priors": {c: float(v) for c, v in zip(CLASSES, priors)},
        "leave_one_grasp_out": {"error": rates},
        "error_types": {"table": table, "knn": [float(v) for v in types], "random": [float(v) for v in random_types]},
        "confusion": {"table": table, "rows": "predicted", "columns": "real", "classes": list(CLASSES), "fractions": confusion.tolist()},
        "size_sensitivity": {
            "sizes": sizes,
            "repeats": repeats,
            "seed": seed,
            "error": {name: {"mean": curve[:, i, 0].tolist(), "std": curve[:, i, 1].tolist()} for i, name in enumerate(ERROR_TABLES)},
        },
    }


def predict_document(document: dict[str, Any], model_path: str, table: str | None = None, *, source: str = "") -> None:
    """Adds ``reliability`` (section 4's prediction) to every grasp of a grasps `document` from
    its ``planar.features``, in place.

    Raises
    ------
    InputError : the model cannot be read, or a grasp has no seed 002 features.
    """
    model = load_model(model_path)
    rows = []
    for k, g in enumerate(document["grasps"]):
        features = (g.get("planar") or {}).get("features") or g.get("features")
        if features is None:
            raise InputError(f"{source}: grasp {k} has no seed 002 features ('planar.features'); plan with --planar")
        rows.append(_features_of(features, f"{source}: grasp {k}"))
    if not rows:
        return
    prediction = model.predict(np.asarray(rows), table=table)
    for k, g in enumerate(document["grasps"]):
        g["reliability"] = prediction.record(k)
    document["reliability_model"] = {
        "model": os.path.abspath(model_path),
        "k": model.k,
        "t": model.t,
        "error_table": prediction.table,
        "experience_size": int(len(model.labels)),
    }


def error_table(name: str) -> FloatArray:
    """Seed 002 Table 2 `name` as [predicted, real] over classes A..E."""
    table: FloatArray = _core.error_table(name)
    return table


# ---- synthetic experience (for demos and tests) ----

#: The hidden rule's weights over q1..q9: a grasp's latent badness is sum w_k min(q_k, 4).
HIDDEN_WEIGHTS = (1.0, 0.4, 0.6, 0.8, 0.8, 0.6, 0.7, 0.5, 0.3)
#: Fractions of configurations in classes A, B, C, D below the thresholds (the rest E).
HIDDEN_QUANTILES = (0.25, 0.4, 0.55, 0.75)


def synthetic_experience(
    contours: Sequence[Any], hand: Hand, *, configurations: int = 10, trials: int = 12, noise: float = 0.35, seed: int = 0
) -> list[dict[str, Any]]:
    """Experience lines from a documented hidden rule: for each contour, `configurations`
    feasible grasps drawn at random from the candidate grid, each executed `trials` times with
    the pose perturbed (N(0, 3 mm) in position, N(0, 2 deg) in angle: the object presented
    again); each trial's latent badness is s = sum w_k min(q_k, 4) (:data:`HIDDEN_WEIGHTS`) of
    its own features plus N(0, `noise` x the spread of s) noise, and its class is where s falls
    among the quantiles :data:`HIDDEN_QUANTILES` of the noiseless s over all chosen
    configurations (A below the first ... E above the last)."""
    rng = np.random.default_rng(seed)
    w = np.asarray(HIDDEN_WEIGHTS)
    rows: list[tuple[str, str, FloatArray]] = []
    for ci, contour in enumerate(contours):
        poses = candidate_poses(contour.points, hand)
        r = evaluate(contour.points, hand, poses)
        ok = np.flatnonzero(r.feasible)
        if not len(ok):
            continue
        chosen = rng.choice(ok, size=min(configurations, len(ok)), replace=False)
        for j, idx in enumerate(chosen):
            base = poses[idx]
            perturbed = np.repeat(base[None, :], trials, axis=0)
            perturbed[1:, :2] += rng.normal(0.0, 0.003, size=(trials - 1, 2))
            perturbed[1:, 2] += rng.normal(0.0, math.radians(2.0), size=trials - 1)
            pr = evaluate(contour.points, hand, perturbed)
            q = np.where(pr.feasible[:, None], pr.features, r.features[idx][None, :])
            name = f"{Path(contour.source).stem}-{ci}-{j}"
            for t in range(trials):
                rows.append((name, contour.source, q[t]))
    if not rows:
        raise InputError("no feasible grasps on the given objects for this hand")
    latent = np.array([float(np.minimum(q, 4.0) @ w) for _, _, q in rows])
    per_config: dict[str, list[float]] = {}
    for (name, _, _), s in zip(rows, latent):
        per_config.setdefault(name, []).append(s)
    centres = np.array([np.mean(v) for v in per_config.values()])
    thresholds = np.quantile(centres, HIDDEN_QUANTILES)
    spread = float(np.std(latent)) or 1.0
    noisy = latent + rng.normal(0.0, noise * spread, size=len(latent))
    out = []
    for (name, source, q), s in zip(rows, noisy):
        cls = CLASSES[int(np.searchsorted(thresholds, s))]
        out.append(
            {
                "configuration": name,
                "features": feature_dict(q),
                "outcome": cls,
                "conditions": {"object": os.path.basename(source), "synthetic": True},
            }
        )
    return out


__all__ = [
    "CLASSES",
    "DEFAULT_FEATURE_CAP",
    "ERROR_TABLES",
    "FEATURE_KEYS",
    "FEATURE_NAMES",
    "Experience",
    "Model",
    "PlanarGrasps",
    "PlanarSampling",
    "Prediction",
    "candidate_poses",
    "distance_features",
    "error_table",
    "evaluate",
    "feature_dict",
    "leave_one_grasp_out",
    "learn",
    "load_model",
    "plan_planar",
    "predict_document",
    "read_experience",
    "synthetic_experience",
    "validate",
]
