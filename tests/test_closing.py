"""One closing model: a document written by plan and read back by score, by its contacts or by
its poses alone, in JSON, JSON Lines or GraspNet rows, gives the same contacts (1e-9 m) and the
same scores, on every shipped object and every mesh of ../shared/objects-real."""

from __future__ import annotations

import json
from pathlib import Path

import graspy
import numpy as np
import pytest
from conftest import OBJECTS
from graspy.export import to_graspnet
from graspy.grasps import grasps_from_graspnet, parse_grasps
from graspy.hands import load_hand
from graspy.score import score_grasps

REAL = Path(__file__).resolve().parents[2] / "shared" / "objects-real"
SHIPPED = sorted(p.name for p in OBJECTS.glob("*.obj"))
REAL_MESHES = sorted(p.name for p in REAL.glob("*") if p.suffix in (".obj", ".ply", ".stl")) if REAL.is_dir() else []

#: Scores both commands write for a grasp closed at its pose.
COMPARED = ("force_closure", "epsilon", "com_distance", "margin", "concavity", "balance", "pad_offset", "contact_patch", "depth", "score")


def _round_trip(mesh_path: Path, hand_name: str) -> int:
    """The round trip of `mesh_path` planned with `hand_name`; returns how many grasps it checked."""
    mesh = graspy.load_mesh(str(mesh_path))
    hand = load_hand(hand_name)
    planned = graspy.plan(mesh, hand=hand, options=graspy.PlanOptions(samples=300, top=0, seed=3))
    grasps = planned["grasps"]
    if not grasps:
        return 0
    text = json.dumps(planned)
    without_contacts = json.dumps(
        {**planned, "grasps": [{k: v for k, v in g.items() if k not in ("contacts", "normals", "pads")} for g in grasps]}
    )
    jsonl = "".join(json.dumps({k: v for k, v in g.items() if k not in ("contacts", "normals")}) + "\n" for g in grasps)
    for label, document in (("json", text), ("poses only", without_contacts), ("jsonl", jsonl)):
        messages: list[str] = []
        scored = score_grasps(parse_grasps(document, label), mesh, graspy.score.ScoreOptions(hand=hand), on_warning=messages.append)
        assert messages == [], (label, messages)
        for i, (p, s) in enumerate(zip(grasps, scored["grasps"])):
            assert np.abs(np.asarray(s["contacts"]) - np.asarray(p["contacts"])).max() <= 1e-9, (label, i)
            for key in COMPARED:
                assert s["scores"][key] == pytest.approx(p["scores"][key], rel=1e-9, abs=1e-12), (label, i, key)
    if hand.kind == "parallel_jaw":
        # GraspNet rows hold a closing jaw's pose and opening (a push is not a GraspNet grasp).
        closing = [g for g in grasps if not g["press"]]
        rows = to_graspnet({"grasps": closing}, hand)
        back = score_grasps(
            parse_grasps(json.dumps({"grasps": grasps_from_graspnet(rows, "rows.npy")}), "rows.npy"),
            mesh,
            graspy.score.ScoreOptions(hand=hand, torsion=planned["scoring"]["torsion"]),
        )
        for i, (p, s) in enumerate(zip(closing, back["grasps"])):
            # The rows keep the pose to float64 through R and t, so the contacts agree to 1e-9.
            assert np.abs(np.asarray(s["contacts"]) - np.asarray(p["contacts"])).max() <= 1e-9, ("graspnet", i)
            assert s["scores"]["epsilon"] == pytest.approx(p["scores"]["epsilon"], rel=1e-9, abs=1e-12), ("graspnet", i)
            assert s["scores"]["force_closure"] == p["scores"]["force_closure"]
    return len(grasps)


@pytest.mark.parametrize("name", SHIPPED)
def test_plan_and_score_close_shipped_objects_alike(name: str) -> None:
    checked = sum(_round_trip(OBJECTS / name, hand) for hand in ("panda", "generic", "barrett"))
    assert checked > 0 or name in ("box_flat_b.obj",), name


@pytest.mark.real
@pytest.mark.skipif(not REAL_MESHES, reason="../shared/objects-real is not beside the repository")
@pytest.mark.parametrize("name", REAL_MESHES or ["none"])
def test_plan_and_score_close_real_meshes_alike(name: str) -> None:
    assert _round_trip(REAL / name, "panda") + _round_trip(REAL / name, "generic") > 0


def test_contacts_that_disagree_with_the_pose_are_reported_once_and_the_pose_wins() -> None:
    mesh = graspy.load_mesh(str(OBJECTS / "block.obj"))
    planned = graspy.plan(mesh, hand="panda", options=graspy.PlanOptions(samples=200, top=5, seed=1))
    moved = [dict(g, contacts=(np.asarray(g["contacts"]) + [0.0, 0.0, 0.005]).tolist()) for g in planned["grasps"]]
    messages: list[str] = []
    scored = score_grasps(parse_grasps(json.dumps({**planned, "grasps": moved}), "moved.json"), mesh, on_warning=messages.append)
    assert len(messages) == 1 and "5 grasp(s)" in messages[0] and "moved.json" in messages[0] and "pose wins" in messages[0]
    for p, s in zip(planned["grasps"], scored["grasps"]):
        assert np.abs(np.asarray(s["contacts"]) - np.asarray(p["contacts"])).max() <= 1e-9


def test_score_ranks_a_foreign_pose_set_as_plan_ranks_it() -> None:
    # The same poses, shuffled and stripped of everything but pose and opening (as another
    # planner would write them): score's ranking score orders them as plan did.
    mesh = graspy.load_mesh(str(OBJECTS / "cup.obj"))
    planned = graspy.plan(mesh, hand="panda", options=graspy.PlanOptions(samples=300, top=0, seed=5))
    order = np.random.default_rng(0).permutation(len(planned["grasps"]))
    foreign = [{"pose": planned["grasps"][i]["T_object_gripper"], "width": planned["grasps"][i]["width"]} for i in order]
    scored = score_grasps(parse_grasps(json.dumps({"grasps": foreign}), "foreign.json"), mesh, graspy.score.ScoreOptions(hand="panda"))
    ranked = sorted(range(len(foreign)), key=lambda k: -scored["grasps"][k]["scores"]["score"])
    assert [int(order[k]) for k in ranked] == list(range(len(planned["grasps"])))


def test_pad_aware_scores_follow_their_definitions() -> None:
    # docs/quality.md's definitions, written again in numpy from the grasps' pads records.
    mesh = graspy.load_mesh(str(OBJECTS / "cyl_j.obj"))
    hand = load_hand("panda")
    analysis = graspy.analyze(mesh)
    planned = graspy.plan(mesh, hand=hand, options=graspy.PlanOptions(samples=300, top=0, seed=4))
    mu, torsion = planned["scoring"]["mu"], planned["scoring"]["torsion"]
    half = 0.5 * hand.finger_width
    assert len(planned["grasps"]) > 20
    for g in planned["grasps"]:
        s, pads = g["scores"], g["pads"]
        positions = np.asarray([p["position"] for p in pads])
        assert s["pad_offset"] == pytest.approx(np.abs(positions).max() / half, rel=1e-12)
        assert s["contact_patch"] == pytest.approx(min(min(p["patch_area"] for p in pads) / hand.finger_width**2, 1.0), rel=1e-12)
        assert s["edge_contacts"] == sum(p["on_edge"] for p in pads)
        c = np.asarray(g["contacts"])
        axis = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
        offset = np.asarray(analysis.center_of_mass) - c[0]
        d = np.linalg.norm(offset - (offset @ axis) * axis)
        assert s["com_distance"] == pytest.approx(d, rel=1e-9)
        resisted = sum((0.0 if p["on_edge"] else torsion) + 2 / 3 * mu * np.sqrt(p["patch_area"] / np.pi) for p in pads)
        weight = analysis.mass * 9.80665
        expected = max(weight * d / (hand.grip_force * resisted), weight / (mu * hand.grip_force * len(pads)))
        assert s["load_ratio"] == pytest.approx(expected, rel=1e-9)
        # Each jaw pushes along the closing axis: finger 0 (at +y) along -y, finger 1 along +y.
        y = np.asarray(g["closing_axis"])
        normals = np.asarray(g["normals"])
        angles = [np.arccos(np.clip(normals[0] @ -y, -1, 1)), np.arccos(np.clip(normals[1] @ y, -1, 1))]
        assert s["squeeze_angle"] == pytest.approx(max(angles), abs=1e-12)


def test_score_robust_quality_is_the_nominal_without_noise() -> None:
    from graspy.robustness import RobustQualityOptions
    from graspy.score import ScoreOptions

    mesh = graspy.load_mesh(str(OBJECTS / "cyl_j.obj"))
    planned = graspy.plan(mesh, hand="panda", options=graspy.PlanOptions(samples=200, top=15, seed=6))
    document = parse_grasps(json.dumps(planned), "planned.json")
    still = RobustQualityOptions(samples=4, translation=0.0, rotation=0.0, friction=0.0, center_of_mass=0.0)
    nominal = score_grasps(document, mesh, ScoreOptions(hand="panda", robust=still))
    for g in nominal["grasps"]:
        r = g["scores"]["robust"]
        assert r["probability_force_closure"] == float(g["scores"]["force_closure"])
        assert r["mean_epsilon"] == pytest.approx(g["scores"]["epsilon"], rel=1e-12, abs=1e-15)
    noisy = score_grasps(document, mesh, ScoreOptions(hand="panda", robust=RobustQualityOptions(samples=16)))
    again = score_grasps(document, mesh, ScoreOptions(hand="panda", robust=RobustQualityOptions(samples=16)))
    assert [g["scores"]["robust"] for g in noisy["grasps"]] == [g["scores"]["robust"] for g in again["grasps"]]
    assert all(0.0 <= g["scores"]["robust"]["probability_force_closure"] <= 1.0 for g in noisy["grasps"])
