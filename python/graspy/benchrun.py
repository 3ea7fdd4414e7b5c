"""``graspy bench``: analyze, plan and score every mesh of an object set, resumably and in parallel.

One call of :func:`run_object` does everything for one mesh (load, analyze, plan, score, with the
run's settings and seed) and returns one JSON-able record and the mesh's scored grasps document;
a mesh that fails gives a record with its error instead. :func:`run_bench` runs it over an object
set on an executor (a local thread pool by default, or a Ray or Dask cluster) and writes each
result as it arrives, atomically, under the run directory::

    RUN_DIR/run.json              the run: settings, inputs, executor, counts, status
    RUN_DIR/records/NAME.json     one record per object (written when the object finishes)
    RUN_DIR/grasps/NAME.json      the object's scored grasps document (docs/grasps.md)
    RUN_DIR/records.jsonl         every record of the run, one per line, ordered by name
    RUN_DIR/summary.csv           one row per object, ordered by name

A record is the resume key's witness: running the same set again skips every object whose
record has the same key (the mesh file's SHA-256 and the settings' hash). :func:`compare` reads
two runs and gives per-object and overall differences. Formats: ``docs/bench.md``.
"""

from __future__ import annotations

import contextlib
import csv
import glob
import hashlib
import importlib
import io
import json
import math
import os
import re
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from graspy import __version__, _core
from graspy.errors import InputError
from graspy.hands import DEFAULT_HAND, Hand, load_hand
from graspy.io import dumps, write_atomic
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU

RECORD_SCHEMA = "graspy.bench.record"
RUN_SCHEMA = "graspy.bench.run"
COMPARISON_SCHEMA = "graspy.bench.comparison"
SCHEMA_VERSION = 1

#: The mesh formats graspy reads; a folder is searched (recursively) for these.
MESH_SUFFIXES = (".obj", ".stl", ".ply")
#: Executors of :func:`run_bench`.
EXECUTORS = ("local", "ray", "dask")
#: Record keys that change from run to run of the same settings (left out of comparisons).
VOLATILE_KEYS = ("timings", "worker")
#: The quantiles a record gives of each score over the object's kept grasps.
QUANTILES = {"min": 0.0, "q25": 0.25, "median": 0.5, "q75": 0.75, "max": 1.0}
#: Columns of ``summary.csv``.
SUMMARY_COLUMNS = (
    "name",
    "status",
    "grasps",
    "force_closure",
    "best_score",
    "best_epsilon",
    "epsilon_median",
    "epsilon_q25",
    "epsilon_q75",
    "best_strategy",
    "shape_class",
    "strategy",
    "candidates",
    "feasible",
    "simulated",
    "held",
    "time_load",
    "time_analyze",
    "time_plan",
    "time_score",
    "time_simulate",
    "time_total",
    "warnings",
    "error",
    "path",
    "sha256",
)


# --------------------------------------------------------------------------------------------
# Settings and the run file.
# --------------------------------------------------------------------------------------------


@dataclass
class AnalysisSettings:
    """analyze's options (also what shapes the planner's rules); see docs/analyze.md."""

    density: float = 1000.0
    hand_size: float | None = None
    hand_spread: float | None = None
    sos_ks: float = 1.0
    support_normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    top_reachable: bool = True
    deformable: bool = False
    deformation_allowed: bool = False


@dataclass
class PlanSettings:
    """plan's options (docs/plan.md); the seed is the run's."""

    samples: int = 2000
    rotations: int = 4
    top: int = 20
    mu: float = DEFAULT_MU
    cone_edges: int = DEFAULT_CONE_EDGES
    #: Soft-finger torsion, m; None: the hand's ``contact_torsion``.
    torsion: float | None = None
    torque_radius: float | None = None
    weights: dict[str, float] = field(default_factory=dict)


@dataclass
class ScoreSettings:
    """What the score stage adds to the planner's scores (docs/quality.md)."""

    #: The 6-D wrench-hull volume of every kept grasp.
    volume: bool = True
    #: The L-infinity epsilon.
    linf: bool = False
    #: Seed 004's OWS-in-GWS factor with this many surface samples (0: not computed).
    simox_samples: int = 0
    #: Robustness to object pose errors (seed 004 section 3.2) with this many samples (0: not computed).
    robustness_samples: int = 0


#: The SimOptions fields a run's simulate stage takes (docs/simulate.md); the friction, the
#: torsion and the density are the run's plan.mu, plan.torsion and analysis.density, and each
#: object runs on one worker (the run's workers are the objects').
SIMULATE_KEYS = (
    "grip_force",
    "timestep",
    "solref",
    "solimp",
    "impratio",
    "noslip_iterations",
    "lift_height",
    "shake_cycles",
    "shake_translation",
    "shake_rotation",
    "shake_frequency",
    "max_displacement",
    "max_rotation",
    "coacd_threshold",
    "max_hulls",
    "preprocess",
)


@dataclass
class BenchSettings:
    """Everything that decides an object's result: with the mesh file, the resume key."""

    hand: str = DEFAULT_HAND
    units: str | None = None
    seed: int = 0
    analysis: AnalysisSettings = field(default_factory=AnalysisSettings)
    plan: PlanSettings = field(default_factory=PlanSettings)
    score: ScoreSettings = field(default_factory=ScoreSettings)
    #: The simulate stage (``graspy simulate`` on each object's kept grasps): None is off, else
    #: the SimOptions fields of :data:`SIMULATE_KEYS` that differ from graspy simulate's defaults.
    simulate: dict[str, Any] | None = None

    def sim_options(self) -> Any:
        """The SimOptions of the simulate stage (None when it is off)."""
        if self.simulate is None:
            return None
        from graspy.simulate import SimOptions

        unknown = sorted(set(self.simulate) - set(SIMULATE_KEYS))
        if unknown:
            raise InputError(f"unknown simulate option '{unknown[0]}' (options: {', '.join(SIMULATE_KEYS)})")
        values: dict[str, Any] = {k: tuple(v) if k in ("solref", "solimp") else v for k, v in self.simulate.items()}
        options = SimOptions(mu=self.plan.mu, density=self.analysis.density, torsion=self.plan.torsion, workers=1, **values)
        options.validate()
        return options

    def check(self) -> None:
        """Raises InputError for a value no object could run with."""
        p, s = self.plan, self.score
        if self.units not in (None, "m", "cm", "mm"):
            raise InputError(f"units must be m, cm or mm, got '{self.units}'")
        if p.samples < 1 or p.rotations < 1:
            raise InputError("the number of samples and of rotations must be at least 1")
        from graspy import limits

        if p.samples > limits.max_samples():
            raise InputError(
                f"samples {p.samples} is more than the limit of {limits.max_samples()} (set {limits.SAMPLES_ENV} to change it)"
            )
        if p.cone_edges > limits.max_cone_edges():
            raise InputError(
                f"cone_edges {p.cone_edges} is more than the limit of {limits.max_cone_edges()} (set {limits.CONE_EDGES_ENV} to change it)"
            )
        if not 0 <= self.seed <= limits.MAX_SEED:
            raise InputError(f"seed must be a whole number in 0..2^64-1, got {self.seed}")
        if p.top < 0:
            raise InputError("top must be >= 0")
        if not (math.isfinite(p.mu) and p.mu >= 0):
            raise InputError(f"mu must be finite and >= 0, got {p.mu}")
        if p.cone_edges < 3:
            raise InputError(f"the friction pyramid needs at least 3 edges, got {p.cone_edges}")
        if s.simox_samples < 0 or s.robustness_samples < 0:
            raise InputError("simox_samples and robustness_samples must be >= 0")
        if not (math.isfinite(self.analysis.density) and self.analysis.density > 0):
            raise InputError(f"density must be a positive number, got {self.analysis.density}")
        from graspy.plan import DEFAULT_WEIGHTS

        for name, value in p.weights.items():
            if name not in DEFAULT_WEIGHTS:
                raise InputError(f"unknown weight '{name}' (weights: {', '.join(DEFAULT_WEIGHTS)})")
            if not math.isfinite(value):
                raise InputError(f"weight '{name}' must be finite")
        self.sim_options()


def resolve_settings(settings: BenchSettings) -> dict[str, Any]:
    """The settings as recorded and hashed: JSON-able, with the hand's whole definition (so a
    changed hand file changes the key) and graspy's version."""
    settings.check()
    hand = load_hand(settings.hand)
    resolved: dict[str, Any] = {
        "graspy_version": __version__,
        "hand": hand.name,
        "hand_definition": hand.to_dict(),
        "units": settings.units,
        "seed": int(settings.seed),
        "analysis": {**asdict(settings.analysis), "support_normal": [float(x) for x in settings.analysis.support_normal]},
        "plan": asdict(settings.plan),
        "score": asdict(settings.score),
    }
    options = settings.sim_options()
    if options is not None:
        # Only a run that simulates has the section, so that the keys of runs without it are
        # what they were. MuJoCo's version is part of the key: another engine, other outcomes.
        from graspy.simulate import _mujoco

        resolved["simulate"] = {
            "mujoco_version": str(_mujoco().__version__),
            "grip_force": options.grip_force,
            **{k: list(v) if isinstance(v, tuple) else v for k, v in options.protocol().items()},
        }
    return resolved


def settings_hash(resolved: dict[str, Any]) -> str:
    """SHA-256 of the resolved settings' canonical JSON."""
    text = json.dumps(resolved, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


#: The run file's keys: section -> key -> expected type(s). Values of ``None`` type are optional.
_RUN_FILE_KEYS: dict[str, dict[str, tuple[type, ...]]] = {
    "": {
        "objects": (str, list),
        "output": (str,),
        "hand": (str,),
        "units": (str,),
        "seed": (int,),
        "workers": (int,),
        "executor": (str,),
        "address": (str,),
        "retry_errors": (bool,),
    },
    "analysis": {
        "density": (int, float),
        "hand_size": (int, float),
        "hand_spread": (int, float),
        "sos_ks": (int, float),
        "support_normal": (list,),
        "top_reachable": (bool,),
        "deformable": (bool,),
        "deformation_allowed": (bool,),
    },
    "plan": {
        "samples": (int,),
        "rotations": (int,),
        "top": (int,),
        "mu": (int, float),
        "cone_edges": (int,),
        "torsion": (int, float),
        "torque_radius": (int, float),
        "weights": (dict,),
    },
    "score": {"volume": (bool,), "linf": (bool,), "simox_samples": (int,), "robustness_samples": (int,)},
    "simulate": {
        "enabled": (bool,),
        "grip_force": (int, float),
        "timestep": (int, float),
        "solref": (list,),
        "solimp": (list,),
        "impratio": (int, float),
        "noslip_iterations": (int,),
        "lift_height": (int, float),
        "shake_cycles": (int,),
        "shake_translation": (int, float),
        "shake_rotation": (int, float),
        "shake_frequency": (int, float),
        "max_displacement": (int, float),
        "max_rotation": (int, float),
        "coacd_threshold": (int, float),
        "max_hulls": (int,),
        "preprocess": (str,),
    },
}


@dataclass
class RunFile:
    """A parsed TOML run file (docs/bench.md). Paths are resolved against the file's folder."""

    path: Path
    #: The file's values: ``{"hand": ..., "plan": {...}, ...}``, only the keys it sets.
    values: dict[str, Any]

    @property
    def objects(self) -> list[str]:
        raw = self.values.get("objects", [])
        return [raw] if isinstance(raw, str) else list(raw)

    @property
    def output(self) -> str | None:
        out = self.values.get("output")
        return None if out is None else str(out)


def _toml_loads(text: str) -> dict[str, Any]:
    if sys.version_info >= (3, 11):
        import tomllib

        return tomllib.loads(text)
    try:
        tomli = importlib.import_module("tomli")
    except ImportError:
        raise InputError("run files need Python 3.11 or the tomli package: pip install tomli") from None
    loaded: dict[str, Any] = tomli.loads(text)
    return loaded


def load_run_file(path: str | os.PathLike[str]) -> RunFile:
    """Reads and checks a TOML run file.

    Raises
    ------
    InputError : the file is missing, not TOML, or has an unknown key or a value of the wrong type.
    """
    name = os.fspath(path)
    try:
        text = Path(name).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{name}: cannot read run file: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{name}: cannot read run file: is a directory") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{name}: cannot read run file: {exc}") from None
    try:
        data = _toml_loads(text)
    except ValueError as exc:  # tomllib.TOMLDecodeError is a ValueError
        raise InputError(f"{name}: not a valid TOML run file: {exc}") from None
    values: dict[str, Any] = {}
    for key, value in data.items():
        if key in _RUN_FILE_KEYS and key:
            if not isinstance(value, dict):
                raise InputError(f"{name}: [{key}] must be a table")
            section: dict[str, Any] = {}
            for sub, subvalue in value.items():
                _check_key(name, key, sub, subvalue)
                section[sub] = subvalue
            values[key] = section
        else:
            _check_key(name, "", key, value)
            values[key] = value
    if isinstance(values.get("objects"), list) and not all(isinstance(x, str) for x in values["objects"]):
        raise InputError(f"{name}: objects must be a path or a list of paths")
    if "executor" in values and values["executor"] not in EXECUTORS:
        raise InputError(f"{name}: executor must be one of {', '.join(EXECUTORS)}, got '{values['executor']}'")
    normal = values.get("analysis", {}).get("support_normal")
    if normal is not None and (len(normal) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in normal)):
        raise InputError(f"{name}: analysis.support_normal must be three numbers")
    for key, count in (("solref", 2), ("solimp", 5)):
        numbers = values.get("simulate", {}).get(key)
        if numbers is not None and (
            len(numbers) != count or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in numbers)
        ):
            raise InputError(f"{name}: simulate.{key} must be {count} numbers")
    weights = values.get("plan", {}).get("weights")
    if weights is not None and not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in weights.values()):
        raise InputError(f"{name}: plan.weights must map weight names to numbers")
    # Paths in the file are relative to the file: objects, output, and a hand file.
    base = Path(name).parent

    def resolve(text: str) -> str:
        p = Path(os.path.expanduser(text))
        return str(p if p.is_absolute() else base / p)

    if "objects" in values:
        items = values["objects"]
        values["objects"] = [resolve(x) for x in ([items] if isinstance(items, str) else items)]
    if "output" in values:
        values["output"] = resolve(values["output"])
    hand = values.get("hand")
    if hand is not None and hand not in _core.hand_presets() and Path(resolve(hand)).exists():
        values["hand"] = resolve(hand)
    return RunFile(path=Path(name), values=values)


def _check_key(source: str, section: str, key: str, value: Any) -> None:
    where = f"{section}.{key}" if section else key
    allowed = _RUN_FILE_KEYS[section]
    if key not in allowed:
        known = ", ".join(sorted(allowed)) + ("" if section else "; tables [analysis], [plan], [score], [simulate]")
        raise InputError(f"{source}: unknown key '{where}' (known: {known})")
    kinds = allowed[key]
    if isinstance(value, bool) and bool not in kinds:
        raise InputError(f"{source}: {where} must be {_kind_names(kinds)}, got {value!r}")
    if not isinstance(value, kinds):
        raise InputError(f"{source}: {where} must be {_kind_names(kinds)}, got {value!r}")


def _kind_names(kinds: tuple[type, ...]) -> str:
    names = {str: "a string", int: "an integer", float: "a number", bool: "true or false", list: "a list", dict: "a table"}
    return " or ".join(names[k] for k in kinds if not (k is int and float in kinds))


def settings_from_values(values: dict[str, Any]) -> BenchSettings:
    """BenchSettings from a run file's values (as :class:`RunFile` holds them)."""
    s = BenchSettings()
    for key in ("hand", "units", "seed"):
        if key in values:
            setattr(s, key, values[key])
    sim = dict(values.get("simulate") or {})
    if "simulate" in values and sim.pop("enabled", True):
        # A [simulate] table turns the stage on (enabled = false keeps it off).
        s.simulate = {k: ([float(x) for x in v] if k in ("solref", "solimp") else v) for k, v in sim.items()}
    for section, target in (("analysis", s.analysis), ("plan", s.plan), ("score", s.score)):
        for key, value in values.get(section, {}).items():
            if key == "support_normal":
                value = tuple(float(x) for x in value)
            elif key == "weights":
                value = {str(k): float(v) for k, v in value.items()}
            elif isinstance(getattr(target, key), float) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            setattr(target, key, value)
    return s


# --------------------------------------------------------------------------------------------
# The object set.
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BenchObject:
    """One mesh of the set: a name unique in the set (stable across runs of the same inputs:
    its path relative to the folder, glob or list file it came from) and its path."""

    name: str
    path: str

    @property
    def stem(self) -> str:
        """The file name under ``records/`` and ``grasps/`` (without ``.json``)."""
        return file_stem(self.name)


def file_stem(name: str) -> str:
    """A safe file name for an object name: ``/`` becomes ``__``; anything else outside
    ``[A-Za-z0-9._-]`` (or a leading dot) makes it ``_`` plus a short hash of the name."""
    flat = name.replace("\\", "/").replace("/", "__")
    safe = re.sub(r"[^A-Za-z0-9._-]", "_", flat)
    if safe != flat or safe.startswith(".") or not safe:
        safe = safe.lstrip(".") + "-" + hashlib.sha256(name.encode("utf-8")).hexdigest()[:8]
    return safe


def _is_mesh(path: Path) -> bool:
    return path.suffix.lower() in MESH_SUFFIXES


def _has_magic(text: str) -> bool:
    return any(c in text for c in "*?[")


def _walk_dir(root: Path) -> list[Path]:
    out = []
    for directory, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for f in sorted(files):
            p = Path(directory) / f
            if _is_mesh(p) and not f.startswith("."):
                out.append(p)
    return out


def _glob_root(pattern: str) -> Path:
    parts = Path(pattern).parts
    root: list[str] = []
    for part in parts:
        if _has_magic(part):
            break
        root.append(part)
    return Path(*root) if root else Path(".")


def _rel(path: Path, root: Path) -> str:
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except (ValueError, OSError, RuntimeError):
        pass
    # A symlink out of the folder (to /dev/zero, say) or a symlink loop (RuntimeError before
    # Python 3.13): named where it was found; loading it gives its record a one-line error.
    try:
        return Path(os.path.abspath(path)).relative_to(os.path.abspath(root)).as_posix()
    except ValueError:
        return path.as_posix()


def _expand(spec: str, *, base: Path | None, source: str, strict: bool) -> list[tuple[str, Path]]:
    """(name, path) pairs of one folder, glob, mesh file or list file."""
    path = Path(os.path.expanduser(spec))
    if base is not None and not path.is_absolute():
        path = base / path
    text = str(path)
    if _has_magic(spec):
        matches = sorted(Path(m) for m in glob.glob(text, recursive=True))
        # Not only regular files: a FIFO or a device named like a mesh gets a record saying
        # what it is, as it does in a folder.
        found = [m for m in matches if not m.is_dir() and _is_mesh(m)]
        for m in matches:
            if m.is_dir():
                found += _walk_dir(m)
        if not found and strict:
            raise InputError(f"{source}: no .obj, .stl or .ply file matches")
        # Names: relative to the list file's folder inside a list file, else to the glob's fixed part.
        root = base if base is not None else _glob_root(text)
        return [(_rel(p, root), p) for p in sorted(set(found))]
    if path.is_dir():
        found = _walk_dir(path)
        if not found and strict:
            raise InputError(f"{source}: no .obj, .stl or .ply file in this folder")
        return [(_rel(p, base if base is not None else path), p) for p in found]
    if path.is_file() and not _is_mesh(path):
        return _read_list(path, source)
    if path.exists() or not strict:
        # A mesh file (or, inside a list file, a listed path that is missing: its record says so).
        return [(path.name if base is None else _rel(path, base), path)]
    if path.is_symlink():
        raise InputError(f"{source}: a symlink loop, or a symlink to nothing")
    raise InputError(f"{source}: no such file or directory")


def _read_list(path: Path, source: str) -> list[tuple[str, Path]]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{source}: cannot read list file: {exc}") from None
    out: list[tuple[str, Path]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        item = line.strip()
        if not item or item.startswith("#"):
            continue
        if "\0" in item:
            raise InputError(f"{source}: line {number}: not a path")
        out += _expand(item, base=path.parent, source=f"{source}: line {number}: {item}", strict=False)
    if not out:
        raise InputError(f"{source}: the list file names no mesh")
    return out


def discover(sources: Sequence[str | os.PathLike[str]]) -> list[BenchObject]:
    """The meshes of `sources`: folders (searched recursively for .obj, .stl and .ply files),
    globs (``objects/*.obj``, ``set/**/*.ply``), mesh files, or list files (one path, folder or
    glob per line, relative to the list file; ``#`` starts a comment). Ordered by name.

    Raises
    ------
    InputError : a source does not exist, or matches no mesh.
    """
    if not sources:
        raise InputError("no objects: give a folder, a glob or a list file")
    pairs: list[tuple[str, Path]] = []
    for spec in sources:
        text = os.fspath(spec)
        pairs += _expand(text, base=None, source=text, strict=True)
    seen: dict[str, str] = {}
    taken: dict[str, str] = {}
    objects: list[BenchObject] = []
    for name, path in pairs:
        key = os.path.abspath(path)
        if key in seen:
            continue
        if name in taken:
            # Two inputs hold the same relative name: name both by the full path instead.
            name = Path(key).as_posix().lstrip("/")
        seen[key] = name
        taken[name] = key
        objects.append(BenchObject(name=name, path=str(path)))
    return sorted(objects, key=lambda o: o.name)


def file_sha256(path: str | os.PathLike[str]) -> str | None:
    """The file's SHA-256 (hex), or None when it cannot be read or is not a regular file.

    Opened without blocking and checked on the descriptor: a FIFO would block the hashing
    thread until a writer came, and ``/dev/zero`` never ends (the object's load then says
    what the file is)."""
    import stat

    digest = hashlib.sha256()
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        with os.fdopen(fd, "rb", closefd=False) as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return None
    finally:
        os.close(fd)
    return digest.hexdigest()


# --------------------------------------------------------------------------------------------
# One object.
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ObjectTask:
    """What a worker needs for one object (picklable, so it travels to Ray and Dask workers)."""

    name: str
    #: The path as found (what the record says).
    path: str
    #: The same file, absolute (what the worker reads, whatever its working directory).
    file: str
    sha256: str | None
    #: :func:`resolve_settings`'s dict.
    settings: dict[str, Any]
    settings_hash: str

    @property
    def key(self) -> str:
        return f"{self.sha256}:{self.settings_hash}"


@dataclass
class ObjectResult:
    """One object's record and, when it ran, its scored grasps document."""

    record: dict[str, Any]
    grasps: dict[str, Any] | None


def _summary(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    a = np.asarray(values, dtype=float)
    q = np.quantile(a, list(QUANTILES.values()))
    out = {name: float(v) for name, v in zip(QUANTILES, q)}
    out["mean"] = float(a.mean())
    return out


def _hand_of(resolved: dict[str, Any]) -> Hand:
    text = _core.hand_json(resolved["hand"], json.dumps(resolved["hand_definition"]), "json")
    return Hand._from_canonical(text)


def _base_record(task: ObjectTask) -> dict[str, Any]:
    return {
        "schema": RECORD_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "graspy_version": __version__,
        "name": task.name,
        "path": task.path,
        "sha256": task.sha256,
        "settings_hash": task.settings_hash,
        "key": task.key,
        "seed": task.settings["seed"],
        "hand": task.settings["hand"],
        "status": "error",
        "error": None,
        "warnings": [],
        "mesh": None,
        "analysis": None,
        "grasps": None,
        "best": None,
        "best_epsilon": None,
        "scores": None,
        "simulation": None,
        "grasps_file": None,
        "timings": {},
        "worker": {"host": socket.gethostname(), "pid": os.getpid(), "thread": threading.current_thread().name},
        "settings": task.settings,
    }


def _error(stage: str, exc: BaseException) -> dict[str, str]:
    message = " ".join(str(exc).split()) or type(exc).__name__
    return {"stage": stage, "type": type(exc).__name__, "message": message}


def run_object(task: ObjectTask) -> ObjectResult:
    """Loads, analyzes, plans and scores one mesh with the task's settings and seed.

    Never raises for a bad mesh or a failing stage: the record's ``status`` is then ``error`` and
    its ``error`` says which stage failed and why (``KeyboardInterrupt`` and other
    ``BaseException``s propagate). The seed is the run's, for every object, so a record is what
    ``graspy plan MESH --seed S`` (and ``graspy score``) would give for that mesh.
    """
    from graspy.analysis import analyze
    from graspy.grasps import GraspSet
    from graspy.mesh import load_mesh
    from graspy.plan import PlanOptions, plan
    from graspy.robustness import RobustnessOptions
    from graspy.score import ScoreOptions, score_grasps

    s = task.settings
    record = _base_record(task)
    timings: dict[str, float] = record["timings"]
    start = time.perf_counter()
    stage = "settings"
    clock = start

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = now - clock
        clock = now

    try:
        hand = _hand_of(s)
        a = s["analysis"]
        analysis_kwargs = {
            k: a[k] for k in ("density", "hand_size", "hand_spread", "sos_ks", "top_reachable", "deformable", "deformation_allowed")
        }
        normal = (float(a["support_normal"][0]), float(a["support_normal"][1]), float(a["support_normal"][2]))
        stage = "load"
        clock = time.perf_counter()
        mesh = load_mesh(task.file, units=s["units"])
        lap("load")
        record["mesh"] = {"vertices": mesh.report.vertices, "faces": mesh.report.faces, "watertight": mesh.report.watertight}
        record["warnings"] = [{"code": w.code, "message": w.message} for w in mesh.warnings]
        stage = "analyze"
        analysis = analyze(mesh, hand=hand, support_normal=normal, **analysis_kwargs)
        lap("analyze")
        record["warnings"] = [{"code": w.code, "message": w.message} for w in analysis.warnings]
        record["analysis"] = {
            "shape_class": analysis.shape_class,
            "strategy": analysis.support.strategy,
            "mass": analysis.mass,
            "extents": [float(x) for x in analysis.extents],
            "mass_source": analysis.mass_source,
        }
        stage = "plan"
        p = s["plan"]
        options = PlanOptions(
            samples=p["samples"],
            rotations=p["rotations"],
            mu=p["mu"],
            cone_edges=p["cone_edges"],
            torsion=p["torsion"],
            seed=s["seed"],
            top=p["top"],
            torque_radius=p["torque_radius"],
            weights=dict(p["weights"]),
            analysis={**analysis_kwargs, "support_normal": list(normal)},
        )
        document = plan(mesh, hand=hand, options=options)
        lap("plan")
        stage = "score"
        sc = s["score"]
        scoring = document["scoring"]
        c = scoring["center"]
        robustness = RobustnessOptions(samples=sc["robustness_samples"], seed=s["seed"]) if sc["robustness_samples"] > 0 else None
        if document["grasps"]:
            # The planned grasps carry their contacts and normals, and the document its centre of
            # mass and torque radius: the mesh (and score's own analysis of it) is needed only for
            # the OWS and for robustness.
            needs_mesh = robustness is not None or sc["simox_samples"] > 0
            document = score_grasps(
                GraspSet(document=document, source=task.path),
                mesh if needs_mesh else None,
                ScoreOptions(
                    mu=scoring["mu"],
                    cone_edges=scoring["cone_edges"],
                    torsion=scoring["torsion"],
                    torque_radius=scoring["torque_radius"],
                    center=(float(c[0]), float(c[1]), float(c[2])),
                    linf=sc["linf"],
                    volume=sc["volume"],
                    hand=hand,
                    simox_samples=sc["simox_samples"],
                    seed=s["seed"],
                    robustness=robustness,
                ),
            )
            # The planner's scoring block (with its convention and seed) stays the document's.
            document["scoring"] = {**scoring, "seed": s["seed"]}
        lap("score")
        if s.get("simulate") is not None:
            stage = "simulate"
            document, record["simulation"] = _simulate_stage(document, mesh, hand, s, task.path)
            lap("simulate")
    except Exception as exc:  # noqa: BLE001 - a failing mesh is recorded, never fatal to the run
        record["error"] = _error(stage, exc)
        timings["total"] = time.perf_counter() - start
        return ObjectResult(record=record, grasps=None)

    grasps = document["grasps"]
    stats = document["planning"]["stats"]
    strategies: dict[str, int] = {}
    for g in grasps:
        strategies[g["strategy"]] = strategies.get(g["strategy"], 0) + 1
    record["status"] = "ok"
    record["grasps"] = {
        "count": len(grasps),
        "force_closure": sum(1 for g in grasps if g["scores"].get("force_closure")),
        "candidates": stats.get("candidates"),
        "feasible": stats.get("feasible"),
        "strategies": dict(sorted(strategies.items())),
    }
    if grasps:
        top = grasps[0]["scores"]
        record["best"] = {
            "strategy": grasps[0]["strategy"],
            "score": top.get("score"),
            "epsilon": top.get("epsilon"),
            "force_closure": top.get("force_closure"),
            "volume": top.get("volume"),
        }
        record["best_epsilon"] = max(float(g["scores"].get("epsilon", 0.0)) for g in grasps)
    else:
        record["warnings"].append(
            {"code": "no_feasible_grasp", "message": f"no feasible grasp for hand '{s['hand']}' among {stats.get('candidates')} candidates"}
        )
    keys = ["score", "epsilon"] + [k for k in ("volume", "epsilon_linf", "simox_quality") if grasps and k in grasps[0]["scores"]]
    scores: dict[str, Any] = {k: _summary([float(g["scores"][k]) for g in grasps if g["scores"].get(k) is not None]) for k in keys}
    if robustness is not None:
        scores["probability_force_closure"] = _summary(
            [float(g["scores"]["robustness"]["probability_force_closure"]) for g in grasps if g["scores"].get("robustness")]
        )
    record["scores"] = scores
    record["grasps_file"] = f"grasps/{file_stem(task.name)}.json"
    timings["total"] = time.perf_counter() - start
    return ObjectResult(record=record, grasps=document)


def _simulate_stage(
    document: dict[str, Any], mesh: Any, hand: Hand, s: dict[str, Any], source: str
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The kept grasps executed in MuJoCo (graspy simulate, one worker): the grasps document with
    a ``sim`` record per grasp and its ``simulation`` block, and the record's ``simulation``:
    held counts and reasons."""
    from graspy.grasps import GraspSet
    from graspy.simulate import REASONS, SimOptions, simulate_document

    sim = s["simulate"]
    if not document["grasps"]:
        # Nothing to simulate: no decomposition either.
        return document, {"simulated": 0, "held": 0, "held_share": None, "reasons": dict.fromkeys(REASONS, 0), "collision": None}
    protocol: dict[str, Any] = {
        k: tuple(v) if isinstance(v, list) else v for k, v in sim.items() if k not in ("mujoco_version", "grip_force")
    }
    options = SimOptions(
        mu=s["plan"]["mu"],
        density=s["analysis"]["density"],
        torsion=s["plan"]["torsion"],
        grip_force=sim["grip_force"],
        workers=1,
        **protocol,
    )
    simulated = simulate_document(GraspSet(document=document, source=source), mesh, hand, options)
    block = simulated["simulation"]
    counts = {
        "simulated": block["simulated"],
        "held": block["held"],
        "held_share": block["held"] / block["simulated"] if block["simulated"] else None,
        "reasons": dict(block["reasons"]),
        "collision": {"method": block["collision"]["method"], "parts": block["collision"]["parts"]},
    }
    return simulated, counts


def _remote_run_object(task: ObjectTask, threads: int | None) -> ObjectResult:
    """:func:`run_object` in a Ray or Dask worker process: the core's thread pool gets the
    worker's share of the cores (``RAYON_NUM_THREADS``, unless the environment sets it),
    instead of every worker process starting one thread per core of the machine."""
    if threads is not None:
        os.environ.setdefault("RAYON_NUM_THREADS", str(threads))
    return run_object(task)


def comparable(record: dict[str, Any]) -> dict[str, Any]:
    """The record without the keys that change between runs of the same settings (timings and
    where it ran): what two runs of the same set must agree on."""
    return {k: v for k, v in record.items() if k not in VOLATILE_KEYS}


# --------------------------------------------------------------------------------------------
# Writing a run.
# --------------------------------------------------------------------------------------------


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Ctrl-C waits until the block is done (so that a finished object's files are all written,
    or none is, and a finished result is never dropped between its arrival and its writing);
    then it is raised as usual. Only in the main thread, where Python handles signals."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum: int, frame: Any) -> None:
        received.append(signum)

    try:
        previous = signal.signal(signal.SIGINT, hold)
    except ValueError:  # not the main interpreter
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if received and previous is not signal.SIG_IGN:
            if callable(previous):
                previous(signal.SIGINT, None)
            else:
                raise KeyboardInterrupt


class RunDir:
    """A run directory's layout (docs/bench.md)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.records = self.path / "records"
        self.grasps = self.path / "grasps"
        self.manifest = self.path / "run.json"
        self.records_jsonl = self.path / "records.jsonl"
        self.summary_csv = self.path / "summary.csv"

    def create(self) -> None:
        if self.path.exists() and not self.path.is_dir():
            raise InputError(f"{self.path}: the run directory is a file")
        try:
            self.records.mkdir(parents=True, exist_ok=True)
            self.grasps.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot create the run directory: {exc.strerror}") from None

    def record_path(self, name: str) -> Path:
        return self.records / f"{file_stem(name)}.json"

    def read_record(self, name: str) -> dict[str, Any] | None:
        try:
            data = json.loads(self.record_path(name).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return data if isinstance(data, dict) and data.get("schema") == RECORD_SCHEMA else None

    def write_result(self, result: ObjectResult) -> None:
        """The grasps document, then the record (the record's presence says the object is done)."""
        name = result.record["name"]
        if result.grasps is not None:
            write_atomic(self.grasps / f"{file_stem(name)}.json", dumps(result.grasps, indent=None) + "\n")
        write_atomic(self.record_path(name), dumps(result.record) + "\n")

    def write_manifest(self, manifest: dict[str, Any]) -> None:
        write_atomic(self.manifest, dumps(manifest) + "\n")

    def write_tables(self, records: Sequence[dict[str, Any]]) -> None:
        ordered = sorted(records, key=lambda r: r["name"])
        write_atomic(self.records_jsonl, "".join(dumps(r, indent=None) + "\n" for r in ordered))
        write_atomic(self.summary_csv, summary_csv(ordered))


def summary_row(record: dict[str, Any]) -> dict[str, Any]:
    """One ``summary.csv`` row of a record."""
    t = record.get("timings") or {}
    g = record.get("grasps") or {}
    best = record.get("best") or {}
    eps = (record.get("scores") or {}).get("epsilon") or {}
    analysis = record.get("analysis") or {}
    sim = record.get("simulation") or {}
    error = record.get("error")
    return {
        "name": record["name"],
        "status": record["status"],
        "grasps": g.get("count"),
        "force_closure": g.get("force_closure"),
        "best_score": best.get("score"),
        "best_epsilon": record.get("best_epsilon"),
        "epsilon_median": eps.get("median"),
        "epsilon_q25": eps.get("q25"),
        "epsilon_q75": eps.get("q75"),
        "best_strategy": best.get("strategy"),
        "shape_class": analysis.get("shape_class"),
        "strategy": analysis.get("strategy"),
        "candidates": g.get("candidates"),
        "feasible": g.get("feasible"),
        "simulated": sim.get("simulated"),
        "held": sim.get("held"),
        "time_load": t.get("load"),
        "time_analyze": t.get("analyze"),
        "time_plan": t.get("plan"),
        "time_score": t.get("score"),
        "time_simulate": t.get("simulate"),
        "time_total": t.get("total"),
        "warnings": ";".join(w["code"] for w in record.get("warnings") or []),
        "error": f"{error['stage']}: {error['message']}" if error else None,
        "path": record.get("path"),
        "sha256": record.get("sha256"),
    }


def summary_csv(records: Sequence[dict[str, Any]]) -> str:
    """``summary.csv``'s text: a header and one row per record, in the order given."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for record in records:
        row = summary_row(record)
        writer.writerow({k: ("" if v is None else (repr(v) if isinstance(v, float) else v)) for k, v in row.items()})
    return buffer.getvalue()


# --------------------------------------------------------------------------------------------
# Executors.
# --------------------------------------------------------------------------------------------

Emit = Callable[[ObjectResult], None]
Note = Callable[[str], None]


def _failed(task: ObjectTask, exc: BaseException, stage: str = "worker") -> ObjectResult:
    record = _base_record(task)
    record["worker"] = None
    record["error"] = _error(stage, exc)
    return ObjectResult(record=record, grasps=None)


def _run_local(tasks: Sequence[ObjectTask], workers: int, emit: Emit, note: Note) -> None:
    """A thread pool over objects; the Rust calls release the GIL and share the core's one
    thread pool. First Ctrl-C: objects not started are dropped and the running ones finish (and
    are kept); a second Ctrl-C stops waiting for them."""
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="graspy-bench")
    futures: dict[Future[ObjectResult], ObjectTask] = {pool.submit(run_object, t): t for t in tasks}
    pending = set(futures)
    interrupted = False
    try:
        while pending:
            try:
                done, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=lambda f: futures[f].name):
                    with _sigint_deferred():
                        pending.discard(future)
                        try:
                            result = future.result()
                        except Exception as exc:  # noqa: BLE001 - run_object records its own errors
                            result = _failed(futures[future], exc)
                        emit(result)
            except KeyboardInterrupt:
                if interrupted:
                    note("abandoning the running objects")
                    break
                interrupted = True
                for future in pending:
                    future.cancel()
                pending = {f for f in pending if not f.cancelled()}
                if pending:
                    note(f"interrupted: letting {len(pending)} running object(s) finish (Ctrl-C again to abandon them)")
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    if interrupted:
        raise KeyboardInterrupt


def _import_optional(module: str, executor: str, hint: str) -> Any:
    try:
        return importlib.import_module(module)
    except ImportError:
        raise InputError(f"--executor {executor} needs {hint}") from None


def _run_dask(tasks: Sequence[ObjectTask], workers: int, address: str | None, emit: Emit, note: Note, started: Callable[[], None]) -> None:
    distributed = _import_optional("dask.distributed", "dask", "Dask's distributed scheduler: pip install 'dask[distributed]'")
    import logging

    cluster = None
    try:
        if address:
            client = distributed.Client(address, timeout="30s")
            threads = None
        else:
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
                env={"RAYON_NUM_THREADS": os.environ.get("RAYON_NUM_THREADS", "1")},
            )
            client = distributed.Client(cluster)
            threads = 1
        # Every worker imports graspy now, so that start-up is counted as such and not as the
        # first objects' time.
        client.run(importlib.import_module, "graspy.benchrun")
    except OSError as exc:
        raise InputError(f"--executor dask: cannot reach the scheduler{' at ' + address if address else ''}: {exc}") from None
    started()
    futures: list[Any] = []
    try:
        by_key: dict[str, ObjectTask] = {}
        for task in tasks:
            future = client.submit(_remote_run_object, task, threads, pure=False)
            by_key[future.key] = task
            futures.append(future)
        for future in distributed.as_completed(futures):
            with _sigint_deferred():
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a worker that died: the object's record says so
                    result = _failed(by_key[future.key], exc)
                emit(result)
    except KeyboardInterrupt:
        note("interrupted: cancelling the objects not finished")
        client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_ray(tasks: Sequence[ObjectTask], workers: int, address: str | None, emit: Emit, note: Note, started: Callable[[], None]) -> None:
    ray = _import_optional("ray", "ray", "Ray: pip install ray")
    import logging

    ours = False
    if not ray.is_initialized():
        if "coacd" in sys.modules:
            # coacd's library, once loaded, makes Ray's start-up in the same process abort
            # (std::regex_error inside ray.init, coacd 1.0, ray 2.x): refuse rather than crash.
            # The command line never loads it in the driver; Ray's workers load it after Ray.
            raise InputError(
                "--executor ray: coacd is loaded in this process (a convex decomposition ran here), and Ray cannot start"
                " in a process that has loaded it: start Ray first (ray.init) or run the bench in a fresh process"
            )
        try:
            if address:
                ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
            else:
                ray.init(num_cpus=workers, include_dashboard=False, logging_level=logging.ERROR, log_to_driver=False)
        except ConnectionError as exc:
            raise InputError(f"--executor ray: cannot reach the cluster{' at ' + address if address else ''}: {exc}") from None
        ours = True
    started()
    remote = ray.remote(num_cpus=1, max_retries=0)(_remote_run_object)
    refs: dict[Any, ObjectTask] = {}
    try:
        for task in tasks:
            refs[remote.remote(task, 1)] = task
        pending = list(refs)
        while pending:
            with _sigint_deferred():
                ready, pending = ray.wait(pending, num_returns=1, timeout=0.5)
                for ref in ready:
                    try:
                        result = ray.get(ref)
                    except Exception as exc:  # noqa: BLE001 - a worker that died: the object's record says so
                        result = _failed(refs[ref], exc)
                    emit(result)
    except KeyboardInterrupt:
        note("interrupted: cancelling the objects not finished")
        for ref in refs:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        raise
    finally:
        if ours:
            ray.shutdown()


# --------------------------------------------------------------------------------------------
# A run.
# --------------------------------------------------------------------------------------------


@dataclass
class BenchResult:
    """What :func:`run_bench` did."""

    run_dir: Path
    #: Every object's record (run now or kept from before), ordered by name.
    records: list[dict[str, Any]]
    #: Names of the objects run now, in the order they finished.
    ran: list[str]
    #: Names of the objects skipped because their record had the same key.
    skipped: list[str]
    #: Names of the objects whose record is an error (run now or before).
    failed: list[str]
    interrupted: bool
    #: Seconds from the start of the call; ``startup`` of it went to starting the executor.
    wall_time: float
    startup_time: float
    manifest: dict[str, Any]


class BenchInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped :func:`run_bench`; every finished object is written. ``result`` is the run
    so far (its tables and manifest are written too)."""

    def __init__(self, result: BenchResult) -> None:
        super().__init__("interrupted")
        self.result = result


Progress = Callable[[int, int, "dict[str, Any] | None"], None]


def run_bench(
    objects: Sequence[BenchObject] | Sequence[str | os.PathLike[str]],
    run_dir: str | os.PathLike[str],
    settings: BenchSettings | None = None,
    *,
    workers: int | None = None,
    executor: str = "local",
    address: str | None = None,
    retry_errors: bool = False,
    progress: Progress | None = None,
    note: Note | None = None,
    inputs: Sequence[str] | None = None,
) -> BenchResult:
    """Runs :func:`run_object` over `objects` (BenchObjects, or sources for :func:`discover`),
    writing each result under `run_dir` as it finishes, and the run's tables at the end.

    Objects whose record in `run_dir` has the same key (file hash and settings hash) are skipped
    (failed ones too, unless `retry_errors`). `workers`: threads (``local``, default: the CPU
    count) or worker processes of a local Ray or Dask cluster; `address` joins an existing
    cluster instead. `progress(done, total, record)` is called with ``record`` None once before
    the first object and then as each finishes (total counts the objects to run, not the
    skipped ones); `note(text)` receives remarks (an interruption, a cancellation).

    Raises
    ------
    InputError : bad settings, an unknown executor, or a missing optional package (with the
        install command).
    BenchInterrupted : Ctrl-C (a KeyboardInterrupt); its ``result`` is the run so far.
    """
    start = time.perf_counter()
    started_at = datetime.now(timezone.utc).isoformat(timespec="seconds")
    settings = settings or BenchSettings()
    if executor not in EXECUTORS:
        raise InputError(f"unknown executor '{executor}' (local, ray or dask)")
    workers = int(workers or os.cpu_count() or 1)
    if workers < 1:
        raise InputError("--workers must be at least 1")
    if executor != "local":
        # Fail before any work when the package is missing.
        module, hint = (
            ("ray", "Ray: pip install ray")
            if executor == "ray"
            else ("dask.distributed", "Dask's distributed scheduler: pip install 'dask[distributed]'")
        )
        _import_optional(module, executor, hint)
    if objects and not isinstance(objects[0], BenchObject):
        objects = discover([os.fspath(o) for o in objects])  # type: ignore[arg-type]
    bench_objects: list[BenchObject] = list(objects)  # type: ignore[arg-type]
    if not bench_objects:
        raise InputError("no objects to run")
    resolved = resolve_settings(settings)
    digest = settings_hash(resolved)
    layout = RunDir(run_dir)
    layout.create()
    say: Note = note or (lambda text: None)

    with ThreadPoolExecutor(max_workers=min(8, workers)) as hashers:
        hashes = list(hashers.map(lambda o: file_sha256(o.path), bench_objects))
    tasks: list[ObjectTask] = []
    kept: dict[str, dict[str, Any]] = {}
    skipped: list[str] = []
    for obj, sha in zip(bench_objects, hashes):
        task = ObjectTask(name=obj.name, path=obj.path, file=os.path.abspath(obj.path), sha256=sha, settings=resolved, settings_hash=digest)
        old = layout.read_record(obj.name)
        if old is not None and old.get("key") == task.key:
            done_ok = old.get("status") == "ok" and (layout.path / str(old.get("grasps_file"))).is_file()
            if done_ok or (old.get("status") == "error" and not retry_errors):
                kept[obj.name] = old
                skipped.append(obj.name)
                continue
        tasks.append(task)

    manifest: dict[str, Any] = {
        "schema": RUN_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "graspy_version": __version__,
        "status": "running",
        "started": started_at,
        "finished": None,
        "inputs": list(inputs) if inputs is not None else None,
        "executor": executor,
        "address": address,
        "workers": workers,
        "objects": len(bench_objects),
        "settings_hash": digest,
        "settings": resolved,
    }
    layout.write_manifest(manifest)

    ran: list[str] = []
    records: dict[str, dict[str, Any]] = dict(kept)
    startup = [0.0]

    def started() -> None:
        startup[0] = time.perf_counter() - start

    def emit(result: ObjectResult) -> None:
        with _sigint_deferred():
            layout.write_result(result)
            records[result.record["name"]] = result.record
            ran.append(result.record["name"])
            if progress is not None:
                progress(len(ran), len(tasks), result.record)

    if progress is not None:
        progress(0, len(tasks), None)
    interrupted = False
    try:
        if tasks:
            if executor == "local":
                started()
                _run_local(tasks, workers, emit, say)
            elif executor == "dask":
                _run_dask(tasks, workers, address, emit, say, started)
            else:
                _run_ray(tasks, workers, address, emit, say, started)
    except KeyboardInterrupt:
        interrupted = True

    with _sigint_deferred():
        ordered = [records[o.name] for o in bench_objects if o.name in records]
        failed = [r["name"] for r in ordered if r["status"] != "ok"]
        wall = time.perf_counter() - start
        manifest.update(
            {
                "status": "interrupted" if interrupted else "complete",
                "finished": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                "counts": {
                    "objects": len(bench_objects),
                    "done": len(ordered),
                    "ran": len(ran),
                    "skipped": len(skipped),
                    "failed": len(failed),
                    "not_run": len(bench_objects) - len(ordered),
                },
                "wall_time": wall,
                "startup_time": startup[0],
                "objects_per_second": (len(ran) / (wall - startup[0])) if ran and wall > startup[0] else None,
            }
        )
        layout.write_tables(ordered)
        layout.write_manifest(manifest)
    result = BenchResult(
        run_dir=layout.path,
        records=ordered,
        ran=ran,
        skipped=skipped,
        failed=failed,
        interrupted=interrupted,
        wall_time=wall,
        startup_time=startup[0],
        manifest=manifest,
    )
    if interrupted:
        raise BenchInterrupted(result)
    return result


# --------------------------------------------------------------------------------------------
# Reading and comparing runs.
# --------------------------------------------------------------------------------------------


def load_records(run: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """A run's records: RUN_DIR/records.jsonl (or RUN_DIR/records/*.json when the run never
    wrote its tables), or a records.jsonl file itself. Ordered by name."""
    path = Path(run)
    text_source: Path | None = None
    if path.is_file():
        text_source = path
    elif (path / "records.jsonl").is_file():
        text_source = path / "records.jsonl"
    records: list[dict[str, Any]] = []
    if text_source is not None:
        try:
            lines = text_source.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"{text_source}: cannot read records: {exc}") from None
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            try:
                item = json.loads(line)
            except ValueError:
                raise InputError(f"{text_source}: line {number}: not valid JSON") from None
            if not isinstance(item, dict) or item.get("schema") != RECORD_SCHEMA:
                raise InputError(f"{text_source}: line {number}: not a {RECORD_SCHEMA} record")
            records.append(item)
    elif (path / "records").is_dir():
        for file in sorted((path / "records").glob("*.json")):
            try:
                item = json.loads(file.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if isinstance(item, dict) and item.get("schema") == RECORD_SCHEMA:
                records.append(item)
    elif not path.exists():
        raise InputError(f"{run}: no such run directory")
    else:
        raise InputError(f"{run}: not a bench run (no records.jsonl or records/)")
    return sorted(records, key=lambda r: r["name"])


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: value}


def _diff(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else b - a


def compare(run_a: str | os.PathLike[str], run_b: str | os.PathLike[str], *, tolerance: float = 1e-12) -> dict[str, Any]:
    """Per-object and overall differences of two runs (B minus A): grasp counts, grasps in force
    closure, best epsilon (the largest over an object's kept grasps) and total time, and the
    settings that differ. Objects are matched by name, then the unmatched ones by file hash."""
    a_records, b_records = load_records(run_a), load_records(run_b)
    b_by_name = {r["name"]: r for r in b_records}
    pairs: list[tuple[dict[str, Any], dict[str, Any]]] = []
    only_a: list[dict[str, Any]] = []
    for r in a_records:
        other = b_by_name.pop(r["name"], None)
        if other is None:
            only_a.append(r)
        else:
            pairs.append((r, other))
    b_by_hash: dict[str, list[dict[str, Any]]] = {}
    for r in b_by_name.values():
        if r.get("sha256"):
            b_by_hash.setdefault(r["sha256"], []).append(r)
    still_a: list[dict[str, Any]] = []
    for r in only_a:
        candidates = b_by_hash.get(r.get("sha256") or "", [])
        if candidates:
            other = candidates.pop(0)
            b_by_name.pop(other["name"], None)
            pairs.append((r, other))
        else:
            still_a.append(r)
    pairs.sort(key=lambda p: p[0]["name"])

    rows: list[dict[str, Any]] = []
    eps_diffs: list[float] = []
    better = worse = same = 0
    totals: dict[str, Any] = {
        "grasps_a": 0,
        "grasps_b": 0,
        "fc_a": 0,
        "fc_b": 0,
        "time_a": 0.0,
        "time_b": 0.0,
        "held_a": None,
        "held_b": None,
    }
    for a, b in pairs:
        ga, gb = (a.get("grasps") or {}), (b.get("grasps") or {})
        ea, eb = a.get("best_epsilon"), b.get("best_epsilon")
        ta, tb = (a.get("timings") or {}).get("total"), (b.get("timings") or {}).get("total")
        ha, hb = (a.get("simulation") or {}).get("held"), (b.get("simulation") or {}).get("held")
        row = {
            "name": a["name"],
            "name_b": b["name"] if b["name"] != a["name"] else None,
            "status": {"a": a["status"], "b": b["status"]},
            "grasps": {"a": ga.get("count"), "b": gb.get("count"), "diff": _diff(ga.get("count"), gb.get("count"))},
            "force_closure": {
                "a": ga.get("force_closure"),
                "b": gb.get("force_closure"),
                "diff": _diff(ga.get("force_closure"), gb.get("force_closure")),
            },
            "best_epsilon": {"a": ea, "b": eb, "diff": _diff(ea, eb)},
            "held": {"a": ha, "b": hb, "diff": _diff(ha, hb)},
            "time": {"a": ta, "b": tb, "ratio": (tb / ta) if ta and tb is not None else None},
            "same_file": a.get("sha256") == b.get("sha256"),
        }
        rows.append(row)
        for side, g, t, h in (("a", ga, ta, ha), ("b", gb, tb, hb)):
            if h is not None:
                totals[f"held_{side}"] = int(totals.get(f"held_{side}") or 0) + int(h)
            totals[f"grasps_{side}"] += int(g.get("count") or 0)
            totals[f"fc_{side}"] += int(g.get("force_closure") or 0)
            totals[f"time_{side}"] += float(t or 0.0)
        d = row["best_epsilon"]["diff"]
        if d is not None:
            eps_diffs.append(d)
            if d > tolerance:
                better += 1
            elif d < -tolerance:
                worse += 1
            else:
                same += 1
    sa = _flatten(a_records[0]["settings"]) if a_records else {}
    sb = _flatten(b_records[0]["settings"]) if b_records else {}
    settings_diff = {k: {"a": sa.get(k), "b": sb.get(k)} for k in sorted(set(sa) | set(sb)) if sa.get(k) != sb.get(k)}
    eps_a = [r["best_epsilon"]["a"] for r in rows if r["best_epsilon"]["a"] is not None]
    eps_b = [r["best_epsilon"]["b"] for r in rows if r["best_epsilon"]["b"] is not None]
    overall = {
        "objects": {
            "a": len(a_records),
            "b": len(b_records),
            "matched": len(pairs),
            "only_a": [r["name"] for r in still_a],
            "only_b": sorted(b_by_name),
        },
        "failed": {"a": sum(1 for r in a_records if r["status"] != "ok"), "b": sum(1 for r in b_records if r["status"] != "ok")},
        "grasps": {"a": totals["grasps_a"], "b": totals["grasps_b"], "diff": totals["grasps_b"] - totals["grasps_a"]},
        "force_closure": {"a": totals["fc_a"], "b": totals["fc_b"], "diff": totals["fc_b"] - totals["fc_a"]},
        # Grasps held in the simulate stage (null for a run without it).
        "held": {"a": totals["held_a"], "b": totals["held_b"], "diff": _diff(totals["held_a"], totals["held_b"])},
        "best_epsilon": {
            "mean_a": float(np.mean(eps_a)) if eps_a else None,
            "mean_b": float(np.mean(eps_b)) if eps_b else None,
            "mean_diff": float(np.mean(eps_diffs)) if eps_diffs else None,
            "median_diff": float(np.median(eps_diffs)) if eps_diffs else None,
            "b_higher": better,
            "b_lower": worse,
            "equal": same,
        },
        "time": {
            "a": totals["time_a"],
            "b": totals["time_b"],
            "ratio": totals["time_b"] / totals["time_a"] if totals["time_a"] > 0 else None,
        },
        "settings": settings_diff,
    }
    return {
        "schema": COMPARISON_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "a": os.fspath(run_a),
        "b": os.fspath(run_b),
        "objects": rows,
        "overall": overall,
    }


def records_equal(a: Sequence[dict[str, Any]], b: Sequence[dict[str, Any]]) -> bool:
    """Whether two runs' records agree record for record, timings and workers aside."""
    return [comparable(r) for r in a] == [comparable(r) for r in b]


__all__ = [
    "AnalysisSettings",
    "BenchInterrupted",
    "BenchObject",
    "BenchResult",
    "BenchSettings",
    "ObjectResult",
    "ObjectTask",
    "PlanSettings",
    "RunDir",
    "RunFile",
    "SIMULATE_KEYS",
    "ScoreSettings",
    "comparable",
    "compare",
    "discover",
    "file_sha256",
    "load_records",
    "load_run_file",
    "records_equal",
    "resolve_settings",
    "run_bench",
    "run_object",
    "settings_from_values",
    "settings_hash",
    "summary_csv",
]
