"""Rigid-motion and unit invariance of graspy's analysis.

Shipped objects are read with a plain OBJ parser (tests/oracles.py), moved by seeded random
rotations and translations in numpy, and analysed before and after: scalar results must not
change, vectors and tensors must transform as the motion predicts.
"""

from __future__ import annotations

import graspy
import numpy as np
import pytest
from oracles import OBJECTS, random_rotation, read_obj, solid_properties, write_obj

NAMES = ["cup", "bottle", "pill_box", "bar_lying", "block", "sphere", "cyl_j"]
MOTIONS = 3
#: graspy treats principal moments closer than this fraction of the largest as equal.
DEGENERATE = 1e-2


def _analyse(v, f, **kw):
    return graspy.analyze(graspy.Mesh.from_arrays(v, f), **kw)


def _motions(name):
    rng = np.random.default_rng([ord(ch) for ch in name])
    for _ in range(MOTIONS):
        yield random_rotation(rng), rng.uniform(-1.0, 1.0, size=3)


def _groups(moments):
    """Indices of principal moments that graspy treats as one degenerate group."""
    m = np.asarray(moments)
    tol = DEGENERATE * np.abs(m).max()
    groups: list[list[int]] = []
    for i in range(3):
        for g in groups:
            if any(abs(m[i] - m[j]) <= tol for j in g):
                g.append(i)
                break
        else:
            groups.append([i])
    return groups


@pytest.mark.parametrize("name", NAMES)
def test_rigid_motion(name):
    v, f = read_obj(OBJECTS / f"{name}.obj")
    base = _analyse(v, f)
    # graspy's own values are sane to begin with (against the independent integration).
    ov, oc, oi = solid_properties(v, f)
    assert base.volume == pytest.approx(ov, rel=1e-9)
    np.testing.assert_allclose(base.inertia, 1000.0 * oi, rtol=0, atol=1e-9 * 1000.0 * np.abs(oi).max())

    scale_i = np.abs(base.inertia).max()
    for k, (R, t) in enumerate(_motions(name)):
        w = v @ R.T + t
        a = _analyse(w, f)
        where = f"{name} motion {k}"
        assert a.mass_source == base.mass_source
        assert a.volume == pytest.approx(base.volume, rel=1e-9), where
        assert a.mass == pytest.approx(base.mass, rel=1e-9), where
        np.testing.assert_allclose(a.extents, base.extents, rtol=0, atol=1e-7, err_msg=f"{where}: extents")
        np.testing.assert_allclose(a.principal_moments, base.principal_moments, rtol=1e-9, err_msg=f"{where}: principal moments")
        np.testing.assert_allclose(a.center_of_mass, R @ base.center_of_mass + t, rtol=0, atol=1e-12, err_msg=f"{where}: COM")
        np.testing.assert_allclose(a.inertia, R @ base.inertia @ R.T, rtol=0, atol=1e-9 * scale_i, err_msg=f"{where}: inertia")
        # Principal axes (rows) transform as R, up to sign; inside a degenerate group of moments
        # the axes are not unique, but the subspace they span is.
        A0 = R @ np.asarray(base.principal_axes).T  # columns: the moved original axes
        A1 = np.asarray(a.principal_axes).T
        for g in _groups(base.principal_moments):
            if len(g) == 1:
                i = g[0]
                assert abs(A0[:, i] @ A1[:, i]) == pytest.approx(1.0, abs=1e-9), (
                    f"{where}: axis {i} {A1[:, i]} is not +-R {np.asarray(base.principal_axes)[i]} = {A0[:, i]}"
                )
            else:
                P0 = A0[:, g] @ A0[:, g].T
                P1 = A1[:, g] @ A1[:, g].T
                np.testing.assert_allclose(P1, P0, rtol=0, atol=1e-9, err_msg=f"{where}: axes {g} subspace")
        # CIP responses depend on extents only.
        assert a.sos == pytest.approx(base.sos, abs=1e-9), where
        assert a.aos == pytest.approx(base.aos, abs=1e-9), where


UNIT_NAMES = ["cup", "pill_box", "sphere", "cyl_j"]


@pytest.mark.parametrize("units,factor", [("mm", 1000.0), ("cm", 100.0)])
@pytest.mark.parametrize("name", UNIT_NAMES)
def test_units(tmp_path, name, units, factor):
    v, f = read_obj(OBJECTS / f"{name}.obj")
    metres = tmp_path / f"{name}_m.obj"
    scaled = tmp_path / f"{name}_{units}.obj"
    write_obj(metres, v, f)
    write_obj(scaled, v * factor, f)

    m = graspy.load_mesh(metres)
    s = graspy.load_mesh(scaled, units=units)
    np.testing.assert_allclose(s.vertices, m.vertices, rtol=0, atol=1e-12)
    a, b = graspy.analyze(m), graspy.analyze(s)
    assert b.volume == pytest.approx(a.volume, rel=1e-9)
    assert b.mass == pytest.approx(a.mass, rel=1e-9)
    np.testing.assert_allclose(b.center_of_mass, a.center_of_mass, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.inertia, a.inertia, rtol=0, atol=1e-9 * np.abs(a.inertia).max())
    np.testing.assert_allclose(b.extents, a.extents, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.principal_moments, a.principal_moments, rtol=1e-9)
    assert b.sos == pytest.approx(a.sos, abs=1e-9)
    assert b.aos == pytest.approx(a.aos, abs=1e-9)
    assert b.shape_class == a.shape_class
    # And against the independent integration of the metre mesh.
    ov, oc, oi = solid_properties(v, f)
    assert b.volume == pytest.approx(ov, rel=1e-9)
    np.testing.assert_allclose(b.center_of_mass, oc, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.inertia, 1000.0 * oi, rtol=0, atol=1e-9 * 1000.0 * np.abs(oi).max())


def test_mm_file_read_as_metres_warns(tmp_path):
    """load_mesh documents a probably_not_metres warning when units are not given and the
    largest extent exceeds 5 (the cup in mm is 110 units across)."""
    v, f = read_obj(OBJECTS / "cup.obj")
    path = tmp_path / "cup_mm.obj"
    write_obj(path, v * 1000.0, f)
    mesh = graspy.load_mesh(path)
    assert any(w.code == "probably_not_metres" for w in mesh.warnings)
    assert not any(w.code == "probably_not_metres" for w in graspy.load_mesh(path, units="mm").warnings)
