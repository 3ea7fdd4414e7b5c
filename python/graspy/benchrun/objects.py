"""The object set of a run: folders, globs, mesh files and list files expanded into named meshes,
and the file hash that is half of each object's resume key."""

from __future__ import annotations

import glob
import hashlib
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from graspy.errors import InputError

#: The mesh formats graspy reads; a folder is searched (recursively) for these.
MESH_SUFFIXES = (".obj", ".stl", ".ply")


@dataclass(frozen=True)
class BenchObject:
    """One mesh of the set: a name unique in the set (stable across runs of the same inputs:
    its path relative to the folder, glob or list file it came from) and its path."""

    name: str
    path: str

    @property
    def stem(self) -> str:
        """The file name under ``records/`` and ``grasps/`` (without ``.json``)."""
        return file_stem(self.name)


def file_stem(name: str) -> str:
    """A safe file name for an object name: ``/`` becomes ``__``; anything else outside
    ``[A-Za-z0-9._-]`` (or a leading dot) makes it ``_`` plus a short hash of the name."""
    flat = name.replace("\\", "/").replace("/", "__")
    safe = re.sub(r"[^A-Za-z0-9._-]", "_", flat)
    if safe != flat or safe.startswith(".") or not safe:
        safe = safe.lstrip(".") + "-" + hashlib.sha256(name.encode("utf-8")).hexdigest()[:8]
    return safe


def _is_mesh(path: Path) -> bool:
    return path.suffix.lower() in MESH_SUFFIXES


def _has_magic(text: str) -> bool:
    return any(c in text for c in "*?[")


def _walk_dir(root: Path) -> list[Path]:
    out = []
    for directory, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for f in sorted(files):
            p = Path(directory) / f
            if _is_mesh(p) and not f.startswith("."):
                out.append(p)
    return out


def _glob_root(pattern: str) -> Path:
    parts = Path(pattern).parts
    root: list[str] = []
    for part in parts:
        if _has_magic(part):
            break
        root.append(part)
    return Path(*root) if root else Path(".")


def _rel(path: Path, root: Path) -> str:
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except (ValueError, OSError, RuntimeError):
        pass
    # A symlink out of the folder (to /dev/zero, say) or a symlink loop (RuntimeError before
    # Python 3.13): named where it was found; loading it gives its record a one-line error.
    try:
        return Path(os.path.abspath(path)).relative_to(os.path.abspath(root)).as_posix()
    except ValueError:
        return path.as_posix()


def _expand(spec: str, *, base: Path | None, source: str, strict: bool) -> list[tuple[str, Path]]:
    """(name, path) pairs of one folder, glob, mesh file or list file."""
    path = Path(os.path.expanduser(spec))
    if base is not None and not path.is_absolute():
        path = base / path
    text = str(path)
    if _has_magic(spec):
        matches = sorted(Path(m) for m in glob.glob(text, recursive=True))
        # Not only regular files: a FIFO or a device named like a mesh gets a record saying
        # what it is, as it does in a folder.
        found = [m for m in matches if not m.is_dir() and _is_mesh(m)]
        for m in matches:
            if m.is_dir():
                found += _walk_dir(m)
        if not found and strict:
            raise InputError(f"{source}: no .obj, .stl or .ply file matches")
        # Names: relative to the list file's folder inside a list file, else to the glob's fixed part.
        root = base if base is not None else _glob_root(text)
        return [(_rel(p, root), p) for p in sorted(set(found))]
    if path.is_dir():
        found = _walk_dir(path)
        if not found and strict:
            raise InputError(f"{source}: no .obj, .stl or .ply file in this folder")
        return [(_rel(p, base if base is not None else path), p) for p in found]
    if path.is_file() and not _is_mesh(path):
        return _read_list(path, source)
    if path.exists() or not strict:
        # A mesh file (or, inside a list file, a listed path that is missing: its record says so).
        return [(path.name if base is None else _rel(path, base), path)]
    if path.is_symlink():
        raise InputError(f"{source}: a symlink loop, or a symlink to nothing")
    raise InputError(f"{source}: no such file or directory")


def _read_list(path: Path, source: str) -> list[tuple[str, Path]]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{source}: cannot read list file: {exc}") from None
    out: list[tuple[str, Path]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        item = line.strip()
        if not item or item.startswith("#"):
            continue
        if "\0" in item:
            raise InputError(f"{source}: line {number}: not a path")
        out += _expand(item, base=path.parent, source=f"{source}: line {number}: {item}", strict=False)
    if not out:
        raise InputError(f"{source}: the list file names no mesh")
    return out


def discover(sources: Sequence[str | os.PathLike[str]]) -> list[BenchObject]:
    """The meshes of `sources`: folders (searched recursively for .obj, .stl and .ply files),
    globs (``objects/*.obj``, ``set/**/*.ply``), mesh files, or list files (one path, folder or
    glob per line, relative to the list file; ``#`` starts a comment). Ordered by name.

    Raises
    ------
    InputError : a source does not exist, or matches no mesh.
    """
    if not sources:
        raise InputError("no objects: give a folder, a glob or a list file")
    pairs: list[tuple[str, Path]] = []
    for spec in sources:
        text = os.fspath(spec)
        pairs += _expand(text, base=None, source=text, strict=True)
    seen: dict[str, str] = {}
    taken: dict[str, str] = {}
    objects: list[BenchObject] = []
    for name, path in pairs:
        key = os.path.abspath(path)
        if key in seen:
            continue
        if name in taken:
            # Two inputs hold the same relative name: name both by the full path instead.
            name = Path(key).as_posix().lstrip("/")
        seen[key] = name
        taken[name] = key
        objects.append(BenchObject(name=name, path=str(path)))
    return sorted(objects, key=lambda o: o.name)


def file_sha256(path: str | os.PathLike[str]) -> str | None:
    """The file's SHA-256 (hex), or None when it cannot be read or is not a regular file.

    Opened without blocking and checked on the descriptor: a FIFO would block the hashing
    thread until a writer came, and ``/dev/zero`` never ends (the object's load then says
    what the file is)."""
    import stat

    digest = hashlib.sha256()
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        with os.fdopen(fd, "rb", closefd=False) as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return None
    finally:
        os.close(fd)
    return digest.hexdigest()
