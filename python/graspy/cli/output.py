"""Where output goes: data on stdout (JSON or a rich table), everything else on stderr."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rich.console import Console

    from graspy.mesh import MeshWarning

# Re-exported: they moved to graspy.io so that the library need not import the CLI.
from graspy.io import dumps as dumps
from graspy.io import same_file as same_file
from graspy.io import write_atomic as write_atomic


# rich is imported when a console is first wanted: a --json run that prints nothing else never
# pays for it (about 15 ms of the command's start).
def stdout_console() -> Console:
    from rich.console import Console

    return Console(file=sys.stdout, soft_wrap=True, highlight=False)


def stderr_console() -> Console:
    from rich.console import Console

    return Console(file=sys.stderr, soft_wrap=True, highlight=False)


def write_npy_atomic(path: str, array: Any, *, inputs: Sequence[str] = ()) -> None:
    """A numpy array to a .npy file, through a temporary file and a rename."""
    import io

    import numpy as np

    buffer = io.BytesIO()
    np.save(buffer, array)
    write_atomic(path, buffer.getvalue(), inputs=inputs)


def emit_text(text: str, output: str | None, inputs: list[str]) -> None:
    """Text to stdout, or atomically to `output`."""
    if output is None or output == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        write_atomic(output, text, inputs=inputs)


def emit_json(record: Any, output: str | None, inputs: list[str]) -> None:
    """A JSON record to stdout, or atomically to `output`."""
    emit_text(dumps(record) + "\n", output, inputs)


def table_printers() -> Any:
    """graspy.cli.tables, imported when a table is printed (rich's tables cost about 20 ms of
    every command's start, and --json runs print none)."""
    from graspy.cli import tables

    return tables


def print_warnings(source: str, warnings: list[MeshWarning], quiet: int) -> None:
    # No console (rich, about 15 ms) when there is nothing to print.
    if quiet >= 2 or not warnings:
        return
    console = stderr_console()
    for w in warnings:
        console.print(f"graspy: warning: {source}: {w.message}", markup=False)
