"""--convention graspit|dexnet|simox against values worked out from the peers' definitions
(shared/notes/quality.md), quirks included."""

from __future__ import annotations

import json
import math

import graspy
import numpy as np
import pytest
import quality_reference as ref
from conftest import OBJECTS
from graspy.grasps import parse_grasps
from graspy.score import ScoreOptions, score_grasps
from scipy.spatial import ConvexHull

BLOCK = OBJECTS / "block.obj"  # x, y in [-0.025, 0.025], z in [0, 0.05]
TRIPLE = [[0.025, 0.0, 0.02], [-0.0125, 0.025, 0.02], [-0.0125, -0.025, 0.02]]
TRIPLE_NORMALS = [[-1.0, 0, 0], [0, -1.0, 0], [0, 1.0, 0]]
PINCH = [[0.025, 0.0, 0.02], [-0.025, 0.0, 0.02]]


@pytest.fixture(scope="module")
def block():
    return graspy.load_mesh(BLOCK)


def score(block, grasps, **kw):
    doc = parse_grasps(json.dumps({"grasps": grasps}), "inline")
    return score_grasps(doc, block, ScoreOptions(**kw))


def test_graspit_reports_minus_one_without_force_closure(block) -> None:
    grasps = [{"contacts": PINCH}, {"contacts": TRIPLE, "normals": TRIPLE_NORMALS}]
    ours = score(block, grasps)
    theirs = score(block, grasps, convention="graspit")
    assert theirs["grasps"][0]["scores"]["epsilon"] == -1.0
    assert ours["grasps"][0]["scores"]["epsilon"] == 0.0
    # Same edges (normal component 1), same torque radius (max vertex distance): same epsilon.
    assert theirs["grasps"][1]["scores"]["epsilon"] == pytest.approx(ours["grasps"][1]["scores"]["epsilon"], rel=1e-12)
    assert theirs["scoring"]["torque_radius"] == pytest.approx(ours["scoring"]["torque_radius"], rel=1e-15)


def test_dexnet_antipodal_test_ignores_the_normals_sign(block) -> None:
    good = {"contacts": PINCH, "normals": [[-1, 0, 0], [1, 0, 0]]}
    impossible = {"contacts": PINCH, "normals": [[-1, 0, 0], [-1, 0, 0]]}
    tilted = {"contacts": PINCH, "normals": [[-math.cos(0.6), math.sin(0.6), 0], [1, 0, 0]]}  # 0.6 rad > atan(0.5)
    out = score(block, [good, impossible, tilted], convention="dexnet")["grasps"]
    assert out[0]["scores"]["force_closure"] and out[1]["scores"]["force_closure"]
    assert not out[2]["scores"]["force_closure"]
    assert all(g["scores"]["epsilon"] == 0.0 for g in out)  # rank 5: the hull fails, epsilon 0


def test_dexnet_torque_radius_and_tangents(block) -> None:
    out = score(block, [{"contacts": TRIPLE, "normals": TRIPLE_NORMALS}], convention="dexnet")
    # lambda = 1 / median(bbox max corner) = 1 / median(0.025, 0.025, 0.05).
    assert out["scoring"]["torque_radius"] == pytest.approx(0.025)
    com = graspy.analyze(block).center_of_mass
    n = np.array(TRIPLE_NORMALS)
    tangents = [ref.dexnet_tangent(v) for v in n]
    fc, eps, _ = ref.hull_metrics(ref.wrenches(np.array(TRIPLE), n, 0.5, com, 0.025, tangents=tangents))
    assert fc and out["grasps"][0]["scores"]["epsilon"] == pytest.approx(eps, rel=1e-9)


def simox_reference(points, inward, com, extent, k=8):
    """Simox's cone and wrench points, written from the notes: unit edges at 45 degrees about the
    outward normal (minimal rotation of +z), torque (2/L)(p - com) x (-e)."""
    rows = []
    for p, n_in in zip(np.asarray(points, float), np.asarray(inward, float)):
        n = -n_in / np.linalg.norm(n_in)
        z = np.array([0.0, 0, 1])
        c = z @ n
        v = np.cross(z, n)
        vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        rot = np.diag([-1.0, 1, -1]) if c < -1 + 1e-12 else np.eye(3) + vx + vx @ vx / (1 + c)
        for i in range(k):
            t = 2 * np.pi * i / k
            e = rot @ np.array([np.cos(t), np.sin(t), 1.0])
            e /= np.linalg.norm(e)
            rows.append(np.concatenate([e, (2.0 / extent) * np.cross(p - com, -e)]))
    return np.array(rows)


def centroid_min_offset(w):
    hull = ConvexHull(w)
    centre = w[hull.vertices].mean(axis=0)
    return float(np.min(-(hull.equations[:, :-1] @ centre + hull.equations[:, -1])))


def test_simox_quality_ignores_mu_and_matches_its_definition(block) -> None:
    grasp = {"contacts": TRIPLE, "normals": TRIPLE_NORMALS}
    # The volume is computed when asked for (--metrics ...,volume), in a peer's convention too.
    a = score(block, [grasp], convention="simox", mu=0.2, metrics="default,volume")["grasps"][0]["scores"]
    b = score(block, [grasp], convention="simox", mu=1.0, metrics="default,volume")["grasps"][0]["scores"]
    assert a == b  # Simox's cone ignores mu (its rim radius is never used)
    com = graspy.analyze(block).center_of_mass
    extent = 0.05
    gws = simox_reference(TRIPLE, TRIPLE_NORMALS, com, extent)
    assert a["epsilon"] == pytest.approx(centroid_min_offset(gws), rel=1e-9)
    # The block has 12 triangles (<= 300): Simox's OWS uses every one, at its centroid.
    v, f = block.vertices, block.faces
    centroids = v[f].mean(axis=1)
    outward = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    ows = simox_reference(centroids, -outward, com, extent)
    assert a["simox_quality"] == pytest.approx(centroid_min_offset(gws) / centroid_min_offset(ows), rel=1e-9)
    assert a["volume"] == pytest.approx(ConvexHull(gws).volume, rel=1e-9)


def test_simox_accepts_a_flat_antipodal_pair(block) -> None:
    out = score(block, [{"contacts": PINCH, "normals": [[-1, 0, 0], [1, 0, 0]]}], convention="simox")
    s = out["grasps"][0]["scores"]
    assert s["force_closure"] and s["rank"] < 6 and s["epsilon"] == 0.0
    assert not score(block, [{"contacts": PINCH, "normals": [[-1, 0, 0], [1, 0, 0]]}])["grasps"][0]["scores"]["force_closure"]


def test_dexnet_tangent_frame_is_reproduced_exactly() -> None:
    from graspy import _core

    rng = np.random.default_rng(11)
    n = rng.normal(size=(200, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n[:3] = [[1, 0, 0], [-1, 0, 0], [0, 0, 1]]  # the degenerate cases of the x-alignment
    got = _core.dexnet_tangents(np.ascontiguousarray(n))
    want = np.array([ref.dexnet_tangent(v) for v in n])
    np.testing.assert_allclose(got, want, atol=1e-14)
