"""Pictures of CoPS penalty maps in seed 001's layout (``graspy cops --png``).

Seed 001 Fig. 3 draws a map with the y axis the contour length from the origin O to the index
finger and the x axis the contour length from the index finger to the thumb, both
counter-clockwise, so that every pixel is one grasp; colours run white, yellow, red, black from
the map's lowest to its highest penalty ("adapted to the penalty range of each map"). Beside it
the contour, with O, the barycenter, the hand's start point and the best grasps (circles for the
thumb, stars for the index finger, as in Fig. 3d); observed grasps are blue dots on the map
(Fig. 5a).

matplotlib (Agg backend) is the optional ``view`` extra; without it :func:`write_png` raises
:class:`~graspy.errors.InputError`. The file is written atomically, never over an input.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from graspy.cops import PenaltyMap
from graspy.io import write_atomic
from graspy.plotting import agg_figure, optional_module, png

#: Seed 001 Fig. 3's colours, low to high penalty.
COLORS = ("white", "yellow", "red", "black")
#: Most contour points drawn per map axis; a longer contour is drawn with every k-th point.
MAX_DRAWN_POINTS = 720
#: Colours of the best grasps, best first (repeated when there are more).
GRASP_COLORS = ("#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#7f7f7f")


def seed_layout(result: PenaltyMap) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], list[int]]:
    """The map sheared into seed 001's axes: ``(x, y, penalty)``, each (n, n) for the n drawn
    points, where row r is the index finger at drawn point r and column k the thumb k drawn
    points further on counter-clockwise; x is the contour length from the index finger to the
    thumb, y from O to the index finger (m). Also the drawn point indices."""
    n = len(result.contour.points)
    step = max(1, math.ceil(n / MAX_DRAWN_POINTS))
    drawn = list(range(0, n, step))
    arc = result.contour.arc_length()
    length = result.contour.perimeter
    index = np.asarray(drawn)
    m = len(drawn)
    finger = index[:, None].repeat(m, axis=1)
    thumb = index[(np.arange(m)[:, None] + np.arange(m)[None, :]) % m]
    x = np.mod(arc[thumb] - arc[finger], length)
    y = arc[finger]
    return x, y, result.map[thumb, finger], drawn


def png_bytes(result: PenaltyMap, *, top: int = 5, observed: npt.ArrayLike | None = None, separation: float | None = None) -> bytes:
    """The picture of :func:`write_png` as PNG bytes."""
    colors = optional_module("matplotlib.colors")

    x, y, penalty, _ = seed_layout(result)
    finite = np.isfinite(penalty)
    low = float(penalty[finite].min()) if finite.any() else 0.0
    high = float(penalty[finite].max()) if finite.any() else 1.0
    cmap = colors.LinearSegmentedColormap.from_list("cops", COLORS)
    cmap.set_bad("black")
    length = result.contour.perimeter
    arc = result.contour.arc_length()

    fig = agg_figure(12.0, 6.0)
    ax_map, ax_contour = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.25, 1.0]})
    mesh = ax_map.pcolormesh(
        x, y, np.ma.masked_invalid(penalty), cmap=cmap, vmin=low, vmax=high if high > low else low + 1.0, shading="nearest", rasterized=True
    )
    fig.colorbar(mesh, ax=ax_map, shrink=0.8, label="penalty (low = white, high = black)")
    ax_map.set_xlim(0.0, length)
    ax_map.set_ylim(0.0, length)
    ax_map.set_aspect("equal")
    ax_map.set_xlabel("contour length from index finger to thumb, counter-clockwise (m)")
    ax_map.set_ylabel("contour length from O to index finger (m)")
    rules = "+".join(result.options.rules) if result.options.rules else "no rules"
    ax_map.set_title(f"penalty map: {rules}, NGA {result.options.nga_deg:g} deg", fontsize="medium")

    c = result.contour
    closed = np.vstack([c.points, c.points[:1]])
    ax_contour.plot(closed[:, 0], closed[:, 1], color="0.2", linewidth=1.2)
    ax_contour.plot(*c.points[0], marker="o", color="0.2", markersize=4)
    ax_contour.annotate("O", c.points[0], textcoords="offset points", xytext=(6, -10))
    ax_contour.plot(*result.barycenter, marker="+", color="black", markersize=12, label="barycenter")
    pairs = result.best(top, separation)
    for rank, (i, j) in enumerate(pairs):
        color = GRASP_COLORS[rank % len(GRASP_COLORS)]
        thumb, finger = c.points[i], c.points[j]
        ax_contour.plot([thumb[0], finger[0]], [thumb[1], finger[1]], color=color, linewidth=1.0, alpha=0.8)
        ax_contour.plot(*thumb, marker="o", color=color, markersize=8, linestyle="none", label=f"#{rank} penalty {result.map[i, j]:.3g}")
        ax_contour.plot(*finger, marker="*", color=color, markersize=11, linestyle="none")
        ax_map.plot(
            math.fmod(arc[i] - arc[j] + length, length),
            arc[j],
            marker="D",
            markersize=7,
            color=color,
            markeredgecolor="black",
            linestyle="none",
        )
    if observed is not None:
        seen = np.atleast_2d(np.asarray(observed, dtype=np.int64))
        if seen.size:
            ax_map.plot(
                np.mod(arc[seen[:, 0]] - arc[seen[:, 1]], length),
                arc[seen[:, 1]],
                marker="o",
                markersize=4,
                color="blue",
                linestyle="none",
                label="observed",
            )
            ax_map.legend(loc="upper right", fontsize="small")
    # The start point is usually far outside the contour; an arrow towards it keeps the scale.
    centre = result.barycenter
    towards = result.start - centre
    reach = float(np.linalg.norm(towards))
    if reach > 0:
        radius = float(np.max(np.linalg.norm(c.points - centre, axis=1)))
        tip = centre + towards / reach * min(reach, 1.3 * radius)
        ax_contour.annotate("", tip, centre, arrowprops={"arrowstyle": "->", "color": "0.5"})
        ax_contour.annotate(
            f"to start ({result.start[0]:.3f}, {result.start[1]:.3f}) m",
            tip,
            textcoords="offset points",
            xytext=(-30, 8),
            fontsize="small",
            color="0.4",
        )
    ax_contour.set_aspect("equal")
    ax_contour.margins(0.25)
    ax_contour.set_xlabel("x (m)")
    ax_contour.set_ylabel("y (m)")
    ax_contour.set_title(f"{os.path.basename(c.source)}: thumb o, index finger *")
    if len(pairs):
        ax_contour.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, fontsize="small")
    return png(fig)


def write_png(
    result: PenaltyMap,
    path: str | os.PathLike[str],
    *,
    inputs: Sequence[str | os.PathLike[str]],
    top: int = 5,
    observed: npt.ArrayLike | None = None,
    separation: float | None = None,
) -> None:
    """Write the penalty map in seed 001's layout beside the contour with the best `top` grasps
    (local minima `separation` apart, see :meth:`PenaltyMap.best`; and `observed` (thumb,
    finger) index pairs as blue dots) as a PNG, atomically.

    Raises
    ------
    InputError : matplotlib is not installed, `path` is one of `inputs` or its directory is missing.
    """
    write_atomic(path, png_bytes(result, top=top, observed=observed, separation=separation), inputs=inputs)


__all__ = ["COLORS", "MAX_DRAWN_POINTS", "png_bytes", "seed_layout", "write_png"]
