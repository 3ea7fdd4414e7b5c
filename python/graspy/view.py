"""Pictures of planned grasps: an interactive HTML page and a static PNG (``graspy plan --view``,
``--png``; see ``docs/view.md``).

Each grasp is drawn as its hand: the fingers and the palm as the boxes the planner checks for
collisions (``rust/graspy-core/src/plan/geometry.rs``), opened to the grasp's ``opening`` and
placed by its ``T_object_gripper``, coloured by the grasp's rank score (higher is better), with
its contacts as small points. The mesh is drawn in light grey.

The HTML page is one self-contained file (plotly.js inlined, nothing fetched from the network);
the PNG is drawn with matplotlib's Agg backend. Both packages are an optional extra,
``pip install 'graspy[view]'``; without them the writers raise :class:`~graspy.errors.InputError`.
Files are written atomically and never over an input file (:func:`graspy.io.write_atomic`).
"""

from __future__ import annotations

import html
import io
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy.errors import InputError
from graspy.grasps import grasp_opening
from graspy.hands import Hand
from graspy.io import write_atomic
from graspy.mesh import Mesh
from graspy.plotting import optional_module as _import

#: Most grasps drawn on the HTML page.
MAX_HTML_GRASPS = 50
#: Most grasps drawn in the PNG.
MAX_PNG_GRASPS = 10
#: Most mesh triangles drawn in the PNG (a larger mesh is drawn with every k-th face).
MAX_PNG_FACES = 30000
#: The colour scale of the scores (plotly and matplotlib both know it): dark purple is the
#: lowest score drawn, yellow the highest.
COLORSCALE = "Viridis"
#: Title of the colour bar.
COLORBAR_TITLE = "score (higher is better)"


FloatArray = npt.NDArray[np.float64]

# The 12 triangles of a box whose corner k sits at (+-x, +-y, +-z) by the bits 1, 2, 4 of k.
_BOX_TRIANGLES = np.array(
    [
        [0, 2, 6],
        [0, 6, 4],  # -x
        [1, 3, 7],
        [1, 7, 5],  # +x
        [0, 1, 5],
        [0, 5, 4],  # -y
        [2, 3, 7],
        [2, 7, 6],  # +y
        [0, 1, 3],
        [0, 3, 2],  # -z
        [4, 5, 7],
        [4, 7, 6],  # +z
    ],
    dtype=np.int64,
)
# The same box as 6 quadrilaterals (for matplotlib's polygons).
_BOX_QUADS = np.array([[0, 2, 6, 4], [1, 3, 7, 5], [0, 1, 5, 4], [2, 3, 7, 6], [0, 1, 3, 2], [4, 5, 7, 6]], dtype=np.int64)
_CORNER_SIGNS = np.array([[1.0 if k & bit else -1.0 for bit in (1, 2, 4)] for k in range(8)])


@dataclass(frozen=True)
class HandBox:
    """A box of the hand in the gripper frame: centre, half extents along its own axes, and its
    roll about the gripper's x (approach) axis."""

    center: tuple[float, float, float]
    half_extents: tuple[float, float, float]
    roll: float = 0.0


@dataclass(frozen=True)
class DrawnGrasp:
    """One grasp as drawn: its index in the document's grasps (0 = best, the ``#`` of
    ``graspy plan``'s table), its hand boxes' corners and triangles in the object frame, its
    contacts and what the hover text says."""

    index: int
    score: float
    vertices: FloatArray
    triangles: npt.NDArray[np.int64]
    quads: list[FloatArray]
    contacts: FloatArray
    label: str
    details: list[str]


def _roll_about_x(v: FloatArray, roll: float) -> FloatArray:
    """Points (..., 3) rotated by `roll` about the x axis."""
    if roll == 0.0:
        return v
    c, s = math.cos(roll), math.sin(roll)
    out: FloatArray = np.array(v, dtype=np.float64)
    out[..., 1] = c * v[..., 1] - s * v[..., 2]
    out[..., 2] = s * v[..., 1] + c * v[..., 2]
    return out


def hand_boxes(hand: Hand, opening: float, finger_spread: float = 0.0) -> list[HandBox]:
    """The hand's fingers opened to `opening` and its palm, as boxes in the gripper frame
    (x approach, y closing, z = x cross y, origin midway between the fingertip pads).

    Each finger is ``finger_length`` long along x, ``finger_thickness`` along y and
    ``finger_width`` along z, its inner face on the finger's line and its pad reaching
    ``finger_width / 2`` past the origin in +x. A parallel jaw has its fingers at y = +-opening/2;
    a three-finger hand or a tripod has its thumb at y = -opening/2 and two fingers at
    y = +opening/2, z = +-inter_finger_distance/2, turned about x by +-finger_spread/2.
    The palm sits behind the fingers' bases.
    """
    rows = hand.core.boxes(float(opening), float(finger_spread))
    return [HandBox((r[0], r[1], r[2]), (r[3], r[4], r[5]), r[6]) for r in rows.tolist()]


def box_corners(pose: FloatArray, box: HandBox) -> FloatArray:
    """The 8 corners (8, 3) of `box` in the object frame, corner k at the signs of bits 1, 2, 4."""
    offsets = _roll_about_x(_CORNER_SIGNS * np.asarray(box.half_extents), box.roll)
    local = offsets + np.asarray(box.center)
    result: FloatArray = local @ pose[:3, :3].T + pose[:3, 3]
    return result


def box_geometry(pose: FloatArray, boxes: Sequence[HandBox]) -> tuple[FloatArray, npt.NDArray[np.int64], list[FloatArray]]:
    """`boxes` placed by `pose` (4x4, gripper frame to the drawing's frame): their corners (8 per
    box), their triangles (12 per box, indices into the corners) for plotly, and their faces as
    quadrilaterals (6 per box, each a (4, 3) array) for matplotlib."""
    corners = [box_corners(pose, b) for b in boxes]
    vertices = np.concatenate(corners) if corners else np.zeros((0, 3))
    triangles = np.concatenate([_BOX_TRIANGLES + 8 * k for k in range(len(boxes))]) if boxes else np.zeros((0, 3), dtype=np.int64)
    quads = [c[q] for c in corners for q in _BOX_QUADS]
    return vertices, triangles, quads


def subsample_faces(faces: npt.NDArray[np.int64], limit: int) -> npt.NDArray[np.int64]:
    """At most about `limit` of `faces`: every k-th (matplotlib draws each as a polygon)."""
    if limit > 0 and len(faces) > limit:
        return faces[:: math.ceil(len(faces) / limit)]
    return faces


def _number(value: Any) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        return math.nan
    return out


def _fmt(value: float, digits: int = 4) -> str:
    return f"{value:.{digits}g}" if math.isfinite(value) else "n/a"


def _grasp_pose(grasp: Mapping[str, Any], rank: int) -> FloatArray:
    try:
        pose = np.asarray(grasp["T_object_gripper"], dtype=np.float64)
    except (KeyError, TypeError, ValueError):
        raise InputError(f"grasp #{rank}: needs a 4x4 'T_object_gripper'") from None
    if pose.shape != (4, 4) or not np.isfinite(pose).all():
        raise InputError(f"grasp #{rank}: 'T_object_gripper' must be a finite 4x4 matrix")
    return pose


def drawn_grasps(document: Mapping[str, Any], hand: Hand, *, top: int | None = None, limit: int = MAX_HTML_GRASPS) -> list[DrawnGrasp]:
    """The first `top` grasps of `document` (all by default, at most `limit`) as hand boxes in
    the object frame. The document's grasps are taken as ranked best first."""
    if top is not None and top < 0:
        raise InputError(f"top must be at least 0, got {top}")
    grasps: Sequence[Mapping[str, Any]] = document.get("grasps") or []
    count = min(len(grasps), limit if top is None else min(top, limit))
    out: list[DrawnGrasp] = []
    for index, grasp in enumerate(grasps[:count]):
        pose = _grasp_pose(grasp, index)
        opening = _number(grasp_opening(dict(grasp), hand.max_opening))
        if not math.isfinite(opening):
            opening = hand.max_opening
        spread = _number(grasp.get("finger_spread", 0.0))
        boxes = hand_boxes(hand, opening, spread if math.isfinite(spread) else 0.0)
        vertices, triangles, quads = box_geometry(pose, boxes)
        contacts = np.asarray(grasp.get("contacts") or np.zeros((0, 3)), dtype=np.float64).reshape(-1, 3)
        scores: Mapping[str, Any] = grasp.get("scores") or {}
        score = _number(scores.get("score"))
        epsilon = _number(scores.get("epsilon"))
        closure = scores.get("force_closure")
        strategy = str(grasp.get("strategy", "?"))
        details = [
            f"grasp #{index}: rank {index + 1} of {len(grasps)}",
            f"strategy: {strategy}",
            f"score: {_fmt(score)}",
            f"epsilon: {_fmt(epsilon)}",
            f"force closure: {'yes' if closure is True else 'no' if closure is False else 'n/a'}",
            f"opening: {_fmt(opening * 1000.0)} mm",
        ]
        out.append(
            DrawnGrasp(
                index=index,
                score=score,
                vertices=vertices,
                triangles=triangles,
                quads=quads,
                contacts=contacts,
                label=f"#{index} {strategy}, score {_fmt(score, 3)}",
                details=details,
            )
        )
    return out


def _score_range(grasps: Sequence[DrawnGrasp]) -> tuple[float, float]:
    finite = [g.score for g in grasps if math.isfinite(g.score)]
    if not finite:
        return 0.0, 1.0
    low, high = min(finite), max(finite)
    if high - low < 1e-12:
        pad = max(abs(low) * 1e-3, 1e-6)
        return low - pad, high + pad
    return low, high


def _color_value(score: float, low: float) -> float:
    """A grasp's value on the colour scale: its score, or the lowest when it has none."""
    return score if math.isfinite(score) else low


def _title(document: Mapping[str, Any], mesh: Mesh, hand: Hand, shown: int) -> str:
    source = (document.get("object") or {}).get("mesh") or mesh.source or "mesh"
    total = len(document.get("grasps") or [])
    if total == 0:
        return f"{Path(str(source)).name}, hand '{hand.name}': no grasps"
    return f"{Path(str(source)).name}, hand '{hand.name}': best {shown} of {total} grasps"


def figure(document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, top: int | None = None) -> Any:
    """The plotly figure of :func:`write_html`: the mesh (trace ``mesh``), one Mesh3d trace per
    grasp (``grasp #N``, N = 0 for the best, as in ``graspy plan``'s table) and its contacts
    (``grasp #N contacts``)."""
    go = _import("plotly.graph_objects", "an HTML view")
    grasps = drawn_grasps(document, hand, top=top, limit=MAX_HTML_GRASPS)
    low, high = _score_range(grasps)
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces, dtype=np.int64)
    traces: list[Any] = [
        go.Mesh3d(
            x=v[:, 0],
            y=v[:, 1],
            z=v[:, 2],
            i=f[:, 0],
            j=f[:, 1],
            k=f[:, 2],
            name="mesh",
            color="lightgrey",
            opacity=1.0,
            flatshading=False,
            hoverinfo="skip",
            showlegend=True,
        )
    ]
    for g in grasps:
        text = "<br>".join(html.escape(line) for line in g.details)
        value = _color_value(g.score, low)
        group = f"grasp{g.index}"
        traces.append(
            go.Mesh3d(
                x=g.vertices[:, 0],
                y=g.vertices[:, 1],
                z=g.vertices[:, 2],
                i=g.triangles[:, 0],
                j=g.triangles[:, 1],
                k=g.triangles[:, 2],
                intensity=np.full(len(g.vertices), value),
                intensitymode="vertex",
                coloraxis="coloraxis",
                flatshading=True,
                opacity=0.75,
                name=f"grasp #{g.index}",
                legendgroup=group,
                showlegend=True,
                hovertext=text,
                hoverinfo="text",
            )
        )
        if len(g.contacts):
            traces.append(
                go.Scatter3d(
                    x=g.contacts[:, 0],
                    y=g.contacts[:, 1],
                    z=g.contacts[:, 2],
                    mode="markers",
                    marker={"size": 4, "color": "black", "symbol": "circle"},
                    name=f"grasp #{g.index} contacts",
                    legendgroup=group,
                    showlegend=False,
                    hovertext=text,
                    hoverinfo="text",
                )
            )
    fig = go.Figure(data=traces)
    fig.update_layout(
        title={"text": html.escape(_title(document, mesh, hand, len(grasps)))},
        scene={
            "aspectmode": "data",
            "xaxis": {"title": {"text": "x (m)"}},
            "yaxis": {"title": {"text": "y (m)"}},
            "zaxis": {"title": {"text": "z (m)"}},
        },
        coloraxis={
            "colorscale": COLORSCALE,
            "cmin": low,
            "cmax": high,
            "colorbar": {"title": {"text": COLORBAR_TITLE, "side": "right"}, "x": 1.0, "xanchor": "left"},
            "showscale": bool(grasps),
        },
        legend={"itemsizing": "constant", "x": 0.0, "y": 1.0, "xanchor": "left", "yanchor": "top", "bgcolor": "rgba(255,255,255,0.6)"},
        margin={"l": 0, "r": 80, "t": 40, "b": 0},
        template="plotly_white",
    )
    return fig


def html_text(document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, top: int | None = None) -> str:
    """The self-contained HTML page of :func:`write_html` as text."""
    pio = _import("plotly.io", "an HTML view")
    text: str = pio.to_html(
        figure(document, mesh, hand, top=top),
        include_plotlyjs=True,
        full_html=True,
        config={"displaylogo": False, "responsive": True},
    )
    return text


def write_html(
    document: Mapping[str, Any],
    mesh: Mesh,
    hand: Hand,
    path: str | os.PathLike[str],
    *,
    inputs: Sequence[str | os.PathLike[str]],
    top: int | None = None,
) -> None:
    """Write one self-contained HTML page (plotly.js inlined, no network needed) with `mesh`
    and the best `top` grasps of `document` (default all, at most 50) drawn as grippers,
    coloured by score, with a colour bar and hover text (rank, strategy, score, epsilon,
    force closure).

    Raises
    ------
    InputError : plotly is not installed, `path` is one of `inputs`, its directory is missing,
        or a grasp has no valid pose.
    """
    write_atomic(path, html_text(document, mesh, hand, top=top), inputs=inputs)


def png_bytes(document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, top: int | None = None) -> bytes:
    """The PNG picture of :func:`write_png` as bytes."""
    matplotlib = _import("matplotlib", "a PNG picture")
    figure_module = _import("matplotlib.figure", "a PNG picture")
    backend = _import("matplotlib.backends.backend_agg", "a PNG picture")
    colors = _import("matplotlib.colors", "a PNG picture")
    cm = _import("matplotlib.cm", "a PNG picture")
    art3d = _import("mpl_toolkits.mplot3d.art3d", "a PNG picture")

    grasps = drawn_grasps(document, hand, top=top, limit=MAX_PNG_GRASPS)
    low, high = _score_range(grasps)
    norm = colors.Normalize(vmin=low, vmax=high)
    cmap = matplotlib.colormaps[COLORSCALE.lower()]

    fig = figure_module.Figure(figsize=(9.0, 7.0), dpi=100)
    backend.FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces, dtype=np.int64)
    f = subsample_faces(f, MAX_PNG_FACES)
    points = [v]
    if len(f):
        ax.add_collection3d(art3d.Poly3DCollection(v[f], facecolor=(0.7, 0.7, 0.7, 0.6), edgecolor=(0.45, 0.45, 0.45, 0.25), linewidth=0.2))
    # Worst first, so the best grasp is drawn last (on top).
    for g in reversed(grasps):
        color = cmap(norm(_color_value(g.score, low)))
        ax.add_collection3d(art3d.Poly3DCollection(g.quads, facecolor=color, edgecolor=(0.1, 0.1, 0.1, 0.8), linewidth=0.4, alpha=0.7))
        if len(g.contacts):
            ax.scatter(g.contacts[:, 0], g.contacts[:, 1], g.contacts[:, 2], color="black", s=8, depthshade=False)
        points.append(g.vertices)
    everything = np.concatenate(points) if points else np.zeros((1, 3))
    if not len(everything):
        everything = np.zeros((1, 3))
    lo, hi = everything.min(axis=0), everything.max(axis=0)
    centre, extent = 0.5 * (lo + hi), np.maximum(hi - lo, 1e-6)
    ax.set_xlim(centre[0] - 0.5 * extent[0], centre[0] + 0.5 * extent[0])
    ax.set_ylim(centre[1] - 0.5 * extent[1], centre[1] + 0.5 * extent[1])
    ax.set_zlim(centre[2] - 0.5 * extent[2], centre[2] + 0.5 * extent[2])
    ax.set_box_aspect(tuple(float(e) for e in extent))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(elev=25.0, azim=-60.0)
    ax.set_title(_title(document, mesh, hand, len(grasps)))
    if grasps:
        mappable = cm.ScalarMappable(norm=norm, cmap=cmap)
        mappable.set_array([])
        fig.colorbar(mappable, ax=ax, shrink=0.7, pad=0.08, label=COLORBAR_TITLE)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def write_png(
    document: Mapping[str, Any],
    mesh: Mesh,
    hand: Hand,
    path: str | os.PathLike[str],
    *,
    inputs: Sequence[str | os.PathLike[str]],
    top: int | None = None,
) -> None:
    """Write a static PNG picture (matplotlib, Agg) of `mesh` and the best `top` grasps of
    `document` (default all, at most 10) as grippers coloured by score, with a colour bar.

    Raises
    ------
    InputError : matplotlib is not installed, `path` is one of `inputs`, its directory is
        missing, or a grasp has no valid pose.
    """
    write_atomic(path, png_bytes(document, mesh, hand, top=top), inputs=inputs)


__all__ = [
    "COLORBAR_TITLE",
    "COLORSCALE",
    "MAX_HTML_GRASPS",
    "MAX_PNG_GRASPS",
    "DrawnGrasp",
    "HandBox",
    "box_corners",
    "box_geometry",
    "drawn_grasps",
    "figure",
    "hand_boxes",
    "html_text",
    "png_bytes",
    "subsample_faces",
    "write_html",
    "write_png",
]
