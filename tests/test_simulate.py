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

from graspy import _core  # noqa: E402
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
    boxes = _core.hand_boxes(PANDA.to_json(), opening, 0.0)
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
    fingers = _core.hand_fingers(PANDA.to_json(), opening)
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
