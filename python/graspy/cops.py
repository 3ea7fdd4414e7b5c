"""Seed 001's contact point selection model (CoPS): human-like thumb and index-finger grasps on
planar objects, from the penalty of every ordered pair of contour points.

The model, its rules and graspy's choices where the seed is silent are in ``docs/cops.md``;
the map is computed in the Rust core (``rust/graspy-core/src/cops``).

>>> contour = load_contour("objects/cops_ellipse.obj")          # doctest: +SKIP
>>> result = penalty_map(contour, CopsOptions(nga_deg=90))       # doctest: +SKIP
>>> result.best(3)                                               # doctest: +SKIP
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy import __version__, _core
from graspy.errors import InputError
from graspy.io import parse_json, read_text
from graspy.mesh import Units, load_mesh

#: The four rules of seed 001 eqs. (11), (12).
RULES = ("gamma", "alpha", "tau", "lambda")
#: Seed 001's penalty functions f = weight * |x|^exponent; alpha has a clockwise (cw) and a
#: counter-clockwise (ccw) branch.
#: The core's (`graspy_core::cops`): gamma (1, 2), alpha_cw (1.77, 1.76), alpha_ccw (0.78, 1.9),
#: tau (5.52e3, 1.82), lambda (4.87, 1).
_CORE_DEFAULTS = _core.core_defaults()


def _law(name: str) -> tuple[float, float]:
    return float(_CORE_DEFAULTS[f"cops.{name}.weight"]), float(_CORE_DEFAULTS[f"cops.{name}.exponent"])


DEFAULT_LAWS: dict[str, tuple[float, float]] = {name: _law(name) for name in ("gamma", "alpha_cw", "alpha_ccw", "tau", "lambda")}
#: Seed 001 Fig. 6's reduced model with one NGA penalty for both directions; the seed does not
#: print its fit, so graspy takes the mean of the two branches' weights and exponents.
SYMMETRIC_ALPHA = _law("alpha_symmetric")
#: Seed 001's set-up: the hand starts 36 cm to the right of the object.
DEFAULT_START_OFFSET = (0.36, 0.0)
#: Seed 001 Fig. 2 draws the natural grasp angle vertical (thumb below, finger above).
DEFAULT_NGA_DEG = 90.0
#: Height of an object given as a contour file, m (seed 001's objects are 1 to 1.5 cm high).
DEFAULT_HEIGHT = 0.01
#: Local minima closer than this fraction of the perimeter at both contacts are one grasp.
DEFAULT_SEPARATION = 0.05
MESH_SUFFIXES = (".obj", ".stl", ".ply")


@dataclass(frozen=True)
class Contour:
    """A closed planar contour, counter-clockwise seen from above, with inward unit normals.

    Plane coordinates (x, y) are along ``u`` and ``w``; a contour point p is the 3-D point
    ``x u + y w + cut normal`` of the object frame.
    """

    points: npt.NDArray[np.float64]
    normals: npt.NDArray[np.float64]
    area: float
    barycenter: npt.NDArray[np.float64]
    perimeter: float
    source: str
    #: The object's height along the support normal, and where the contour was cut.
    height: float
    cut: float
    u: npt.NDArray[np.float64] = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    w: npt.NDArray[np.float64] = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    normal: npt.NDArray[np.float64] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    #: The mesh's volume, when the contour comes from a mesh (mass = density x volume), m^3.
    volume: float | None = None
    #: The mass a contour file gives, kg.
    mass: float | None = None
    #: What loading noticed: a reversed clockwise contour, extra loops dropped.
    warnings: tuple[str, ...] = ()

    def to_3d(self, xy: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Plane points (k, 2) as object-frame points (k, 3) at the cut's height."""
        p = np.atleast_2d(np.asarray(xy, dtype=float))
        return p[:, :1] * self.u + p[:, 1:2] * self.w + self.cut * self.normal

    def normals_3d(self, normals: npt.ArrayLike) -> npt.NDArray[np.float64]:
        n = np.atleast_2d(np.asarray(normals, dtype=float))
        return n[:, :1] * self.u + n[:, 1:2] * self.w

    def arc_length(self) -> npt.NDArray[np.float64]:
        """Contour length from the origin O (point 0) to each point, counter-clockwise."""
        steps = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(steps)])


def _read_contour_file(path: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None, dict[str, Any]]:
    text = read_text(path)
    extra: dict[str, Any] = {}
    normals = None
    if path.suffix.lower() == ".json":
        data = parse_json(text, str(path))
        if not isinstance(data, dict) or "points" not in data:
            raise InputError(f"{path}: a contour file is a JSON object with 'points': [[x, y], ...]")
        points = _xy(data["points"], path, "points")
        if data.get("normals") is not None:
            normals = _xy(data["normals"], path, "normals")
        for key in ("barycenter", "mass", "height"):
            if key in data:
                extra[key] = data[key]
    else:
        rows = []
        header_seen = False
        # Lines split as str.splitlines splits them (a lone '\r' too), so csv never meets a
        # line break inside a field; what else csv refuses is one line below.
        try:
            parsed = list(csv.reader(text.splitlines()))
        except csv.Error as error:
            raise InputError(f"{path}: not a CSV contour file: {error}") from None
        for number, row in enumerate(parsed, start=1):
            cells = [c.strip() for c in row if c.strip()]
            if not cells or cells[0].startswith("#"):
                continue
            try:
                rows.append([float(cells[0]), float(cells[1])])
            except (ValueError, IndexError):
                # One header line (e.g. "x,y") may come before the numbers.
                if rows or header_seen:
                    raise InputError(f"{path}: line {number}: expected 'x,y' numbers, got {','.join(cells)!r}") from None
                header_seen = True
        points = _xy(rows, path, "points")
    return points, normals, extra


def _xy(values: Any, path: Path, key: str) -> npt.NDArray[np.float64]:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{path}: '{key}' must be [[x, y], ...] numbers") from None
    if a.ndim != 2 or a.shape[1] != 2 or len(a) == 0:
        raise InputError(f"{path}: '{key}' must be [[x, y], ...], got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{path}: '{key}' holds NaN or infinite values")
    return a


def load_contour(
    path: str | os.PathLike[str],
    *,
    points: int = 360,
    units: Units | None = None,
    height: float | None = None,
    support_normal: tuple[float, float, float] = (0.0, 0.0, 1.0),
) -> Contour:
    """A planar object's contour: from a mesh (the cross-section parallel to the support plane
    at mid-height) or a contour file (JSON ``{"points": [[x, y], ...], "normals": ...}`` or CSV
    ``x,y`` lines, metres unless `units`). Resampled to `points` points by arc length (0 keeps a
    file's points as given).

    Raises
    ------
    InputError : bad file, self-intersecting or open contour, bad option.
    MeshError : the mesh file cannot be read.
    """
    path = Path(path)
    if points < 0:
        raise InputError("--points must be >= 0")
    scale = {None: 1.0, "m": 1.0, "cm": 0.01, "mm": 0.001}[units]
    warnings: list[str] = []
    if path.suffix.lower() in MESH_SUFFIXES:
        mesh = load_mesh(path, units=units)
        normal = np.asarray(support_normal, dtype=float)
        if not (np.isfinite(normal).all() and np.linalg.norm(normal) > 0):
            raise InputError("--support-normal must be a non-zero finite vector")
        section = _core.cops_section(mesh._core, [float(x) for x in normal / np.linalg.norm(normal)])
        raw = section["points"]
        if section["recut"] is not None:
            warnings.append(
                f"the cross-section at mid-height is not one simple closed loop around the object ({section['recut']}); "
                f"cut at {section['fraction']:.0%} of the height instead"
            )
        loops = section["loops"]
        if loops > 1:
            warnings.append(f"the cross-section has {loops - 1} hole(s) inside its outer loop; the outer loop is the contour")
        count = points if points > 0 else len(raw)
        try:
            c = _core.cops_prepare(np.ascontiguousarray(raw), count)
        except InputError as error:
            raise InputError(f"{path}: {error}") from None
        mass = _core.mass_properties(mesh._core, 1.0)["mass_properties"]
        return Contour(
            c["points"],
            c["normals"],
            c["area"],
            np.asarray(c["barycenter"]),
            c["perimeter"],
            str(path),
            section["top"] - section["base"],
            section["cut"],
            np.asarray(section["u"]),
            np.asarray(section["w"]),
            np.asarray(section["normal"]),
            volume=float(mass["volume"]),
            warnings=tuple(warnings),
        )
    raw_points, raw_normals, extra = _read_contour_file(path)
    raw_points = raw_points * scale
    # A closing point repeating the first is the same polygon.
    if len(raw_points) > 3 and np.array_equal(raw_points[0], raw_points[-1]):
        raw_points = raw_points[:-1]
        if raw_normals is not None and len(raw_normals) == len(raw_points) + 1:
            raw_normals = raw_normals[:-1]
    try:
        c = _core.cops_prepare(np.ascontiguousarray(raw_points), points, None if raw_normals is None else np.ascontiguousarray(raw_normals))
    except InputError as error:
        raise InputError(f"{path}: {error}") from None
    if c["reversed"]:
        warnings.append("the contour is clockwise seen from above; it was reversed")
    if height is None:
        # A file's height is in the file's units; the default and --height are metres.
        height = float(extra["height"]) * scale if "height" in extra else DEFAULT_HEIGHT
    if not (math.isfinite(height) and height > 0):
        raise InputError(f"{path}: the height must be a positive length, got {height}")
    barycenter = _xy([extra["barycenter"]], path, "barycenter")[0] * scale if "barycenter" in extra else np.asarray(c["barycenter"])
    mass = None
    if "mass" in extra:
        try:
            mass = float(extra["mass"])
        except (TypeError, ValueError):
            raise InputError(f"{path}: 'mass' must be a number (kg)") from None
    return Contour(
        c["points"],
        c["normals"],
        c["area"],
        barycenter,
        c["perimeter"],
        str(path),
        height,
        0.5 * height,
        mass=mass,
        warnings=tuple(warnings),
    )


@dataclass
class CopsOptions:
    """The grasper and the rules (seed 001); lengths in m, the NGA in degrees."""

    #: Natural grasp angle, degrees counter-clockwise from +x (u) seen from above.
    nga_deg: float = DEFAULT_NGA_DEG
    #: Where the hand starts; default: 0.36 m along +x from the barycenter (seed 001's set-up).
    start: tuple[float, float] | None = None
    #: Object mass, kg; default: density x the mesh's volume, or x area x height for a contour.
    mass: float | None = None
    density: float = 1000.0
    #: Overrides the barycenter (e.g. seed 001 Experiment 2's ellipses with a lead insert).
    barycenter: tuple[float, float] | None = None
    #: The rules switched on.
    rules: tuple[str, ...] = RULES
    #: One NGA penalty for both directions (seed 001 Fig. 6's reduced model).
    symmetric_nga: bool = False
    #: Overrides of the penalty functions' weights and exponents by name: gamma, alpha_cw,
    #: alpha_ccw, tau, lambda.
    weights: dict[str, float] = field(default_factory=dict)
    exponents: dict[str, float] = field(default_factory=dict)

    def laws(self) -> dict[str, tuple[float, float]]:
        laws = dict(DEFAULT_LAWS)
        if self.symmetric_nga:
            laws["alpha_cw"] = laws["alpha_ccw"] = SYMMETRIC_ALPHA
        for kind, table in (("weight", self.weights), ("exponent", self.exponents)):
            for name, value in table.items():
                if name not in laws:
                    raise InputError(f"unknown rule '{name}' for a {kind} (rules: {', '.join(laws)})")
                a, b = laws[name]
                laws[name] = (float(value), b) if kind == "weight" else (a, float(value))
        return laws

    def core_rules(self) -> _core.CopsRules:
        """The rules switched on with their penalty functions, as the core's
        :class:`graspy._core.CopsRules` (checked: weights finite and >= 0, exponents > 0)."""
        unknown = [r for r in self.rules if r not in RULES]
        if unknown:
            raise InputError(f"--rules: unknown rule '{unknown[0]}' (rules: {', '.join(RULES)})")
        laws = self.laws()

        def law(name: str) -> dict[str, float]:
            return {"weight": laws[name][0], "exponent": laws[name][1]}

        spec: dict[str, Any] = {
            "gamma": law("gamma") if "gamma" in self.rules else None,
            "alpha": {"clockwise": law("alpha_cw"), "counter_clockwise": law("alpha_ccw")} if "alpha" in self.rules else None,
            "tau": law("tau") if "tau" in self.rules else None,
            "lambda": law("lambda") if "lambda" in self.rules else None,
        }
        return _core.CopsRules(**spec)


@dataclass
class PenaltyMap:
    """The N x N map ``map[i, j]`` for the thumb at contour point i and the index finger at j."""

    map: npt.NDArray[np.float64]
    contour: Contour
    options: CopsOptions
    nga: float
    mass: float
    barycenter: npt.NDArray[np.float64]
    start: npt.NDArray[np.float64]

    def terms(self, pairs: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(gamma, alpha, tau, lambda) and the penalties (the four and their sum) of `pairs`."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(pairs, dtype=np.int64)))
        out = _core.cops_terms(
            self.contour.points,
            self.contour.normals,
            p,
            nga=self.nga,
            mass=self.mass,
            barycenter=[float(x) for x in self.barycenter],
            start=[float(x) for x in self.start],
            rules=self.options.core_rules(),
        )
        return out["terms"], out["penalties"]

    def best(self, count: int = 5, separation: float | None = None) -> npt.NDArray[np.int64]:
        """The best grasp and the next local minima (on the torus), best first: (k, 2) pairs.

        Minima closer than `separation` (contour length, m; default
        :data:`DEFAULT_SEPARATION` of the perimeter) to a better one at both contacts are the
        same grasp and are left out."""
        c = self.contour
        if separation is None:
            separation = DEFAULT_SEPARATION * c.perimeter
        if not (math.isfinite(separation) and separation >= 0):
            raise InputError(f"--separation must be a length >= 0, got {separation}")
        spacing = c.perimeter / len(c.points)
        return _core.cops_local_minima(self.map, count, max(1, int(round(separation / spacing))))

    def quality_index(self, pairs: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Seed 001's q of each grasp: the percentage of all grasps with a higher penalty."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(pairs, dtype=np.int64)))
        return _core.cops_quality_index(self.map, p)

    def nearest_point(self, points_3d: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """The contour point nearest to each object-frame point, in the plane."""
        q = np.atleast_2d(np.asarray(points_3d, dtype=float))
        xy = np.stack([q @ self.contour.u, q @ self.contour.w], axis=1)
        d = np.linalg.norm(xy[:, None, :] - self.contour.points[None, :, :], axis=2)
        return np.asarray(d.argmin(axis=1), dtype=np.int64)


def penalty_map(contour: Contour, options: CopsOptions | None = None) -> PenaltyMap:
    """Seed 001 eqs. (1), (11), (12) for every ordered pair of the contour's points."""
    options = options or CopsOptions()
    if not math.isfinite(options.nga_deg):
        raise InputError("--nga must be a finite angle in degrees")
    barycenter = np.asarray(options.barycenter if options.barycenter is not None else contour.barycenter, dtype=float)
    if options.mass is not None:
        mass = float(options.mass)
    elif contour.mass is not None:
        mass = contour.mass
    elif contour.volume is not None:
        mass = options.density * contour.volume
    else:
        mass = options.density * contour.area * contour.height
    if not (math.isfinite(mass) and mass >= 0) or not (math.isfinite(options.density) and options.density > 0):
        raise InputError(f"--mass must be >= 0 kg and --density > 0 kg/m^3, got {mass} kg, {options.density} kg/m^3")
    start = np.asarray(options.start if options.start is not None else barycenter + np.asarray(DEFAULT_START_OFFSET), dtype=float)
    nga = math.radians(options.nga_deg)
    rules = options.core_rules()
    m = _core.cops_map(
        contour.points,
        contour.normals,
        nga=nga,
        mass=mass,
        barycenter=[float(x) for x in barycenter],
        start=[float(x) for x in start],
        rules=rules,
    )
    return PenaltyMap(m, contour, options, nga, mass, barycenter, start)


def to_document(result: PenaltyMap, top: int = 5, separation: float | None = None) -> dict[str, Any]:
    """The best grasps as a grasps document (two contacts at the cut's height, thumb first,
    inward normals), with each grasp's CoPS terms, so that ``graspy score`` reads them."""
    from graspy.grasps import new_document

    pairs = result.best(top, separation)
    c = result.contour
    arc = c.arc_length()
    grasps = []
    if len(pairs):
        terms, penalties = result.terms(pairs)
        q = result.quality_index(pairs)
        for k, (i, j) in enumerate(pairs):
            contacts = c.to_3d(c.points[[i, j]])
            normals = c.normals_3d(c.normals[[i, j]])
            grasps.append(
                {
                    "contacts": contacts.tolist(),
                    "normals": normals.tolist(),
                    "strategy": "cops",
                    "cops": {
                        "rank": k,
                        "thumb_index": int(i),
                        "finger_index": int(j),
                        "thumb_arc_length": float(arc[i]),
                        "finger_arc_length": float(arc[j]),
                        "gamma": float(terms[k, 0]),
                        "alpha": float(terms[k, 1]),
                        "tau": float(terms[k, 2]),
                        "lambda": float(terms[k, 3]),
                        "penalties": dict(zip(RULES, (float(x) for x in penalties[k, :4]))),
                        "penalty": float(penalties[k, 4]),
                        "quality_index": float(q[k]),
                    },
                }
            )
    center = c.to_3d(result.barycenter)[0]
    radius = float(np.max(np.linalg.norm(c.points - result.barycenter, axis=1)))
    obj = {
        "mesh" if Path(c.source).suffix.lower() in MESH_SUFFIXES else "contour": os.path.abspath(c.source)
        if os.path.exists(c.source)
        else c.source,
        "center_of_mass": center.tolist(),
        "torque_radius": radius,
        "mass": result.mass,
        "area": c.area,
        "height": c.height,
    }
    return new_document(
        grasps,
        obj,
        cops={
            "graspy_version": __version__,
            "points": len(c.points),
            "nga_deg": result.options.nga_deg,
            "start": [float(x) for x in result.start],
            "barycenter": [float(x) for x in result.barycenter],
            "mass": result.mass,
            "rules": list(result.options.rules),
            "laws": {k: {"weight": a, "exponent": b} for k, (a, b) in result.options.laws().items()},
            "plane": {"u": c.u.tolist(), "w": c.w.tolist(), "normal": c.normal.tolist(), "cut": c.cut},
            "origin": "contour point 0 (O): for a mesh, where the ray from the barycenter along +u leaves the contour",
        },
    )


def observed_quality(result: PenaltyMap, grasps_path: str) -> dict[str, Any]:
    """Seed 001's quality index of observed grasps: each grasp's two contacts (thumb first,
    index finger second; object frame, m) snap to their nearest contour points, and q is the
    percentage of all grasps with a higher penalty than that pair. Returns the per-grasp values
    and their mean (seed 001 reports 98.02 % for people on its objects)."""
    from graspy.errors import GraspsFileError
    from graspy.grasps import read_grasps

    grasp_set = read_grasps(grasps_path)
    rows = []
    pairs = []
    for k, g in enumerate(grasp_set.grasps):
        contacts = np.asarray(g.get("contacts", []), dtype=float)
        if contacts.shape != (2, 3):
            raise GraspsFileError(f"{grasps_path}: grasp {k}: an observed grasp needs two contacts (thumb, index finger)")
        i, j = result.nearest_point(contacts)
        if i == j:
            raise GraspsFileError(f"{grasps_path}: grasp {k}: both contacts snap to contour point {i}")
        pairs.append((int(i), int(j)))
        offsets = [
            float(np.hypot(*(np.array([p @ result.contour.u, p @ result.contour.w]) - result.contour.points[q])))
            for p, q in zip(contacts, (i, j))
        ]
        rows.append({"thumb_index": int(i), "finger_index": int(j), "snap_distance": max(offsets)})
    if not pairs:
        raise GraspsFileError(f"{grasps_path}: no grasps")
    q = result.quality_index(np.asarray(pairs))
    penalties = result.map[tuple(np.asarray(pairs).T)]
    for row, value, p in zip(rows, q, penalties):
        row["quality_index"] = float(value)
        row["penalty"] = float(p)
    return {"grasps": rows, "mean_quality_index": float(np.mean(q))}


__all__ = [
    "Contour",
    "CopsOptions",
    "PenaltyMap",
    "load_contour",
    "penalty_map",
    "to_document",
    "observed_quality",
    "RULES",
    "DEFAULT_LAWS",
]
