"""Pictures of ``graspy bench`` runs (``--png``): the score distribution of every object's kept
grasps, the time per object by stage, and for ``graspy bench compare --png`` best epsilon and
time per object of run B against run A. matplotlib (Agg) is the optional ``view`` extra."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from graspy.io import write_atomic
from graspy.plotting import agg_figure as _figure
from graspy.plotting import optional_module
from graspy.plotting import png as _png

#: Stages of a record's timings, in the order they run.
STAGES = ("load", "analyze", "plan", "score")


def require_matplotlib() -> None:
    """Raises InputError with the install hint when matplotlib is missing."""
    optional_module("matplotlib.backends.backend_agg")


def _epsilons(run_dir: Path, record: dict[str, Any]) -> list[float]:
    if record.get("status") != "ok" or not record.get("grasps_file"):
        return []
    try:
        document = json.loads((run_dir / record["grasps_file"]).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    return [float(g.get("scores", {}).get("epsilon") or 0.0) for g in document.get("grasps", [])]


def _height(count: int) -> float:
    return min(2.0 + 0.28 * count, 60.0)


def scores_png(run_dir: str | os.PathLike[str], records: Sequence[dict[str, Any]]) -> bytes:
    """Box plots of epsilon over each object's kept grasps (one row per object, by name)."""
    base = Path(run_dir)
    names = [r["name"] for r in records]
    data = [_epsilons(base, r) for r in records]
    fig = _figure(8.0, _height(len(records)))
    ax = fig.add_subplot()
    positions = list(range(len(records), 0, -1))
    shown = [(d, p) for d, p in zip(data, positions) if d]
    if shown:
        ax.boxplot(
            [d for d, _ in shown],
            positions=[p for _, p in shown],
            orientation="horizontal",
            widths=0.6,
            showfliers=True,
            flierprops={"markersize": 3},
        )
    for d, p, r in zip(data, positions, records):
        if not d:
            ax.text(0.0, p, "  " + ("error" if r.get("status") != "ok" else "no grasp"), va="center", fontsize="small", color="tab:red")
    ax.set_yticks(positions, names, fontsize="small")
    ax.set_ylim(0.3, len(records) + 0.7)
    ax.set_xlabel("epsilon (L1 Ferrari-Canny) of the kept grasps")
    ax.grid(axis="x", alpha=0.3)
    ax.set_title("score distribution per object", fontsize="medium")
    return _png(fig)


def times_png(records: Sequence[dict[str, Any]]) -> bytes:
    """Each object's time, stacked by stage (load, analyze, plan, score)."""
    names = [r["name"] for r in records]
    fig = _figure(8.0, _height(len(records)))
    ax = fig.add_subplot()
    positions = list(range(len(records), 0, -1))
    left = [0.0] * len(records)
    for stage in STAGES:
        widths = [float((r.get("timings") or {}).get(stage) or 0.0) for r in records]
        ax.barh(positions, widths, left=left, height=0.6, label=stage)
        left = [a + b for a, b in zip(left, widths)]
    ax.set_yticks(positions, names, fontsize="small")
    ax.set_ylim(0.3, len(records) + 0.7)
    ax.set_xlabel("time per object, s")
    ax.grid(axis="x", alpha=0.3)
    fig.legend(fontsize="small", loc="outside lower center", ncols=len(STAGES))
    ax.set_title("time per object by stage", fontsize="medium")
    return _png(fig)


def write_run_pngs(run_dir: str | os.PathLike[str], records: Sequence[dict[str, Any]]) -> list[Path]:
    """Writes RUN_DIR/scores.png and RUN_DIR/times.png; returns their paths."""
    base = Path(run_dir)
    out = [base / "scores.png", base / "times.png"]
    write_atomic(out[0], scores_png(base, records))
    write_atomic(out[1], times_png(records))
    return out


def compare_png(comparison: dict[str, Any]) -> bytes:
    """Two panels: each object's best epsilon in B against A, and its time in B against A."""
    rows = comparison["objects"]
    fig = _figure(10.0, 4.8)
    for index, (key, label, log) in enumerate((("best_epsilon", "best epsilon", False), ("time", "time per object, s", True))):
        ax = fig.add_subplot(1, 2, index + 1)
        pairs = [(r[key]["a"], r[key]["b"]) for r in rows if r[key]["a"] is not None and r[key]["b"] is not None]
        if log:
            pairs = [(a, b) for a, b in pairs if a > 0 and b > 0]
        if pairs:
            xs, ys = zip(*pairs)
            ax.scatter(xs, ys, s=14)
            low, high = min(min(xs), min(ys)), max(max(xs), max(ys))
            ax.plot([low, high], [low, high], color="grey", linewidth=0.8, linestyle="--")
        if log:
            ax.set_xscale("log")
            ax.set_yscale("log")
        ax.set_xlabel(f"A: {label}")
        ax.set_ylabel(f"B: {label}")
        ax.grid(alpha=0.3)
        ax.set_title(f"{label}, {len(pairs)} objects", fontsize="medium")
    fig.suptitle(f"A = {comparison['a']}   B = {comparison['b']}", fontsize="small")
    return _png(fig)


def write_compare_png(comparison: dict[str, Any], path: str | os.PathLike[str], *, inputs: Sequence[str | os.PathLike[str]] = ()) -> None:
    write_atomic(path, compare_png(comparison), inputs=inputs)


__all__ = ["compare_png", "require_matplotlib", "scores_png", "times_png", "write_compare_png", "write_run_pngs"]
