"""Defaults the command line shows in its help, in a module of constants alone.

The CLI reads them here at start-up without importing the modules that use them
(`graspy.analysis` and its dataclasses, `graspy.stereo`), which `graspy plan --json` never
needs; each module re-exports its own. The core's are read from its table
(`graspy_core::defaults`, loaded with the package anyway); tests/test_defaults.py checks every
copy against it.
"""

from __future__ import annotations

from graspy import _core

_CORE = _core.core_defaults()

#: kg/m^3 (water).
DEFAULT_DENSITY = float(_CORE["density"])
#: Seed 000 section 6.1.4: k_s = 1 in (6.5) for robotic use.
DEFAULT_SOS_KS = float(_CORE["sos_ks"])
#: Seed 004's non-convexity threshold (support-surface properties).
DEFAULT_NON_CONVEXITY_THRESHOLD = float(_CORE["non_convexity_threshold"])

#: Seed 003's minContrast (notes/stereo-cns.md 1.1): sigma of the cns image, grey levels.
DEFAULT_MIN_CONTRAST = 10.0
#: Contour samples every this many pixels along the image contour (dense, notes 6.4).
DEFAULT_SPACING = float(_CORE["stereo.spacing"])
#: Weight of a contour sample outside the image in N_eff (notes 6.4's best setting).
DEFAULT_CLIPPED_WEIGHT = float(_CORE["stereo.clipped_weight"])
#: Refinement rounds (steps halve each round: 3, 1.5, 0.75, 0.375, 0.19 px). Five reach issue 6's
#: 90 % within 5 mm and 5 degrees from 5 mm starts where three did not (tests/test_stereo_trials.py).
DEFAULT_ITERATIONS = int(_CORE["stereo.iterations"])
#: Crease angle, degrees: edges between visible faces bending more than this are contours.
DEFAULT_CREASE_DEG = float(_CORE["stereo.crease_deg"])
#: `graspy detect` exits 1 unless its best pose's confidence reaches this (issue 22: how clearly
#: its normalised score beats the next distinct pose's, 1 - s2 / s1, docs/stereo.md): on issue
#: 22's test set (tests/stereo_testset.py, shipped objects) the correct detections reached
#: 0.17-0.72 and the wrong ones 0-0.68: at 0.55, 3 of 54 scenes gave a wrong pose with exit 0
#: (two of them near misses: 6 mm and 9 degrees, 12 mm), at 0.5 7 of 54.
DEFAULT_THRESHOLD = 0.55
