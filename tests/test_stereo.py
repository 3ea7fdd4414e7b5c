"""Stereo contour-based pose detection (seed 003 section 4.1, notes/stereo-cns.md): the cns
image against a plain numpy implementation, the response peak, refinement and search on seeded
synthetic scenes, and bad inputs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from graspy import load_mesh, stereo
from graspy.errors import InputError

CUP = OBJECTS / "cup.obj"


def cns_reference(grey: np.ndarray, sigma: float) -> np.ndarray:
    """notes/stereo-cns.md 1.1 in plain numpy: 3x3 Sobel over the binomial local deviation."""
    g = grey.astype(np.float64)
    h, w = g.shape
    out = np.zeros((h, w, 2))
    b = np.array([1.0, 2.0, 1.0])
    for v in range(1, h - 1):
        for u in range(1, w - 1):
            win = g[v - 1 : v + 2, u - 1 : u + 2]
            sx = (b[:, None] * np.array([-1.0, 0, 1])[None, :] * win).sum()
            sy = (np.array([-1.0, 0, 1])[:, None] * b[None, :] * win).sum()
            gw = np.outer(b, b) / 16
            var = max((gw * win * win).sum() - (gw * win).sum() ** 2, 0.0)
            out[v, u] = math.sqrt(2) / 16 * np.array([sx, sy]) / math.sqrt(var + sigma * sigma)
    return out


def test_cns_matches_the_reference_and_is_bounded() -> None:
    rng = np.random.default_rng(3)
    grey = rng.integers(0, 256, (24, 31)).astype(np.float32)
    got = stereo.cns_image(grey, 10.0)
    np.testing.assert_allclose(got, cns_reference(grey, 10.0), atol=2e-6)
    assert np.linalg.norm(got, axis=2).max() <= 1 + 1e-6
    assert (got[0] == 0).all() and (got[:, -1] == 0).all()


def test_the_fixed_point_cns_is_within_one_step_of_the_reference() -> None:
    # The detector's byte image (docs/stereo.md): (byte - 128) / 128, within 1/128 of the formula.
    rng = np.random.default_rng(8)
    grey = (rng.integers(0, 256, (20, 29)) // 3 + 40 * (np.arange(29)[None, :] > 14)).astype(np.float32)
    for sigma in (0.0, 10.0):
        got = stereo.cns_image(grey, sigma, fixed=True)
        assert np.abs(got - cns_reference(grey, sigma)).max() <= 1 / 128 + 1e-6
        assert np.all(np.abs(got * 128 - np.round(got * 128)) < 1e-4), "every value is a whole step"


def test_cns_of_a_linear_ramp_has_length_one() -> None:
    v, u = np.mgrid[0:20, 0:30]
    ramp = (2.0 * u + 1.5 * v).astype(np.float32)
    c = stereo.cns_image(ramp, 0.0)[1:-1, 1:-1]
    np.testing.assert_allclose(np.linalg.norm(c, axis=2), 1.0, atol=1e-5)


def scene(seed: int, position: tuple[float, float, float] = (0.02, 0.0, 0.0), mesh_path: Path = CUP) -> tuple:
    calibration = stereo.default_calibration()
    mesh = load_mesh(mesh_path)
    pose = np.eye(4)
    pose[:3, 3] = position
    images = stereo.render(mesh, calibration, pose, seed=seed)
    return mesh, calibration, pose, [im.astype(np.float32) for im in images]


@pytest.mark.parametrize("name", ["box_c", "cyl_j"])
def test_the_true_pose_is_the_best_of_its_shifts(name: str) -> None:
    # (The cup's open top shows rims no occlusion test removes, notes 2: its peak sits a pixel off.)
    mesh, calibration, pose, images = scene(5, mesh_path=OBJECTS / f"{name}.obj")
    cns = [stereo.cns_image(g) for g in images]
    best, at = -1.0, None
    for camera_points in [stereo.contours(mesh, calibration, pose)]:
        for dy in range(-4, 5):
            for dx in range(-4, 5):
                total = 0.0
                for (points, normals, clipped), c in zip(camera_points, cns):
                    p = points + (dx, dy)
                    ok = (p[:, 0] >= 0) & (p[:, 1] >= 0) & (p[:, 0] < c.shape[1]) & (p[:, 1] < c.shape[0])
                    vals = np.zeros(len(p))
                    vals[ok] = (normals[ok] * c[p[ok, 1], p[ok, 0]]).sum(axis=1) ** 2
                    total += vals.sum() / (len(p) + clipped)
                if total > best:
                    best, at = total, (dx, dy)
    assert at == (0, 0)


@pytest.mark.parametrize("offset", [(0.005, 0.0, 0.0), (0.0, 0.005, 0.0), (0.0, 0.0, 0.005), (-0.004, 0.003, 0.0)])
def test_refinement_from_half_a_centimetre_converges(offset: tuple[float, float, float]) -> None:
    mesh, calibration, pose, images = scene(9)
    start = pose.copy()
    start[:3, 3] += offset
    found = stereo.detect(mesh, calibration, images, stereo.DetectOptions(init_pose=start, symmetric="z"))
    error = np.linalg.norm(np.asarray(found[0]["T_world_object"])[:3, 3] - pose[:3, 3])
    assert error < 0.005, (offset, error, found[0]["response"])


def test_refinement_from_a_five_degree_tilt_converges() -> None:
    mesh, calibration, pose, images = scene(9)
    a = math.radians(5)
    start = pose.copy()
    start[:3, :3] = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    found = stereo.detect(mesh, calibration, images, stereo.DetectOptions(init_pose=start, symmetric="z"))
    t = np.asarray(found[0]["T_world_object"])
    tilt = math.degrees(math.acos(min(1.0, t[2, 2])))
    assert tilt < 5.0 and np.linalg.norm(t[:3, 3] - pose[:3, 3]) < 0.005


def test_global_search_finds_the_cup(tmp_path: Path) -> None:
    out = tmp_path / "scene"
    r = run_cli("render", str(CUP), "--pose", "0.02,0.03,0", "--seed", "1", "-o", str(out))
    assert r.code == 0, r.stderr
    truth = json.loads((out / "truth.json").read_text())
    r = run_cli(
        "detect",
        str(CUP),
        "--calib",
        str(out / "calib.json"),
        "--left",
        str(out / "left.png"),
        "--right",
        str(out / "right.png"),
        "--symmetric",
        "z",
        "--json",
        "--overlay",
        str(tmp_path / "o.png"),
    )
    assert r.code == 0, r.stderr
    best = json.loads(r.stdout)["detections"][0]
    assert np.linalg.norm(np.asarray(best["position"]) - np.asarray(truth["T_world_object"])[:3, 3]) < 0.01
    assert (tmp_path / "o.png").stat().st_size > 1000
    # The pose feeds the planner: grasps come out in the world frame too.
    pose_file = tmp_path / "det.json"
    pose_file.write_text(r.stdout)
    r = run_cli("plan", str(CUP), "--pose", str(pose_file), "--top", "2", "--json")
    assert r.code == 0, r.stderr
    doc = json.loads(r.stdout)
    g = doc["grasps"][0]
    np.testing.assert_allclose(
        np.asarray(doc["object"]["T_world_object"]) @ np.asarray(g["T_object_gripper"]), g["T_world_gripper"], atol=1e-12
    )


def test_an_empty_scene_stays_below_the_threshold(tmp_path: Path) -> None:
    out = tmp_path / "empty"
    assert run_cli("render", str(CUP), "--empty", "--seed", "2", "-o", str(out)).code == 0
    r = run_cli(
        "detect",
        str(CUP),
        "--calib",
        str(out / "calib.json"),
        "--left",
        str(out / "left.png"),
        "--right",
        str(out / "right.png"),
        "--symmetric",
        "z",
        "--depth",
        "0.3,0.65",
        "--json",
    )
    assert r.code == 1, (r.stdout, r.stderr)
    doc = json.loads(r.stdout)
    assert doc["confidence"] < stereo.DEFAULT_THRESHOLD and not doc["found"] and doc["candidates"]
    # One line says so.
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "unsure" in lines[0], r.stderr


@pytest.mark.parametrize("crease", ["-1", "nan"])
def test_a_bad_crease_angle_is_an_input_error(tmp_path: Path, crease: str) -> None:
    out = tmp_path / "scene"
    assert run_cli("render", str(CUP), "--seed", "1", "-o", str(out)).code == 0
    r = run_cli(
        "detect",
        str(CUP),
        "--calib",
        str(out / "calib.json"),
        "--left",
        str(out / "left.png"),
        "--right",
        str(out / "right.png"),
        "--crease",
        crease,
    )
    # NaN is refused when the options are parsed, as every non-finite number option is.
    expected = "'--crease': nan is not a finite number" if crease == "nan" else "crease angle"
    assert r.code == 2 and expected in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_from_opencv_places_the_second_camera() -> None:
    k = [[300, 0, 160], [0, 300, 120], [0, 0, 1]]
    c = stereo.from_opencv(k, k, np.eye(3), [-0.06, 0, 0], (320, 240))
    assert np.allclose(np.asarray(c.cameras[1]["T_world_camera"])[:3, 3], [0.06, 0, 0])
    with pytest.raises(InputError, match="distorted"):
        stereo.from_opencv(k, k, np.eye(3), [-0.06, 0, 0], (320, 240), d1=[0.1, 0, 0, 0, 0])


def one_line(r) -> None:
    assert r.code == 2, (r.code, r.stdout, r.stderr)
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr


def test_bad_inputs_are_one_line_errors(tmp_path: Path) -> None:
    out = tmp_path / "s"
    assert run_cli("render", str(CUP), "-o", str(out)).code == 0
    calib = json.loads((out / "calib.json").read_text())
    args = ["--left", str(out / "left.png"), "--right", str(out / "right.png")]
    # missing calibration keys
    bad = json.loads(json.dumps(calib))
    del bad["cameras"][0]["fx"]
    (tmp_path / "nofx.json").write_text(json.dumps(bad))
    r = run_cli("detect", str(CUP), "--calib", str(tmp_path / "nofx.json"), *args)
    one_line(r)
    assert "fx" in r.stderr
    # a distorted camera
    bad = json.loads(json.dumps(calib))
    bad["cameras"][0]["dist"] = [0.1, 0, 0, 0, 0]
    (tmp_path / "dist.json").write_text(json.dumps(bad))
    one_line(run_cli("detect", str(CUP), "--calib", str(tmp_path / "dist.json"), *args))
    # a pose that is not rigid
    bad = json.loads(json.dumps(calib))
    bad["cameras"][1]["T_world_camera"][0][0] = 2.0
    (tmp_path / "scale.json").write_text(json.dumps(bad))
    one_line(run_cli("detect", str(CUP), "--calib", str(tmp_path / "scale.json"), *args))
    # garbage image, wrong size, missing image, malformed calibration
    (tmp_path / "garbage.png").write_bytes(b"not an image at all")
    one_line(
        run_cli(
            "detect",
            str(CUP),
            "--calib",
            str(out / "calib.json"),
            "--left",
            str(tmp_path / "garbage.png"),
            "--right",
            str(out / "right.png"),
        )
    )
    from PIL import Image

    Image.new("L", (100, 80)).save(tmp_path / "small.png")
    r = run_cli(
        "detect", str(CUP), "--calib", str(out / "calib.json"), "--left", str(tmp_path / "small.png"), "--right", str(out / "right.png")
    )
    one_line(r)
    assert "100x80" in r.stderr
    one_line(
        run_cli(
            "detect", str(CUP), "--calib", str(out / "calib.json"), "--left", str(tmp_path / "none.png"), "--right", str(out / "right.png")
        )
    )
    (tmp_path / "broken.json").write_text("{not json")
    one_line(run_cli("detect", str(CUP), "--calib", str(tmp_path / "broken.json"), *args))
    one_line(run_cli("detect", str(CUP), "--calib", str(out / "calib.json"), "--left", str(out / "left.png")))
    one_line(run_cli("render", str(CUP), "--pose", "[[1,2],[3,4]]", "-o", str(tmp_path / "x")))


def test_a_support_plane_narrows_the_depths_and_bad_planes_are_one_line_errors(tmp_path: Path) -> None:
    out = tmp_path / "scene"
    assert run_cli("render", str(CUP), "--pose", "0.02,0,0", "-o", str(out)).code == 0
    truth = np.asarray(json.loads((out / "truth.json").read_text())["T_world_object"])
    args = ["detect", str(CUP), "--calib", str(out / "calib.json"), "--left", str(out / "left.png"), "--right", str(out / "right.png")]
    # The cup stands on the world's z = 0 plane (graspy render's rig looks down at it).
    r = run_cli(*args, "--symmetric", "z", "--support-plane", "0,0,1,0", "--json")
    assert r.code in (0, 1), r.stderr
    best = json.loads(r.stdout)["detections"][0]
    assert np.linalg.norm(np.asarray(best["position"]) - truth[:3, 3]) < 0.01
    # A table 5 m up is seen by no camera; a plane needs four numbers.
    one_line(run_cli(*args, "--support-plane", "0,0,1,5"))
    for bad in ("1,2", "0,0,0,1", "0,0,1,nan"):
        one_line(run_cli(*args, "--support-plane", bad))
