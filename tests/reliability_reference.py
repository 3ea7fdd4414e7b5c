"""A plain numpy implementation of seed 002 (Morales et al., "Using experience for assessing grasp
reliability"): the descriptors and nine features of a three-finger planar grasp (sections
2.1-2.2) and the distance-weighted KNN reliability rule with its risk and validation (sections
4.1-4.3), as the oracle for graspy's Rust core (rust/graspy-core/src/reliability).

Written from the seed's text and the conventions graspy documents where the seed only draws
(the module doc of features.rs and graspy.hands.PlanarHand), not from the Rust code:

- Hand frame: x across the two spreading fingers, y the closing direction from the thumb
  towards them. Finger 1 is based at ``finger_base`` (x > 0) and pushes along
  (-sin theta, -cos theta), finger 2 is its mirror image, pushing along (sin theta, -cos theta),
  and the thumb, based at ``thumb_base``, pushes along +y. A pose (x, y, angle, spread) turns
  the hand frame by ``angle`` counter-clockwise and puts its origin at (x, y).
- A fingertip at extension e sits at base - e F. A finger closes along F from e =
  max_extension down to min_extension; its contact is the first contour point it meets (the
  largest e on the stroke). The pose is no grasp if the spread is outside [0, spread_max]
  (status 4), a fingertip starts inside the object (1) or closes on nothing (2) (fingers
  checked in the order 1, 2, thumb), or the three contacts are collinear (3: triangle area at
  most 1e-12 of the object's).
- N_i: the inward unit normal of the chord between the contour points region_length / 2 before
  and after the contact along the contour; delta_i the angle between F_i and N_i.
- A force focus: the point minimising the summed squared distances to the three lines (each
  contact along its direction), with a vanishing Tikhonov term (1e-9 of the normal matrix's
  trace) toward the contacts' centroid, which picks the point of the least-squares family
  nearest the centroid when the lines are parallel (spread 0).
- M_L, m_L: the contour's extents along the principal axes of its second moment of area.
- rho_i: the contour's turning angle at each point (positive where it turns clockwise: a
  concavity of a counter-clockwise contour), summed with weights (1 - |j| / k) over the points
  j = -k..k steps from the contour point nearest the contact (by arc length), k =
  round(lambda / (perimeter / points)), at least 1; each rho_i is capped at psi (the most
  concave curvature allowed) in q9.
- Classes are indexed best first: 0 = A ... 4 = E. Table 2 is printed with rows (predicted) and
  columns (real) in the order E D C B A; :data:`TABLES` holds it as printed.
- The risk of predicting w is R(w) = sum over the real class v of P(v) E(w, v) (the seed prints
  P(w-bar), a typo: it would make R independent of the posterior's shape). Ties of the most
  probable and the least-risk class go to the less reliable class.

Everything is vectorised over poses and loops over nothing but chunks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

CLASSES = "ABCDE"

#: Seed 002 Table 2 exactly as printed: rows = predicted, columns = real, both E D C B A.
TABLES = {
    "2a": [
        [0.0, 0.5, 1.0, 1.0, 1.0],
        [1.0, 0.0, 0.5, 1.0, 1.0],
        [1.0, 1.0, 0.0, 0.5, 1.0],
        [1.0, 1.0, 1.0, 0.0, 0.5],
        [1.0, 1.0, 1.0, 1.0, 0.0],
    ],
    "2b": [
        [0.0, 0.0, 1.0, 1.0, 1.0],
        [0.0, 0.0, 1.0, 1.0, 1.0],
        [1.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0],
    ],
    "2c": [
        [0.00, 0.00, 0.25, 0.50, 0.75],
        [0.25, 0.00, 0.00, 0.25, 0.50],
        [0.50, 0.25, 0.00, 0.00, 0.25],
        [0.75, 0.50, 0.25, 0.00, 0.00],
        [1.00, 0.75, 0.50, 0.25, 0.00],
    ],
}


def table_abcde(name: str) -> np.ndarray:
    """Table `name` as E[predicted, real] with classes in the order A..E (reversing both axes
    of the printed E..A table)."""
    return np.asarray(TABLES[name], dtype=float)[::-1, ::-1].copy()


# ---- geometry helpers ----------------------------------------------------------------------


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _rot(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate 2-vectors v (..., 2) by angle (broadcast against v's leading axes)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unsigned angle between 2-vectors, in [0, pi]."""
    return np.arctan2(np.abs(_cross(u, v)), _dot(u, v))


@dataclass
class Outline:
    points: np.ndarray
    arc: np.ndarray
    perimeter: float
    area: float
    centroid: np.ndarray
    major_length: float
    minor_length: float
    turning: np.ndarray


def outline(points: Any) -> Outline:
    """Area, centroid (uniform lamina), principal extents and concave-positive turning of a
    counter-clockwise simple polygon."""
    p = np.asarray(points, dtype=float)
    nxt = np.roll(p, -1, axis=0)
    edges = nxt - p
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    arc = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    # Shoelace about the mean point (numerically kinder than the origin).
    o = p.mean(axis=0)
    a, b = p - o, nxt - o
    w = _cross(a, b)
    area = 0.5 * w.sum()
    centroid = o + ((a + b) * w[:, None]).sum(axis=0) / (6.0 * area)
    # Second moments of area about the centroid (Green's theorem on each edge).
    a, b = p - centroid, nxt - centroid
    w = _cross(a, b)
    sxx = (w * (a[:, 0] ** 2 + a[:, 0] * b[:, 0] + b[:, 0] ** 2)).sum() / 12.0
    syy = (w * (a[:, 1] ** 2 + a[:, 1] * b[:, 1] + b[:, 1] ** 2)).sum() / 12.0
    sxy = (w * (a[:, 0] * b[:, 1] + 2 * a[:, 0] * a[:, 1] + 2 * b[:, 0] * b[:, 1] + b[:, 0] * a[:, 1])).sum() / 24.0
    _, vectors = np.linalg.eigh(np.array([[sxx, sxy], [sxy, syy]]))
    major, minor = vectors[:, 1], vectors[:, 0]
    rel = p - centroid
    major_length = float(np.ptp(rel @ major))
    minor_length = float(np.ptp(rel @ minor))
    # Turning at point i: the heading change from edge i-1 to edge i, wrapped to (-pi, pi];
    # a left turn of a counter-clockwise contour is convex, so the sign is flipped.
    heading = np.arctan2(edges[:, 1], edges[:, 0])
    change = heading - np.roll(heading, 1)
    change = (change + math.pi) % (2 * math.pi) - math.pi
    turning = -change
    return Outline(p, arc, float(lengths.sum()), float(abs(area)), centroid, major_length, minor_length, turning)


def _point_at(o: Outline, s: np.ndarray) -> np.ndarray:
    """Points at contour lengths s from point 0, wrapping."""
    s = np.mod(s, o.perimeter)
    n = len(o.points)
    i = np.clip(np.searchsorted(o.arc, s, side="right") - 1, 0, n - 1)
    a = o.points[i]
    b = o.points[(i + 1) % n]
    seg = b - a
    length = np.hypot(seg[..., 0], seg[..., 1])
    t = np.where(length > 0, (s - o.arc[i]) / np.where(length > 0, length, 1.0), 0.0)
    return a + seg * np.clip(t, 0.0, 1.0)[..., None]


def _inside(o: Outline, q: np.ndarray) -> np.ndarray:
    """Even-odd rule: is each point q (K, 2) inside the polygon?"""
    a = o.points[None, :, :]
    b = np.roll(o.points, -1, axis=0)[None, :, :]
    x, y = q[:, None, 0], q[:, None, 1]
    straddles = (a[..., 1] > y) != (b[..., 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[..., 0] + (y - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    hits = straddles & (x < x_cross)
    return np.asarray(hits.sum(axis=1) % 2 == 1)


def finger_lines(hand: Any, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bases and unit force directions (M, 3, 2) in the object's plane: finger 1, 2, thumb."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    theta = poses[:, 3]
    fx, fy = hand.finger_base
    local_base = np.array([[fx, fy], [-fx, fy], list(hand.thumb_base)], dtype=float)
    s, c = np.sin(theta), np.cos(theta)
    local_force = np.stack([np.stack([-s, -c], -1), np.stack([s, -c], -1), np.stack([np.zeros_like(s), np.ones_like(s)], -1)], axis=1)
    angle = poses[:, 2][:, None]
    bases = poses[:, None, :2] + _rot(np.broadcast_to(local_base, local_force.shape), angle)
    forces = _rot(local_force, angle)
    return bases, forces


def _first_hits(o: Outline, base: np.ndarray, force: np.ndarray, e_min: float, e_max: float):
    """For lines (K, 2): the largest e in [e_min, e_max] with base - e force on the contour;
    (found, e, point, arc length)."""
    a = o.points[None, :, :]
    edge = (np.roll(o.points, -1, axis=0) - o.points)[None, :, :]
    r = base[:, None, :] - a
    f = force[:, None, :]
    det = _cross(f, edge)
    ok_det = det != 0
    safe = np.where(ok_det, det, 1.0)
    # base - a = e f + t edge
    e = _cross(r, edge) / safe
    t = _cross(f, r) / safe
    valid = ok_det & (t >= 0) & (t <= 1) & (e >= e_min) & (e <= e_max)
    score = np.where(valid, e, -np.inf)
    j = np.argmax(score, axis=1)
    rows = np.arange(len(base))
    found = valid[rows, j]
    e_best = e[rows, j]
    t_best = t[rows, j]
    n = len(o.points)
    pa = o.points[j]
    pb = o.points[(j + 1) % n]
    point = pa + (pb - pa) * t_best[:, None]
    s = o.arc[j] + t_best * np.hypot(*(pb - pa).T)
    return found, e_best, point, s


def _focus(points: np.ndarray, dirs: np.ndarray, anchor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares point of lines (M, 3) through points along unit dirs, with a 1e-9 x trace
    Tikhonov pull toward anchor (M, 2): minimises sum_i |P_i (x - p_i)|^2 + eps |x - anchor|^2
    (P_i = I - d_i d_i^T, the projector across line i).

    Nearly parallel lines make the 2 x 2 normal equations ill-conditioned (condition number up to
    ~1e9 at spread 0), so they are formed and solved in extended precision (np.longdouble) from
    the float64 inputs: the result is then the float64 rounding of the exact solution for these
    inputs. Returns the points and the systems' condition numbers: a float64 implementation, or
    inputs differing by rounding (a normal 1e-16 off), move the point by up to ~1e-16 x the
    condition number, relatively."""
    ld = np.longdouble
    p = points.astype(ld)
    d = dirs.astype(ld)
    c = anchor.astype(ld)
    m11 = 1 - d[..., 0] * d[..., 0]
    m12 = -d[..., 0] * d[..., 1]
    m22 = 1 - d[..., 1] * d[..., 1]
    a11, a12, a22 = m11.sum(axis=1), m12.sum(axis=1), m22.sum(axis=1)
    b1 = (m11 * p[..., 0] + m12 * p[..., 1]).sum(axis=1)
    b2 = (m12 * p[..., 0] + m22 * p[..., 1]).sum(axis=1)
    eps = ld(1e-9) * (a11 + a22)
    a11, a22 = a11 + eps, a22 + eps
    b1, b2 = b1 + eps * c[:, 0], b2 + eps * c[:, 1]
    det = a11 * a22 - a12 * a12
    x = np.stack([(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det], axis=-1).astype(np.float64)
    root = np.sqrt((a11 - a22) ** 2 + 4 * a12 * a12)
    condition = ((a11 + a22 + root) / (a11 + a22 - root)).astype(np.float64)
    return x, condition


FEATURE_COUNT = 9


def evaluate(points: Any, hand: Any, poses: Any, chunk: int = 1024) -> dict[str, np.ndarray]:
    """Descriptors and features of `poses` (M, 4) with the planar `hand` (graspy.hands.PlanarHand)
    on the counter-clockwise contour `points`. Rows without a grasp are NaN; ``status`` 0 for a
    grasp, else 1 starts inside, 2 misses, 3 collinear, 4 bad spread."""
    o = outline(points)
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    parts = [_evaluate_chunk(o, hand, poses[i : i + chunk]) for i in range(0, len(poses), chunk)]
    if not parts:
        parts = [_evaluate_chunk(o, hand, poses)]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def _evaluate_chunk(o: Outline, hand: Any, poses: np.ndarray) -> dict[str, np.ndarray]:
    m = len(poses)
    n = len(o.points)
    bases, forces = finger_lines(hand, poses)
    flat_b, flat_f = bases.reshape(-1, 2), forces.reshape(-1, 2)
    starts = flat_b - hand.max_extension * flat_f
    inside = _inside(o, starts).reshape(m, 3)
    found, e, contact, s = _first_hits(o, flat_b, flat_f, hand.min_extension, hand.max_extension)
    found, e, contact, s = found.reshape(m, 3), e.reshape(m, 3), contact.reshape(m, 3, 2), s.reshape(m, 3)

    # The first failing finger (1, 2, thumb) decides the status.
    status = np.zeros(m, dtype=np.int8)
    decided = np.zeros(m, dtype=bool)
    for f in range(3):
        code = np.where(inside[:, f], 1, np.where(~found[:, f], 2, 0))
        status = np.where(~decided & (code != 0), code, status).astype(np.int8)
        decided |= code != 0
    bad_spread = ~((poses[:, 3] >= 0) & (poses[:, 3] <= hand.spread_max))
    status[bad_spread] = 4

    # Regions and ideal normals.
    half = 0.5 * hand.region_length
    r0 = _point_at(o, s - half)
    r1 = _point_at(o, s + half)
    chord = r1 - r0
    normals = np.stack([-chord[..., 1], chord[..., 0]], axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = normals / np.hypot(normals[..., 0], normals[..., 1])[..., None]
    deviations = _angle(forces, normals)

    # Curvature: weighted turning around the nearest contour point.
    step = o.perimeter / n
    k = max(1, math.floor(hand.positioning_error / step + 0.5))  # round half up, as Rust's round
    along = np.abs(np.mod(o.arc[None, None, :] - s[..., None] + 0.5 * o.perimeter, o.perimeter) - 0.5 * o.perimeter)
    centre = np.argmin(along, axis=-1)
    offsets = np.arange(-k, k + 1)
    weights = 1.0 - np.abs(offsets) / k
    rho = (weights * o.turning[np.mod(centre[..., None] + offsets, n)]).sum(axis=-1)

    # Triangle.
    tri = 0.5 * np.abs(_cross(contact[:, 1] - contact[:, 0], contact[:, 2] - contact[:, 0]))
    ok = status == 0
    degenerate = ok & ~(tri > 1e-12 * o.area)
    status[degenerate] = 3
    ok = status == 0

    centroid3 = contact.mean(axis=1)
    with np.errstate(invalid="ignore"):
        good = np.where(ok)[0]
        real_focus = np.full((m, 2), np.nan)
        ideal_focus = np.full((m, 2), np.nan)
        condition = np.full(m, np.nan)
        if len(good):
            real_focus[good], c_real = _focus(contact[good], forces[good], centroid3[good])
            ideal_focus[good], c_ideal = _focus(contact[good], normals[good], centroid3[good])
            condition[good] = np.maximum(c_real, c_ideal)

    mu, eta, lam, psi = hand.friction, hand.optimal_extension, hand.positioning_error, hand.curvature_threshold
    q = np.full((m, FEATURE_COUNT), np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        q[:, 0] = 4.0 / 3.0 * (deviations**2).sum(axis=1) / math.atan(mu) ** 2
        q[:, 1] = 2.0 * np.hypot(*(real_focus - ideal_focus).T) / (eta * mu)
        e1, e2, e3 = e[:, 0], e[:, 1], e[:, 2]
        q[:, 2] = ((e1 - e2) ** 2 + (e2 - e3) ** 2 + (e3 - e1) ** 2) / eta**2
        theta = poses[:, 3]
        q[:, 3] = np.where(theta > math.pi / 3, (math.pi / 6) / (math.pi / 2 - theta) - 1.0, 0.0)
        q[:, 4] = 4.0 * np.hypot(*(real_focus - o.centroid).T) / (o.major_length + o.minor_length)
        q[:, 5] = np.where(e > eta, ((e - eta) / lam) ** 2, 0.0).sum(axis=1)
        angles = np.stack(
            [
                _angle(contact[:, 1] - contact[:, 0], contact[:, 2] - contact[:, 0]),
                _angle(contact[:, 2] - contact[:, 1], contact[:, 0] - contact[:, 1]),
                _angle(contact[:, 0] - contact[:, 2], contact[:, 1] - contact[:, 2]),
            ],
            axis=1,
        )
        q[:, 6] = 3.0 / (2.0 * math.pi) * np.abs(angles - math.pi / 3).sum(axis=1)
        q[:, 7] = o.area / (4.0 * tri)
        q[:, 8] = 3.0 * psi - np.minimum(rho, psi).sum(axis=1)

    out = {
        "status": status,
        "features": q,
        "contacts": contact,
        "forces": forces,
        "normals": normals,
        "extensions": e,
        "real_focus": real_focus,
        "ideal_focus": ideal_focus,
        "deviations": deviations,
        "curvatures": rho,
        "contact_arc": s,
        "triangle_angles": angles,
        # The larger condition number of the two foci's normal equations (q2 and q5 inherit it).
        "focus_condition": condition,
    }
    for value in out.values():
        if value.dtype.kind == "f":
            value[~ok] = np.nan
    return out


# ---- KNN (section 4) -----------------------------------------------------------------------


def kernel(d: Any, t: float) -> np.ndarray:
    """K(d) = 1 / (1 + d / T)."""
    return 1.0 / (1.0 + np.asarray(d, dtype=float) / t)


def neighbours(
    train: Any, queries: Any, scales: Any, k: int, train_groups: Any = None, query_groups: Any = None, chunk: int = 64, expand: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The k nearest training rows of each query (Euclidean in x / scales), nearest first, ties
    to the lower index; a training row of the query's own group is skipped. Returns (index,
    distance), (m, k), padded with -1 and inf.

    Distances are sqrt(sum (q - x)^2) (exact to rounding); ``expand`` uses |q|^2 + |x|^2 -
    2 q . x instead (one matrix product, much faster, but ~1e-8 relative error on the distance
    from cancellation: for timing, not as the oracle)."""
    x = np.asarray(train, dtype=float) / np.asarray(scales, dtype=float)
    q = np.atleast_2d(np.asarray(queries, dtype=float)) / np.asarray(scales, dtype=float)
    m, n = len(q), len(x)
    kk = min(k, n)
    index = np.full((m, k), -1, dtype=np.int64)
    distance = np.full((m, k), np.inf)
    tg = None if train_groups is None else np.asarray(train_groups)
    qg = None if query_groups is None else np.asarray(query_groups)
    xx = (x * x).sum(axis=1)
    columns = np.arange(n)
    for lo in range(0, m, chunk):
        hi = min(m, lo + chunk)
        if expand:
            qc = q[lo:hi]
            d = np.sqrt(np.maximum((qc * qc).sum(axis=1)[:, None] + xx[None, :] - 2.0 * (qc @ x.T), 0.0))
        else:
            d = np.sqrt(((q[lo:hi, None, :] - x[None, :, :]) ** 2).sum(axis=-1))
        if tg is not None and qg is not None:
            d = np.where(qg[lo:hi, None] == tg[None, :], np.inf, d)
        if kk == 0:
            continue
        part = np.argpartition(d, kk - 1, axis=1)[:, :kk]
        dk = np.take_along_axis(d, part, axis=1)
        order = np.lexsort((part, dk), axis=-1)
        idx = np.take_along_axis(part, order, axis=1)
        dist = np.take_along_axis(dk, order, axis=1)
        # Where more rows tie with the k-th distance than there are slots, argpartition may
        # have kept a higher index: order those queries exactly.
        crowded = (d <= dist[:, -1:]).sum(axis=1) > kk
        for r in np.flatnonzero(crowded):
            exact = np.lexsort((columns, d[r]))[:kk]
            idx[r], dist[r] = exact, d[r, exact]
        idx = np.where(np.isfinite(dist), idx, -1)
        index[lo:hi, :kk] = idx
        distance[lo:hi, :kk] = dist
    return index, distance


def posteriors_from(index: np.ndarray, distance: np.ndarray, labels: Any, k: int, t: float) -> np.ndarray:
    labels = np.asarray(labels)
    m = len(index)
    p = np.zeros((m, 5))
    idx = index[:, :k]
    w = np.where(idx >= 0, kernel(distance[:, :k], t), 0.0)
    for c in range(5):
        p[:, c] = np.where(labels[np.maximum(idx, 0)] == c, w, 0.0).sum(axis=1)
    total = p.sum(axis=1)
    empty = total <= 0
    p[~empty] /= total[~empty, None]
    p[empty] = 0.2
    return p


def posteriors(
    train: Any, labels: Any, queries: Any, k: int, t: float, scales: Any = None, train_groups: Any = None, query_groups: Any = None
) -> np.ndarray:
    """P(class, query) (m, 5) of section 4.1."""
    dim = np.asarray(train).shape[1]
    s = np.ones(dim) if scales is None else scales
    index, distance = neighbours(train, queries, s, k, train_groups, query_groups)
    return posteriors_from(index, distance, labels, k, t)


def risks(p: Any, table: str | np.ndarray) -> np.ndarray:
    """R(w) = sum_v P(v) E(w, v) for every w: (m, 5)."""
    e = table_abcde(table) if isinstance(table, str) else np.asarray(table)
    return np.asarray(np.atleast_2d(p) @ e.T)


def _last_min(values: np.ndarray, tol: float) -> np.ndarray:
    """Index of the minimum of each row, ties (within tol) to the highest index."""
    low = values.min(axis=1, keepdims=True)
    near = values <= low + tol
    return np.asarray(4 - np.argmax(near[:, ::-1], axis=1), dtype=np.uint8)


def most_probable(p: Any) -> np.ndarray:
    return _last_min(-np.atleast_2d(p), 0.0)


def least_risk(p: Any, table: str | np.ndarray) -> np.ndarray:
    return _last_min(risks(p, table), 1e-15)


def mean_error(predicted: Any, real: Any, table: str | np.ndarray) -> float:
    e = table_abcde(table) if isinstance(table, str) else np.asarray(table)
    return float(e[np.asarray(predicted, dtype=int), np.asarray(real, dtype=int)].mean())


def priors(labels: Any) -> np.ndarray:
    return np.bincount(np.asarray(labels, dtype=int), minlength=5) / len(labels)


def error_types(predicted: Any, real: Any) -> np.ndarray:
    """Fraction of predictions with |predicted - real| = 0..4 (Table 5)."""
    diff = np.abs(np.asarray(predicted, dtype=int) - np.asarray(real, dtype=int))
    return np.bincount(diff, minlength=5) / len(diff)


def random_error_types(p: Any) -> np.ndarray:
    """Table 5's "Random": predictions drawn from the priors independently of the real class."""
    p = np.asarray(p, dtype=float)
    joint = np.outer(p, p)
    i, j = np.indices(joint.shape)
    return np.array([joint[np.abs(i - j) == t].sum() for t in range(5)])


def random_confusion(p: Any) -> np.ndarray:
    """Table 6's "Random": P(predicted = row) P(real = column)."""
    p = np.asarray(p, dtype=float)
    return np.outer(p, p)


def random_mean_error(p: Any, table: str) -> float:
    """The expected error of the random predictor under `table`."""
    return float((random_confusion(p) * table_abcde(table)).sum())


def confusion(predicted: Any, real: Any) -> np.ndarray:
    """Fractions of all predictions in [predicted, real] (Table 6)."""
    out = np.zeros((5, 5))
    np.add.at(out, (np.asarray(predicted, dtype=int), np.asarray(real, dtype=int)), 1.0)
    return out / len(np.asarray(predicted))


def leave_one_grasp_out(features: Any, labels: Any, groups: Any, k: int, t: float, scales: Any = None) -> np.ndarray:
    """Section 4.3: every sample predicted from the samples of all other configurations."""
    g = np.asarray(groups)
    return posteriors(features, labels, features, k, t, scales, g, g)


def leave_one_out_choice(features: Any, labels: Any, ks: Any, ts: Any, table: str, scales: Any = None) -> tuple[int, float, float]:
    """Section 4.3's K and T: least mean error of plain leave-one-out (each sample held out
    alone) under `table`, by brute force; ties to the first pair in (K, then T) order."""
    n = len(labels)
    own = np.arange(n)
    best = (int(ks[0]), float(ts[0]), math.inf)
    for k in ks:
        index, distance = neighbours(
            features, features, np.ones(np.asarray(features).shape[1]) if scales is None else scales, int(k), own, own
        )
        for t in ts:
            p = posteriors_from(index, distance, labels, int(k), float(t))
            err = mean_error(least_risk(p, table), labels, table)
            if err < best[2] - 1e-12:
                best = (int(k), float(t), err)
    return best
