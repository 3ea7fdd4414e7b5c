"""``graspy analyze``: mass properties, principal axes and extents, the seed 000 CIP shape code
and grip recommendation, and the seed 004 support-surface properties and flat-object strategy.

All computation happens in the Rust core; this module is the typed Python face of its record
(schema ``graspy.analysis``, version 1, documented in ``docs/analyze.md``).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from graspy import _core
from graspy.defaults import DEFAULT_DENSITY as DEFAULT_DENSITY
from graspy.defaults import DEFAULT_NON_CONVEXITY_THRESHOLD as DEFAULT_NON_CONVEXITY_THRESHOLD
from graspy.defaults import DEFAULT_SOS_KS as DEFAULT_SOS_KS
from graspy.hands import Hand, load_hand
from graspy.mesh import Mesh, MeshReport, MeshWarning

# numpy is imported where it is used: `graspy plan --json` never needs it (about 60 ms of its start).
if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

ShapeClass = Literal["flat", "elongated", "neutral", "round"]
Strategy = Literal["alpha", "beta", "gamma", "classical"]


@dataclass(frozen=True)
class Inhibition:
    """Inhibition terms of one CIP response (seed 000 eqs. 6.1-6.3 / 6.6-6.8)."""

    symmetry: float
    proportion: float
    graspability: float


@dataclass(frozen=True)
class CipResponses:
    """SOS (eq. 6.5) and AOS (eq. 6.10) responses with their terms."""

    sos: float
    aos: float
    sos_terms: Inhibition
    aos_terms: Inhibition
    hand_size: float
    sos_ks: float


@dataclass(frozen=True)
class ViaPosture:
    """Seed 000 section 6.2.4.1: the palm waits this far back along the approach."""

    distance: float
    position: npt.NDArray[np.float64]


@dataclass(frozen=True)
class Grip:
    """Seed 000 section 6.2.3's grip recommendation for the object as it rests."""

    kind: Literal["opposition", "tripod"]
    rule: str
    opposition_axis: npt.NDArray[np.float64]
    approach: npt.NDArray[np.float64]
    approach_from: Literal["above", "side"]
    width: float
    fits_hand: bool
    opening_angle: float
    diameter: float
    hand_can_execute: bool
    via_posture: ViaPosture


@dataclass(frozen=True)
class Support:
    """Seed 004 section 4.1 properties on the support plane, and the section 4.3 strategy."""

    normal: npt.NDArray[np.float64]
    plane_offset: float
    height: float
    spread: float
    footprint_length: float
    flat: bool
    two_dimensional: bool
    directly_graspable: bool
    non_convexity: float
    non_convex_with_surface: bool
    top_reachable: bool
    deformable: bool
    deformation_allowed: bool
    strategy: Strategy
    reason: str
    eps1: float
    eps2: float
    hand_spread: float
    non_convexity_threshold: float


@dataclass(frozen=True)
class Analysis:
    """Everything ``graspy analyze`` reports about one mesh (SI units)."""

    source: str
    hand: str
    volume: float
    mass: float
    density: float
    center_of_mass: npt.NDArray[np.float64]
    inertia: npt.NDArray[np.float64]
    principal_axes: npt.NDArray[np.float64]
    principal_moments: npt.NDArray[np.float64]
    extents: npt.NDArray[np.float64]
    box_center: npt.NDArray[np.float64]
    watertight: bool
    mass_source: Literal["mesh", "convex_hull"]
    sos: float
    aos: float
    cip: CipResponses
    box_fill: float
    shape_class: ShapeClass
    grip: Grip
    support: Support
    mesh: MeshReport
    warnings: list[MeshWarning]
    _record: dict[str, Any]

    @classmethod
    def _from_record(cls, record: dict[str, Any]) -> Analysis:
        import numpy as np

        r = copy.deepcopy(record)
        arr = np.asarray
        grip = r["grip"]
        cip = r["cip"]
        support = r["support"]
        return cls(
            source=r["source"],
            hand=r["hand"],
            volume=r["volume"],
            mass=r["mass"],
            density=r["density"],
            center_of_mass=arr(r["center_of_mass"], dtype=float),
            inertia=arr(r["inertia"], dtype=float),
            principal_axes=arr(r["principal_axes"], dtype=float),
            principal_moments=arr(r["principal_moments"], dtype=float),
            extents=arr(r["extents"], dtype=float),
            box_center=arr(r["box_center"], dtype=float),
            watertight=r["watertight"],
            mass_source=r["mass_source"],
            sos=r["sos"],
            aos=r["aos"],
            cip=CipResponses(
                sos=cip["sos"],
                aos=cip["aos"],
                sos_terms=Inhibition(**cip["sos_terms"]),
                aos_terms=Inhibition(**cip["aos_terms"]),
                hand_size=cip["hand_size"],
                sos_ks=cip["sos_ks"],
            ),
            box_fill=r["box_fill"],
            shape_class=r["shape_class"],
            grip=Grip(
                **{k: v for k, v in grip.items() if k not in ("opposition_axis", "approach", "via_posture")},
                opposition_axis=arr(grip["opposition_axis"], dtype=float),
                approach=arr(grip["approach"], dtype=float),
                via_posture=ViaPosture(
                    distance=grip["via_posture"]["distance"],
                    position=arr(grip["via_posture"]["position"], dtype=float),
                ),
            ),
            support=Support(
                **{k: v for k, v in support.items() if k != "normal"},
                normal=arr(support["normal"], dtype=float),
            ),
            mesh=MeshReport(**r["mesh"]),
            warnings=[MeshWarning(**w) for w in r["warnings"]],
            _record=record,
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON record (schema ``graspy.analysis`` v1), as ``graspy analyze --json`` prints it."""
        return copy.deepcopy(self._record)


def analyze(
    mesh: Mesh,
    *,
    hand: Hand | str | None = None,
    density: float = DEFAULT_DENSITY,
    hand_size: float | None = None,
    hand_spread: float | None = None,
    sos_ks: float = DEFAULT_SOS_KS,
    support_normal: tuple[float, float, float] = (0.0, 0.0, 1.0),
    top_reachable: bool = True,
    deformable: bool = False,
    deformation_allowed: bool = False,
    non_convexity_threshold: float = DEFAULT_NON_CONVEXITY_THRESHOLD,
) -> Analysis:
    """Analyse a mesh resting on a support plane.

    Parameters
    ----------
    mesh : the object, in metres.
    hand : a :class:`Hand`, a preset name or a hand file; default ``generic``.
    density : kg/m^3.
    hand_size : seed 000's comfortable opening H in metres (default: the hand's, 0.15).
    hand_spread : seed 004's s_hand in metres (default: the hand's ``max_opening``).
    sos_ks : exponent k_s of the SOS symmetry term (1 as in seed 000 section 6.1.4; 2 = neural fit).
    support_normal : normal of the support plane; the object rests on its lowest point.
    top_reachable, deformable, deformation_allowed : seed 004 properties a mesh cannot show.
    non_convexity_threshold : share of conv(O u S_O) left empty above which the object-surface
        combination is non-convex.
    """
    if not isinstance(hand, Hand):
        hand = load_hand(hand)
    options = _core.AnalysisOptions(
        density=float(density),
        hand_size=None if hand_size is None else float(hand_size),
        hand_spread=None if hand_spread is None else float(hand_spread),
        sos_ks=float(sos_ks),
        support_normal=[float(x) for x in support_normal],
        top_reachable=bool(top_reachable),
        deformable=bool(deformable),
        deformation_allowed=bool(deformation_allowed),
        non_convexity_threshold=float(non_convexity_threshold),
    )
    record = _core.analyze_record(mesh._core, hand.core, options)
    return Analysis._from_record(record)


def cip_responses(extents: npt.ArrayLike, *, hand_size: float = 0.15, sos_ks: float = 1.0) -> npt.NDArray[np.float64]:
    """SOS and AOS responses (seed 000 eqs. 6.5, 6.10) for rows of extents in metres.

    ``extents`` is ``(n, 3)`` (or ``(3,)``), each row descending; returns ``(n, 2)`` = (SOS, AOS).
    """
    import numpy as np

    e = np.atleast_2d(np.asarray(extents, dtype=np.float64))
    return _core.cip_responses(np.ascontiguousarray(e), float(hand_size), float(sos_ks))
