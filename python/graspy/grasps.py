"""The grasps file: what ``graspy plan`` writes and ``graspy score`` reads.

A JSON document ``{"schema": "graspy.grasps", "schema_version": 2, "object": {...},
"grasps": [...]}`` or JSON Lines with one grasp per line. A grasp needs only ``contacts``
(metres, object frame) or a gripper ``pose``; every other key is passed through unchanged. The
JSON Schema is ``python/graspy/schemas/grasps.schema.json`` (documented in ``docs/grasps.md``).
"""

from __future__ import annotations

import itertools
import json
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from graspy.errors import GraspsFileError, GraspsFileNotFoundError, GraspsFilePermissionError

if TYPE_CHECKING:
    from graspy.mesh import Mesh, Units

SCHEMA_NAME = "graspy.grasps"
SCHEMA_VERSION = 2


@lru_cache(maxsize=1)
def schema() -> dict[str, Any]:
    """The grasps JSON Schema."""
    from importlib import resources  # here: importing it costs a few ms of every command's start

    text = resources.files("graspy").joinpath("schemas/grasps.schema.json").read_text(encoding="utf-8")
    loaded: dict[str, Any] = json.loads(text)
    return loaded


@dataclass
class GraspSet:
    """A parsed grasps file."""

    document: dict[str, Any]
    #: Where it came from (a path or ``<stdin>``), for messages.
    source: str
    #: Directory that relative paths inside it (``object.mesh``) are resolved against.
    base_dir: Path = field(default_factory=Path.cwd)
    #: ``json`` for a document, ``jsonl`` for one grasp per line; ``graspnet``, ``dexnet`` or
    #: ``acronym`` for other tools' files (graspy.datasets).
    format: str = "json"

    @property
    def grasps(self) -> list[dict[str, Any]]:
        grasps: list[dict[str, Any]] = self.document["grasps"]
        return grasps

    def mesh_path(self) -> Path | None:
        mesh = self.document.get("object", {}).get("mesh")
        if not mesh:
            return None
        path = Path(mesh)
        return path if path.is_absolute() else self.base_dir / path

    @property
    def scale(self) -> float:
        """``object.scale``: the factor the mesh file's coordinates are multiplied by to give the
        object the grasps are on (ACRONYM's ``object/scale``), 1 when absent."""
        value = self.document.get("object", {}).get("scale", 1.0)
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else 1.0


def object_mesh(grasp_set: GraspSet, mesh: Mesh) -> Mesh:
    """The object the grasps are on: `mesh` scaled by the document's ``object.scale`` when the
    mesh is the document's own ``object.mesh`` file loaded without a scale of its own
    (``load_mesh(..., scale=None)``); otherwise `mesh` as it is (a mesh given in its place, or
    loaded with an explicit ``scale``, is taken as the object)."""
    from graspy.io import same_file

    factor = grasp_set.scale
    path = grasp_set.mesh_path()
    if factor == 1.0 or mesh.scale is not None or path is None or not path.exists():
        return mesh
    source = Path(mesh.source)
    if not source.exists() or not same_file(source, path):
        return mesh
    return mesh.scaled(factor)


def load_object_mesh(
    grasp_set: GraspSet,
    path: str | os.PathLike[str] | None = None,
    *,
    units: Units | None = None,
    scale: float | None = None,
) -> Mesh | None:
    """The mesh the grasps are on: `path` (else the document's ``object.mesh``, None when it has
    none) in `units` (else the document's ``object.units``), scaled by `scale` (else, for the
    document's own mesh, its ``object.scale``)."""
    from graspy.mesh import load_mesh

    source = path if path is not None else grasp_set.mesh_path()
    if source is None:
        return None
    if units is None and path is None:
        units = grasp_set.document.get("object", {}).get("units")
    mesh = load_mesh(source, units=units, scale=scale)
    return mesh if scale is not None else object_mesh(grasp_set, mesh)


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not valid JSON (use null)")


def parse_grasps(text: str, source: str, base_dir: Path | None = None) -> GraspSet:
    """Parses and validates a grasps document or JSON Lines text."""
    base = base_dir if base_dir is not None else Path.cwd()
    if not text.strip():
        raise GraspsFileError(f"{source}: the grasps file is empty")
    fmt = "json"
    checked: str | None = text
    shape = "document"
    try:
        data: Any = json.loads(text, parse_constant=_reject_constant)
    except ValueError as first_error:
        # JSON Lines: one grasp object per line.
        grasps = []
        lines = []
        for number, line in enumerate(text.splitlines(), start=1):
            if not line.strip():
                continue
            try:
                item = json.loads(line, parse_constant=_reject_constant)
            except ValueError as e:
                if number == 1:
                    raise GraspsFileError(f"{source}: not valid JSON: {first_error}") from None
                raise GraspsFileError(f"{source}: line {number}: not valid JSON: {e}") from None
            if not isinstance(item, dict):
                raise GraspsFileError(f"{source}: line {number}: each line must be one grasp object") from None
            grasps.append(item)
            lines.append(line)
        data = {"grasps": grasps}
        fmt = "jsonl"
        checked, shape = "[" + ",".join(lines) + "]", "grasps"
    if isinstance(data, list):
        data = {"grasps": data}
        shape = "grasps"
    if isinstance(data, dict) and "grasps" not in data and data.get("format") in ("graspnet", "dexnet") and "rows" in data:
        # The JSON record `graspy plan --format graspnet|dexnet` writes to text.
        fmt = data["format"]
        data = {"grasps": _rows_as_grasps(data["rows"], fmt, source)}
        checked = None
    if not isinstance(data, dict):
        raise GraspsFileError(f"{source}: expected a grasps document (an object with 'grasps') or a list of grasps")
    if "grasps" not in data and ("contacts" in data or "pose" in data or "T_object_gripper" in data):
        data = {"grasps": [data]}
        fmt = "jsonl"
        shape = "grasp"
    _validate(data, source, text=checked, shape=shape)
    return GraspSet(document=data, source=source, base_dir=base, format=fmt)


def _validate(data: dict[str, Any], source: str, first_index: int = 0, *, text: str | None = None, shape: str = "document") -> None:
    """Checks a grasps document against the format, in the core (``graspy_core::grasps_file``:
    the schema's rules and the checks a schema cannot state, in parallel over the grasps).
    `text` is the JSON the document was parsed from (`shape` "document", "grasps" for a list of
    grasps, "grasp" for one), when it was parsed from text unchanged; else `data` is written
    out for the check. `first_index`: the index in the whole file of the first grasp (a batch
    of JSON Lines), for the messages."""
    from graspy import _core

    if text is None:
        try:
            text = json.dumps(data, allow_nan=False)
        except ValueError:
            raise GraspsFileError(f"{source}: a number is out of the float range") from None
        shape = "document"
    problem = _core.validate_grasps(text, shape, first_index)
    if problem is not None:
        raise GraspsFileError(f"{source}: {problem}")


#: Grasps per batch of a JSON Lines file read by :func:`read_grasps_streaming`.
BATCH_SIZE = 10_000


@dataclass
class GraspLines:
    """A JSON Lines grasps file read batch by batch (:func:`read_grasps_streaming`): each batch
    parsed and validated as :func:`parse_grasps` does the whole file (the messages name the
    line and the grasp's index in the whole file), so that memory does not grow with the file."""

    source: str
    base_dir: Path
    #: The first batch, already read and validated.
    first: list[dict[str, Any]]
    handle: Any
    batch_size: int = BATCH_SIZE
    #: Lines read so far (blank ones included) and grasps read so far.
    line_number: int = 0
    grasp_count: int = 0

    def header(self) -> GraspSet:
        """The file as a GraspSet holding only its first batch (JSON Lines carry no header: what
        score reads from a document's top level, it reads from the first grasp)."""
        return GraspSet(document={"grasps": self.first}, source=self.source, base_dir=self.base_dir, format="jsonl")

    def batches(self) -> Any:
        """The batches in order, the first included; closes the file at the end."""
        try:
            first, self.first = self.first, []
            yield first
            # Emptied in place, the header's view of it too: memory holds one batch, not two.
            first.clear()
            while True:
                batch = self._read_batch()
                if not batch:
                    return
                yield batch
        finally:
            self.close()

    def close(self) -> None:
        if self.handle is not None and self.handle is not _stdin():
            self.handle.close()
        self.handle = None

    def _read_batch(self) -> list[dict[str, Any]]:
        items: list[dict[str, Any]] = []
        lines: list[str] = []
        first_index = self.grasp_count
        for line in self.handle:
            self.line_number += 1
            if not line.strip():
                continue
            try:
                item = json.loads(line, parse_constant=_reject_constant)
            except ValueError as e:
                raise GraspsFileError(f"{self.source}: line {self.line_number}: not valid JSON: {e}") from None
            if not isinstance(item, dict):
                raise GraspsFileError(f"{self.source}: line {self.line_number}: each line must be one grasp object") from None
            items.append(item)
            lines.append(line)
            if len(items) == self.batch_size:
                break
        if items:
            _validate({"grasps": items}, self.source, first_index, text="[" + ",".join(lines) + "]", shape="grasps")
            self.grasp_count += len(items)
        return items


def _stdin() -> Any:
    import sys

    return sys.stdin


def read_grasps_streaming(path: str | os.PathLike[str], batch_size: int = BATCH_SIZE) -> GraspSet | GraspLines:
    """:func:`read_grasps`, except that a JSON Lines file (or standard input) of more than
    `batch_size` grasps whose first line is a grasp comes back as :class:`GraspLines`, to be
    read batch by batch. Everything else (documents, smaller files, other formats) is read
    whole, as :func:`read_grasps` reads it."""
    name = os.fspath(path)
    if name.lower().endswith((".h5", ".hdf5", ".npy")):
        return read_grasps(name)
    if name == "-":
        handle, source, base = _stdin(), "<stdin>", Path.cwd()
    else:
        try:
            handle = open(name, encoding="utf-8")  # noqa: SIM115 (GraspLines closes it)
        except OSError:
            return read_grasps(name)  # its messages
        source, base = name, Path(name).resolve().parent
    head: list[str] = []
    item_lines: list[str] = []
    try:
        items: list[dict[str, Any]] = []
        for line in handle:
            head.append(line)
            if not line.strip():
                continue
            try:
                item = json.loads(line, parse_constant=_reject_constant)
            except ValueError:
                break
            if not isinstance(item, dict):
                break
            items.append(item)
            item_lines.append(line)
            if len(items) > batch_size:
                break
    except UnicodeDecodeError:
        if handle is not _stdin():
            handle.close()
        return read_grasps(name)
    if len(items) <= batch_size:
        # A small file, or not JSON Lines of grasps: parsed whole, with parse_grasps's messages.
        if handle is _stdin():
            return parse_grasps("".join(head) + handle.read(), source)
        handle.close()
        return read_grasps(name)
    # One line too many was read: it starts the second batch.
    items.pop()
    item_lines.pop()
    lines = GraspLines(source=source, base_dir=base, first=items, handle=None, batch_size=batch_size)
    lines.line_number = len(head) - 1
    _validate({"grasps": items}, source, text="[" + ",".join(item_lines) + "]", shape="grasps")
    lines.grasp_count = len(items)
    lines.handle = _Rest(itertools.chain([head[-1]], handle), handle)
    return lines


class _Rest:
    """Lines still to read: the one read ahead, then the file's."""

    def __init__(self, lines: Any, handle: Any) -> None:
        self._lines, self._handle = lines, handle

    def __iter__(self) -> Any:
        return self._lines

    def close(self) -> None:
        if self._handle is not _stdin():
            self._handle.close()


def has_posed_grasps(path: str | os.PathLike[str]) -> bool:
    """Whether some line of a JSON Lines file is a grasp score closes from its pose (a ``pose``
    or ``T_object_gripper``, unless it is one of plan --planar's grasps with contacts), read
    line by line. Lines that are not valid JSON are skipped (reading them reports them)."""
    with open(path, "rb") as handle:
        for line in handle:
            if b'"pose"' not in line and b'"T_object_gripper"' not in line:
                continue
            try:
                g = json.loads(line)
            except ValueError:
                continue
            if isinstance(g, dict) and grasp_pose(g) is not None and not ("planar" in g and "contacts" in g):
                return True
    return False


def grasp_pose(grasp: dict[str, Any]) -> list[list[float]] | None:
    """A grasp's ``T_object_gripper`` (``pose`` or its synonym ``T_object_gripper``), or None."""
    pose = grasp.get("pose", grasp.get("T_object_gripper"))
    return pose if isinstance(pose, list) else None


def grasp_opening(grasp: dict[str, Any], default: float) -> float:
    """How wide the hand is open when it arrives at the grasp's pose, before closing, m.

    ``opening`` when the grasp has it (graspy plan's files of schema version 1 wrote the
    contacts' span in ``width``), else ``width`` (GraspNet's and ACRONYM's meaning, and graspy's
    from schema version 2 on), else `default` (the hand's ``max_opening``)."""
    for key in ("opening", "width"):
        value = grasp.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
    return float(default)


#: Columns of a GraspNet grasp row (graspnetAPI ``GraspGroup``, ``GRASP_ARRAY_LEN = 17``).
GRASPNET_COLUMNS = 17


def grasps_from_graspnet(rows: Any, source: str) -> list[dict[str, Any]]:
    """GraspNet's (N, 17) grasp array as grasps: ``[score, width, height, depth, R (9, row-major),
    t (3), object_id]``. GraspNet's gripper frame is graspy's (x approach, y closing, origin
    between the fingers), so R and t give ``pose`` directly; the other columns are kept under
    ``graspnet``."""
    import numpy as np

    a = np.asarray(rows, dtype=float)
    if a.ndim != 2 or a.shape[1] != GRASPNET_COLUMNS:
        raise GraspsFileError(f"{source}: a GraspNet grasp array must be (N, {GRASPNET_COLUMNS}), got {a.shape}")
    if not np.isfinite(a).all():
        raise GraspsFileError(f"{source}: the grasp array holds NaN or infinite values")
    grasps = []
    for row in a:
        pose = np.eye(4)
        pose[:3, :3] = row[4:13].reshape(3, 3)
        pose[:3, 3] = row[13:16]
        grasps.append(
            {
                "pose": pose.tolist(),
                "width": float(row[1]),
                "graspnet": {"score": float(row[0]), "height": float(row[2]), "depth": float(row[3]), "object_id": int(row[16])},
            }
        )
    return grasps


def _rows_as_grasps(rows: Any, fmt: str, source: str) -> list[dict[str, Any]]:
    """GraspNet (N, 17) or Dex-Net (N, 10) rows as grasps."""
    if fmt == "dexnet":
        from graspy.datasets import grasps_from_dexnet

        return grasps_from_dexnet(rows, source)
    try:
        return grasps_from_graspnet(rows, source)
    except (TypeError, ValueError):
        raise GraspsFileError(f"{source}: GraspNet rows must be numbers") from None


def read_grasps_bytes(name: str) -> bytes:
    """A binary grasps file's bytes (.npy, .h5), with the grasps file's one-line errors: a
    missing file's is also a FileNotFoundError, an unreadable one's a PermissionError."""
    from graspy.io import read_regular_file

    try:
        return read_regular_file(name)
    except FileNotFoundError:
        raise GraspsFileNotFoundError(f"{name}: cannot read file: no such file") from None
    except PermissionError:
        raise GraspsFilePermissionError(f"{name}: cannot read file: permission denied") from None
    except OSError as error:
        raise GraspsFileError(f"{name}: cannot read file: {error.strerror or error}") from None


def read_grasps(path: str | os.PathLike[str]) -> GraspSet:
    """Reads a grasps file (``-`` for standard input): a graspy JSON document or JSON Lines; a
    ``.npy`` array of GraspNet rows (N x 17) or Dex-Net grasp vectors (N x 10), or the JSON
    record ``plan --format graspnet|dexnet`` writes; an ACRONYM/GraspGen ``.h5``/``.hdf5`` file
    (:func:`graspy.datasets.read_acronym`, needs h5py)."""
    name = os.fspath(path)
    lower = name.lower()
    if lower.endswith((".h5", ".hdf5")):
        from graspy.datasets import read_acronym

        return read_acronym(name)
    if lower.endswith(".npy"):
        import io

        import numpy as np

        data = read_grasps_bytes(name)
        try:
            rows = np.load(io.BytesIO(data), allow_pickle=False)
        except (OSError, ValueError, EOFError) as error:
            raise GraspsFileError(f"{name}: not a valid .npy grasp array: {error}") from None
        fmt = "dexnet" if getattr(rows, "ndim", 0) == 2 and rows.shape[1] == 10 else "graspnet"
        document = {"grasps": _rows_as_grasps(rows, fmt, name)}
        grasp_set = parse_grasps(json.dumps(document), name, base_dir=Path(name).resolve().parent)
        grasp_set.format = fmt
        return grasp_set
    if name == "-":
        import sys

        return parse_grasps(sys.stdin.read(), "<stdin>")
    p = Path(name)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise GraspsFileNotFoundError(f"{name}: cannot read file: no such file") from None
    except PermissionError:
        raise GraspsFilePermissionError(f"{name}: cannot read file: permission denied") from None
    except IsADirectoryError:
        raise GraspsFileError(f"{name}: cannot read file: is a directory") from None
    except UnicodeDecodeError:
        raise GraspsFileError(f"{name}: not valid JSON: the file is not UTF-8 text") from None
    except OSError as e:
        raise GraspsFileError(f"{name}: cannot read file: {e.strerror}") from None
    return parse_grasps(text, name, base_dir=p.resolve().parent)


def new_document(grasps: list[dict[str, Any]], obj: dict[str, Any] | None = None, **extra: Any) -> dict[str, Any]:
    """A grasps document in the current schema."""
    doc: dict[str, Any] = {"schema": SCHEMA_NAME, "schema_version": SCHEMA_VERSION, "units": "m", "frame": "object"}
    if obj:
        doc["object"] = obj
    doc.update(extra)
    doc["grasps"] = grasps
    return doc
