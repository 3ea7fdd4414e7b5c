"""graspy's exceptions: one hierarchy for the library, the CLI maps it to exit status 2.

``GraspyError`` is the base class; ``MeshError`` (a mesh file is missing, unreadable, malformed
or unusable), ``HandError`` (a bad hand preset or file), ``InputError`` (an argument out of range)
and ``GraspsFileError`` (a malformed grasps file) derive from it.

A file that is missing, or that may not be read, raises a class that is also Python's
``FileNotFoundError`` or ``PermissionError`` (as polars does), so that ``except
FileNotFoundError`` works as it does for ``open``: ``MeshFileNotFoundError`` is a ``MeshError``
and a ``FileNotFoundError``, and so on for each family. The message stays graspy's one line
(``errno`` and ``filename`` are not set).
"""

from graspy._core import GraspyError, HandError, InputError, MeshError, MeshFileNotFoundError, MeshPermissionError


class GraspsFileError(GraspyError):
    """A grasps file is missing, not JSON, or does not follow the grasps schema."""


class InputFileNotFoundError(InputError, FileNotFoundError):
    """An input file (a contour, a calibration, an image, a run file, ...) does not exist."""


class InputPermissionError(InputError, PermissionError):
    """An input file may not be read."""


class GraspsFileNotFoundError(GraspsFileError, FileNotFoundError):
    """A grasps file does not exist."""


class GraspsFilePermissionError(GraspsFileError, PermissionError):
    """A grasps file may not be read."""


class HandFileNotFoundError(HandError, FileNotFoundError):
    """A hand is neither a preset's name nor an existing file."""


class HandPermissionError(HandError, PermissionError):
    """A hand file may not be read."""


__all__ = [
    "GraspsFileError",
    "GraspsFileNotFoundError",
    "GraspsFilePermissionError",
    "GraspyError",
    "HandError",
    "HandFileNotFoundError",
    "HandPermissionError",
    "InputError",
    "InputFileNotFoundError",
    "InputPermissionError",
    "MeshError",
    "MeshFileNotFoundError",
    "MeshPermissionError",
]
