"""Grasps that hold: plan's default ranking puts grasps held by the pads first, and they hold in
the physics check (graspy simulate), on the cup and the YCB mug with the panda hand; the YCB
plate gets grasps from the hand that can take it. The weights come from benches/bench_sim.py's
leave-one-object-out evidence (docs/plan.md), not from these objects."""

from __future__ import annotations

from pathlib import Path

import graspy
import pytest
from conftest import OBJECTS

REAL = Path(__file__).resolve().parents[2] / "shared" / "objects-real"
pytest.importorskip("mujoco")


def _top_ten_held_by_the_pads(mesh_path: Path, hand: str, force_closure: bool = False) -> None:
    from graspy.simulate import SimOptions, simulate

    mesh = graspy.load_mesh(str(mesh_path))
    top = graspy.plan(mesh, hand=hand, options=graspy.PlanOptions(top=10))["grasps"]
    assert len(top) == 10
    for g in top:
        s = g["scores"]
        # On the pads: no edge contact, the object's middle behind the fingertips, a real patch,
        # well within what the grip holds.
        assert s["edge_contacts"] == 0, s
        assert s["depth"] > 0, s
        assert s["contact_patch"] > 0.05, s
        assert s["load_ratio"] < 0.2, s
    if force_closure:
        assert any(g["scores"]["force_closure"] for g in top), [g["scores"]["epsilon"] for g in top]
    sims = simulate([{"pose": g["T_object_gripper"], "width": g["width"]} for g in top], mesh, hand, SimOptions(workers=2))
    held = sum(s["held"] for s in sims)
    assert held >= 9, [s["reason"] for s in sims]


def test_the_cups_top_ten_for_the_panda_are_held_by_the_pads() -> None:
    _top_ten_held_by_the_pads(OBJECTS / "cup.obj", "panda", force_closure=True)


@pytest.mark.real
@pytest.mark.skipif(not (REAL / "ycb_025_mug.obj").exists(), reason="../shared/objects-real is not beside the repository")
def test_the_ycb_mugs_top_ten_for_the_panda_are_held_by_the_pads() -> None:
    # The rim pinches (the mug's wall is a wedge: each pad meets it at a different height) are in
    # force closure since a wedge settles flush between the pads (docs/quality.md); with each
    # contact at its own patch's centroid none of the top ten was.
    _top_ten_held_by_the_pads(REAL / "ycb_025_mug.obj", "panda", force_closure=True)


@pytest.mark.real
@pytest.mark.skipif(not (REAL / "ycb_029_plate.obj").exists(), reason="../shared/objects-real is not beside the repository")
def test_the_ycb_plate_is_grasped_by_the_hand_that_can_open_over_its_rim() -> None:
    # The YCB plate is 26 cm across and 2.7 cm tall, its rim a thin lip: the panda's 8 cm stroke
    # and 5.4 cm fingers cannot go round it nor reach under the lip without the table (plan
    # finds no feasible grasp, and says why in its statistics); the generic hand's 10 cm stroke
    # pinches the rim.
    mesh = graspy.load_mesh(str(REAL / "ycb_029_plate.obj"))
    panda = graspy.plan(mesh, hand="panda", options=graspy.PlanOptions(top=0))
    assert panda["grasps"] == [] and panda["planning"]["stats"]["collides_support"] + panda["planning"]["stats"]["collides_object"] > 0
    generic = graspy.plan(mesh, hand="generic", options=graspy.PlanOptions(top=10))["grasps"]
    assert generic
    # The rim pinches are in force closure where the two pads' patches overlap across the lip
    # (each contact the centroid of its patch's overlapping cells, docs/quality.md); before that
    # rule the contacts were the whole patches' centroids, on the two sides of a curved lip at
    # different heights, and none was.
    assert any(g["scores"]["force_closure"] and g["scores"]["edge_contacts"] == 0 for g in generic)
