"""graspy's exceptions: one hierarchy for the library, the CLI maps it to exit status 2.

``GraspyError`` is the base class; ``MeshError`` (a mesh file is missing, unreadable, malformed
or unusable), ``HandError`` (a bad hand preset or file), ``InputError`` (an argument out of range)
and ``GraspsFileError`` (a malformed grasps file) derive from it.
"""

from graspy._core import GraspyError, HandError, InputError, MeshError


class GraspsFileError(GraspyError):
    """A grasps file is missing, not JSON, or does not follow the grasps schema."""


__all__ = ["GraspsFileError", "GraspyError", "HandError", "InputError", "MeshError"]
