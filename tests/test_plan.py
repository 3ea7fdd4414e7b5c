"""`graspy plan`: grasps on the shipped objects checked against the geometry itself (trimesh
for the surface, numpy for the hand's boxes, seed 000 eq. 6.11 for the tripod), the seeds'
rules and strategies, determinism, the pipeline into `graspy score`, exporters, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import trimesh
from conftest import OBJECTS, REAL, requires_real, run_cli
from graspy.export import dexnet_unrotated_axes, graspnet_score
from graspy.grasps import read_grasps
from graspy.hands import load_hand
from graspy.mesh import load_mesh
from graspy.plan import PlanOptions, parse_weights, plan

SCHEMA = json.loads((Path(__file__).resolve().parents[1] / "python/graspy/schemas/grasps.schema.json").read_text())


def planned(name: str, hand: str = "generic", **options: object) -> dict:
    settings = {"samples": 600, "top": 0, **options}
    return plan(load_mesh(str(OBJECTS / f"{name}.obj")), hand=hand, options=PlanOptions(**settings))  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def cup() -> dict:
    return planned("cup")


def on_surface(vertices: np.ndarray, faces: np.ndarray, points: np.ndarray, tolerance: float = 1e-7) -> np.ndarray:
    """Whether each point lies on some triangle: within `tolerance` of its plane, with
    barycentric coordinates all >= -tolerance (relative)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    n = np.cross(b - a, c - a)
    area2 = np.linalg.norm(n, axis=1)
    unit = n / area2[:, None]
    out = []
    for p in points:
        height = np.abs(np.einsum("ij,ij->i", p - a, unit))
        u = np.einsum("ij,ij->i", np.cross(c - b, p - b), unit) / area2
        v = np.einsum("ij,ij->i", np.cross(a - c, p - c), unit) / area2
        w = 1.0 - u - v
        inside = (height < tolerance) & (u >= -1e-6) & (v >= -1e-6) & (w >= -1e-6)
        out.append(bool(inside.any()))
    return np.array(out)


def hand_box_corners(hand, opening: float) -> list[np.ndarray]:
    """The open hand's boxes (fingers at +/- opening/2, palm behind), as 8 corners each, in the
    gripper frame; written from docs/plan.md, independently of the core."""
    l, t, w = hand.finger_length, hand.finger_thickness, hand.finger_width
    x0, x1 = -l + w / 2, w / 2
    boxes = []
    if hand.kind == "parallel_jaw":
        fingers = [(opening / 2, opening / 2 + t, 0.0), (-opening / 2 - t, -opening / 2, 0.0)]
    else:
        s = hand.inter_finger_distance / 2
        fingers = [(-opening / 2 - t, -opening / 2, 0.0), (opening / 2, opening / 2 + t, s), (opening / 2, opening / 2 + t, -s)]
    for y0, y1, z in fingers:
        boxes.append((x0, x1, y0, y1, z - w / 2, z + w / 2))
    if hand.palm is not None:
        px, py, pz = hand.palm.size
        boxes.append((x0 - px, x0, -py / 2, py / 2, -pz / 2, pz / 2))
    return [np.array([[a, b, c] for a in box[0:2] for b in box[2:4] for c in box[4:6]]) for box in boxes]


def test_contacts_lie_on_the_surface_and_widths_fit_the_stroke(cup: dict) -> None:
    surface = trimesh.load(str(OBJECTS / "cup.obj"), force="mesh")
    hand = load_hand("generic")
    assert len(cup["grasps"]) > 20
    points = np.array([p for g in cup["grasps"] for p in g["contacts"]])
    assert on_surface(np.asarray(surface.vertices), np.asarray(surface.faces), points).all()
    # and a point off the surface is caught
    assert not on_surface(np.asarray(surface.vertices), np.asarray(surface.faces), points[:1] + 1e-4)[0]
    for g in cup["grasps"]:
        assert hand.min_opening - 1e-9 <= g["contact_span"] <= hand.max_opening + 1e-9
        # width is the opening the hand arrives with (GraspNet's meaning), never past the stroke.
        assert g["contact_span"] - 1e-9 <= g["width"] <= hand.max_opening + 1e-9
        along = np.asarray(g["contacts"]) @ np.asarray(g["closing_axis"])
        assert along.max() - along.min() == pytest.approx(g["contact_span"], abs=1e-12)
        for n in g["normals"]:
            assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-9)


def test_poses_are_rigid_and_consistent(cup: dict) -> None:
    for g in cup["grasps"]:
        T = np.asarray(g["T_object_gripper"])
        R = T[:3, :3]
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) == pytest.approx(1.0, abs=1e-9)
        assert np.allclose(T[3], [0, 0, 0, 1])
        assert np.allclose(R[:, 0], g["approach_axis"]) and np.allclose(R[:, 1], g["closing_axis"])
        assert np.allclose(T[:3, 3], g["position"])
        x, y, z, w = g["quat_xyzw"]
        assert w >= 0
        q = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        assert np.allclose(q, R, atol=1e-9)


def test_the_via_posture_clears_the_object(cup: dict) -> None:
    """Seed 000 section 6.2.4.1: back along the approach until the fingertips clear the object by
    the hand's safety margin."""
    hand = load_hand("generic")
    vertices = load_mesh(str(OBJECTS / "cup.obj")).vertices
    for g in cup["grasps"]:
        via = np.asarray(g["via_posture"]["T_object_gripper"])
        T = np.asarray(g["T_object_gripper"])
        x = T[:3, 0]
        assert np.allclose(via[:3, :3], T[:3, :3])
        assert np.allclose(T[:3, 3] - via[:3, 3], g["via_posture"]["distance"] * x)
        fingertips = via[:3, 3] @ x + hand.finger_width / 2
        assert (vertices @ x).min() - fingertips == pytest.approx(hand.safety_margin, abs=1e-9) or (
            vertices @ x
        ).min() - fingertips > hand.safety_margin


@pytest.mark.parametrize("name,hand", [("cup", "generic"), ("pill_box", "generic"), ("plate", "ramcip"), ("bar_lying", "panda")])
def test_only_strategies_touch_the_support(name: str, hand: str) -> None:
    document = planned(name, hand)
    h = load_hand(hand)
    assert document["grasps"]
    for g in document["grasps"]:
        T = np.asarray(g["T_object_gripper"])
        # The approach never comes from under the table.
        assert T[2, 0] <= 0.05
        lowest = [(T[:3, :3] @ c.T).T[:, 2].min() + T[2, 3] for c in hand_box_corners(h, g["width"])]
        palm_and_fingers = lowest if g["uses_support"] is False else lowest[len(lowest) - 1 :] if h.palm else []
        assert min(palm_and_fingers, default=1.0) >= -1e-6, (g["strategy"], lowest)
        if g["uses_support"]:
            # Strategies' fingers may touch the table, not go through it.
            assert min(lowest) >= -1e-3 - 1e-9
            assert g["strategy"] in ("alpha", "beta", "gamma")


def test_the_pill_box_gets_strategy_alpha() -> None:
    document = planned("pill_box")
    assert document["object"]["strategy"] == "alpha"
    alpha = [g for g in document["grasps"] if g["strategy"] == "alpha"]
    assert alpha and all(g["uses_support"] for g in alpha)
    # Palm down, fingertips on the table, closing across the box.
    for g in alpha:
        assert np.allclose(g["approach_axis"], [0, 0, -1], atol=1e-9)
        assert abs(g["closing_axis"][2]) < 1e-9
    assert any(g["scores"]["force_closure"] for g in alpha)


def test_the_plate_gets_strategy_beta() -> None:
    document = planned("plate", "ramcip")
    assert document["object"]["strategy"] == "beta"
    beta = [g for g in document["grasps"] if g["strategy"] == "beta"]
    assert beta and all(g["uses_support"] for g in beta)
    held = [g for g in beta if g["scores"]["force_closure"]]
    assert held, "no beta pinch of the rim holds"
    best = max(held, key=lambda g: g["scores"]["score"])
    # The thumb (first contact) under the rim lip, the two fingers on it: the rim is 4.6-5.1 cm up.
    contacts = np.asarray(best["contacts"])
    assert contacts[0, 2] < contacts[1:, 2].min()
    assert np.all(contacts[:, 2] > 0.04)
    assert np.all(np.hypot(contacts[:, 0], contacts[:, 1]) > 0.09)
    # The best grasp of the whole plan uses the strategy.
    assert document["grasps"][0]["strategy"] == "beta"


def test_a_lying_bar_is_grasped_from_above_across_its_width() -> None:
    document = planned("bar_lying")
    best = document["grasps"][0]
    assert best["strategy"] == "rule:elongated"
    assert np.allclose(best["approach_axis"], [0, 0, -1], atol=1e-6)
    assert abs(best["closing_axis"][0]) < 1e-6  # across the 30 cm long axis (x)
    assert best["contact_span"] == pytest.approx(0.04, abs=1e-6)
    assert best["scores"]["force_closure"]


def test_the_sphere_gets_a_tripod_with_the_eq_6_11_opening_angle() -> None:
    document = planned("sphere", "barrett")
    hand = load_hand("barrett")
    best = document["grasps"][0]
    assert best["strategy"] == "rule:tripod"
    assert len(best["contacts"]) == 3 and best["scores"]["force_closure"]
    # D of eq. 6.11 is the mean of the principal extents (analyze's), about the 8 cm diameter.
    from graspy.analysis import analyze

    diameter = float(np.mean(analyze(load_mesh(str(OBJECTS / "sphere.obj")), hand=hand).extents))
    assert diameter == pytest.approx(0.08, rel=0.01)
    assert best["finger_spread"] == pytest.approx((diameter - hand.inter_finger_distance) / diameter, rel=1e-12)
    # From above, through the centre of mass.
    assert np.allclose(best["approach_axis"], [0, 0, -1], atol=1e-6)
    # A parallel jaw cannot abduct fingers: it opposes across the sphere instead.
    assert all(g["strategy"] != "rule:tripod" for g in planned("sphere", "generic", samples=50)["grasps"])


def test_the_cups_top_grasps_are_in_force_closure(cup: dict) -> None:
    top = cup["grasps"][:5]
    assert all(g["scores"]["force_closure"] for g in top)
    assert all(g["approach_axis"][2] < -0.3 for g in top)


def test_ranking_is_by_the_documented_weighted_score(cup: dict) -> None:
    weights = cup["planning"]["weights"]
    diagonal = float(np.linalg.norm(np.ptp(load_mesh(str(OBJECTS / "cup.obj")).vertices, axis=0)))
    scores = [g["scores"] for g in cup["grasps"]]
    for s in scores:
        expected = (
            weights["force_closure"] * s["force_closure"]
            + weights["epsilon"] * s["epsilon"]
            + weights["com_distance"] * (1 - min(s["com_distance"] / diagonal, 1))
            + weights["margin"] * s["margin"]
            + weights["concavity"] * np.clip(s["concavity"], -1, 1)
            + weights["balance"] * s["balance"]
            + weights["pad_offset"] * (1 - min(s["pad_offset"], 1))
            + weights["contact_patch"] * s["contact_patch"]
            + weights["depth"] * np.clip(s["depth"] / (0.5 * load_hand("generic").finger_width), -1, 1)
            + weights["load"] * np.clip(-np.log10(s["load_ratio"]), -1, 2) / 2
            + weights["squeeze"] * np.clip(1 - s["squeeze_angle"] / np.arctan(cup["scoring"]["mu"]), -1, 1)
        )
        assert s["score"] == pytest.approx(expected, abs=1e-12)
    assert all(a["score"] >= b["score"] for a, b in zip(scores, scores[1:]))
    # Weights move the ranking: with only COM distance counted, the first grasp is the closest.
    only_com = {k: 0.0 for k in weights} | {"com_distance": 1.0}
    reranked = planned("cup", weights=only_com)
    assert reranked["grasps"][0]["scores"]["com_distance"] == pytest.approx(min(s["com_distance"] for s in scores), abs=1e-12)


def test_weights_come_from_the_hand_file_and_the_command_line(tmp_path: Path) -> None:
    text = (Path(__file__).resolve().parents[1] / "rust/graspy-core/hands/generic.toml").read_text()
    hand_file = tmp_path / "mine.toml"
    hand_file.write_text(text.replace('name = "generic"', 'name = "mine"') + "\n[weights]\nepsilon = 9.0\n")
    document = planned("block", str(hand_file), samples=100)
    assert document["planning"]["weights"]["epsilon"] == 9.0
    # The rest keep the core's defaults.
    from graspy import _core

    assert document["planning"]["weights"]["load"] == _core.default_weights()["load"]
    document = planned("block", str(hand_file), samples=100, weights={"epsilon": 2.0})
    assert document["planning"]["weights"]["epsilon"] == 2.0
    assert parse_weights("epsilon=2, margin=0") == {"epsilon": 2.0, "margin": 0.0}


def test_planning_is_deterministic_under_a_seed() -> None:
    args = ("plan", str(OBJECTS / "box_c.obj"), "-n", "300", "--json")
    first, again, other = run_cli(*args, "--seed", "4"), run_cli(*args, "--seed", "4"), run_cli(*args, "--seed", "5")
    assert first.code == 0 and first.stdout == again.stdout
    assert json.loads(first.stdout)["planning"]["seed"] == 4
    assert json.loads(first.stdout)["grasps"] != json.loads(other.stdout)["grasps"]


def test_output_is_a_valid_grasps_document(cup: dict) -> None:
    jsonschema.validate(cup, SCHEMA)
    assert cup["schema"] == "graspy.grasps" and cup["units"] == "m"
    assert cup["scoring"]["torsion"] == load_hand("generic").contact_torsion


def test_plan_into_score_reproduces_the_scores(tmp_path: Path) -> None:
    mesh = str(OBJECTS / "cup.obj")
    planned_out = run_cli("plan", mesh, "--top", "30", "--json")
    assert planned_out.code == 0, planned_out.stderr
    scored = run_cli("score", "-", "--object", mesh, "--json", stdin=planned_out.stdout)
    assert scored.code == 0, scored.stderr
    before, after = json.loads(planned_out.stdout)["grasps"], json.loads(scored.stdout)["grasps"]
    assert len(before) == len(after) == 30
    for b, a in zip(before, after):
        assert a["scores"]["force_closure"] == b["scores"]["force_closure"]
        assert a["scores"]["epsilon"] == pytest.approx(b["scores"]["epsilon"], abs=1e-9)
        assert a["scores"]["com_distance"] == pytest.approx(b["scores"]["com_distance"], abs=1e-12)
    # JSON Lines carry the same grasps.
    lines = run_cli("plan", mesh, "--top", "30", "--jsonl").stdout.splitlines()
    assert [json.loads(line) for line in lines] == before


def test_graspnet_rows_carry_the_poses_and_score_reads_them(tmp_path: Path, cup: dict) -> None:
    mesh = str(OBJECTS / "cup.obj")
    out = tmp_path / "grasps.npy"
    done = run_cli("plan", mesh, "--top", "10", "--format", "graspnet", "-o", str(out))
    assert done.code == 0, done.stderr
    rows = np.load(out)
    document = json.loads(run_cli("plan", mesh, "--top", "10", "--json").stdout)
    assert rows.shape == (10, 17)
    for row, g in zip(rows, document["grasps"]):
        T = np.asarray(g["T_object_gripper"])
        assert np.allclose(row[4:13].reshape(3, 3), T[:3, :3]) and np.allclose(row[13:16], T[:3, 3])
        # The score column in [0, 1], as graspnetAPI expects: the logistic of plan's score.
        assert row[0] == pytest.approx(graspnet_score(g["scores"]["score"])) and 0 < row[0] < 1
        assert row[1] == pytest.approx(g["width"])
    back = read_grasps(str(out))
    assert np.allclose(np.asarray(back.grasps[0]["pose"]), np.asarray(document["grasps"][0]["T_object_gripper"]))
    scored = run_cli("score", str(out), "--object", mesh, "--json")
    assert scored.code == 0, scored.stderr


def test_dexnet_vectors_rebuild_the_poses() -> None:
    mesh = str(OBJECTS / "cup.obj")
    done = run_cli("plan", mesh, "--top", "10", "--format", "dexnet", "--json")
    assert done.code == 0, done.stderr
    exported = json.loads(done.stdout)
    assert exported["format"] == "dexnet" and len(exported["fields"]) == 10
    document = json.loads(run_cli("plan", mesh, "--top", "10", "--json").stdout)
    for row, g in zip(np.asarray(exported["rows"]), document["grasps"]):
        # Dex-Net's ParallelJawPtGrasp3D.rotated_full_axis: x = cos(a) x0 + sin(a) z0, y = axis.
        center, axis, angle = row[0:3], row[3:6], row[7]
        x0, z0 = dexnet_unrotated_axes(axis)
        x = np.cos(angle) * x0 + np.sin(angle) * z0
        T = np.asarray(g["T_object_gripper"])
        assert np.allclose(center, T[:3, 3]) and np.allclose(axis, T[:3, 1]) and np.allclose(x, T[:3, 0], atol=1e-9)


def test_the_table_and_no_grasp_warning() -> None:
    done = run_cli("plan", str(OBJECTS / "cup.obj"), "--top", "3")
    best = json.loads(run_cli("plan", str(OBJECTS / "cup.obj"), "--top", "3", "--json").stdout)["grasps"][0]
    assert done.code == 0 and "graspy plan" in done.stdout and best["strategy"] in done.stdout
    # A 15 x 12 x 3 cm board lying flat: wider than the 10 cm stroke, and its 3 cm side cannot be
    # pinched without the palm hitting the table: a warning, not an error.
    done = run_cli("plan", str(OBJECTS / "box_flat_b.obj"), "-n", "100")
    assert done.code == 0 and "no feasible grasp" in done.stderr and done.stderr.count("\n") == 1


@pytest.mark.parametrize(
    "args,message",
    [
        (("--weights", "epsilom=2"), "unknown weight 'epsilom'"),
        (("--weights", "epsilon=x"), "needs a number"),
        (("-n", "0"), "at least 1"),
        (("--top", "-1"), "--top"),
        (("--mu", "nan"), "mu"),
        (("--hand", "nosuch"), "no such hand preset"),
        (("--torque-radius", "-1"), "torque radius"),
    ],
)
def test_bad_options_are_one_line_errors(args: tuple[str, ...], message: str) -> None:
    done = run_cli("plan", str(OBJECTS / "block.obj"), *args)
    assert done.code == 2, done
    assert message in done.stderr and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr


def test_bad_meshes_are_one_line_errors(tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.obj"
    garbage.write_bytes(b"\x00\xffnot a mesh\n")
    nan = tmp_path / "nan.obj"
    nan.write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    for path in (tmp_path / "missing.obj", garbage, nan):
        done = run_cli("plan", str(path))
        assert done.code == 2 and str(path.name) in done.stderr and done.stderr.count("\n") == 1, done
    # Output never overwrites the input.
    source = tmp_path / "block.obj"
    source.write_bytes((OBJECTS / "block.obj").read_bytes())
    done = run_cli("plan", str(source), "--json", "-o", str(source))
    assert done.code == 2 and source.read_bytes() == (OBJECTS / "block.obj").read_bytes()


@requires_real
@pytest.mark.real
@pytest.mark.slow
def test_every_real_mesh_gets_a_grasp_set_without_crashing() -> None:
    for path in sorted(REAL.iterdir()):
        if path.suffix not in (".obj", ".stl", ".ply"):
            continue
        done = run_cli("plan", str(path), "-n", "300", "--top", "5", "--json", "-qq")
        assert done.code in (0, 2), (path.name, done.stderr)
        assert "Traceback" not in done.stderr and "panicked" not in done.stderr
        if done.code == 0:
            document = json.loads(done.stdout)
            assert document["planning"]["stats"]["candidates"] > 0
        else:
            assert done.stderr.count("\n") == 1


def test_grasps_that_repeat_the_same_contacts_are_collapsed_into_the_best() -> None:
    mesh = load_mesh(str(OBJECTS / "block.obj"))
    every = plan(mesh, hand="panda", options=PlanOptions(samples=300, top=0, seed=2, diverse=0.0))
    default = plan(mesh, hand="panda", options=PlanOptions(samples=300, top=0, seed=2))
    coarse = plan(mesh, hand="panda", options=PlanOptions(samples=300, top=0, seed=2, diverse=0.01))

    def hausdorff(a: dict, b: dict) -> float:
        p, q = np.asarray(a["contacts"]), np.asarray(b["contacts"])
        d = np.linalg.norm(p[:, None] - q[None], axis=-1)
        return float(max(d.min(axis=1).max(), d.min(axis=0).max()))

    for doc, d in ((default, 0.001), (coarse, 0.01)):
        kept = doc["grasps"]
        assert doc["planning"]["stats"]["repeats"] == len(every["grasps"]) - len(kept) > 0
        # No two kept grasps close on the same contacts, and every collapsed one has a better
        # kept twin (the first of its kind in the full ranking is kept).
        for i, a in enumerate(kept):
            assert all(hausdorff(a, b) > d for b in kept[i + 1 :])
        assert kept[0]["scores"]["score"] == every["grasps"][0]["scores"]["score"]
    assert len(coarse["grasps"]) < len(default["grasps"]) < len(every["grasps"])
