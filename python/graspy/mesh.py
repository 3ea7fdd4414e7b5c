"""Loading meshes: OBJ, STL and PLY, cleaned and consistently oriented, in metres."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, cast

from graspy import _core

# numpy is imported where it is used: `graspy plan --json` never needs it (about 60 ms of its start).
if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

Units = Literal["m", "cm", "mm"]


@dataclass(frozen=True)
class MeshWarning:
    """A non-fatal finding about an input, e.g. ``open_mesh`` or ``probably_not_metres``."""

    code: str
    message: str


@dataclass(frozen=True)
class MeshReport:
    """What cleaning found and did (see ``docs/mesh.md``)."""

    input_vertices: int
    input_faces: int
    vertices: int
    faces: int
    polygons_triangulated: int
    merged_vertices: int
    unreferenced_vertices: int
    degenerate_faces: int
    duplicate_faces: int
    cancelled_face_pairs: int
    boundary_edges: int
    non_manifold_edges: int
    bodies: int
    watertight: bool
    closed: bool
    overlapping_bodies: bool
    input_winding_consistent: bool
    flipped_faces: int
    orientation_conflicts: int
    weld_tolerance: float


class Mesh:
    """A cleaned triangle mesh in metres.

    Build one with :func:`load_mesh` or :meth:`Mesh.from_arrays`. Vertices are ``(n, 3)``
    float64 in metres; faces are ``(m, 3)`` uint32, wound counter-clockwise seen from outside.
    """

    def __init__(self, core: _core.Mesh, units: Units | None, scale: float | None = None) -> None:
        self._core = core
        self.units: Units | None = units
        #: The factor the file's coordinates were multiplied by (after `units`), or None when
        #: none was asked for (see :meth:`scaled`; a grasps file's ``object.scale`` then applies).
        self.scale: float | None = scale
        self.report = MeshReport(**core.report())
        self.warnings: list[MeshWarning] = [MeshWarning(**w) for w in core.warnings()]

    @classmethod
    def from_arrays(
        cls,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        *,
        name: str = "<arrays>",
        units: Units | None = None,
        weld_tolerance: float | None = None,
    ) -> Mesh:
        """Clean a mesh given as vertex ``(n, 3)`` and face ``(m, 3)`` arrays."""
        import numpy as np

        v = cast("npt.NDArray[np.float64]", _numeric_array(vertices, np.float64, name, "vertices"))
        f = cast("npt.NDArray[np.int64]", _numeric_array(faces, np.int64, name, "faces"))
        if v.ndim != 2 or f.ndim != 2:
            raise _core.InputError("vertices and faces must be 2-D arrays of shape (n, 3) and (m, 3)")
        return cls(_core.Mesh.from_arrays(v, f, name, units, weld_tolerance), units)

    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """Vertex positions, ``(n, 3)`` float64, metres."""
        return self._core.vertices

    @property
    def faces(self) -> npt.NDArray[np.uint32]:
        """Triangles, ``(m, 3)`` uint32 vertex indices."""
        return self._core.faces

    @property
    def face_labels(self) -> npt.NDArray[np.uint32]:
        """One label per face, ``(m,)`` uint32, parallel to :attr:`faces`: for OBJ files the
        group or object (``g``/``o``) and material (``usemtl``) the face came from, numbered 0, 1,
        ... in order of first appearance in the file; 0 for every face of STL, PLY and array
        meshes. The stereo detector counts edges between faces of different labels as contours."""
        return self._core.face_labels

    @property
    def source(self) -> str:
        """The file (or name) the mesh came from."""
        return self._core.source

    @property
    def watertight(self) -> bool:
        """Every edge has exactly two faces, consistently oriented."""
        return self.report.watertight

    def scaled(self, factor: float) -> Mesh:
        """This mesh with every vertex multiplied by `factor` (> 0) about the origin of its
        frame, cleaned again (ACRONYM's ``object/scale``: the mesh file's coordinates times the
        scale are the object the grasps are on). :attr:`scale` records the product of the
        factors; face labels are not kept.

        Raises
        ------
        InputError : `factor` is not a finite number above 0.
        """
        import math

        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not math.isfinite(factor) or factor <= 0:
            raise _core.InputError(f"{self.source}: a mesh scale must be a finite number above 0, got {factor!r}")
        # The vertices are metres already: no units for the core to convert again.
        core = _core.Mesh.from_arrays(self.vertices * float(factor), self.faces.astype("int64"), self.source, None, None)
        return Mesh(core, self.units, float(factor) * (self.scale if self.scale is not None else 1.0))

    def __repr__(self) -> str:
        return f"<graspy.Mesh {self.report.vertices} vertices, {self.report.faces} faces from {self.source}>"


def _numeric_array(values: npt.ArrayLike, dtype: type, name: str, what: str) -> npt.NDArray[np.generic]:
    """`values` as a contiguous array of `dtype`, refused with one line (no numpy warning)
    when they are not real numbers, or, for integer arrays, not whole numbers."""
    import numpy as np

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a complex or out-of-range cast is an error, not a note
            given = np.asarray(values)
            if given.dtype.kind not in "biuf":
                raise TypeError(f"dtype {given.dtype}")
            if np.dtype(dtype).kind == "i" and given.dtype.kind == "f":
                if not np.all(np.isfinite(given)) or not np.all(given == np.round(given)):
                    raise ValueError("not whole numbers")
                if given.size and (given.min() < 0 or given.max() > np.iinfo(np.uint32).max):
                    raise ValueError("an index out of range")
            return np.ascontiguousarray(given, dtype=dtype)
    except (TypeError, ValueError, OverflowError, Warning) as error:
        raise _core.InputError(
            f"{name}: {what} must be an array of real numbers{' (indices)' if np.dtype(dtype).kind == 'i' else ''}: {error}"
        ) from None


def load_mesh(
    path: str | os.PathLike[str],
    *,
    units: Units | None = None,
    weld_tolerance: float | None = None,
    scale: float | None = None,
) -> Mesh:
    """Read an OBJ, STL or PLY file.

    Parameters
    ----------
    path : path of the mesh file.
    units : units the file is written in; ``None`` reads metres and warns
        (``probably_not_metres``) when the largest extent exceeds 5.
    weld_tolerance : vertices closer than this fraction of the bounding-box diagonal are
        welded (default 1e-6).
    scale : multiply the coordinates (after `units`) by this factor, > 0 (ACRONYM's
        ``object/scale``); ``None``: none (and a grasps file's ``object.scale`` applies when
        the mesh is that file's, see :func:`graspy.grasps.object_mesh`).

    Raises
    ------
    MeshError : missing, empty, malformed or unusable file.
    InputError : `scale` is not a finite number above 0.
    """
    mesh = Mesh(_core.Mesh.load(os.fspath(path), units, weld_tolerance), units)
    return mesh if scale is None else mesh.scaled(scale)
