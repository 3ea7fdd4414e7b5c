"""graspy: analyse object meshes, plan robot grasps and score grasp sets.

The geometry runs in a Rust core (``graspy._core``); this package is its typed Python API and
the ``graspy`` command line (:mod:`graspy.cli`).

>>> import graspy
>>> mesh = graspy.load_mesh("objects/cup.obj")            # doctest: +SKIP
>>> graspy.analyze(mesh).shape_class                      # doctest: +SKIP
'flat'
"""

from graspy import _cpu

_cpu.check()

from graspy._core import __version__  # noqa: E402
from graspy import quality
from graspy.analysis import Analysis, analyze, cip_responses
from graspy.errors import GraspyError, HandError, InputError, MeshError
from graspy.exit_codes import ExitCode
from graspy.hands import Hand, hand_presets, load_hand
from graspy.mesh import Mesh, MeshReport, MeshWarning, load_mesh
from graspy.plan import PlanOptions, plan

__all__ = [
    "Analysis",
    "ExitCode",
    "GraspyError",
    "Hand",
    "HandError",
    "InputError",
    "Mesh",
    "MeshError",
    "MeshReport",
    "MeshWarning",
    "PlanOptions",
    "__version__",
    "analyze",
    "cip_responses",
    "hand_presets",
    "load_hand",
    "load_mesh",
    "plan",
    "quality",
]
