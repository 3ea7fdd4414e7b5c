"""Other tools' grasp files: ACRONYM/GraspGen HDF5, Dex-Net grasp vectors, GraspNet rows, and
:func:`convert` between them and graspy's JSON and JSON Lines (docs/grasps.md).

ACRONYM (Eppner et al., ICRA 2021) and GraspGen store Franka-hand grasps in HDF5:
``grasps/transforms`` (N, 4, 4), object frame; ``grasps/qualities/flex/object_in_gripper`` (N,),
1 where the simulated hand still held the object after shaking; ``object/file`` (the mesh) and
``object/scale`` (the mesh's coordinates times it are the object). Their gripper frame is the
Franka hand's base frame (franka_description ``panda_hand``, where the hand meets the flange):
approach along +z, fingers closing along x. graspy's (x approach, y closing, origin midway
between the fingertip pads' centres) is that frame turned and moved along its z axis to the pads:

    T_object_graspy = T_object_acronym @ ACRONYM_TO_GRASPY

with ACRONYM_TO_GRASPY = [[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, d], [0, 0, 0, 1]] (its columns:
graspy's x = ACRONYM's z, graspy's y = ACRONYM's x, graspy's z = x cross y = ACRONYM's y; the origin
d = 0.1034 m along ACRONYM's z, franka_description's ``panda_hand_tcp``, the fingertip pads'
centre). Needs h5py (``pip install 'graspy[datasets]'``).
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy.errors import GraspsFileError, InputError
from graspy.formats import FORMATS
from graspy.grasps import GraspSet, grasp_opening, grasp_pose, new_document
from graspy.hands import Hand, load_hand

#: franka_description ``panda_hand_tcp``: the fingertip pads' centre, 0.1034 m from the hand's
#: base frame (ACRONYM's gripper frame) along the approach (its +z), m.
ACRONYM_TCP_OFFSET = 0.1034

#: ``T_acronym_graspy``: graspy's gripper frame in ACRONYM's (row-major 4x4).
ACRONYM_TO_GRASPY: tuple[tuple[float, float, float, float], ...] = (
    (0.0, 1.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 0.0),
    (1.0, 0.0, 0.0, ACRONYM_TCP_OFFSET),
    (0.0, 0.0, 0.0, 1.0),
)

#: The Franka hand's largest opening, m: ACRONYM's grasps start fully open.
ACRONYM_OPENING = 0.08
#: ACRONYM's gripper type for the Franka hand, and graspy's preset for it.
ACRONYM_GRIPPER = "panda"
#: Where graspy keeps an opening other than the hand's largest in the files it writes (ACRONYM's
#: readers ignore it; graspy's reader uses it, so a round trip keeps the opening).
ACRONYM_WIDTH_KEY = "grasps/graspy/width"
#: ACRONYM's labels; each becomes ``labels[name]`` on every grasp.
ACRONYM_QUALITIES = "grasps/qualities/flex"

H5PY_MESSAGE = "ACRONYM/GraspGen HDF5 files need h5py: pip install 'graspy[datasets]' (or pip install h5py)"

#: Format names, and the extension that chooses each (``.npy`` is GraspNet's unless named).
_BY_EXTENSION = {".json": "json", ".jsonl": "jsonl", ".ndjson": "jsonl", ".npy": "graspnet", ".h5": "acronym", ".hdf5": "acronym"}


def _h5py() -> Any:
    """The h5py module, or InputError with the one line naming the extra."""
    import importlib

    try:
        return importlib.import_module("h5py")
    except ImportError:
        raise InputError(H5PY_MESSAGE) from None


# --- the frame conversion ---------------------------------------------------------------------


def acronym_to_graspy(transforms: npt.ArrayLike) -> np.ndarray:
    """ACRONYM's ``T_object_gripper`` (one 4x4 or (N, 4, 4)) in graspy's gripper frame."""
    out: np.ndarray = np.asarray(transforms, dtype=float) @ np.asarray(ACRONYM_TO_GRASPY)
    return out


def graspy_to_acronym(poses: npt.ArrayLike) -> np.ndarray:
    """graspy's ``T_object_gripper`` (one 4x4 or (N, 4, 4)) in ACRONYM's gripper frame: the
    inverse of :func:`acronym_to_graspy`."""
    fixed = np.asarray(ACRONYM_TO_GRASPY)
    inverse = np.eye(4)
    inverse[:3, :3] = fixed[:3, :3].T
    inverse[:3, 3] = -fixed[:3, :3].T @ fixed[:3, 3]
    out: np.ndarray = np.asarray(poses, dtype=float) @ inverse
    return out


# --- ACRONYM / GraspGen HDF5 ------------------------------------------------------------------


def _text(value: Any) -> str:
    if isinstance(value, np.ndarray):
        value = value.reshape(-1)[0] if value.size == 1 else value
    if isinstance(value, (bytes, np.bytes_)):
        return bytes(value).decode("utf-8")
    return str(value)


def _dataset(h5: Any, key: str, source: str, *, required: bool = True) -> Any:
    h5py = _h5py()
    item = h5.get(key)
    if item is None:
        if required:
            raise GraspsFileError(f"{source}: no '{key}' in the file (an ACRONYM grasp file has grasps/transforms)")
        return None
    if not isinstance(item, h5py.Dataset):
        raise GraspsFileError(f"{source}: '{key}' is a group, not a dataset")
    return item[()]


def _finite_number(value: Any, key: str, source: str) -> float:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise GraspsFileError(f"{source}: '{key}' must be a number") from None
    if array.size != 1:
        raise GraspsFileError(f"{source}: '{key}' must be one number, got shape {array.shape}")
    number = float(array.reshape(-1)[0])
    if not math.isfinite(number):
        raise GraspsFileError(f"{source}: '{key}' is not finite")
    return number


def _mesh_base(directory: Path, mesh: str) -> Path:
    """The directory ``object/file`` is resolved against: the file's own, or (ACRONYM's layout,
    ``grasps/*.h5`` beside ``meshes/``) its parent when the mesh is found only from there."""
    if Path(mesh).is_absolute() or (directory / mesh).exists() or not (directory.parent / mesh).exists():
        return directory
    return directory.parent


def grasps_from_acronym(data: bytes, source: str, base_dir: Path | None = None) -> GraspSet:
    """An ACRONYM/GraspGen HDF5 file's bytes as a grasp set (see :func:`read_acronym`)."""
    h5py = _h5py()
    try:
        h5 = h5py.File(io.BytesIO(data), "r")
    except OSError:
        raise GraspsFileError(f"{source}: not an HDF5 file (an ACRONYM grasp file is HDF5)") from None
    with h5:
        transforms = _dataset(h5, "grasps/transforms", source)
        try:
            transforms = np.asarray(transforms, dtype=float)
        except (TypeError, ValueError):
            raise GraspsFileError(f"{source}: 'grasps/transforms' must hold numbers") from None
        if transforms.ndim != 3 or transforms.shape[1:] != (4, 4):
            raise GraspsFileError(f"{source}: 'grasps/transforms' must be (N, 4, 4), got {transforms.shape}")
        n = transforms.shape[0]
        if not np.isfinite(transforms).all():
            bad = int(np.flatnonzero(~np.isfinite(transforms).all(axis=(1, 2)))[0])
            raise GraspsFileError(f"{source}: grasps/transforms[{bad}] holds NaN or infinite values")
        rotations = transforms[:, :3, :3]
        error = np.abs(np.einsum("nki,nkj->nij", rotations, rotations) - np.eye(3)).max(axis=(1, 2)) if n else np.zeros(0)
        last = np.abs(transforms[:, 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=1) if n else np.zeros(0)
        dets = np.linalg.det(rotations) if n else np.zeros(0)
        for i in range(n):
            if error[i] > 1e-6 or dets[i] < 0:
                raise GraspsFileError(f"{source}: grasps/transforms[{i}]: the rotation part is not a rotation")
            if last[i] > 1e-12:
                raise GraspsFileError(f"{source}: grasps/transforms[{i}]: the last row must be 0 0 0 1")

        gripper = _dataset(h5, "gripper/type", source, required=False)
        gripper_type = ACRONYM_GRIPPER if gripper is None else _text(gripper)
        if gripper_type not in (ACRONYM_GRIPPER, "franka_panda"):
            raise GraspsFileError(f"{source}: gripper/type '{gripper_type}': graspy knows the frame of the Franka hand ('panda') only")

        labels: dict[str, Any] = {}
        qualities = h5.get(ACRONYM_QUALITIES)
        if qualities is not None:
            if not isinstance(qualities, h5py.Group):
                raise GraspsFileError(f"{source}: '{ACRONYM_QUALITIES}' must be a group")
            for name in sorted(qualities):
                item = qualities[name]
                if not isinstance(item, h5py.Dataset):
                    continue
                values = np.asarray(item[()])
                key = f"{ACRONYM_QUALITIES}/{name}"
                if values.dtype.kind not in "biuf" or values.shape not in ((n,), (n, 1)):
                    raise GraspsFileError(f"{source}: '{key}' must be {n} numbers (one per grasp), got shape {values.shape}")
                values = values.reshape(n)
                if values.dtype.kind == "f" and not np.isfinite(values).all():
                    raise GraspsFileError(f"{source}: '{key}' holds NaN or infinite values")
                integral = values.dtype.kind in "biu" or name == "object_in_gripper" and bool(np.all(values == np.round(values)))
                labels[name] = [int(v) for v in values] if integral else [float(v) for v in values]

        width = _dataset(h5, ACRONYM_WIDTH_KEY, source, required=False)
        if width is not None:
            try:
                width = np.asarray(width, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise GraspsFileError(f"{source}: '{ACRONYM_WIDTH_KEY}' must hold numbers") from None
            if width.shape != (n,) or not (np.isfinite(width).all() and (width >= 0).all()):
                raise GraspsFileError(f"{source}: '{ACRONYM_WIDTH_KEY}' must be {n} finite openings >= 0")

        obj: dict[str, Any] = {}
        mesh = _dataset(h5, "object/file", source, required=False)
        if mesh is not None:
            obj["mesh"] = _text(mesh)
        scale = _dataset(h5, "object/scale", source, required=False)
        if scale is not None:
            obj["scale"] = _finite_number(scale, "object/scale", source)
            if obj["scale"] <= 0:
                raise GraspsFileError(f"{source}: 'object/scale' must be above 0, got {obj['scale']:g}")
        extra: dict[str, Any] = {}
        group = h5.get("object")
        if isinstance(group, h5py.Group):
            for name in sorted(group):
                item = group[name]
                if name in ("file", "scale") or not isinstance(item, h5py.Dataset) or item.size > 64:
                    continue
                value = item[()]
                if isinstance(value, np.ndarray) and value.dtype.kind in "biuf":
                    if value.dtype.kind == "f" and not np.isfinite(value).all():
                        continue
                    extra[name] = value.tolist()
                elif isinstance(value, (np.integer, np.floating)) and math.isfinite(float(value)):
                    extra[name] = value.item()
                elif isinstance(value, (bytes, str, np.bytes_)):
                    extra[name] = _text(value)

    poses = acronym_to_graspy(transforms)
    grasps: list[dict[str, Any]] = []
    for i in range(n):
        grasp: dict[str, Any] = {
            "T_object_gripper": poses[i].tolist(),
            "width": ACRONYM_OPENING if width is None else float(width[i]),
        }
        if labels:
            grasp["labels"] = {name: values[i] for name, values in labels.items()}
        grasps.append(grasp)
    directory = base_dir if base_dir is not None else Path.cwd()
    if "mesh" in obj:
        directory = _mesh_base(directory, obj["mesh"])
    document = new_document(grasps, obj or None, gripper=ACRONYM_GRIPPER)
    if extra:
        document["acronym"] = {"object": extra}
    return GraspSet(document=document, source=source, base_dir=directory, format="acronym")


def read_acronym(path: str | os.PathLike[str]) -> GraspSet:
    """An ACRONYM/GraspGen HDF5 grasp file as a grasp set: every grasp's ``T_object_gripper``
    in graspy's gripper frame (:data:`ACRONYM_TO_GRASPY`), ``width`` 0.08 m (the Franka hand
    arrives fully open), ``labels`` from ``grasps/qualities/flex`` (``object_in_gripper``: 1
    held, 0 not); the document's ``gripper`` is ``panda`` and ``object`` has ``mesh`` (resolved
    against the file's directory, or its parent in ACRONYM's ``grasps/``/``meshes/`` layout) and
    ``scale``.

    Raises
    ------
    GraspsFileError : unreadable, not HDF5, a key missing, wrong shapes, NaN, not a rotation.
    InputError : h5py is not installed.
    """
    from graspy.grasps import read_grasps_bytes

    name = os.fspath(path)
    _h5py()
    data = read_grasps_bytes(name)
    return grasps_from_acronym(data, name, base_dir=Path(name).resolve().parent)


def _relative_mesh(mesh: Path | None, given: str | None, directory: Path) -> str | None:
    """A mesh path for a file written in `directory`: relative to it when the mesh lies in it
    or beside it (ACRONYM's ``grasps/`` and ``meshes/``), else absolute; as the source gave it
    when the mesh is not found."""
    if mesh is None or not mesh.exists():
        return given
    resolved = mesh.resolve()
    try:
        relative = os.path.relpath(resolved, directory.resolve())
    except ValueError:  # another drive (Windows)
        return str(resolved)
    parts = Path(relative).parts
    return relative if parts.count("..") <= 1 else str(resolved)


def _check_gripper(grasp_set: GraspSet, hand: Hand | str | None, what: str) -> str:
    name = hand.name if isinstance(hand, Hand) else hand
    name = name or grasp_set.document.get("gripper")
    if name not in (ACRONYM_GRIPPER, "franka_panda"):
        shown = f"'{name}'" if name else "not named (pass hand='panda' if they are)"
        raise InputError(f"{grasp_set.source}: {what} holds Franka hand grasps; these grasps' gripper is {shown}")
    return ACRONYM_GRIPPER


def _poses(grasp_set: GraspSet, target: str, what: str) -> np.ndarray:
    poses = []
    for i, g in enumerate(grasp_set.grasps):
        pose = grasp_pose(g)
        if pose is None:
            raise InputError(f"{grasp_set.source}: grasps[{i}] has no pose: {what} ({target}) hold gripper poses")
        poses.append(pose)
    out: np.ndarray = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
    return out


def acronym_bytes(grasp_set: GraspSet, *, hand: Hand | str | None = None, directory: Path | None = None) -> bytes:
    """The grasp set as an ACRONYM HDF5 file's bytes (see :func:`write_acronym`)."""
    h5py = _h5py()
    target = str(directory) if directory is not None else "the ACRONYM file"
    gripper = _check_gripper(grasp_set, hand, "an ACRONYM file")
    poses = _poses(grasp_set, target, "ACRONYM files")
    transforms = graspy_to_acronym(poses)
    obj = grasp_set.document.get("object", {})
    widths = np.array([grasp_opening(g, ACRONYM_OPENING) for g in grasp_set.grasps], dtype=float)
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as h5:
        h5.create_dataset("grasps/transforms", data=transforms)
        names = sorted({k for g in grasp_set.grasps for k in (g.get("labels") or {})}) if grasp_set.grasps else []
        labels: dict[str, Any] = {}
        for name in names:
            values = [(g.get("labels") or {}).get(name) for g in grasp_set.grasps]
            if all(isinstance(v, (int, float)) and not isinstance(v, bool) or isinstance(v, bool) for v in values):
                labels[name] = values
        if "object_in_gripper" not in labels and grasp_set.grasps and all(isinstance(g.get("sim"), dict) for g in grasp_set.grasps):
            # graspy simulate's outcome is ACRONYM's label (held after lifting and shaking).
            labels["object_in_gripper"] = [int(bool(g["sim"].get("held"))) for g in grasp_set.grasps]
        for name, values in labels.items():
            integral = all(isinstance(v, (int, bool)) for v in values)
            h5.create_dataset(f"{ACRONYM_QUALITIES}/{name}", data=np.asarray(values, dtype=np.int64 if integral else float))
        if np.any(widths != ACRONYM_OPENING):
            h5.create_dataset(ACRONYM_WIDTH_KEY, data=widths)
        mesh = _relative_mesh(grasp_set.mesh_path(), obj.get("mesh"), directory or grasp_set.base_dir)
        if mesh is not None:
            h5.create_dataset("object/file", data=mesh, dtype=h5py.string_dtype("utf-8"))
        h5.create_dataset("object/scale", data=float(grasp_set.scale))
        for name, value in ((grasp_set.document.get("acronym") or {}).get("object") or {}).items():
            if name not in ("file", "scale") and isinstance(name, str) and "/" not in name:
                try:
                    h5.create_dataset(f"object/{name}", data=value)
                except (TypeError, ValueError):
                    continue
        h5.create_dataset("gripper/type", data=gripper, dtype=h5py.string_dtype("utf-8"))
    return buffer.getvalue()


def write_acronym(
    path: str | os.PathLike[str],
    grasp_set: GraspSet,
    *,
    hand: Hand | str | None = None,
    inputs: Sequence[str | os.PathLike[str]] = (),
) -> None:
    """Write Franka-hand grasps as an ACRONYM HDF5 file, atomically and never over one of
    `inputs` (or the grasp set's own file): ``grasps/transforms`` in ACRONYM's gripper frame
    (:func:`graspy_to_acronym`), every ``labels`` key under ``grasps/qualities/flex/``
    (``object_in_gripper`` from graspy simulate's ``sim.held`` when the grasps have no such
    label), ``object/file`` (relative to the new file), ``object/scale`` and ``gripper/type``
    ``panda``. An opening other than 0.08 m is kept in ``grasps/graspy/width``.

    Raises
    ------
    InputError : the grasps are not the panda's (`hand` names it when the file does not), a
        grasp has no pose, h5py is missing, or the file cannot be written.
    """
    from graspy.io import write_atomic

    target = Path(path)
    data = acronym_bytes(grasp_set, hand=hand, directory=target.resolve().parent)
    write_atomic(path, data, inputs=[*inputs, *_source_inputs(grasp_set)])


def _source_inputs(grasp_set: GraspSet) -> list[str]:
    return [grasp_set.source] if grasp_set.source not in ("-", "<stdin>") and os.path.exists(grasp_set.source) else []


# --- Dex-Net grasp vectors --------------------------------------------------------------------


#: Columns of a Dex-Net grasp configuration (``ParallelJawPtGrasp3D.configuration``).
DEXNET_COLUMNS = 10


def grasps_from_dexnet(rows: Any, source: str) -> list[dict[str, Any]]:
    """Dex-Net's (N, 10) grasp vectors (``[center (3), axis (3), width, approach_angle,
    jaw_width, min_width]``, as ``graspy plan --format dexnet`` writes them) as grasps: the pose
    from the centre, the closing axis and the approach angle (x = cos(angle) x0 + sin(angle) z0,
    :func:`graspy.export.dexnet_unrotated_axes`), ``width`` the opening; the rest is kept under
    ``dexnet``."""
    from graspy.export import dexnet_unrotated_axes

    try:
        a = np.asarray(rows, dtype=float)
    except (TypeError, ValueError):
        raise GraspsFileError(f"{source}: Dex-Net grasp vectors must be numbers") from None
    if a.ndim != 2 or a.shape[1] != DEXNET_COLUMNS:
        raise GraspsFileError(f"{source}: Dex-Net grasp vectors must be (N, {DEXNET_COLUMNS}), got {a.shape}")
    if not np.isfinite(a).all():
        bad = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
        raise GraspsFileError(f"{source}: row {bad} holds NaN or infinite values")
    grasps = []
    for i, row in enumerate(a):
        axis = row[3:6]
        norm = float(np.linalg.norm(axis))
        if abs(norm - 1.0) > 1e-6:
            raise GraspsFileError(f"{source}: row {i}: the closing axis must be a unit vector (length {norm:.6g})")
        axis = axis / norm
        if row[6] < 0:
            raise GraspsFileError(f"{source}: row {i}: the width must be >= 0")
        x0, z0 = dexnet_unrotated_axes(axis)
        angle = row[7]
        x = np.cos(angle) * x0 + np.sin(angle) * z0
        pose = np.eye(4)
        pose[:3, 0] = x
        pose[:3, 1] = axis
        pose[:3, 2] = np.cross(x, axis)
        pose[:3, 3] = row[0:3]
        grasps.append(
            {
                "T_object_gripper": pose.tolist(),
                "width": float(row[6]),
                "dexnet": {"approach_angle": float(angle), "jaw_width": float(row[8]), "min_width": float(row[9])},
            }
        )
    return grasps


# --- writing every format ---------------------------------------------------------------------


def format_for(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """The format `fmt` names, else the one `path`'s extension chooses (``.json``, ``.jsonl``,
    ``.npy`` GraspNet, ``.h5``/``.hdf5`` ACRONYM; Dex-Net by name only).

    Raises
    ------
    InputError : an unknown format name, or an extension that chooses none.
    """
    if fmt is not None:
        if fmt not in FORMATS:
            raise InputError(f"unknown grasps format '{fmt}' (formats: {', '.join(FORMATS)})")
        return fmt
    suffix = Path(os.fspath(path)).suffix.lower()
    try:
        return _BY_EXTENSION[suffix]
    except KeyError:
        raise InputError(
            f"{os.fspath(path)}: cannot tell the grasps format from the extension '{suffix or '(none)'}' "
            f"(.json, .jsonl, .npy, .h5, .hdf5; or name one of {', '.join(FORMATS)})"
        ) from None


def _resolved_document(grasp_set: GraspSet, directory: Path) -> dict[str, Any]:
    """The document with ``object.mesh`` relative to `directory` (where it is written)."""
    document = dict(grasp_set.document)
    obj = document.get("object")
    if isinstance(obj, dict) and obj.get("mesh"):
        document["object"] = {**obj, "mesh": _relative_mesh(grasp_set.mesh_path(), obj["mesh"], directory)}
    return document


def grasps_bytes(
    grasp_set: GraspSet,
    fmt: str,
    *,
    hand: Hand | str | None = None,
    directory: Path | None = None,
    npy: bool = True,
) -> bytes:
    """The grasp set in format `fmt` (:data:`FORMATS`), as a file's bytes. GraspNet and Dex-Net
    rows are ``.npy`` (`npy`) or the JSON record ``plan --format`` writes to text."""
    from graspy.io import dumps

    directory = directory if directory is not None else Path.cwd()
    if fmt == "json":
        return (dumps(_resolved_document(grasp_set, directory)) + "\n").encode("utf-8")
    if fmt == "jsonl":
        return "".join(dumps(g, indent=None) + "\n" for g in grasp_set.grasps).encode("utf-8")
    if fmt == "acronym":
        return acronym_bytes(grasp_set, hand=hand, directory=directory)
    if fmt in ("graspnet", "dexnet"):
        from graspy.export import export_document, to_dexnet, to_graspnet

        the_hand = hand if isinstance(hand, Hand) else load_hand(hand or grasp_set.document.get("gripper"))
        poses = _poses(grasp_set, fmt, "GraspNet rows" if fmt == "graspnet" else "Dex-Net vectors")
        document = {"grasps": [{**g, "T_object_gripper": poses[i].tolist()} for i, g in enumerate(grasp_set.grasps)]}
        rows = to_graspnet(document, the_hand) if fmt == "graspnet" else to_dexnet(document, the_hand)
        if not npy:
            return (dumps(export_document(rows, fmt)) + "\n").encode("utf-8")
        buffer = io.BytesIO()
        np.save(buffer, rows)
        return buffer.getvalue()
    raise InputError(f"unknown grasps format '{fmt}' (formats: {', '.join(FORMATS)})")


def write_grasps(
    path: str | os.PathLike[str],
    grasp_set: GraspSet,
    fmt: str | None = None,
    *,
    hand: Hand | str | None = None,
    inputs: Sequence[str | os.PathLike[str]] = (),
) -> str:
    """Write `grasp_set` to `path` in `fmt` (default: by the extension, :func:`format_for`),
    atomically, never over `inputs` or the grasp set's own file. Returns the format written.

    Raises
    ------
    InputError : an unknown format, grasps the format cannot hold (no pose; not the panda's
        for ACRONYM), or the file cannot be written.
    """
    from graspy.io import write_atomic

    name = os.fspath(path)
    chosen = format_for(name, fmt)
    target = Path(name)
    npy = not (chosen in ("graspnet", "dexnet") and target.suffix.lower() != ".npy")
    data = grasps_bytes(grasp_set, chosen, hand=hand, directory=target.resolve().parent, npy=npy)
    write_atomic(name, data, inputs=[*inputs, *_source_inputs(grasp_set)])
    return chosen


def convert(
    src: str | os.PathLike[str],
    dst: str | os.PathLike[str],
    *,
    to: str | None = None,
    hand: Hand | str | None = None,
    scale: float | None = None,
) -> GraspSet:
    """Convert a grasps file to another format: any file :func:`graspy.grasps.read_grasps`
    reads (graspy JSON or JSON Lines, GraspNet or Dex-Net ``.npy`` rows or their JSON records,
    ACRONYM ``.h5``) to `dst` in format `to` (default: by `dst`'s extension; ``dexnet`` by name).
    `hand` names the gripper where the source does not (GraspNet and Dex-Net rows carry none;
    ACRONYM needs ``panda``); `scale` sets ``object.scale``. Written atomically; never over
    `src`. Returns the grasp set read (with `hand` and `scale` applied).

    Raises
    ------
    GraspsFileError : `src` is unreadable or malformed (one line naming it).
    InputError : `dst` is `src`, an unknown format, grasps the format cannot hold, an
        unwritable `dst`.
    """
    from graspy.grasps import read_grasps
    from graspy.io import same_file

    source, target = os.fspath(src), os.fspath(dst)
    if source != "-" and os.path.exists(source) and os.path.exists(target) and same_file(source, target):
        raise InputError(f"{target}: refusing to overwrite the input file")
    chosen = format_for(target, to)  # before reading: a bad name costs nothing
    grasp_set = read_grasps(source)
    if hand is not None:
        grasp_set.document["gripper"] = hand.name if isinstance(hand, Hand) else str(hand)
    if scale is not None:
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) or scale <= 0:
            raise InputError(f"a mesh scale must be a finite number above 0, got {scale!r}")
        grasp_set.document["object"] = {**grasp_set.document.get("object", {}), "scale": float(scale)}
    write_grasps(target, grasp_set, chosen, hand=hand, inputs=[source] if source != "-" else [])
    return grasp_set


__all__ = [
    "ACRONYM_OPENING",
    "ACRONYM_TCP_OFFSET",
    "ACRONYM_TO_GRASPY",
    "DEXNET_COLUMNS",
    "FORMATS",
    "acronym_to_graspy",
    "convert",
    "format_for",
    "grasps_from_acronym",
    "grasps_from_dexnet",
    "graspy_to_acronym",
    "read_acronym",
    "write_acronym",
    "write_grasps",
]
