"""Grasps executed in a physics engine (MuJoCo): close, lift, shake; is the object still held?

Each grasp with a pose becomes one MuJoCo episode (``docs/simulate.md`` gives the protocol, its
constants and their reasons):

- the object is a free body with graspy's own mass properties (:func:`graspy.analyze`: mass,
  centre of mass, inertia about the centre of mass in the mesh frame), colliding through a convex
  decomposition of its mesh (CoACD, V-HACD through ``vhacdx`` as the fallback; the hull itself
  when the mesh is convex), cached by the mesh's content hash;
- the hand is a free body welded to a mocap target that the protocol moves (close, lift, shake),
  with its palm box and finger boxes exactly where ``graspy._core.hand_boxes`` puts them, each
  finger on a slide joint along its closing direction, pushed by a force-limited position
  actuator (``forcerange`` = the hand's ``grip_force``) towards fully closed;
- world frame = the object's mesh frame at the start, gravity along its -z.

The result of a grasp is a ``sim`` record: ``held``, ``reason`` (``open_collision``,
``no_contact``, ``slipped``, ``dropped``; null when held), the object's ``displacement`` (m)
and ``rotation`` (rad) in the hand frame relative to just after closing, ``sim_time`` (s) and
``finger_travel`` (m per finger from its open position).

Needs the ``sim`` extra (``pip install 'graspy[sim]'``: mujoco, coacd).
"""

from __future__ import annotations

import copy
import hashlib
import io
import json
import math
import os
import threading
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from graspy.defaults import DEFAULT_DENSITY
from graspy.errors import InputError
from graspy.grasps import GraspSet, grasp_opening, grasp_pose, object_mesh
from graspy.hands import Hand, load_hand
from graspy.quality import DEFAULT_MU

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from graspy.mesh import Mesh

#: The one line a user without the extra sees (the CLI exits 2 with it).
SIM_EXTRA_MESSAGE = "graspy simulate needs the sim extra: pip install 'graspy[sim]'"

#: Reasons a grasp is not held, in the order the protocol can reach them.
REASONS = ("open_collision", "no_contact", "slipped", "dropped")

#: Held while MuJoCo compiles a model (see _Episode).
_COMPILE_LOCK = threading.Lock()

#: Version of the decomposition cache's file layout (part of every cache key).
_CACHE_LAYOUT = 1


@dataclass(frozen=True)
class SimOptions:
    """The simulation protocol and MuJoCo settings (docs/simulate.md gives every reason).

    Lengths m, times s, angles rad, masses kg."""

    #: Coulomb friction coefficient of every hand-object contact (the scores' mu).
    mu: float = DEFAULT_MU
    #: Object density, kg/m^3 (ignored when ``mass`` is given).
    density: float = DEFAULT_DENSITY
    #: Object mass, kg; the inertia is scaled with it (None: density x volume).
    mass: float | None = None
    #: The pads' torsional friction coefficient, m: the largest torsional moment per unit normal
    #: force of each contact point on a pad (None: the hand's ``contact_torsion``). Only the pads
    #: have it: each finger is its box (no torsional friction) with a pad on its inner face, inset
    #: ``pad_inset`` from the tip and the sides and ``pad_proud`` proud of the box, so that a
    #: grasp held by a fingertip's corner or edge touches the box and resists no torsion, as the
    #: scores' edge-contact rule says, and one held by the pads resists it (docs/simulate.md).
    torsion: float | None = None
    pad_inset: float = 0.0025
    pad_proud: float = 0.0005
    #: Grip force per finger, N (None: the hand's ``grip_force``).
    grip_force: float | None = None

    # -- MuJoCo --------------------------------------------------------------------------------
    #: Integration step.
    timestep: float = 0.002
    #: Contact softness (MuJoCo ``solref``: time constant, damping ratio; ``solimp``).
    solref: tuple[float, float] = (0.004, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    #: Ratio of frictional to normal constraint impedance (elliptic cones).
    impratio: float = 100.0
    #: MuJoCo's post-solve no-slip iterations (0: off).
    noslip_iterations: int = 0
    #: The weld of the hand to its mocap target (time constant, damping ratio).
    weld_solref: tuple[float, float] = (0.004, 1.0)
    #: Hand (palm) and finger masses. The hand is gravity-compensated.
    hand_mass: float = 0.7
    finger_mass: float = 0.05
    #: The finger actuators' position error at which their force reaches the grip force, m
    #: (their stiffness kp = grip_force / this; critically damped).
    force_error: float = 0.005

    # -- protocol ------------------------------------------------------------------------------
    #: How far the open hand may already penetrate the object (beyond: ``open_collision``).
    penetration_tolerance: float = 0.001
    #: Finger closing speed, m/s: each finger's position target moves at this speed towards
    #: fully closed (and ``force_error`` beyond, so that a finger stopped anywhere squeezes with
    #: the full grip force).
    close_speed: float = 0.1
    #: Longest closing phase (gravity off).
    close_time: float = 0.8
    #: The fingers have stopped when every finger moves slower than this, m/s.
    stopped_speed: float = 0.002
    #: Gravity on, hand still, before the lift.
    settle_time: float = 0.05
    #: Lift along +z (world = object frame), with a cosine speed profile.
    lift_height: float = 0.1
    lift_time: float = 0.4
    #: Hold still after the lift (the slip check).
    hold_time: float = 0.2
    #: Shake: cycle k translates along and rotates about the hand's axis k mod 3 (approach,
    #: closing, third), by a sine of these amplitudes, about the point between the pads.
    shake_translation: float = 0.04
    shake_rotation: float = 0.15
    shake_frequency: float = 2.0
    shake_cycles: int = 3
    #: Held: the object moved less than these in the hand frame (from just after closing) and
    #: touches both sides of the hand.
    max_displacement: float = 0.02
    max_rotation: float = 0.35
    #: The state is checked every this many steps (a failed grasp ends early).
    check_every: int = 10

    # -- collision shape -----------------------------------------------------------------------
    #: CoACD's concavity threshold, its largest number of hulls (-1: no limit), and its
    #: preprocessing: ``auto`` (graspy's: off for a watertight mesh, CoACD's manifold remeshing
    #: otherwise), ``on`` or ``off``.
    coacd_threshold: float = 0.05
    max_hulls: int = -1
    preprocess: str = "auto"
    #: A mesh whose volume is within this fraction of its convex hull's is its own hull.
    convex_tolerance: float = 0.01

    #: Worker processes (results do not depend on it).
    workers: int = 1

    def validate(self) -> None:
        """Raises InputError naming the first option out of range."""
        positive = (
            "mu",
            "density",
            "timestep",
            "impratio",
            "hand_mass",
            "finger_mass",
            "force_error",
            "close_speed",
            "close_time",
            "stopped_speed",
            "lift_time",
            "shake_frequency",
            "max_displacement",
            "max_rotation",
            "coacd_threshold",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"--{name.replace('_', '-')} must be a positive number, got {value}")
        for name in (
            "settle_time",
            "hold_time",
            "lift_height",
            "shake_translation",
            "shake_rotation",
            "penetration_tolerance",
            "pad_inset",
            "pad_proud",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise InputError(f"--{name.replace('_', '-')} must be zero or positive, got {value}")
        for name in ("mass", "torsion", "grip_force"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and (value > 0 or (name == "torsion" and value == 0))):
                raise InputError(f"--{name.replace('_', '-')} must be a positive number, got {value}")
        if self.shake_cycles < 0 or self.noslip_iterations < 0 or self.check_every < 1:
            raise InputError("--shake-cycles and --noslip-iterations must be zero or more, check_every at least 1")
        if self.workers < 1:
            raise InputError(f"--workers must be at least 1, got {self.workers}")
        if len(self.solref) != 2 or not all(math.isfinite(x) and x > 0 for x in self.solref):
            raise InputError(f"--solref must be two positive numbers (time constant, damping ratio), got {self.solref}")
        if self.solref[0] < 2 * self.timestep:
            raise InputError(f"--solref's time constant {self.solref[0]:g} s must be at least twice the time step {self.timestep:g} s")
        d0, d1, width = self.solimp[0], self.solimp[1], self.solimp[2]
        if len(self.solimp) != 5 or not (0 < d0 < 1 and 0 < d1 < 1 and width > 0):
            raise InputError(f"--solimp must be dmin, dmax in (0, 1), width > 0, midpoint, power; got {self.solimp}")
        if self.preprocess not in ("auto", "on", "off"):
            raise InputError(f"--preprocess must be auto, on or off, got {self.preprocess!r}")
        if self.max_hulls == 0 or self.max_hulls < -1:
            raise InputError(f"--max-hulls must be positive or -1 (no limit), got {self.max_hulls}")

    def protocol(self) -> dict[str, Any]:
        """The options as the document's ``simulation.protocol`` records them."""
        out = asdict(self)
        for key in ("mu", "density", "mass", "torsion", "grip_force", "workers"):
            out.pop(key)
        return out


# ------------------------------------------------------------------------------------------------
# The optional extra
# ------------------------------------------------------------------------------------------------


def _mujoco() -> Any:
    """The mujoco module, or InputError with the one line naming the extra."""
    import importlib

    try:
        return importlib.import_module("mujoco")
    except ImportError:
        raise InputError(SIM_EXTRA_MESSAGE) from None


def available() -> bool:
    """Whether the sim extra (mujoco) is installed."""
    try:
        _mujoco()
    except InputError:
        return False
    return True


# ------------------------------------------------------------------------------------------------
# Collision shape: convex decomposition, cached
# ------------------------------------------------------------------------------------------------


def cache_dir() -> Path:
    """Where decompositions are kept: ``$GRASPY_CACHE_DIR``, else ``$XDG_CACHE_HOME/graspy``, else
    ``~/.cache/graspy``."""
    explicit = os.environ.get("GRASPY_CACHE_DIR")
    if explicit:
        return Path(explicit)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "graspy"


#: CoACD's search settings graspy uses (with the threshold, hull limit and preprocessing from
#: SimOptions). On the 16k-triangle YCB mug at threshold 0.05, CoACD's defaults (150 MCTS
#: iterations of 20 nodes, depth 3, 2,000 samples) took 54 s of CPU for 81 parts adding 19.3 % to
#: its volume; these take 12-15 s for 131 parts adding 19.8 % (docs/simulate.md, "The scene").
COACD_SEARCH = {"mcts_iterations": 20, "mcts_nodes": 5, "mcts_max_depth": 2, "resolution": 300, "seed": 0}


#: V-HACD's (the fallback's) hull limit when SimOptions sets none, and its voxel count (a quarter
#: of vhacdx's default 400,000, which took 16-21 s of CPU on the cup and the YCB mug).
VHACD_MAX_HULLS = 64
VHACD_RESOLUTION = 100_000


@dataclass(frozen=True)
class CollisionShape:
    """The object's collision geometry: convex parts (vertex arrays, m, mesh frame)."""

    parts: list[npt.NDArray[np.float64]]
    #: ``convex_hull``, ``coacd`` or ``vhacd``.
    method: str
    settings: dict[str, Any]
    #: The cache key (sha256 hex) and whether this came from the cache.
    key: str = ""
    cached: bool = False


def _decomposition_settings(options: SimOptions, watertight: bool) -> dict[str, Any]:
    preprocess = options.preprocess
    if preprocess == "auto":
        preprocess = "off" if watertight else "on"
    return {
        "threshold": options.coacd_threshold,
        "max_convex_hull": options.max_hulls,
        "preprocess_mode": preprocess,
        "merge": options.max_hulls > 0,
        **COACD_SEARCH,
    }


def mesh_key(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.uint32], settings: dict[str, Any]) -> str:
    """sha256 of the vertex array (float64), the face array (uint32) and the settings (JSON)."""
    import numpy as np

    h = hashlib.sha256()
    h.update(b"graspy-collision-%d\n" % _CACHE_LAYOUT)
    h.update(np.ascontiguousarray(vertices, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(faces, dtype="<u4").tobytes())
    h.update(json.dumps(settings, sort_keys=True).encode("utf-8"))
    return h.hexdigest()


def _save_parts(path: Path, parts: list[npt.NDArray[np.float64]], method: str) -> None:
    import numpy as np

    from graspy.io import write_atomic

    path.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    sizes = np.array([len(p) for p in parts], dtype=np.int64)
    stacked = np.concatenate(parts) if parts else np.zeros((0, 3))
    np.savez(buffer, vertices=stacked, sizes=sizes, method=np.array(method))
    write_atomic(path, buffer.getvalue())


def _load_parts(path: Path) -> tuple[list[npt.NDArray[np.float64]], str] | None:
    import numpy as np

    try:
        with np.load(path, allow_pickle=False) as data:
            stacked = np.asarray(data["vertices"], dtype=np.float64)
            sizes = np.asarray(data["sizes"], dtype=np.int64)
            method = str(data["method"])
    except (OSError, ValueError, KeyError):
        return None
    if sizes.sum() != len(stacked) or stacked.ndim != 2 or stacked.shape[1] != 3:
        return None
    return list(np.split(stacked, np.cumsum(sizes)[:-1])), method


def _run_coacd(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64], settings: dict[str, Any]) -> list[npt.NDArray[np.float64]]:
    import importlib

    import numpy as np

    coacd = importlib.import_module("coacd")
    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(vertices, faces), **settings)
    return [np.asarray(p[0], dtype=np.float64) for p in parts]


def _run_vhacd(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64], settings: dict[str, Any]) -> list[npt.NDArray[np.float64]]:
    import importlib

    import numpy as np

    vhacdx = importlib.import_module("vhacdx")
    hulls = settings["max_convex_hull"] if settings["max_convex_hull"] > 0 else VHACD_MAX_HULLS
    # Synchronous (asyncACD off): the same parts run after run.
    parts = vhacdx.compute_vhacd(vertices, faces.astype(np.uint32), maxConvexHulls=hulls, resolution=VHACD_RESOLUTION, asyncACD=False)
    return [np.asarray(p[0], dtype=np.float64) for p in parts]


def collision_shape(
    mesh: Mesh, options: SimOptions | None = None, *, volume: float | None = None, hull_volume: float | None = None
) -> CollisionShape:
    """The object's convex parts: the mesh's hull when the mesh is convex (its volume within
    ``options.convex_tolerance`` of its hull's), else CoACD's decomposition (V-HACD through
    ``vhacdx`` if coacd is missing or fails), cached in :func:`cache_dir` by the mesh's content
    hash and the settings."""
    import numpy as np

    options = options or SimOptions()
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.uint32)
    if volume is None or hull_volume is None:
        from graspy.analysis import analyze

        a = analyze(mesh)
        volume, hull_volume = a.volume, a.box_fill * float(np.prod(a.extents))
    if hull_volume > 0 and mesh.watertight and abs(hull_volume - volume) <= options.convex_tolerance * hull_volume:
        return CollisionShape([vertices], "convex_hull", {"convex_tolerance": options.convex_tolerance})
    settings = _decomposition_settings(options, mesh.watertight)
    key = mesh_key(vertices, faces, settings)
    path = cache_dir() / "collision" / f"{key}.npz"
    loaded = _load_parts(path) if path.exists() else None
    if loaded is not None:
        return CollisionShape(loaded[0], loaded[1], settings, key, cached=True)
    f64 = faces.astype(np.int64)
    parts: list[npt.NDArray[np.float64]] = []
    method = "coacd"
    try:
        parts = _run_coacd(vertices, f64, settings)
    except ImportError:
        parts = []
    except Exception:  # CoACD raises plain RuntimeErrors from C++ on meshes it cannot cut.
        parts = []
    if not parts:
        method = "vhacd"
        try:
            parts = _run_vhacd(vertices, f64, settings)
        except ImportError:
            raise InputError(f"{mesh.source}: the convex decomposition needs coacd (or vhacdx): {SIM_EXTRA_MESSAGE}") from None
        except Exception as error:
            raise InputError(f"{mesh.source}: the convex decomposition failed (coacd and vhacdx): {error}") from None
    parts = [p for p in parts if len(p) >= 4]
    if not parts:
        raise InputError(f"{mesh.source}: the convex decomposition gave no solid part")
    try:
        _save_parts(path, parts, method)
    except OSError:
        pass  # an unwritable cache only costs the next run the decomposition
    return CollisionShape(parts, method, settings, key, cached=False)


# ------------------------------------------------------------------------------------------------
# The model
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ObjectBody:
    """The object's mass properties (kg, m, kg m^2 about the centre of mass, mesh frame)."""

    mass: float
    center_of_mass: tuple[float, float, float]
    inertia: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
    mass_source: str


def object_body(mesh: Mesh, options: SimOptions) -> tuple[ObjectBody, float, float]:
    """graspy's mass properties of `mesh` (density, or the given mass scaling the inertia), and its
    volume and convex hull volume."""
    import numpy as np

    from graspy.analysis import analyze

    a = analyze(mesh, density=options.density)
    inertia = np.asarray(a.inertia, dtype=float)
    mass = float(a.mass)
    if options.mass is not None:
        inertia = inertia * (options.mass / mass)
        mass = float(options.mass)
    com = tuple(float(x) for x in a.center_of_mass)
    rows = tuple(tuple(float(x) for x in row) for row in inertia)
    body = ObjectBody(mass, (com[0], com[1], com[2]), (rows[0], rows[1], rows[2]), a.mass_source)  # type: ignore[arg-type]
    return body, float(a.volume), float(a.box_fill * np.prod(a.extents))


def _fmt(values: Sequence[float]) -> str:
    return " ".join("%.17g" % float(x) for x in values)


def _roll_quat(roll: float) -> tuple[float, float, float, float]:
    return (math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0)


@dataclass(frozen=True)
class _HandLayout:
    """The hand at the model's opening: finger and palm boxes, closing directions and travels."""

    opening: float
    spread: float
    boxes: list[list[float]]
    #: Closing direction of each finger in its own (rolled) frame.
    directions: list[list[float]]
    #: Each finger's travel from the model's opening to fully closed.
    travel: list[float]
    #: +1 for a finger closing along +y (a thumb side), -1 along -y.
    sides: list[int]


def _hand_layout(hand: Hand, opening: float, spread: float) -> _HandLayout:
    import numpy as np

    boxes = np.asarray(hand.core.boxes(opening, spread), dtype=float)
    fingers = np.asarray(hand.core.fingers(opening), dtype=float)
    n = len(fingers)
    travel = [max(0.0, (opening - hand.min_opening) / 2.0)] * n
    sides = [1 if f[4] > 0 else -1 for f in fingers]
    return _HandLayout(opening, spread, boxes.tolist(), fingers[:, 3:6].tolist(), travel, sides)


def _finger_start(hand: Hand, layout: _HandLayout, opening: float, spread: float) -> list[float] | None:
    """The joint positions that put the model's fingers at `opening` exactly where
    ``hand_boxes(opening, spread)`` puts them; None when the boxes differ otherwise (then a model
    is built at that opening)."""
    import numpy as np

    q = (layout.opening - opening) / 2.0
    want = np.asarray(hand.core.boxes(opening, spread), dtype=float)
    have = np.asarray(layout.boxes, dtype=float)
    if want.shape != have.shape or q < -1e-12:
        return None
    n = len(layout.directions)
    moved = _moved_boxes(have, layout.directions, [q] * n)
    if not np.allclose(moved, want, rtol=0.0, atol=1e-9):
        return None
    return [max(0.0, q)] * n


def _moved_boxes(boxes: Any, directions: Sequence[Sequence[float]], travel: Sequence[float]) -> npt.NDArray[np.float64]:
    """``hand_boxes`` rows with finger i's centre moved `travel[i]` along its closing direction
    (given in the finger's frame, rolled by the box's roll about the gripper x axis)."""
    import numpy as np

    moved: npt.NDArray[np.float64] = np.array(boxes, dtype=float)
    for i, t in enumerate(travel):
        roll = moved[i, 6]
        c, s = math.cos(roll), math.sin(roll)
        d = np.asarray(directions[i], dtype=float)
        world = np.array([d[0], c * d[1] - s * d[2], s * d[1] + c * d[2]])
        moved[i, :3] += float(t) * world
    return moved


def final_hand_boxes(hand: Hand, opening: float, spread: float, travel: Sequence[float]) -> npt.NDArray[np.float64]:
    """The hand's boxes where a ``sim`` record leaves them: ``_core.hand_boxes(hand, opening,
    spread)`` (gripper frame: centre, half extents, roll about x; the fingers first, then the
    palm) with each finger moved its ``finger_travel`` along its closing direction."""
    import numpy as np

    boxes = np.asarray(hand.core.boxes(float(opening), float(spread)), dtype=float)
    fingers = np.asarray(hand.core.fingers(float(opening)), dtype=float)
    if len(travel) != len(fingers):
        raise InputError(f"finger_travel has {len(travel)} values; hand '{hand.name}' has {len(fingers)} fingers")
    return _moved_boxes(boxes, fingers[:, 3:6].tolist(), travel)


def model_xml(shape: CollisionShape, body: ObjectBody, hand: Hand, layout: _HandLayout, options: SimOptions) -> str:
    """The MJCF model: the object, the hand (welded to a mocap target) and their actuators.

    Both bodies start at the world origin; :func:`_run_grasp` sets the hand's pose per grasp."""
    mu = options.mu
    torsion = hand.contact_torsion if options.torsion is None else options.torsion
    force = hand.grip_force if options.grip_force is None else options.grip_force
    soft = f'solref="{_fmt(options.solref)}" solimp="{_fmt(options.solimp)}"'
    # MuJoCo takes the larger of two geoms' coefficients: only a pad's contacts get torsion.
    contact = f'condim="4" friction="{mu:.17g} 0 0" {soft}'
    pad_contact = f'condim="4" friction="{mu:.17g} {torsion:.17g} 0" {soft}'

    lines = [
        '<mujoco model="graspy-simulate">',
        '  <compiler angle="radian" autolimits="true" boundmass="0" boundinertia="0"/>',
        f'  <option timestep="{options.timestep:.17g}" gravity="0 0 0" cone="elliptic" impratio="{options.impratio:.17g}"'
        f' integrator="implicitfast" noslip_iterations="{options.noslip_iterations}"/>',
        "  <asset>",
    ]
    for i, part in enumerate(shape.parts):
        lines.append(f'    <mesh name="part{i}" inertia="shell" vertex="{_fmt(part.reshape(-1).tolist())}"/>')
    lines += ["  </asset>", "  <worldbody>", '    <body name="target" mocap="true"/>']
    # The hand: palm geom on the hand body, one child body per finger.
    fingers = len(layout.directions)
    boxes = layout.boxes
    hx = hy = hz = 0.05
    palm = boxes[fingers] if len(boxes) > fingers else None
    if palm is not None:
        hx, hy, hz = palm[3], palm[4], palm[5]
    m = options.hand_mass
    inertia = (m / 3 * (hy * hy + hz * hz), m / 3 * (hx * hx + hz * hz), m / 3 * (hx * hx + hy * hy))
    centre = palm[:3] if palm is not None else [0.0, 0.0, 0.0]
    lines.append('    <body name="hand" gravcomp="1">')
    lines.append('      <freejoint name="hand"/>')
    lines.append(f'      <inertial pos="{_fmt(centre)}" mass="{m:.17g}" diaginertia="{_fmt(inertia)}"/>')
    if palm is not None:
        lines.append(
            f'      <geom name="palm" type="box" pos="{_fmt(palm[:3])}" quat="{_fmt(_roll_quat(palm[6]))}"'
            f' size="{_fmt(palm[3:6])}" contype="1" conaffinity="2" {contact}/>'
        )
    for i in range(fingers):
        b = boxes[i]
        # The pad: the inner face (towards the closing direction, the body's y) inset from the tip
        # (+x) and the sides, pad_proud proud of it, as thick again inside the box.
        sign = 1.0 if layout.directions[i][1] > 0 else -1.0
        inset, proud = options.pad_inset, options.pad_proud
        pad_size = [max(b[3] - 0.5 * inset, 1e-6), proud, max(b[5] - inset, 1e-6)]
        pad_pos = [-0.5 * inset, sign * b[4], 0.0]
        fm = options.finger_mass
        fi = (fm / 3 * (b[4] ** 2 + b[5] ** 2), fm / 3 * (b[3] ** 2 + b[5] ** 2), fm / 3 * (b[3] ** 2 + b[4] ** 2))
        lines += [
            f'      <body name="finger{i}" pos="{_fmt(b[:3])}" quat="{_fmt(_roll_quat(b[6]))}" gravcomp="1">',
            f'        <joint name="finger{i}" type="slide" axis="{_fmt(layout.directions[i])}" range="0 {layout.travel[i]:.17g}"'
            f' solreflimit="{_fmt(options.solref)}" solimplimit="0.99 0.999 0.001 0.5 2"/>',
            f'        <inertial pos="0 0 0" mass="{fm:.17g}" diaginertia="{_fmt(fi)}"/>',
            f'        <geom name="finger{i}" type="box" size="{_fmt(b[3:6])}" contype="1" conaffinity="2" {contact}/>',
            f'        <geom name="pad{i}" type="box" pos="{_fmt(pad_pos)}" size="{_fmt(pad_size)}" contype="1" conaffinity="2" {pad_contact}/>',
            "      </body>",
        ]
    lines.append("    </body>")
    # The object.
    inertia_rows = body.inertia
    full = (inertia_rows[0][0], inertia_rows[1][1], inertia_rows[2][2], inertia_rows[0][1], inertia_rows[0][2], inertia_rows[1][2])
    lines += [
        '    <body name="object">',
        '      <freejoint name="object"/>',
        f'      <inertial pos="{_fmt(body.center_of_mass)}" mass="{body.mass:.17g}" fullinertia="{_fmt(full)}"/>',
    ]
    for i in range(len(shape.parts)):
        lines.append(f'      <geom name="object{i}" type="mesh" mesh="part{i}" contype="2" conaffinity="1" group="1" {contact}/>')
    lines += ["    </body>", "  </worldbody>"]
    lines += [
        "  <equality>",
        f'    <weld body1="target" body2="hand" relpose="0 0 0 1 0 0 0" solref="{_fmt(options.weld_solref)}" solimp="0.99 0.999 0.001 0.5 2"/>',
    ]
    sides = sorted(set(layout.sides))
    if len(sides) == 2:
        # The two sides of the hand close together: the mean travel of the fingers on one side
        # equals the other's (a fixed tendon held at zero length). For a parallel jaw that is the
        # Franka hand's coupling (its second finger mimics the first in franka_description; most
        # parallel grippers are coupled); for a thumb against two fingers a differential, the two
        # fingers free to close on their own while the thumb follows their mean. Without it a
        # squeezed object floats between independent force sources and drifts.
        lines.append(f'    <tendon tendon1="squeeze" solref="{_fmt(options.solref)}" solimp="0.99 0.999 0.001 0.5 2"/>')
    lines.append("  </equality>")
    if len(sides) == 2:
        lines.append('  <tendon>\n    <fixed name="squeeze">')
        for side, sign in zip(sides, (1.0, -1.0)):
            members = [i for i in range(fingers) if layout.sides[i] == side]
            for i in members:
                lines.append(f'      <joint joint="finger{i}" coef="{sign / len(members):.17g}"/>')
        lines.append("    </fixed>\n  </tendon>")
    lines.append("  <actuator>")
    # Position actuators whose target moves towards fully closed (and force_error beyond): the
    # force limit binds once a finger lags force_error behind its target, a constant squeeze of
    # `force` on whatever the finger touches. Critically damped for the finger's mass.
    # A thumb opposing two fingers pushes with both their forces, so that the squeeze balances
    # (independent force-limited fingers would otherwise push the object and the thumb back to
    # the thumb's stop).
    for i in range(fingers):
        same = sum(1 for side in layout.sides if side == layout.sides[i])
        limit = force * max(1.0, (fingers - same) / same)
        kp = limit / options.force_error
        kv = 2.0 * math.sqrt(kp * options.finger_mass)
        lines.append(
            f'    <position name="finger{i}" joint="finger{i}" kp="{kp:.17g}" kv="{kv:.17g}" forcerange="{-limit:.17g} {limit:.17g}"'
            f' ctrlrange="0 {layout.travel[i] + options.force_error:.17g}"/>'
        )
    lines += ["  </actuator>", "</mujoco>"]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------------
# One grasp
# ------------------------------------------------------------------------------------------------


def _pose_rows(position: Any, rotation: Any) -> list[list[float]]:
    """A 4x4 homogeneous transform as nested lists, from a position and a 3x3 rotation."""
    r = rotation.tolist()
    p = position.tolist()
    return [[*r[0], p[0]], [*r[1], p[1]], [*r[2], p[2]], [0.0, 0.0, 0.0, 1.0]]


class _Episode:
    """A compiled model for one hand layout, run once per grasp with a fresh MjData."""

    def __init__(self, xml: str, layout: _HandLayout, options: SimOptions) -> None:
        import numpy as np

        self.mujoco = _mujoco()
        mj = self.mujoco
        # One compile at a time: graspy bench simulates objects on threads, and MuJoCo does not
        # promise that its XML compiler is safe to run concurrently.
        with _COMPILE_LOCK:
            self.model = mj.MjModel.from_xml_string(xml)
        # Multi-point contacts between flat faces: on by default from MuJoCo 4 (a disable flag),
        # an enable flag before.
        multiccd = getattr(mj.mjtEnableBit, "mjENBL_MULTICCD", None)
        if multiccd is not None:
            self.model.opt.enableflags |= int(multiccd)
        self.layout = layout
        self.options = options
        model = self.model
        self.hand_body = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "hand")
        self.object_body = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "object")
        self.target = int(model.body_mocapid[mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "target")])
        fingers = len(layout.directions)
        self.finger_geoms = np.array([mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, f"finger{i}") for i in range(fingers)])
        #: geom id -> finger index (-1: the palm or the object).
        self.finger_of = np.full(model.ngeom, -1, dtype=np.int64)
        self.finger_of[self.finger_geoms] = np.arange(fingers)
        pads = np.array([mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, f"pad{i}") for i in range(fingers)])
        self.finger_of[pads] = np.arange(fingers)
        #: geom id -> the bit of its finger (0: the palm or the object); all fingers' bits; the
        #: bits of each side's fingers (the protocol's "touches both sides").
        self.finger_bits = np.where(self.finger_of >= 0, np.left_shift(1, np.maximum(self.finger_of, 0)), 0).astype(np.int64)
        self.all_fingers = (1 << fingers) - 1
        self.side_masks = [sum(1 << i for i in range(fingers) if layout.sides[i] == side) for side in sorted(set(layout.sides))]
        joints = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, f"finger{i}") for i in range(fingers)]
        self.finger_qpos = np.array([model.jnt_qposadr[j] for j in joints])
        self.finger_dof = np.array([model.jnt_dofadr[j] for j in joints])
        self.hand_qpos = int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, "hand")])
        self.object_qpos = int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, "object")])
        #: The MjData of the last grasp, reset for the next (None before the first).
        self._data: Any = None

    def _contacts(self, data: Any) -> tuple[float, set[int]]:
        """The deepest hand-object penetration (m, >= 0) and the fingers touching the object.

        Only hand-object pairs can collide (contype/conaffinity), so every contact is one."""
        import numpy as np

        n = data.ncon
        if n == 0:
            return 0.0, set()
        geoms = data.contact.geom[:n]
        deepest = max(0.0, -float(np.min(data.contact.dist[:n])))
        finger = self.finger_of[geoms].max(axis=1)
        return deepest, set(int(f) for f in finger[finger >= 0])

    def _trajectory(self, p0: npt.NDArray[np.float64], r0: npt.NDArray[np.float64]) -> tuple[Any, Any, int]:
        """The mocap target's positions and orientations (w, x, y, z) at every step after closing:
        settle, lift (cosine speed profile), hold, shake; and the index where the shake starts."""
        import numpy as np

        o = self.options
        dt = o.timestep
        settle, lift, hold = round(o.settle_time / dt), max(1, round(o.lift_time / dt)), round(o.hold_time / dt)
        cycle = max(1, round(1.0 / o.shake_frequency / dt))
        shake = cycle * o.shake_cycles
        n = settle + lift + hold + shake
        pos = np.repeat(p0[None, :], n, axis=0)
        s = 0.5 * (1.0 - np.cos(np.pi * np.arange(1, lift + 1) / lift))
        pos[settle : settle + lift, 2] += s * o.lift_height
        pos[settle + lift :, 2] += o.lift_height
        q0 = np.zeros(4)
        self.mujoco.mju_mat2Quat(q0, np.ascontiguousarray(r0).reshape(-1))
        quat = np.repeat(q0[None, :], n, axis=0)
        if shake:
            k = np.arange(shake)
            axes = r0[:, (k // cycle) % 3].T
            w = np.sin(2.0 * np.pi * o.shake_frequency * ((k % cycle) + 1) * dt)
            first = settle + lift + hold
            pos[first:] += (o.shake_translation * w)[:, None] * axes
            half = 0.5 * o.shake_rotation * w
            # rotation about a world axis, then the grasp's orientation: q = (cos, sin * axis) * q0
            a = np.concatenate([np.cos(half)[:, None], np.sin(half)[:, None] * axes], axis=1)
            b = q0
            quat[first:] = np.stack(
                [
                    a[:, 0] * b[0] - a[:, 1] * b[1] - a[:, 2] * b[2] - a[:, 3] * b[3],
                    a[:, 0] * b[1] + a[:, 1] * b[0] + a[:, 2] * b[3] - a[:, 3] * b[2],
                    a[:, 0] * b[2] - a[:, 1] * b[3] + a[:, 2] * b[0] + a[:, 3] * b[1],
                    a[:, 0] * b[3] + a[:, 1] * b[2] - a[:, 2] * b[1] + a[:, 3] * b[0],
                ],
                axis=1,
            )
        return pos, quat, settle + lift + hold

    def start(self, pose: list[list[float]], start: list[float], data: Any = None) -> Any:
        """An MjData with the hand open at `pose` (fingers at `start`), the object at the origin,
        gravity off, kinematics computed: a fresh one, or `data` reset (``mj_resetData`` leaves it
        exactly as a fresh one: the same records, without the allocation)."""
        import numpy as np

        mj = self.mujoco
        model = self.model
        if data is None:
            data = mj.MjData(model)
        else:
            mj.mj_resetData(model, data)
        t_og = np.asarray(pose, dtype=float)
        q0 = np.zeros(4)
        mj.mju_mat2Quat(q0, np.ascontiguousarray(t_og[:3, :3]).reshape(-1))
        start_q = np.asarray(start, dtype=float)
        data.qpos[self.hand_qpos : self.hand_qpos + 3] = t_og[:3, 3]
        data.qpos[self.hand_qpos + 3 : self.hand_qpos + 7] = q0
        data.qpos[self.object_qpos : self.object_qpos + 7] = [0, 0, 0, 1, 0, 0, 0]
        data.qpos[self.finger_qpos] = start_q
        data.mocap_pos[self.target] = t_og[:3, 3]
        data.mocap_quat[self.target] = q0
        data.ctrl[:] = start_q
        model.opt.gravity[:] = 0.0
        mj.mj_forward(model, data)
        return data

    def run(self, pose: list[list[float]], start: list[float]) -> dict[str, Any]:
        """One grasp through the protocol: its ``sim`` record.

        The physics is MuJoCo's steps; what Python does between them is kept small (about a fifth
        of the CPU before this was tuned, benches/bench_sim_speed.py): the close's targets are one
        precomputed table, the state is read through views made once per MjData, the contacts are
        reduced to one bit per finger, and the MjData is reused. Every value is computed by the
        same floating-point operations as before, so the records are the same to the last bit."""
        import numpy as np

        mj = self.mujoco
        model, options, layout = self.model, self.options, self.layout
        data = self._data = self.start(pose, start, self._data)
        t_og = np.asarray(pose, dtype=float)
        r0 = np.ascontiguousarray(t_og[:3, :3])
        p0 = t_og[:3, 3].copy()
        start_q = np.asarray(start, dtype=float)
        # Views into the MjData, made once (each attribute access builds a new array object).
        qpos, qvel, ctrl, actuator_force = data.qpos, data.qvel, data.ctrl, data.actuator_force
        hand_mat = data.xmat[self.hand_body].reshape(3, 3)
        hand_pos = data.xpos[self.hand_body]
        object_mat = data.ximat[self.object_body].reshape(3, 3)
        object_pos = data.xipos[self.object_body]
        finger_bits = self.finger_bits
        step = mj.mj_step

        def relative() -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
            rh = hand_mat
            return rh.T @ (object_pos - hand_pos), rh.T @ object_mat

        def touching() -> int:
            """The fingers touching the object, one bit each (only hand-object pairs collide)."""
            n = data.ncon
            if n == 0:
                return 0
            # data.contact is built anew on each access, sized to the contacts of that moment.
            return int(np.bitwise_or.reduce(finger_bits[data.contact.geom[:n]], axis=None))

        object_frame_pos, object_frame_mat = data.xpos[self.object_body], data.xmat[self.object_body].reshape(3, 3)
        closed: list[list[float]] | None = None

        def record(held: bool, reason: str | None, moved: tuple[float, float] | None) -> dict[str, Any]:
            travel = np.asarray(qpos[self.finger_qpos]) - start_q
            n = data.ncon
            return {
                "held": held,
                "reason": reason,
                "displacement": None if moved is None else moved[0],
                "rotation": None if moved is None else moved[1],
                "sim_time": float(data.time),
                "finger_travel": [float(x) for x in travel],
                # The final state, as the last check saw it, for a picture of it (graspy.sim_view):
                # both poses in the object's frame at the start (the world), the contacts there too.
                "object_pose": _pose_rows(object_frame_pos, object_frame_mat),
                "hand_pose": _pose_rows(hand_pos, hand_mat),
                "closed_pose": closed,
                "contact_points": np.asarray(data.contact.pos[:n]).tolist() if n else [],
            }

        deepest, _ = self._contacts(data)
        if deepest > options.penetration_tolerance:
            rec = record(False, "open_collision", None)
            rec["penetration"] = deepest
            return rec

        dt = options.timestep
        every = options.check_every
        # 1. Close, gravity off: the fingers' targets move at close_speed towards fully closed
        # (and force_error beyond), until every finger has stopped and squeezes with the full
        # force, or its target has arrived; or the time limit.
        goal = np.asarray(layout.travel, dtype=float) + options.force_error
        arrive = np.maximum(0.0, goal - start_q) / options.close_speed
        force = 0.99 * np.asarray(model.actuator_forcerange[:, 1], dtype=float)
        steps = max(1, round(options.close_time / dt))
        # The targets of every step at once: start + close_speed * step * dt, capped at the goal
        # (the same operations, element by element, as one step at a time), for whole rounds of
        # `every` steps (the last round may run past close_time, as it always has).
        rounds = -(-steps // every)
        targets = np.minimum(start_q[None, :] + (options.close_speed * np.arange(1, rounds * every + 1) * dt)[:, None], goal)
        finger_dof = self.finger_dof
        stopped_speed = options.stopped_speed
        done = 0
        while done < steps:
            for row in targets[done : done + every]:
                ctrl[:] = row
                step(model, data)
            done += every
            settled = (np.abs(actuator_force) >= force) | (done * dt >= arrive)
            if settled.all() and (np.abs(qvel[finger_dof]) < stopped_speed).all():
                break
        if touching() != self.all_fingers:
            return record(False, "no_contact", None)
        p_ref, r_ref = relative()
        # The object's (mesh) frame in the hand frame now: the reference of every later displacement.
        closed = _pose_rows(hand_mat.T @ (object_frame_pos - hand_pos), hand_mat.T @ object_frame_mat)
        r_ref_t = r_ref.T
        max_displacement, max_rotation = options.max_displacement, options.max_rotation
        side_masks = self.side_masks

        def check() -> tuple[bool, tuple[float, float]]:
            p, r = relative()
            cos = (float((r_ref_t @ r).trace()) - 1.0) / 2.0
            d = p - p_ref
            m = (math.sqrt(float(d.dot(d))), math.acos(max(-1.0, min(1.0, cos))))
            bits = touching()
            both = all(bits & mask for mask in side_masks)
            return not both or m[0] > max_displacement or m[1] > max_rotation, m

        # 2. Gravity on (the object frame's -z), settle, lift, hold (a loss: slipped); 3. shake
        # (a loss: dropped). The target follows the precomputed trajectory step by step.
        model.opt.gravity[:] = (0.0, 0.0, -9.81)
        pos, quat, shake_from = self._trajectory(p0, r0)
        total = len(pos)
        # The targets as (1, 3) and (1, 4) rows, looked up once (each attribute access builds a view).
        target_pos, target_quat = data.mocap_pos[self.target : self.target + 1], data.mocap_quat[self.target : self.target + 1]
        k = 0
        while k < total:
            end = min(k + every, total)
            for p_k, q_k in zip(pos[k:end], quat[k:end]):
                target_pos[0] = p_k
                target_quat[0] = q_k
                step(model, data)
            k = end
            failed, m = check()
            if failed:
                return record(False, "slipped" if k <= shake_from else "dropped", m)
        return record(True, None, check()[1])


@dataclass
class _Worker:
    """A process's models, by hand layout (opening, spread)."""

    shape: CollisionShape
    body: ObjectBody
    hand: Hand
    options: SimOptions
    episodes: dict[tuple[float, float], _Episode] = field(default_factory=dict)

    def episode(self, opening: float, spread: float) -> tuple[_Episode, list[float]]:
        base = (self.hand.max_opening, spread)
        if base not in self.episodes:
            layout = _hand_layout(self.hand, base[0], spread)
            self.episodes[base] = _Episode(model_xml(self.shape, self.body, self.hand, layout, self.options), layout, self.options)
        ep = self.episodes[base]
        start = _finger_start(self.hand, ep.layout, opening, spread)
        if start is not None:
            return ep, start
        key = (opening, spread)
        if key not in self.episodes:
            layout = _hand_layout(self.hand, opening, spread)
            self.episodes[key] = _Episode(model_xml(self.shape, self.body, self.hand, layout, self.options), layout, self.options)
        ep = self.episodes[key]
        return ep, [0.0] * len(ep.layout.directions)

    def run(self, job: tuple[list[list[float]], float, float]) -> dict[str, Any]:
        pose, opening, spread = job
        ep, start = self.episode(opening, spread)
        return ep.run(pose, start)


def model_at(
    mesh: Mesh,
    hand: Hand | str | None,
    pose: Sequence[Sequence[float]],
    opening: float | None = None,
    spread: float = 0.0,
    options: SimOptions | None = None,
) -> tuple[Any, Any]:
    """The MuJoCo model and its data with the hand open at `pose` (T_object_gripper) and
    `opening` (default the hand's largest), before the protocol starts: to look at the scene
    ``graspy simulate`` builds. Bodies ``object``, ``hand`` (a free body welded to the mocap body
    ``target``), ``finger0``...; geoms ``palm``, ``finger0``..., ``object0``... (the convex
    parts)."""
    options = options or SimOptions()
    options.validate()
    the_hand = hand if isinstance(hand, Hand) else load_hand(hand)
    body, volume, hull_volume = object_body(mesh, options)
    shape = collision_shape(mesh, options, volume=volume, hull_volume=hull_volume)
    worker = _Worker(shape, body, the_hand, options)
    ep, start = worker.episode(the_hand.max_opening if opening is None else float(opening), float(spread))
    return ep.model, ep.start([[float(x) for x in row] for row in pose], start)


_WORKER: _Worker | None = None


def _init_worker(shape: CollisionShape, body: ObjectBody, hand: Hand, options: SimOptions) -> None:
    global _WORKER
    _WORKER = _Worker(shape, body, hand, options)


def _work(job: tuple[int, tuple[list[list[float]], float, float]]) -> tuple[int, dict[str, Any]]:
    assert _WORKER is not None
    return job[0], _WORKER.run(job[1])


# ------------------------------------------------------------------------------------------------
# The API
# ------------------------------------------------------------------------------------------------


Progress = Callable[[int, int], None]


def _jobs(
    grasps: Sequence[dict[str, Any]], hand: Hand, source: str, indices: Sequence[int] | None = None
) -> list[tuple[int, tuple[list[list[float]], float, float]]]:
    jobs = []
    if indices is not None:
        for i in indices:
            if not 0 <= i < len(grasps):
                raise InputError(f"{source}: --index {i}: the file has {len(grasps)} grasps (indices start at 0)")
            if grasp_pose(grasps[i]) is None:
                raise InputError(f"{source}: --index {i}: grasps[{i}] has no pose to simulate")
    chosen = None if indices is None else set(indices)
    for i, g in enumerate(grasps):
        if chosen is not None and i not in chosen:
            continue
        pose = grasp_pose(g)
        if pose is None:
            continue
        opening = grasp_opening(g, hand.max_opening)
        if not (math.isfinite(opening) and hand.min_opening <= opening <= hand.max_opening + 1e-12):
            raise InputError(
                f"{source}: grasps[{i}]: opening {opening:g} m is outside the hand's {hand.min_opening:g}-{hand.max_opening:g} m"
            )
        jobs.append((i, ([[float(x) for x in row] for row in pose], *simulated_opening(g, hand))))
    return jobs


def simulated_opening(grasp: dict[str, Any], hand: Hand) -> tuple[float, float]:
    """The opening the hand arrives with (``grasp_opening``, at most the hand's largest) and the
    finger spread (``finger_spread``, else 0) that the simulation uses for `grasp`."""
    return min(grasp_opening(grasp, hand.max_opening), hand.max_opening), float(grasp.get("finger_spread", 0.0) or 0.0)


def simulate_document(
    grasps: GraspSet | Sequence[dict[str, Any]],
    mesh: Mesh,
    hand: Hand | str | None = None,
    options: SimOptions | None = None,
    progress: Progress | None = None,
    indices: Sequence[int] | None = None,
) -> dict[str, Any]:
    """A copy of the grasps document with a ``sim`` record on every grasp that has a pose (or only
    on the grasps at `indices`, positions in the document's grasps: the others are passed through
    without one), and a document-level ``simulation`` block (protocol, friction, mass, collision
    shape, MuJoCo version, counts)."""
    options = options or SimOptions()
    options.validate()
    mujoco = _mujoco()
    if isinstance(grasps, GraspSet):
        mesh = object_mesh(grasps, mesh)  # the document's object.scale on its own mesh file
        document = copy.deepcopy(grasps.document)
        source = grasps.source
        hand_spec = hand if hand is not None else document.get("gripper")
    else:
        document = {"grasps": [copy.deepcopy(g) for g in grasps]}
        source = "<grasps>"
        hand_spec = hand
    the_hand = hand_spec if isinstance(hand_spec, Hand) else load_hand(hand_spec)
    items: list[dict[str, Any]] = document["grasps"]
    jobs = _jobs(items, the_hand, source, indices)
    body, volume, hull_volume = object_body(mesh, options)
    shape = collision_shape(mesh, options, volume=volume, hull_volume=hull_volume)
    results: dict[int, dict[str, Any]] = {}
    total = len(jobs)
    if progress is not None:
        progress(0, total)
    if options.workers <= 1 or total <= 1:
        worker = _Worker(shape, body, the_hand, options)
        for n, (i, job) in enumerate(jobs, start=1):
            results[i] = worker.run(job)
            if progress is not None:
                progress(n, total)
    else:
        import multiprocessing

        context = multiprocessing.get_context("spawn")
        processes = min(options.workers, total)
        chunk = max(1, min(8, total // (processes * 4)))
        with context.Pool(processes, initializer=_init_worker, initargs=(shape, body, the_hand, options)) as pool:
            for n, (i, rec) in enumerate(pool.imap_unordered(_work, jobs, chunksize=chunk), start=1):
                results[i] = rec
                if progress is not None:
                    progress(n, total)
    for i, g in enumerate(items):
        g.pop("sim", None)
        if i in results:
            g["sim"] = results[i]
    held = sum(1 for r in results.values() if r["held"])
    reasons = {reason: sum(1 for r in results.values() if r["reason"] == reason) for reason in REASONS}
    document["simulation"] = {
        "engine": "mujoco",
        "mujoco_version": str(mujoco.__version__),
        "hand": the_hand.name,
        "mu": options.mu,
        "torsion": the_hand.contact_torsion if options.torsion is None else options.torsion,
        "grip_force": the_hand.grip_force if options.grip_force is None else options.grip_force,
        "object": {
            "mesh": mesh.source,
            "mass": body.mass,
            "density": None if options.mass is not None else options.density,
            "mass_source": "given" if options.mass is not None else body.mass_source,
            "center_of_mass": list(body.center_of_mass),
            "inertia": [list(row) for row in body.inertia],
        },
        "collision": {"method": shape.method, "parts": len(shape.parts), "settings": shape.settings, "key": shape.key or None},
        "protocol": options.protocol(),
        "gravity": [0.0, 0.0, -9.81],
        "indices": None if indices is None else sorted(set(indices)),
        "simulated": total,
        "held": held,
        "reasons": reasons,
    }
    return document


def simulate(
    grasps: GraspSet | Sequence[dict[str, Any]],
    mesh: Mesh,
    hand: Hand | str | None = None,
    options: SimOptions | None = None,
    progress: Progress | None = None,
    indices: Sequence[int] | None = None,
) -> list[dict[str, Any] | None]:
    """One ``sim`` record per grasp (None for a grasp without a pose, or not among `indices`),
    in order.

    Raises
    ------
    InputError : the sim extra is missing, an option is out of range, a grasp's opening is
        outside the hand's, or an index is out of range or names a grasp without a pose.
    """
    document = simulate_document(grasps, mesh, hand, options, progress, indices)
    return [g.get("sim") for g in document["grasps"]]


__all__ = [
    "REASONS",
    "SIM_EXTRA_MESSAGE",
    "CollisionShape",
    "ObjectBody",
    "SimOptions",
    "available",
    "cache_dir",
    "collision_shape",
    "final_hand_boxes",
    "mesh_key",
    "model_at",
    "model_xml",
    "object_body",
    "simulate",
    "simulate_document",
    "simulated_opening",
]
