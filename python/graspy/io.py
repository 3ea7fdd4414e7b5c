"""Writing files safely: through a temporary file and a rename, never over an input.

Used by the CLI's outputs and by :mod:`graspy.view`; part of the library so that the API does
not depend on the CLI.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

from graspy.errors import InputError


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether `a` and `b` name the same file (by inode when both exist, else by resolved path)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()


def write_atomic(
    path: str | os.PathLike[str], text: str | bytes, *, inputs: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """Write `text` (UTF-8 when a str) to `path` through a temporary file in the same directory
    and a rename, so a reader never sees a half-written file; refuse to overwrite any of `inputs`.

    Raises
    ------
    InputError : `path` is one of `inputs`, or its directory does not exist.
    """
    target = Path(path)
    for source in inputs:
        if target.exists() and same_file(target, source):
            raise InputError(f"{target}: refusing to overwrite an input file")
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(f"{target}: output directory {directory} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    try:
        # mkstemp makes the file private (0600); an output gets the mode a plain open() would give.
        os.fchmod(fd, 0o666 & ~_umask())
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


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


__all__ = ["same_file", "write_atomic"]
