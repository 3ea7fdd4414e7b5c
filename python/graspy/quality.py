"""Grasp wrench-space quality: force closure, the Ferrari-Canny epsilon (L1 and L-infinity) and
the 6-D hull volume, for whole batches of grasps at once.

The contact model and every metric live in the Rust core (``rust/graspy-core/src/quality``);
see ``docs/quality.md`` for the definitions. Wrenches are ``w = [f ; (p - c) x f / r]`` with
``c`` the torque origin (the centre of mass) and ``r`` the torque radius, so epsilon is
dimensionless and does not change with units.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from graspy import _core
from graspy.mesh import Mesh

# numpy is imported where it is used: `graspy plan --json` never needs it (about 60 ms of its start).
if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

#: Coulomb friction coefficient used when none is given (the core's).
DEFAULT_MU = float(_core.core_defaults()["mu"])
#: Edges of the linearised friction cone (the core's).
DEFAULT_CONE_EDGES = int(_core.core_defaults()["cone_edges"])


@dataclass(frozen=True)
class QualityArrays:
    """Metrics of N grasps, one array entry per grasp."""

    #: Rank of each grasp's 6 x M wrench matrix.
    rank: npt.NDArray[np.uint8]
    #: The origin is strictly inside the grasp wrench space.
    force_closure: npt.NDArray[np.bool_]
    #: L1 Ferrari-Canny epsilon (0 without force closure).
    epsilon: npt.NDArray[np.float64]
    #: 6-D volume of the L1 grasp wrench space (0 when rank < 6; NaN with ``volume=False``).
    volume: npt.NDArray[np.float64]
    #: L-infinity epsilon; NaN unless requested with ``linf=True``.
    epsilon_linf: npt.NDArray[np.float64]
    #: Seed 004's OWS-in-GWS factor; NaN unless an object wrench space ``ows`` was given.
    simox_quality: npt.NDArray[np.float64]


def _as_grasps(name: str, array: npt.ArrayLike) -> npt.NDArray[np.float64]:
    import numpy as np

    a = np.asarray(array, dtype=np.float64)
    if a.ndim == 2:
        a = a[None, :, :]
    if a.ndim != 3 or a.shape[2] != 3:
        raise _core.InputError(f"{name} must have shape (grasps, contacts, 3) or (contacts, 3), got {a.shape}")
    return a


def torque_radius(mesh: Mesh, center: npt.ArrayLike) -> float:
    """GraspIt!'s default torque radius: the largest distance from `center` to a mesh vertex."""
    import numpy as np

    return float(_core.torque_radius(mesh._core, [float(x) for x in np.asarray(center, dtype=float)]))


def evaluate(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    center: npt.ArrayLike,
    torque_radius: float,
    mu: float | npt.ArrayLike = DEFAULT_MU,
    cone_edges: int = DEFAULT_CONE_EDGES,
    torsion: float = 0.0,
    tangents: npt.ArrayLike | None = None,
    linf: bool = False,
    volume: bool = True,
    ows: npt.ArrayLike | None = None,
    contact_torsion: npt.ArrayLike | None = None,
) -> QualityArrays:
    """Quality of N grasps with C contacts each, in parallel in Rust.

    Parameters
    ----------
    contacts : (N, C, 3) float, metres, object frame (or (C, 3) for one grasp).
    normals : (N, C, 3) float, inward normals (normalised here).
    center : (3,) torque origin, normally the object's centre of mass.
    torque_radius : r, metres: torques are divided by it.
    mu : friction coefficient, one value or (N, C).
    cone_edges : k, edges of the friction pyramid.
    torsion : soft-finger torsion gamma in metres (0: hard contacts).
    tangents : (N, C, 3) first pyramid edge directions; graspy's deterministic tangent if None.
    linf : also compute the L-infinity epsilon.
    volume : compute the 6-D volume (needs the whole hull). With ``volume=False`` epsilon and
        force closure come from an expanding polytope near the origin, about three times
        faster, and ``volume`` is NaN.
    ows : (M, 6) object wrench space (:func:`object_wrench_space`): adds ``simox_quality``, the
        largest factor q with q * OWS inside the grasp wrench space (seed 004 section 2.1.2).
    contact_torsion : (N, C) torsion gamma per contact, m, overriding ``torsion`` (a finger's
        edge contact resists none: see docs/quality.md).
    """
    import numpy as np

    points = _as_grasps("contacts", contacts)
    n = _as_grasps("normals", normals)
    if n.shape != points.shape:
        raise _core.InputError(f"normals {n.shape} must match contacts {points.shape}")
    grasps, per_grasp, _ = points.shape
    t = None
    if tangents is not None:
        t = _as_grasps("tangents", tangents)
        if t.shape != points.shape:
            raise _core.InputError(f"tangents {t.shape} must match contacts {points.shape}")
        t = np.ascontiguousarray(t.reshape(-1, 3))
    m = np.asarray(mu, dtype=np.float64).reshape(-1)
    if m.size not in (1, grasps * per_grasp):
        raise _core.InputError(f"mu must be one value or one per contact ({grasps * per_grasp}), got {m.size}")
    c = np.asarray(center, dtype=np.float64).reshape(-1)
    if c.shape != (3,):
        raise _core.InputError(f"center must be three numbers, got shape {c.shape}")
    out = _core.quality_batch(
        np.ascontiguousarray(points.reshape(-1, 3)),
        np.ascontiguousarray(n.reshape(-1, 3)),
        np.ascontiguousarray(m),
        per_grasp,
        [float(x) for x in c],
        float(torque_radius),
        int(cone_edges),
        float(torsion),
        t,
        bool(linf),
        bool(volume),
        None if ows is None else np.ascontiguousarray(np.asarray(ows, dtype=np.float64)),
        None if contact_torsion is None else np.ascontiguousarray(np.asarray(contact_torsion, dtype=np.float64).reshape(-1)),
    )
    return QualityArrays(
        rank=out["rank"],
        force_closure=out["force_closure"],
        epsilon=out["epsilon"],
        volume=out["volume"],
        epsilon_linf=out["epsilon_linf"],
        simox_quality=out["simox_quality"],
    )


def primitive_wrenches(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    center: npt.ArrayLike,
    torque_radius: float,
    mu: float | npt.ArrayLike = DEFAULT_MU,
    cone_edges: int = DEFAULT_CONE_EDGES,
    torsion: float = 0.0,
    tangents: npt.ArrayLike | None = None,
) -> npt.NDArray[np.float64]:
    """The primitive wrenches of one grasp: (C * k, 6), or (C * 2k, 6) with torsion."""
    import numpy as np

    points = np.ascontiguousarray(np.asarray(contacts, dtype=np.float64).reshape(-1, 3))
    n = np.ascontiguousarray(np.asarray(normals, dtype=np.float64).reshape(-1, 3))
    t = None if tangents is None else np.ascontiguousarray(np.asarray(tangents, dtype=np.float64).reshape(-1, 3))
    m = np.ascontiguousarray(np.asarray(mu, dtype=np.float64).reshape(-1))
    c = [float(x) for x in np.asarray(center, dtype=np.float64).reshape(3)]
    return _core.primitive_wrenches(points, n, m, c, float(torque_radius), int(cone_edges), float(torsion), t)


def object_wrench_space(
    mesh: Mesh,
    *,
    center: npt.ArrayLike,
    torque_radius: float,
    mu: float = DEFAULT_MU,
    cone_edges: int = DEFAULT_CONE_EDGES,
    samples: int = 300,
    seed: int = 0,
) -> npt.NDArray[np.float64]:
    """Seed 004's object wrench space: the pyramid-edge wrenches (same mu, k and torque model as
    grasp contacts) of ``samples`` surface points drawn by area with ``seed``: (samples * k, 6)."""
    import numpy as np

    c = [float(x) for x in np.asarray(center, dtype=np.float64).reshape(3)]
    return _core.object_wrench_space(mesh._core, c, float(torque_radius), float(mu), int(cone_edges), int(samples), int(seed))
