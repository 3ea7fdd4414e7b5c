"""`graspy.reliability` and its commands (seed 002: three-finger planar grasp features and
reliability learned from experience with a distance-weighted KNN): the Rust features against
the plain numpy reference of tests/reliability_reference.py on random poses on several
contours, hand-computed grasps (a pinch on a box, an equilateral grasp of a disc, the finger
limit, the spread, a tilted pinch), the KNN's kernel, posterior and risk worked by hand, the
seed's Tables 2, 5 and 6, leave-one-grasp-out without leaks, the K/T search, the synthetic
experience, the command line and bad input."""

from __future__ import annotations

import json
import math
import re
import zlib
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import reliability_reference as ref
from conftest import OBJECTS, REPO, run_cli
from graspy import reliability
from graspy.cops import load_contour
from graspy.errors import InputError
from graspy.hands import Hand, load_hand
from graspy.reliability import Experience, Model

HAND = load_hand("barrett")
PH = HAND.planar
assert PH is not None
SCHEMA = json.loads((REPO / "python/graspy/schemas/grasps.schema.json").read_text())
BOX_C = OBJECTS / "box_c.obj"
DESCRIPTORS = ("contacts", "forces", "normals", "extensions", "deviations", "curvatures")
#: Seed 002 Table 1: grasps per class, in the order E D C B A.
TABLE_1 = {"light_low": (102, 84, 33, 27, 18), "light_high": (51, 97, 56, 38, 118), "heavy_high": (95, 92, 29, 2, 2)}
#: Seed 002 Table 5's "Random" column (%), error types 0..4.
TABLE_5_RANDOM = {
    "light_low": (28.1, 36.5, 17.9, 12.2, 5.3),
    "light_high": (23.5, 26.2, 20.3, 20.7, 9.3),
    "heavy_high": (37.9, 47.4, 12.4, 1.5, 0.8),
}


# ---- contours and hands ---------------------------------------------------------------------


def write_contour(path: Path, points: np.ndarray, **extra: object) -> Path:
    path.write_text(json.dumps({"points": np.asarray(points).tolist(), **extra}))
    return path


def densify(corners: np.ndarray, step: float) -> np.ndarray:
    """A polygon's corners with points every ~`step` along each edge (corners kept)."""
    out = []
    for i in range(len(corners)):
        a, b = corners[i], corners[(i + 1) % len(corners)]
        m = max(1, round(float(np.linalg.norm(b - a)) / step))
        out.extend(a + (b - a) * t for t in np.arange(m) / m)
    return np.asarray(out)


def box(width: float, height: float, centre=(0.0, 0.0)) -> np.ndarray:
    w, h = width / 2, height / 2
    return np.array([[w, -h], [w, h], [-w, h], [-w, -h]]) + np.asarray(centre)


def ellipse(a: float, b: float, n: int, centre=(0.0, 0.0), phase: float = 0.0) -> np.ndarray:
    t = phase + 2 * np.pi * np.arange(n) / n
    return np.c_[a * np.cos(t), b * np.sin(t)] + np.asarray(centre)


def l_shape() -> np.ndarray:
    """A concave L: 10 x 8 cm with a 5 x 4 cm notch, a point every 2 mm."""
    corners = np.array([[0.0, 0.0], [0.10, 0.0], [0.10, 0.04], [0.05, 0.04], [0.05, 0.08], [0.0, 0.08]]) - [0.04, 0.03]
    return densify(corners, 0.002)


def star(rng: np.random.Generator, n: int) -> np.ndarray:
    """A star-shaped (so simple), concave, deliberately asymmetric polygon (its principal axes
    are well defined: q5's M_L and m_L need them)."""
    t = 2 * np.pi * np.arange(n) / n
    r = 0.04 * (1 + 0.22 * np.cos(5 * t + 0.3) + 0.12 * np.cos(2 * t + 1.0) + 0.05 * np.sin(3 * t))
    return np.c_[r * np.cos(t), r * np.sin(t)] + rng.normal(0.0, 0.005, 2)


def hand_with(tmp_path: Path, **planar: object) -> Hand:
    """The Barrett preset with some [planar] keys replaced, as a hand file."""
    text = (REPO / "rust/graspy-core/hands/barrett.toml").read_text()
    head, _, section = text.partition("[planar]")
    values: dict[str, object] = {}
    for line in section.splitlines():
        line = line.split("#", 1)[0].strip()
        if "=" in line:
            key, value = (s.strip() for s in line.split("=", 1))
            values[key] = value
    for key, value in planar.items():
        values[key] = json.dumps(list(value)) if isinstance(value, (tuple, list)) else repr(float(value))
    body = "\n".join(f"{k} = {v}" for k, v in values.items())
    path = tmp_path / "hand.toml"
    path.write_text(head.replace('name = "barrett"', 'name = "barrett_test"') + "[planar]\n" + body + "\n")
    return load_hand(path)


def pose_grid_near(contour, rng: np.random.Generator, m: int) -> np.ndarray:
    """Random poses: the candidate grid perturbed (most are grasps) and uniform ones over the
    object's box (many are not), with spreads in [0.02, spread_max] or exactly 0 (a pinch),
    plus a few with a spread out of range."""
    cand = reliability.candidate_poses(contour.points, HAND)
    near = cand[rng.choice(len(cand), m)] + rng.normal(0.0, [0.004, 0.004, 0.05, 0.0], (m, 4))
    lo, hi = contour.points.min(axis=0), contour.points.max(axis=0)
    uniform = np.c_[
        rng.uniform(lo[0] - 0.03, hi[0] + 0.03, m), rng.uniform(lo[1] - 0.03, hi[1] + 0.03, m), rng.uniform(0, 2 * np.pi, m), np.zeros(m)
    ]
    poses = np.r_[near, uniform]
    spreads = rng.uniform(0.02, PH.spread_max, len(poses))
    spreads[rng.random(len(poses)) < 0.2] = 0.0
    poses[:, 3] = spreads
    bad = poses[:4].copy()
    bad[:, 3] = [-0.1, -1e-9, PH.spread_max + 1e-6, 2.0]
    return np.r_[poses, bad]


def contour_cases(tmp_path: Path, name: str):
    rng = np.random.default_rng(20020)
    if name == "box_json":
        return load_contour(write_contour(tmp_path / "box.json", box(0.10, 0.06, (0.01, -0.005))), points=160)
    if name == "ellipse_json":
        return load_contour(write_contour(tmp_path / "ellipse.json", ellipse(0.05, 0.03, 240, (0.01, -0.02))), points=0)
    if name == "l_shape_json":
        return load_contour(write_contour(tmp_path / "l.json", l_shape()), points=0)
    if name == "star_json":
        return load_contour(write_contour(tmp_path / "star.json", star(rng, 180)), points=0)
    if name == "box_c_obj":
        return load_contour(BOX_C)
    raise AssertionError(name)


# ---- the features against the reference -----------------------------------------------------


def assert_matches_reference(contour, hand: Hand, poses: np.ndarray) -> tuple[int, int]:
    got = reliability.evaluate(contour.points, hand, poses)
    assert hand.planar is not None
    want = ref.evaluate(contour.points, hand.planar, poses)
    np.testing.assert_array_equal(got.status, want["status"])
    ok = got.feasible
    assert np.isnan(got.features[~ok]).all() and np.isfinite(got.features[ok]).all()
    for key in DESCRIPTORS:
        np.testing.assert_allclose(getattr(got, key)[ok], want[key][ok], rtol=1e-9, atol=1e-9, err_msg=key)
    perimeter = ref.outline(contour.points).perimeter
    arc = (got.contact_arc[ok] - want["contact_arc"][ok] + perimeter / 2) % perimeter - perimeter / 2
    assert np.abs(arc).max() < 1e-9
    assert_features_match(got, want, ok)
    return int(ok.sum()), len(poses)


def assert_features_match(got, want, ok: np.ndarray) -> None:
    """Features to 1e-9 (relative or absolute), except where the foci are ill-conditioned:
    nearly parallel lines (a pinch, whose spread 0 makes the force lines parallel, or the ideal
    normals of contacts on one straight side) make the least-squares focus's condition number
    `c` up to ~1e9, where rounding alone moves it by ~1e-16 c (the reference solves in extended
    precision). There the foci are compared to 1e-15 c m and q2 and q5 to 1e-14 c (relative)
    or 1e-13 c (absolute)."""
    cond = want["focus_condition"][ok][:, None]
    for key in ("real_focus", "ideal_focus"):
        g, w = getattr(got, key)[ok], want[key][ok]
        assert (np.abs(g - w) <= 1e-9 + 1e-9 * np.abs(w) + 1e-15 * cond).all(), key
    exact = [0, 2, 3, 5, 6, 7, 8]
    np.testing.assert_allclose(got.features[ok][:, exact], want["features"][ok][:, exact], rtol=1e-9, atol=1e-9)
    g, w = got.features[ok][:, [1, 4]], want["features"][ok][:, [1, 4]]
    assert (np.abs(g - w) <= 1e-9 + 1e-13 * cond + np.maximum(1e-9, 1e-14 * cond) * np.abs(w)).all()
    well = cond[:, 0] < 1e5
    assert well.mean() > 0.5
    np.testing.assert_allclose(g[well], w[well], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", ["box_json", "ellipse_json", "l_shape_json", "star_json", "box_c_obj"])
def test_features_equal_the_reference_on_random_poses(tmp_path: Path, name: str) -> None:
    contour = contour_cases(tmp_path, name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    poses = pose_grid_near(contour, rng, 600)
    feasible, total = assert_matches_reference(contour, HAND, poses)
    assert 0.25 * total < feasible < total  # both kinds of poses are exercised
    got = reliability.evaluate(contour.points, HAND, poses)
    assert set(np.unique(got.status)) >= {0, 2, 4}


def test_features_equal_the_reference_on_the_candidate_grid_and_for_another_hand(tmp_path: Path) -> None:
    contour = contour_cases(tmp_path, "l_shape_json")
    poses = reliability.candidate_poses(contour.points, HAND, reliability.PlanarSampling(12, 4, 5, 3))
    poses = poses[poses[:, 3] > 0]  # the pinches' foci are compared above, with their rounding
    # The grid puts contacts exactly halfway between contour points, where "the nearest point"
    # of q9's window is a tie (either is right): move the palm by up to a micrometre.
    poses[:, :2] += np.random.default_rng(3).uniform(-1e-6, 1e-6, (len(poses), 2))
    assert_matches_reference(contour, HAND, poses)
    other = hand_with(
        tmp_path,
        thumb_base=(0.01, -0.03),
        finger_base=(0.03, 0.02),
        optimal_extension=0.03,
        positioning_error=0.006,
        friction=0.7,
        curvature_threshold=0.1,
        region_length=0.004,
        min_extension=-0.01,
        max_extension=0.09,
    )
    assert other.planar is not None and other.planar.friction == 0.7
    rng = np.random.default_rng(7)
    poses = pose_grid_near(contour, rng, 300)
    poses[:, 3] = np.where(poses[:, 3] == 0, 0.3, poses[:, 3])
    assert_matches_reference(contour, other, poses)


def test_status_codes(tmp_path: Path) -> None:
    contour = load_contour(write_contour(tmp_path / "box.json", box(0.12, 0.08)), points=200)
    poses = np.array(
        [
            [0.0, 0.0, 0.0, 0.0],  # a pinch: a grasp
            [0.0, 0.0, 0.0, -0.01],  # spread < 0
            [0.0, 0.0, 0.0, PH.spread_max + 0.01],
            [0.5, 0.0, 0.0, 0.3],  # far away: every finger closes on nothing
            [0.0, -0.15, 0.0, 0.0],  # finger 1 starts at y = -0.15 + 0.025 + 0.12 inside the box
            [0.0, 0.12, 0.0, 0.0],  # the fingers close above the box, the thumb starts inside it
        ]
    )
    r = reliability.evaluate(contour.points, HAND, poses)
    assert r.status.tolist() == [0, 4, 4, 2, 1, 2]
    assert reliability.INFEASIBLE[1].startswith("a fingertip starts inside")
    want = ref.evaluate(contour.points, PH, poses)
    assert want["status"].tolist() == r.status.tolist()


def test_a_stroke_entirely_inside_the_object_starts_inside(tmp_path: Path) -> None:
    big = load_contour(write_contour(tmp_path / "big.json", box(1.0, 1.0)), points=0)
    r = reliability.evaluate(big.points, HAND, [[0.0, 0.0, 0.0, 0.3]])
    assert ref.evaluate(big.points, PH, [[0.0, 0.0, 0.0, 0.3]])["status"].tolist() == [1]
    assert r.status.tolist() == [1]


# ---- hand-computed grasps -------------------------------------------------------------------


def test_pinch_on_box_c_by_hand() -> None:
    """A pinch (spread 0) centred on objects/box_c.obj (12 x 8 cm): the fingers meet the top
    edge at x = +-2.5 cm, the thumb the bottom edge; every extension is 4 - 2.5 = 1.5 cm."""
    c = load_contour(BOX_C)
    h = 0.04
    for ox in (0.0, 0.01, -0.01):  # no finger within lambda = 2 cm of a corner
        r = reliability.evaluate(c.points, HAND, [[ox, 0.0, 0.0, 0.0]])
        assert r.status.tolist() == [0]
        np.testing.assert_allclose(r.contacts[0], [[ox + 0.025, h], [ox - 0.025, h], [ox, -h]], atol=1e-15)
        np.testing.assert_allclose(r.extensions[0], [0.015] * 3, atol=1e-15)
        np.testing.assert_allclose(r.forces[0], [[0, -1], [0, -1], [0, 1]], atol=1e-15)
        np.testing.assert_allclose(r.normals[0], [[0, -1], [0, -1], [0, 1]], atol=1e-15)
        # Parallel lines: the focus is the family's point nearest the contacts' centroid.
        np.testing.assert_allclose(r.real_focus[0], [ox, h / 3], atol=1e-12)
        alpha = 2 * math.atan(0.025 / (2 * h))  # the thumb's angle; the other two are (pi - alpha) / 2
        want = [
            0.0,
            0.0,
            0.0,
            0.0,
            4 * math.hypot(ox, h / 3) / (0.12 + 0.08),
            0.0,
            1 - 3 * alpha / math.pi,
            0.0096 / (4 * 0.5 * 0.05 * 2 * h),
            3 * PH.curvature_threshold,
        ]
        np.testing.assert_allclose(r.features[0], want, rtol=1e-12, atol=1e-12)


def test_equal_extensions_give_q3_zero_and_unequal_the_formula() -> None:
    c = load_contour(BOX_C)
    for oy in (0.0, 0.004, -0.007):
        r = reliability.evaluate(c.points, HAND, [[0.003, oy, 0.0, 0.0]])
        e = r.extensions[0]
        # Fingers reach h - 2.5 cm - oy, the thumb h - 2.5 cm + oy.
        np.testing.assert_allclose(e, [0.015 - oy, 0.015 - oy, 0.015 + oy], atol=1e-15)
        assert r.features[0, 2] == pytest.approx(8 * oy**2 / PH.optimal_extension**2, abs=1e-15)
        if oy == 0.0:
            assert r.features[0, 2] < 1e-28


def test_finger_limit_q6(tmp_path: Path) -> None:
    """A pinch on a 12 x 18 cm box: every extension 9 - 2.5 = 6.5 cm < eta = 7 cm, q6 = 0;
    moving the palm by oy lengthens the thumb (or the fingers) by oy."""
    c = load_contour(write_contour(tmp_path / "tall.json", box(0.12, 0.18)), points=300)
    eta, lam = PH.optimal_extension, PH.positioning_error
    cases = {
        0.0: 0.0,
        0.004: 0.0,
        0.01: ((0.075 - eta) / lam) ** 2,
        0.02: ((0.085 - eta) / lam) ** 2,
        -0.01: 2 * ((0.075 - eta) / lam) ** 2,
    }
    for oy, want in cases.items():
        r = reliability.evaluate(c.points, HAND, [[0.0, oy, 0.0, 0.0]])
        assert r.status.tolist() == [0]
        assert r.extensions[0].max() > eta or want == 0.0
        assert r.features[0, 5] == pytest.approx(want, rel=1e-12, abs=1e-15), oy
        assert (r.features[0, 5] == 0.0) == (want == 0.0)
    assert cases[0.01] == pytest.approx(0.0625)


def equilateral_setup(tmp_path: Path, equal_extensions: bool):
    """A disc (a regular 360-gon of radius 4 cm with vertices at 30 + k deg) and a pose with
    spread 60 deg whose three force lines meet at the disc's centre: the forces are 120 deg
    apart, so the contacts (vertices at 30, 150 and 270 deg) form an equilateral triangle.

    The Barrett finger lines (bases (+-2.5, 2.5) cm) cross the thumb's line x = 0 at
    y_c = 2.5 (1 - cot 60 deg) cm, d_f = 2.5 / sin 60 deg cm from a finger base; the thumb base
    is 2.5 + y_c cm below. With `equal_extensions` the thumb base is moved to d_f below y_c."""
    radius, centre = 0.04, np.array([0.013, -0.006])
    points = ellipse(radius, radius, 360, centre, phase=math.radians(30))
    contour = load_contour(write_contour(tmp_path / "disc.json", points), points=0)
    theta = math.pi / 3
    fx, fy = PH.finger_base
    y_c = fy - fx / math.tan(theta)
    d_f = fx / math.sin(theta)
    hand = HAND
    d_t = y_c - PH.thumb_base[1]
    if equal_extensions:
        hand = hand_with(tmp_path, thumb_base=(0.0, y_c - d_f))
        d_t = d_f
    pose = [centre[0], centre[1] - y_c, 0.0, theta]
    return contour, hand, pose, radius, centre, d_f, d_t


@pytest.mark.parametrize("equal_extensions", [False, True])
def test_equilateral_grasp_of_a_disc_gives_q7_zero(tmp_path: Path, equal_extensions: bool) -> None:
    contour, hand, pose, radius, centre, d_f, d_t = equilateral_setup(tmp_path, equal_extensions)
    assert hand.planar is not None
    r = reliability.evaluate(contour.points, hand, [pose])
    assert r.status.tolist() == [0]
    # The construction: contacts on the circle at 30, 150, 270 deg, an equilateral triangle.
    angles = np.radians([30.0, 150.0, 270.0])
    np.testing.assert_allclose(r.contacts[0], centre + radius * np.c_[np.cos(angles), np.sin(angles)], atol=1e-15)
    sides = np.linalg.norm(r.contacts[0] - np.roll(r.contacts[0], 1, axis=0), axis=1)
    np.testing.assert_allclose(sides, radius * math.sqrt(3), rtol=1e-13)
    np.testing.assert_allclose(r.extensions[0], [radius - d_f, radius - d_f, radius - d_t], atol=1e-15)
    np.testing.assert_allclose(r.real_focus[0], centre, atol=1e-14)
    np.testing.assert_allclose(r.ideal_focus[0], centre, atol=1e-14)
    q = r.features[0]
    n = 360
    area = 0.5 * n * radius**2 * math.sin(2 * math.pi / n)
    step = 2 * radius * math.sin(math.pi / n)
    k = round(hand.planar.positioning_error / step)
    assert k == 29
    e_f, e_t = radius - d_f, radius - d_t
    want = [
        0.0,
        0.0,
        2 * (e_f - e_t) ** 2 / hand.planar.optimal_extension**2,
        0.0,
        0.0,
        0.0,
        0.0,
        area / (4 * 3 * math.sqrt(3) / 4 * radius**2),
        # every vertex turns by 2 pi / n (convex: negative), and the weights sum to k
        3 * hand.planar.curvature_threshold + 3 * 2 * math.pi * k / n,
    ]
    np.testing.assert_allclose(q, want, rtol=1e-12, atol=1e-12)
    assert q[6] < 1e-13  # q7: the point arrangement of an equilateral triangle
    if equal_extensions:
        assert q[2] < 1e-28
    else:
        assert q[2] > 1e-3


def test_finger_spread_q4(tmp_path: Path) -> None:
    contour = load_contour(write_contour(tmp_path / "disc.json", ellipse(0.04, 0.04, 200)), points=0)
    cases = {
        0.0: 0.0,
        math.pi / 6: 0.0,
        math.pi / 3: 0.0,
        math.radians(70): 0.5,
        math.radians(75): 1.0,
        math.pi / 3 + 1e-3: (math.pi / 6) / (math.pi / 6 - 1e-3) - 1,
    }
    poses = [[0.0, -0.005, 0.3, s] for s in cases]
    r = reliability.evaluate(contour.points, HAND, poses)
    assert r.feasible.all()
    np.testing.assert_allclose(r.features[:, 3], list(cases.values()), rtol=1e-12, atol=1e-15)
    assert PH.spread_max == pytest.approx(math.radians(75))


def test_force_line_q1(tmp_path: Path) -> None:
    """Forces along the normals give q1 = 0; a pinch turned by phi deviates phi at each contact:
    q1 = 4/3 (3 phi^2) / atan(mu)^2."""
    c = load_contour(BOX_C)
    r = reliability.evaluate(c.points, HAND, [[0.0, 0.0, 0.0, 0.0]])
    assert r.features[0, 0] == 0.0
    for phi in (0.05, 0.1, -0.15):
        r = reliability.evaluate(c.points, HAND, [[0.0, 0.0, phi, 0.0]])
        np.testing.assert_allclose(r.deviations[0], [abs(phi)] * 3, rtol=1e-12)
        assert r.features[0, 0] == pytest.approx(4 / 3 * 3 * phi**2 / math.atan(PH.friction) ** 2, rel=1e-12)
    contour, hand, pose, *_ = equilateral_setup(tmp_path, False)
    r = reliability.evaluate(contour.points, hand, [pose])
    assert r.features[0, 0] < 1e-25


# ---- KNN, risk and the seed's tables ---------------------------------------------------------


def nine(q1: list[float]) -> np.ndarray:
    x = np.zeros((len(q1), 9))
    x[:, 0] = q1
    return x


def test_kernel_posterior_and_risk_by_hand() -> None:
    """Four grasps along q1: 0 (A), 1 (A), 3 (E), 10 (E); the query at q1 = 1 with K = 3, T = 1.
    Its neighbours are at d = 0, 1, 2 with K(d) = 1, 1/2, 1/3 (sum 11/6): P(A) = 9/11, P(E) =
    2/11. Under 2c, R(A) = P(E) E(A, E) = 2/11, R(B) = 0.75 P(E) = 1.5/11, R(C) = 0.25 P(A) +
    0.5 P(E) = 3.25/11, R(D) = 0.5 P(A) + 0.25 P(E) = 5/11, R(E) = 0.75 P(A) = 6.75/11: the
    least risk is B although A is the most probable. Under 2a, R(A) = 2/11 is the least."""
    model = Model(nine([0.0, 1.0, 3.0, 10.0]), np.array([0, 0, 4, 4], dtype=np.uint8), 3, 1.0, np.ones(9))
    p = model.predict(nine([1.0]), table="2c")
    np.testing.assert_allclose(p.posteriors[0], [9 / 11, 0, 0, 0, 2 / 11], rtol=1e-14)
    np.testing.assert_allclose(p.risks[0], np.array([2, 1.5, 3.25, 5, 6.75]) / 11, rtol=1e-14)
    assert (p.most_probable[0], p.least_risk[0]) == (0, 1)
    assert p.record(0)["class"] == "B" and p.record(0)["most_probable"] == "A"
    p = model.predict(nine([1.0]), table="2a")
    np.testing.assert_allclose(p.risks[0], np.array([2, 4.5 + 2, 9 + 2, 9 + 2, 9]) / 11, rtol=1e-14)
    assert p.least_risk[0] == 0
    # The reference agrees, and K larger than the data uses all four: weights 1, 1/2, 1/3, 1/10.
    np.testing.assert_allclose(
        ref.posteriors(nine([0, 1, 3, 10]), [0, 0, 4, 4], nine([1.0]), 3, 1.0)[0], [9 / 11, 0, 0, 0, 2 / 11], rtol=1e-14
    )
    big = Model(nine([0.0, 1.0, 3.0, 10.0]), np.array([0, 0, 4, 4], dtype=np.uint8), 10, 1.0, np.ones(9))
    total = 1 + 1 / 2 + 1 / 3 + 1 / 10
    np.testing.assert_allclose(big.predict(nine([1.0])).posteriors[0], [1.5 / total, 0, 0, 0, (1 / 3 + 1 / 10) / total], rtol=1e-14)
    # T scales distances: T = 2 gives K(d) = 1, 2/3, 1/2.
    half = Model(nine([0.0, 1.0, 3.0, 10.0]), np.array([0, 0, 4, 4], dtype=np.uint8), 3, 2.0, np.ones(9))
    np.testing.assert_allclose(half.predict(nine([1.0])).posteriors[0], [(5 / 3) / (13 / 6), 0, 0, 0, 0.5 / (13 / 6)], rtol=1e-14)
    # The feature scales divide before the distance: scale 10 on q1 makes T = 1 act like T = 10 on raw q1.
    scaled = Model(nine([0.0, 1.0, 3.0, 10.0]), np.array([0, 0, 4, 4], dtype=np.uint8), 3, 0.1, np.array([10.0] + [1.0] * 8))
    np.testing.assert_allclose(scaled.predict(nine([1.0])).posteriors[0], p.posteriors[0], rtol=1e-14)


def test_kernel_ties_and_a_query_far_away() -> None:
    # Equidistant neighbours of different classes with K = 2: equal posteriors; ties of the most
    # probable class go to the less reliable one.
    model = Model(nine([-1.0, 1.0, 5.0]), np.array([0, 3, 4], dtype=np.uint8), 2, 0.5, np.ones(9))
    p = model.predict(nine([0.0]))
    np.testing.assert_allclose(p.posteriors[0], [0.5, 0, 0, 0.5, 0], rtol=1e-15)
    assert p.most_probable[0] == 3
    assert ref.most_probable(p.posteriors)[0] == 3


def test_posteriors_and_decisions_equal_the_reference_on_random_data() -> None:
    rng = np.random.default_rng(4)
    train = rng.gamma(2.0, 0.5, (400, 9))
    labels = rng.integers(0, 5, 400).astype(np.uint8)
    queries = rng.gamma(2.0, 0.5, (150, 9))
    scales = rng.uniform(0.5, 2.0, 9)
    for k, t in ((1, 1.0), (7, 0.2), (31, 5.0)):
        model = Model(train, labels, k, t, scales)
        for table in ("2a", "2b", "2c"):
            p = model.predict(queries, table=table)
            want = ref.posteriors(train, labels, queries, k, t, scales)
            np.testing.assert_allclose(p.posteriors, want, rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(p.risks, ref.risks(want, table), rtol=1e-12, atol=1e-15)
            np.testing.assert_array_equal(p.least_risk, ref.least_risk(p.posteriors, table))
            np.testing.assert_array_equal(p.most_probable, ref.most_probable(p.posteriors))


def test_error_tables_are_seed_table_2_as_printed() -> None:
    for name in ("2a", "2b", "2c"):
        np.testing.assert_array_equal(reliability.error_table(name), ref.table_abcde(name))
    a, b, c = (reliability.error_table(n) for n in ("2a", "2b", "2c"))
    A, B, C, D, E = range(5)
    # 2a: any wrong prediction fails, except half a failure for one class lower than the real one.
    assert a[D, C] == 0.5 and a[E, D] == 0.5 and a[B, A] == 0.5 and a[C, D] == 1.0 and a[A, B] == 1.0
    assert np.trace(a) == 0 and (a == 0.5).sum() == 4 and (a == 1.0).sum() == 16
    # 2b: the super-classes {A, B, C} and {D, E}.
    good, bad = [A, B, C], [D, E]
    assert (b[np.ix_(good, good)] == 0).all() and (b[np.ix_(bad, bad)] == 0).all()
    assert (b[np.ix_(good, bad)] == 1).all() and (b[np.ix_(bad, good)] == 1).all()
    # 2c: by the distance between the classes, softer for a prediction less stable than the real class.
    assert c[A, E] == 1.0 and c[E, A] == 0.75 and c[B, A] == 0.0 and c[A, B] == 0.25 and c[C, A] == 0.25
    for i in range(5):
        for j in range(5):
            if i < j:  # predicted more reliable than real: 0.25 per class of distance
                assert c[i, j] == 0.25 * (j - i)
            elif i > j:
                assert c[i, j] == 0.25 * (i - j - 1)
    with pytest.raises(InputError, match="unknown error table"):
        reliability.error_table("2d")


def summary(predicted, real, table: str = "2a"):
    from graspy import _core

    s = _core.knn_summary(np.asarray(predicted, dtype=np.uint8), np.asarray(real, dtype=np.uint8), table)
    return s["error_types"], s["confusion"], s["random_error_types"], s["priors"], s["mean_error"]


@pytest.mark.parametrize("data", sorted(TABLE_1))
def test_random_baseline_reproduces_seed_table_5(data: str) -> None:
    """Table 5's "Random" column from Table 1's class counts: P(|predicted - real| = t) with
    both drawn from the priors."""
    counts_edcba = TABLE_1[data]
    real = np.repeat(np.arange(5), counts_edcba[::-1])  # A..E
    _, _, random_types, priors, _ = summary(np.zeros_like(real), real)
    np.testing.assert_allclose(priors, np.array(counts_edcba[::-1]) / sum(counts_edcba), rtol=1e-15)
    np.testing.assert_allclose(100 * random_types, TABLE_5_RANDOM[data], atol=0.05 + 1e-9)
    np.testing.assert_allclose(random_types, ref.random_error_types(priors), rtol=1e-14)
    assert random_types.sum() == pytest.approx(1.0)


def test_seed_table_6_random_and_the_knn_error_types_of_table_5() -> None:
    """Table 6 (Light/High): the random table is the product of the priors; summing the KNN
    table along |row - column| gives Table 5's KNN column."""
    # Table 6's random table is the product of Table 1's rounded percentages (Table 5's random
    # column is that of the counts: 23.5 % from the counts, 23.6 % from the percentages).
    percent = np.array([32.8, 10.6, 15.6, 26.9, 14.2]) / 100  # A..E
    random_edcba = [
        [2.0, 3.8, 2.2, 1.5, 4.7],
        [3.8, 7.2, 4.2, 2.9, 8.8],
        [2.2, 4.2, 2.4, 1.7, 5.1],
        [1.5, 2.9, 1.7, 1.1, 3.9],
        [4.7, 8.8, 5.1, 3.9, 10.8],
    ]
    product = 100 * ref.random_confusion(percent)[::-1, ::-1]  # E..A as printed
    # The seed prints 3.9 % for (B, A) and (A, B), where its priors give 10.6 x 32.8 % = 3.5 %
    # (its row A then sums to 33.3 %, not 32.8 %): an erratum; every other cell is the product.
    erratum = np.zeros((5, 5), dtype=bool)
    erratum[3, 4] = erratum[4, 3] = True
    np.testing.assert_allclose(product[~erratum], np.array(random_edcba)[~erratum], atol=0.05 + 1e-9)
    assert product[3, 4] == pytest.approx(3.48, abs=0.01) and random_edcba[3][4] == 3.9
    knn_edcba = np.array(
        [
            [8.6, 3.3, 1.4, 0.6, 0.8],
            [3.1, 14.7, 4.2, 2.8, 3.2],
            [1.1, 1.1, 0.6, 0.0, 0.3],
            [0.0, 0.8, 2.2, 1.1, 1.4],
            [1.4, 6.9, 7.2, 6.1, 27.2],
        ]
    )
    i, j = np.indices((5, 5))
    types = [knn_edcba[np.abs(i - j) == t].sum() for t in range(5)]
    np.testing.assert_allclose(types, [52.2, 21.4, 13.6, 10.6, 2.2], atol=0.15)
    # The same composition through the core: predictions and real classes in the table's proportions.
    cells = np.rint(knn_edcba * 10).astype(int)[::-1, ::-1]  # per mille, A..E
    predicted = np.repeat(np.repeat(np.arange(5), 5), cells.ravel())
    real = np.repeat(np.tile(np.arange(5), 5), cells.ravel())
    error_types, conf, _, _, _ = summary(predicted, real)
    np.testing.assert_allclose(conf, cells / cells.sum(), rtol=1e-14)
    np.testing.assert_allclose(100 * error_types, np.array(types) * 1000 / cells.sum(), rtol=1e-12)


def test_error_types_confusion_and_mean_error_equal_the_reference() -> None:
    rng = np.random.default_rng(11)
    real = rng.integers(0, 5, 500)
    predicted = np.clip(real + rng.integers(-2, 3, 500), 0, 4)
    for table in ("2a", "2b", "2c"):
        types, conf, random_types, priors, error = summary(predicted, real, table)
        np.testing.assert_allclose(types, ref.error_types(predicted, real), rtol=1e-14)
        np.testing.assert_allclose(conf, ref.confusion(predicted, real), rtol=1e-14)
        np.testing.assert_allclose(priors, ref.priors(real), rtol=1e-14)
        np.testing.assert_allclose(random_types, ref.random_error_types(priors), rtol=1e-14)
        assert error == pytest.approx(ref.mean_error(predicted, real, table), rel=1e-14)
        assert conf.sum() == pytest.approx(1.0)


# ---- experience, leave-one-grasp-out, K and T --------------------------------------------------


def experience_of(q1: list[float], labels: str, configurations: list[str]) -> Experience:
    return Experience(nine(q1), np.array(["ABCDE".index(c) for c in labels], dtype=np.uint8), configurations)


def copies(q1: float, label: str, config: str, count: int = 6) -> tuple[list[float], str, list[str]]:
    return [q1] * count, label * count, [config] * count


def join(*parts: tuple[list[float], str, list[str]]) -> Experience:
    q1 = [x for p in parts for x in p[0]]
    return experience_of(q1, "".join(p[1] for p in parts), [c for p in parts for c in p[2]])


def test_leave_one_grasp_out_never_uses_the_held_out_configuration() -> None:
    """Three configurations whose samples are identical within each: x at q1 = 0 (A), y at 0.1
    (E), z at 5 (A). With leave-one-grasp-out x is predicted from y (E) and y from x (A), never
    from their own identical samples; plain KNN would give each its own class."""
    x = join(copies(0.0, "A", "x"), copies(0.1, "E", "y"), copies(5.0, "A", "z"))
    p = reliability.leave_one_grasp_out(x, 3, 1.0)
    labels = x.labels
    np.testing.assert_allclose(p[:6], np.tile([0, 0, 0, 0, 1.0], (6, 1)))  # x: from y
    np.testing.assert_allclose(p[6:12], np.tile([1.0, 0, 0, 0, 0], (6, 1)))  # y: from x
    np.testing.assert_allclose(p[12:], np.tile([0, 0, 0, 0, 1.0], (6, 1)))  # z: from y (4.9 < 5)
    assert (np.argmax(p, axis=1) != labels).all()
    # Without the groups every sample is its own nearest neighbour.
    own = Model(x.features, x.labels, 3, 1.0, np.ones(9)).predict(x.features)
    np.testing.assert_array_equal(own.most_probable, labels)
    np.testing.assert_allclose(p, ref.leave_one_grasp_out(x.features, x.labels, x.groups, 3, 1.0), rtol=1e-14)
    v = reliability.validate(x, k=3, t=1.0, sizes=[1, 6, 12], repeats=5)
    assert v["leave_one_grasp_out"]["error"]["2a"] == 1.0
    assert v["error_types"]["knn"][0] == 0.0
    assert v["configurations"] == 3 and v["samples"] == 18


def test_leave_one_grasp_out_equals_the_reference_on_random_configurations() -> None:
    rng = np.random.default_rng(9)
    centres = rng.gamma(2.0, 0.5, (30, 9))
    groups = np.repeat(np.arange(30), 8)
    features = centres[groups] + rng.normal(0.0, 0.05, (240, 9))
    labels = rng.integers(0, 5, 240).astype(np.uint8)
    configurations = [f"c{g}" for g in groups]
    e = Experience(features, labels, configurations)
    np.testing.assert_array_equal(e.groups, groups)
    for k, t in ((1, 1.0), (9, 0.5)):
        got = reliability.leave_one_grasp_out(e, k, t)
        want = ref.leave_one_grasp_out(features, labels, groups, k, t)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
        # No sample's neighbours come from its own configuration: the reference's neighbour lists.
        index, _ = ref.neighbours(features, features, np.ones(9), k, groups, groups)
        assert (groups[index] != groups[:, None]).all()


def test_size_sensitivity_never_leaks_the_held_out_configuration() -> None:
    """Two configurations of opposite classes: each can only be predicted from the other, so the
    error under 2a is 1 for every training-set size and every random subset."""
    x = join(copies(0.0, "A", "x", 12), copies(0.01, "E", "y", 12))
    v = reliability.validate(x, k=3, t=1.0, sizes=[1, 2, 5, 12], repeats=7, seed=3)
    curve = v["size_sensitivity"]["error"]
    assert curve["2a"]["mean"] == [1.0] * 4 and curve["2a"]["std"] == [0.0] * 4
    assert curve["2b"]["mean"] == [1.0] * 4
    # Under 2c, x (A) predicted E costs E(E, A) = 0.75; y (E) from a certain A has R(A) = R(B) = 0
    # and the tie goes to the less reliable B: E(B, E) = 0.75.
    assert curve["2c"]["mean"] == pytest.approx([0.75] * 4)


def test_size_sensitivity_at_the_full_pool_is_leave_one_grasp_out() -> None:
    # x at 0 (A); four configurations tied at q1 = 1 with classes B..E; K = 1 picks one by index.
    x = join(
        copies(0.0, "A", "x", 1), copies(1.0, "B", "b", 1), copies(1.0, "C", "c", 1), copies(1.0, "D", "d", 1), copies(1.0, "E", "e", 1)
    )
    v = reliability.validate(x, k=1, t=1.0, sizes=[4], repeats=20, seed=0)
    logo = v["leave_one_grasp_out"]["error"]["2a"]
    curve = v["size_sensitivity"]["error"]["2a"]
    assert curve["std"] == [0.0]
    assert curve["mean"] == [logo]


def test_learn_picks_k_and_t_by_leave_one_out() -> None:
    rng = np.random.default_rng(5)
    centres = rng.gamma(2.0, 0.5, (15, 9))
    groups = np.repeat(np.arange(15), 6)
    features = centres[groups] + rng.normal(0.0, 0.3, (90, 9))
    badness = features @ np.linspace(1.0, 0.2, 9) + rng.normal(0.0, 0.8, 90)
    labels = np.searchsorted(np.quantile(badness, [0.2, 0.4, 0.6, 0.8]), badness).astype(np.uint8)
    e = Experience(features, labels, [f"c{g}" for g in groups])
    ks, ts = (1, 3, 5, 9, 15), (0.05, 0.3, 1.0, 10.0)
    for table in ("2a", "2b", "2c"):
        model = reliability.learn(e, ks=ks, ts=ts, table=table)
        k, t, error = ref.leave_one_out_choice(features, labels, ks, ts, table)
        assert (model.k, model.t) == (k, t), table
        assert model.loo_error == pytest.approx(error, abs=1e-12)
        assert model.table == table
    # Given K and T are kept, with their leave-one-out error.
    fixed = reliability.learn(e, k=4, t=0.7)
    assert (fixed.k, fixed.t) == (4, 0.7)
    assert fixed.loo_error == pytest.approx(ref.leave_one_out_choice(features, labels, [4], [0.7], "2a")[2], abs=1e-12)
    with pytest.raises(InputError):
        reliability.learn(e, table="2z")
    with pytest.raises(InputError):
        reliability.learn(e, scales=[1.0] * 8)


def test_validate_equals_the_reference(tmp_path: Path) -> None:
    contours = [load_contour(BOX_C), load_contour(OBJECTS / "cops_ellipse.obj")]
    rows = reliability.synthetic_experience(contours, HAND, configurations=8, trials=6, seed=2)
    path = tmp_path / "exp.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    e = reliability.read_experience(path)
    v = reliability.validate(e, sizes=[10, 40], repeats=3, seed=1, table="2c")
    # The KNN compares features capped at DEFAULT_FEATURE_CAP (docs/reliability.md).
    q = np.minimum(e.features, reliability.DEFAULT_FEATURE_CAP)
    assert (q < e.features).any(), "the synthetic set should exercise the cap"
    k, t, error = ref.leave_one_out_choice(q, e.labels, reliability.DEFAULT_KS, reliability.DEFAULT_TS, "2c")
    assert (v["k"], v["t"]) == (k, t) and v["loo_error"] == pytest.approx(error, abs=1e-12)
    p = ref.leave_one_grasp_out(q, e.labels, e.groups, k, t)
    for table in ("2a", "2b", "2c"):
        want = ref.mean_error(ref.least_risk(p, table), e.labels, table)
        assert v["leave_one_grasp_out"]["error"][table] == pytest.approx(want, abs=1e-12), table
    predicted = ref.least_risk(p, "2c")
    np.testing.assert_allclose(v["error_types"]["knn"], ref.error_types(predicted, e.labels), atol=1e-15)
    np.testing.assert_allclose(v["error_types"]["random"], ref.random_error_types(ref.priors(e.labels)), atol=1e-15)
    np.testing.assert_allclose(v["confusion"]["fractions"], ref.confusion(predicted, e.labels), atol=1e-15)
    assert v["samples"] == 96 and v["configurations"] == 16
    assert v["size_sensitivity"]["sizes"] == [10, 40]
    # The same seed gives the same curve; another seed another.
    again = reliability.validate(e, sizes=[10, 40], repeats=3, seed=1, table="2c")
    assert again["size_sensitivity"] == v["size_sensitivity"]


# ---- the synthetic experience -----------------------------------------------------------------


def synthetic(tmp_path: Path, seed: int, objects=("box_c", "cops_ellipse", "plate", "box_d"), **kw) -> Experience:
    contours = [load_contour(OBJECTS / f"{o}.obj") for o in objects]
    rows = reliability.synthetic_experience(contours, HAND, seed=seed, **kw)
    path = tmp_path / f"synthetic-{seed}.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return reliability.read_experience(path)


def test_synthetic_experience_follows_its_documented_rule(tmp_path: Path) -> None:
    e = synthetic(tmp_path, 4, objects=("box_c", "plate"), noise=0.0)
    assert len(e) == 2 * 10 * 12 and len(set(e.configurations)) == 20
    s = np.minimum(e.features, 4.0) @ np.asarray(reliability.HIDDEN_WEIGHTS)
    centres = np.array([s[e.groups == g].mean() for g in range(20)])
    thresholds = np.quantile(centres, reliability.HIDDEN_QUANTILES)
    np.testing.assert_array_equal(e.labels, np.searchsorted(thresholds, s))
    # Each configuration's trials are the same grasp presented again (small pose changes).
    for g in range(20):
        q = e.features[e.groups == g]
        assert np.ptp(q[:, 3]) == 0.0  # the spread is not perturbed


@pytest.mark.parametrize("seed", [0, 1])
def test_knn_beats_the_random_baseline_and_error_falls_with_the_training_set(tmp_path: Path, seed: int) -> None:
    e = synthetic(tmp_path, seed)
    v = reliability.validate(e, seed=seed, repeats=10)
    priors = np.array([v["priors"][c] for c in "ABCDE"])
    knn, rnd = v["error_types"]["knn"], v["error_types"]["random"]
    np.testing.assert_allclose(rnd, ref.random_error_types(priors), atol=1e-15)
    assert knn[0] > rnd[0] + 0.12, (knn, rnd)
    assert knn[0] + knn[1] > rnd[0] + rnd[1] + 0.1
    random_2a = ref.random_mean_error(priors, "2a")
    assert v["leave_one_grasp_out"]["error"]["2a"] < random_2a - 0.12
    for table in ("2b", "2c"):
        assert v["leave_one_grasp_out"]["error"][table] < ref.random_mean_error(priors, table) - 0.05
    curve = v["size_sensitivity"]["error"]
    for table in ("2a", "2b", "2c"):
        mean = curve[table]["mean"]
        assert mean[-1] < mean[0] - 0.04, (table, mean)
    assert v["size_sensitivity"]["sizes"][0] == 10


# ---- the command line -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def planned() -> dict:
    result = run_cli("plan", str(BOX_C), "--hand", "barrett", "--planar", "--json", "--top", "8")
    assert result.code == 0, result.stderr
    return {"text": result.stdout, "doc": json.loads(result.stdout)}


def test_cli_plan_planar_json_has_nine_features_per_grasp(planned: dict) -> None:
    doc = planned["doc"]
    jsonschema.validate(doc, SCHEMA)
    assert len(doc["grasps"]) == 8 and doc["gripper"] == "barrett"
    c = load_contour(BOX_C)
    for g in doc["grasps"]:
        features = g["planar"]["features"]
        assert list(features) == [f"q{k}" for k in range(1, 10)]
        assert all(math.isfinite(v) for v in features.values())
        assert len(g["contacts"]) == 3 and g["strategy"] == "planar_three_finger"
        pose = g["planar"]["pose"]
        r = reliability.evaluate(c.points, HAND, [[pose["x"], pose["y"], pose["angle"], pose["spread"]]])
        np.testing.assert_allclose(list(features.values()), r.features[0], rtol=1e-12, atol=1e-15)
    sums = [g["planar"]["feature_sum"] for g in doc["grasps"]]
    assert sums == sorted(sums)
    assert doc["planner"]["feasible"] + sum(doc["planner"]["rejected"].values()) == doc["planner"]["candidates"]


def test_cli_score_reads_planar_grasps_and_predicts_with_a_model(planned: dict, tmp_path: Path) -> None:
    scored = run_cli("score", "-", "--json", stdin=planned["text"])
    assert scored.code == 0, scored.stderr
    doc = json.loads(scored.stdout)
    assert len(doc["grasps"]) == 8 and all("scores" in g for g in doc["grasps"])
    assert all("reliability" not in g for g in doc["grasps"])
    e = synthetic(tmp_path, 0, objects=("box_c", "cops_ellipse"))
    model = reliability.learn(e)
    model_path = tmp_path / "model.json"
    model_path.write_text(json.dumps(model.to_dict()))
    with_model = run_cli("score", "-", "--model", str(model_path), "--error-table", "2c", "--json", stdin=planned["text"])
    assert with_model.code == 0, with_model.stderr
    doc = json.loads(with_model.stdout)
    features = np.array([list(g["planar"]["features"].values()) for g in doc["grasps"]])
    want = model.predict(features, table="2c")
    for i, g in enumerate(doc["grasps"]):
        rel = g["reliability"]
        assert rel["class"] == "ABCDE"[want.least_risk[i]] and rel["error_table"] == "2c"
        np.testing.assert_allclose(list(rel["posterior"].values()), want.posteriors[i], rtol=1e-12)
        assert sum(rel["posterior"].values()) == pytest.approx(1.0)
    assert doc["reliability_model"]["k"] == model.k
    # plan --planar --model ranks by the least-risk class.
    ranked = run_cli("plan", str(BOX_C), "--hand", "barrett", "--planar", "--model", str(model_path), "--json", "--top", "5")
    assert ranked.code == 0, ranked.stderr
    classes = [g["reliability"]["class"] for g in json.loads(ranked.stdout)["grasps"]]
    assert classes == sorted(classes)


def test_cli_synth_learn_validate(tmp_path: Path) -> None:
    exp = tmp_path / "exp.jsonl"
    made = run_cli(
        "synth-experience",
        str(BOX_C),
        str(OBJECTS / "cops_ellipse.obj"),
        "--configurations",
        "6",
        "--trials",
        "5",
        "--seed",
        "3",
        "-o",
        str(exp),
    )
    assert made.code == 0, made.stderr
    lines = exp.read_text().splitlines()
    assert json.loads(lines[0])["schema"] == "graspy.experience" and len(lines) == 1 + 2 * 6 * 5
    model_path = tmp_path / "model.json"
    learned = run_cli("learn", str(exp), "-o", str(model_path))
    assert learned.code == 0, learned.stderr
    assert re.search(r"60 grasps, K = \d+, T = [\d.]+", learned.stderr)
    # The model round-trips: the file is what learn() makes in-process, and predicts the same.
    e = reliability.read_experience(exp)
    model = reliability.learn(e)
    loaded = reliability.load_model(model_path)
    assert (loaded.k, loaded.t, loaded.table) == (model.k, model.t, model.table)
    assert loaded.loo_error == pytest.approx(model.loo_error)
    np.testing.assert_array_equal(loaded.features, e.features)
    np.testing.assert_array_equal(loaded.labels, e.labels)
    again = Model.from_dict(json.loads(json.dumps(loaded.to_dict())), "again")
    queries = np.random.default_rng(0).gamma(2.0, 0.5, (20, 9))
    np.testing.assert_array_equal(again.predict(queries).posteriors, model.predict(queries).posteriors)
    # validate --json is validate(); --png draws the curve.
    png = tmp_path / "curve.png"
    validated = run_cli("validate", str(exp), "--json", "--sizes", "5,20,40", "--repeats", "4", "--seed", "2", "--png", str(png))
    assert validated.code == 0, validated.stderr
    out = json.loads(validated.stdout)
    want = reliability.validate(e, sizes=[5, 20, 40], repeats=4, seed=2)
    for key in ("k", "t", "leave_one_grasp_out", "error_types", "confusion", "size_sensitivity", "priors"):
        assert out[key] == want[key], key
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    table = run_cli("validate", str(exp), "--sizes", "5,20", "--repeats", "2")
    assert table.code == 0, table.stderr
    for text in ("leave-one-grasp-out error", "criterion 2a", "random", "Table 6", "training-set size"):
        assert text in table.stdout, text


def test_experience_lines_may_give_the_grasp(tmp_path: Path) -> None:
    write_contour(tmp_path / "box.json", box(0.12, 0.08))
    pose = [0.002, 0.001, 0.1, 0.4]
    lines = [
        {"configuration": "g", "grasp": {"object": "box.json", "pose": pose}, "outcome": "b"},
        {"configuration": "h", "features": [0.0] * 9, "outcome": "E", "conditions": {"weight": "light"}},
    ]
    path = tmp_path / "exp.jsonl"
    path.write_text("# a comment\n\n" + "\n".join(json.dumps(r) for r in lines) + "\n")
    e = reliability.read_experience(path)
    c = load_contour(tmp_path / "box.json")
    np.testing.assert_allclose(e.features[0], reliability.evaluate(c.points, HAND, [pose]).features[0], rtol=1e-15)
    assert e.labels.tolist() == [1, 4] and e.conditions[1] == {"weight": "light"}


def assert_one_line_error(result, *expected: str) -> None:
    assert result.code == 2, (result.code, result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("graspy: error: ")
    for text in expected:
        assert text in lines[0], (text, lines[0])
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr


GOOD = {"configuration": "c1", "features": [0, 0, 0, 0, 0.5, 0, 0.4, 1.2, 1.0], "outcome": "A"}
BAD_EXPERIENCE = [
    ("unknown_class", json.dumps({**GOOD, "outcome": "F"}), "'outcome' must be one of A, B, C, D, E"),
    ("missing_features", json.dumps({**GOOD, "features": {"q1": 0.0, "q2": 1.0}}), "lacks q3"),
    ("no_features", json.dumps({"configuration": "c1", "outcome": "A"}), "needs 'features'"),
    ("nan_feature", json.dumps(GOOD).replace("0.5", "NaN"), "NaN"),
    ("eight_features", json.dumps({**GOOD, "features": [0.0] * 8}), "nine numbers"),
    ("malformed_json", json.dumps(GOOD)[:-1], "not valid JSON"),
    ("missing_configuration", json.dumps({k: v for k, v in GOOD.items() if k != "configuration"}), "'configuration'"),
    (
        "infeasible_grasp",
        json.dumps({"configuration": "g", "outcome": "A", "grasp": {"object": str(BOX_C), "pose": [1.0, 1.0, 0.0, 0.3]}}),
        "infeasible",
    ),
]


@pytest.mark.parametrize(("name", "line", "expected"), BAD_EXPERIENCE, ids=[c[0] for c in BAD_EXPERIENCE])
def test_bad_experience_lines(tmp_path: Path, name: str, line: str, expected: str) -> None:
    path = tmp_path / f"{name}.jsonl"
    second = json.dumps({**GOOD, "configuration": "c2"})
    path.write_text(json.dumps(GOOD) + "\n# comment\n" + second + "\n" + line + "\n")
    assert_one_line_error(run_cli("learn", str(path)), f"{name}.jsonl:4:", expected)
    with pytest.raises(InputError, match=f"{name}.jsonl:4:"):
        reliability.read_experience(path)


def test_bad_experience_files_and_models(tmp_path: Path, planned: dict) -> None:
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    assert_one_line_error(run_cli("learn", str(empty)), "empty.jsonl", "no executed grasps")
    comments = tmp_path / "comments.jsonl"
    comments.write_text("# nothing\n\n")
    assert_one_line_error(run_cli("validate", str(comments)), "comments.jsonl", "no executed grasps")
    assert_one_line_error(run_cli("validate", str(tmp_path / "missing.jsonl")), "missing.jsonl", "no such file")
    bad_class = tmp_path / "bad.jsonl"
    bad_class.write_text(json.dumps(GOOD) + "\n" + json.dumps({**GOOD, "outcome": "Z"}) + "\n")
    assert_one_line_error(run_cli("validate", str(bad_class), "--json"), "bad.jsonl:2:", "'outcome'")
    one = tmp_path / "one_config.jsonl"
    one.write_text(json.dumps(GOOD) + "\n" + json.dumps(GOOD) + "\n")
    assert_one_line_error(run_cli("validate", str(one)), "one_config.jsonl", "at least 2 configurations")
    # Models: not JSON, not a model, inconsistent data, missing.
    plan = tmp_path / "plan.json"
    plan.write_text(planned["text"])
    for name, text, expected in [
        ("notjson.json", "{model", "not valid JSON"),
        ("other.json", json.dumps({"schema": "graspy.grasps"}), "not a graspy reliability model"),
        (
            "short.json",
            json.dumps(
                {
                    "schema": "graspy.reliability_model",
                    "schema_version": 1,
                    "k": 3,
                    "t": 1.0,
                    "scales": [1] * 9,
                    "data": {"features": [[0.0] * 9], "outcomes": "AB"},
                }
            ),
            "inconsistent",
        ),
        ("absent.json", None, "no such file"),
    ]:
        path = tmp_path / name
        if text is not None:
            path.write_text(text)
        assert_one_line_error(run_cli("score", str(plan), "--model", str(path)), name, expected)
    assert_one_line_error(
        run_cli("plan", str(BOX_C), "--planar", "--model", str(tmp_path / "notjson.json")), "notjson.json", "not valid JSON"
    )


def test_planar_needs_a_hand_with_a_planar_section(tmp_path: Path) -> None:
    assert_one_line_error(run_cli("plan", str(BOX_C), "--hand", "generic", "--planar"), "generic", "[planar]")
    with pytest.raises(InputError, match=r"\[planar\]"):
        reliability.evaluate(load_contour(BOX_C).points, load_hand("generic"), [[0, 0, 0, 0]])
    exp = tmp_path / "exp.jsonl"
    made = run_cli("synth-experience", str(BOX_C), "--hand", "panda", "-o", str(exp))
    assert_one_line_error(made, "panda", "[planar]")


def test_a_clockwise_contour_gives_the_same_grasps_as_its_reverse() -> None:
    c = load_contour(BOX_C)
    poses = reliability.candidate_poses(c.points, HAND)[::37]
    ccw = reliability.evaluate(c.points, HAND, poses)
    cw_points = np.concatenate([c.points[:1], c.points[1:][::-1]])
    cw = reliability.evaluate(cw_points, HAND, poses)
    assert ccw.feasible.any()
    np.testing.assert_array_equal(cw.status, ccw.status)
    np.testing.assert_allclose(cw.features[cw.feasible], ccw.features[ccw.feasible], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"k": 0}, "K must be >= 1"),
        ({"t": -1.0}, "T > 0"),
        ({"error_table": "2z"}, "unknown error table"),
        ({"scales": [1.0] * 8 + [0.0]}, "scales"),
    ],
)
def test_a_model_with_bad_parameters_is_rejected_when_loaded(tmp_path: Path, change: dict, message: str) -> None:
    x = Experience(
        np.abs(np.random.default_rng(0).normal(size=(6, 9))), np.array([0, 1, 2, 3, 4, 0], dtype=np.uint8), ["a", "a", "b", "b", "c", "c"]
    )
    data = reliability.learn(x, k=1, t=1.0).to_dict()
    data.update(change)
    path = tmp_path / "model.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=message) as error:
        reliability.load_model(path)
    assert str(path) in str(error.value)


def test_features_beyond_the_cap_do_not_dominate_distances() -> None:
    # Two experiences: A near the query in every feature but q2, which is astronomically large
    # (nearly parallel forces); E far in all features. Capped, A is the nearer.
    a = np.full(9, 0.5)
    a[1] = 1e6
    e = np.full(9, 5.0)  # 13.5 away; capped A is 9.5 away, uncapped 1e6
    model = Model(np.vstack([a, e]), np.array([0, 4], dtype=np.uint8), 1, 1.0, np.ones(9))
    assert reliability.CLASSES[int(model.predict(np.full(9, 0.5)).most_probable[0])] == "A"
