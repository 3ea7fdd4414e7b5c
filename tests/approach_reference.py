"""Plain numpy / Python implementations of issue 8's reaching models, as oracles for graspy's Rust
core (``rust/graspy-core/src/approach``). Written from the seeds and the issue's definitions:

- seed 003 section 5.1, eqs. (1)-(5): one cubic Bezier B(t, C) = sum_k b_k(t) c_k (eq. 2) fitted
  by least squares (eq. 4) to all waypoints at the cumulative chord-length parameters
  t_i = d_i / d_n, d_i = sum_{j<=i} |P_j - P_{j-1}| (eqs. 1, 3; the seed prints eq. 1 per segment,
  the cumulative reading is the one that runs from 0 to 1: seeds/README.md); the fit is solved
  here as the overdetermined system B C = P with ``numpy.linalg.lstsq`` (B the n x 4 Bernstein
  matrix), not through the normal equations the core uses; the fit with c0, c1 fixed; De
  Casteljau's split; the curve's length by dense sampling; eq. (5)'s duration update
  o_i = o_{i-1} |d_*be(1)| / |d_be(1)|.
- the reachability map (issue 8 item 1 and docs/approach.md's conventions): standard DH joints
  T = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha), as 4x4 matrices; a sample's position is the end
  frame's origin and its direction the end frame's z axis; ``cells``^3 cubes of side 2 h / cells
  whose low corner is (-h, -h, -h), cell (i, j, k) at row (i cells + j) cells + k; directions
  binned to the nearest of ``bins`` Fibonacci-sphere directions (largest dot product, the first
  one on a tie); one bit per bin, 64 bins per uint64 word.
- the joint samples of the core's builder, reproduced: the core draws, per chunk of 16,384
  samples, from rand_pcg's ``Pcg64`` (PCG XSL-RR 128/64, the same generator as numpy's
  ``PCG64``) seeded with rand_core's ``seed_from_u64(seed + chunk * 0x9E3779B97F4A7C15)``, one
  ``u64`` per joint with lower < upper (``random_range(lower..=upper)``: ((u >> 12) 2^-52) (upper -
  lower) + lower); a fixed joint (lower == upper) draws nothing. :class:`RustStream` reproduces
  it in plain Python; :func:`joint_samples` sets numpy's ``PCG64`` to the same state.
- seed 003's A* (issue 8 item 3): 26-neighbour moves through reachable, unblocked cells; each
  cell's direction is its reachable bin nearest the goal direction; a step costs its length plus
  w x the angle between the two cells' directions; the heuristic is the distance to the goal
  cell's centre plus w x the angle from the cell's direction to the goal direction. Here with
  ``heapq``; ``heuristic=False`` gives Dijkstra's algorithm (the true optimum of the same costs).
- seed 000 section 6.2.4.2: alpha = arctan((e3 - e2) / i) (eq. 6.12), z = ((e2 + e3) / 2 - e1) / 2
  (eq. 6.13), thresholds 2 deg and 5 mm; the planar hand of the core's simulator (tactile.rs's
  documented convention: thumb at x = 0 closing along +y, fingers 2 and 3 at x = -i/2, +i/2
  closing along -y, extensions measured outward from the hand's centre line y = 0; a correction
  turns the hand by alpha about its centre, then moves it by z along its new y axis), with the
  finger contacts found by intersecting the finger's line with every polygon edge.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Sequence

import numpy as np

# ---- Bezier (seed 003 eqs. 1-5) ---------------------------------------------------------------


def bernstein(ts: np.ndarray) -> np.ndarray:
    """The n x 4 matrix of eq. (2)'s basis: (1-t)^3, 3 t (1-t)^2, 3 t^2 (1-t), t^3."""
    t = np.asarray(ts, dtype=float)[:, None]
    s = 1.0 - t
    return np.hstack([s**3, 3 * t * s**2, 3 * t**2 * s, t**3])


def chord_parameters(points: np.ndarray) -> np.ndarray:
    """eqs. (1), (3): t_i = d_i / d_n with d_i the path length up to point i."""
    p = np.asarray(points, dtype=float)
    d = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    if d[-1] == 0:
        return np.linspace(0.0, 1.0, len(p))
    return d / d[-1]


def fit_cubic(points: np.ndarray, ts: np.ndarray | None = None) -> np.ndarray:
    """eq. (4)'s minimiser: the least-squares solution of B C = P (lstsq, not the normal
    equations)."""
    p = np.asarray(points, dtype=float)
    t = chord_parameters(p) if ts is None else np.asarray(ts, dtype=float)
    c, *_ = np.linalg.lstsq(bernstein(t), p, rcond=None)
    return c


def fit_cubic_fixed_start(points: np.ndarray, c0: Sequence[float], c1: Sequence[float], ts: np.ndarray | None = None) -> np.ndarray:
    """eq. (4) with c0 and c1 given: lstsq for c2, c3 of B[:, 2:] X = P - b0 c0 - b1 c1."""
    p = np.asarray(points, dtype=float)
    t = chord_parameters(p) if ts is None else np.asarray(ts, dtype=float)
    b = bernstein(t)
    a0, a1 = np.asarray(c0, dtype=float), np.asarray(c1, dtype=float)
    rhs = p - b[:, :1] * a0 - b[:, 1:2] * a1
    x, *_ = np.linalg.lstsq(b[:, 2:], rhs, rcond=None)
    return np.vstack([a0, a1, x])


def bezier_eval(control: np.ndarray, ts: np.ndarray) -> np.ndarray:
    return bernstein(np.atleast_1d(ts)) @ np.asarray(control, dtype=float)


def bezier_derivative(control: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """B'(t) = 3 sum_k b^2_k(t) (c_{k+1} - c_k), the quadratic Bernstein basis b^2."""
    c = np.asarray(control, dtype=float)
    t = np.atleast_1d(np.asarray(ts, dtype=float))[:, None]
    s = 1.0 - t
    diff = np.diff(c, axis=0)
    return 3 * (s**2 * diff[0] + 2 * t * s * diff[1] + t**2 * diff[2])


def de_casteljau(control: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The curve on [0, t] and on [t, 1] as two cubics (De Casteljau's triangle)."""
    rows = [np.asarray(control, dtype=float)]
    while len(rows[-1]) > 1:
        r = rows[-1]
        rows.append((1 - t) * r[:-1] + t * r[1:])
    left = np.array([r[0] for r in rows])
    right = np.array([r[-1] for r in reversed(rows)])
    return left, right


def arc_length(control: np.ndarray, samples: int = 200_001) -> float:
    """The length of the polyline through `samples` points of the curve at equal t."""
    p = bezier_eval(control, np.linspace(0.0, 1.0, samples))
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def updated_duration(previous: float, old_remaining: np.ndarray, replanned: np.ndarray) -> float:
    """eq. (5): o_i = o_{i-1} L(*be) / L(be)."""
    return previous * arc_length(replanned) / arc_length(old_remaining)


# ---- DH forward kinematics ----------------------------------------------------------------------


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha) as a 4x4 matrix, composed from the four factors."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    rz = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    tz = np.eye(4)
    tz[2, 3] = d
    tx = np.eye(4)
    tx[0, 3] = a
    rx = np.array([[1.0, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
    return rz @ tz @ tx @ rx


def forward(joints: Sequence[dict], q: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """The end frame's origin and z axis for joint angles `q` (the shoulder at the origin)."""
    t = np.eye(4)
    for j, theta in zip(joints, q):
        t = t @ dh_matrix(theta + j.get("offset", 0.0), j["d"], j["a"], j["alpha"])
    return t[:3, 3].copy(), t[:3, 2].copy()


def forward_batch(joints: Sequence[dict], q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`forward` for every row of `q` (m, joints) with numpy's batched matrix products."""
    q = np.asarray(q, dtype=float)
    m = len(q)
    t = np.broadcast_to(np.eye(4), (m, 4, 4)).copy()
    for k, j in enumerate(joints):
        th = q[:, k] + j.get("offset", 0.0)
        ct, st = np.cos(th), np.sin(th)
        ca, sa = math.cos(j["alpha"]), math.sin(j["alpha"])
        link = np.zeros((m, 4, 4))
        link[:, 0, 0], link[:, 0, 1], link[:, 0, 2], link[:, 0, 3] = ct, -st * ca, st * sa, j["a"] * ct
        link[:, 1, 0], link[:, 1, 1], link[:, 1, 2], link[:, 1, 3] = st, ct * ca, -ct * sa, j["a"] * st
        link[:, 2, 1], link[:, 2, 2], link[:, 2, 3] = sa, ca, j["d"]
        link[:, 3, 3] = 1.0
        t = t @ link
    return t[:, :3, 3].copy(), t[:, :3, 2].copy()


# ---- the core's joint samples --------------------------------------------------------------------

MASK64 = (1 << 64) - 1
MASK128 = (1 << 128) - 1
PCG_MULTIPLIER = 0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645
CHUNK = 1 << 14
CHUNK_STRIDE = 0x9E37_79B9_7F4A_7C15


def _pcg32_seed_bytes(state: int, count: int) -> bytes:
    """rand_core's ``seed_from_u64`` filler: PCG32 (XSH RR) outputs, little-endian."""
    out = b""
    while len(out) < count:
        state = (state * 0x5851_F42D_4C95_7F2D + 0xA176_54E4_6FBE_17F3) & MASK64
        xorshifted = (((state >> 18) ^ state) >> 27) & 0xFFFF_FFFF
        rot = state >> 59
        out += (((xorshifted >> rot) | (xorshifted << ((32 - rot) & 31))) & 0xFFFF_FFFF).to_bytes(4, "little")
    return out[:count]


def pcg64_state(seed: int) -> tuple[int, int]:
    """(state, increment) of rand_pcg's Pcg64 after ``seed_from_u64(seed)``: from_seed takes the
    state and the increment (low bit forced to 1) from the 32 seed bytes, adds the increment to
    the state and steps once."""
    raw = _pcg32_seed_bytes(seed & MASK64, 32)
    state = int.from_bytes(raw[:16], "little")
    inc = int.from_bytes(raw[16:], "little") | 1
    state = (state + inc) & MASK128
    state = (state * PCG_MULTIPLIER + inc) & MASK128
    return state, inc


class RustStream:
    """rand_pcg's Pcg64 (PCG XSL-RR 128/64) in plain Python: step, then output."""

    def __init__(self, seed: int) -> None:
        self.state, self.inc = pcg64_state(seed)

    def next_u64(self) -> int:
        self.state = (self.state * PCG_MULTIPLIER + self.inc) & MASK128
        s = self.state
        rot = s >> 122
        x = ((s >> 64) ^ s) & MASK64
        return ((x >> rot) | (x << ((64 - rot) & 63))) & MASK64

    def uniform(self, low: float, high: float) -> float:
        """rand 0.10's ``random_range(low..=high)`` for f64."""
        return ((self.next_u64() >> 12) * 2.0**-52) * (high - low) + low


def chunk_seed(seed: int, chunk: int) -> int:
    return (seed + chunk * CHUNK_STRIDE) & MASK64


def joint_samples_python(joints: Sequence[dict], samples: int, seed: int) -> list[list[float]]:
    """The core's joint configurations, in order, with :class:`RustStream`."""
    out = []
    for c in range(-(-samples // CHUNK)):
        rng = RustStream(chunk_seed(seed, c))
        for _ in range(min(CHUNK, samples - c * CHUNK)):
            out.append([rng.uniform(j["lower"], j["upper"]) if j["upper"] > j["lower"] else j["lower"] for j in joints])
    return out


def joint_samples(joints: Sequence[dict], samples: int, seed: int) -> np.ndarray:
    """The same configurations as :func:`joint_samples_python`, with numpy's PCG64 set to each
    chunk's state (numpy's PCG64 is the same XSL-RR 128/64 generator and multiplier)."""
    free = [k for k, j in enumerate(joints) if j["upper"] > j["lower"]]
    q = np.tile(np.array([float(j["lower"]) for j in joints]), (samples, 1))
    for c in range(-(-samples // CHUNK)):
        count = min(CHUNK, samples - c * CHUNK)
        if not free:
            break
        state, inc = pcg64_state(chunk_seed(seed, c))
        bg = np.random.PCG64()
        bg.state = {"bit_generator": "PCG64", "state": {"state": state, "inc": inc}, "has_uint32": 0, "uinteger": 0}
        raw = bg.random_raw(count * len(free)).reshape(count, len(free))
        v = (raw >> np.uint64(12)).astype(np.float64) * 2.0**-52
        for col, k in enumerate(free):
            lo, hi = float(joints[k]["lower"]), float(joints[k]["upper"])
            q[c * CHUNK : c * CHUNK + count, k] = v[:, col] * (hi - lo) + lo
    return q


# ---- the map ------------------------------------------------------------------------------------


def sphere_bins(count: int) -> np.ndarray:
    """`count` directions of a Fibonacci lattice: z = 1 - 2 (k + 1/2) / count, azimuth k x the
    golden angle pi (3 - sqrt 5)."""
    golden = math.pi * (3.0 - math.sqrt(5.0))
    out = []
    for k in range(count):
        z = 1.0 - 2.0 * (k + 0.5) / count
        r = math.sqrt(max(1.0 - z * z, 0.0))
        out.append([r * math.cos(golden * k), r * math.sin(golden * k), z])
    return np.array(out)


def nearest_bin(bins: np.ndarray, d: Sequence[float]) -> int:
    """The bin of largest dot product with `d`, the first one on a tie."""
    best, value = 0, -math.inf
    for k, b in enumerate(bins):
        v = b[0] * d[0] + b[1] * d[1] + b[2] * d[2]
        if v > value:
            best, value = k, v
    return best


def cell_ijk(p: Sequence[float], cells: int, half: float) -> tuple[int, int, int] | None:
    size = 2.0 * half / cells
    ijk = []
    for x in p:
        f = math.floor((x + half) / size)
        if not 0 <= f < cells:
            return None
        ijk.append(int(f))
    return ijk[0], ijk[1], ijk[2]


def cell_index(ijk: Sequence[int], cells: int) -> int:
    return (ijk[0] * cells + ijk[1]) * cells + ijk[2]


def cell_centre(index: int, cells: int, half: float) -> np.ndarray:
    size = 2.0 * half / cells
    ijk = np.array([index // (cells * cells), (index // cells) % cells, index % cells])
    return -half + (ijk + 0.5) * size


def empty_bits(cells: int, bins: int) -> np.ndarray:
    return np.zeros((cells**3, -(-bins // 64)), dtype=np.uint64)


def set_bit(bits: np.ndarray, cell: int, b: int) -> None:
    bits[cell, b // 64] |= np.uint64(1) << np.uint64(b % 64)


def has_bit(bits: np.ndarray, cell: int, b: int) -> bool:
    return bool((int(bits[cell, b // 64]) >> (b % 64)) & 1)


def build_map(joints: Sequence[dict], cells: int, half: float, bins: int, configurations: Sequence[Sequence[float]]) -> np.ndarray:
    """The map of the given joint configurations, in plain Python: for each, the end frame by
    :func:`forward`, its cell and its nearest bin. Bits (cells^3, words) as the core stores them."""
    directions = sphere_bins(bins)
    bits = empty_bits(cells, bins)
    for q in configurations:
        p, z = forward(joints, q)
        ijk = cell_ijk(p, cells, half)
        if ijk is not None:
            set_bit(bits, cell_index(ijk, cells), nearest_bin(directions, z))
    return bits


def build_map_numpy(joints: Sequence[dict], cells: int, half: float, bins: int, q: np.ndarray, batch: int = 200_000) -> np.ndarray:
    """:func:`build_map` vectorised with numpy (batched 4x4 products, argmax over the bins)."""
    directions = sphere_bins(bins)
    words = -(-bins // 64)
    flat = np.zeros(cells**3 * words, dtype=np.uint64)
    size = 2.0 * half / cells
    for start in range(0, len(q), batch):
        p, z = forward_batch(joints, q[start : start + batch])
        f = np.floor((p + half) / size)
        inside = np.all((f >= 0) & (f < cells), axis=1)
        ijk = f[inside].astype(np.int64)
        cell = (ijk[:, 0] * cells + ijk[:, 1]) * cells + ijk[:, 2]
        b = np.argmax(z[inside] @ directions.T, axis=1)
        word = cell * words + b // 64
        bit = np.left_shift(np.uint64(1), (b % 64).astype(np.uint64))
        np.bitwise_or.at(flat, word, bit)
    return flat.reshape(cells**3, words)


def reachability(bits: np.ndarray, bins: int) -> np.ndarray:
    """The fraction of bins set per cell."""
    counts = np.zeros(len(bits))
    for w in range(bits.shape[1]):
        col = bits[:, w]
        counts += np.array([int(x).bit_count() for x in col])
    return counts / bins


def reachable(
    bits: np.ndarray, bins: np.ndarray, cells: int, half: float, p: Sequence[float], d: Sequence[float], tolerance: float
) -> bool:
    """A set bin within `tolerance` rad of direction `d` in the cell of `p`."""
    ijk = cell_ijk(p, cells, half)
    if ijk is None:
        return False
    cell = cell_index(ijk, cells)
    u = np.asarray(d, dtype=float) / np.linalg.norm(d)
    return any(has_bit(bits, cell, b) and float(bins[b] @ u) >= math.cos(tolerance) for b in range(len(bins)))


# ---- A* ------------------------------------------------------------------------------------------


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.acos(max(-1.0, min(1.0, float(a @ b))))


class Grid:
    """A map's cells for path search: per cell its direction (the set bin nearest the goal
    direction, the last one on a tie, as Rust's ``max_by``) or None when no bin is set, worked out
    the first time a cell is looked at."""

    def __init__(
        self, bits: np.ndarray, bins: np.ndarray, cells: int, cell: float, low: Sequence[float], goal_direction: Sequence[float]
    ) -> None:
        self.cells, self.cell, self.low = cells, cell, np.asarray(low, dtype=float)
        self.bits = np.ascontiguousarray(bits, dtype=np.uint64)
        self.bins = np.asarray(bins, dtype=float)
        g = np.asarray(goal_direction, dtype=float)
        self.gd = g / np.linalg.norm(g)
        self.dots = self.bins @ self.gd
        self._direction: dict[int, int | None] = {}

    def direction(self, c: int) -> int | None:
        if c not in self._direction:
            best = None
            for b in range(len(self.bins)):
                if (int(self.bits[c, b // 64]) >> (b % 64)) & 1 and (best is None or self.dots[b] >= self.dots[best]):
                    best = b
            self._direction[c] = best
        return self._direction[c]

    def ijk(self, c: int) -> tuple[int, int, int]:
        n = self.cells
        return c // (n * n), (c // n) % n, c % n

    def index(self, i: int, j: int, k: int) -> int:
        return (i * self.cells + j) * self.cells + k

    def centre(self, c: int) -> np.ndarray:
        return self.low + (np.array(self.ijk(c)) + 0.5) * self.cell

    def step_cost(self, a: int, b: int, turn_weight: float) -> float:
        da = np.array(self.ijk(a)) - np.array(self.ijk(b))
        assert np.abs(da).max() == 1, "not neighbours"
        return self.cell * math.sqrt(float(da @ da)) + turn_weight * _angle(self.bins[self.direction(a)], self.bins[self.direction(b)])

    def path_cost(self, path: Sequence[int], turn_weight: float) -> float:
        return sum(self.step_cost(a, b, turn_weight) for a, b in itertools.pairwise(path))


def blocked_by_boxes(centres: np.ndarray, cell: float, boxes: np.ndarray, clearance: float) -> np.ndarray:
    """Cells whose cube, grown by `clearance` on each side, overlaps a box (centre, half extents)."""
    out = np.zeros(len(centres), dtype=bool)
    for b in np.atleast_2d(boxes):
        out |= np.all(np.abs(centres - b[:3]) <= b[3:] + cell / 2 + clearance, axis=1)
    return out


def astar(
    grid: Grid, blocked: np.ndarray, start: int, goal: int, turn_weight: float, heuristic: bool = True
) -> tuple[list[int], float] | None:
    """The cheapest path of cells from `start` to `goal` and its cost, or None."""

    def usable(c: int) -> bool:
        return not blocked[c] and grid.direction(c) is not None

    if not (usable(start) and usable(goal)):
        return None
    goal_centre = grid.centre(goal)

    def h(c: int) -> float:
        if not heuristic:
            return 0.0
        return float(np.linalg.norm(grid.centre(c) - goal_centre)) + turn_weight * _angle(grid.bins[grid.direction(c)], grid.gd)

    cost = {start: 0.0}
    came: dict[int, int] = {}
    heap = [(h(start), start)]
    done = set()
    n = grid.cells
    while heap:
        _, c = heapq.heappop(heap)
        if c in done:
            continue
        if c == goal:
            path = [c]
            while path[-1] != start:
                path.append(came[path[-1]])
            return path[::-1], cost[c]
        done.add(c)
        i, j, k = grid.ijk(c)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for dk in (-1, 0, 1):
                    if di == dj == dk == 0:
                        continue
                    a, b, e = i + di, j + dj, k + dk
                    if not (0 <= a < n and 0 <= b < n and 0 <= e < n):
                        continue
                    m = grid.index(a, b, e)
                    if not usable(m):
                        continue
                    # No cutting corners: every cell a diagonal step sweeps past must be free.
                    steps = [(x, y, z) for x in {0, di} for y in {0, dj} for z in {0, dk}]
                    if any(blocked[grid.index(i + x, j + y, k + z)] for x, y, z in steps if (x, y, z) not in ((0, 0, 0), (di, dj, dk))):
                        continue
                    g = cost[c] + grid.step_cost(c, m, turn_weight)
                    if g < cost.get(m, math.inf) - 1e-15:
                        cost[m] = g
                        came[m] = c
                        done.discard(m)
                        heapq.heappush(heap, (g + h(m), m))
    return None


# ---- tactile corrections (seed 000 eqs. 6.12, 6.13) ---------------------------------------------

ALPHA_THRESHOLD = math.radians(2.0)
Z_THRESHOLD = 0.005


def correction(e: Sequence[float], inter_finger: float) -> tuple[float, float]:
    e1, e2, e3 = e
    return math.atan((e3 - e2) / inter_finger), 0.5 * ((e2 + e3) / 2.0 - e1)


def _to_hand(points: np.ndarray, obj: Sequence[float], hand: Sequence[float]) -> np.ndarray:
    """Object-frame points seen in the hand frame (poses x, y, angle)."""

    def rot(a: float) -> np.ndarray:
        return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])

    world = np.asarray(points, dtype=float) @ rot(obj[2]).T + np.array(obj[:2])
    return (world - np.array(hand[:2])) @ rot(hand[2])


def _crossings(local: np.ndarray, x: float) -> list[float]:
    """The y of every crossing of the line at `x` with the polygon's edges."""
    ys = []
    for a, b in zip(local, np.roll(local, -1, axis=0)):
        lo, hi = min(a[0], b[0]), max(a[0], b[0])
        if a[0] != b[0] and lo <= x <= hi:
            ys.append(float(a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1])))
    return ys


def close_fingers(polygon: np.ndarray, obj: Sequence[float], hand: Sequence[float], inter_finger: float) -> list[float] | int:
    """e1, e2, e3 where the fingers stop (the thumb at the lowest crossing of x = 0, the fingers
    at the highest of x = -i/2 and x = +i/2), or the index of the first finger that misses."""
    local = _to_hand(polygon, obj, hand)
    out = []
    for finger, (x, below) in enumerate(((0.0, True), (-inter_finger / 2, False), (inter_finger / 2, False))):
        ys = _crossings(local, x)
        if not ys:
            return finger
        out.append(-min(ys) if below else max(ys))
    return out


def simulate(
    polygon: np.ndarray,
    obj: Sequence[float],
    start: Sequence[float],
    inter_finger: float,
    thresholds: tuple[float, float] = (ALPHA_THRESHOLD, Z_THRESHOLD),
    max_corrections: int = 10,
) -> tuple[list[dict], str]:
    """The seed's loop: close, compute (6.12) and (6.13), correct while either is above its
    threshold, close again."""
    hand = [float(v) for v in start]
    steps: list[dict] = []
    for iteration in range(max_corrections + 1):
        e = close_fingers(polygon, obj, hand, inter_finger)
        if isinstance(e, int):
            return steps, "missed"
        alpha, z = correction(e, inter_finger)
        needed = abs(alpha) > thresholds[0] or abs(z) > thresholds[1]
        corrected = needed and iteration < max_corrections
        steps.append({"hand": list(hand), "extensions": e, "alpha": alpha, "z": z, "corrected": corrected})
        if not needed:
            # The object's true error in the hand (hand^-1 object): beyond the thresholds the
            # balanced fingers settled on another pose.
            c, s_ = math.cos(hand[2]), math.sin(hand[2])
            dx, dy = obj[0] - hand[0], obj[1] - hand[1]
            left_y = -s_ * dx + c * dy
            left_angle = math.remainder(obj[2] - hand[2], 2 * math.pi)
            settled = abs(left_angle) <= thresholds[0] and abs(left_y) <= thresholds[1]
            return steps, "converged" if settled else "diverged"
        if not corrected:
            break
        angle = hand[2] + alpha
        hand = [hand[0] - math.sin(angle) * z, hand[1] + math.cos(angle) * z, angle]
    return steps, "not_converged"
