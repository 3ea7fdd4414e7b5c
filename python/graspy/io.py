"""Reading input files with one-line errors, strict JSON text, and writing files safely:
through a temporary file and a rename, never over an input.

Used by the CLI's outputs and by the library's readers and writers; part of the library so that
the API does not depend on the CLI.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import stat
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, BinaryIO

import orjson

from graspy.errors import InputError, InputFileNotFoundError, InputPermissionError


def read_text(path: str | os.PathLike[str]) -> str:
    """A UTF-8 text file.

    Raises
    ------
    InputError : "PATH: cannot read file: ..." (missing, a directory, not UTF-8, ...); a missing
        file's is also a FileNotFoundError, an unreadable one's a PermissionError.
    """
    name = os.fspath(path)
    try:
        data = read_regular_file(name)
        return data.decode("utf-8")
    except FileNotFoundError:
        raise InputFileNotFoundError(f"{name}: cannot read file: no such file") from None
    except PermissionError:
        raise InputPermissionError(f"{name}: cannot read file: permission denied") from None
    except UnicodeDecodeError as error:
        raise InputError(f"{name}: cannot read file: not UTF-8 text ({error.reason} at byte {error.start})") from None
    except OSError as error:
        raise InputError(f"{name}: cannot read file: {_os_reason(error)}") from None


def read_regular_file(path: str | os.PathLike[str]) -> bytes:
    """The bytes of a regular file (after symlinks). Opened without blocking and checked on
    the descriptor, so a FIFO (which would wait for a writer) or a device (``/dev/zero`` never
    ends) is refused, as the mesh readers refuse them.

    Raises
    ------
    OSError : the file cannot be opened or read, or is not a regular file (``EINVAL``, with
        the kind of file as its message).
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = (
                "is a directory"
                if stat.S_ISDIR(mode)
                else "is a FIFO (named pipe), not a regular file"
                if stat.S_ISFIFO(mode)
                else "is a device, not a regular file"
                if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
                else "is not a regular file"
            )
            raise OSError(errno.EINVAL, kind)
        chunks = []
        while block := os.read(fd, 1 << 20):
            chunks.append(block)
        return b"".join(chunks)
    finally:
        os.close(fd)


def _os_reason(error: OSError) -> str:
    if error.errno == errno.ELOOP:
        return "too many levels of symbolic links (a symlink loop?)"
    if error.errno == errno.EACCES:
        return "permission denied"
    if error.errno == errno.EISDIR:
        return "is a directory"
    return error.strerror or str(error)


def parse_json(text: str, source: str) -> Any:
    """JSON text read from `source`; InputError "SOURCE: not valid JSON: ..." otherwise."""
    try:
        return json.loads(text)
    except ValueError as error:
        raise InputError(f"{source}: not valid JSON: {error}") from None
    except RecursionError:
        # '[' * 100000: the decoder recurses once per level.
        raise InputError(f"{source}: not valid JSON: nested too deeply") from None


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


def _write_target(path: str | os.PathLike[str]) -> Path:
    """Where writing `path` puts the data: a symlink's final target (so the link keeps pointing
    at the file it names, and that file is the one brought up to date; a dangling link's target
    is created, as open() would), else `path` itself.

    Raises
    ------
    InputError : a symlink loop.
    """
    target = Path(path)
    if not target.is_symlink():
        return target
    try:
        os.stat(target)
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise InputError(f"{target}: cannot write: a symlink loop") from None
    return Path(os.path.realpath(target))


def check_output(path: str | os.PathLike[str]) -> str:
    """Refuse, before any work is done, an output target that :func:`write_atomic` could not
    write: an empty name, a directory, something that is not a regular file (a device, a FIFO:
    a rename would replace it), a missing or unwritable directory (``/proc``, a read-only
    file system), a symlink loop. The check creates and removes a temporary file beside the
    target. Returns the path as given.

    Raises
    ------
    InputError : one line naming the target and the problem.
    """
    name = os.fspath(path)
    if not name.strip():
        raise InputError(f"'{name}': an empty file name")
    target = _write_target(name)
    if target.is_dir():
        raise InputError(f"{name}: is a directory")
    if target.exists() and not target.is_file():
        raise InputError(f"{name}: not a regular file (a device or a FIFO?); graspy replaces output files, so it writes only to files")
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(f"{name}: output directory {directory} does not exist")
    try:
        fd, tmp = _create_beside(target, directory)
        os.close(fd)
        os.unlink(tmp)
    except OSError as error:
        raise InputError(f"{name}: cannot write in {directory}: {error.strerror or error}") from None
    return name


def check_output_dir(path: str | os.PathLike[str]) -> str:
    """Like :func:`check_output`, for an output directory (created if missing): it must be a
    directory, or not exist below a writable one. Returns the path as given."""
    name = os.fspath(path)
    if not name.strip():
        raise InputError(f"'{name}': an empty directory name")
    d = Path(name)
    if d.exists() and not d.is_dir():
        raise InputError(f"{name}: not a directory")
    existing = d
    while not existing.exists():
        if existing.is_symlink():  # dangling: mkdir would fail
            raise InputError(f"{name}: {existing} is a dangling symlink")
        existing = existing.parent if str(existing.parent) != str(existing) else Path(".")
    if not existing.is_dir():
        raise InputError(f"{name}: {existing} is not a directory")
    try:
        fd, tmp = _create_beside(Path("probe"), existing)
        os.close(fd)
        os.unlink(tmp)
    except OSError as error:
        raise InputError(f"{name}: cannot write in {existing}: {error.strerror or error}") from None
    return name


def write_atomic(path: str | os.PathLike[str], text: str | bytes, *, inputs: Sequence[str | os.PathLike[str]] = ()) -> None:
    """Write `text` (UTF-8 when a str) to `path` through a temporary file in the same directory
    and a rename, so a reader never sees a half-written file; refuse to overwrite any of `inputs`.
    A symlink is written through: its target gets the data and the link stays.

    Raises
    ------
    InputError : `path` is one of `inputs`, its directory does not exist, or it cannot be
        written (one line naming it and the reason).
    """
    with atomic_writer(path, inputs=inputs) as handle:
        handle.write(text.encode("utf-8") if isinstance(text, str) else text)


@contextlib.contextmanager
def atomic_writer(path: str | os.PathLike[str], *, inputs: Sequence[str | os.PathLike[str]] = ()) -> Iterator[BinaryIO]:
    """A binary file handle whose bytes replace `path` when the block ends normally (through a
    temporary file in the same directory, synced, and a rename), and vanish when it raises
    (Ctrl-C included): :func:`write_atomic` for output written piece by piece."""
    shown = Path(path)
    target = _write_target(path)
    for source in inputs:
        if target.exists() and same_file(target, source):
            raise InputError(f"{shown}: refusing to overwrite an input file")
    if target.is_dir():
        raise InputError(f"{shown}: cannot write: is a directory")
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(f"{shown}: output directory {directory} does not exist")
    try:
        fd, tmp = _create_beside(target, directory)
    except OSError as error:
        raise InputError(f"{shown}: cannot write in {directory}: {error.strerror or error}") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException as error:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(error, OSError):
            raise InputError(f"{shown}: cannot write: {error.strerror or error}") from None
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


__all__ = ["check_output", "check_output_dir", "same_file", "write_atomic"]
