"""graspy: analyse object meshes, plan robot grasps and score grasp sets.

The geometry runs in a Rust core (``graspy._core``); this package is its typed Python API and
the ``graspy`` command line (:mod:`graspy.cli`).

>>> import graspy
>>> mesh = graspy.load_mesh("objects/cup.obj")            # doctest: +SKIP
>>> graspy.analyze(mesh).shape_class                      # doctest: +SKIP
'flat'
"""

import os as _os
import sys as _sys

# numpy's OpenBLAS starts a thread per core when numpy is imported, and each spins for about
# 0.1 s (2^28 cycles) waiting for work before it sleeps. graspy's core then runs its own threads
# on every core, and the spinning took 0.1 s of CPU from a 0.35 s `graspy plan` on two cores. A
# 2^4-cycle timeout lets those threads sleep at once (BLAS stays multi-threaded, it only wakes
# them through the scheduler). Only before numpy is imported, and never over a value the user set.
if "numpy" not in _sys.modules:
    _os.environ.setdefault("OPENBLAS_THREAD_TIMEOUT", "4")

from graspy import _cpu  # noqa: E402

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
