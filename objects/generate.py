#!/usr/bin/env python3
"""Generate graspy's shipped test objects (closed triangle meshes in OBJ format).

What it makes
-------------
Writes, next to this script (``objects/``), one ``.obj`` file per object:

* household objects of seed 004 (RAMCIP, Annex II): ``cup.obj`` (hollow cup
  with a D-shaped handle on +x), ``pill_box.obj``, ``plate.obj`` (revolved plate
  with foot ring, sloped well and rim lip), ``bottle.obj`` (elliptical body,
  shoulder, neck and cap);
* seed 001, Experiments 1-2: ``cops_disc.obj``, ``cops_ellipse.obj`` and the
  5 cm ``block.obj``;
* the graspy foundation issue: ``sphere.obj`` (icosphere) and ``bar_lying.obj``;
* a seed 000 Fig. 6.8-like set of boxes and cylinders from flat to long:
  ``box_flat_a.obj``, ``box_flat_b.obj``, ``box_c.obj``, ``box_d.obj``,
  ``box_long_h.obj``, ``cyl_short_i.obj``, ``cyl_j.obj``, ``cyl_long_k.obj``,
  ``cyl_long_l_lying.obj``;

and ``README.md`` with a table of all of them (dimensions, source, pose,
vertex/face counts, volume, file size).

Conventions: units are metres, +z is up, every object rests in its natural
pose on the plane z = 0 (lowest vertex at exactly z = 0) and is centred on
x = y = 0 (the cup: its body axis is on x = y = 0, the handle points to +x).
Every mesh is a closed, consistently outward-oriented (positive volume),
single-body triangle mesh without degenerate or duplicate faces; the script
checks this on the files it has written (re-reading them) and exits non-zero
if anything is off.

Output is deterministic (byte-identical on every run): coordinates are
quantised to whole micrometres and written with six decimals, vertices and
faces are written in a canonical sorted order.

How to run
----------
From the repository root::

    pip install numpy trimesh manifold3d
    python objects/generate.py

Dependencies: numpy, trimesh (verification, icosphere) and manifold3d
(revolves, boolean union of the cup handle, manifold/genus checks).  These are
only needed to regenerate the objects; they are NOT runtime dependencies of
graspy.
"""

from __future__ import annotations

import math
import os
import sys
from importlib.metadata import version as _version

import manifold3d as m3d
import numpy as np
import trimesh

HERE = os.path.dirname(os.path.abspath(__file__))
SCALE = 1_000_000  # coordinates are quantised to 1e-6 m (1 micrometre)

SEED004 = "seed 004, Annex II (RAMCIP objects)"
SEED001 = "seed 001, Experiments 1-2"
SEED001_BLOCK = "seed 001, Experiment 1 (5 cm block)"
SEED000 = "seed 000, Fig. 6.8-like set"
FOUNDATION = "graspy foundation issue"


# --------------------------------------------------------------------------
# mesh builders (all return (vertices float64 (n,3), faces int64 (m,3)))
# --------------------------------------------------------------------------


def ellipse_ring(a, b, z, n):
    """n points on the ellipse x=a cos t, y=b sin t at height z, t from 0, CCW."""
    t = 2.0 * math.pi * np.arange(n) / n
    return np.column_stack([a * np.cos(t), b * np.sin(t), np.full(n, float(z))])


def ring_stack(rings):
    """Close a stack of rings (each (n,3), CCW seen from +z, going upwards).

    Consecutive rings are joined by quads (two triangles); the bottom and the
    top ring are closed by a fan around their centroid.  Outward normals.
    """
    n = len(rings[0])
    verts = [np.asarray(r, dtype=float) for r in rings]
    faces = []
    for i in range(len(rings) - 1):
        lo, up = i * n, (i + 1) * n
        for j in range(n):
            k = (j + 1) % n
            a, b, c, d = lo + j, lo + k, up + k, up + j
            faces.append((a, b, c))
            faces.append((a, c, d))
    nv = len(rings) * n
    bottom_c, top_c = nv, nv + 1
    verts.append(verts[0].mean(axis=0, keepdims=True))
    verts.append(verts[len(rings) - 1].mean(axis=0, keepdims=True))
    last = (len(rings) - 1) * n
    for j in range(n):
        k = (j + 1) % n
        faces.append((bottom_c, k, j))
        faces.append((top_c, last + j, last + k))
    return np.vstack(verts), np.asarray(faces, dtype=np.int64)


def box(dx, dy, dz):
    """Axis-aligned box, centred on x=y=0, resting on z=0 (12 triangles)."""
    x, y = dx / 2.0, dy / 2.0
    v = np.array([[-x, -y, 0], [x, -y, 0], [x, y, 0], [-x, y, 0], [-x, -y, dz], [x, -y, dz], [x, y, dz], [-x, y, dz]], dtype=float)
    f = np.array(
        [
            [0, 2, 1],
            [0, 3, 2],  # bottom (-z)
            [4, 5, 6],
            [4, 6, 7],  # top (+z)
            [0, 1, 5],
            [0, 5, 4],  # -y
            [2, 3, 7],
            [2, 7, 6],  # +y
            [1, 2, 6],
            [1, 6, 5],  # +x
            [3, 0, 4],
            [3, 4, 7],
        ],  # -x
        dtype=np.int64,
    )
    return v, f


def elliptic_cylinder(a, b, h, n):
    return ring_stack([ellipse_ring(a, b, 0.0, n), ellipse_ring(a, b, h, n)])


def cylinder(d, h, n):
    return elliptic_cylinder(d / 2.0, d / 2.0, h, n)


def cylinder_lying_x(d, length, n):
    """Cylinder with its axis along x, resting on a line of vertices at z=0."""
    v, f = cylinder(d, length, n)
    v = v - np.array([0.0, 0.0, length / 2.0])
    # rotate +90 deg about y: (x, y, z) -> (z, y, -x); proper rotation keeps orientation
    v = np.column_stack([v[:, 2], v[:, 1], -v[:, 0]])
    return v, f


def from_manifold(man):
    if man.status() != m3d.Error.NoError:
        raise SystemExit(f"manifold3d error: {man.status()}")
    mesh = man.to_mesh64()
    v = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    f = np.asarray(mesh.tri_verts, dtype=np.int64)
    return v, f


def arc(cx, cy, r, a0, a1, n):
    """n+1 points on a circular arc from angle a0 to a1 (degrees), inclusive."""
    t = np.radians(np.linspace(a0, a1, n + 1))
    return [(cx + r * math.cos(x), cy + r * math.sin(x)) for x in t]


def rounded_d(x0, x1, z0, z1, r, n_arc):
    """CCW polygon (in the x-z plane) of a rectangle whose two +x corners are
    rounded with radius r (a 'D' shape, flat side at x0)."""
    pts = [(x0, z0)]
    pts += arc(x1 - r, z0 + r, r, -90.0, 0.0, n_arc)
    pts += arc(x1 - r, z1 - r, r, 0.0, 90.0, n_arc)
    pts.append((x0, z1))
    return pts


def make_cup():
    seg = 48
    R, H, wall, floor = 0.046, 0.085, 0.004, 0.005
    profile = [(0.0, 0.0), (R, 0.0), (R, H), (R - wall, H), (R - wall, floor), (0.0, floor)]
    body = m3d.Manifold.revolve(m3d.CrossSection([profile]), circular_segments=seg)

    # D-shaped loop handle in the x-z plane on the +x side.
    h_total, h_hole, protrude, bar, width = 0.040, 0.025, 0.018, 0.007, 0.007
    zc = 0.045  # handle centre height
    x_out = R + protrude  # outermost x of the handle: 0.064
    x_in = x_out - bar  # outer edge of the finger hole: 0.057
    x_root = R - 0.003  # handle roots sunk 3 mm into the 4 mm wall
    r_out = 0.012
    r_in = r_out - bar  # 5 mm
    outer = rounded_d(x_root, x_out, zc - h_total / 2, zc + h_total / 2, r_out, 8)
    # the hole starts inside the cup wall (x < x_root) so that, after the union,
    # the cup's outer wall is the inner side of the finger hole
    hole = rounded_d(R - 0.006, x_in, zc - h_hole / 2, zc + h_hole / 2, r_in, 6)
    cs = m3d.CrossSection([outer]) - m3d.CrossSection([hole])
    handle = m3d.Manifold.extrude(cs, width)  # profile (X, Y), extruded along +Z
    handle = handle.rotate((90.0, 0.0, 0.0))  # (x, y, z) -> (x, -z, y)
    handle = handle.translate((0.0, width / 2.0, 0.0))  # centre on y = 0
    cup = body + handle
    return from_manifold(cup), cup.genus()


def offset_polyline(pts, d):
    """Offset an open polyline by d along its left normal (miter joins)."""
    p = np.asarray(pts, dtype=float)
    seg = p[1:] - p[:-1]
    seg /= np.linalg.norm(seg, axis=1, keepdims=True)
    nrm = np.column_stack([-seg[:, 1], seg[:, 0]])  # left normals per segment
    out = [p[0] + d * nrm[0]]
    for i in range(1, len(p) - 1):
        n1, n2 = nrm[i - 1], nrm[i]
        m = (n1 + n2) / (1.0 + float(n1 @ n2))
        out.append(p[i] + d * m)
    out.append(p[-1] + d * nrm[-1])
    return np.asarray(out)


def make_plate():
    seg = 48
    t = 0.0045  # plate thickness
    # mid-surface of the plate (r, z), from the axis to the rim edge; the last
    # segment (the rim lip) is horizontal so the edge is a vertical cut at r=0.11
    mid = [
        (0.0, 0.003 + t / 2),  # flat centre (underside 3 mm above the table)
        (0.052, 0.003 + t / 2),
        (0.082, 0.031),  # sloped well
        (0.100, 0.046),  # rim (marli)
        (0.104, 0.051 - t / 2),  # raised lip
        (0.110, 0.051 - t / 2),
    ]
    top = offset_polyline(mid, +t / 2)
    bottom = offset_polyline(mid, -t / 2)
    top[0, 0] = bottom[0, 0] = 0.0
    poly = [tuple(q) for q in bottom] + [tuple(q) for q in top[::-1]]
    # foot ring 7 mm wide standing 3.5 mm (overlaps the 3 mm gap under the centre)
    foot = [(0.045, 0.0), (0.052, 0.0), (0.052, 0.0035), (0.045, 0.0035)]
    cs = m3d.CrossSection([poly]) + m3d.CrossSection([foot])
    plate = m3d.Manifold.revolve(cs, circular_segments=seg)
    return from_manifold(plate), plate.genus()


def make_bottle():
    n = 48
    a0, b0 = 0.049, 0.036  # body semi-axes (9.8 x 7.2 cm)
    rn, rc = 0.0135, 0.016  # neck and cap radius
    rings = [
        ellipse_ring(a0 - 0.002, b0 - 0.002, 0.0, n),  # 2-3 mm bottom bevel
        ellipse_ring(a0, b0, 0.003, n),
        ellipse_ring(a0, b0, 0.098, n),
    ]
    z0, zs = 0.098, 0.028  # shoulder from z=0.098 to 0.126
    k_sh = 6
    for k in range(1, k_sh + 1):
        s = 0.5 * math.pi * k / k_sh
        c = math.cos(s)
        rings.append(ellipse_ring(rn + (a0 - rn) * c, rn + (b0 - rn) * c, z0 + zs * math.sin(s), n))
    rings.append(ellipse_ring(rn, rn, 0.136, n))  # top of the neck
    rings.append(ellipse_ring(rc, rc, 0.136, n))  # cap skirt (step outwards)
    rings.append(ellipse_ring(rc, rc, 0.159, n))
    rings.append(ellipse_ring(rc - 0.0015, rc - 0.0015, 0.161, n))  # cap top edge
    return ring_stack(rings)


def make_sphere():
    s = trimesh.creation.icosphere(subdivisions=3, radius=0.04)
    return np.asarray(s.vertices, dtype=float), np.asarray(s.faces, dtype=np.int64)


# --------------------------------------------------------------------------
# object table
# --------------------------------------------------------------------------


def objects():
    """(file stem, builder, expected extents (m), expected genus, one-line
    description, dimensions text (cm), source, resting pose)."""
    cm = 0.01
    return [
        (
            "cup",
            make_cup,
            (0.110, 0.092, 0.085),
            1,
            "RAMCIP cup with handle: body outer diameter 9.2 cm, height 8.5 cm, "
            "wall 4 mm, bottom 5 mm, open top; D-loop handle on +x, 4 cm tall, "
            "protruding 1.8 cm, 2.5 cm finger hole, 7 x 7 mm bar",
            "body d 9.2 x h 8.5; overall 11.0 x 9.2 x 8.5",
            SEED004,
            "standing upright, opening up; body axis on x=y=0, handle towards +x",
        ),
        (
            "pill_box",
            lambda: box(10.2 * cm, 4.5 * cm, 2.2 * cm),
            (0.102, 0.045, 0.022),
            0,
            "pill box, 10.2 x 4.5 x 2.2 cm",
            "10.2 x 4.5 x 2.2",
            SEED004,
            "lying flat, long side along x",
        ),
        (
            "plate",
            make_plate,
            (0.220, 0.220, 0.051),
            0,
            "plate, diameter 22 cm, 5.1 cm high, 4.5 mm thick: foot ring, flat centre, sloped well, rim lip overhanging the table",
            "d 22 x h 5.1",
            SEED004,
            "upright (concave side up) on its foot ring; rim 4.6 cm above the table",
        ),
        (
            "bottle",
            make_bottle,
            (0.098, 0.072, 0.161),
            0,
            "bottle (solid), 9.8 x 7.2 cm elliptical body, shoulder, neck, cap; 16.1 cm tall",
            "9.8 x 7.2 x 16.1",
            SEED004,
            "standing upright, cap up; major axis of the body along x",
        ),
        (
            "cops_disc",
            lambda: cylinder(5.0 * cm, 1.5 * cm, 64),
            (0.050, 0.050, 0.015),
            0,
            "disc (cylinder), radius 2.5 cm, height 1.5 cm, 64 segments",
            "d 5.0 x h 1.5",
            SEED001,
            "lying flat on a circular face",
        ),
        (
            "cops_ellipse",
            lambda: elliptic_cylinder(5.0 * cm, 2.5 * cm, 1.0 * cm, 64),
            (0.100, 0.050, 0.010),
            0,
            "elliptic cylinder 10 x 5 cm, 1 cm high, 64 segments",
            "10 x 5 x 1",
            SEED001,
            "lying flat, major axis along x",
        ),
        ("block", lambda: box(5 * cm, 5 * cm, 5 * cm), (0.05, 0.05, 0.05), 0, "cube, 5 cm edge", "5 x 5 x 5", SEED001_BLOCK, "on a face"),
        (
            "sphere",
            make_sphere,
            (0.08, 0.08, 0.08),
            0,
            "sphere, diameter 8 cm (icosphere, 1280 faces)",
            "d 8",
            FOUNDATION,
            "resting on its lowest vertex (south pole at z=0), centre at z=4 cm",
        ),
        (
            "bar_lying",
            lambda: box(30 * cm, 4 * cm, 4 * cm),
            (0.30, 0.04, 0.04),
            0,
            "bar 30 x 4 x 4 cm lying along x",
            "30 x 4 x 4",
            FOUNDATION,
            "lying, long axis along x",
        ),
        (
            "box_flat_a",
            lambda: box(20 * cm, 20 * cm, 2 * cm),
            (0.20, 0.20, 0.02),
            0,
            "flat box 20 x 20 x 2 cm",
            "20 x 20 x 2",
            SEED000,
            "lying flat",
        ),
        (
            "box_flat_b",
            lambda: box(15 * cm, 12 * cm, 3 * cm),
            (0.15, 0.12, 0.03),
            0,
            "flat box 15 x 12 x 3 cm",
            "15 x 12 x 3",
            SEED000,
            "lying flat",
        ),
        (
            "box_c",
            lambda: box(12 * cm, 8 * cm, 4 * cm),
            (0.12, 0.08, 0.04),
            0,
            "box 12 x 8 x 4 cm",
            "12 x 8 x 4",
            SEED000,
            "lying on its largest face",
        ),
        (
            "box_d",
            lambda: box(10 * cm, 8 * cm, 6 * cm),
            (0.10, 0.08, 0.06),
            0,
            "box 10 x 8 x 6 cm",
            "10 x 8 x 6",
            SEED000,
            "lying on its largest face",
        ),
        (
            "box_long_h",
            lambda: box(25 * cm, 5 * cm, 4 * cm),
            (0.25, 0.05, 0.04),
            0,
            "long box 25 x 5 x 4 cm, lying along x",
            "25 x 5 x 4",
            SEED000,
            "lying, long axis along x",
        ),
        (
            "cyl_short_i",
            lambda: cylinder(8 * cm, 4 * cm, 48),
            (0.08, 0.08, 0.04),
            0,
            "short cylinder, diameter 8 cm, height 4 cm, 48 segments",
            "d 8 x h 4",
            SEED000,
            "standing on a circular face",
        ),
        (
            "cyl_j",
            lambda: cylinder(6 * cm, 10 * cm, 48),
            (0.06, 0.06, 0.10),
            0,
            "cylinder, diameter 6 cm, height 10 cm, 48 segments",
            "d 6 x h 10",
            SEED000,
            "standing on a circular face",
        ),
        (
            "cyl_long_k",
            lambda: cylinder(4 * cm, 20 * cm, 48),
            (0.04, 0.04, 0.20),
            0,
            "long cylinder, diameter 4 cm, height 20 cm, 48 segments",
            "d 4 x h 20",
            SEED000,
            "standing on a circular face",
        ),
        (
            "cyl_long_l_lying",
            lambda: cylinder_lying_x(3 * cm, 25 * cm, 48),
            (0.25, 0.03, 0.03),
            0,
            "long cylinder, diameter 3 cm, length 25 cm, lying along x, 48 segments",
            "d 3 x l 25",
            SEED000,
            "lying on its side, axis along x at z=1.5 cm (rests on a line of vertices)",
        ),
    ]


# --------------------------------------------------------------------------
# canonicalisation, writing, checking
# --------------------------------------------------------------------------


def canonical(v, f):
    """Quantise to micrometres, rest on z=0, and sort vertices and faces."""
    q = np.round(np.asarray(v, dtype=float) * SCALE).astype(np.int64)
    q[:, 2] -= q[:, 2].min()
    uniq, inv = np.unique(q, axis=0, return_inverse=True)
    if len(uniq) != len(q):
        raise SystemExit(f"{len(q) - len(uniq)} vertices collapse after quantisation")
    order = np.lexsort((q[:, 0], q[:, 1], q[:, 2]))  # sort by z, then y, then x
    q = q[order]
    remap = np.empty(len(order), dtype=np.int64)
    remap[order] = np.arange(len(order))
    f = remap[np.asarray(f, dtype=np.int64)]
    # rotate each face so its smallest index comes first (keeps orientation)
    rot = np.argmin(f, axis=1)
    f = np.stack([f[np.arange(len(f)), (rot + i) % 3] for i in range(3)], axis=1)
    f = f[np.lexsort((f[:, 2], f[:, 1], f[:, 0]))]
    return q, f


def fmt(qi):
    s = "-" if qi < 0 else ""
    a = abs(int(qi))
    return f"{s}{a // SCALE}.{a % SCALE:06d}"


def write_obj(path, name, desc, q, f):
    lines = [f"# graspy shipped object: {name} \u2014 {desc}; generated by objects/generate.py"]
    lines += ["v %s %s %s" % (fmt(a), fmt(b), fmt(c)) for a, b, c in q]
    lines += ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in f]
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")


def body_count(nv, f):
    parent = np.arange(nv)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b, c in f:
        ra, rb, rc = find(a), find(b), find(c)
        parent[rb] = ra
        parent[find(rc)] = ra
    used = np.unique(f)
    if len(used) != nv:
        raise SystemExit(f"{nv - len(used)} unreferenced vertices")
    return len({find(i) for i in used})


def check(path, expected_ext, expected_genus):
    """Re-read the written file and verify it; returns a dict of facts."""
    problems = []
    mesh = trimesh.load(path, file_type="obj", process=False, force="mesh")
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces, dtype=np.int64)
    if not mesh.is_watertight:
        problems.append("not watertight")
    if not mesh.is_winding_consistent:
        problems.append("winding not consistent")
    vol = float(mesh.volume)
    if not vol > 0:
        problems.append(f"volume {vol} not positive")
    nb = body_count(len(v), f)
    if nb != 1:
        problems.append(f"{nb} bodies")
    srt = np.sort(f, axis=1)
    if len(np.unique(srt, axis=0)) != len(f):
        problems.append("duplicate faces")
    if np.any((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])):
        problems.append("face with a repeated vertex")
    areas = mesh.area_faces
    if areas.min() < 1e-11:
        problems.append(f"degenerate face (min area {areas.min():.3e} m^2)")
    if len(np.unique(v, axis=0)) != len(v):
        problems.append("duplicate vertices")
    edges = mesh.edges_sorted
    _, counts = np.unique(edges, axis=0, return_counts=True)
    if np.any(counts != 2):
        problems.append("edge not shared by exactly two faces")
    man = m3d.Manifold(m3d.Mesh(vert_properties=v.astype(np.float32), tri_verts=f.astype(np.uint32)))
    if man.status() != m3d.Error.NoError:
        problems.append(f"manifold3d status {man.status()}")
    elif man.genus() != expected_genus:
        problems.append(f"genus {man.genus()} != {expected_genus}")
    lo, hi = v.min(axis=0), v.max(axis=0)
    ext = hi - lo
    if abs(lo[2]) > 0:
        problems.append(f"lowest z {lo[2]} != 0")
    if np.any(np.abs(ext - np.asarray(expected_ext)) > 0.001):
        problems.append(f"extents {ext} differ from {expected_ext} by > 1 mm")
    return dict(
        problems=problems,
        nv=len(v),
        nf=len(f),
        volume=vol,
        ext=ext,
        lo=lo,
        hi=hi,
        min_area=float(areas.min()),
        genus=man.genus() if man.status() == m3d.Error.NoError else None,
        size=os.path.getsize(path),
    )


def write_readme(rows):
    out = []
    out.append("# Shipped test objects\n")
    out.append(
        "Closed triangle meshes (OBJ) that graspy ships for tests and examples. "
        "Units are metres, +z is up, each object rests in its natural pose on "
        "the plane z = 0 (its lowest vertex has z = 0) and is centred on "
        "x = y = 0 (the cup: body axis on x = y = 0, handle towards +x).\n"
    )
    out.append(
        "Every mesh is watertight (each edge shared by exactly two triangles), "
        "consistently oriented with outward normals (positive signed volume), a "
        "single body, triangles only, with no degenerate or duplicate faces or "
        "vertices. Files contain a first `# graspy shipped object: ...` comment "
        "line, then `v x y z` lines (six decimals, i.e. micrometre resolution) and "
        "`f i j k` lines (1-based), nothing else.\n"
    )
    out.append("| file | what it is | dimensions (cm) | source | resting pose | vertices | faces | volume (m^3) | size (bytes) |")
    out.append("|---|---|---|---|---|---:|---:|---:|---:|")
    for r in rows:
        out.append(
            f"| `{r['file']}` | {r['desc']} | {r['dims']} | {r['source']} | "
            f"{r['pose']} | {r['nv']} | {r['nf']} | {r['volume']:.4e} | "
            f"{r['size']} |"
        )
    out.append("")
    out.append(
        "Dimensions are the overall extents along x, y, z (d = diameter, "
        "h = height, l = length). Volumes are trimesh's signed volumes of "
        "the tessellated meshes.\n"
    )
    out.append("## Regenerating\n")
    out.append(
        "The files and this README are generated by `generate.py` "
        "(deterministic: same bytes on every run). It needs numpy, trimesh "
        "and manifold3d, which are only development tools and not graspy "
        "dependencies:\n"
    )
    out.append("```sh\npip install numpy trimesh manifold3d\npython objects/generate.py\n```\n")
    out.append(
        "Last generated with numpy %s, trimesh %s, manifold3d %s (other "
        "versions may order or triangulate differently; the checks still "
        "apply).\n" % (np.__version__, trimesh.__version__, _version("manifold3d"))
    )
    out.append(
        "Design notes: the cup is a revolved shell (48 segments) united "
        "(manifold3d) with a D-shaped handle extruded 7 mm in y, whose two "
        "arms are sunk 3 mm into the 4 mm wall; the finger hole (2.5 cm tall, "
        "1.1 cm from the outer wall to the 7 mm outer bar) is bounded on the "
        "inside by the cup wall, so the cup has genus 1. The plate is a "
        "revolved (48 segments) 4.5 mm thick profile: flat centre out to "
        "r = 5.2 cm whose underside is 3 mm above the table, a foot ring "
        "(r 4.5-5.2 cm, 3.5 mm tall) that is the only contact with the table, "
        "a ~40 degree well and rim, and a 6 mm horizontal lip at the top "
        "edge (its underside 4.65 cm above the table). The bottle is a stack "
        "of elliptical rings: 2 mm bottom bevel, straight body to 9.8 cm, a "
        "quarter-ellipse shoulder to a 2.7 cm neck at 12.6 cm, neck to "
        "13.6 cm, a 3.2 cm cap to 16.1 cm with a 1.5 mm top bevel.\n"
    )
    out.append(
        "The script re-reads every file it writes and fails (non-zero exit) "
        "unless the mesh is watertight, consistently wound, of positive "
        "volume, a single body, manifold with the expected genus (1 for the "
        "cup because of its handle, 0 otherwise), free of degenerate or "
        "duplicate faces, resting on z = 0 and within 1 mm of the intended "
        "extents.\n"
    )
    with open(os.path.join(HERE, "README.md"), "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(out))


def main():
    rows = []
    failed = False
    print(f"{'file':24s} {'verts':>6s} {'faces':>6s} {'bytes':>7s}  {'extent x,y,z (cm)':>24s}  {'volume m^3':>11s}  genus  status")
    for stem, build, ext, genus, desc, dims, source, pose in objects():
        res = build()
        if isinstance(res[0], tuple):  # manifold builders also return genus
            (v, f), _ = res
        else:
            v, f = res
        q, fc = canonical(v, f)
        fname = stem + ".obj"
        path = os.path.join(HERE, fname)
        write_obj(path, stem, desc, q, fc)
        info = check(path, ext, genus)
        e = info["ext"] * 100
        status = "ok" if not info["problems"] else "FAIL: " + "; ".join(info["problems"])
        failed |= bool(info["problems"])
        print(
            f"{fname:24s} {info['nv']:6d} {info['nf']:6d} {info['size']:7d}  "
            f"{e[0]:7.3f} {e[1]:7.3f} {e[2]:7.3f}  {info['volume']:.5e}  "
            f"{info['genus']!s:>5s}  {status}"
        )
        rows.append(dict(file=fname, desc=desc, dims=dims, source=source, pose=pose, **info))
    if failed:
        raise SystemExit("some objects failed verification")
    write_readme(rows)
    print("wrote", len(rows), "objects and README.md to", HERE)


if __name__ == "__main__":
    sys.exit(main())
