"""Pictures of simulated grasps at their end: ``graspy simulate --png FILE`` and ``--view FILE.html``.

Each panel shows one grasp as the simulation left it (``docs/simulate.md``, "Pictures"), from
what its ``sim`` record holds: the object's mesh at its final pose (``object_pose``), the hand's
boxes at its final pose (``hand_pose``) with each finger at its final travel
(``finger_travel``), the hand-object contacts of that moment (``contact_points``), and the
object's centre of mass now and where the hand would have carried it had the object not moved in
the hand since the fingers closed (``closed_pose``): the line between the two is the record's
``displacement``. Everything is in the object's frame at the start (the simulation's world:
gravity along -z, the lift along +z). A panel's title gives the grasp's index in the document,
held or the reason it failed, and the displacement and rotation.

The PNG (matplotlib, Agg) and the HTML page (plotly, self-contained) are a grid of panels; both
reuse :mod:`graspy.view`'s box geometry and need the ``view`` extra (one-line error without
it). Files are written atomically and never over an input (:func:`graspy.io.write_atomic`).
"""

from __future__ import annotations

import html
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from graspy.errors import InputError
from graspy.hands import Hand
from graspy.io import write_atomic
from graspy.mesh import Mesh
from graspy.plotting import agg_figure, optional_module, png
from graspy.view import HandBox, box_geometry, subsample_faces

#: Most panels in one picture (a browser gives a page about 16 WebGL contexts, one per 3-D
#: scene; a PNG of more would be too small to read).
MAX_PANELS = 12
#: Panels drawn when neither indices nor a count are given.
DEFAULT_PANELS = 9
#: Most mesh triangles drawn over all of a PNG's panels (split between them; every k-th face).
MAX_PNG_FACES = 30000
#: Colours of the hand: held, not held.
HELD_COLOR = "#2ca02c"
FAILED_COLOR = "#d62728"

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SimPanel:
    """One simulated grasp as drawn: its index in the document's grasps, its title, the object's
    vertices at the final pose, the hand's boxes (corners, triangles, quadrilaterals) at the final
    pose and finger travel, the contact points, and the centre of mass now and as the hand would
    have carried it from the moment the fingers closed (None when they never closed on it)."""

    index: int
    held: bool
    title: str
    object_vertices: FloatArray
    hand_vertices: FloatArray
    hand_triangles: npt.NDArray[np.int64]
    hand_quads: list[FloatArray]
    contacts: FloatArray
    com: FloatArray
    com_carried: FloatArray | None

    @property
    def color(self) -> str:
        return HELD_COLOR if self.held else FAILED_COLOR


def _matrix(value: Any, what: str) -> FloatArray:
    try:
        m = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a 4x4 matrix") from None
    if m.shape != (4, 4) or not np.isfinite(m).all():
        raise InputError(f"{what} must be a finite 4x4 matrix")
    return m


def _title(index: int, sim: Mapping[str, Any], protocol: Mapping[str, Any]) -> str:
    """Two lines: the index and the outcome (and which test a slipped or dropped grasp failed,
    with the document's thresholds), then the displacement and rotation and the time."""
    reason = sim.get("reason")
    head = f"#{index} held" if sim.get("held") else f"#{index} {reason or 'not held'}"
    moved, turned = sim.get("displacement"), sim.get("rotation")
    if reason in ("slipped", "dropped") and moved is not None and turned is not None:
        limit_moved, limit_turned = protocol.get("max_displacement"), protocol.get("max_rotation")
        if isinstance(limit_moved, (int, float)) and moved > limit_moved:
            head += ": moved too far"
        elif isinstance(limit_turned, (int, float)) and turned > limit_turned:
            head += ": turned too far"
        elif isinstance(limit_moved, (int, float)) and isinstance(limit_turned, (int, float)):
            head += ": a side let go"
    if reason == "open_collision":
        detail = f"{1000.0 * float(sim.get('penetration') or 0.0):.2f} mm into the object at the start"
    elif moved is not None and turned is not None:
        detail = f"moved {1000.0 * float(moved):.2f} mm, turned {math.degrees(float(turned)):.2f}°"
    else:
        travel = ", ".join(f"{1000.0 * float(t):.1f}" for t in sim.get("finger_travel") or [])
        detail = f"finger travel {travel} mm"
    return f"{head}\n{detail}, at {float(sim.get('sim_time') or 0.0):.2f} s"


def chosen(document: Mapping[str, Any], *, indices: Sequence[int] | None = None, top: int | None = None) -> list[int]:
    """The grasps a picture shows: `indices` (positions in the document's grasps), else the first
    `top` grasps with a ``sim`` record (default :data:`DEFAULT_PANELS`; 0: all), at most
    :data:`MAX_PANELS`.

    Raises
    ------
    InputError : an index is out of range or names a grasp without a ``sim`` record, or no grasp
        has one.
    """
    grasps: Sequence[Mapping[str, Any]] = document.get("grasps") or []
    if indices is not None:
        out: list[int] = []
        for i in indices:
            if not 0 <= i < len(grasps):
                raise InputError(f"grasp #{i}: out of range (the document has {len(grasps)} grasps)")
            if not isinstance(grasps[i].get("sim"), Mapping):
                raise InputError(f"grasp #{i}: has no sim record (it was not simulated)")
            if i not in out:
                out.append(i)
        if len(out) > MAX_PANELS:
            raise InputError(f"a picture shows at most {MAX_PANELS} grasps, {len(out)} were chosen")
        return out
    simulated = [i for i, g in enumerate(grasps) if isinstance(g.get("sim"), Mapping)]
    if not simulated:
        raise InputError("no grasp has a sim record to draw")
    count = DEFAULT_PANELS if top is None else (len(simulated) if top <= 0 else top)
    return simulated[: min(count, MAX_PANELS)]


def panels(
    document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, indices: Sequence[int] | None = None, top: int | None = None
) -> list[SimPanel]:
    """The grasps :func:`chosen` picks, as :class:`SimPanel`s (vertices in the object's frame at
    the start)."""
    from graspy.simulate import final_hand_boxes, simulated_opening

    grasps: Sequence[Mapping[str, Any]] = document.get("grasps") or []
    block = document.get("simulation") or {}
    com_object = np.asarray((block.get("object") or {}).get("center_of_mass") or mesh.vertices.mean(axis=0), dtype=np.float64)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    out: list[SimPanel] = []
    for i in chosen(document, indices=indices, top=top):
        grasp = dict(grasps[i])
        sim: Mapping[str, Any] = grasp["sim"]
        what = f"grasp #{i}: sim"
        if "object_pose" not in sim or "hand_pose" not in sim:
            raise InputError(f"{what}: no object_pose and hand_pose (a record from before graspy recorded the final state)")
        t_object = _matrix(sim["object_pose"], f"{what}.object_pose")
        t_hand = _matrix(sim["hand_pose"], f"{what}.hand_pose")
        opening, spread = simulated_opening(grasp, hand)
        rows = final_hand_boxes(hand, opening, spread, [float(t) for t in sim.get("finger_travel") or []])
        boxes = [HandBox((r[0], r[1], r[2]), (r[3], r[4], r[5]), r[6]) for r in rows.tolist()]
        hand_vertices, triangles, quads = box_geometry(t_hand, boxes)
        contacts = np.asarray(sim.get("contact_points") or np.zeros((0, 3)), dtype=np.float64).reshape(-1, 3)
        com = t_object[:3, :3] @ com_object + t_object[:3, 3]
        carried = None
        if sim.get("closed_pose") is not None:
            closed = _matrix(sim["closed_pose"], f"{what}.closed_pose")
            carried = t_hand[:3, :3] @ (closed[:3, :3] @ com_object + closed[:3, 3]) + t_hand[:3, 3]
        out.append(
            SimPanel(
                index=i,
                held=bool(sim.get("held")),
                title=_title(i, sim, block.get("protocol") or {}),
                object_vertices=vertices @ t_object[:3, :3].T + t_object[:3, 3],
                hand_vertices=hand_vertices,
                hand_triangles=triangles,
                hand_quads=quads,
                contacts=contacts,
                com=com,
                com_carried=carried,
            )
        )
    return out


def _grid(n: int) -> tuple[int, int]:
    cols = min(n, 3) if n <= 9 else 4
    return max(1, math.ceil(n / max(cols, 1))), max(cols, 1)


def _heading(document: Mapping[str, Any], mesh: Mesh, hand: Hand, shown: Sequence[SimPanel]) -> str:
    source = (document.get("object") or {}).get("mesh") or mesh.source or "mesh"
    held = sum(1 for p in shown if p.held)
    return f"{Path(str(source)).name}, hand '{hand.name}': {len(shown)} simulated grasps at their end, {held} held"


def figure(document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, indices: Sequence[int] | None = None, top: int | None = None) -> Any:
    """The plotly figure of :func:`write_html`: one 3-D scene per grasp (``scene``, ``scene2``,
    ...), each with traces ``object #N``, ``hand #N``, ``contacts #N`` and ``centre of mass #N``."""
    go = optional_module("plotly.graph_objects", "an HTML view")
    subplots = optional_module("plotly.subplots", "an HTML view")
    shown = panels(document, mesh, hand, indices=indices, top=top)
    rows, cols = _grid(len(shown))
    fig = subplots.make_subplots(
        rows=rows,
        cols=cols,
        specs=[[{"type": "scene"}] * cols for _ in range(rows)],
        subplot_titles=[html.escape(p.title).replace("\n", "<br>") for p in shown],
        horizontal_spacing=0.02,
        vertical_spacing=0.06,
    )
    faces = np.asarray(mesh.faces, dtype=np.int64)
    for k, p in enumerate(shown):
        row, col = k // cols + 1, k % cols + 1
        first = k == 0
        v, h = p.object_vertices, p.hand_vertices
        traces = [
            go.Mesh3d(
                x=v[:, 0],
                y=v[:, 1],
                z=v[:, 2],
                i=faces[:, 0],
                j=faces[:, 1],
                k=faces[:, 2],
                color="lightgrey",
                flatshading=False,
                name=f"object #{p.index}",
                legendgroup="object",
                showlegend=first,
                hoverinfo="skip",
            ),
            go.Mesh3d(
                x=h[:, 0],
                y=h[:, 1],
                z=h[:, 2],
                i=p.hand_triangles[:, 0],
                j=p.hand_triangles[:, 1],
                k=p.hand_triangles[:, 2],
                color=p.color,
                opacity=0.6,
                flatshading=True,
                name=f"hand #{p.index}",
                legendgroup="hand",
                showlegend=first,
                hovertext=html.escape(p.title).replace("\n", "<br>"),
                hoverinfo="text",
            ),
        ]
        if len(p.contacts):
            traces.append(
                go.Scatter3d(
                    x=p.contacts[:, 0],
                    y=p.contacts[:, 1],
                    z=p.contacts[:, 2],
                    mode="markers",
                    marker={"size": 3, "color": "black"},
                    name=f"contacts #{p.index}",
                    legendgroup="contacts",
                    showlegend=first,
                )
            )
        line = np.array([p.com_carried, p.com]) if p.com_carried is not None else p.com[None, :]
        traces.append(
            go.Scatter3d(
                x=line[:, 0],
                y=line[:, 1],
                z=line[:, 2],
                mode="lines+markers",
                line={"color": "royalblue", "width": 4},
                marker={"size": 4, "color": "royalblue"},
                name=f"centre of mass #{p.index}",
                legendgroup="com",
                showlegend=first,
            )
        )
        for trace in traces:
            fig.add_trace(trace, row=row, col=col)
    scene = {
        "aspectmode": "data",
        "xaxis": {"title": {"text": "x (m)"}},
        "yaxis": {"title": {"text": "y (m)"}},
        "zaxis": {"title": {"text": "z (m)"}},
    }
    fig.update_scenes(**scene)
    fig.update_layout(
        title={"text": html.escape(_heading(document, mesh, hand, shown))},
        height=max(450, 420 * rows),
        margin={"l": 0, "r": 0, "t": 80, "b": 0},
        template="plotly_white",
        legend={"itemsizing": "constant", "x": 0.0, "y": 1.0, "xanchor": "left", "yanchor": "bottom", "orientation": "h"},
    )
    return fig


def html_text(document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, indices: Sequence[int] | None = None, top: int | None = None) -> str:
    """The self-contained HTML page of :func:`write_html` as text."""
    pio = optional_module("plotly.io", "an HTML view")
    text: str = pio.to_html(
        figure(document, mesh, hand, indices=indices, top=top),
        include_plotlyjs=True,
        full_html=True,
        config={"displaylogo": False, "responsive": True},
    )
    return text


def png_bytes(
    document: Mapping[str, Any], mesh: Mesh, hand: Hand, *, indices: Sequence[int] | None = None, top: int | None = None
) -> bytes:
    """The PNG picture of :func:`write_png` as bytes."""
    art3d = optional_module("mpl_toolkits.mplot3d.art3d", "a PNG picture")
    shown = panels(document, mesh, hand, indices=indices, top=top)
    rows, cols = _grid(len(shown))
    fig = agg_figure(4.4 * cols, 4.2 * rows + 0.4)
    faces = subsample_faces(np.asarray(mesh.faces, dtype=np.int64), max(1500, MAX_PNG_FACES // max(1, len(shown))))
    for k, p in enumerate(shown):
        # Drawn in this order whatever the depth (object, hand, contacts, centre of mass), so that
        # the contacts and the centre of mass show through the boxes.
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d", computed_zorder=False)
        v = p.object_vertices
        ax.add_collection3d(
            art3d.Poly3DCollection(v[faces], facecolor=(0.7, 0.7, 0.7, 0.5), edgecolor=(0.45, 0.45, 0.45, 0.2), linewidth=0.2, zorder=1)
        )
        ax.add_collection3d(
            art3d.Poly3DCollection(p.hand_quads, facecolor=p.color, edgecolor=(0.1, 0.1, 0.1, 0.8), linewidth=0.4, alpha=0.45, zorder=2)
        )
        if len(p.contacts):
            ax.scatter(p.contacts[:, 0], p.contacts[:, 1], p.contacts[:, 2], color="black", s=6, depthshade=False, zorder=3)
        if p.com_carried is not None:
            ax.plot(*np.array([p.com_carried, p.com]).T, color="royalblue", linewidth=1.5, zorder=4)
            ax.scatter(*p.com_carried, facecolors="none", edgecolors="royalblue", s=24, depthshade=False, zorder=4)
        ax.scatter(*p.com, color="royalblue", s=14, depthshade=False, zorder=4)
        points = np.concatenate([v, p.hand_vertices])
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre, extent = 0.5 * (lo + hi), np.maximum(hi - lo, 1e-6)
        ax.set_xlim(centre[0] - 0.5 * extent[0], centre[0] + 0.5 * extent[0])
        ax.set_ylim(centre[1] - 0.5 * extent[1], centre[1] + 0.5 * extent[1])
        ax.set_zlim(centre[2] - 0.5 * extent[2], centre[2] + 0.5 * extent[2])
        ax.set_box_aspect(tuple(float(e) for e in extent))
        ax.tick_params(labelsize=6)
        ax.view_init(elev=20.0, azim=-60.0)
        ax.set_title(p.title, fontsize=9, color=p.color)
    fig.suptitle(_heading(document, mesh, hand, shown), fontsize=11)
    return png(fig)


def write_html(
    document: Mapping[str, Any],
    mesh: Mesh,
    hand: Hand,
    path: str | os.PathLike[str],
    *,
    inputs: Sequence[str | os.PathLike[str]],
    indices: Sequence[int] | None = None,
    top: int | None = None,
) -> None:
    """Write one self-contained HTML page (plotly.js inlined): a grid of 3-D scenes, one per
    chosen grasp (:func:`chosen`) at the end of its simulation.

    Raises
    ------
    InputError : plotly is not installed, `path` is one of `inputs` or its directory is missing,
        or a chosen grasp has no usable ``sim`` record.
    """
    write_atomic(path, html_text(document, mesh, hand, indices=indices, top=top), inputs=inputs)


def write_png(
    document: Mapping[str, Any],
    mesh: Mesh,
    hand: Hand,
    path: str | os.PathLike[str],
    *,
    inputs: Sequence[str | os.PathLike[str]],
    indices: Sequence[int] | None = None,
    top: int | None = None,
) -> None:
    """Write a PNG (matplotlib, Agg): a grid of panels, one per chosen grasp (:func:`chosen`) at
    the end of its simulation.

    Raises
    ------
    InputError : matplotlib is not installed, `path` is one of `inputs` or its directory is
        missing, or a chosen grasp has no usable ``sim`` record.
    """
    write_atomic(path, png_bytes(document, mesh, hand, indices=indices, top=top), inputs=inputs)


__all__ = [
    "DEFAULT_PANELS",
    "MAX_PANELS",
    "SimPanel",
    "chosen",
    "figure",
    "html_text",
    "panels",
    "png_bytes",
    "write_html",
    "write_png",
]
