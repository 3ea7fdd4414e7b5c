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
from typing import TYPE_CHECKING

# numpy's OpenBLAS starts a thread per core when numpy is imported, and each spins for about
# 0.1 s (2^28 cycles) waiting for work before it sleeps. graspy's core then runs its own threads
# on every core, and the spinning took 0.1 s of CPU from a 0.35 s `graspy plan` on two cores. A
# 2^4-cycle timeout lets those threads sleep at once (BLAS stays multi-threaded, it only wakes
# them through the scheduler). Only before numpy is imported, and never over a value the user set.
if "numpy" not in _sys.modules:
    _os.environ.setdefault("OPENBLAS_THREAD_TIMEOUT", "4")

from graspy import _cpu  # noqa: E402

_cpu.check()

from graspy import quality
from graspy._core import __version__  # noqa: E402
from graspy.errors import GraspyError, HandError, InputError, MeshError
from graspy.exit_codes import ExitCode
from graspy.hands import Hand, hand_presets, load_hand
from graspy.mesh import Mesh, MeshReport, MeshWarning, load_mesh

# Imported here, not when first used: `graspy.plan` is the function, and importing the submodule
# after the package would set the package's attribute `plan` to the module instead.
from graspy.plan import PlanOptions, plan

# These modules (and the CLI's) import numpy only in the functions that use it, so neither
# `import graspy` nor `graspy plan --json` pays its 50-70 ms. graspy.analysis is imported when one
# of its names is first used (PEP 562); type checkers see the names here.
if TYPE_CHECKING:
    from graspy import analysis  # noqa: F401
    from graspy.analysis import Analysis, analyze, cip_responses

#: name -> (module, attribute; None: the module itself).
_LAZY: dict[str, tuple[str, str | None]] = {
    "analysis": ("graspy.analysis", None),
    "Analysis": ("graspy.analysis", "Analysis"),
    "analyze": ("graspy.analysis", "analyze"),
    "cip_responses": ("graspy.analysis", "cip_responses"),
}


def __getattr__(name: str) -> object:
    try:
        module_name, attribute = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    import importlib

    module = importlib.import_module(module_name)
    value = module if attribute is None else getattr(module, attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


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
