"""Mass properties (volume, mass, centre of mass, inertia, extents, principal moments).

References are independent of graspy: closed forms, a plain numpy signed-tetrahedron
integration (tests/oracles.py), trimesh, and scipy's convex hull.
"""

from __future__ import annotations

import functools
import subprocess
import sys

import graspy
import numpy as np
import pytest
import trimesh
from oracles import (
    OBJECTS,
    REAL_OBJECTS,
    REPO,
    box_closed_form,
    box_mesh,
    cylinder_closed_form,
    outward_hull_triangles,
    prism_mesh,
    regular_prism_closed_form,
    solid_properties,
    sphere_closed_form,
    trimesh_load,
)

SHIPPED = sorted(OBJECTS.glob("*.obj"))
REAL = sorted(p for p in REAL_OBJECTS.iterdir() if p.suffix.lower() in (".obj", ".ply", ".stl")) if REAL_OBJECTS.is_dir() else []
_skip_no_real = pytest.mark.skipif(not REAL_OBJECTS.is_dir(), reason=f"{REAL_OBJECTS} is missing")


def needs_real(test):
    return pytest.mark.real(_skip_no_real(test))


def assert_rel(actual, expected, rtol, what=""):
    actual, expected = float(actual), float(expected)
    assert abs(actual - expected) <= rtol * abs(expected), (
        f"{what}: graspy {actual!r}, expected {expected!r} (rel err {abs(actual - expected) / abs(expected):.3g})"
    )


def assert_inertia(actual, expected, rtol, what="inertia"):
    """Diagonal entries to rtol of themselves, every entry to rtol of the largest entry."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == (3, 3)
    scale = np.abs(expected).max()
    err = np.abs(actual - expected)
    assert np.all(err <= rtol * scale), f"{what}: graspy\n{actual}\nexpected\n{expected}\nmax err {err.max():.3g}"
    diag = np.abs(np.diag(expected))
    assert np.all(np.diag(err) <= rtol * diag), f"{what} diagonal: graspy {np.diag(actual)}, expected {np.diag(expected)}"
    np.testing.assert_allclose(actual, actual.T, rtol=0, atol=1e-15 * scale)


def assert_vec(actual, expected, atol, what=""):
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert np.all(np.abs(actual - expected) <= atol), f"{what}: graspy {actual}, expected {expected}"


# --------------------------------------------------------------------------------------------
# Closed forms
# --------------------------------------------------------------------------------------------

BOX_DIMS = (0.3, 0.2, 0.1)
BOX_CENTER = (0.1, -0.05, 0.2)


@pytest.mark.parametrize("divisions", [1, 5])
def test_box_exact(divisions):
    density = 2700.0
    v, f = box_mesh(BOX_DIMS, BOX_CENTER, divisions=divisions)
    a = graspy.analyze(graspy.Mesh.from_arrays(v, f), density=density)
    volume, mass, inertia = box_closed_form(BOX_DIMS, density)
    assert a.mass_source == "mesh"
    assert a.watertight
    assert_rel(a.volume, volume, 1e-12, "volume")
    assert_rel(a.mass, mass, 1e-12, "mass")
    assert a.density == density
    assert_vec(a.center_of_mass, BOX_CENTER, 1e-13, "center_of_mass")
    assert_inertia(a.inertia, inertia, 1e-12)
    # Extents a >= b >= c: exactly the box's sides, along x, y, z.
    assert_vec(a.extents, BOX_DIMS, 1e-13, "extents")
    assert_vec(a.box_center, BOX_CENTER, 1e-13, "box_center")
    # Principal moments in the order of the extents: about x (the 0.3 m side) first.
    np.testing.assert_allclose(a.principal_moments, np.diag(inertia), rtol=1e-12)
    np.testing.assert_allclose(np.abs(a.principal_axes), np.eye(3), atol=1e-12)


def _check_frame(a, inertia_oracle):
    """Axes orthonormal and right-handed; moments are the oracle inertia along them."""
    axes = np.asarray(a.principal_axes)
    np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(axes) == pytest.approx(1.0, abs=1e-12)
    moments = np.einsum("ij,jk,ik->i", axes, inertia_oracle, axes)
    np.testing.assert_allclose(a.principal_moments, moments, rtol=1e-9)
    assert np.all(np.diff(a.extents) <= 0), f"extents not descending: {a.extents}"


@pytest.mark.parametrize("n", [64, 256])
def test_cylinder_prism(n):
    r, h, density = 0.04, 0.15, 800.0
    center = np.array([0.02, -0.01, 0.3])
    v, f = prism_mesh(n, r, h, center)
    a = graspy.analyze(graspy.Mesh.from_arrays(v, f), density=density)
    assert a.mass_source == "mesh"

    # Exactly the inscribed regular prism.
    volume, mass, inertia = regular_prism_closed_form(n, r, h, density)
    assert_rel(a.volume, volume, 1e-12, "volume")
    assert_rel(a.mass, mass, 1e-12, "mass")
    assert_vec(a.center_of_mass, center, 1e-13, "center_of_mass")
    assert_inertia(a.inertia, inertia, 1e-11)

    # The ideal cylinder, within the tessellation error (relative ~ (2 pi/n)^2 / 6).
    tess = (2 * np.pi / n) ** 2
    cv, cm, ci = cylinder_closed_form(r, h, density)
    assert_rel(a.volume, cv, tess, "volume vs ideal cylinder")
    assert_rel(a.mass, cm, tess, "mass vs ideal cylinder")
    assert_inertia(a.inertia, ci, tess, "inertia vs ideal cylinder")

    # Extents: the height, then the n-gon's minimum-area rectangle (flush with an edge:
    # 2 r cos(pi/n) both ways when 4 | n), within [2r cos(pi/n), 2r] in any case.
    width = 2 * r * np.cos(np.pi / n)
    assert a.extents[0] == pytest.approx(h, abs=1e-13)
    assert np.all(a.extents[1:] >= width - 1e-13) and np.all(a.extents[1:] <= 2 * r + 1e-13)
    np.testing.assert_allclose(a.extents[1:], [width, width], atol=1e-12)
    # Principal moments in the order of the extents: the axis (Izz) first.
    np.testing.assert_allclose(a.principal_moments, [inertia[2, 2], inertia[0, 0], inertia[0, 0]], rtol=1e-11)
    assert abs(a.principal_axes[0] @ [0, 0, 1]) == pytest.approx(1.0, abs=1e-12)
    _check_frame(a, inertia)


def test_sphere_icosphere():
    r, density = 0.05, 1000.0
    center = np.array([0.1, 0.2, -0.3])
    ico = trimesh.creation.icosphere(subdivisions=5, radius=r)
    v = np.asarray(ico.vertices) + center
    f = np.asarray(ico.faces)
    a = graspy.analyze(graspy.Mesh.from_arrays(v, f), density=density)
    assert a.mass_source == "mesh"

    # The polyhedron itself, integrated independently.
    pv, pc, pi = solid_properties(v, f)
    assert_rel(a.volume, pv, 1e-10, "volume vs polyhedron")
    assert_rel(a.mass, density * pv, 1e-10, "mass vs polyhedron")
    assert_vec(a.center_of_mass, pc, 1e-13, "center_of_mass vs polyhedron")
    assert_inertia(a.inertia, density * pi, 1e-10, "inertia vs polyhedron")

    # The ideal sphere.
    sv, sm, si = sphere_closed_form(r, density)
    assert_rel(a.volume, sv, 1e-3, "volume vs sphere")
    assert_rel(a.mass, sm, 1e-3, "mass vs sphere")
    assert_vec(a.center_of_mass, center, 1e-13, "center_of_mass vs sphere")
    assert_inertia(a.inertia, si, 2e-3, "inertia vs sphere")
    np.testing.assert_allclose(a.principal_moments, np.diag(si), rtol=2e-3)
    assert np.all(a.extents <= 2 * r + 1e-12) and np.all(a.extents >= 2 * r * (1 - 1e-3))
    _check_frame(a, density * pi)


# --------------------------------------------------------------------------------------------
# Shipped meshes against trimesh
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_against_trimesh(path):
    density = 1250.0
    tm = trimesh.load(str(path), force="mesh", process=True, skip_materials=True)
    assert tm.is_watertight
    tm.density = density
    mp = tm.mass_properties
    a = graspy.analyze(graspy.load_mesh(path), density=density)
    assert a.mass_source == "mesh"
    assert a.watertight
    assert_rel(a.volume, mp["volume"], 1e-9, "volume")
    assert_rel(a.mass, mp["mass"], 1e-9, "mass")
    size = np.ptp(tm.vertices, axis=0).max()
    assert_vec(a.center_of_mass, mp["center_mass"], 1e-9 * size, "center_of_mass")
    assert_inertia(a.inertia, mp["inertia"], 1e-9)


# --------------------------------------------------------------------------------------------
# Real (scanned) meshes
# --------------------------------------------------------------------------------------------


@functools.cache
def _real(path):
    mesh = graspy.load_mesh(path)
    return mesh, graspy.analyze(mesh, density=1000.0)


@needs_real
@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_real_mesh(path):
    mesh, a = _real(path)
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces, dtype=np.int64)
    assert len(v) > 0 and len(f) > 0
    assert a.mass_source in ("mesh", "convex_hull")
    assert a.mass == pytest.approx(1000.0 * a.volume, rel=1e-12)
    assert np.all(np.isfinite(a.inertia)) and np.all(np.isfinite(a.center_of_mass))
    assert np.all(np.diff(a.extents) <= 0) and a.extents[-1] > 0
    size = np.ptp(v, axis=0).max()

    if a.mass_source == "mesh":
        ov, oc, oi = solid_properties(v, f)
        assert_rel(a.volume, ov, 1e-9, "volume vs oracle on graspy's mesh")
        assert_vec(a.center_of_mass, oc, 1e-9 * size, "center_of_mass vs oracle")
        assert_inertia(a.inertia, 1000.0 * oi, 1e-9, "inertia vs oracle")
        tm = trimesh_load(path)
        if tm.is_watertight:
            assert_rel(a.volume, tm.volume, 1e-6, "volume vs trimesh")
            assert_vec(a.center_of_mass, tm.center_mass, 1e-6 * size, "center_of_mass vs trimesh")
            tm.density = 1000.0
            assert_inertia(a.inertia, tm.moment_inertia, 1e-6, "inertia vs trimesh")
    else:
        assert any(w.code == "mass_from_convex_hull" for w in a.warnings)
        hull, pts, tri = outward_hull_triangles(v)
        assert_rel(a.volume, hull.volume, 1e-9, "volume vs scipy ConvexHull")
        hv, hc, hi = solid_properties(pts, tri)
        assert_rel(hv, hull.volume, 1e-12, "oracle self-check")
        assert_vec(a.center_of_mass, hc, 1e-9 * size, "hull center_of_mass")
        assert_inertia(a.inertia, 1000.0 * hi, 1e-9, "hull inertia")


def _vhacd_hulls(path):
    """The convex pieces of a V-HACD STL: consecutive triangles until every edge is paired."""
    tm = trimesh.load(str(path), force="mesh", process=False)
    tris = np.asarray(tm.triangles)
    pieces, current, edges = [], [], {}
    for i, t in enumerate(tris):
        current.append(i)
        for p, q in ((0, 1), (1, 2), (2, 0)):
            key = frozenset((tuple(np.round(t[p], 9)), tuple(np.round(t[q], 9))))
            edges[key] = edges.get(key, 0) + 1
        if all(n % 2 == 0 for n in edges.values()):
            pieces.append(tris[current].reshape(-1, 3))
            current, edges = [], {}
    assert not current
    return pieces


@needs_real
def test_overlapping_convex_pieces_are_reported():
    """ycb_025_mug_vhacd.stl is overlapping convex hulls (MANIFEST.tsv): where one piece's
    vertex lies well inside another piece, the solids overlap by a positive volume, and graspy's
    volume (their sum) counts that overlap twice; graspy documents an ``overlapping_bodies``
    report flag and warning for exactly that."""
    from scipy.spatial import ConvexHull

    path = REAL_OBJECTS / "ycb_025_mug_vhacd.stl"
    if not path.exists():
        pytest.skip("ycb_025_mug_vhacd.stl missing")
    pieces = _vhacd_hulls(path)
    assert len(pieces) > 1
    hulls = [ConvexHull(p) for p in pieces]
    depth = 1e-3  # metres inside the other piece
    deep = 0
    for i, p in enumerate(pieces):
        for j, h in enumerate(hulls):
            if i != j:
                deep += int(np.any((p @ h.equations[:, :3].T + h.equations[:, 3]).max(axis=1) < -depth))
    assert deep > 0  # the pieces do overlap (independent check)
    mesh, a = _real(path)
    assert mesh.report.overlapping_bodies, (
        f"{deep} piece pairs overlap by more than {depth} m, but graspy reports "
        f"overlapping_bodies=False (bodies={mesh.report.bodies}, warnings "
        f"{[w.code for w in a.warnings]})"
    )
    assert any(w.code == "overlapping_bodies" for w in a.warnings)


# --------------------------------------------------------------------------------------------
# Density
# --------------------------------------------------------------------------------------------


def _density_meshes():
    yield graspy.load_mesh(OBJECTS / "cup.obj")
    book = REAL_OBJECTS / "ocrtoc_book_1.ply"  # the convex-hull path
    if book.exists():
        yield graspy.load_mesh(book)


def test_density_scaling():
    for mesh in _density_meshes():
        base = graspy.analyze(mesh, density=1000.0)
        for density in (0.5, 2700.0, 19300.0):
            a = graspy.analyze(mesh, density=density)
            k = density / 1000.0
            assert a.density == density
            assert a.mass_source == base.mass_source
            assert a.volume == pytest.approx(base.volume, rel=1e-14)
            assert_rel(a.mass, k * base.mass, 1e-13, "mass")
            assert_rel(a.mass, density * base.volume, 1e-13, "mass = density * volume")
            np.testing.assert_allclose(a.center_of_mass, base.center_of_mass, rtol=0, atol=1e-15)
            np.testing.assert_allclose(a.inertia, k * base.inertia, rtol=0, atol=1e-13 * k * np.abs(base.inertia).max())
            np.testing.assert_allclose(a.principal_moments, k * base.principal_moments, rtol=1e-12)
            np.testing.assert_allclose(a.extents, base.extents, rtol=0, atol=1e-15)


BAD_DENSITIES = [float("nan"), 0.0, -0.0, -1.0, -1000.0, float("inf")]


@pytest.mark.parametrize("density", BAD_DENSITIES, ids=repr)
def test_bad_density_raises(density):
    mesh = graspy.load_mesh(OBJECTS / "block.obj")
    with pytest.raises(graspy.InputError, match="density"):
        graspy.analyze(mesh, density=density)


@pytest.mark.parametrize("value", ["nan", "0", "-1"])
def test_cli_bad_density_exits_2(value):
    proc = subprocess.run(
        [sys.executable, "-m", "graspy", "analyze", str(OBJECTS / "block.obj"), f"--density={value}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=60,
    )
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "density" in proc.stderr.lower()
    assert "Traceback" not in proc.stderr
