"""Writes the fuzz targets' committed seeds (fuzz/seeds/TARGET/): small files of every kind the
readers meet, each a few hundred bytes. The shipped objects/ files and ../shared/objects-real/
join them at run time (fuzz/run.sh); nothing large is committed.

    python fuzz/make_seeds.py
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent
SEEDS = HERE / "seeds"
HANDS = HERE.parent / "rust" / "graspy-core" / "hands"

CORNERS = [(x * 0.1, y * 0.06, z * 0.04) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
QUADS = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
TRIANGLES = [t for q in QUADS for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def normal(t: tuple[int, int, int]) -> tuple[float, float, float]:
    a, b, c = (CORNERS[i] for i in t)
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    length = math.sqrt(sum(x * x for x in n)) or 1.0
    return (n[0] / length, n[1] / length, n[2] / length)


def obj_seeds() -> dict[str, bytes]:
    v = "".join(f"v {x} {y} {z}\n" for x, y, z in CORNERS)
    quads = "".join("f " + " ".join(str(i + 1) for i in q) + "\n" for q in QUADS)
    textured = (
        "# exported\nmtllib box.mtl\n"
        + v
        + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
        + "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n"
        + "usemtl paint\n"
        + "".join("f " + " ".join(f"{i + 1}/{k + 1}/{n + 1}" for k, i in enumerate(q)) + "\n" for n, q in enumerate(QUADS))
    )
    groups = v + "o lid\ng top\nusemtl red\n" + quads.splitlines(True)[0] + "g body\nusemtl blue\n" + "".join(quads.splitlines(True)[1:])
    relative = v + "".join("f " + " ".join(str(i - 8) for i in q) + "\n" for q in QUADS)
    return {
        "box.obj": (v + quads).encode(),
        "textured.obj": textured.encode(),
        "groups.obj": groups.encode(),
        "relative.obj": ("s 1\n" + relative + "l 1 2\np 3\n").encode(),
        "crlf.obj": (v + quads).replace("\n", "\r\n").encode(),
        "vertex_colours.obj": "".join(f"v {x} {y} {z} 0.5 0.5 0.5\n" for x, y, z in CORNERS).encode() + quads.encode(),
    }


def stl_seeds() -> dict[str, bytes]:
    def binary(header: bytes) -> bytes:
        out = header.ljust(80, b"\0") + struct.pack("<I", len(TRIANGLES))
        for t in TRIANGLES:
            out += struct.pack("<3f", *normal(t)) + b"".join(struct.pack("<3f", *CORNERS[i]) for i in t) + b"\0\0"
        return out

    facets = "".join(
        f"facet normal {n[0]:e} {n[1]:e} {n[2]:e}\n outer loop\n"
        + "".join(f"  vertex {CORNERS[i][0]:e} {CORNERS[i][1]:e} {CORNERS[i][2]:e}\n" for i in t)
        + " endloop\nendfacet\n"
        for t in TRIANGLES
        for n in [normal(t)]
    )
    return {
        "binary.stl": binary(b"binary box"),
        "solid_header.stl": binary(b"solid exported by a CAD tool"),
        "ascii.stl": f"solid box\n{facets}endsolid box\n".encode(),
    }


def ply_seeds() -> dict[str, bytes]:
    def header(fmt: str, vertex: str, face: str, extra: str = "") -> bytes:
        return (
            f"ply\nformat {fmt} 1.0\ncomment seed\nelement vertex {len(CORNERS)}\n{vertex}"
            f"element face {len(QUADS)}\n{face}{extra}end_header\n"
        ).encode()

    xyz = "property float x\nproperty float y\nproperty float z\n"
    coloured = (
        xyz + "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
    )
    faces = "property list uchar int vertex_indices\n"
    ascii_body = "".join(f"{x} {y} {z}\n" for x, y, z in CORNERS) + "".join("4 " + " ".join(map(str, q)) + "\n" for q in QUADS)
    coloured_body = "".join(f"{x} {y} {z} 0 0 1 200 180 40\n" for x, y, z in CORNERS) + "".join(
        "4 " + " ".join(map(str, q)) + "\n" for q in QUADS
    )
    le = b"".join(struct.pack("<3f", *p) for p in CORNERS) + b"".join(struct.pack("<B4i", 4, *q) for q in QUADS)
    be = b"".join(struct.pack(">3d", *p) for p in CORNERS) + b"".join(struct.pack(">B4I", 4, *q) for q in QUADS)
    edges = b"".join(struct.pack("<2i", a, b) for a, b in [(0, 1), (1, 3)])
    return {
        "ascii.ply": header("ascii", xyz, faces) + ascii_body.encode(),
        "coloured.ply": header("ascii", coloured, faces) + coloured_body.encode(),
        "little_endian.ply": header("binary_little_endian", xyz, faces) + le,
        "big_endian_double.ply": header("binary_big_endian", xyz.replace("float", "double"), "property list uchar uint vertex_indices\n")
        + be,
        "edges.ply": header("binary_little_endian", xyz, faces, "element edge 2\nproperty int vertex1\nproperty int vertex2\n")
        + le
        + edges,
    }


def clean_seeds() -> dict[str, bytes]:
    """fuzzing::clean_arrays's layout: tolerance byte, vertex count, 3 bytes per vertex, 4 per face."""

    def encode(tolerance: int, corners: list[tuple[int, int, int]], triangles: list[tuple[int, int, int]], label: int = 0) -> bytes:
        body = bytes([tolerance, len(corners) - 1])
        body += b"".join(bytes([c & 0xFF for c in p]) for p in corners)
        return body + b"".join(bytes([*t, label]) for t in triangles)

    grid = [(x * 10, y * 6, z * 4) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    flipped = [(t[0], t[2], t[1]) if k % 3 == 0 else t for k, t in enumerate(TRIANGLES)]
    twice = grid + [(x + 20, y, z) for x, y, z in grid]
    return {
        "box": encode(0, grid, TRIANGLES),
        "box_labelled": encode(0, grid, TRIANGLES, 2),
        "inconsistent": encode(0, grid, flipped),
        "open": encode(0, grid, TRIANGLES[:-2]),
        "duplicates": encode(3, grid, TRIANGLES + TRIANGLES[:4] + [(t[0], t[2], t[1]) for t in TRIANGLES[4:6]]),
        "two_boxes": encode(0, twice, TRIANGLES + [tuple(i + 8 for i in t) for t in TRIANGLES]),
        "small": encode(128, grid, TRIANGLES),
    }


def hand_seeds() -> dict[str, bytes]:
    import tomllib

    out: dict[str, bytes] = {}
    for path in sorted(HANDS.glob("*.toml")):
        text = path.read_bytes()
        out[path.name] = text
        out[path.stem + ".json"] = json.dumps(tomllib.loads(text.decode())).encode()
    return out


def calibration_seeds() -> dict[str, bytes]:
    pitch = math.radians(25.0)
    z = (0.0, math.cos(pitch), -math.sin(pitch))
    x = (1.0, 0.0, 0.0)
    y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])

    def camera(name: str, offset: float) -> dict:
        pose = [[x[i], y[i], z[i], (offset, -0.45, 0.25)[i]] for i in range(3)] + [[0.0, 0.0, 0.0, 1.0]]
        return {"name": name, "width": 320, "height": 240, "fx": 272.0, "fy": 272.0, "cx": 159.5, "cy": 119.5, "T_world_camera": pose}

    one = {
        "width": 64,
        "height": 48,
        "fx": 50,
        "fy": 50,
        "cx": 31.5,
        "cy": 23.5,
        "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    }
    return {
        "stereo.json": json.dumps([camera("left", -0.03), camera("right", 0.03)]).encode(),
        "mono.json": json.dumps([one]).encode(),
    }


def grasps_seeds() -> dict[str, bytes]:
    eye = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    planned = {
        "schema": "graspy.grasps",
        "schema_version": 2,
        "units": "m",
        "frame": "object",
        "object": {"mesh": "cup.obj", "units": "mm", "center_of_mass": [0, 0, 0.05], "torque_radius": 0.05},
        "gripper": "panda",
        "grasps": [
            {
                "contacts": [[0.02, 0, 0.01], [-0.02, 0, 0.01]],
                "normals": [[-1, 0, 0], [1, 0, 0]],
                "T_object_gripper": eye,
                "width": 0.08,
                "mu": [0.5, 0.5],
                "pads": [{"on_edge": False}],
                "scores": {"epsilon": 0.01},
            }
        ],
    }
    posed = [{"pose": eye, "width": 0.05, "labels": {"object_in_gripper": 1}}, {"contacts": [[0, 0, 0]], "mu": 0.3}]
    return {
        "planned.json": json.dumps(planned).encode(),
        "posed.json": json.dumps(posed).encode(),
        "one.json": json.dumps(posed[0]).encode(),
    }


def main() -> None:
    for target, seeds in [
        ("obj", obj_seeds()),
        ("stl", stl_seeds()),
        ("ply", ply_seeds()),
        ("clean", clean_seeds()),
        ("hand", hand_seeds()),
        ("calibration", calibration_seeds()),
        ("grasps", grasps_seeds()),
    ]:
        directory = SEEDS / target
        directory.mkdir(parents=True, exist_ok=True)
        for name, data in seeds.items():
            (directory / name).write_bytes(data)
        print(f"{directory.relative_to(HERE.parent)}: {len(seeds)} seeds")


if __name__ == "__main__":
    main()
