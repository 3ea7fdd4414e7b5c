"""Where output goes: data on stdout (JSON or a rich table), everything else on stderr."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from rich.console import Console

from graspy.errors import InputError


def stdout_console() -> Console:
    return Console(file=sys.stdout, soft_wrap=True, highlight=False)


def stderr_console() -> Console:
    return Console(file=sys.stderr, soft_wrap=True, highlight=False)


def _finite(value: Any) -> Any:
    """JSON has no NaN or infinity; degenerate numbers become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def dumps(record: Any, *, indent: int | None = 2) -> str:
    """Strict JSON text (no NaN/Infinity)."""
    return json.dumps(_finite(record), indent=indent, allow_nan=False, ensure_ascii=False)


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()


def write_atomic(path: str | os.PathLike[str], text: str | bytes, *, inputs: list[str] = []) -> None:
    """Write `text` to `path` through a temporary file and a rename, so a reader never sees a
    half-written file; refuse to overwrite any of `inputs`."""
    target = Path(path)
    for source in inputs:
        if target.exists() and same_file(target, source):
            raise InputError(f"{target}: refusing to overwrite an input file")
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(f"{target}: output directory {directory} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    try:
        data = text.encode("utf-8") if isinstance(text, str) else text
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_npy_atomic(path: str, array: Any, *, inputs: list[str] = []) -> None:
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
