"""Seed 004's object wrench space fit (simox_quality) and robustness to pose errors (section 3.2)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import graspy
import numpy as np
import pytest
import quality_reference as ref
from conftest import OBJECTS, run_cli
from graspy.quality import evaluate, object_wrench_space, torque_radius
from graspy.robustness import RobustnessOptions, evaluate_robustness, face_diagonal

CUP = OBJECTS / "cup.obj"
# A RAMCIP-style grasp on the cup from the side, thumb against two fingers, at mid-height.
CUP_GRASP = {"pose": [[0, 0, 1, 0.0], [0, 1, 0, 0], [-1, 0, 0, 0.04], [0, 0, 0, 1]], "width": 0.12}


@pytest.fixture(scope="module")
def cup():
    mesh = graspy.load_mesh(CUP)
    a = graspy.analyze(mesh)
    return mesh, a, torque_radius(mesh, a.center_of_mass)


def test_object_wrench_space_is_seeded_and_on_the_surface(cup) -> None:
    mesh, a, r = cup
    ows = object_wrench_space(mesh, center=a.center_of_mass, torque_radius=r, samples=50, seed=3)
    assert ows.shape == (400, 6)
    np.testing.assert_array_equal(ows, object_wrench_space(mesh, center=a.center_of_mass, torque_radius=r, samples=50, seed=3))
    assert not np.array_equal(ows, object_wrench_space(mesh, center=a.center_of_mass, torque_radius=r, samples=50, seed=4))
    # Each sample's 8 edges share a normal component of 1 along its (unit) inward normal: their
    # mean force is that normal.
    forces = ows[:, :3].reshape(50, 8, 3)
    normals = forces.mean(axis=1)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-12)


def test_simox_quality_matches_the_reference(cup) -> None:
    mesh, a, r = cup
    ows = object_wrench_space(mesh, center=a.center_of_mass, torque_radius=r, samples=100, seed=1)
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(40):
        p = rng.normal(size=(3, 3))
        p = 0.04 * p / np.linalg.norm(p, axis=1, keepdims=True) + a.center_of_mass
        n = -(p - a.center_of_mass) + 0.02 * rng.normal(size=(3, 3))
        q = evaluate(p[None], n[None], center=a.center_of_mass, torque_radius=r, ows=ows)
        w = ref.wrenches(p, n, 0.5, a.center_of_mass, r)
        fc, eps, _ = ref.hull_metrics(w)
        if not fc or eps < 1e-12:
            assert q.simox_quality[0] == 0.0
            continue
        assert q.simox_quality[0] == pytest.approx(ref.ows_fit(w, ows), rel=1e-9)
        checked += 1
    assert checked >= 5


def options(**kw) -> RobustnessOptions:
    return RobustnessOptions(**kw)


def robust(cup, grasp=CUP_GRASP, **kw):
    mesh, a, r = cup
    return evaluate_robustness(
        mesh,
        [grasp],
        graspy.load_hand("ramcip"),
        center=a.center_of_mass,
        torque_radius=r,
        extents=a.extents,
        mu=0.5,
        cone_edges=8,
        torsion=0.0,
        options=options(**kw),
    )[0]


def test_no_error_means_no_change(cup) -> None:
    rec = robust(cup, samples=5, position_sigma=0.0, rotation_sigma=0.0)
    assert rec["nominal_epsilon"] > 0
    assert rec["position_error"] == [0.0] * 5 and rec["orientation_error"] == [0.0] * 5
    assert rec["quality_drop_percent"] == [pytest.approx(0.0, abs=1e-9)] * 5
    assert rec["probability_force_closure"] == 1.0


def test_errors_follow_seed_004_equations(cup) -> None:
    mesh, a, _ = cup
    l = face_diagonal(a.extents)
    assert l == pytest.approx(math.hypot(a.extents[0], a.extents[1]))
    truth = np.eye(4)
    truth[:3, 3] = [0.3, 0.1, 0.8]
    angle = 0.4
    c, s = math.cos(angle), math.sin(angle)
    estimate = truth.copy()
    estimate[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    estimate[:3, 3] += [0.004, -0.003, 0.0]
    rec = robust(cup, pairs=[(truth, estimate)])
    assert rec["position_error"][0] == pytest.approx(0.005 / l, rel=1e-12)
    # e_o = |(n_e x n_g + s_e x s_g + a_e x a_g)| / 2 = sin(angle) for a rotation about one axis.
    cols = sum(np.cross(estimate[:3, j], truth[:3, j]) for j in range(3)) / 2
    assert rec["orientation_error"][0] == pytest.approx(np.linalg.norm(cols), rel=1e-12)
    assert rec["orientation_error"][0] == pytest.approx(math.sin(angle), rel=1e-12)


def test_seeded_and_reproducible(cup) -> None:
    a = robust(cup, samples=20, seed=7)
    b = robust(cup, samples=20, seed=7)
    c = robust(cup, samples=20, seed=8)
    assert a == b and a != c


def test_orientation_errors_hurt_more_than_position_errors(cup) -> None:
    """Seed 004 section 3.2: with errors of the size RAMCIP's vision makes (mean e_p 0.063, mean
    e_o 0.22), perturbing the position barely changes the quality; perturbing the orientation
    drops it far more."""
    position = robust(cup, samples=200, position_sigma=0.0055, rotation_sigma=0.14, kind="position", seed=1)
    orientation = robust(cup, samples=200, position_sigma=0.0055, rotation_sigma=0.14, kind="orientation", seed=1)
    assert np.mean(position["position_error"]) == pytest.approx(0.063, rel=0.25)
    assert np.mean(orientation["orientation_error"]) == pytest.approx(0.22, rel=0.3)
    assert orientation["mean_quality_drop_percent"] > 2 * position["mean_quality_drop_percent"]


def test_cli_robustness_and_pose_pairs(tmp_path: Path) -> None:
    grasps = tmp_path / "g.json"
    grasps.write_text(json.dumps({"grasps": [CUP_GRASP]}))
    result = run_cli("score", str(grasps), "--object", str(CUP), "--hand", "ramcip", "--robustness", "--samples", "10", "--json")
    assert result.code == 0, result.stderr
    rec = json.loads(result.stdout)["grasps"][0]["scores"]["robustness"]
    assert rec["samples"] == 10 and len(rec["quality_drop_percent"]) == 10
    pairs = tmp_path / "pairs.json"
    pairs.write_text(json.dumps([{"truth": np.eye(4).tolist(), "estimate": np.eye(4).tolist()}]))
    same = run_cli("score", str(grasps), "--object", str(CUP), "--hand", "ramcip", "--robustness", "--pose-pairs", str(pairs), "--json")
    assert same.code == 0, same.stderr
    assert json.loads(same.stdout)["grasps"][0]["scores"]["robustness"]["position_error"] == [0.0]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"truth": [[1, 0], [0, 1]]}]))
    failed = run_cli("score", str(grasps), "--object", str(CUP), "--robustness", "--pose-pairs", str(bad))
    assert failed.code == 2 and failed.stderr.count("\n") == 1 and "bad.json" in failed.stderr
