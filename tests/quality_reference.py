"""An independent, plain numpy + scipy implementation of the wrench-space metrics, as the oracle
for graspy's Rust quality engine. Written from the definitions (seed 004 section 2.1.2; the
issue's contact model), not from graspy's code."""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def default_tangent(n: np.ndarray) -> np.ndarray:
    """The coordinate axis least aligned with n (first on ties), projected and normalised."""
    axis = int(np.argmin(np.abs(n)))
    e = np.zeros(3)
    e[axis] = 1.0
    u = e - (e @ n) * n
    return u / np.linalg.norm(u)


def pyramid(n: np.ndarray, u: np.ndarray, mu: float, k: int) -> np.ndarray:
    u = u - (u @ n) * n
    u = u / np.linalg.norm(u)
    v = np.cross(n, u)
    t = 2 * np.pi * np.arange(k) / k
    return n[None, :] + mu * (np.cos(t)[:, None] * u[None, :] + np.sin(t)[:, None] * v[None, :])


def wrenches(points, normals, mu, center, radius, k=8, torsion=0.0, tangents=None) -> np.ndarray:
    rows = []
    for i, (p, n) in enumerate(zip(np.asarray(points, float), np.asarray(normals, float))):
        n = n / np.linalg.norm(n)
        u = default_tangent(n) if tangents is None else np.asarray(tangents[i], float)
        m = mu[i] if np.ndim(mu) else mu
        for f in pyramid(n, u, m, k):
            tau = np.cross(p - center, f)
            if torsion > 0:
                for s in (1.0, -1.0):
                    rows.append(np.concatenate([f, (tau + s * torsion * n) / radius]))
            else:
                rows.append(np.concatenate([f, tau / radius]))
    return np.array(rows)


def hull_metrics(w: np.ndarray) -> tuple[bool, float, float]:
    """(force closure, epsilon, volume) with scipy's qhull: FC iff every facet offset < 0,
    epsilon = min(-offset), volume = qhull's."""
    if np.linalg.matrix_rank(w, tol=1e-10 * np.abs(w).max()) < 6:
        return False, 0.0, 0.0
    try:
        hull = ConvexHull(w)
    except QhullError:
        return False, 0.0, 0.0
    offsets = hull.equations[:, -1]
    fc = bool(np.all(offsets < 0))
    return fc, float(-offsets.max()) if fc else 0.0, float(hull.volume)


def epsilon_linf(per_contact: list[np.ndarray]) -> float:
    """L-infinity epsilon from the explicit Minkowski sum of conv({0} u W_c)."""
    sets = [np.vstack([np.zeros((1, 6)), w]) for w in per_contact]
    sums = np.array([np.sum(c, axis=0) for c in itertools.product(*sets)])
    try:
        hull = ConvexHull(sums)
    except QhullError:
        return 0.0
    offsets = hull.equations[:, -1]
    return float(-offsets.max()) if np.all(offsets < -1e-12) else 0.0


def ows_fit(gws: np.ndarray, ows: np.ndarray) -> float:
    """Seed 004's OWS-in-GWS factor from scipy's hull: min over facets of d / h_OWS(n)."""
    hull = ConvexHull(gws)
    n, d = hull.equations[:, :-1], -hull.equations[:, -1]
    if np.any(d <= 0):
        return 0.0
    h = (ows @ n.T).max(axis=0)
    return float(np.min(d[h > 0] / h[h > 0]))


def dexnet_tangent(n_in: np.ndarray) -> np.ndarray:
    """Dex-Net's Contact3D.tangents t1, from its definition: U of the SVD of the 3x1 normal,
    y flipped for a right-handed frame, then the best of 1000 accumulated angles for the x
    component (strict '>' from 0)."""
    u = np.linalg.svd(n_in.reshape(3, 1))[0]
    x, y = u[:, 1], u[:, 2]
    if np.cross(x, y) @ n_in < 0:
        y = -y
    best, best_theta, theta = 0.0, 0.0, 0.0
    for _ in range(1000):
        score = np.cos(theta) * x[0] + np.sin(theta) * y[0]
        if score > best:
            best, best_theta = score, theta
        theta += 2 * np.pi / 1000
    return np.cos(best_theta) * x + np.sin(best_theta) * y
