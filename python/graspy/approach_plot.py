"""Pictures for reaching (optional ``view`` extra, matplotlib Agg): a reachability map coloured
as seed 003 Fig. 4(a) (red best reachable, blue less, green badly), and an approach path with its
fitted Bezier curve."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from graspy.io import write_atomic
from graspy.plotting import agg_figure, png


def map_png(reach_map: Any) -> bytes:
    """Reachable cells as points: red where at least half as reachable as the best cell, blue
    from a fifth to a half, green below (seed 003 Fig. 4(a))."""
    r = reach_map.reachability().ravel()
    centres = reach_map.centres()
    top = r.max() if r.size and r.max() > 0 else 1.0
    fig = agg_figure(7.0, 6.0)
    ax = fig.add_subplot(projection="3d")
    for low, high, colour, label in ((0.5, 1.01, "red", "best"), (0.2, 0.5, "blue", "less"), (0.0, 0.2, "green", "badly")):
        keep = (r > 0) & (r >= low * top) & (r < high * top) if low > 0 else (r > 0) & (r < high * top)
        step = max(1, int(keep.sum()) // 4000)
        c = centres[keep][::step]
        if len(c):
            ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=3, color=colour, alpha=0.5, label=f"{label} ({int(keep.sum())} cells)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"reachability map: {reach_map.arm or 'arm'}, {reach_map.cells}^3 cells", fontsize="medium")
    ax.legend(loc="upper left", fontsize="small")
    return png(fig)


def write_map_png(reach_map: Any, path: str | os.PathLike[str], *, inputs: Sequence[str | os.PathLike[str]]) -> None:
    write_atomic(path, map_png(reach_map), inputs=inputs)


def path_png(record: Mapping[str, Any]) -> bytes:
    """The A* waypoints with their approach directions, the fitted Bezier curve, its control
    polygon and the sampled (commanded) poses."""
    w = np.asarray(record["waypoints"])
    d = np.asarray(record["directions"])
    c = np.asarray(record["bezier"]["control_points"])
    s = np.asarray([p["position"] for p in record["samples"]])
    t = np.linspace(0.0, 1.0, 200)[:, None]
    curve = (1 - t) ** 3 * c[0] + 3 * t * (1 - t) ** 2 * c[1] + 3 * t**2 * (1 - t) * c[2] + t**3 * c[3]
    fig = agg_figure(7.0, 6.0)
    ax = fig.add_subplot(projection="3d")
    ax.plot(w[:, 0], w[:, 1], w[:, 2], "o--", color="red", markersize=3, linewidth=0.8, label="A* waypoints")
    scale = 0.25 * max(float(np.ptp(w, axis=0).max()), 1e-3)
    ax.quiver(
        w[:, 0],
        w[:, 1],
        w[:, 2],
        -d[:, 0] * scale,
        -d[:, 1] * scale,
        -d[:, 2] * scale,
        color="0.5",
        linewidth=0.6,
        label="lower arm (reverse approach)",
    )
    ax.plot(curve[:, 0], curve[:, 1], curve[:, 2], color="black", linewidth=1.5, label="Bezier fit")
    ax.plot(c[:, 0], c[:, 1], c[:, 2], ":", color="tab:blue", marker="s", markersize=4, label="control points")
    ax.scatter(s[:, 0], s[:, 1], s[:, 2], color="tab:green", s=10, label="commanded poses")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(loc="upper left", fontsize="small")
    ax.set_title(f"approach path: {record['bezier']['length']:.3f} m, {record['duration']:.2f} s", fontsize="medium")
    return png(fig)


def write_path_png(record: Mapping[str, Any], path: str | os.PathLike[str], *, inputs: Sequence[str | os.PathLike[str]]) -> None:
    write_atomic(path, path_png(record), inputs=inputs)


__all__ = ["map_png", "path_png", "write_map_png", "write_path_png"]
