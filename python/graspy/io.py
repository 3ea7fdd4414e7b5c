"""Reading input files with one-line errors, strict JSON text, and writing files safely:
through a temporary file and a rename, never over an input.

Used by the CLI's outputs and by the library's readers and writers; part of the library so that
the API does not depend on the CLI.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import orjson

from graspy.errors import InputError


def read_text(path: str | os.PathLike[str]) -> str:
    """A UTF-8 text file.

    Raises
    ------
    InputError : "PATH: cannot read file: ..." (missing, a directory, not UTF-8, ...).
    """
    name = os.fspath(path)
    try:
        return Path(name).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{name}: cannot read file: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{name}: cannot read file: {error}") from None


def parse_json(text: str, source: str) -> Any:
    """JSON text read from `source`; InputError "SOURCE: not valid JSON: ..." otherwise."""
    try:
        return json.loads(text)
    except ValueError as error:
        raise InputError(f"{source}: not valid JSON: {error}") from None


def read_json(path: str | os.PathLike[str]) -> Any:
    """A JSON file, with the errors of :func:`read_text` and :func:`parse_json`."""
    return parse_json(read_text(path), os.fspath(path))


def dumps(record: Any, *, indent: int | None = 2) -> str:
    """Strict JSON text, UTF-8, indented by two spaces (`indent` None: compact, one line).

    JSON has no NaN or infinity: orjson writes degenerate numbers as null. orjson (written in
    Rust) rather than the standard library: with an indent, `json.dumps` falls back to its
    pure-Python encoder, which took 25-37 ms of a 1,000-candidate `graspy plan --json`; orjson
    takes 1-2 ms. Numpy arrays and scalars are written as lists and numbers; keys that are not
    strings are written as strings, as `json.dumps` does.
    """
    option = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
    if indent:
        option |= orjson.OPT_INDENT_2
    return orjson.dumps(record, option=option).decode("utf-8")


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether `a` and `b` name the same file (by inode when both exist, else by resolved path)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()


def write_atomic(path: str | os.PathLike[str], text: str | bytes, *, inputs: Sequence[str | os.PathLike[str]] = ()) -> None:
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
    data = text.encode("utf-8") if isinstance(text, str) else text
    fd, tmp = _create_beside(target, directory)
    try:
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


def _create_beside(target: Path, directory: Path) -> tuple[int, str]:
    """A new file in `directory` for `target`'s content, created exclusively, with the mode a
    plain open() gives (0666 less the umask). Not tempfile.mkstemp: importing tempfile (shutil,
    random, bz2, lzma) took 10 ms of every command's start, and its files are private (0600)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        name = os.path.join(directory, f".{target.name}.{os.getpid()}.{os.urandom(6).hex()}.tmp")
        try:
            return os.open(name, flags, 0o666), name
        except FileExistsError:
            continue
    raise FileExistsError(f"{directory}: no free temporary name for {target.name}")


__all__ = ["same_file", "write_atomic"]
