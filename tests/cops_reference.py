"""A plain numpy implementation of seed 001's contact point selection model (CoPS), as the
oracle for graspy's Rust penalty map. Written from the seed (eqs. 1, 11, 12 and the Results'
quality index) and the definitions of issue 5, not from graspy's code:

- gamma: the angle between the thumb's inward normal and the thumb->index axis plus the angle
  between the index finger's inward normal and the index->thumb axis; f = 1 gamma^2.
- alpha: the signed angle from the natural grasp angle (NGA) to the thumb->index axis, in
  (-pi, pi]; negative (clockwise seen from above) costs 1.77 |alpha|^1.76, positive 0.78 |alpha|^1.9.
- tau: the object's mass times the distance from the barycenter to the grasp line (the whole
  line through both contacts); f = 5.52e3 tau^1.82.
- lambda: the distance from the hand's start point to the midpoint of the two contacts;
  f = 4.87 lambda.

Row i is the thumb's contour point, column j the index finger's; the diagonal is +inf. gamma's
angles come from atan2 of a cross and a dot product (no normal angles, no wrapping), the torque
arm from projecting onto the grasp line, so the reference shares no formula with the core beyond
the definitions.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

#: Seed 001 eqs. (11), (12) and its Data analysis (f_gamma: weight 1, power 2): (weight, exponent).
SEED_LAWS: dict[str, tuple[float, float]] = {
    "gamma": (1.0, 2.0),
    "alpha_cw": (1.77, 1.76),
    "alpha_ccw": (0.78, 1.9),
    "tau": (5.52e3, 1.82),
    "lambda": (4.87, 1.0),
}
ALL_RULES = ("gamma", "alpha", "tau", "lambda")


def laws_with(
    weights: Mapping[str, float] | None = None,
    exponents: Mapping[str, float] | None = None,
    base: Mapping[str, tuple[float, float]] | None = None,
) -> dict[str, tuple[float, float]]:
    """The seed's laws (or `base`) with some weights and exponents replaced."""
    out = dict(base or SEED_LAWS)
    for name, a in (weights or {}).items():
        out[name] = (float(a), out[name][1])
    for name, b in (exponents or {}).items():
        out[name] = (out[name][0], float(b))
    return out


def _law(x: np.ndarray, law: tuple[float, float]) -> np.ndarray:
    a, b = law
    return a * np.abs(x) ** b


def _angle_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unsigned angle in [0, pi] between the 2-vectors u and v (broadcast over leading axes)."""
    cross = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    dot = u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1]
    return np.arctan2(np.abs(cross), dot)


def wrap(x: np.ndarray) -> np.ndarray:
    """x wrapped to (-pi, pi]: minus the multiple of 2 pi that lands it there."""
    return x - 2 * np.pi * np.ceil((x - np.pi) / (2 * np.pi))


def terms_block(
    points: np.ndarray, normals: np.ndarray, rows: np.ndarray, nga: float, mass: float, barycenter: np.ndarray, start: np.ndarray
) -> dict[str, np.ndarray]:
    """gamma, alpha, tau, lambda of every grasp with the thumb at one of `rows` (len(rows), N)."""
    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    thumb = p[rows][:, None, :]  # (R, 1, 2)
    finger = p[None, :, :]  # (1, N, 2)
    axis = finger - thumb  # thumb -> index finger, (R, N, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        gamma = _angle_between(n[rows][:, None, :], axis) + _angle_between(n[None, :, :], -axis)
        # The definition literally: the axis's direction minus the NGA, wrapped. (A signed
        # angle from the NGA's unit vector would put an axis exactly opposite an NGA of 90 deg at
        # -pi + 1e-16, since cos(pi / 2) != 0 in floating point, instead of at +pi.)
        alpha = wrap(np.arctan2(axis[..., 1], axis[..., 0]) - nga)
        length = np.sqrt(axis[..., 0] ** 2 + axis[..., 1] ** 2)
        unit = axis / length[..., None]
        to_bary = np.asarray(barycenter, dtype=float) - thumb
        along = (to_bary * unit).sum(axis=-1)
        perp = to_bary - along[..., None] * unit
        tau = mass * np.sqrt(perp[..., 0] ** 2 + perp[..., 1] ** 2)
        mid = 0.5 * (thumb + finger) - np.asarray(start, dtype=float)
        lam = np.sqrt(mid[..., 0] ** 2 + mid[..., 1] ** 2)
    return {"gamma": gamma, "alpha": alpha, "tau": tau, "lambda": lam}


def penalties_from_terms(
    t: Mapping[str, np.ndarray], laws: Mapping[str, tuple[float, float]], rules: Iterable[str]
) -> dict[str, np.ndarray]:
    """Each switched-on rule's penalty (seed 001 eq. 1's summands)."""
    rules = set(rules)
    out: dict[str, np.ndarray] = {}
    if "gamma" in rules:
        out["gamma"] = _law(t["gamma"], laws["gamma"])
    if "alpha" in rules:
        a = t["alpha"]
        out["alpha"] = np.where(a < 0, _law(a, laws["alpha_cw"]), _law(a, laws["alpha_ccw"]))
    if "tau" in rules:
        out["tau"] = _law(t["tau"], laws["tau"])
    if "lambda" in rules:
        out["lambda"] = _law(t["lambda"], laws["lambda"])
    return out


def penalty_map(
    points: np.ndarray,
    normals: np.ndarray,
    nga: float,
    mass: float,
    barycenter,
    start,
    laws: Mapping[str, tuple[float, float]] | None = None,
    rules: Iterable[str] = ALL_RULES,
    block: int = 128,
) -> np.ndarray:
    """The N x N map p[i, j] (thumb i, index finger j), +inf on the diagonal; computed `block`
    thumb rows at a time so that memory stays a few N x block arrays beside the map."""
    laws = dict(laws or SEED_LAWS)
    rules = tuple(rules)
    p = np.asarray(points, dtype=float)
    count = len(p)
    out = np.empty((count, count))
    for lo in range(0, count, block):
        rows = np.arange(lo, min(lo + block, count))
        t = terms_block(p, normals, rows, nga, mass, np.asarray(barycenter), np.asarray(start))
        total = np.zeros((len(rows), count))
        for value in penalties_from_terms(t, laws, rules).values():
            total += value
        total[np.arange(len(rows)), rows] = np.inf
        out[rows] = total
    return out


def terms(points, normals, pairs, nga, mass, barycenter, start) -> np.ndarray:
    """(k, 4) gamma, alpha, tau, lambda of the grasps `pairs` (k, 2: thumb, finger)."""
    pairs = np.atleast_2d(np.asarray(pairs, dtype=int))
    rows = []
    for i, j in pairs:
        t = terms_block(points, normals, np.array([i]), nga, mass, np.asarray(barycenter), np.asarray(start))
        rows.append([t[k][0, j] for k in ALL_RULES])
    return np.array(rows)


def quality_index(m: np.ndarray, i: int, j: int) -> float:
    """Seed 001's q: the percentage of the other possible grasps (ordered pairs of two different
    points, N (N - 1) of them, less this one) that have a higher penalty than (i, j). A unique
    best grasp has q = 100 ("no other possible grasp has a lower penalty")."""
    count = len(m)
    off = ~np.eye(count, dtype=bool)
    higher = int(np.count_nonzero(m[off] > m[i, j]))
    return 100.0 * higher / (count * (count - 1) - 1)


def is_local_minimum(m: np.ndarray, i: int, j: int) -> bool:
    """Whether p[i, j] is no larger than its 8 neighbours, indices wrapping around the contour."""
    count = len(m)
    v = m[i, j]
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if (di or dj) and m[(i + di) % count, (j + dj) % count] < v:
                return False
    return bool(np.isfinite(v))


def local_minima(m: np.ndarray) -> list[tuple[int, int]]:
    """Every local minimum on the torus (vectorised neighbour comparison), best first."""
    keep = np.isfinite(m)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                keep &= m <= np.roll(np.roll(m, -di, axis=0), -dj, axis=1)
    ii, jj = np.nonzero(keep)
    order = np.argsort(m[ii, jj], kind="stable")
    return [(int(ii[k]), int(jj[k])) for k in order]


def separated_minima(m: np.ndarray, count: int, separation: int) -> list[tuple[int, int]]:
    """The best local minima, best first, leaving out any within `separation` points (around
    the contour, both ways) of a better one kept at both contacts (docs/cops.md, "next local
    minima"); `separation` below 1 counts as 1."""
    count_points = len(m)
    separation = max(1, separation)

    def ring(a: int, b: int) -> int:
        d = abs(a - b) % count_points
        return min(d, count_points - d)

    kept: list[tuple[int, int]] = []
    for i, j in local_minima(m):
        if not any(ring(i, a) <= separation and ring(j, b) <= separation for a, b in kept):
            kept.append((i, j))
        if len(kept) == count:
            break
    return kept


# ---- polygons -------------------------------------------------------------------------------


def shoelace(points: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed area (counter-clockwise positive) and area centroid of a closed polygon."""
    p = np.asarray(points, dtype=float)
    q = np.roll(p, -1, axis=0)
    c = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    area = 0.5 * c.sum()
    cx = ((p[:, 0] + q[:, 0]) * c).sum() / (6 * area)
    cy = ((p[:, 1] + q[:, 1]) * c).sum() / (6 * area)
    return float(area), np.array([cx, cy])


def inside(polygon: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Whether each point lies inside the closed polygon (non-zero winding number)."""
    poly = np.asarray(polygon, dtype=float)
    a = poly[None, :, :]
    b = np.roll(poly, -1, axis=0)[None, :, :]
    q = np.atleast_2d(np.asarray(points, dtype=float))[:, None, :]
    is_left = (b[..., 0] - a[..., 0]) * (q[..., 1] - a[..., 1]) - (q[..., 0] - a[..., 0]) * (b[..., 1] - a[..., 1])
    up = (a[..., 1] <= q[..., 1]) & (b[..., 1] > q[..., 1]) & (is_left > 0)
    down = (a[..., 1] > q[..., 1]) & (b[..., 1] <= q[..., 1]) & (is_left < 0)
    return (up.sum(axis=1) - down.sum(axis=1)) != 0


def arc_position(polygon: np.ndarray, points: np.ndarray, tolerance: float = 1e-12) -> np.ndarray:
    """Contour length from the polygon's first point to each point lying on its boundary."""
    poly = np.asarray(polygon, dtype=float)
    a, b = poly, np.roll(poly, -1, axis=0)
    edge = b - a
    length = np.linalg.norm(edge, axis=1)
    start = np.concatenate([[0.0], np.cumsum(length)[:-1]])
    out = []
    for q in np.atleast_2d(points):
        t = np.clip(((q - a) * edge).sum(axis=1) / length**2, 0.0, 1.0)
        gap = np.linalg.norm(a + t[:, None] * edge - q, axis=1)
        k = int(np.argmin(gap))
        if gap[k] > tolerance * max(1.0, float(length.sum())):
            raise ValueError(f"point {q} is not on the polygon (off by {gap[k]:.3g})")
        out.append(start[k] + t[k] * length[k])
    return np.array(out)
