"""The quality engine against an independent numpy + scipy implementation (tests/quality_reference.py),
plus invariances and degenerate wrench sets."""

from __future__ import annotations

import graspy
import numpy as np
import pytest
import quality_reference as ref
from graspy.quality import evaluate, primitive_wrenches

RNG_SEED = 20261213


def random_grasps(rng: np.random.Generator, n: int, contacts: int):
    """Contacts on a rough sphere with normals roughly inward: a mix of FC and non-FC grasps."""
    p = rng.normal(size=(n, contacts, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=2, keepdims=True)
    nrm = -p / np.linalg.norm(p, axis=2, keepdims=True) + 0.35 * rng.normal(size=(n, contacts, 3))
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    return p, nrm


@pytest.mark.parametrize("contacts", [2, 3, 4])
def test_matches_scipy_on_random_grasps(contacts: int) -> None:
    rng = np.random.default_rng(RNG_SEED + contacts)
    p, n = random_grasps(rng, 150, contacts)
    center, r, mu = np.array([0.001, -0.002, 0.003]), 0.06, 0.5
    got = evaluate(p, n, center=center, torque_radius=r, mu=mu)
    compared = 0
    for i in range(len(p)):
        w = ref.wrenches(p[i], n[i], mu, center, r)
        fc, eps, vol = ref.hull_metrics(w)
        if vol > 0:
            assert got.volume[i] == pytest.approx(vol, rel=1e-9), i
        else:
            assert got.volume[i] == 0.0
        if fc and eps < 1e-12:
            # The origin on the boundary (one contact's moment arm separates the others): qhull's
            # sign is rounding noise; graspy answers exactly: no force closure.
            assert not got.force_closure[i] and got.epsilon[i] == 0.0
            continue
        assert bool(got.force_closure[i]) == fc, i
        assert got.epsilon[i] == pytest.approx(eps, rel=1e-9, abs=0), i
        compared += 1
    assert compared > 100
    # Without the volume, epsilon comes from the expanding polytope: the same numbers.
    fast = evaluate(p, n, center=center, torque_radius=r, mu=mu, volume=False)
    np.testing.assert_array_equal(fast.force_closure, got.force_closure)
    np.testing.assert_allclose(fast.epsilon, got.epsilon, rtol=1e-9, atol=0)
    assert np.isnan(fast.volume).all()
    if contacts >= 3:
        assert got.force_closure.sum() > 10, "the sample must contain force-closure grasps"


def test_wrenches_match_the_reference_construction() -> None:
    rng = np.random.default_rng(RNG_SEED)
    p, n = random_grasps(rng, 1, 3)
    tangents = rng.normal(size=(3, 3))
    for torsion in (0.0, 0.004):
        for t in (None, tangents):
            got = primitive_wrenches(p[0], n[0], center=[0.01, 0, 0], torque_radius=0.07, mu=0.4, cone_edges=6, torsion=torsion, tangents=t)
            want = ref.wrenches(p[0], n[0], 0.4, np.array([0.01, 0, 0]), 0.07, k=6, torsion=torsion, tangents=t)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)


def test_soft_fingers_match_the_reference() -> None:
    rng = np.random.default_rng(RNG_SEED + 7)
    p, n = random_grasps(rng, 40, 2)
    got = evaluate(p, n, center=np.zeros(3), torque_radius=0.05, torsion=0.003)
    for i in range(len(p)):
        fc, eps, vol = ref.hull_metrics(ref.wrenches(p[i], n[i], 0.5, np.zeros(3), 0.05, torsion=0.003))
        if fc and eps < 1e-12:
            continue
        assert bool(got.force_closure[i]) == fc
        assert got.epsilon[i] == pytest.approx(eps, rel=1e-9)
        assert got.volume[i] == pytest.approx(vol, rel=1e-9)
    # Two antipodal soft fingers resist torsion about their axis: force closure, unlike hard ones.
    pair = np.array([[[0.05, 0, 0], [-0.05, 0, 0]]])
    inward = np.array([[[-1.0, 0, 0], [1.0, 0, 0]]])
    assert not evaluate(pair, inward, center=np.zeros(3), torque_radius=0.05).force_closure[0]
    assert evaluate(pair, inward, center=np.zeros(3), torque_radius=0.05, torsion=0.002).force_closure[0]


@pytest.mark.parametrize("contacts", [2, 3])
def test_linf_epsilon_matches_the_explicit_minkowski_sum(contacts: int) -> None:
    rng = np.random.default_rng(RNG_SEED + 10 * contacts)
    p, n = random_grasps(rng, 25 if contacts == 3 else 60, contacts)
    got = evaluate(p, n, center=np.zeros(3), torque_radius=0.05, cone_edges=6, torsion=0.002 if contacts == 2 else 0.0, linf=True)
    checked = 0
    for i in range(len(p)):
        if not got.force_closure[i]:
            assert got.epsilon_linf[i] == 0.0
            continue
        k = 6
        w = ref.wrenches(p[i], n[i], 0.5, np.zeros(3), 0.05, k=k, torsion=0.002 if contacts == 2 else 0.0)
        per_contact = np.split(w, contacts)
        assert got.epsilon_linf[i] == pytest.approx(ref.epsilon_linf(per_contact), rel=1e-9)
        # W_1 is inside W_inf, which is inside C W_1 (a sum of C points of conv({0} u W) over C
        # is in conv({0} u W) = W_1 under force closure): eps_1 <= eps_inf <= C eps_1.
        assert got.epsilon[i] - 1e-12 <= got.epsilon_linf[i] <= contacts * got.epsilon[i] + 1e-12
        checked += 1
    assert checked >= 3


def test_rigid_motion_and_units_do_not_change_quality() -> None:
    rng = np.random.default_rng(RNG_SEED + 3)
    p, n = random_grasps(rng, 60, 3)
    center, r = np.array([0.002, 0.001, -0.004]), 0.06
    tangents = rng.normal(size=p.shape)
    base = evaluate(p, n, center=center, torque_radius=r, tangents=tangents)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rot = q * np.sign(np.linalg.det(q))
    shift = np.array([0.3, -1.2, 0.7])
    moved = evaluate(p @ rot.T + shift, n @ rot.T, center=rot @ center + shift, torque_radius=r, tangents=tangents @ rot.T)
    np.testing.assert_array_equal(moved.force_closure, base.force_closure)
    np.testing.assert_allclose(moved.epsilon, base.epsilon, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(moved.volume, base.volume, rtol=1e-9, atol=1e-15)
    mm = evaluate(p * 1000, n, center=center * 1000, torque_radius=r * 1000, tangents=tangents)
    np.testing.assert_array_equal(mm.force_closure, base.force_closure)
    np.testing.assert_allclose(mm.epsilon, base.epsilon, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(mm.volume, base.volume, rtol=1e-9, atol=1e-15)
    soft = evaluate(p, n, center=center, torque_radius=r, torsion=0.003)
    soft_mm = evaluate(p * 1000, n, center=center * 1000, torque_radius=r * 1000, torsion=3.0)
    np.testing.assert_allclose(soft_mm.epsilon, soft.epsilon, rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize(
    ("name", "points", "normals", "mu"),
    [
        ("single contact", [[0.05, 0, 0]], [[-1, 0, 0]], 0.5),
        ("two antipodal hard contacts (rank 5)", [[0.05, 0, 0], [-0.05, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5),
        ("duplicate contacts", [[0.05, 0, 0], [0.05, 0, 0], [0.05, 0, 0]], [[-1, 0, 0]] * 3, 0.5),
        ("frictionless", [[0.05, 0, 0], [-0.05, 0, 0], [0, 0.05, 0], [0, -0.05, 0]], [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]], 0.0),
        ("collinear", [[0.0, 0, 0], [0.02, 0, 0], [0.04, 0, 0]], [[0, 0, 1]] * 3, 0.5),
        (
            "coplanar, normals in the plane",
            [[0.05, 0, 0], [-0.025, 0.043, 0], [-0.025, -0.043, 0]],
            [[-1, 0, 0], [0.5, -0.866, 0], [0.5, 0.866, 0]],
            0.0,
        ),
    ],
)
def test_degenerate_sets_give_zero_without_error(name: str, points, normals, mu: float) -> None:
    got = evaluate(np.array([points], float), np.array([normals], float), center=np.zeros(3), torque_radius=0.05, mu=mu, linf=True)
    assert not got.force_closure[0], name
    assert got.epsilon[0] == 0.0 and got.epsilon_linf[0] == 0.0, name
    assert got.rank[0] < 6 or got.volume[0] >= 0.0, name


def test_bad_arguments_raise_input_error() -> None:
    p = np.zeros((1, 2, 3))
    n = np.array([[[1.0, 0, 0], [-1.0, 0, 0]]])
    with pytest.raises(graspy.InputError, match="normal"):
        evaluate(p, np.zeros((1, 2, 3)), center=np.zeros(3), torque_radius=1.0)
    with pytest.raises(graspy.InputError, match="torque radius"):
        evaluate(p, n, center=np.zeros(3), torque_radius=0.0)
    with pytest.raises(graspy.InputError, match="friction"):
        evaluate(p, n, center=np.zeros(3), torque_radius=1.0, mu=-0.1)
    with pytest.raises(graspy.InputError, match="3 edges"):
        evaluate(p, n, center=np.zeros(3), torque_radius=1.0, cone_edges=2)
    with pytest.raises(graspy.InputError, match="not finite"):
        evaluate(np.full((1, 2, 3), np.nan), n, center=np.zeros(3), torque_radius=1.0)
    with pytest.raises(graspy.InputError, match="shape"):
        evaluate(np.zeros((1, 2, 2)), n, center=np.zeros(3), torque_radius=1.0)


def test_torque_radius_is_the_largest_vertex_distance() -> None:
    from conftest import OBJECTS

    mesh = graspy.load_mesh(OBJECTS / "block.obj")
    com = graspy.analyze(mesh).center_of_mass
    expected = np.linalg.norm(mesh.vertices - com, axis=1).max()
    assert graspy.quality.torque_radius(mesh, com) == pytest.approx(expected, rel=1e-15)
