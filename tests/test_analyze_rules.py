"""Seed 000's shape classes and grip rules and seed 004's support properties and strategies on
the shipped objects, checked against values worked out from the seeds' definitions."""

from __future__ import annotations

import graspy
import numpy as np
import pytest
from conftest import OBJECTS


def analyse(name: str, **kwargs: object) -> graspy.Analysis:
    return graspy.analyze(graspy.load_mesh(OBJECTS / name), **kwargs)  # type: ignore[arg-type]


UP = np.array([0.0, 0.0, 1.0])


def test_pill_box_is_flat_and_gets_strategy_alpha() -> None:
    a = analyse("pill_box.obj")
    s = a.support
    assert s.height == pytest.approx(0.022)
    assert s.spread == pytest.approx(0.045)
    assert s.flat and not s.two_dimensional and s.directly_graspable
    assert s.strategy == "alpha"
    # The same pill box on a high shelf (not top-reachable) and convex: strategy gamma.
    assert analyse("pill_box.obj", top_reachable=False).support.strategy == "gamma"


def test_plate_is_non_convex_with_the_table_and_gets_strategy_beta() -> None:
    a = analyse("plate.obj", hand="ramcip")
    s = a.support
    assert s.flat and not s.directly_graspable
    assert s.non_convex_with_surface and s.non_convexity > 0.5
    assert s.strategy == "beta"
    # The generic gripper's fingertips clear a 5.1 cm plate: not flat for that hand.
    assert analyse("plate.obj").support.strategy == "classical"


def test_wide_flat_box_is_gamma_and_a_wide_hand_makes_it_alpha() -> None:
    assert analyse("box_flat_a.obj").support.strategy == "gamma"
    assert analyse("box_flat_a.obj", hand_spread=0.25).support.strategy == "alpha"


def test_two_dimensional_objects_need_permission_to_deform(tmp_path) -> None:
    sheet = graspy.Mesh.from_arrays(
        np.array(
            [[0, 0, 0], [0.2, 0, 0], [0, 0.3, 0], [0.2, 0.3, 0], [0, 0, 0.002], [0.2, 0, 0.002], [0, 0.3, 0.002], [0.2, 0.3, 0.002]],
            dtype=float,
        ),
        np.array(
            [
                [0, 2, 3],
                [0, 3, 1],
                [4, 5, 7],
                [4, 7, 6],
                [0, 1, 5],
                [0, 5, 4],
                [2, 6, 7],
                [2, 7, 3],
                [0, 4, 6],
                [0, 6, 2],
                [1, 3, 7],
                [1, 7, 5],
            ]
        ),
    )
    plain = graspy.analyze(sheet)
    assert plain.support.two_dimensional and not plain.support.flat
    assert plain.support.strategy == "gamma"
    crumple = graspy.analyze(sheet, deformable=True, deformation_allowed=True)
    assert crumple.support.strategy == "alpha"


def test_standing_objects_are_classical() -> None:
    for name in ("cup.obj", "bottle.obj", "block.obj", "cyl_long_k.obj"):
        assert analyse(name).support.strategy == "classical", name


def test_support_normal_changes_what_rests_on_the_table() -> None:
    # The bar lying along x, stood on its end: 30 cm tall, no longer flat for any hand.
    lying = analyse("bar_lying.obj", hand="ramcip")
    standing = analyse("bar_lying.obj", hand="ramcip", support_normal=(1.0, 0.0, 0.0))
    assert lying.support.height == pytest.approx(0.04)
    assert standing.support.height == pytest.approx(0.30)
    assert lying.support.strategy == "alpha" and standing.support.strategy == "classical"
    assert standing.grip.approach_from == "side"


def test_shape_classes_follow_the_fig_6_9_clusters() -> None:
    expected = {
        "box_flat_a.obj": "flat",
        "box_flat_b.obj": "flat",
        "box_c.obj": "flat",
        "box_d.obj": "neutral",
        "block.obj": "neutral",
        "box_long_h.obj": "elongated",
        "cyl_j.obj": "neutral",
        "cyl_long_k.obj": "elongated",
        "cyl_long_l_lying.obj": "elongated",
        "bar_lying.obj": "elongated",
        "sphere.obj": "round",
        "cops_disc.obj": "flat",
        "cops_ellipse.obj": "flat",
        "cup.obj": "neutral",
    }
    for name, shape in expected.items():
        a = analyse(name)
        assert a.shape_class == shape, (name, a.sos, a.aos, a.box_fill)


def test_lying_bar_is_grasped_from_above_across_its_width() -> None:
    g = analyse("bar_lying.obj").grip
    assert g.kind == "opposition"
    assert g.approach_from == "above"
    np.testing.assert_allclose(g.approach, -UP, atol=1e-12)
    assert abs(g.opposition_axis @ np.array([1.0, 0, 0])) < 1e-9  # across the long axis
    assert abs(g.opposition_axis @ UP) < 1e-9  # horizontal
    assert g.width == pytest.approx(0.04)
    assert g.fits_hand


def test_standing_cylinder_is_grasped_from_the_side() -> None:
    g = analyse("cyl_long_k.obj").grip
    assert g.approach_from == "side"
    assert abs(g.approach @ UP) < 1e-9 and abs(g.opposition_axis @ UP) < 1e-9
    # A 48-gon is between cos(pi/48) d and d wide (vertices are written to 1 micrometre).
    assert 0.04 * np.cos(np.pi / 48) - 2e-6 <= g.width <= 0.04 + 2e-6


def test_flat_object_lying_on_its_thin_side_uses_the_middle_dimension() -> None:
    g = analyse("box_c.obj").grip
    assert g.rule.startswith("flat, lying")
    assert g.width == pytest.approx(0.08)
    assert g.approach_from == "above"


def test_sphere_gets_a_tripod_with_the_eq_6_11_opening_angle() -> None:
    a = analyse("sphere.obj", hand="barrett")
    g = a.grip
    assert g.kind == "tripod" and g.hand_can_execute
    diameter = float(np.mean(a.extents))
    i = graspy.load_hand("barrett").inter_finger_distance
    assert g.diameter == pytest.approx(diameter)
    assert g.opening_angle == pytest.approx((diameter - i) / diameter)
    assert not analyse("sphere.obj", hand="generic").grip.hand_can_execute


def test_via_posture_is_the_safety_distance_back_along_the_approach() -> None:
    a = analyse("block.obj")
    hand = graspy.load_hand("generic")
    g = a.grip
    top = graspy.load_mesh(OBJECTS / "block.obj").vertices[:, 2].max()
    expected = (top - a.center_of_mass[2]) + hand.safety_margin + hand.finger_length
    assert g.via_posture.distance == pytest.approx(expected)
    np.testing.assert_allclose(g.via_posture.position, a.center_of_mass - g.approach * expected, atol=1e-12)
