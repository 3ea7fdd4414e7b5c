"""Issue 22 item 4: ``graspy detect``'s default settings on the varied synthetic test set of
``tests/stereo_testset.py`` (every shipped object and, when present, real scans; textures,
lighting, noise, blur, clutter solids, occluders, distances over the whole range).

The detection rate (best pose within 1 cm and 5 degrees, symmetric twins counted the same, the
twins found from each mesh by ``stereo_testset.symmetries``) and the rate of wrong poses
reported as found (exit 0) are measured on the scenes and compared with issue 22's goals (at
least 95 % and at most 2 %). ``benches/bench_stereo.py --testset`` prints the same figures with
the time per detection.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import stereo_testset as T
from conftest import OBJECTS, requires_real

GOAL_RATE = 0.95
GOAL_WRONG_ACCEPTED = 0.02


def test_the_symmetries_are_those_of_the_shapes() -> None:
    # The reference the errors rest on: a box has its four half turns, a cube all 24
    # rotations, a cylinder a continuous axis (z) and its flips, the cup (handle) none.
    assert len(T.symmetries(OBJECTS / "box_c.obj")[0]) == 4 and not T.symmetries(OBJECTS / "box_c.obj")[1]
    assert len(T.symmetries(OBJECTS / "block.obj")[0]) == 24
    discrete, continuous = T.symmetries(OBJECTS / "cyl_j.obj")
    assert len(continuous) == 1 and abs(continuous[0][2]) == 1.0
    assert T.symmetries(OBJECTS / "cup.obj") == ([T.symmetries(OBJECTS / "cup.obj")[0][0]], [])
    # A box turned half about z is the same pose; a quarter turn is 90 degrees off.
    truth = np.eye(4)
    half = np.eye(4)
    half[:3, :3] = T.rot_axis_angle([0, 0, 1], math.pi)
    assert T.pose_error(OBJECTS / "box_c.obj", truth, half) == pytest.approx((0.0, 0.0), abs=1e-9)
    quarter = np.eye(4)
    quarter[:3, :3] = T.rot_axis_angle([0, 0, 1], math.pi / 2)
    assert T.pose_error(OBJECTS / "box_c.obj", truth, quarter)[1] == pytest.approx(90.0)


def test_scenes_are_seeded_and_show_the_object_inside_both_images() -> None:
    a, b = T.make_scene(OBJECTS / "cup.obj", 1), T.make_scene(OBJECTS / "cup.obj", 1)
    assert all(np.array_equal(x, y) for x, y in zip(a.images, b.images))
    c = T.make_scene(OBJECTS / "cup.obj", 2)
    assert not np.array_equal(a.images[0], c.images[0])
    v = np.asarray(T.mesh_of(OBJECTS / "cup.obj").vertices, dtype=float)
    assert T.inside(T.stereo.default_calibration(), v @ a.pose[:3, :3].T + a.pose[:3, 3], T.MARGIN)


def shipped_outcomes() -> list[T.Outcome]:
    return [T.run(T.make_scene(p, k)) for p in T.object_paths() if p.parent == OBJECTS for k in range(T.SCENES_PER_OBJECT)]


@pytest.fixture(scope="module")
def outcomes() -> list[T.Outcome]:
    return shipped_outcomes()


def test_the_set_is_large_enough(outcomes: list[T.Outcome]) -> None:
    assert len(outcomes) >= 40


#: The levels this branch measured (docs/stereo.md, Status: 22 % and 5.6 % of the 54 shipped
#: scenes), with a scene's margin, so that a change that loses ground fails here.
FLOOR_RATE = 0.2
CEILING_WRONG_ACCEPTED = 0.075


def test_default_settings_keep_the_measured_levels(outcomes: list[T.Outcome]) -> None:
    s = T.summary(outcomes)
    assert s["detection_rate"] >= FLOOR_RATE, s
    assert s["wrong_accepted_rate"] <= CEILING_WRONG_ACCEPTED, (s, [o.scene for o in outcomes if o.accepted and not o.correct])


def test_empty_scenes_are_not_reported_as_found() -> None:
    # The same scenes without the object: the confidence stays below the default threshold in
    # all but a few (clutter solids and rectangles can look like the object).
    paths = [p for p in T.object_paths() if p.parent == OBJECTS][::3]
    accepted = [p.stem for p in paths if T.run(T.make_scene(p, 0, empty=True)).accepted]
    assert len(accepted) <= 1, accepted


@pytest.mark.xfail(strict=True, reason="issue 22 item 4's goal is not met yet (docs/stereo.md, Status)")
def test_default_settings_meet_the_goals(outcomes: list[T.Outcome]) -> None:
    s = T.summary(outcomes)
    wrong = [o.scene for o in outcomes if not o.correct]
    assert s["detection_rate"] >= GOAL_RATE, (s, wrong)
    assert s["wrong_accepted_rate"] <= GOAL_WRONG_ACCEPTED, (s, [o.scene for o in outcomes if o.accepted and not o.correct])


@requires_real
def test_real_scans_are_rendered_and_searched() -> None:
    # One scene of one real scan (they take seconds each: 16,384 faces): the generator and the
    # error measure run on them; the bench reports their rate.
    path = T.REAL / T.REAL_MESHES[-1]
    o = T.run(T.make_scene(path, 0))
    assert math.isfinite(o.position_error) and o.seconds > 0
