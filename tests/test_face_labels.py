"""Face labels from OBJ groups, objects and materials (issue 6 item 3): what loading keeps, and
that edges between faces of different labels are stereo contours while the same edges without
labels are not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from graspy import Mesh, _core, load_mesh, stereo

# A 10 cm x 10 cm x 6 cm box made of two halves x < 0 and x > 0 that share the plane x = 0:
# vertices on x in (-A, 0, A), y in (-A, A), z in (0, H), so that every face of the box is split
# along x = 0 and the mesh stays watertight.
A, H = 0.05, 0.06


def _vertex(x: int, y: int, z: int) -> int:
    """1-based OBJ index of the corner at x index 0..2, y index 0..1, z index 0..1."""
    return 1 + x + 3 * y + 6 * z


def _box_obj(grouped: bool) -> str:
    lines = [f"v {x} {y} {z}" for z in (0.0, H) for y in (-A, A) for x in (-A, 0.0, A)]
    halves = []
    for side, (x0, x1) in (("left", (0, 1)), ("right", (1, 2))):
        v = _vertex
        quads = [
            (v(x0, 0, 0), v(x0, 1, 0), v(x1, 1, 0), v(x1, 0, 0)),  # bottom, -z
            (v(x0, 0, 1), v(x1, 0, 1), v(x1, 1, 1), v(x0, 1, 1)),  # top, +z
            (v(x0, 0, 0), v(x1, 0, 0), v(x1, 0, 1), v(x0, 0, 1)),  # front, -y (towards the cameras)
            (v(x0, 1, 0), v(x0, 1, 1), v(x1, 1, 1), v(x1, 1, 0)),  # back, +y
        ]
        if side == "left":
            quads.append((v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)))  # x = -A, -x
        else:
            quads.append((v(2, 0, 0), v(2, 1, 0), v(2, 1, 1), v(2, 0, 1)))  # x = +A, +x
        halves.append((side, quads))
    for side, quads in halves:
        if grouped:
            lines += [f"g {side}", f"usemtl paint_{side}"]
        lines += ["f " + " ".join(str(i) for i in q) for q in quads]
    return "\n".join(lines) + "\n"


def _project(calibration: stereo.Calibration, camera: int, points: np.ndarray) -> np.ndarray:
    """Pixel positions (k, 2) of world points (k, 3) in a pinhole camera of the calibration."""
    c = calibration.cameras[camera]
    world_camera = np.asarray(c["T_world_camera"], dtype=float)
    local = (points - world_camera[:3, 3]) @ world_camera[:3, :3]
    u = c["fx"] * local[:, 0] / local[:, 2] + c["cx"]
    v = c["fy"] * local[:, 1] / local[:, 2] + c["cy"]
    return np.stack([u, v], axis=1)


def _distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    t = np.clip(((points - a) @ d) / (d @ d), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * d), axis=1)


def test_obj_groups_and_materials_give_labels(tmp_path: Path) -> None:
    # One triangle per line so the labels can be read off: a group, a material change inside
    # it, a second group keeping that material, and the first group and material again.
    path = tmp_path / "labelled.obj"
    path.write_text(
        "mtllib not_there.mtl\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n"
        "g base\nusemtl red\nf 1 3 2\nf 1 4 3\n"
        "usemtl blue\nf 1 2 5\n"
        "g wall\nf 2 3 5\n"
        "g base\nusemtl red\nf 3 4 5\n"
        "f 4 1 5\n"
    )
    mesh = load_mesh(path)
    assert mesh.face_labels.dtype == np.uint32
    assert mesh.face_labels.shape == (len(mesh.faces),)
    np.testing.assert_array_equal(mesh.face_labels, [0, 0, 1, 2, 0, 0])
    # A square pyramid: closed, nothing dropped, so faces are the file's in its order.
    assert mesh.watertight and mesh.report.faces == 6


def test_stl_and_arrays_have_label_zero(tmp_path: Path) -> None:
    tetra = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    text = ["solid t"]
    for f in faces:
        corners = [f"vertex {p[0]} {p[1]} {p[2]}" for p in tetra[f]]
        text += ["facet normal 0 0 0", "outer loop", *corners, "endloop", "endfacet"]
    path = tmp_path / "t.stl"
    path.write_text("\n".join(text + ["endsolid t"]) + "\n")
    for mesh in (load_mesh(path), Mesh.from_arrays(tetra, faces)):
        assert mesh.face_labels.dtype == np.uint32
        np.testing.assert_array_equal(mesh.face_labels, np.zeros(4))


@pytest.mark.parametrize("grouped", [True, False])
def test_label_edges_are_contours(tmp_path: Path, grouped: bool) -> None:
    path = tmp_path / ("grouped.obj" if grouped else "plain.obj")
    path.write_text(_box_obj(grouped))
    mesh = load_mesh(path)
    assert mesh.watertight
    assert len(set(mesh.face_labels.tolist())) == (2 if grouped else 1)
    calibration = stereo.default_calibration()
    pose = np.eye(4)
    # The seam x = 0 on the top and on the front face: both faces beside it are seen from the
    # cameras, so it is no silhouette; it is a contour only where the labels differ.
    seams = {"top": ((0.0, -A, H), (0.0, A, H)), "front": ((0.0, -A, 0.0), (0.0, -A, H))}
    for camera, (points, _normals, clipped) in enumerate(stereo.contours(mesh, calibration, pose)):
        assert clipped == 0
        pixels = np.asarray(points, dtype=float)
        for name, (start, end) in seams.items():
            a, b = _project(calibration, camera, np.array([start, end]))
            # The seam's middle 70 %, away from the box's outline where it ends.
            inner_a, inner_b = a + 0.15 * (b - a), a + 0.85 * (b - a)
            near = pixels[_distance_to_segment(pixels, inner_a, inner_b) <= 1.0]
            if grouped:
                # Samples every 2 px along the seam's whole length: most of them in the middle.
                expected = 0.7 * np.linalg.norm(b - a) / stereo.DEFAULT_SPACING
                assert len(near) >= 0.6 * expected, (name, camera, len(near), expected)
            else:
                assert len(near) == 0, (name, camera, near)


def test_explicit_labels_still_override(tmp_path: Path) -> None:
    path = tmp_path / "grouped.obj"
    path.write_text(_box_obj(True))
    mesh = load_mesh(path)
    calibration = stereo.default_calibration()
    pose = np.eye(4)
    # The binding's labels argument, when given, replaces the mesh's own labels.
    own = _core.stereo_contours(mesh._core, calibration.to_json(), pose, 2.0)
    flat = _core.stereo_contours(mesh._core, calibration.to_json(), pose, 2.0, [0] * len(mesh.faces))
    assert all(len(o[0]) > len(f[0]) for o, f in zip(own, flat))
    plain = tmp_path / "plain.obj"
    plain.write_text(_box_obj(False))
    unlabelled = stereo.contours(load_mesh(plain), calibration, pose)
    assert [len(f[0]) for f in flat] == [len(u[0]) for u in unlabelled]
