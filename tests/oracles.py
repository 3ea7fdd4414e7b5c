"""Independent reference implementations for the graspy tests (plain numpy, no graspy).

Nothing here imports graspy: these are the oracles the tests compare graspy against.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
OBJECTS = REPO / "objects"
REAL_OBJECTS = REPO.parent / "shared" / "objects-real"


# --------------------------------------------------------------------------------------------
# Mass properties of a closed, outward-wound triangle surface (signed tetrahedra).
# --------------------------------------------------------------------------------------------


def solid_properties(vertices, faces):
    """Volume, centre of mass and inertia about the centre of mass (density 1).

    Each triangle (a, b, c) and a reference point o span a tetrahedron of signed volume
    v = (a-o).((b-o)x(c-o))/6. Its second moment about o is
    v/20 * (a a^T + b b^T + c c^T + s s^T) with s = a + b + c (coordinates relative to o).
    The inertia tensor is trace(C) E - C, shifted to the centre of mass with the parallel-axis
    theorem.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    ref = v.mean(axis=0)
    a, b, c = (v[f[:, k]] - ref for k in range(3))
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    volume = vol.sum()
    s = a + b + c
    first = (vol[:, None] * s).sum(axis=0) / 4.0
    com_rel = first / volume
    second = (
        np.einsum("i,ij,ik->jk", vol, a, a)
        + np.einsum("i,ij,ik->jk", vol, b, b)
        + np.einsum("i,ij,ik->jk", vol, c, c)
        + np.einsum("i,ij,ik->jk", vol, s, s)
    ) / 20.0
    # Second moment about the centre of mass.
    second_com = second - volume * np.outer(com_rel, com_rel)
    inertia = np.trace(second_com) * np.eye(3) - second_com
    return float(volume), com_rel + ref, inertia


def outward_hull_triangles(points):
    """scipy ConvexHull of points: (hull, vertices, outward-wound triangles)."""
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, dtype=np.float64)
    hull = ConvexHull(pts)
    tri = hull.simplices.copy()
    a, b, c = (pts[tri[:, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    inward = np.einsum("ij,ij->i", normal, hull.equations[:, :3]) < 0
    tri[inward] = tri[inward][:, [0, 2, 1]]
    return hull, pts, tri


# --------------------------------------------------------------------------------------------
# Closed forms.
# --------------------------------------------------------------------------------------------


def box_closed_form(dims, density):
    """(volume, mass, inertia about COM in the box frame) of a solid box with side lengths dims."""
    x, y, z = dims
    volume = x * y * z
    mass = density * volume
    inertia = mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
    return volume, mass, inertia


def regular_prism_closed_form(n, r, h, density):
    """Right prism over the regular n-gon of circumradius r, height h, axis z.

    Base area A = (n/2) r^2 sin(2 pi/n); polar second moment of area of the n-gon about its
    centre J = (n r^4 / 12) sin(2 pi/n) (2 + cos(2 pi/n)) (sum over the n triangles
    centre-v_i-v_{i+1}); for n >= 3 the in-plane second moment is isotropic, J/2 each way.
    Izz = rho h J, Ixx = Iyy = rho (h J/2 + A h^3/12).
    """
    t = 2.0 * np.pi / n
    area = 0.5 * n * r * r * np.sin(t)
    polar = n * r**4 / 12.0 * np.sin(t) * (2.0 + np.cos(t))
    volume = area * h
    mass = density * volume
    ixx = density * (h * polar / 2.0 + area * h**3 / 12.0)
    izz = density * h * polar
    return volume, mass, np.diag([ixx, ixx, izz])


def cylinder_closed_form(r, h, density):
    volume = np.pi * r * r * h
    mass = density * volume
    ixx = mass * (3.0 * r * r + h * h) / 12.0
    return volume, mass, np.diag([ixx, ixx, mass * r * r / 2.0])


def sphere_closed_form(r, density):
    volume = 4.0 / 3.0 * np.pi * r**3
    mass = density * volume
    return volume, mass, np.eye(3) * 0.4 * mass * r * r


# --------------------------------------------------------------------------------------------
# Meshes generated with numpy.
# --------------------------------------------------------------------------------------------


def box_mesh(dims, center=(0.0, 0.0, 0.0), divisions=4):
    """Closed box, each face an (divisions x divisions) grid of quads split in two, outward."""
    dims = np.asarray(dims, dtype=np.float64)
    center = np.asarray(center, dtype=np.float64)
    g = np.linspace(-0.5, 0.5, divisions + 1)
    verts, faces = [], []
    index: dict[tuple[int, int, int], int] = {}

    def vid(p):
        key = tuple(int(round(x * 2 * divisions)) for x in p)
        if key not in index:
            index[key] = len(verts)
            verts.append(p)
        return index[key]

    for axis in range(3):
        u, w = [k for k in range(3) if k != axis]
        for side in (-0.5, 0.5):
            for i in range(divisions):
                for j in range(divisions):
                    quad = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = np.zeros(3)
                        p[axis] = side
                        p[u] = g[i + di]
                        p[w] = g[j + dj]
                        quad.append(vid(p))
                    q0, q1, q2, q3 = quad
                    tris = [(q0, q1, q2), (q0, q2, q3)]
                    # (u, w, axis) right-handed for axis 0 (y,z,x) and 2 (x,y,z); axis 1 is (x,z,y).
                    ccw = (side > 0) == (axis != 1)
                    for t in tris:
                        faces.append(t if ccw else (t[0], t[2], t[1]))
    v = np.array(verts) * dims + center
    return v, np.array(faces, dtype=np.int64)


def prism_mesh(n, r, h, center=(0.0, 0.0, 0.0)):
    """Regular n-gon prism (circumradius r, height h, axis z), caps fanned from centre vertices."""
    ang = 2.0 * np.pi * np.arange(n) / n
    ring = np.c_[r * np.cos(ang), r * np.sin(ang)]
    bottom = np.c_[ring, np.full(n, -h / 2)]
    top = np.c_[ring, np.full(n, h / 2)]
    v = np.vstack([bottom, top, [[0, 0, -h / 2], [0, 0, h / 2]]]) + np.asarray(center)
    cb, ct = 2 * n, 2 * n + 1
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces.append((i, j, n + j))
        faces.append((i, n + j, n + i))
        faces.append((cb, j, i))
        faces.append((ct, n + i, n + j))
    return v, np.array(faces, dtype=np.int64)


# --------------------------------------------------------------------------------------------
# Files.
# --------------------------------------------------------------------------------------------


def read_obj(path):
    """Vertices and (fan-triangulated) faces of an OBJ's v/f lines; texture/normal refs ignored."""
    verts, faces = [], []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = []
                for tok in parts[1:]:
                    k = int(tok.split("/")[0])
                    idx.append(k - 1 if k > 0 else len(verts) + k)
                for i in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[i], idx[i + 1]))
    return np.array(verts, dtype=np.float64), np.array(faces, dtype=np.int64)


def write_obj(path, vertices, faces):
    with open(path, "w", encoding="utf-8") as fh:
        for p in vertices:
            fh.write("v %.17g %.17g %.17g\n" % tuple(p))
        for t in faces:
            fh.write("f %d %d %d\n" % tuple(int(i) + 1 for i in t))


@functools.cache
def trimesh_load(path):
    """trimesh's reading of a file (vertices merged by position, visuals dropped).

    ``trimesh.load`` needs PIL for textured OBJ/PLY files, which the venv lacks; then the
    file goes through trimesh's own OBJ/PLY parsers and the geometry is rebuilt without visuals.
    """
    import warnings

    with warnings.catch_warnings():
        # trimesh warns about NaN normals of degenerate faces in some scans.
        warnings.simplefilter("ignore")
        return _trimesh_load(str(path))


def _trimesh_load(path):
    import trimesh

    try:
        return trimesh.load(path, force="mesh", process=True, skip_materials=True)
    except ModuleNotFoundError:
        pass
    from trimesh.exchange.obj import load_obj
    from trimesh.exchange.ply import load_ply

    with open(path, "rb") as fh:
        kw = load_obj(fh, skip_materials=True) if path.lower().endswith(".obj") else load_ply(fh)
    if "geometry" in kw:
        vs, fs, off = [], [], 0
        for g in kw["geometry"].values():
            vs.append(np.asarray(g["vertices"]))
            fs.append(np.asarray(g["faces"]) + off)
            off += len(g["vertices"])
        v, f = np.vstack(vs), np.vstack(fs)
    else:
        v, f = kw["vertices"], kw["faces"]
    return trimesh.Trimesh(vertices=v, faces=f, process=True)


# --------------------------------------------------------------------------------------------
# Seed 000 section 6.1 formulas, sizes in millimetres.
# --------------------------------------------------------------------------------------------


def sos_plain(a, b, c, H=150.0, ks=1.0):
    """Seed 000 eq. (6.5), with the symmetry exponent k_s free (2 in the equation)."""
    return 1 - ((a - b) / (a + b)) ** ks - 0.03 * c / (a + b) - 0.5 / (1 + np.exp(-0.04 * (c - H)))


def aos_plain(a, b, c, H=150.0):
    """Seed 000 eq. (6.10): c the long dimension, a >= b the other two."""
    return 1 - (a - b) / (a + b) - 0.37 * a / c - 0.5 / (1 + np.exp(-0.04 * (a - H)))


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q
