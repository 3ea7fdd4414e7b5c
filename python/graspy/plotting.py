"""What the optional pictures share: importing the ``view`` extra's packages with a one-line
error naming the install command, and matplotlib figures drawn off-screen (Agg) to PNG bytes."""

from __future__ import annotations

import importlib
import io
from typing import Any

from graspy.errors import InputError

INSTALL_HINT = "pip install 'graspy[view]'"


def optional_module(module: str, purpose: str = "a PNG picture") -> Any:
    """`module` of the optional ``view`` extra (plotly, matplotlib).

    Raises
    ------
    InputError : "PURPOSE needs PACKAGE, which is not installed: pip install 'graspy[view]'".
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        package = module.split(".")[0]
        raise InputError(f"{purpose} needs {package}, which is not installed: {INSTALL_HINT}") from None


def agg_figure(width: float, height: float) -> Any:
    """A matplotlib figure (inches, 100 dpi, constrained layout) on an Agg canvas."""
    figure_module = optional_module("matplotlib.figure")
    backend = optional_module("matplotlib.backends.backend_agg")
    fig = figure_module.Figure(figsize=(width, height), dpi=100, layout="constrained")
    backend.FigureCanvasAgg(fig)
    return fig


def png(fig: Any) -> bytes:
    """A figure as PNG bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


__all__ = ["INSTALL_HINT", "agg_figure", "optional_module", "png"]
