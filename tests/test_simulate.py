"""graspy simulate: grasps executed in MuJoCo, checked against what physics says must happen.

Small generated meshes (a 5 cm cube, a 5 cm cylinder) and the Franka hand (`panda`: 8 cm stroke,
70 N per finger, pads 2 cm wide reaching 1 cm beyond the gripper origin). Each expected outcome
follows from statics, not from a previous run: a pad squeeze across parallel faces holds any
light object; squeezing a 90-degree edge (faces at 45 degrees to the closing axis, outside the
friction cone of mu = 0.5, 26.6 degrees) ejects it; a cylinder touched by the pads' edges 14 mm
off its axis meets them at 34 degrees, outside the cone; an object whose weight exceeds the two
pads' friction 2 mu F slides out.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path
from typing import Any

import graspy
import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from oracles import box_mesh, prism_mesh, write_obj

mujoco = pytest.importorskip("mujoco")

from graspy.errors import InputError  # noqa: E402
from graspy.simulate import SIM_EXTRA_MESSAGE, SimOptions, collision_shape, mesh_key, model_at, simulate, simulate_document  # noqa: E402

CUBE = 0.05
RADIUS, HEIGHT = 0.025, 0.1
PANDA = graspy.load_hand("panda")


def pose(approach: Any, closing: Any, origin: Any) -> list[list[float]]:
    """T_object_gripper with x = approach, y = closing, z = x cross y, origin between the pads."""
    x = np.asarray(approach, float) / np.linalg.norm(approach)
    y = np.asarray(closing, float) / np.linalg.norm(closing)
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = x, y, np.cross(x, y), origin
    return t.tolist()


@pytest.fixture(scope="module", autouse=True)
def _cache(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """Decompositions go to a fresh cache, not the user's."""
    mp = pytest.MonkeyPatch()
    mp.setenv("GRASPY_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def cube(tmp_path_factory: pytest.TempPathFactory) -> tuple[graspy.Mesh, Path]:
    path = tmp_path_factory.mktemp("cube") / "cube.obj"
    write_obj(path, *box_mesh((CUBE, CUBE, CUBE), divisions=2))
    return graspy.load_mesh(path), path


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory: pytest.TempPathFactory) -> graspy.Mesh:
    path = tmp_path_factory.mktemp("cylinder") / "cylinder.obj"
    write_obj(path, *prism_mesh(64, RADIUS, HEIGHT, center=(0, 0, HEIGHT / 2)))
    return graspy.load_mesh(path)


S2 = math.sqrt(0.5)
#: On the cube (centred at the origin): the pads across two faces, from above and from the side;
#: the finger tips straddling the top edge along y, the gripper origin 4 mm inside the edge.
CUBE_FACES_TOP = pose([0, 0, -1], [0, 1, 0], [0, 0, 0.015])
CUBE_FACES_SIDE = pose([1, 0, 0], [0, 1, 0], [-0.01, 0, 0])
CUBE_EDGE_TIPS = pose([-S2, 0, -S2], [S2, 0, -S2], [CUBE / 2 - 0.004 * S2, 0, CUBE / 2 - 0.004 * S2])
IN_THE_AIR = pose([0, 0, -1], [0, 1, 0], [0, 0, 0.3])
#: A finger box 2.5 cm inside the cube: the open hand already intersects it.
FINGER_INSIDE = pose([0, 0, -1], [0, 1, 0], [0, 0.02, 0.015])


@pytest.fixture(scope="module")
def cube_outcomes(cube: tuple[graspy.Mesh, Path]) -> list[dict[str, Any] | None]:
    grasps = [{"pose": p} for p in (CUBE_FACES_TOP, CUBE_FACES_SIDE, CUBE_EDGE_TIPS, IN_THE_AIR, FINGER_INSIDE)]
    grasps.insert(2, {"contacts": [[0, -0.025, 0], [0, 0.025, 0]]})  # no pose: not simulated
    return simulate(grasps, cube[0], PANDA)


def test_a_box_held_by_the_pads_across_two_faces_is_held(cube_outcomes: list[dict[str, Any] | None]) -> None:
    for sim in cube_outcomes[:2]:
        assert sim is not None and sim["held"] and sim["reason"] is None, sim
        # it stays where the pads put it: well under a millimetre and a degree in the hand
        assert sim["displacement"] < 1e-3 and sim["rotation"] < 0.02, sim
        # each finger travelled from 4 cm to the cube's face, 2.5 cm from the centre
        assert sim["finger_travel"] == pytest.approx([0.015, 0.015], abs=1e-3)
        assert sim["sim_time"] > 1.0


def test_a_grasp_without_a_pose_gets_no_record(cube_outcomes: list[dict[str, Any] | None]) -> None:
    assert cube_outcomes[2] is None and len(cube_outcomes) == 6


def test_the_same_box_taken_by_the_finger_tips_at_an_edge_is_not_held(cube_outcomes: list[dict[str, Any] | None]) -> None:
    sim = cube_outcomes[3]
    assert sim is not None and not sim["held"] and sim["reason"] in ("no_contact", "slipped", "dropped"), sim


def test_a_grasp_in_the_air_has_no_contact(cube_outcomes: list[dict[str, Any] | None]) -> None:
    sim = cube_outcomes[4]
    assert sim is not None and sim["reason"] == "no_contact" and not sim["held"]
    # the fingers closed all the way (4 cm each), on nothing
    assert sim["finger_travel"] == pytest.approx([0.04, 0.04], abs=1e-3)
    assert sim["displacement"] is None


def test_an_open_hand_intersecting_the_object_is_refused(cube_outcomes: list[dict[str, Any] | None]) -> None:
    sim = cube_outcomes[5]
    assert sim is not None and sim["reason"] == "open_collision" and sim["sim_time"] == 0.0
    # finger 1's box spans y = -0.032 ... -0.02 (the gripper origin at y = 0.02): 5 mm deep
    assert sim["penetration"] > 0.004


def test_a_cylinder_held_through_its_axis_is_held_and_by_a_chord_far_off_it_is_not(cylinder: graspy.Mesh) -> None:
    top = HEIGHT - 0.01
    through_side = pose([1, 0, 0], [0, 1, 0], [0, 0, HEIGHT / 2])
    through_top = pose([0, 0, -1], [0, 1, 0], [0, 0, top])
    # from above, moved 24 mm along the pads' width: their near edges touch the cylinder 14 mm
    # off its axis, where its surface is 34 degrees off the closing axis (friction cone: 26.6)
    chord = pose([0, 0, -1], [0, 1, 0], [0.024, 0, top])
    held, held_top, off = simulate([{"pose": p} for p in (through_side, through_top, chord)], cylinder, PANDA)
    assert held is not None and held["held"], held
    assert held_top is not None and held_top["held"], held_top
    assert off is not None and not off["held"], off


def test_a_thumb_against_two_fingers_balances_the_squeeze(cylinder: graspy.Mesh) -> None:
    """Barrett: the two fingers (z = +-2.5 cm, along the cylinder's axis) close on their own, the
    thumb follows their mean and pushes with both their forces; the cylinder stays centred."""
    barrett = graspy.load_hand("barrett")
    model, _ = model_at(cylinder, barrett, IN_THE_AIR)
    assert np.asarray(model.actuator_forcerange)[:, 1].tolist() == [30.0, 15.0, 15.0]
    sim = simulate([{"pose": pose([1, 0, 0], [0, 1, 0], [0, 0, HEIGHT / 2])}], cylinder, barrett)[0]
    assert sim is not None and sim["held"], sim
    # each finger travels from 10 cm off the axis to the surface, 2.5 cm off it: 7.5 cm
    assert sim["finger_travel"] == pytest.approx([0.075, 0.075, 0.075], abs=1e-3)
    assert sim["displacement"] < 1e-3


def test_an_object_ten_times_too_heavy_for_the_grip_slips(cube: tuple[graspy.Mesh, Path]) -> None:
    mu = 0.5
    # the two pads hold at most 2 mu F = 70 N of weight: 7.1 kg
    heaviest = 2 * mu * PANDA.grip_force / 9.81
    light = simulate([{"pose": CUBE_FACES_TOP}], cube[0], PANDA, SimOptions(mu=mu, mass=0.5 * heaviest))[0]
    heavy = simulate([{"pose": CUBE_FACES_TOP}], cube[0], PANDA, SimOptions(mu=mu, mass=10 * heaviest))[0]
    # half the limit survives the lift (the shake's 3.6 m/s^2 may still shake it loose)
    assert light is not None and light["reason"] in (None, "dropped"), light
    assert heavy is not None and heavy["reason"] == "slipped", heavy
    assert heavy["displacement"] > SimOptions().max_displacement


def test_outcomes_are_identical_across_runs_and_worker_counts(cube: tuple[graspy.Mesh, Path], cylinder: graspy.Mesh) -> None:
    grasps = [{"pose": p} for p in (CUBE_FACES_SIDE, CUBE_EDGE_TIPS, IN_THE_AIR)]
    tilted = np.asarray(CUBE_FACES_TOP)
    tilted[:3, 3] += [0.004, -0.003, 0.006]  # an off-centre grasp: the fingers arrive at different times
    grasps.append({"pose": tilted.tolist()})
    first = simulate(grasps, cube[0], PANDA)
    again = simulate(grasps, cube[0], PANDA)
    parallel = simulate(grasps, cube[0], PANDA, SimOptions(workers=2))
    assert first == again == parallel  # every number, not only held/reason


def test_the_document_records_the_protocol(cube: tuple[graspy.Mesh, Path]) -> None:
    grasp_set = graspy.grasps.parse_grasps(json.dumps({"gripper": "panda", "grasps": [{"pose": CUBE_FACES_TOP}]}), "g.json")
    document = simulate_document(grasp_set, cube[0])
    block = document["simulation"]
    assert block["hand"] == "panda" and block["grip_force"] == 70.0 and block["mu"] == 0.5
    assert block["mujoco_version"] == mujoco.__version__
    assert block["object"]["mass"] == pytest.approx(1000 * CUBE**3)
    assert block["collision"]["method"] == "convex_hull" and block["collision"]["parts"] == 1
    assert (
        block["held"] == 1 and block["simulated"] == 1 and set(block["reasons"]) == {"open_collision", "no_contact", "slipped", "dropped"}
    )
    assert block["protocol"]["timestep"] == SimOptions().timestep
    assert set(document["grasps"][0]["sim"]) >= {"held", "reason", "displacement", "rotation", "sim_time", "finger_travel"}


# -- the model: graspy's mass properties and graspy's hand, exactly -------------------------------


def test_the_object_body_has_graspys_mass_and_inertia(tmp_path: Path) -> None:
    mesh = graspy.load_mesh(OBJECTS / "cup.obj")
    a = graspy.analyze(mesh, density=700.0)
    model, data = model_at(mesh, "panda", IN_THE_AIR, options=SimOptions(density=700.0))
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    assert model.body_mass[body] == pytest.approx(a.mass, rel=1e-12)
    assert data.xipos[body] == pytest.approx(a.center_of_mass, abs=1e-12)  # the object frame is the world at the start
    rotation = data.ximat[body].reshape(3, 3)
    inertia = rotation @ np.diag(model.body_inertia[body]) @ rotation.T
    assert inertia == pytest.approx(a.inertia, rel=1e-6, abs=1e-12)  # about the centre of mass, mesh frame
    # a given mass scales the inertia with it
    model2, _ = model_at(mesh, "panda", IN_THE_AIR, options=SimOptions(mass=2.0))
    assert model2.body_mass[body] == 2.0
    assert model2.body_inertia[body] == pytest.approx(model.body_inertia[body] * 2.0 / a.mass, rel=1e-6)


@pytest.mark.parametrize("opening", [0.08, 0.05])
def test_the_hand_is_where_graspys_hand_model_puts_it(cube: tuple[graspy.Mesh, Path], opening: float) -> None:
    grasp = np.asarray(pose([0.3, -0.2, -1.0], [0.0, 1.0, -0.2], [0.01, -0.02, 0.2]))
    grasp[:3, 1] -= grasp[:3, 0] * (grasp[:3, 0] @ grasp[:3, 1])
    grasp[:3, 1] /= np.linalg.norm(grasp[:3, 1])
    grasp[:3, 2] = np.cross(grasp[:3, 0], grasp[:3, 1])
    model, data = model_at(cube[0], PANDA, grasp.tolist(), opening=opening)
    boxes = PANDA.core.boxes(opening, 0.0)
    names = ["finger0", "finger1", "palm"]
    for name, box in zip(names, boxes):
        geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        c, s = math.cos(box[6]), math.sin(box[6])
        roll = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        assert data.geom_xpos[geom] == pytest.approx(grasp[:3, :3] @ box[:3] + grasp[:3, 3], abs=1e-9), name
        assert data.geom_xmat[geom].reshape(3, 3) == pytest.approx(grasp[:3, :3] @ roll, abs=1e-9), name
        assert model.geom_size[geom] == pytest.approx(box[3:6], abs=1e-12), name
        # The boxes resist no torsion (a corner or an edge of a finger); their pads do.
        assert model.geom_friction[geom][:2] == pytest.approx([0.5, 0.0])
    for i, box in enumerate(boxes[:2]):
        pad = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"pad{i}")
        assert model.geom_friction[pad][:2] == pytest.approx([0.5, PANDA.contact_torsion])
        # On the inner face (towards the other finger), inset 2.5 mm from the tip and the sides,
        # 0.5 mm proud: in the gripper frame its face is 0.5 mm nearer the other finger.
        inner = box[1] - np.sign(box[1]) * box[4]
        local = np.linalg.solve(grasp[:3, :3], data.geom_xpos[pad] - grasp[:3, 3])
        assert abs(local[1]) == pytest.approx(abs(inner), abs=1e-9)
        assert model.geom_size[pad] == pytest.approx([box[3] - 0.00125, 0.0005, box[5] - 0.0025], abs=1e-12)
        assert local[0] == pytest.approx(box[0] - 0.00125, abs=1e-9)
    # the fingers close along the core's closing directions
    fingers = PANDA.core.fingers(opening)
    for i, finger in enumerate(fingers):
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"finger{i}")
        assert data.xaxis[joint] == pytest.approx(grasp[:3, :3] @ finger[3:6], abs=1e-9)
    assert np.asarray(model.actuator_forcerange).tolist() == [[-70.0, 70.0], [-70.0, 70.0]]


def test_the_convex_parts_sit_where_the_mesh_is(cube: tuple[graspy.Mesh, Path]) -> None:
    model, data = model_at(cube[0], PANDA, IN_THE_AIR)
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "object0")
    mesh_id = model.geom_dataid[geom]
    start, count = model.mesh_vertadr[mesh_id], model.mesh_vertnum[mesh_id]
    local = model.mesh_vert[start : start + count]
    world = local @ data.geom_xmat[geom].reshape(3, 3).T + data.geom_xpos[geom]
    assert world.min(axis=0) == pytest.approx([-CUBE / 2] * 3, abs=1e-9)
    assert world.max(axis=0) == pytest.approx([CUBE / 2] * 3, abs=1e-9)


# -- the collision shape ------------------------------------------------------------------------


def test_a_non_convex_mesh_is_decomposed_once_and_cached(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRASPY_CACHE_DIR", str(tmp_path))
    cup = graspy.load_mesh(OBJECTS / "cup.obj")
    first = collision_shape(cup)
    assert first.method == "coacd" and len(first.parts) > 4 and not first.cached
    second = collision_shape(cup)
    assert second.cached and second.key == first.key
    assert all(np.array_equal(a, b) for a, b in zip(first.parts, second.parts))
    assert [p.name for p in (tmp_path / "collision").iterdir()] == [f"{first.key}.npz"]  # written atomically: no temporary left
    # the parts cover the cup: every vertex lies in (or within 1 mm of) one of them
    from scipy.spatial import ConvexHull

    points = cup.vertices
    inside = np.zeros(len(points), dtype=bool)
    for part in first.parts:
        planes = ConvexHull(part).equations
        inside |= np.all(points @ planes[:, :3].T + planes[:, 3] <= 1e-3, axis=1)
    assert inside.all()
    # another setting, another key
    other = collision_shape(cup, SimOptions(coacd_threshold=0.2))
    assert other.key != first.key and not other.cached


def test_without_coacd_the_decomposition_falls_back_to_vhacd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRASPY_CACHE_DIR", str(tmp_path))
    monkeypatch.setitem(sys.modules, "coacd", None)
    cup = graspy.load_mesh(OBJECTS / "cup.obj")
    installed = importlib.util.find_spec("vhacdx") is not None
    with monkeypatch.context() as neither:
        neither.setitem(sys.modules, "vhacdx", None)
        with pytest.raises(InputError, match=r"cup.obj: the convex decomposition needs coacd \(or vhacdx\)"):
            collision_shape(cup)
    if not installed:
        pytest.skip("vhacdx is not installed (it is the fallback, in no extra)")
    shape = collision_shape(cup)
    assert shape.method == "vhacd" and len(shape.parts) > 4
    assert collision_shape(cup).cached


def test_a_convex_mesh_is_its_own_hull(cylinder: graspy.Mesh) -> None:
    shape = collision_shape(cylinder)
    assert shape.method == "convex_hull" and len(shape.parts) == 1 and shape.key == ""


def test_the_cache_key_is_the_content_and_the_settings(cube: tuple[graspy.Mesh, Path]) -> None:
    v, f = cube[0].vertices, cube[0].faces
    key = mesh_key(v, f, {"threshold": 0.05})
    assert key == mesh_key(v.copy(), f.copy(), {"threshold": 0.05})
    moved = v.copy()
    moved[0, 0] += 1e-9
    assert len({key, mesh_key(moved, f, {"threshold": 0.05}), mesh_key(v, f, {"threshold": 0.1})}) == 3


# -- options, errors and the missing extra ------------------------------------------------------


def test_options_out_of_range_are_one_line_input_errors(cube: tuple[graspy.Mesh, Path]) -> None:
    bad = [
        (SimOptions(mu=-0.1), "--mu"),
        (SimOptions(workers=0), "--workers"),
        (SimOptions(timestep=0.004), "twice the time step"),
        (SimOptions(mass=0.0), "--mass"),
        (SimOptions(solimp=(0.9, 1.5, 0.001, 0.5, 2.0)), "--solimp"),
    ]
    for options, words in bad:
        with pytest.raises(InputError, match=words):
            simulate([{"pose": CUBE_FACES_TOP}], cube[0], PANDA, options)
    with pytest.raises(InputError, match="opening 0.2 m is outside"):
        simulate([{"pose": CUBE_FACES_TOP, "opening": 0.2}], cube[0], PANDA)


def test_without_the_extra_simulate_says_which_to_install(cube: tuple[graspy.Mesh, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(InputError) as error:
        simulate([{"pose": CUBE_FACES_TOP}], cube[0], PANDA)
    assert str(error.value) == SIM_EXTRA_MESSAGE == "graspy simulate needs the sim extra: pip install 'graspy[sim]'"


def test_the_cli_without_the_extra_exits_2_with_one_line(
    cube: tuple[graspy.Mesh, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from graspy.cli import run

    grasps = tmp_path / "g.json"
    grasps.write_text(json.dumps({"grasps": [{"pose": CUBE_FACES_TOP}]}), encoding="utf-8")
    monkeypatch.setitem(sys.modules, "mujoco", None)
    code = run(["simulate", str(grasps), "--object", str(cube[1])])
    err = capsys.readouterr().err
    assert code == 2 and err == f"graspy: error: {SIM_EXTRA_MESSAGE}\n"


def test_cli_errors_are_one_line_with_status_2(cube: tuple[graspy.Mesh, Path], tmp_path: Path) -> None:
    grasps = tmp_path / "g.json"
    grasps.write_text(json.dumps({"grasps": [{"pose": CUBE_FACES_TOP}]}), encoding="utf-8")
    cases = [
        ([str(tmp_path / "missing.json")], "missing.json: cannot read file: no such file"),
        ([str(grasps)], "g.json: no object mesh: pass --object MESH"),
        ([str(grasps), "--object", str(tmp_path / "nothing.obj")], "nothing.obj"),
        ([str(grasps), "--object", str(cube[1]), "--workers", "0"], "--workers must be at least 1"),
        ([str(grasps), "--object", str(cube[1]), "--solref", "0.004"], "--solref must be 2 numbers"),
        ([str(grasps), "--object", str(cube[1]), "--mass", "1", "--density", "500"], "choose one of --density and --mass"),
        ([str(grasps), "--object", str(cube[1]), "--json", "--jsonl"], "choose one of --json and --jsonl"),
        ([str(grasps), "--object", str(cube[1]), "-o", str(grasps)], "refusing to overwrite an input file"),
    ]
    for args, words in cases:
        done = run_cli("simulate", *args)
        assert done.code == 2, (args, done)
        assert words in done.stderr and done.stderr.startswith("graspy: error: ") and done.stderr.count("\n") == 1, (args, done.stderr)
        assert done.stdout == ""


def test_cli_adds_a_sim_record_to_each_grasp(cube: tuple[graspy.Mesh, Path], tmp_path: Path) -> None:
    document = {
        "gripper": "panda",
        "object": {"mesh": str(cube[1])},
        "grasps": [{"pose": CUBE_FACES_TOP, "note": "kept"}, {"pose": IN_THE_AIR}],
    }
    text = json.dumps(document)
    done = run_cli("simulate", "-", "--json", stdin=text)
    assert done.code == 0, done.stderr
    out = json.loads(done.stdout)
    assert [g["sim"]["held"] for g in out["grasps"]] == [True, False]
    assert out["grasps"][0]["note"] == "kept" and out["grasps"][1]["sim"]["reason"] == "no_contact"
    assert out["simulation"]["held"] == 1 and out["simulation"]["reasons"]["no_contact"] == 1
    lines = run_cli("simulate", "-", "--jsonl", stdin=text)
    assert lines.code == 0 and [json.loads(line)["sim"]["held"] for line in lines.stdout.splitlines()] == [True, False]
    table = run_cli("simulate", "-", stdin=text)
    assert table.code == 0 and "held 1 of 2" in table.stdout and "1 no_contact" in table.stdout


# -- the final state and its pictures -------------------------------------------------------------


def _relative_motion(sim: dict[str, Any], com: np.ndarray) -> tuple[float, float]:
    """The object's displacement (its centre of mass) and rotation in the hand since the fingers
    closed, recomputed from the record's poses."""
    hand, obj, closed = (np.asarray(sim[k]) for k in ("hand_pose", "object_pose", "closed_pose"))
    in_hand = np.linalg.inv(hand) @ obj
    moved = np.linalg.norm((in_hand[:3, :3] @ com + in_hand[:3, 3]) - (closed[:3, :3] @ com + closed[:3, 3]))
    turn = closed[:3, :3].T @ in_hand[:3, :3]
    return float(moved), math.acos(max(-1.0, min(1.0, (np.trace(turn) - 1.0) / 2.0)))


@pytest.fixture(scope="module")
def cube_document(cube: tuple[graspy.Mesh, Path]) -> dict[str, Any]:
    """Held, taken at an edge, in the air, refused: with the document's simulation block."""
    grasps = [{"pose": p} for p in (CUBE_FACES_TOP, CUBE_EDGE_TIPS, IN_THE_AIR, FINGER_INSIDE)]
    return simulate_document(grasps, cube[0], PANDA)


def test_a_held_grasps_final_poses_moved_the_object_with_the_hand(cube_document: dict[str, Any]) -> None:
    sim = cube_document["grasps"][0]["sim"]
    assert sim["held"]
    start = np.asarray(CUBE_FACES_TOP)
    hand, obj = np.asarray(sim["hand_pose"]), np.asarray(sim["object_pose"])
    # the hand ends where the lift took it (the shake ends where it began), within the weld's lag
    lift = SimOptions().lift_height
    assert hand[:3, 3] - start[:3, 3] == pytest.approx([0.0, 0.0, lift], abs=0.006)
    # and the object moved with it: the lift height up, the same way as the hand, hardly turned
    assert obj[:3, 3] == pytest.approx(hand[:3, 3] - start[:3, 3], abs=1e-3)
    assert obj[2, 3] == pytest.approx(lift, abs=0.006)
    assert np.linalg.inv(hand) @ obj == pytest.approx(np.linalg.inv(start), abs=0.02)
    # the record's displacement and rotation are the poses' own
    com = np.asarray(cube_document["simulation"]["object"]["center_of_mass"])
    moved, turned = _relative_motion(sim, com)
    assert moved == pytest.approx(sim["displacement"], abs=1e-9)
    assert turned == pytest.approx(sim["rotation"], abs=1e-6)
    # both pads touch the cube's faces at y = +-2.5 cm (in the cube's frame) at the end
    points = np.asarray(sim["contact_points"])
    local = (points - obj[:3, 3]) @ obj[:3, :3]
    assert len(points) >= 2 and set(np.sign(np.round(local[:, 1], 3))) == {-1.0, 1.0}
    assert np.abs(np.abs(local[:, 1]) - CUBE / 2) == pytest.approx(np.zeros(len(local)), abs=1e-3)


def test_failed_grasps_record_where_they_ended(cube_document: dict[str, Any], cube: tuple[graspy.Mesh, Path]) -> None:
    in_air = cube_document["grasps"][2]["sim"]
    # closed on nothing, gravity still off: the cube never moved, no contact, no reference
    assert in_air["reason"] == "no_contact" and in_air["closed_pose"] is None and in_air["contact_points"] == []
    assert in_air["object_pose"] == np.eye(4).tolist()
    refused = cube_document["grasps"][3]["sim"]
    # refused at the start: the hand where the grasp put it, the penetrating contacts recorded
    assert refused["reason"] == "open_collision" and refused["finger_travel"] == [0.0, 0.0]
    assert np.asarray(refused["hand_pose"]) == pytest.approx(np.asarray(FINGER_INSIDE), abs=1e-12)
    assert len(refused["contact_points"]) > 0
    # too heavy: it slid out of the hand, down, by more than the threshold, as the record says
    mu = 0.5
    heavy = simulate([{"pose": CUBE_FACES_TOP}], cube[0], PANDA, SimOptions(mu=mu, mass=20 * mu * PANDA.grip_force / 9.81))[0]
    assert heavy is not None and heavy["reason"] == "slipped"
    com = np.zeros(3)  # the cube's centre of mass is its origin
    moved, _ = _relative_motion(heavy, com)
    assert moved == pytest.approx(heavy["displacement"], abs=1e-9) and moved > SimOptions().max_displacement
    hand, obj, closed = (np.asarray(heavy[k]) for k in ("hand_pose", "object_pose", "closed_pose"))
    carried = hand @ closed  # where the object would be had it stayed in the hand
    assert obj[2, 3] < carried[2, 3] - SimOptions().max_displacement


def test_pictures_of_held_and_failed_grasps(cube_document: dict[str, Any], cube: tuple[graspy.Mesh, Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")
    from graspy import sim_view

    png, page = tmp_path / "sim.png", tmp_path / "sim.html"
    sim_view.write_png(cube_document, cube[0], PANDA, png, inputs=[cube[1]], indices=[0, 1, 3])
    sim_view.write_html(cube_document, cube[0], PANDA, page, inputs=[cube[1]], top=0)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image

    with Image.open(png) as image:
        assert image.size[0] > 800 and len(image.convert("RGB").getcolors(1 << 20) or []) > 50  # three panels, not blank
        pixels = np.asarray(image.convert("RGB"), dtype=int)
    # coloured by the outcome (the titles and the boxes): a held grasp green, failed ones red
    assert (np.abs(pixels - [44, 160, 44]).sum(axis=2) < 60).sum() > 500
    assert (np.abs(pixels - [214, 39, 40]).sum(axis=2) < 60).sum() > 500
    text = page.read_text(encoding="utf-8")
    assert "<html>" in text[:100] and "plotly" in text and "<script src=" not in text
    assert "#0 held" in text and "#3 open_collision" in text and '"scene4"' in text
    fig = sim_view.figure(cube_document, cube[0], PANDA, indices=[0, 3])
    names = [t.name for t in fig.data]
    assert names == ["object #0", "hand #0", "contacts #0", "centre of mass #0", "object #3", "hand #3", "contacts #3", "centre of mass #3"]
    assert fig.data[1].color == sim_view.HELD_COLOR and fig.data[5].color == sim_view.FAILED_COLOR
    assert {fig.data[0].scene, fig.data[4].scene} == {"scene", "scene2"}
    # the object drawn at its final pose: lifted with the hand
    assert min(fig.data[0].z) == pytest.approx(SimOptions().lift_height - CUBE / 2, abs=0.006)
    with pytest.raises(InputError, match="grasp #9: out of range"):
        sim_view.panels(cube_document, cube[0], PANDA, indices=[9])
    with pytest.raises(InputError, match="refusing to overwrite an input file"):
        sim_view.write_png(cube_document, cube[0], PANDA, cube[1], inputs=[cube[1]], indices=[0])


def test_cli_draws_the_chosen_grasps(cube: tuple[graspy.Mesh, Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")
    document = {
        "gripper": "panda",
        "object": {"mesh": str(cube[1])},
        "grasps": [{"pose": p} for p in (CUBE_FACES_TOP, IN_THE_AIR, CUBE_FACES_SIDE)],
    }
    grasps = tmp_path / "g.json"
    grasps.write_text(json.dumps(document), encoding="utf-8")
    png, page = tmp_path / "why.png", tmp_path / "why.html"
    done = run_cli("simulate", str(grasps), "--index", "0,1", "--png", str(png), "--view", str(page), "--json")
    assert done.code == 0, done.stderr
    out = json.loads(done.stdout)
    assert ["sim" in g for g in out["grasps"]] == [True, True, False] and out["simulation"]["indices"] == [0, 1]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "#1 no_contact" in page.read_text(encoding="utf-8")
    table = run_cli("simulate", str(grasps), "--index", "1", "-q")
    assert table.code == 0 and "1 of 1" not in table.stdout and "2 not chosen by --index skipped" in table.stdout


def test_cli_picture_errors_are_one_line(
    cube: tuple[graspy.Mesh, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from graspy.cli import run

    grasps = tmp_path / "g.json"
    grasps.write_text(json.dumps({"grasps": [{"pose": CUBE_FACES_TOP}]}), encoding="utf-8")
    base = ["simulate", str(grasps), "--object", str(cube[1])]
    for args, words in (
        (["--png", str(grasps)], "g.json: refusing to overwrite an input file"),
        (["--view", str(cube[1])], "cube.obj: refusing to overwrite an input file"),
        (["--index", "3"], "g.json: --index 3: the file has 1 grasps"),
        (["--index", "-1"], "--index must be grasp positions"),
    ):
        code = run(base + args)
        err = capsys.readouterr().err
        assert code == 2 and err.startswith("graspy: error: ") and words in err and err.count("\n") == 1, (args, err)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    code = run(base + ["--png", str(tmp_path / "x.png")])
    err = capsys.readouterr().err
    assert code == 2 and err == "graspy: error: a PNG picture needs matplotlib, which is not installed: pip install 'graspy[view]'\n"
    assert not (tmp_path / "x.png").exists()
