"""Seed 003 section 4.1's stereo contour-based pose detection (``graspy detect``) and synthetic
stereo scenes to test it on (``graspy render``).

A calibration file lists the cameras; images are 8-bit greyscale (colour is converted by
luminance with Pillow); the cns images, the contours, the responses, the global search and the
refinement run in the Rust core (``rust/graspy-core/src/stereo``). Formats and choices:
``docs/stereo.md``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from graspy import __version__, _core

# The defaults live in graspy.defaults (the CLI reads them without importing this module).
from graspy.defaults import DEFAULT_CLIPPED_WEIGHT as DEFAULT_CLIPPED_WEIGHT
from graspy.defaults import DEFAULT_CREASE_DEG as DEFAULT_CREASE_DEG
from graspy.defaults import DEFAULT_ITERATIONS as DEFAULT_ITERATIONS
from graspy.defaults import DEFAULT_MIN_CONTRAST as DEFAULT_MIN_CONTRAST
from graspy.defaults import DEFAULT_SPACING as DEFAULT_SPACING
from graspy.defaults import DEFAULT_THRESHOLD as DEFAULT_THRESHOLD
from graspy.errors import InputError, InputFileNotFoundError
from graspy.io import read_json, write_atomic
from graspy.mesh import Mesh

# numpy is imported where it is used: importing graspy never needs numpy (about 60 ms of a
# start).
if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    FloatArray = npt.NDArray[np.float64]

CALIBRATION_SCHEMA = "graspy.calibration"
CAMERA_KEYS = ("width", "height", "fx", "fy", "cx", "cy", "T_world_camera")


@dataclass(frozen=True)
class Calibration:
    """Undistorted pinhole cameras (OpenCV axes: x right, y down, z forward; pixel centres at
    integer coordinates) with their poses in the world."""

    cameras: tuple[dict[str, Any], ...]
    source: str = ""

    def to_json(self) -> str:
        return json.dumps([{k: c[k] for k in ("name", *CAMERA_KEYS)} for c in self.cameras])

    def to_dict(self) -> dict[str, Any]:
        return {"schema": CALIBRATION_SCHEMA, "schema_version": 1, "units": "m", "cameras": list(self.cameras)}


def load_calibration(path: str | os.PathLike[str]) -> Calibration:
    """A calibration file: ``{"cameras": [{"name", "width", "height", "fx", "fy", "cx", "cy",
    "T_world_camera": 4x4}, ...]}``; distortion coefficients, if given as ``dist``, must be zero
    (undistort the images first)."""
    import numpy as np

    name = os.fspath(path)
    data = read_json(name)
    cams = data.get("cameras") if isinstance(data, dict) else None
    if not isinstance(cams, list) or not cams:
        raise InputError(f'{name}: a calibration is {{"cameras": [{{...}}, ...]}}')
    out = []
    for k, cam in enumerate(cams):
        if not isinstance(cam, dict):
            raise InputError(f"{name}: camera {k} must be an object")
        missing = [key for key in CAMERA_KEYS if key not in cam]
        if missing:
            raise InputError(f"{name}: camera {k} ({cam.get('name', '?')}): missing {', '.join(missing)}")
        dist = cam.get("dist")
        try:
            distorted = dist is not None and any(float(d) != 0.0 for d in np.ravel(np.asarray(dist, dtype=float)))
        except (TypeError, ValueError):
            raise InputError(f"{name}: camera {k}: 'dist' must be a list of numbers") from None
        if distorted:
            raise InputError(
                f"{name}: camera {k}: distorted cameras are not supported; undistort the images first "
                "(cv2.undistort) and give the new camera matrix with zero 'dist'"
            )
        out.append({"name": str(cam.get("name", f"camera{k}")), **{key: cam[key] for key in CAMERA_KEYS}})
    calibration = Calibration(tuple(out), name)
    try:
        _core.stereo_check_cameras(calibration.to_json())
    except InputError as error:
        raise InputError(f"{name}: {error}") from None
    return calibration


def from_opencv(
    k1: npt.ArrayLike,
    k2: npt.ArrayLike,
    r: npt.ArrayLike,
    t: npt.ArrayLike,
    size: tuple[int, int],
    *,
    d1: npt.ArrayLike | None = None,
    d2: npt.ArrayLike | None = None,
) -> Calibration:
    """A calibration from OpenCV's ``stereoCalibrate`` output: camera matrices K1, K2, the
    rotation R and translation T (m) taking points from the first camera's frame to the second's,
    image size (width, height). The world is the first camera's frame. Distortion must be zero."""
    import numpy as np

    for d in (d1, d2):
        if d is not None and np.any(np.asarray(d, dtype=float) != 0):
            raise InputError("distorted cameras are not supported; undistort first (cv2.stereoRectify / undistort)")
    rr = np.asarray(r, dtype=float).reshape(3, 3)
    tt = np.asarray(t, dtype=float).reshape(3)
    second = np.eye(4)
    # x2 = R x1 + T, so the second camera's pose in the first's frame is [R^T | -R^T T].
    second[:3, :3] = rr.T
    second[:3, 3] = -rr.T @ tt
    cams = []
    for name, k, pose in (("left", k1, np.eye(4)), ("right", k2, second)):
        kk = np.asarray(k, dtype=float).reshape(3, 3)
        cams.append(
            {
                "name": name,
                "width": int(size[0]),
                "height": int(size[1]),
                "fx": float(kk[0, 0]),
                "fy": float(kk[1, 1]),
                "cx": float(kk[0, 2]),
                "cy": float(kk[1, 2]),
                "T_world_camera": pose.tolist(),
            }
        )
    return Calibration(tuple(cams), "opencv")


def load_grey(path: str | os.PathLike[str], size: tuple[int, int] | None = None) -> npt.NDArray[np.float32]:
    """An 8-bit greyscale image (PNG, JPEG, ...; colour by luminance) as float32 grey levels."""
    import numpy as np
    from PIL import Image, UnidentifiedImageError

    name = os.fspath(path)
    try:
        with Image.open(name) as image:
            grey = np.asarray(image.convert("L"), dtype=np.float32)
    except FileNotFoundError:
        raise InputFileNotFoundError(f"{name}: cannot read file: no such file") from None
    except (UnidentifiedImageError, OSError, ValueError) as error:
        raise InputError(f"{name}: not a readable image: {error}") from None
    if size is not None and (grey.shape[1], grey.shape[0]) != tuple(size):
        raise InputError(f"{name}: the image is {grey.shape[1]}x{grey.shape[0]}, its camera {size[0]}x{size[1]}")
    return grey


def cns_image(grey: npt.ArrayLike, min_contrast: float = DEFAULT_MIN_CONTRAST, *, fixed: bool = False) -> npt.NDArray[np.float32]:
    """Seed 003's contrast-normalised Sobel image (h, w, 2); with `fixed`, the detector's 8-bit
    fixed-point image decoded (within 1/128 of the float one)."""
    import numpy as np

    out: npt.NDArray[np.float32] = _core.stereo_cns(
        np.ascontiguousarray(np.asarray(grey, dtype=np.float32)), float(min_contrast), bool(fixed)
    )
    return out


def orientations(*, tilt_deg: float = 0.0, tilt_step_deg: float = 10.0, yaw_steps: int = 12, symmetric: str = "none") -> FloatArray:
    """The global search's orientations for an upright object (z up in the world): its z axis
    within `tilt_deg` of the world's on a `tilt_step_deg` grid, each with `yaw_steps` yaws about
    it (one when the object is symmetric about z): (k, 4) quaternions x, y, z, w."""
    import numpy as np

    yaws = 1 if symmetric in ("z", "full") else max(1, yaw_steps)
    tilts = [(0.0, 0.0)]
    if tilt_deg > 0:
        n = math.floor(tilt_deg / tilt_step_deg)
        for i in range(-n, n + 1):
            for j in range(-n, n + 1):
                ax, ay = math.radians(i * tilt_step_deg), math.radians(j * tilt_step_deg)
                if (i, j) != (0, 0) and math.hypot(ax, ay) <= math.radians(tilt_deg) + 1e-9:
                    tilts.append((ax, ay))
    out = []
    for ax, ay in tilts:
        for k in range(yaws):
            yaw = 2 * math.pi * k / yaws
            out.append(_quat_mul(_quat_mul(_axis_angle((1, 0, 0), ax), _axis_angle((0, 1, 0), ay)), _axis_angle((0, 0, 1), yaw)))
    return np.asarray(out, dtype=np.float64)


def _axis_angle(axis: tuple[float, float, float], angle: float) -> tuple[float, float, float, float]:
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def _quat_mul(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_xyzw(pose: FloatArray) -> list[float]:
    """The rotation of a 4x4 pose as a unit quaternion (x, y, z, w), w >= 0."""
    import numpy as np

    m = pose[:3, :3]
    w = math.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
    q = np.array([x, y, z, w])
    return [float(v) for v in q / np.linalg.norm(q)]


@dataclass
class DetectOptions:
    min_contrast: float = DEFAULT_MIN_CONTRAST
    #: search depths, m along the reference camera's axis; None: from `support_plane`, or else
    #: from the calibration and the object's size (docs/stereo.md)
    depth: tuple[float, float] | None = None
    #: a table the object rests on: (a, b, c, d) of the plane a x + b y + c z = d (world, normal
    #: towards the cameras); narrows the default depths
    support_plane: tuple[float, float, float, float] | None = None
    tilt_deg: float = 0.0
    yaw_steps: int = 12
    symmetric: str = "none"
    top: int = 3
    spacing: float = DEFAULT_SPACING
    clipped_weight: float = DEFAULT_CLIPPED_WEIGHT
    global_step: float = 6.0
    refine_step: float = 3.0
    iterations: int = DEFAULT_ITERATIONS
    init_pose: FloatArray | None = None
    #: the pyramid level of the global search (each halves the images); None: halve while wider than 480 px
    search_level: int | None = None
    #: drop contour samples hidden behind nearer faces (graspy's addition to seed 003)
    occlusion: bool = True
    #: edges between visible faces bending more than this are contours too (graspy's addition; 180 turns it off)
    crease_deg: float = DEFAULT_CREASE_DEG


class Detections(list[dict[str, Any]]):
    """The best poses, best first (at most ``top``), with the ``candidates`` verified (every
    hypothesis refined at full resolution and ranked again, best first) and the best's
    ``confidence`` (docs/stereo.md)."""

    def __init__(self, detections: list[dict[str, Any]], candidates: list[dict[str, Any]], confidence: float) -> None:
        super().__init__(detections)
        self.candidates = candidates
        self.confidence = confidence


def detect(mesh: Mesh, calibration: Calibration, images: Sequence[npt.ArrayLike], options: DetectOptions | None = None) -> Detections:
    """The best poses of `mesh` in the images (one per camera), best first: each with
    ``T_world_object``, ``position``, ``quat_xyzw``, the re-measured stereo ``response`` and its
    ``score`` (the response normalised against chance, docs/stereo.md); the result also carries
    the verified ``candidates`` and the best's ``confidence``."""
    import numpy as np

    o = options or DetectOptions()
    grey = [np.ascontiguousarray(np.asarray(g, dtype=np.float32)) for g in images]
    found, confidence = _core.stereo_detect(
        mesh._core,
        calibration.to_json(),
        grey,
        float(o.min_contrast),
        orientations(tilt_deg=o.tilt_deg, yaw_steps=o.yaw_steps, symmetric=o.symmetric),
        None if o.depth is None else [float(o.depth[0]), float(o.depth[1])],
        int(o.top),
        float(o.spacing),
        float(o.clipped_weight),
        [float(o.global_step), float(o.refine_step)],
        int(o.iterations),
        o.symmetric,
        None if o.init_pose is None else np.ascontiguousarray(o.init_pose, dtype=np.float64),
        search_level=o.search_level,
        occlusion=o.occlusion,
        crease_deg=float(o.crease_deg),
        support_plane=None if o.support_plane is None else [float(v) for v in o.support_plane],
    )
    out = []
    for pose, response, score, chance in found:
        out.append(
            {
                "T_world_object": pose.tolist(),
                "position": pose[:3, 3].tolist(),
                "quat_xyzw": quat_xyzw(pose),
                "response": float(response),
                "score": float(score),
                "chance_mean": float(chance[0]),
                "chance_sd": float(chance[1]),
            }
        )
    return Detections(out[: max(1, int(o.top))], out, float(confidence))


def accepted(detections: Detections, threshold: float = DEFAULT_THRESHOLD) -> bool:
    """Whether ``graspy detect`` reports the best of `detections` as found (exit 0): its
    confidence reaches `threshold`."""
    return bool(detections) and detections.confidence >= threshold


def render(
    mesh: Mesh,
    calibration: Calibration,
    pose: npt.ArrayLike,
    *,
    clutter: tuple[int, int, int] = (8, 4, 3),
    distance: float = 1.2,
    noise: float = 3.0,
    seed: int = 0,
    with_object: bool = True,
) -> list[npt.NDArray[np.uint8]]:
    """One synthetic 8-bit image per camera of `mesh` at `pose` (4x4, world) over seeded clutter."""
    import numpy as np

    p = np.ascontiguousarray(np.asarray(pose, dtype=np.float64))
    images: list[npt.NDArray[np.uint8]] = _core.stereo_render(
        mesh._core, calibration.to_json(), p, list(clutter), float(distance), float(noise), int(seed), bool(with_object)
    )
    return images


def contours(
    mesh: Mesh,
    calibration: Calibration,
    pose: npt.ArrayLike,
    spacing: float = DEFAULT_SPACING,
    *,
    occlusion: bool = True,
    crease_deg: float = DEFAULT_CREASE_DEG,
) -> list[tuple[Any, Any, int]]:
    """The mesh's contour at `pose` in each camera: (points (k, 2), normals (k, 2), clipped);
    with `occlusion`, samples hidden behind nearer faces are left out."""
    import numpy as np

    out: list[tuple[Any, Any, int]] = _core.stereo_contours(
        mesh._core,
        calibration.to_json(),
        np.ascontiguousarray(np.asarray(pose, dtype=np.float64)),
        float(spacing),
        occlusion=bool(occlusion),
        crease_deg=float(crease_deg),
    )
    return out


def png_bytes(image: npt.ArrayLike) -> bytes:
    import io

    import numpy as np
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image)).save(buffer, format="PNG")
    return buffer.getvalue()


def overlay_png(grey: npt.ArrayLike, points: npt.ArrayLike) -> bytes:
    """The image in grey with the contour points drawn in red."""
    import numpy as np

    g = np.clip(np.asarray(grey, dtype=np.float64), 0, 255).astype(np.uint8)
    rgb = np.stack([g, g, g], axis=2)
    p = np.asarray(points, dtype=int).reshape(-1, 2)
    inside = (p[:, 0] >= 0) & (p[:, 1] >= 0) & (p[:, 0] < g.shape[1]) & (p[:, 1] < g.shape[0])
    for dx, dy in ((0, 0), (1, 0), (0, 1)):
        q = p[inside] + (dx, dy)
        ok = (q[:, 0] < g.shape[1]) & (q[:, 1] < g.shape[0])
        rgb[q[ok, 1], q[ok, 0]] = (255, 40, 40)
    return png_bytes(rgb)


def write_scene(
    directory: str | os.PathLike[str], calibration: Calibration, images: Sequence[npt.ArrayLike], truth: dict[str, Any]
) -> list[str]:
    """Writes ``left.png``, ``right.png`` (or ``camera{k}.png``), ``calib.json`` and
    ``truth.json`` into `directory` (created), atomically."""
    d = Path(directory)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"{d}: cannot create the directory: {error.strerror or error}") from None
    names = ["left", "right"] if len(images) == 2 else [f"camera{k}" for k in range(len(images))]
    written = []
    for name, image in zip(names, images):
        write_atomic(d / f"{name}.png", png_bytes(image))
        written.append(str(d / f"{name}.png"))
    write_atomic(d / "calib.json", json.dumps(calibration.to_dict(), indent=2) + "\n")
    write_atomic(d / "truth.json", json.dumps({"graspy_version": __version__, **truth}, indent=2) + "\n")
    return written + [str(d / "calib.json"), str(d / "truth.json")]


def default_calibration(width: int = 320, height: int = 240, f: float = 272.0, baseline: float = 0.06) -> Calibration:
    """The notes' test rig (section 6.1): two parallel NAO-like cameras `baseline` apart at
    x = -+b/2, looking along the world's +y and pitched down 25 degrees, 0.45 m behind and 0.25 m
    above the world origin."""
    import numpy as np

    pitch = math.radians(25.0)
    # Camera axes in the world: x right = world x; z forward = (0, cos p, -sin p); y down.
    z = np.array([0.0, math.cos(pitch), -math.sin(pitch)])
    x = np.array([1.0, 0.0, 0.0])
    y = np.cross(z, x)
    cams = []
    for name, offset in (("left", -baseline / 2), ("right", baseline / 2)):
        pose = np.eye(4)
        pose[:3, 0], pose[:3, 1], pose[:3, 2] = x, y, z
        pose[:3, 3] = (offset, -0.45, 0.25)
        cams.append(
            {
                "name": name,
                "width": width,
                "height": height,
                "fx": f,
                "fy": f,
                "cx": (width - 1) / 2,
                "cy": (height - 1) / 2,
                "T_world_camera": pose.tolist(),
            }
        )
    return Calibration(tuple(cams), "default")


__all__ = [
    "Calibration",
    "DetectOptions",
    "Detections",
    "accepted",
    "cns_image",
    "contours",
    "default_calibration",
    "detect",
    "from_opencv",
    "load_calibration",
    "load_grey",
    "orientations",
    "overlay_png",
    "quat_xyzw",
    "render",
    "write_scene",
]
