"""The size-sensitivity curve of ``graspy validate --png`` (seed 002 Fig. 9): the
leave-one-grasp-out error under each error table against the training-set size, with one
standard deviation over the random subsets. matplotlib (Agg) is the optional ``view`` extra."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

from graspy.io import write_atomic
from graspy.plotting import agg_figure, png


def png_bytes(validation: Mapping[str, Any]) -> bytes:
    curve = validation["size_sensitivity"]
    fig = agg_figure(7.0, 4.5)
    ax = fig.add_subplot()
    sizes = curve["sizes"]
    for name, e in curve["error"].items():
        mean, std = e["mean"], e["std"]
        ax.plot(sizes, mean, marker="o", label=f"criterion {name}")
        ax.fill_between(sizes, [m - s for m, s in zip(mean, std)], [m + s for m, s in zip(mean, std)], alpha=0.2)
    ax.set_xlabel("training-set size (executed grasps)")
    ax.set_ylabel("leave-one-grasp-out error")
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(
        f"{os.path.basename(str(validation['experience']))}: K = {validation['k']}, T = {validation['t']:g}, {curve['repeats']} repeats",
        fontsize="medium",
    )
    return png(fig)


def write_size_curve(validation: Mapping[str, Any], path: str | os.PathLike[str], *, inputs: Sequence[str | os.PathLike[str]]) -> None:
    """Write the size-sensitivity curve of a :func:`graspy.reliability.validate` result as a PNG."""
    write_atomic(path, png_bytes(validation), inputs=inputs)


__all__ = ["png_bytes", "write_size_curve"]
