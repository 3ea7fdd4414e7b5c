"""`graspy.cops` and `graspy cops` (seed 001's CoPS model): the Rust penalty map against the plain
numpy rules of tests/cops_reference.py, the seed's experiments (disc, Experiment 1's rotated
square, Experiment 2's ellipse with a shifted barycenter), contour input, the quality index,
local minima, the command line and bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cops_reference as ref
import jsonschema
import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from graspy import cops
from graspy.cops import CopsOptions, load_contour, penalty_map
from graspy.errors import InputError

RNG_SEED = 20010741
SCHEMA = json.loads((Path(__file__).resolve().parents[1] / "python/graspy/schemas/grasps.schema.json").read_text())
#: Seed 001 Fig. 6's symmetric NGA model is not printed in the seed; graspy's documented choice is
#: the mean of the two branches' weights and exponents.
SYMMETRIC = ((1.77 + 0.78) / 2, (1.76 + 1.9) / 2)


# ---- helpers --------------------------------------------------------------------------------


def write_contour(path: Path, points: np.ndarray, normals: np.ndarray | None = None, **extra: object) -> Path:
    data: dict[str, object] = {"points": np.asarray(points).tolist(), **extra}
    if normals is not None:
        data["normals"] = np.asarray(normals).tolist()
    path.write_text(json.dumps(data))
    return path


def star(rng: np.random.Generator, n: int) -> np.ndarray:
    """A random star-shaped (so simple) counter-clockwise polygon: jittered angles, radii from a
    few random harmonics plus noise, a random size (2-8 cm) and centre."""
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, n)) / n
    r = np.ones(n)
    for k in range(1, 5):
        r += rng.uniform(0.0, 0.25 / k) * np.cos(k * t + rng.uniform(0, 2 * np.pi))
    r *= rng.uniform(0.02, 0.08) * (1 + 0.03 * rng.uniform(-1, 1, n))
    return np.c_[r * np.cos(t), r * np.sin(t)] + rng.normal(0.0, 0.01, 2)


def circle(n: int, radius: float = 0.025, phase: float = 0.0) -> np.ndarray:
    t = phase + 2 * np.pi * np.arange(n) / n
    return np.c_[radius * np.cos(t), radius * np.sin(t)]


def rotation(theta: float) -> np.ndarray:
    return np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])


def reference_map(result: cops.PenaltyMap, laws: dict | None = None, rules=None) -> np.ndarray:
    """The reference on the same contour and setup as `result` (laws: the seed's unless given)."""
    c = result.contour
    return ref.penalty_map(
        c.points,
        c.normals,
        math.radians(result.options.nga_deg),
        result.mass,
        result.barycenter,
        result.start,
        laws or ref.SEED_LAWS,
        result.options.rules if rules is None else rules,
    )


def assert_maps_equal(got: np.ndarray, want: np.ndarray, rtol: float = 1e-9, atol: float = 0.0) -> None:
    n = len(want)
    assert got.shape == (n, n) and got.dtype == np.float64
    diagonal = np.eye(n, dtype=bool)
    assert np.all(np.isposinf(got[diagonal]))
    assert np.all(np.isfinite(got[~diagonal]))
    np.testing.assert_allclose(got[~diagonal], want[~diagonal], rtol=rtol, atol=atol)


def axis_angle(c: cops.Contour, pair) -> float:
    """Direction of the thumb -> index finger axis, rad."""
    d = c.points[pair[1]] - c.points[pair[0]]
    return math.atan2(d[1], d[0])


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def argmin(m: np.ndarray) -> tuple[int, int]:
    i, j = np.unravel_index(int(np.argmin(m)), m.shape)
    return int(i), int(j)


# ---- the map against the reference ----------------------------------------------------------


def random_setup(rng: np.random.Generator, c: cops.Contour, case: int) -> tuple[CopsOptions, dict]:
    """Random NGA, mass, barycenter, start, rules, law overrides; and the laws the reference uses."""
    rules = tuple(r for r in ref.ALL_RULES if rng.random() < 0.6)
    if case % 4 == 0:
        rules = ref.ALL_RULES
    weights, exponents = {}, {}
    if case % 3 == 1:
        weights = {"gamma": float(rng.uniform(0.5, 3)), "tau": float(rng.uniform(1e3, 1e4)), "alpha_cw": float(rng.uniform(0.5, 3))}
        exponents = {"gamma": float(rng.uniform(1.2, 3)), "lambda": float(rng.uniform(0.5, 2)), "alpha_ccw": float(rng.uniform(1.2, 2.5))}
    symmetric = case % 5 == 2
    options = CopsOptions(
        nga_deg=float(rng.uniform(-360, 450)),
        mass=float(rng.uniform(0.005, 0.3)),
        barycenter=tuple(float(x) for x in c.barycenter + rng.normal(0, 0.005, 2)),
        start=tuple(float(x) for x in c.barycenter + rng.normal(0, 0.3, 2)),
        rules=rules,
        symmetric_nga=symmetric,
        weights=weights,
        exponents=exponents,
    )
    laws = dict(ref.SEED_LAWS)
    if symmetric:
        laws["alpha_cw"] = laws["alpha_ccw"] = SYMMETRIC
    return options, ref.laws_with(weights, exponents, base=laws)


@pytest.mark.parametrize("case", range(8))
def test_map_equals_the_reference_on_random_contours_with_given_normals(tmp_path: Path, case: int) -> None:
    rng = np.random.default_rng(RNG_SEED + case)
    n = int(rng.integers(60, 240))
    p = star(rng, n)
    # Inward normals of our own (the polygon's left of the central difference), turned by up to
    # +/- 25 degrees and scaled: the map must use them as given, normalised.
    t = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    inward = np.c_[-t[:, 1], t[:, 0]] / np.linalg.norm(t, axis=1)[:, None]
    turn = rng.uniform(-np.radians(25), np.radians(25), n)
    given = np.einsum("kab,kb->ka", np.array([rotation(a) for a in turn]), inward) * rng.uniform(0.1, 10, n)[:, None]
    c = load_contour(write_contour(tmp_path / "star.json", p, given), points=0)
    assert np.array_equal(c.points, p)
    np.testing.assert_allclose(c.normals, given / np.linalg.norm(given, axis=1)[:, None], rtol=0, atol=1e-15)
    options, laws = random_setup(rng, c, case)
    result = penalty_map(c, options)
    assert_maps_equal(result.map, reference_map(result, laws))


@pytest.mark.parametrize("case", range(6))
def test_map_equals_the_reference_with_computed_normals_and_resampling(tmp_path: Path, case: int) -> None:
    rng = np.random.default_rng(RNG_SEED + 100 + case)
    p = star(rng, int(rng.integers(20, 120)))
    points = 0 if case % 2 else int(rng.integers(50, 300))
    c = load_contour(write_contour(tmp_path / "star.json", p), points=points)
    options, laws = random_setup(rng, c, case)
    result = penalty_map(c, options)
    assert_maps_equal(result.map, reference_map(result, laws))


def test_map_equals_the_reference_at_n_1000_with_all_rules(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 1000)
    c = load_contour(write_contour(tmp_path / "star.json", star(rng, 400)), points=1000)
    result = penalty_map(c, CopsOptions(nga_deg=77.0, mass=0.08))
    # The defaults: the seed's laws, every rule, the start 0.36 m to the right of the barycenter.
    assert result.options.rules == ref.ALL_RULES
    np.testing.assert_array_equal(result.start, c.barycenter + [0.36, 0.0])
    assert_maps_equal(result.map, reference_map(result))


def test_the_raw_core_call_and_the_terms_agree_with_the_reference(tmp_path: Path) -> None:
    from graspy import _core

    rng = np.random.default_rng(RNG_SEED + 7)
    c = load_contour(write_contour(tmp_path / "star.json", star(rng, 90)), points=0)
    result = penalty_map(c, CopsOptions(nga_deg=-20.0, mass=0.04, start=(0.1, -0.2)))
    raw = _core.cops_map(
        c.points,
        c.normals,
        nga=math.radians(-20.0),
        mass=0.04,
        barycenter=list(c.barycenter),
        start=[0.1, -0.2],
        rules=CopsOptions().core_rules(),
    )
    assert np.array_equal(raw, result.map)
    pairs = rng.integers(0, 90, size=(40, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    got_terms, got_pen = result.terms(pairs)
    want = ref.terms(c.points, c.normals, pairs, math.radians(-20.0), 0.04, c.barycenter, [0.1, -0.2])
    np.testing.assert_allclose(got_terms, want, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(got_pen[:, 4], result.map[pairs[:, 0], pairs[:, 1]], rtol=1e-12)
    np.testing.assert_allclose(got_pen[:, :4].sum(axis=1), got_pen[:, 4], rtol=1e-12)


def test_the_seed_laws_and_the_alpha_branches() -> None:
    # The defaults are seed 001 eqs. (11), (12); the symmetric model is graspy's documented mean.
    assert cops.DEFAULT_LAWS == ref.SEED_LAWS
    assert cops.SYMMETRIC_ALPHA == pytest.approx(SYMMETRIC, rel=1e-15)
    # A 4-point contour with exact axes: alpha of +-90 degrees and the -180 -> +180 boundary.
    p = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    from graspy import _core

    rules = _core.CopsRules(gamma=None, tau=None, **{"lambda": None})
    m = _core.cops_map(p, -p, nga=math.pi / 2, mass=1.0, barycenter=[0.0, 0.0], start=[0.0, 0.0], rules=rules)
    assert m[0, 2] == 0.0  # along the NGA
    assert m[1, 3] == pytest.approx(0.78 * (math.pi / 2) ** 1.9, rel=1e-14)  # +90: counter-clockwise
    assert m[3, 1] == pytest.approx(1.77 * (math.pi / 2) ** 1.76, rel=1e-14)  # -90: clockwise
    assert m[2, 0] == pytest.approx(0.78 * math.pi**1.9, rel=1e-14)  # pi, not -pi: (-pi, pi]
    assert_maps_equal(m, ref.penalty_map(p, -p, math.pi / 2, 1.0, [0, 0], [0, 0], rules=("alpha",)), rtol=1e-13, atol=1e-25)


# ---- quality index and local minima ---------------------------------------------------------


def test_quality_index_and_local_minima_against_the_reference(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 11)
    c = load_contour(write_contour(tmp_path / "star.json", star(rng, 40)), points=120)
    result = penalty_map(c, CopsOptions(nga_deg=60.0, mass=0.05))
    m = result.map
    pairs = rng.integers(0, 120, size=(30, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    best = result.best(8, separation=0.0)
    pairs = np.vstack([best, pairs])
    np.testing.assert_allclose(result.quality_index(pairs), [ref.quality_index(m, i, j) for i, j in pairs], rtol=1e-12)
    # The best grasp: no other grasp is better (q = 100, seed 001 Results).
    assert tuple(best[0]) == argmin(m)
    assert result.quality_index(best[:1])[0] == 100.0
    # best(): local minima on the torus, sorted, the smallest of the reference's local minima.
    assert all(ref.is_local_minimum(m, i, j) for i, j in best)
    values = m[best[:, 0], best[:, 1]]
    assert np.all(np.diff(values) >= 0)
    everyone = ref.local_minima(m)
    assert len(best) == 8
    np.testing.assert_array_equal(values, [m[i, j] for i, j in everyone[:8]])
    # The default leaves out minima within 5 % of the perimeter (6 of 120 points) of a better one
    # at both contacts.
    assert result.best(8).tolist() == [list(p) for p in ref.separated_minima(m, 8, 6)]
    assert result.best(8, separation=0.1 * c.perimeter).tolist() == [list(p) for p in ref.separated_minima(m, 8, 12)]


# ---- a disc ---------------------------------------------------------------------------------


def test_disc_map_with_gamma_and_tau_is_circulant(tmp_path: Path) -> None:
    n = 360
    c = load_contour(write_contour(tmp_path / "disc.json", circle(n)), points=0)
    result = penalty_map(c, CopsOptions(mass=0.0294, rules=("gamma", "tau")))
    m = result.map
    for k in (1, 7, 90, 180, 359):
        shifted = np.roll(np.roll(m, k, axis=0), k, axis=1)  # shifted[i+k, j+k] = m[i, j]
        assert_maps_equal(shifted, m, rtol=1e-9, atol=1e-12)
    # The same for all four rules when the NGA and the start point turn with the shift.
    nga, start = 73.3, np.array([0.36, 0.05])
    base = penalty_map(c, CopsOptions(nga_deg=nga, start=tuple(start), mass=0.0294)).map
    for k in (1, 45, 181):
        theta = 2 * math.pi * k / n
        turned = penalty_map(c, CopsOptions(nga_deg=nga + math.degrees(theta), start=tuple(rotation(theta) @ start), mass=0.0294)).map
        assert_maps_equal(np.roll(np.roll(turned, -k, axis=0), -k, axis=1), base, rtol=1e-9)


@pytest.mark.parametrize("nga_deg", [90.0, 45.0, -30.0, 200.0, 0.0])
def test_disc_best_grasp_is_through_the_centre_along_the_nga(tmp_path: Path, nga_deg: float) -> None:
    n = 360
    c = load_contour(write_contour(tmp_path / "disc.json", circle(n)), points=0)
    result = penalty_map(c, CopsOptions(nga_deg=nga_deg, mass=0.0294, rules=("gamma", "alpha", "tau")))
    m = result.map
    # The grasp through the centre along the NGA: thumb opposite the NGA, finger along it.
    finger = round(nga_deg % 360) % n
    thumb = (finger + n // 2) % n
    assert m[thumb, finger] < 1e-20
    assert m[thumb, finger] == m[~np.eye(n, dtype=bool)].min()
    assert argmin(m) == (thumb, finger)
    assert tuple(result.best(1)[0]) == (thumb, finger)
    assert ref.quality_index(m, thumb, finger) == 100.0
    # Along the diameters only the NGA rule is left: the farther from the NGA, the dearer.
    k = np.arange(1, n // 2 - 1)
    diametric = m[(thumb + k) % n, (finger + k) % n]
    assert np.all(np.diff(diametric) > 0)
    diametric = m[(thumb - k) % n, (finger - k) % n]
    assert np.all(np.diff(diametric) > 0)


@pytest.mark.parametrize("nga_deg", [12.34, 101.7, -66.6])
def test_disc_best_grasp_between_samples_is_diametric_within_one_sample(tmp_path: Path, nga_deg: float) -> None:
    n = 200
    c = load_contour(write_contour(tmp_path / "disc.json", circle(n, phase=0.1)), points=0)
    result = penalty_map(c, CopsOptions(nga_deg=nga_deg, mass=0.0294, rules=("gamma", "alpha", "tau")))
    i, j = argmin(result.map)
    spacing = 2 * math.pi / n
    assert abs(((j - i) % n) - n // 2) <= 1
    assert angle_diff(axis_angle(c, (i, j)), math.radians(nga_deg)) <= spacing


def test_disc_mesh_best_grasp_and_quarter_turn_symmetry() -> None:
    n = 256
    c = load_contour(OBJECTS / "cops_disc.obj", points=n)
    assert c.height == pytest.approx(0.015) and c.cut == pytest.approx(0.0075)
    result = penalty_map(c, CopsOptions(nga_deg=90.0, rules=("gamma", "alpha", "tau")))
    i, j = argmin(result.map)
    assert tuple(result.best(1)[0]) == (i, j)
    assert abs(((j - i) % n) - n // 2) <= 1
    assert angle_diff(axis_angle(c, (i, j)), math.pi / 2) <= 2 * math.pi / n
    # The grasp line passes through the centre.
    d = c.points[j] - c.points[i]
    offset = abs(d[0] * (c.barycenter - c.points[i])[1] - d[1] * (c.barycenter - c.points[i])[0]) / np.linalg.norm(d)
    assert offset < 1e-5
    # The OBJ's vertices are printed to 1 um, so only the quarter turn maps the 64-gon exactly
    # onto itself; with the NGA and the start turned by 90 degrees the map shifts by N/4.
    start = np.array([0.36, 0.0])
    base = penalty_map(c, CopsOptions(nga_deg=70.0, start=tuple(start))).map
    turned = penalty_map(c, CopsOptions(nga_deg=160.0, start=tuple(rotation(math.pi / 2) @ start))).map
    assert_maps_equal(np.roll(np.roll(turned, -n // 4, axis=0), -n // 4, axis=1), base, rtol=1e-9)


# ---- seed 001 Experiment 2: the ellipse with a shifted barycenter ----------------------------


def crossing(c: cops.Contour, pair) -> float:
    """Where the grasp line crosses the major axis (y = 0), m."""
    p, q = c.points[pair[0]], c.points[pair[1]]
    return float(p[0] - p[1] * (q[0] - p[0]) / (q[1] - p[1]))


@pytest.mark.parametrize("source", ["json", "obj"])
def test_experiment_2_optimum_moves_toward_the_barycenter(tmp_path: Path, source: str) -> None:
    # Seed 001 Experiment 2: 10 x 5 cm ellipses of 89 g, minor axis along the NGA, the barycenter
    # moved along the major axis by up to 2 cm.
    if source == "json":
        t = 2 * np.pi * np.arange(720) / 720
        path = write_contour(tmp_path / "ellipse.json", np.c_[0.05 * np.cos(t), 0.025 * np.sin(t)], height=0.01)
    else:
        path = OBJECTS / "cops_ellipse.obj"
    c = load_contour(path, points=360)
    assert np.abs(c.barycenter).max() < 1e-9

    def optimum(shift: float, rules: tuple[str, ...]) -> float:
        options = CopsOptions(nga_deg=90.0, mass=0.089, barycenter=(shift, 0.0), rules=rules, start=(0.36, 0.0))
        return crossing(c, penalty_map(c, options).best(1)[0])

    for rules in [("gamma", "alpha", "tau"), ref.ALL_RULES]:
        x0 = optimum(0.0, rules)
        if "lambda" not in rules:
            assert abs(x0) < 1e-9  # the neutral object: grasped across the minor axis
        moves = {k: optimum(k, rules) - x0 for k in (-0.02, -0.01, 0.01, 0.02)}
        for k, dx in moves.items():
            # toward the barycenter, a meaningful part of the way but not all of it (gamma resists;
            # about a quarter of the shift here). The OBJ is a 64-gon: its smooth-shaded normals
            # make it behave as the ellipse.
            assert 0.1 < dx / k < 0.9, (rules, k, dx)
        assert moves[-0.02] < moves[-0.01] < 0 < moves[0.01] < moves[0.02]
    # Without tau the barycenter does not matter.
    without = {k: optimum(k, ("gamma", "alpha")) for k in (0.0, 0.02)}
    assert without[0.0] == without[0.02]


# ---- seed 001 Experiment 1: a square rotated away from the NGA -------------------------------


def square_with_side_normals(edge: float, theta: float, per_side: int) -> tuple[np.ndarray, np.ndarray]:
    """Points along the four sides (not at the corners) of a square turned by `theta`, each with
    its side's inward normal: the seed's block, whose gamma is set by the side a digit touches."""
    h = edge / 2
    s = (np.arange(per_side) + 0.5) / per_side * edge - h
    sides = [
        (np.c_[s, -h + 0 * s], (0, 1)),
        (np.c_[h + 0 * s, s], (-1, 0)),
        (np.c_[-s, h + 0 * s], (0, -1)),
        (np.c_[-h + 0 * s, -s], (1, 0)),
    ]
    points = np.vstack([p for p, _ in sides])
    normals = np.vstack([np.tile(nrm, (per_side, 1)) for _, nrm in sides]).astype(float)
    r = rotation(theta)
    return points @ r.T, normals @ r.T


def predicted_following(rotation_rad: float) -> float:
    """Seed 001 eqs. (2), (3): a grasp across two parallel sides turned by r from the NGA, with the
    axis at a from the NGA, has gamma = 2 |r - a|; the a minimising f_gamma + f_alpha."""
    from scipy.optimize import minimize_scalar

    w, b = (0.78, 1.9) if rotation_rad > 0 else (1.77, 1.76)
    res = minimize_scalar(
        lambda a: (2 * (rotation_rad - a)) ** 2 + w * abs(a) ** b,
        bounds=sorted((0.0, rotation_rad)),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return float(res.x)


def test_square_rotated_away_from_the_nga_is_followed_part_of_the_way(tmp_path: Path) -> None:
    nga = 90.0
    followed = {}
    for degrees in (-30, -20, -10, 10, 20, 30):
        r = math.radians(degrees)
        p, n = square_with_side_normals(0.05, r, 100)
        c = load_contour(write_contour(tmp_path / f"square{degrees}.json", p, n), points=0)
        result = penalty_map(c, CopsOptions(nga_deg=nga, mass=0.05, rules=("gamma", "alpha", "tau")))
        a = axis_angle(c, result.best(1)[0]) - math.radians(nga)
        followed[degrees] = a
        assert 0.1 < a / r < 0.95, (degrees, math.degrees(a))
        # where the seed's penalties put it, to the grasp axes' resolution (about 0.6 degrees)
        assert abs(a - predicted_following(r)) < math.radians(1.0), (degrees, math.degrees(a))
    # Following grows with the rotation, and goes further counter-clockwise (the cheaper branch).
    assert 0 < followed[10] < followed[20] < followed[30]
    assert 0 > followed[-10] > followed[-20] > followed[-30]
    for d in (10, 20, 30):
        assert followed[d] / math.radians(d) > followed[-d] / math.radians(-d)


def test_square_with_computed_normals_is_followed_part_of_the_way(tmp_path: Path) -> None:
    # With a corner's bisector as its normal, corner-to-corner diagonals would be perfect pinches
    # and win from 20 degrees clockwise / 30 degrees counter-clockwise on.
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * 0.025
    for degrees in (-20, 30):
        r = math.radians(degrees)
        c = load_contour(write_contour(tmp_path / "square.json", corners @ rotation(r).T), points=400)
        result = penalty_map(c, CopsOptions(nga_deg=90.0, mass=0.05, rules=("gamma", "alpha", "tau")))
        a = axis_angle(c, result.best(1)[0]) - math.pi / 2
        assert 0 < a / r < 1, (degrees, math.degrees(a))


# ---- contour input --------------------------------------------------------------------------


def test_csv_and_json_contours_are_the_same(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 21)
    p = star(rng, 50)
    (tmp_path / "c.csv").write_text("x,y\n# a star\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in p))
    write_contour(tmp_path / "c.json", p)
    for points in (0, 100):
        a = load_contour(tmp_path / "c.csv", points=points)
        b = load_contour(tmp_path / "c.json", points=points)
        for field in ("points", "normals", "barycenter"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), field
        assert a.area == b.area and a.perimeter == b.perimeter
        assert np.array_equal(penalty_map(a).map, penalty_map(b).map)


def test_points_0_keeps_the_points_and_area_barycenter_are_the_shoelace(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 22)
    p = star(rng, 73)
    area, centroid = ref.shoelace(p)
    for points in (0, 200):
        c = load_contour(write_contour(tmp_path / "c.json", p), points=points)
        if points == 0:
            assert np.array_equal(c.points, p)
        assert len(c.points) == (points or len(p))
        assert c.area == pytest.approx(area, rel=1e-12)
        np.testing.assert_allclose(c.barycenter, centroid, rtol=0, atol=1e-12 * np.abs(p).max())
    # A closing point repeating the first is the same polygon.
    closed = load_contour(write_contour(tmp_path / "closed.json", np.vstack([p, p[:1]])), points=0)
    assert np.array_equal(closed.points, p)
    # The default mass: density x area x height (the file's height, else 1 cm).
    c = load_contour(write_contour(tmp_path / "h.json", p, height=0.02), points=0)
    assert c.height == 0.02
    assert penalty_map(c, CopsOptions(density=1380.0)).mass == pytest.approx(1380.0 * area * 0.02, rel=1e-12)
    c = load_contour(write_contour(tmp_path / "m.json", p, mass=0.089), points=0)
    assert penalty_map(c).mass == 0.089
    assert penalty_map(c, CopsOptions(mass=0.5)).mass == 0.5


def test_resampling_spaces_n_points_evenly_by_arc_length(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 23)
    p = star(rng, 37)
    perimeter = float(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1).sum())
    for n in (3, 50, 360, 1001):
        c = load_contour(write_contour(tmp_path / "c.json", p), points=n)
        assert c.points.shape == (n, 2) and c.normals.shape == (n, 2)
        assert np.array_equal(c.points[0], p[0])  # from the first point (the origin O)
        s = ref.arc_position(p, c.points)
        np.testing.assert_allclose(s, perimeter * np.arange(n) / n, rtol=0, atol=1e-12 * perimeter)
    # The default is 360 points.
    assert len(load_contour(write_contour(tmp_path / "c.json", p)).points) == 360


def test_inward_normals_point_inside(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 24)
    for k in range(4):
        p = star(rng, 60)
        for points in (0, 300):
            c = load_contour(write_contour(tmp_path / "c.json", p), points=points)
            np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0, rtol=1e-14)
            step = 1e-3 * c.perimeter / len(c.points)
            assert ref.inside(p, c.points + step * c.normals).all(), k
            assert not ref.inside(p, c.points - step * c.normals).any(), k
    # On an ellipse they are close to the true inward normal (within the sampling step's angle).
    t = 2 * np.pi * np.arange(400) / 400
    c = load_contour(write_contour(tmp_path / "e.json", np.c_[0.05 * np.cos(t), 0.025 * np.sin(t)]), points=0)
    true = -np.c_[np.cos(t) / 0.05, np.sin(t) / 0.025]
    true /= np.linalg.norm(true, axis=1)[:, None]
    assert np.arccos(np.clip((c.normals * true).sum(axis=1), -1, 1)).max() < 2 * np.pi / 400
    # From a mesh too.
    c = load_contour(OBJECTS / "cops_ellipse.obj", points=200)
    assert ref.inside(c.points, c.points + 1e-5 * c.normals).all()
    assert c.area == pytest.approx(32 * 0.05 * 0.025 * math.sin(2 * math.pi / 64), rel=1e-4)  # the 64-gon


def test_inward_normals_point_inside_at_sharp_unevenly_spaced_vertices(tmp_path: Path) -> None:
    # a central difference p[k+1] - p[k-1] points out of this triangle at two of its vertices
    p = np.array([[0.0, 0.0], [0.1, 0.0], [0.005, 0.01]])  # a thin triangle, 10 x 1 cm
    c = load_contour(write_contour(tmp_path / "thin.json", p), points=0)
    assert ref.inside(p, c.points + 1e-5 * c.normals).all(), c.normals


def test_clockwise_contours_are_reversed_with_a_warning(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 25)
    p = star(rng, 40)
    cw = np.vstack([p[:1], p[1:][::-1]])  # the same polygon clockwise, same first point
    a = load_contour(write_contour(tmp_path / "ccw.json", p), points=0)
    b = load_contour(write_contour(tmp_path / "cw.json", cw), points=0)
    assert a.warnings == ()
    assert any("clockwise" in w for w in b.warnings)
    assert np.array_equal(a.points, b.points) and np.allclose(a.normals, b.normals, rtol=0, atol=1e-15)
    assert b.area == pytest.approx(a.area, rel=1e-12) and b.area > 0
    # The command line says so on stderr and still answers on stdout.
    result = run_cli("cops", str(tmp_path / "cw.json"), "--json", "--top", "1")
    assert result.code == 0, result.stderr
    assert "warning" in result.stderr and "clockwise" in result.stderr and "cw.json" in result.stderr
    assert json.loads(result.stdout)["grasps"]
    assert run_cli("cops", str(tmp_path / "cw.json"), "--json", "-qq").stderr == ""


def test_units_scale_a_contour_file(tmp_path: Path) -> None:
    rng = np.random.default_rng(RNG_SEED + 26)
    p = star(rng, 50)
    metres = load_contour(write_contour(tmp_path / "m.json", p), points=0)
    for unit, scale in (("mm", 1e3), ("cm", 1e2)):
        c = load_contour(write_contour(tmp_path / f"{unit}.json", p * scale), points=0, units=unit)
        np.testing.assert_allclose(c.points, p, rtol=1e-12, atol=1e-15)
        assert c.area == pytest.approx(metres.area, rel=1e-12)
        np.testing.assert_allclose(c.barycenter, metres.barycenter, rtol=1e-9, atol=1e-15)


def test_units_scale_the_file_height_not_the_default(tmp_path: Path) -> None:
    # the default height is 0.01 m whatever the file's units; a file's own height is in its units
    p = circle(60, radius=25.0)
    c = load_contour(write_contour(tmp_path / "mm.json", p), points=0, units="mm")
    assert c.height == pytest.approx(0.01)
    assert penalty_map(c).mass == pytest.approx(1000.0 * c.area * 0.01, rel=1e-12)
    c = load_contour(write_contour(tmp_path / "mmh.json", p, height=15.0), points=0, units="mm")
    assert c.height == pytest.approx(0.015)


MID_VERTICES_BOX = """v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 0.5\nv 1 0 0.5\nv 1 1 0.5\nv 0 1 0.5
v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 4 3 2\nf 9 10 11 12\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8
f 5 6 10 9\nf 6 7 11 10\nf 7 8 12 11\nf 8 5 9 12\n"""  # a closed 1 m cube with a ring of vertices at mid-height


def test_mesh_cut_through_vertices(tmp_path: Path) -> None:
    # the cut meets each mid-height vertex from two triangles: no repeated points, no error
    path = tmp_path / "mid.obj"
    path.write_text(MID_VERTICES_BOX)
    c = load_contour(path, points=40)
    assert c.area == pytest.approx(1.0, rel=1e-9)


def test_api_rejects_bad_options(tmp_path: Path) -> None:
    c = load_contour(write_contour(tmp_path / "c.json", circle(30)), points=0)
    for options in (
        CopsOptions(mass=-1.0),
        CopsOptions(rules=("gamma", "torque")),
        CopsOptions(weights={"gama": 1.0}),
        CopsOptions(nga_deg=math.nan),
        CopsOptions(density=0.0),
        CopsOptions(exponents={"tau": 0.0}),
        CopsOptions(weights={"tau": -1.0}),
    ):
        with pytest.raises(InputError):
            penalty_map(c, options)
    with pytest.raises(InputError):
        load_contour(tmp_path / "c.json", points=-1)


# ---- bad input: one line, exit 2 -----------------------------------------------------------

OPEN_BOX = """v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1
f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\n"""  # the x = 1 side is missing

BAD_FILES: list[tuple[str, str, str]] = [
    ("eight.json", '{"points": [[0, 0], [1, 1], [1, 0], [0, 1]]}', "crosses itself"),
    ("eight.csv", "0,0\n2,2\n2,0\n1,1.5\n0,2\n", "crosses itself"),
    ("two.json", '{"points": [[0, 0], [1, 0]]}', "at least 3 points"),
    ("line.json", '{"points": [[0, 0], [1, 0], [2, 0]]}', "contour"),
    ("nan.json", '{"points": [[0, 0], [1, 0], [NaN, 1]]}', "NaN"),
    ("nan.csv", "0,0\n1,0\nnan,1\n", "NaN"),
    ("malformed.json", '{"points": [[0, 0], [1, 0],', "not valid JSON"),
    ("nopoints.json", '{"vertices": [[0, 0], [1, 0], [0, 1]]}', "'points'"),
    ("list.json", "[[0, 0], [1, 0], [0, 1]]", "'points'"),
    ("ragged.json", '{"points": [[0, 0], [1], [0, 1]]}', "points"),
    ("malformed.csv", "0,0\n1,0\nfoo,bar\n0,1\n", "line 3"),
    ("short.csv", "0,0\n1,0\n1\n0,1\n", "line 3"),
    ("empty.json", "", "not valid JSON"),
    ("empty.csv", "", "points"),
    ("outward.json", '{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[0, -1], [1, 1], [-1, 0]]}', "normal"),
    ("fewnormals.json", '{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[0, 1], [-1, 1]]}', "normals"),
    ("open.obj", OPEN_BOX, "open"),
]


def assert_one_line_error(result, *names: str) -> None:
    assert result.code == 2, (result.code, result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("graspy: error: "), lines[0]
    for name in names:
        assert name in lines[0], (name, lines[0])
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr


@pytest.mark.parametrize(("name", "content", "expected"), BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_bad_contour_files(tmp_path: Path, name: str, content: str, expected: str) -> None:
    path = tmp_path / name
    path.write_text(content)
    args = ["--points", "0"] if "normals" in content else []
    assert_one_line_error(run_cli("cops", str(path), *args), name, expected)


def test_missing_file_and_given_normals_with_resampling(tmp_path: Path) -> None:
    assert_one_line_error(run_cli("cops", str(tmp_path / "missing.json")), "missing.json", "no such file")
    path = write_contour(tmp_path / "n.json", circle(20), -circle(20))
    assert_one_line_error(run_cli("cops", str(path), "--points", "100"), "n.json", "--points 0")


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--mass", "-1"], "mass"),
        (["--rules", "gamma,torque"], "torque"),
        (["--weight", "gamma"], "--weight"),
        (["--weight", "gamma=abc"], "--weight"),
        (["--weight", "omega=2"], "omega"),
        (["--exponent", "tau=-1"], "exponent"),
        (["--points", "2"], "3 points"),
        (["--start", "1"], "--start"),
        (["--nga", "nan"], "--nga"),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_bad_options(tmp_path: Path, args: list[str], expected: str) -> None:
    path = write_contour(tmp_path / "c.json", circle(30))
    assert_one_line_error(run_cli("cops", str(path), *args), expected)


# ---- the command line -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def ellipse_run(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """One `graspy cops` run on the ellipse mesh: its JSON document and its --npy map."""
    out = tmp_path_factory.mktemp("cops")
    npy = out / "map.npy"
    result = run_cli("cops", str(OBJECTS / "cops_ellipse.obj"), "--points", "240", "--nga", "80", "--top", "6", "--json", "--npy", str(npy))
    assert result.code == 0, result.stderr
    assert result.stderr == ""
    doc_path = out / "grasps.json"
    doc_path.write_text(result.stdout)
    return {"doc": json.loads(result.stdout), "text": result.stdout, "map": np.load(npy), "path": doc_path}


def test_cli_npy_is_the_api_map(ellipse_run: dict) -> None:
    c = load_contour(OBJECTS / "cops_ellipse.obj", points=240)
    result = penalty_map(c, CopsOptions(nga_deg=80.0))
    assert np.array_equal(ellipse_run["map"], result.map)
    assert_maps_equal(ellipse_run["map"], reference_map(result))


def test_cli_json_is_a_grasps_document_with_local_minima(ellipse_run: dict) -> None:
    doc, m = ellipse_run["doc"], ellipse_run["map"]
    jsonschema.validate(doc, SCHEMA)
    grasps = doc["grasps"]
    assert len(grasps) == 6
    pairs = [(g["cops"]["thumb_index"], g["cops"]["finger_index"]) for g in grasps]
    penalties = [g["cops"]["penalty"] for g in grasps]
    assert penalties == sorted(penalties)
    assert pairs[0] == argmin(m)
    assert all(ref.is_local_minimum(m, i, j) for i, j in pairs)
    # the next ones at least 5 % of the perimeter (12 of 240 points) from a better one
    assert pairs == ref.separated_minima(m, 6, 12)
    c = load_contour(OBJECTS / "cops_ellipse.obj", points=240)
    for g, (i, j) in zip(grasps, pairs):
        assert g["cops"]["penalty"] == pytest.approx(m[i, j], rel=1e-12)
        assert g["cops"]["quality_index"] == pytest.approx(ref.quality_index(m, i, j), rel=1e-12)
        # two contacts at mid-height, thumb first, with inward normals
        contacts, normals = np.array(g["contacts"]), np.array(g["normals"])
        np.testing.assert_allclose(contacts[:, :2], c.points[[i, j]], atol=1e-15)
        np.testing.assert_allclose(contacts[:, 2], 0.005, atol=1e-15)
        np.testing.assert_allclose(normals[:, :2], c.normals[[i, j]], atol=1e-15)
        assert np.all(normals[:, 2] == 0)
    assert grasps[0]["cops"]["quality_index"] == 100.0
    # `--top 1` lists the first of the same minima.
    one = run_cli("cops", str(OBJECTS / "cops_ellipse.obj"), "--points", "240", "--nga", "80", "--top", "1", "--json")
    assert [(g["cops"]["thumb_index"], g["cops"]["finger_index"]) for g in json.loads(one.stdout)["grasps"]] == pairs[:1]


def test_cli_json_pipes_into_graspy_score(ellipse_run: dict) -> None:
    result = run_cli("score", "-", "--json", stdin=ellipse_run["text"])
    assert result.code == 0, result.stderr
    scored = json.loads(result.stdout)
    assert len(scored["grasps"]) == 6
    for a, b in zip(scored["grasps"], ellipse_run["doc"]["grasps"]):
        np.testing.assert_allclose(a["contacts"], b["contacts"], rtol=0, atol=0)
        assert "scores" in a


def test_cli_observed_quality_index(ellipse_run: dict, tmp_path: Path) -> None:
    m = ellipse_run["map"]
    npy = tmp_path / "again.npy"
    result = run_cli(
        "cops",
        str(OBJECTS / "cops_ellipse.obj"),
        "--points",
        "240",
        "--nga",
        "80",
        "--top",
        "2",
        "--observed",
        str(ellipse_run["path"]),
        "--json",
        "--npy",
        str(npy),
    )
    assert result.code == 0, result.stderr
    assert np.array_equal(np.load(npy), m)
    observed = json.loads(result.stdout)["observed"]
    rows = observed["grasps"]
    assert len(rows) == 6
    for row, g in zip(rows, ellipse_run["doc"]["grasps"]):
        # each observed contact snaps back onto its own contour point
        assert (row["thumb_index"], row["finger_index"]) == (g["cops"]["thumb_index"], g["cops"]["finger_index"])
        assert row["snap_distance"] < 1e-12
        assert row["quality_index"] == pytest.approx(ref.quality_index(m, row["thumb_index"], row["finger_index"]), rel=1e-12)
    assert rows[0]["quality_index"] > 99.99
    assert observed["mean_quality_index"] == pytest.approx(np.mean([r["quality_index"] for r in rows]), rel=1e-12)
    # An observed grasp off the contour snaps to the nearest points; a one-contact grasp is an error.
    bad = tmp_path / "one.json"
    doc = json.loads(ellipse_run["text"])
    doc["grasps"] = [{**doc["grasps"][0], "contacts": doc["grasps"][0]["contacts"][:1], "normals": doc["grasps"][0]["normals"][:1]}]
    bad.write_text(json.dumps(doc))
    assert_one_line_error(run_cli("cops", str(OBJECTS / "cops_ellipse.obj"), "--observed", str(bad)), "one.json")


def test_cli_table_and_options(tmp_path: Path) -> None:
    path = write_contour(
        tmp_path / "e.json",
        np.c_[
            0.05 * np.cos(np.linspace(0, 2 * np.pi, 100, endpoint=False)), 0.025 * np.sin(np.linspace(0, 2 * np.pi, 100, endpoint=False))
        ],
    )
    npy = tmp_path / "m.npy"
    result = run_cli(
        "cops",
        str(path),
        "--points",
        "0",
        "--rules",
        "gamma,tau",
        "--weight",
        "tau=100,gamma=2",
        "--exponent",
        "gamma=3",
        "--mass",
        "0.2",
        "--barycenter",
        "0.01,0",
        "--start",
        "0.1,0.2",
        "--nga",
        "30",
        "--symmetric-nga",
        "--top",
        "3",
        "--npy",
        str(npy),
    )
    assert result.code == 0, result.stderr
    assert "penalty" in result.stdout and result.stderr == ""
    c = load_contour(path, points=0)
    laws = ref.laws_with({"tau": 100, "gamma": 2}, {"gamma": 3})
    want = ref.penalty_map(c.points, c.normals, math.radians(30), 0.2, [0.01, 0], [0.1, 0.2], laws, ("gamma", "tau"))
    assert_maps_equal(np.load(npy), want)
