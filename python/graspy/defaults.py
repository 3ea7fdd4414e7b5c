"""Defaults the command line shows in its help, in a module of constants alone.

The CLI reads them here at start-up without importing the modules that use them
(`graspy.analysis` and its dataclasses, `graspy.stereo`), which `graspy plan --json` never
needs; each module re-exports its own.
"""

from __future__ import annotations

#: kg/m^3 (water).
DEFAULT_DENSITY = 1000.0

#: Seed 003's minContrast (notes/stereo-cns.md 1.1): sigma of the cns image, grey levels.
DEFAULT_MIN_CONTRAST = 10.0
#: Contour samples every this many pixels along the image contour (dense, notes 6.4).
DEFAULT_SPACING = 2.0
#: Weight of a contour sample outside the image in N_eff (notes 6.4's best setting).
DEFAULT_CLIPPED_WEIGHT = 1.0
#: Refinement rounds (steps halve each round: 3, 1.5, 0.75, 0.375, 0.19 px). Five reach issue 6's
#: 90 % within 5 mm and 5 degrees from 5 mm starts where three did not (tests/test_stereo_trials.py).
DEFAULT_ITERATIONS = 5
#: Crease angle, degrees: edges between visible faces bending more than this are contours.
DEFAULT_CREASE_DEG = 40.0
#: `graspy detect` exits 1 unless its best pose reaches this stereo response: searched over the
#: workspace's depths, empty scenes of `graspy render`'s moderate clutter reach 0.15-0.33 at sigma
#: 10 (tests/test_stereo_trials.py), box_c and cyl_j found on them 0.38-0.73, the cup 0.30-0.55
#: (its open top shows low-contrast rims); the notes' design (section 6.4) separated at about
#: 0.45; seed 003 tracks above 0.65, which needs higher contrast.
DEFAULT_THRESHOLD = 0.4
