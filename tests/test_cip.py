"""SOS (seed 000 eq. 6.5) and AOS (eq. 6.10) responses, against the formulas written out here.

Sizes in the formulas are millimetres, H = 150 mm. graspy takes extents in metres, descending
e1 >= e2 >= e3: SOS uses (a, b, c) = (e1, e2, e3); AOS uses c = e1 (long), a = e2, b = e3.
"""

from __future__ import annotations

import graspy
import numpy as np
import pytest
from oracles import box_mesh

H = 150.0
TOL = 1e-12


def sos(a, b, c, H=H, ks=1.0):
    """Seed 000 eq. (6.5) (k_s = 2 there; section 6.1.4 uses k_s = 1)."""
    a, b, c = (np.asarray(x, dtype=float) for x in (a, b, c))
    return 1.0 - ((a - b) / (a + b)) ** ks - 0.03 * c / (a + b) - 0.5 / (1.0 + np.exp(-0.04 * (c - H)))


def aos(a, b, c, H=H):
    """Seed 000 eq. (6.10): c the long dimension, a >= b the two others."""
    a, b, c = (np.asarray(x, dtype=float) for x in (a, b, c))
    return 1.0 - (a - b) / (a + b) - 0.37 * a / c - 0.5 / (1.0 + np.exp(-0.04 * (a - H)))


def graspy_cip(e1, e2, e3, hand_size=0.15, ks=1.0):
    """graspy's (SOS, AOS) for extents given in mm (descending)."""
    ext = np.column_stack(np.broadcast_arrays(e1, e2, e3)).astype(float) / 1000.0
    assert np.all(np.diff(ext, axis=1) <= 0)
    out = np.asarray(graspy.cip_responses(ext, hand_size=hand_size, sos_ks=ks))
    assert out.shape == (len(ext), 2)
    return out[:, 0], out[:, 1]


def close(actual, expected, what):
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    err = np.abs(actual - expected)
    assert np.all(err <= TOL), f"{what}: max err {err.max():.3g}\ngraspy {actual}\nplain  {expected}"


KS = [1.0, 2.0]


# Fig. 6.6a: width response, b = 200 mm, c = 20 mm, a varied.
@pytest.mark.parametrize("ks", KS)
def test_fig_6_6a(ks):
    a = np.linspace(200.0, 400.0, 41)
    s, o = graspy_cip(a, 200.0, 20.0, ks=ks)
    close(s, sos(a, 200.0, 20.0, ks=ks), "SOS Fig 6.6a")
    close(o, aos(200.0, 20.0, a), "AOS at Fig 6.6a dimensions")
    # SOS is maximal for equal major sides and falls as a departs from b.
    assert np.all(np.diff(s) < 0)


# Fig. 6.6b: thickness response, a = b = 200 mm, c varied.
@pytest.mark.parametrize("ks", KS)
def test_fig_6_6b(ks):
    c = np.linspace(10.0, 200.0, 39)
    s, o = graspy_cip(200.0, 200.0, c, ks=ks)
    close(s, sos(200.0, 200.0, c, ks=ks), "SOS Fig 6.6b")
    close(o, aos(200.0, c, 200.0), "AOS at Fig 6.6b dimensions")
    # Seed: SOS falls as the thickness c approaches (and passes) H.
    assert np.all(np.diff(s) < 0)
    below, above = s[c < H - 25], s[c > H + 25]
    assert below.min() > above.max()
    # Steepest fall around c = H (sigmoid symmetry point).
    slope = -np.diff(s) / np.diff(c)
    mid = 0.5 * (c[1:] + c[:-1])
    assert abs(mid[np.argmax(slope)] - H) <= 10.0


@pytest.mark.parametrize("ks", KS)
def test_fig_6_6b_beyond_b(ks):
    """c > 200 mm (up to the figure's 300 mm): descending extents make c the longest side, so
    graspy's SOS is the formula at (a, b, c) = (c, 200, 200)."""
    c = np.linspace(210.0, 300.0, 10)
    s, o = graspy_cip(c, 200.0, 200.0, ks=ks)
    close(s, sos(c, 200.0, 200.0, ks=ks), "SOS, c > b")
    close(o, aos(200.0, 200.0, c), "AOS, c > b")


# Fig. 6.7a: width response, c = 300 mm, a = b varied.
@pytest.mark.parametrize("ks", KS)
def test_fig_6_7a(ks):
    a = np.linspace(20.0, 200.0, 37)
    s, o = graspy_cip(300.0, a, a, ks=ks)
    close(o, aos(a, a, 300.0), "AOS Fig 6.7a")
    close(s, sos(300.0, a, a, ks=ks), "SOS at Fig 6.7a dimensions")
    # Seed (Fig 6.4a/6.7a): AOS response falls as the width grows.
    assert np.all(np.diff(o) < 0)


# Fig. 6.7b: length response, a = b = 80 mm, c varied.
@pytest.mark.parametrize("ks", KS)
def test_fig_6_7b(ks):
    c = np.linspace(80.0, 500.0, 43)
    s, o = graspy_cip(c, 80.0, 80.0, ks=ks)
    close(o, aos(80.0, 80.0, c), "AOS Fig 6.7b")
    close(s, sos(c, 80.0, 80.0, ks=ks), "SOS at Fig 6.7b dimensions")
    # Seed: "the response grows when increasing c".
    assert np.all(np.diff(o) > 0)


def test_aos_independent_of_sos_ks():
    ext = np.array([[0.3, 0.08, 0.05], [0.2, 0.2, 0.02], [0.1, 0.09, 0.01]])
    one = np.asarray(graspy.cip_responses(ext, sos_ks=1.0))
    two = np.asarray(graspy.cip_responses(ext, sos_ks=2.0))
    np.testing.assert_array_equal(one[:, 1], two[:, 1])
    e = ext * 1000
    close(one[:, 0], sos(e[:, 0], e[:, 1], e[:, 2], ks=1.0), "SOS ks=1")
    close(two[:, 0], sos(e[:, 0], e[:, 1], e[:, 2], ks=2.0), "SOS ks=2")


@pytest.mark.parametrize("hand_size", [0.1, 0.15, 0.2])
def test_hand_size(hand_size):
    Hmm = hand_size * 1000.0
    e = np.array([[300.0, 80.0, 80.0], [200.0, 200.0, 20.0], [250.0, 50.0, 40.0], [160.0, 120.0, 110.0]])
    s, o = graspy_cip(e[:, 0], e[:, 1], e[:, 2], hand_size=hand_size, ks=2.0)
    close(s, sos(e[:, 0], e[:, 1], e[:, 2], H=Hmm, ks=2.0), f"SOS H={Hmm}")
    close(o, aos(e[:, 1], e[:, 2], e[:, 0], H=Hmm), f"AOS H={Hmm}")


def test_single_row():
    out = np.asarray(graspy.cip_responses([0.25, 0.05, 0.04]))
    assert out.shape == (1, 2)
    close(out[0], [sos(250.0, 50.0, 40.0), aos(50.0, 40.0, 250.0)], "single row")


# graspy.analyze on box meshes: extents of a box are its sides exactly.
BOXES = [(0.25, 0.05, 0.04), (0.2, 0.2, 0.02), (0.12, 0.08, 0.04), (0.3, 0.08, 0.08)]


@pytest.mark.parametrize("dims", BOXES, ids=lambda d: "x".join(f"{x * 100:g}" for x in d))
@pytest.mark.parametrize(
    "kwargs",
    [{}, {"hand_size": 0.1}, {"sos_ks": 2.0}, {"hand_size": 0.1, "sos_ks": 2.0}],
    ids=["default", "H=0.1", "ks=2", "H=0.1,ks=2"],
)
def test_analyze_box(dims, kwargs):
    v, f = box_mesh(dims, center=(0.01, 0.02, dims[2] / 2))
    a = graspy.analyze(graspy.Mesh.from_arrays(v, f), **kwargs)
    Hm = kwargs.get("hand_size", 0.15) * 1000.0
    ks = kwargs.get("sos_ks", 1.0)
    A, B, C = (x * 1000.0 for x in dims)
    np.testing.assert_allclose(a.extents, dims, rtol=0, atol=1e-14)
    close(a.sos, sos(A, B, C, H=Hm, ks=ks), "analyze SOS")
    close(a.aos, aos(B, C, A, H=Hm), "analyze AOS")
    close(a.cip.sos, a.sos, "cip.sos")
    close(a.cip.aos, a.aos, "cip.aos")
    assert a.cip.hand_size == pytest.approx(Hm / 1000.0, abs=1e-15)
    assert a.cip.sos_ks == ks
    # Inhibition terms, eqs. 6.1-6.3 and 6.6-6.8.
    t = a.cip.sos_terms
    close(t.symmetry, ((A - B) / (A + B)) ** ks, "SOS I_s")
    close(t.proportion, C / (A + B), "SOS I_f")
    close(t.graspability, 1.0 / (1.0 + np.exp(-0.04 * (C - Hm))), "SOS I_g")
    t = a.cip.aos_terms
    close(t.symmetry, (B - C) / (B + C), "AOS I_s")
    close(t.proportion, B / A, "AOS I_l")
    close(t.graspability, 1.0 / (1.0 + np.exp(-0.04 * (B - Hm))), "AOS I_g")
