"""A bench run's settings (what, with the mesh file, decides an object's result and so its resume
key) and the TOML run file that gives them (docs/bench.md)."""

from __future__ import annotations

import hashlib
import importlib
import json
import math
import os
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from graspy import __version__, _core
from graspy.errors import InputError, InputFileNotFoundError
from graspy.hands import DEFAULT_HAND, load_hand
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU

#: Executors of :func:`run_bench`.
EXECUTORS = ("local", "ray", "dask")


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
        raise InputFileNotFoundError(f"{name}: cannot read run file: no such file") from None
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
