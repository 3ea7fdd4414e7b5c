"""Issue 8, reaching the grasp: `graspy.approach` and the commands `graspy reach build`,
`graspy reach show`, `graspy path`, `graspy correct` and `graspy plan --reach`, against the plain
numpy / Python oracles of tests/approach_reference.py (seed 003 section 5.1: reachability map,
A*, least-squares cubic Bezier eqs. 1-5, De Casteljau split and re-planning; seed 000 section
6.2.4.2: tactile corrections eqs. 6.12, 6.13 and the two limits the seed states)."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import approach_reference as ref
import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from graspy import _core, load_mesh
from graspy import approach as A
from graspy.errors import InputError

RNG_SEED = 20030580
PRESETS = {name: _core.Arm.preset(name).to_dict() for name in _core.arm_presets()}
#: A planar two-link arm (links 0.3 and 0.2 m, both joints all the way round): its hand reaches
#: exactly the annulus 0.1 <= r <= 0.5 of the plane z = 0, always with direction +z.
PLANAR = {
    "name": "planar2",
    "joints": [
        {"a": 0.3, "alpha": 0.0, "d": 0.0, "lower": -math.pi, "upper": math.pi},
        {"a": 0.2, "alpha": 0.0, "d": 0.0, "lower": -math.pi, "upper": math.pi},
    ],
}


def assert_one_line_error(result, name: str, expected: str = "") -> None:
    assert result.code == 2, (result.code, result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("graspy: error: "), lines[0]
    assert name in lines[0], lines[0]
    assert expected in lines[0], lines[0]
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr


def random_curve(rng: np.random.Generator) -> np.ndarray:
    return rng.normal(0.0, 0.3, (4, 3))


def make_map(cells: int, half: float, bins: int, keep) -> tuple[A.ReachMap, np.ndarray, np.ndarray]:
    """A map built by hand: bin b of the cell whose centre is c is set when keep(c, direction_b)."""
    directions = ref.sphere_bins(bins)
    bits = ref.empty_bits(cells, bins)
    for c in range(cells**3):
        centre = ref.cell_centre(c, cells, half)
        for b in range(bins):
            if keep(centre, directions[b]):
                ref.set_bit(bits, c, b)
    core = _core.ReachMap(cells, 2 * half / cells, [-half] * 3, directions, bits, 0)
    return A.ReachMap(core, "hand-made"), bits, directions


# ---- Bezier fit: seed 003 eqs. (1)-(4) ---------------------------------------------------------


def test_fit_matches_least_squares_solved_independently() -> None:
    """The core solves eq. (4)'s normal equations (B^T B) C = B^T P; the reference solves B C = P
    by lstsq (SVD) from its own Bernstein matrix at its own chord parameters."""
    rng = np.random.default_rng(RNG_SEED)
    for n in (4, 5, 7, 12, 40, 200):
        for _ in range(5):
            pts = np.cumsum(rng.normal(0.0, 0.05, (n, 3)), axis=0)
            fit = _core.bezier_fit(pts)
            control, ts = fit["control"], fit["parameters"]
            assert np.allclose(ts, ref.chord_parameters(pts), rtol=0, atol=1e-15)
            want = ref.fit_cubic(pts)
            assert np.abs(control - want).max() < 1e-9, (n, control, want)
            # and it is a minimum: the gradient of eq. (4) vanishes
            b = ref.bernstein(ts)
            assert np.abs(b.T @ (b @ control - pts)).max() < 1e-12


def test_chord_parameters_are_cumulative_and_run_from_0_to_1() -> None:
    """Seed 003 eq. (1) is printed per segment, |d_i - d_{i-1}| / d_n (for these points 1/6, 2/6,
    3/6: it does not run from 0 to 1 and its values need not increase); the parameter of the
    fit is the cumulative t_i = d_i / d_n (seeds/README.md's misprint note)."""
    pts = np.array([[0, 0, 0], [1, 0, 0], [3, 0, 0], [6, 0, 0]], dtype=float)
    ts = _core.bezier_fit(pts)["parameters"]
    assert np.allclose(ts, [0.0, 1 / 6, 3 / 6, 1.0], rtol=0, atol=1e-15)
    printed = np.diff(np.linalg.norm(pts - pts[0], axis=1)) / 6.0
    assert np.allclose(printed, [1 / 6, 2 / 6, 3 / 6])
    rng = np.random.default_rng(RNG_SEED + 1)
    pts = rng.normal(size=(30, 3))
    pts[7] = pts[6]  # a repeated waypoint gets the same parameter
    ts = _core.bezier_fit(pts)["parameters"]
    assert ts[0] == 0.0 and ts[-1] == 1.0 and np.all(np.diff(ts) >= 0) and ts[7] == ts[6]
    assert np.allclose(ts, ref.chord_parameters(pts), rtol=0, atol=1e-15)


def test_straight_waypoints_give_collinear_control_points() -> None:
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(10):
        a, u = rng.normal(size=3), rng.normal(size=3)
        u /= np.linalg.norm(u)
        s = np.sort(rng.uniform(0.0, 0.8, 15))  # uneven spacing along the line
        control = _core.bezier_fit(a + s[:, None] * u)["control"]
        off = (control - a) - np.outer((control - a) @ u, u)
        assert np.abs(off).max() < 1e-12
        # and the fitted curve stays on the line
        curve = _core.bezier_eval(control, np.linspace(0, 1, 50))
        assert np.abs((curve - a) - np.outer((curve - a) @ u, u)).max() < 1e-12


def test_fit_of_short_plans_is_the_polylines_best_cubic() -> None:
    # Three distinct waypoints (a repeated one) are resampled along the polyline: a straight one
    # gives collinear control points at a third and two thirds.
    control = _core.bezier_fit(np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=float))["control"]
    np.testing.assert_allclose(control, [[0, 0, 0], [2 / 3, 0, 0], [4 / 3, 0, 0], [2, 0, 0]], atol=1e-9)
    # A plan that does not move is the constant curve.
    still = _core.bezier_fit(np.array([[1, 0, 0], [1, 0, 0]], dtype=float))["control"]
    np.testing.assert_allclose(still, [[1, 0, 0]] * 4, atol=1e-12)
    with pytest.raises(InputError, match="NaN"):
        _core.bezier_fit(np.array([[0, 0, 0], [1, 0, 0], [np.nan, 0, 0], [2, 0, 0]], dtype=float))


# ---- De Casteljau, length, re-planning, eq. (5) ------------------------------------------------


@pytest.mark.parametrize("t", [0.0, 0.1, 0.37, 0.5, 0.9, 1.0])
def test_de_casteljau_halves_reproduce_the_curve(t: float) -> None:
    c = random_curve(np.random.default_rng(RNG_SEED + 3))
    left, right = _core.bezier_split(c, t)
    want_left, want_right = ref.de_casteljau(c, t)
    assert np.abs(left - want_left).max() < 1e-14 and np.abs(right - want_right).max() < 1e-14
    u = np.linspace(0.0, 1.0, 101)
    assert np.abs(_core.bezier_eval(left, u) - ref.bezier_eval(c, t * u)).max() < 1e-14
    assert np.abs(_core.bezier_eval(right, u) - ref.bezier_eval(c, t + (1 - t) * u)).max() < 1e-14
    assert abs(_core.bezier_length(left) + _core.bezier_length(right) - _core.bezier_length(c)) < 1e-12


def test_split_parameter_outside_the_curve_is_rejected() -> None:
    with pytest.raises(InputError, match=r"\[0, 1\]"):
        _core.bezier_split(random_curve(np.random.default_rng(0)), 1.5)


def test_length_matches_dense_sampling() -> None:
    rng = np.random.default_rng(RNG_SEED + 4)
    for _ in range(10):
        c = random_curve(rng)
        want = ref.arc_length(c)
        assert abs(_core.bezier_length(c) - want) <= 1e-9 * want
    line = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], dtype=float)
    assert abs(_core.bezier_length(line) - 3.0) < 1e-12


def test_replanning_keeps_c1_continuity_at_the_joint() -> None:
    """Seed 003 Fig. 7: the curve B is split at t* into ae (executed) and be (remaining); the new
    plan *be is fitted with its first two control points fixed to be's.

    What "first two control points fixed" implies: *be'(0) = 3 (c1 - c0) = be'(0), and since
    be(u) = B(t* + (1 - t*) u), be'(0) = (1 - t*) B'(t*), while ae'(1) = t* B'(t*). So in each
    piece's own parameter the derivative at the joint has the same direction and the magnitudes
    are in the ratio t* : (1 - t*); the joined curve (ae on [0, t*], *be on [t*, 1]) is C1 in the
    original parameter t: ae'(1) / t* = *be'(0) / (1 - t*) = B'(t*). In time, at constant speed
    along the curve (graspy's `Trajectory.samples`), eq. (5) keeps the speed (length / duration)
    as it was, so the velocity is continuous; timed uniformly in t instead, the speed at the
    joint would change by L(be) / L(*be)."""
    rng = np.random.default_rng(RNG_SEED + 5)
    s = np.linspace(0.0, 1.0, 25)
    waypoints = np.c_[0.4 * s, 0.1 * np.sin(3 * s), 0.2 * s**2] + rng.normal(0, 0.002, (25, 3))
    trajectory = A.fit_trajectory(waypoints, speed=0.2)
    for t_star in (0.25, 0.4, 0.7):
        ae, be = _core.bezier_split(trajectory.control, t_star)
        joint = be[0]
        # a new plan from the joint to a goal that moved
        goal = waypoints[-1] + np.array([0.03, -0.02, 0.01])
        new_pts = (
            joint
            + np.linspace(0, 1, 12)[:, None] * (goal - joint)
            + np.c_[np.zeros(12), 0.01 * np.sin(np.linspace(0, np.pi, 12)), np.zeros(12)]
        )
        remaining = (1 - t_star) * trajectory.duration
        result = A.replan(trajectory, t_star, new_pts, remaining)
        new = result.remaining
        assert np.array_equal(new[0], be[0]) and np.array_equal(new[1], be[1])
        assert np.abs(new[2:] - ref.fit_cubic_fixed_start(new_pts, be[0], be[1])[2:]).max() < 1e-9
        # position
        assert np.abs(ref.bezier_eval(ae, 1.0) - ref.bezier_eval(new, 0.0)).max() < 1e-14
        # derivative
        d_old = ref.bezier_derivative(trajectory.control, t_star)[0]
        d_ae = ref.bezier_derivative(ae, 1.0)[0]
        d_new = ref.bezier_derivative(new, 0.0)[0]
        assert np.abs(d_ae / t_star - d_old).max() < 1e-12
        assert np.abs(d_new / (1 - t_star) - d_old).max() < 1e-12
        cos = d_ae @ d_new / (np.linalg.norm(d_ae) * np.linalg.norm(d_new))
        assert cos > 1 - 1e-14
        assert abs(np.linalg.norm(d_ae) / np.linalg.norm(d_new) - t_star / (1 - t_star)) < 1e-12
        # eq. (5), and what it means for the speed at the joint
        lengths = ref.arc_length(be), ref.arc_length(new)
        assert abs(result.duration - remaining * lengths[1] / lengths[0]) <= 1e-8 * result.duration
        assert abs(lengths[1] / result.duration - lengths[0] / remaining) <= 1e-8


def test_duration_update_eq5_worked_example() -> None:
    """The old remaining curve be is a straight 0.3 m, the re-planned *be a straight 0.6 m (same
    first two control points, monotone): o_i = o_{i-1} x 0.6 / 0.3 = 2 s x 2 = 4 s."""
    be = np.array([[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0.3, 0, 0]], dtype=float)
    new = np.array([[0, 0, 0], [0.1, 0, 0], [0.35, 0, 0], [0.6, 0, 0]], dtype=float)
    assert abs(_core.bezier_length(be) - 0.3) < 1e-12 and abs(_core.bezier_length(new) - 0.6) < 1e-12
    assert abs(_core.bezier_duration(2.0, be, new) - 4.0) < 1e-12
    assert abs(_core.bezier_duration(2.0, new, be) - 1.0) < 1e-12
    rng = np.random.default_rng(RNG_SEED + 6)
    a, b = random_curve(rng), random_curve(rng)
    assert abs(_core.bezier_duration(1.5, a, b) - ref.updated_duration(1.5, a, b)) < 1e-8


def test_fixed_start_fit_matches_reference() -> None:
    rng = np.random.default_rng(RNG_SEED + 7)
    for n in (3, 5, 20):
        pts = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)
        c0, c1 = pts[0], pts[0] + rng.normal(0, 0.05, 3)
        got = _core.bezier_fit_fixed(pts, list(c0), list(c1))
        assert np.abs(got - ref.fit_cubic_fixed_start(pts, c0, c1)).max() < 1e-9


def test_trajectory_samples_at_constant_speed() -> None:
    rng = np.random.default_rng(RNG_SEED + 8)
    pts = np.cumsum(rng.normal(0, 0.05, (10, 3)), axis=0)
    tr = A.fit_trajectory(pts, speed=0.25)
    assert abs(tr.duration - ref.arc_length(tr.control) / 0.25) < 1e-8
    times, poses = tr.samples(11)
    assert np.allclose(times, np.linspace(0, tr.duration, 11))
    fine = ref.bezier_eval(tr.control, np.linspace(0, 1, 200_001))
    cum = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(fine, axis=0), axis=1))])
    for frac, p in zip(np.linspace(0, 1, 11), poses):
        k = np.argmin(np.linalg.norm(fine - p, axis=1))
        assert abs(cum[k] / cum[-1] - frac) < 1e-4


# ---- A* (seed 003 "Grasp Motion Planning") -----------------------------------------------------


def plan_cells(reach_map: A.ReachMap, start, goal, gd, blocked, w):
    found = reach_map.core.plan(list(start), list(goal), list(gd), blocked, w)
    if found is None:
        return None
    pts, dirs = found
    low, size = np.asarray(reach_map.core.low), reach_map.cell
    ijk = np.floor((pts - low) / size).astype(int)
    n = reach_map.cells
    return [int((i * n + j) * n + k) for i, j, k in ijk], pts, dirs


def full_map(cells: int, half: float = 0.35, bins: int = 8) -> tuple[A.ReachMap, np.ndarray, np.ndarray]:
    return make_map(cells, half, bins, lambda c, d: True)


def test_astar_optimal_on_a_free_grid_known_answer() -> None:
    """No turning cost, every cell free: from cell (0, 0, 0) to (4, 2, 1) the cheapest
    26-neighbour path is one (1,1,1) step, one (1,1,0) and two (1,0,0):
    (sqrt 3 + sqrt 2 + 2) cells."""
    m, bits, bins = full_map(5, 0.25)
    grid = ref.Grid(bits, bins, 5, m.cell, [-0.25] * 3, [0, 0, -1])
    start, goal = grid.centre(grid.index(0, 0, 0)), grid.centre(grid.index(4, 2, 1))
    cells, pts, _ = plan_cells(m, start, goal, [0, 0, -1], np.zeros(125, bool), 0.0)
    known = (math.sqrt(3) + math.sqrt(2) + 2) * m.cell
    assert abs(grid.path_cost(cells, 0.0) - known) < 1e-12
    assert len(cells) == 5 and cells[0] == grid.index(0, 0, 0) and cells[-1] == grid.index(4, 2, 1)
    assert np.allclose(pts[0], start) and np.allclose(pts[-1], goal)
    _, cost = ref.astar(grid, np.zeros(125, bool), cells[0], cells[-1], 0.0, heuristic=False)
    assert abs(cost - known) < 1e-12


def test_astar_goes_around_a_wall_and_never_enters_a_blocked_cell() -> None:
    n = 7
    m, bits, bins = full_map(n)
    grid = ref.Grid(bits, bins, n, m.cell, [-0.35] * 3, [0, 0, -1])
    blocked = np.zeros(n**3, bool)
    for j in range(n - 1):  # a wall at i = 3 with one gap at j = 6
        for k in range(n):
            blocked[grid.index(3, j, k)] = True
    s, g = grid.index(0, 0, 3), grid.index(6, 0, 3)
    cells, _, _ = plan_cells(m, grid.centre(s), grid.centre(g), [0, 0, -1], blocked, 0.05)
    assert not blocked[cells].any()
    assert any(grid.ijk(c)[0] == 3 and grid.ijk(c)[1] == 6 for c in cells)
    for a, b in itertools.pairwise(cells):
        assert np.abs(np.array(grid.ijk(a)) - np.array(grid.ijk(b))).max() == 1
    _, best = ref.astar(grid, blocked, s, g, 0.05, heuristic=False)
    assert abs(grid.path_cost(cells, 0.05) - best) < 1e-12
    # closing the gap leaves no path
    for k in range(n):
        blocked[grid.index(3, 6, k)] = True
    assert m.core.plan(list(grid.centre(s)), list(grid.centre(g)), [0, 0, -1], blocked, 0.05) is None
    # a blocked start or goal has no path either
    blocked[:] = False
    blocked[g] = True
    assert m.core.plan(list(grid.centre(s)), list(grid.centre(g)), [0, 0, -1], blocked, 0.05) is None


def test_astar_cost_is_optimal_on_random_maps() -> None:
    """Random maps (cells with random direction sets, some unreachable), random blocked cells and
    turn weights: the core's path is valid (neighbours, reachable, unblocked, each waypoint's
    direction the cell's set bin nearest the goal direction) and costs exactly what Dijkstra's
    algorithm (the reference, no heuristic) finds with the same cost definition."""
    rng = np.random.default_rng(RNG_SEED + 9)
    n, half, nb = 8, 0.4, 24
    done = 0
    for trial in range(12):
        keep = rng.random((n**3, nb)) < rng.uniform(0.05, 0.5)
        keep[rng.random(n**3) < 0.1] = False
        directions = ref.sphere_bins(nb)
        bits = ref.empty_bits(n, nb)
        for c, b in zip(*np.nonzero(keep)):
            ref.set_bit(bits, int(c), int(b))
        core = _core.ReachMap(n, 2 * half / n, [-half] * 3, directions, bits, 0)
        m = A.ReachMap(core)
        gd = rng.normal(size=3)
        grid = ref.Grid(bits, directions, n, m.cell, [-half] * 3, gd)
        blocked = rng.random(n**3) < 0.2
        usable = [c for c in range(n**3) if keep[c].any() and not blocked[c]]
        s, g = (int(x) for x in rng.choice(usable, 2, replace=False))
        w = [0.0, 0.05, 0.3, 1.0][trial % 4]
        got = plan_cells(m, grid.centre(s) + rng.uniform(-0.4, 0.4, 3) * m.cell, grid.centre(g), gd, blocked, w)
        want = ref.astar(grid, blocked, s, g, w, heuristic=False)
        if want is None:
            assert got is None
            continue
        cells, pts, dirs = got
        assert cells[0] == s and cells[-1] == g
        assert np.array_equal(pts[-1], grid.centre(g)) and np.allclose(pts[1:-1], [grid.centre(c) for c in cells[1:-1]], atol=1e-15)
        assert not blocked[cells].any() and all(keep[c].any() for c in cells)
        for a, b in itertools.pairwise(cells):
            assert np.abs(np.array(grid.ijk(a)) - np.array(grid.ijk(b))).max() == 1
        assert np.allclose(dirs, directions[[grid.direction(c) for c in cells]], atol=0)
        assert abs(grid.path_cost(cells, w) - want[1]) < 1e-9, (trial, grid.path_cost(cells, w), want[1])
        a_star = ref.astar(grid, blocked, s, g, w)
        assert abs(a_star[1] - want[1]) < 1e-9
        done += 1
    assert done >= 6


def test_obstacle_cells_boxes_and_mesh() -> None:
    """A box blocks the cells whose cube, grown by the clearance, overlaps it; the 5 cm block mesh
    placed at (0.1, 0, 0) blocks the same cells as the box it is."""
    n, half = 16, 0.4
    m, _, _ = full_map(n, half)
    centres = m.centres()
    box = np.array([[0.05, -0.1, 0.02, 0.08, 0.03, 0.11]])
    clearance = 0.013
    got = m.core.blocked(box, clearance, None, None)
    want = ref.blocked_by_boxes(centres, m.cell, box, clearance)
    assert np.array_equal(got, want) and want.sum() > 0
    block = load_mesh(OBJECTS / "block.obj")
    pose = np.eye(4)
    pose[:3, 3] = (0.1, 0.0, 0.003)
    got = m.core.blocked(np.zeros((0, 6)), 0.0, block._core, pose)
    want = np.all(np.abs(centres - np.array([0.1, 0.0, 0.028])) < np.array([0.025] * 3) + m.cell / 2, axis=1)
    assert np.array_equal(got, want) and want.sum() > 0


# ---- reachability maps -------------------------------------------------------------------------


def fixed(joints, q):
    return [dict(j, lower=float(v), upper=float(v)) for j, v in zip(joints, q)]


def core_point(joints, tail: float = 0.0) -> np.ndarray:
    """The core's end-frame origin (+ tail x its z axis) for an arm whose joints are all fixed,
    read to ~1e-15 m by bisection: fixed prefix joints translate the base by s, and a 2-cell map
    tells the sign of each coordinate of p + s."""
    lo, hi = np.full(3, -4.0), np.full(3, 4.0)
    for _ in range(56):
        s = (lo + hi) / 2
        prefix = [
            {"a": float(s[0]), "alpha": 0.0, "d": 0.0, "lower": 0.0, "upper": 0.0},
            {"a": float(s[1]), "alpha": 0.0, "d": 0.0, "offset": math.pi / 2, "lower": 0.0, "upper": 0.0},
            {"a": 0.0, "alpha": 0.0, "d": 0.0, "offset": -math.pi / 2, "lower": 0.0, "upper": 0.0},
            {"a": 0.0, "alpha": 0.0, "d": float(s[2]), "lower": 0.0, "upper": 0.0},
        ]
        suffix = [{"a": 0.0, "alpha": 0.0, "d": tail, "lower": 0.0, "upper": 0.0}] if tail else []
        probe = _core.Arm.from_dict({"name": "probe", "joints": prefix + list(joints) + suffix})
        m = _core.reach_build(probe, cells=2, half_size=8.0, bins=1, samples=1, seed=0)
        cell = int(np.flatnonzero(m.bits()[:, 0])[0])
        positive = np.array([cell // 4, (cell // 2) % 2, cell % 2]) == 1
        hi, lo = np.where(positive, s, hi), np.where(positive, lo, s)
    return -(lo + hi) / 2


def random_arm(rng: np.random.Generator, joints: int) -> list[dict]:
    return [
        {
            "a": float(rng.uniform(-0.4, 0.4)),
            "alpha": float(rng.uniform(-math.pi, math.pi)),
            "d": float(rng.uniform(-0.3, 0.3)),
            "offset": float(rng.uniform(-1, 1)),
            "lower": -math.pi,
            "upper": math.pi,
        }
        for _ in range(joints)
    ]


def test_dh_forward_kinematics_matches_reference() -> None:
    rng = np.random.default_rng(RNG_SEED + 10)
    arms = [PRESETS["ur5"]["joints"], PRESETS["nao_left"]["joints"], random_arm(rng, 4), random_arm(rng, 7)]
    for joints in arms:
        for _ in range(4):
            q = [rng.uniform(j["lower"], j["upper"]) for j in joints]
            p, z = ref.forward(joints, q)
            got_p = core_point(fixed(joints, q))
            got_z = core_point(fixed(joints, q), tail=1.0) - got_p
            assert np.abs(got_p - p).max() < 1e-12 and np.abs(got_z - z).max() < 1e-12, (joints, q)
    # the DH convention: a planar 2R arm at (pi/2, -pi/2) ends at (0.2, 0.3, 0), pointing +z
    p, z = ref.forward(PLANAR["joints"], [math.pi / 2, -math.pi / 2])
    assert np.allclose(core_point(fixed(PLANAR["joints"], [math.pi / 2, -math.pi / 2])), [0.2, 0.3, 0.0], atol=1e-12)
    assert np.allclose(p, [0.2, 0.3, 0.0], atol=1e-15) and np.allclose(z, [0, 0, 1])


def test_reference_reproduces_the_core_joint_stream() -> None:
    joints = PRESETS["nao_left"]["joints"]
    assert np.array_equal(np.array(ref.joint_samples_python(joints, 17_000, 5)), ref.joint_samples(joints, 17_000, 5))


@pytest.mark.parametrize(
    ("arm", "cells", "bins", "samples", "seed"),
    [
        ("planar2", 9, 16, 20_000, 3),
        ("nao_left", 10, 100, 20_000, 1),
        ("ur5", 8, 64, 40_000, 11),
    ],
)
def test_map_bit_for_bit_against_reference(arm: str, cells: int, bins: int, samples: int, seed: int) -> None:
    """Same joint samples (the core's PCG stream reproduced), same cells and bins: the same bits.
    The planar arm through the plain-Python builder, the others through its numpy twin."""
    spec = PLANAR if arm == "planar2" else PRESETS[arm]
    half = 1.02 * sum(math.hypot(j["a"], j["d"]) for j in spec["joints"])
    m = _core.reach_build(_core.Arm.from_dict(spec), cells=cells, half_size=half, bins=bins, samples=samples, seed=seed)
    assert np.array_equal(m.bins(), ref.sphere_bins(bins))
    assert np.allclose(m.centres(), [ref.cell_centre(c, cells, half) for c in range(cells**3)], rtol=0, atol=1e-15)
    if arm == "planar2":
        want = ref.build_map(spec["joints"], cells, half, bins, ref.joint_samples_python(spec["joints"], samples, seed))
    else:
        want = ref.build_map_numpy(spec["joints"], cells, half, bins, ref.joint_samples(spec["joints"], samples, seed))
    assert np.array_equal(m.bits(), want), int((m.bits() != want).sum())
    assert np.allclose(m.reachability(), ref.reachability(want, bins), rtol=0, atol=0)
    assert (want != 0).any()


def test_map_is_deterministic_and_seeded() -> None:
    arm = _core.Arm.preset("ur5")
    a = _core.reach_build(arm, cells=10, half_size=1.2, bins=32, samples=50_000, seed=4).bits()
    assert np.array_equal(a, _core.reach_build(arm, cells=10, half_size=1.2, bins=32, samples=50_000, seed=4).bits())
    assert not np.array_equal(a, _core.reach_build(arm, cells=10, half_size=1.2, bins=32, samples=50_000, seed=5).bits())


def test_planar_arm_map_fills_exactly_its_annulus() -> None:
    """Cells reachable only where their square meets the annulus 0.1 <= r <= 0.5 of the plane
    z = 0 (the middle layer of an odd grid), every cell well inside the annulus reachable, and
    only the bin nearest +z set."""
    cells, half, bins = 21, 0.525, 32
    m = A.build_map(A.Arm("planar2", tuple(PLANAR["joints"])), cells=cells, half_size=half, bins=bins, samples=300_000, seed=2)
    r = m.reachability()
    size = m.cell
    mid = cells // 2
    assert (r[:, :, :mid] == 0).all() and (r[:, :, mid + 1 :] == 0).all()
    top = ref.nearest_bin(ref.sphere_bins(bins), [0, 0, 1])
    bits = m.core.bits()
    inside = 0
    for i in range(cells):
        for j in range(cells):
            c = np.array([-half + (i + 0.5) * size, -half + (j + 0.5) * size])
            nearest = np.linalg.norm(np.maximum(np.abs(c) - size / 2, 0))
            farthest = np.linalg.norm(np.abs(c) + size / 2)
            index = (i * cells + j) * cells + mid
            if r[i, j, mid] > 0:
                assert nearest <= 0.5 + 1e-12 and farthest >= 0.1 - 1e-12, (i, j)
                assert int(bits[index, 0]) == 1 << top
            if 0.1 + size <= np.linalg.norm(c) <= 0.5 - size:
                inside += 1
                assert r[i, j, mid] > 0, (i, j)
    assert inside > 150
    assert abs(r[:, :, mid].astype(bool).sum() * size**2 - math.pi * (0.25 - 0.01)) < 0.35


def test_map_save_load_round_trip(tmp_path: Path) -> None:
    m = A.build_map(A.load_arm("nao_left"), cells=12, bins=70, samples=30_000, seed=9)
    path = tmp_path / "nao.npz"
    m.save(path)
    back = A.load_map(path)
    assert np.array_equal(back.core.bits(), m.core.bits()) and np.array_equal(back.core.bins(), m.core.bins())
    assert (back.cells, back.cell, list(back.core.low), back.core.samples, back.arm, back.seed) == (
        12,
        m.cell,
        list(m.core.low),
        30_000,
        "nao_left",
        9,
    )
    with np.load(path) as data:
        header = json.loads(str(data["header"]))
        assert data["bits"].dtype == np.uint64 and data["bits"].shape == (12**3, 2)
    assert header["schema"] == "graspy.reach_map" and header["schema_version"] == 1
    rng = np.random.default_rng(RNG_SEED + 11)
    p = rng.uniform(-0.25, 0.25, (300, 3))
    d = rng.normal(size=(300, 3))
    assert np.array_equal(back.reachable(p, d), m.reachable(p, d))


def test_reachable_lookup_matches_reference() -> None:
    cells, bins = 10, 40
    m = A.build_map(A.load_arm("ur5"), cells=cells, bins=bins, samples=60_000, seed=1)
    half = -m.core.low[0]
    bits, directions = m.core.bits(), m.core.bins()
    rng = np.random.default_rng(RNG_SEED + 12)
    p = rng.uniform(-half * 1.1, half * 1.1, (400, 3))
    d = rng.normal(size=(400, 3))
    for tol in (0.1, math.radians(20), 0.6):
        got = m.reachable(p, d, tol)
        want = [ref.reachable(bits, directions, cells, half, pp, dd, tol) for pp, dd in zip(p, d)]
        assert got.tolist() == want
    assert got.any() and not got.all()


# ---- grasp selection (seed 003 "Grasp Selection") ------------------------------------------------


def synthetic_document(rng: np.random.Generator, count: int) -> dict:
    grasps = []
    for _ in range(count):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        t = np.eye(4)
        t[:3, :3] = q * np.sign(np.linalg.det(q))
        t[:3, 3] = rng.uniform(-0.05, 0.05, 3)
        grasps.append({"T_object_gripper": t.tolist()})
    grasps.append({"no_pose": True})
    return {"grasps": grasps}


def test_select_grasps_matches_reference_with_body_offsets() -> None:
    cells, half, bins = 10, 0.5, 48
    # reachable only for x < 0.2, approach within 60 degrees of straight down
    m, bits, directions = make_map(cells, half, bins, lambda c, d: c[0] < 0.2 and d[2] < -0.5)
    doc = synthetic_document(np.random.default_rng(RNG_SEED + 13), 60)
    pose = np.eye(4)
    pose[:3, 3] = (0.3, 0.0, 0.1)
    offsets = np.array([[0.0, 0, 0], [0.25, 0, 0]])
    tol = math.radians(20)
    counts = A.select_grasps(doc, m, pose, offsets=offsets, tolerance=tol)
    assert counts["grasps"] == 61 and counts["with_pose"] == 60
    reached = 0
    for g in doc["grasps"][:-1]:
        world = pose @ np.array(g["T_object_gripper"])
        p, d = world[:3, 3], world[:3, 0]
        found = [k for k, s in enumerate(offsets) if ref.reachable(bits, directions, cells, half, p - s, d, tol)]
        assert g["reach"]["reachable"] == bool(found)
        assert g["reach"]["body_offset"] == (offsets[found[0]].tolist() if found else None)
        assert np.allclose(g["reach"]["position_shoulder"], p) and np.allclose(g["reach"]["approach_shoulder"], d)
        reached += bool(found)
    assert "reach" not in doc["grasps"][-1]
    assert counts["reachable"] == reached and 0 < reached < 60
    # no offset reaches past x = 0.2
    counts = A.select_grasps(doc, m, pose, tolerance=tol)
    assert counts["reachable"] == 0


def top_down_map(tmp_path: Path, name: str = "top.npz", x_max: float = 1.0) -> tuple[Path, np.ndarray, np.ndarray]:
    """A map of reachable cells (centre x < x_max) with approach directions within 12 degrees of
    straight down."""
    m, bits, directions = make_map(10, 0.5, 128, lambda c, d: c[0] < x_max and d[2] < -math.cos(math.radians(12)))
    path = tmp_path / name
    m.save(path)
    return path, bits, directions


def test_plan_reach_ranks_reachable_grasps_first(tmp_path: Path) -> None:
    map_path, bits, directions = top_down_map(tmp_path)
    plain = run_cli("plan", str(OBJECTS / "block.obj"), "--json", "-q")
    assert plain.code == 0, plain.stderr
    base = json.loads(plain.stdout)
    result = run_cli("plan", str(OBJECTS / "block.obj"), "--json", "--reach", str(map_path), "--object-pose", "0.1,0,0")
    assert result.code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert "reachable with" in result.stderr
    flags = [g["reach"]["reachable"] for g in doc["grasps"]]
    assert doc["reach"]["reachable"] == sum(flags) and 0 < sum(flags) < len(flags)
    assert flags == sorted(flags, reverse=True)  # reachable first
    tol = math.radians(20)
    pose = np.eye(4)
    pose[:3, 3] = (0.1, 0, 0)
    for g in doc["grasps"]:
        world = pose @ np.array(g["T_object_gripper"])
        assert g["reach"]["reachable"] == ref.reachable(bits, directions, 10, 0.5, world[:3, 3], world[:3, 0], tol)
    # stable: within each group the planner's order
    order = [json.dumps(g["T_object_gripper"]) for g in base["grasps"]]
    got = [order.index(json.dumps(g["T_object_gripper"])) for g in doc["grasps"]]
    k = sum(flags)
    assert got[:k] == sorted(got[:k]) and got[k:] == sorted(got[k:])


def test_plan_reach_with_body_offsets(tmp_path: Path) -> None:
    map_path, _, _ = top_down_map(tmp_path, "near.npz", x_max=0.2)
    args = ["plan", str(OBJECTS / "block.obj"), "--json", "-q", "--reach", str(map_path), "--object-pose", "0.35,0,0"]
    none = json.loads(run_cli(*args).stdout)
    assert none["reach"]["reachable"] == 0
    moved = run_cli(*args, "--body-offsets", "0,0,0;0.3,0,0")
    assert moved.code == 0, moved.stderr
    doc = json.loads(moved.stdout)
    assert doc["reach"]["reachable"] > 0
    assert all(g["reach"]["body_offset"] == [0.3, 0.0, 0.0] for g in doc["grasps"] if g["reach"]["reachable"])


# ---- tactile corrections (seed 000 eqs. 6.12, 6.13) ---------------------------------------------


@pytest.mark.parametrize(
    ("e", "i", "alpha", "z"),
    [
        ((0.03, 0.0475, 0.0525), 0.05, math.atan(0.1), 0.01),  # 5 mm over 5 cm; thumb 2 cm short
        ((0.04, 0.04, 0.04), 0.05, 0.0, 0.0),  # the expected, symmetric grasp
        ((0.05, 0.06, 0.03), 0.03, -math.pi / 4, -0.0025),  # finger 3 shorter: turn the other way
        ((0.02, 0.03, 0.03), 0.04, 0.0, 0.005),  # a pure translation of 5 mm
    ],
)
def test_tactile_correction_worked_examples(e, i, alpha, z) -> None:
    got = A.tactile_correction(e, i)
    want = ref.correction(e, i)
    assert abs(got[0] - alpha) < 1e-15 and abs(got[1] - z) < 1e-15
    assert abs(got[0] - want[0]) < 1e-15 and abs(got[1] - want[1]) < 1e-15


def test_tactile_correction_rejects_bad_input() -> None:
    with pytest.raises(InputError):
        A.tactile_correction((0.03, 0.04, 0.05), 0.0)
    with pytest.raises(InputError):
        A.tactile_correction((0.03, math.nan, 0.05), 0.05)


def rectangle(w: float, h: float) -> np.ndarray:
    return np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])


def trapezoid(w: float, h: float, s: float) -> np.ndarray:
    """The thumb-side edge (y = -h/2) straight, the finger-side edge tilted: from y = h/2 - s at
    x = -w/2 to h/2 + s at x = +w/2 (slope 2 s / w)."""
    return np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2 + s], [-w / 2, h / 2 - s]])


def test_simulator_matches_reference_step_by_step() -> None:
    rng = np.random.default_rng(RNG_SEED + 14)
    poly = rectangle(0.06, 0.04)
    outcomes = set()
    for _ in range(25):
        obj = (float(rng.uniform(-0.012, 0.012)), float(rng.uniform(-0.02, 0.02)), float(rng.uniform(-0.35, 0.35)))
        got = A.simulate_corrections(poly, obj, inter_finger=0.03)
        steps, outcome = ref.simulate(poly, obj, (0.0, 0.0, 0.0), 0.03)
        assert got["outcome"] == outcome
        outcomes.add(outcome)
        assert len(got["steps"]) == len(steps)
        for a, b in zip(got["steps"], steps):
            assert np.allclose([a["hand"]["x"], a["hand"]["y"], a["hand"]["angle"]], b["hand"], rtol=0, atol=1e-12)
            assert np.allclose(a["extensions"], b["extensions"], rtol=0, atol=1e-12)
            assert abs(a["alpha"] - b["alpha"]) < 1e-12 and abs(a["z"] - b["z"]) < 1e-12
            assert a["corrected"] == b["corrected"]
    assert "converged" in outcomes


def test_simulator_converges_for_a_displaced_rectangle() -> None:
    poly = rectangle(0.06, 0.04)
    result = A.simulate_corrections(poly, (0.004, 0.015, 0.2), inter_finger=0.03)
    assert result["outcome"] == "converged"
    steps = result["steps"]
    assert len(steps) >= 2 and steps[0]["corrected"] and not steps[-1]["corrected"]
    last = steps[-1]
    assert abs(last["object_in_hand"]["angle"]) <= A.ALPHA_THRESHOLD
    assert abs(last["object_in_hand"]["y"]) <= A.Z_THRESHOLD
    assert abs(last["alpha"]) <= A.ALPHA_THRESHOLD and abs(last["z"]) <= A.Z_THRESHOLD
    # the grasp ends (nearly) symmetric: equal finger extensions
    e = last["extensions"]
    assert abs(e[1] - e[2]) < 0.03 * math.tan(A.ALPHA_THRESHOLD) + 1e-12


def test_thresholds_are_strict() -> None:
    """|alpha| > 2 deg and |z| > 5 mm trigger a correction; just below does not."""
    poly = rectangle(0.06, 0.04)
    for dy, corrected in ((0.0049, False), (0.0051, True)):
        assert A.simulate_corrections(poly, (0.0, dy, 0.0), inter_finger=0.03)["steps"][0]["corrected"] is corrected
    for deg, corrected in ((1.99, False), (2.01, True)):
        step = A.simulate_corrections(poly, (0.0, 0.0, math.radians(deg)), inter_finger=0.03)["steps"][0]
        assert step["corrected"] is corrected and abs(step["alpha"] - math.radians(deg)) < 1e-12


def test_limit_1_offsets_off_the_grasping_axis_are_never_corrected() -> None:
    """Seed 000: 'only displacement errors parallel to the grasping axis can be corrected'. An
    object moved along the hand's x gives equal extensions: no correction, and the offset stays.
    With a rotation and an offset along the axis as well, every correction moves the hand along
    its own (new) closing axis only, never along its x."""
    poly = rectangle(0.08, 0.04)
    for dx in (-0.02, -0.005, 0.01, 0.02):
        result = A.simulate_corrections(poly, (dx, 0.0, 0.0), inter_finger=0.03)
        assert result["outcome"] == "converged" and len(result["steps"]) == 1
        step = result["steps"][0]
        assert not step["corrected"] and step["alpha"] == 0.0 and step["z"] == 0.0
        assert abs(step["object_in_hand"]["x"] - dx) < 1e-15
    result = A.simulate_corrections(poly, (0.012, 0.012, 0.2), inter_finger=0.03)
    assert result["outcome"] == "converged"
    hands = [(s["hand"]["x"], s["hand"]["y"], s["hand"]["angle"]) for s in result["steps"]]
    for a, b in itertools.pairwise(hands):
        move = np.array(b[:2]) - np.array(a[:2])
        assert abs(move @ [math.cos(b[2]), math.sin(b[2])]) < 1e-15
    assert abs(result["steps"][-1]["object_in_hand"]["x"]) > 0.005  # still off the axis


def test_limit_2_non_parallel_edges_trigger_a_rotation_with_an_exact_pose() -> None:
    """Seed 000: with edges that are not parallel 'a rotation correction movement will be
    performed although not required'. The pose estimate is exact (object at the hand's pose) and
    the thumb-side edge is square to the grasping axis, yet alpha = atan(2 s / w) > 2 deg."""
    w, h, s = 0.08, 0.04, 0.005
    poly = trapezoid(w, h, s)
    result = A.simulate_corrections(poly, (0.0, 0.0, 0.0), inter_finger=0.03)
    first = result["steps"][0]
    assert abs(first["alpha"] - math.atan(2 * s / w)) < 1e-12 and first["alpha"] > A.ALPHA_THRESHOLD
    assert first["corrected"]
    assert first["object_in_hand"] == {"x": 0.0, "y": 0.0, "angle": 0.0}
    # the hand ends turned off the object's axis by the finger-side edge's tilt: the fingers
    # balance, but the loop has moved the hand 7 degrees away from an exact estimate (diverged)
    assert result["outcome"] == "diverged"
    assert abs(result["steps"][-1]["hand"]["angle"] - math.atan(2 * s / w)) < A.ALPHA_THRESHOLD
    # the same object with parallel edges: nothing to correct
    square = A.simulate_corrections(rectangle(w, h), (0.0, 0.0, 0.0), inter_finger=0.03)
    assert len(square["steps"]) == 1 and not square["steps"][0]["corrected"]


def test_simulator_reports_a_missed_finger() -> None:
    result = A.simulate_corrections(rectangle(0.06, 0.04), (0.05, 0.0, 0.0), inter_finger=0.03)
    assert result["outcome"] == "missed" and result["missed_finger"] in (0, 1, 2)
    assert ref.simulate(rectangle(0.06, 0.04), (0.05, 0.0, 0.0), (0, 0, 0), 0.03)[1] == "missed"


# ---- command line: smoke tests -------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_map(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("reach") / "ur5.npz"
    result = run_cli("reach", "build", "--arm", "ur5", "--cells", "10", "--samples", "20000", "-o", str(path))
    assert result.code == 0, result.stderr
    assert result.stdout == "" and "10^3 cells" in result.stderr and "20000 samples" in result.stderr
    return path


def test_cli_reach_build_matches_the_library_bit_for_bit(small_map: Path, tmp_path: Path) -> None:
    m = A.load_map(small_map)
    arm = A.load_arm("ur5")
    want = ref.build_map_numpy(arm.joints, 10, arm.reach * 1.02, 128, ref.joint_samples(arm.joints, 20_000, 0))
    assert np.array_equal(m.core.bits(), want)
    assert m.arm == "ur5" and m.seed == 0 and m.core.samples == 20_000
    # an arm file and --size, --bins, --seed
    arm_file = tmp_path / "planar.json"
    arm_file.write_text(json.dumps(PLANAR))
    out = tmp_path / "planar.npz"
    result = run_cli(
        "reach",
        "build",
        "--arm",
        str(arm_file),
        "--cells",
        "9",
        "--size",
        "0.6",
        "--bins",
        "16",
        "--samples",
        "5000",
        "--seed",
        "3",
        "-o",
        str(out),
        "-q",
    )
    assert result.code == 0 and result.stderr == "", result.stderr
    want = ref.build_map(PLANAR["joints"], 9, 0.6, 16, ref.joint_samples_python(PLANAR["joints"], 5000, 3))
    assert np.array_equal(A.load_map(out).core.bits(), want)


def test_cli_reach_show_json_and_png(small_map: Path, tmp_path: Path) -> None:
    result = run_cli("reach", "show", str(small_map), "--json")
    assert result.code == 0, result.stderr
    summary = json.loads(result.stdout)
    r = A.load_map(small_map).reachability().ravel()
    assert summary["cells"] == 10 and summary["arm"] == "ur5" and summary["samples"] == 20_000
    assert summary["reachable_cells"] == int((r > 0).sum())
    assert abs(summary["mean_reachability"] - r[r > 0].mean()) < 1e-12
    assert sum(summary["levels"].values()) == summary["reachable_cells"]
    png = tmp_path / "map.png"
    result = run_cli("reach", "show", str(small_map), "--png", str(png))
    assert result.code == 0, result.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    assert "reachable" in result.stdout


def test_cli_path_json_and_png(small_map: Path, tmp_path: Path) -> None:
    png = tmp_path / "path.png"
    args = ["path", str(small_map), "--start", "0.3,0.2,0.3", "--goal", "-0.3,0.3,0.2", "--box", "0,0.25,0.25,0.05,0.3,0.3"]
    result = run_cli(*args, "--json", "--png", str(png))
    assert result.code == 0, result.stderr
    record = json.loads(result.stdout)
    w = np.array(record["waypoints"])
    assert np.allclose(w[0], [0.3, 0.2, 0.3]) and np.allclose(w[-1], [-0.3, 0.3, 0.2])
    control = np.array(record["bezier"]["control_points"])
    assert np.abs(control - ref.fit_cubic(w)).max() < 1e-9
    assert abs(record["bezier"]["length"] - ref.arc_length(control)) < 1e-8
    assert abs(record["duration"] - record["bezier"]["length"] / record["speed"]) < 1e-12
    assert len(record["samples"]) == 20 and record["samples"][-1]["time"] == pytest.approx(record["duration"])
    # the box's cells (grown by the clearance) are avoided
    m = A.load_map(small_map)
    blocked = m.core.blocked(np.array([[0, 0.25, 0.25, 0.05, 0.3, 0.3]]), 0.02, None, None)
    assert record["blocked_cells"] == int(blocked.sum()) > 0
    low = np.asarray(m.core.low)
    ijk = np.floor((w - low) / m.cell).astype(int)
    assert not blocked[(ijk[:, 0] * 10 + ijk[:, 1]) * 10 + ijk[:, 2]].any()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = run_cli(*args)
    assert table.code == 0 and "control points" in table.stdout


def test_cli_path_without_a_path_exits_1(small_map: Path) -> None:
    result = run_cli("path", str(small_map), "--start", "0.3,0.2,0.3", "--goal", "-0.3,0.3,0.2", "--box", "0,0,0,2,2,2")
    assert result.code == 1 and "no approach path" in result.stderr


def test_cli_path_short_plan(small_map: Path) -> None:
    result = run_cli("path", str(small_map), "--start", "0.3,0.2,0.3", "--goal", "0.5,0.2,0.3", "--json")
    assert result.code == 0, result.stderr


def test_cli_correct_json_exit_status(tmp_path: Path) -> None:
    ok = run_cli("correct", str(OBJECTS / "box_c.obj"), "--offset", "0.01,0.015,8", "--json")
    assert ok.code == 0, ok.stderr
    doc = json.loads(ok.stdout)
    assert doc["outcome"] == "converged" and doc["steps"][0]["corrected"] and not doc["steps"][-1]["corrected"]
    off_axis = json.loads(run_cli("correct", str(OBJECTS / "box_c.obj"), "--offset", "0.02,0,0", "--json").stdout)
    assert len(off_axis["steps"]) == 1 and off_axis["steps"][0]["object_in_hand"]["x"] == pytest.approx(0.02)
    stuck = run_cli("correct", str(OBJECTS / "box_c.obj"), "--offset", "0,0.03,20", "--max-corrections", "0", "--json")
    assert stuck.code == 1, stuck.stderr
    assert json.loads(stuck.stdout)["outcome"] == "not_converged"
    # seed 000's second limit from the command line: a trapezoid at its exact pose
    contour = tmp_path / "trapezoid.json"
    contour.write_text(json.dumps({"points": trapezoid(0.08, 0.04, 0.005).tolist()}))
    trap = run_cli("correct", str(contour), "--offset", "0,0,0", "--json")
    # balanced fingers with the hand turned 7 degrees off an exact estimate: diverged, exit 1
    assert trap.code == 1 and json.loads(trap.stdout)["outcome"] == "diverged", trap.stderr
    first = json.loads(trap.stdout)["steps"][0]
    assert first["corrected"] and first["alpha"] == pytest.approx(math.atan(0.125), abs=1e-9)


# ---- bad arm and map files -------------------------------------------------------------------------

JOINT = '{"a": 0.3, "alpha": 0, "d": 0, "lower": -3, "upper": 3}'
BAD_ARMS = [
    ("malformed.json", '{"name": "x", "joints": [' + JOINT, "not valid JSON"),
    ("string.json", '{"name": "x", "joints": [{"a": "long", "alpha": 0, "d": 0, "lower": -3, "upper": 3}]}', "arm"),
    ("nan.json", '{"name": "x", "joints": [{"a": NaN, "alpha": 0, "d": 0, "lower": -3, "upper": 3}]}', ""),
    ("reversed.json", '{"name": "x", "joints": [{"a": 0.3, "alpha": 0, "d": 0, "lower": 3, "upper": -3}]}', "lower"),
    ("long.json", '{"name": "x", "joints": [{"a": 6, "alpha": 0, "d": 0, "lower": -3, "upper": 3}]}', "5 m"),
    ("nojoints.json", '{"name": "x", "joints": []}', "joint"),
    ("missing_key.json", '{"name": "x", "joints": [{"a": 0.3, "alpha": 0, "d": 0, "lower": -3}]}', "upper"),
    ("list.json", "[1, 2, 3]", "joints"),
]


@pytest.mark.parametrize(("name", "content", "expected"), BAD_ARMS, ids=[c[0] for c in BAD_ARMS])
def test_bad_arm_files(tmp_path: Path, name: str, content: str, expected: str) -> None:
    path = tmp_path / name
    path.write_text(content)
    assert_one_line_error(run_cli("reach", "build", "--arm", str(path), "-o", str(tmp_path / "m.npz"), "--samples", "100"), name, expected)
    assert not (tmp_path / "m.npz").exists()


def test_missing_arm_file(tmp_path: Path) -> None:
    assert_one_line_error(
        run_cli("reach", "build", "--arm", "no_such_arm.json", "-o", str(tmp_path / "m.npz")), "no_such_arm.json", "no such file"
    )


def test_arm_with_overflowing_joint_range(tmp_path: Path) -> None:
    path = tmp_path / "huge.json"
    path.write_text('{"name": "x", "joints": [{"a": 0.3, "alpha": 0, "d": 0, "lower": -1e308, "upper": 1e308}]}')
    assert_one_line_error(run_cli("reach", "build", "--arm", str(path), "-o", str(tmp_path / "m.npz"), "--samples", "10"), "huge.json")


def _npz(path: Path, **arrays) -> Path:
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)
    return path


def _header(**changes) -> np.ndarray:
    h = {"schema": "graspy.reach_map", "schema_version": 1, "cells": 2, "cell": 0.1, "low": [-0.1] * 3, **changes}
    return np.array(json.dumps(h))


BAD_MAPS = [
    ("garbage.npz", lambda p: p.write_bytes(bytes(range(256)) * 20), "not a graspy reachability map"),
    ("words.npz", lambda p: p.write_text("hello, I am no map\n"), "not a graspy reachability map"),
    (
        "schema.npz",
        lambda p: _npz(
            p,
            bits=np.zeros((8, 1), np.uint64),
            bins=np.eye(3),
            header=np.array(json.dumps({"schema": "graspy.grasps", "schema_version": 1})),
        ),
        "not a graspy reachability map",
    ),
    (
        "version.npz",
        lambda p: _npz(p, bits=np.zeros((8, 1), np.uint64), bins=np.eye(3), header=_header(schema_version=7)),
        "schema_version",
    ),
    ("noheader.npz", lambda p: _npz(p, bits=np.zeros((8, 1), np.uint64), bins=np.eye(3)), "header"),
    ("shape.npz", lambda p: _npz(p, bits=np.zeros((7, 1), np.uint64), bins=np.eye(3), header=_header()), "shape"),
    ("bins.npz", lambda p: _npz(p, bits=np.zeros((8, 1), np.uint64), bins=np.zeros((3, 2)), header=_header()), "bins"),
]


@pytest.mark.parametrize(("name", "write", "expected"), BAD_MAPS, ids=[c[0] for c in BAD_MAPS])
def test_bad_map_files(tmp_path: Path, name: str, write, expected: str) -> None:
    path = tmp_path / name
    write(path)
    assert_one_line_error(run_cli("reach", "show", str(path), "--json"), name, expected)


def test_bad_map_file_for_path_and_plan(tmp_path: Path) -> None:
    path = tmp_path / "garbage.npz"
    path.write_bytes(b"\0\1\2 not an archive")
    assert_one_line_error(run_cli("path", str(path), "--start", "0,0,0", "--goal", "0.1,0,0"), "garbage.npz")
    assert_one_line_error(
        run_cli("plan", str(OBJECTS / "block.obj"), "--json", "--reach", str(path), "--object-pose", "0,0,0"), "garbage.npz"
    )
    assert_one_line_error(run_cli("reach", "show", "no_such_map.npz"), "no_such_map.npz", "no such file")


@pytest.mark.parametrize("case", ["npy", "list_header", "negative_cells"])
def test_bad_map_files_that_crash(tmp_path: Path, case: str) -> None:
    path = tmp_path / f"{case}.npz"
    if case == "npy":
        with open(path, "wb") as fh:
            np.save(fh, np.zeros(3))
    elif case == "list_header":
        _npz(path, bits=np.zeros((8, 1), np.uint64), bins=np.eye(3), header=np.array("[1, 2]"))
    else:
        _npz(path, bits=np.zeros((8, 1), np.uint64), bins=np.eye(3), header=_header(cells=-2))
    assert_one_line_error(run_cli("reach", "show", str(path), "--json"), path.name)


def test_auto_body_offsets_move_grasps_to_region_centres() -> None:
    cells, half, bins = 10, 0.5, 48
    m, bits, directions = make_map(cells, half, bins, lambda c, d: c[0] < 0.2 and d[2] < -0.5)
    doc = synthetic_document(np.random.default_rng(RNG_SEED + 17), 30)
    pose = np.eye(4)
    pose[:3, 3] = (0.3, 0.0, 0.1)
    tol = math.radians(20)
    assert A.select_grasps(doc, m, pose, tolerance=tol)["reachable"] == 0
    counts = A.select_grasps(doc, m, pose, offsets="auto", regions=3, seed=1, tolerance=tol)
    centres = m.core.region_centres(3, 1)
    assert centres.shape == (3, 3) and (centres[:, 0] < 0.2).all()
    assert counts["reachable"] > 0
    for g in doc["grasps"][:-1]:
        r = g["reach"]
        if not r["reachable"]:
            continue
        p, d = np.array(r["position_shoulder"]), np.array(r["approach_shoulder"])
        offset = np.array(r["body_offset"])
        # The offset brings the grasp to one of the centres, and the map reaches it there.
        assert np.min(np.linalg.norm(p - offset - centres, axis=1)) < 1e-9
        assert ref.reachable(bits, directions, cells, half, p - offset, d, tol)
    with pytest.raises(InputError, match="auto"):
        A.select_grasps(doc, m, pose, offsets="nearest")
