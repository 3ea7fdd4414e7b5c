"""Other tools' grasp files (graspy.datasets): ACRONYM/GraspGen HDF5 made here with h5py (the
ACRONYM example data is held back), Dex-Net vectors read back, GraspNet's score column in
[0, 1], and convert between every format, with one-line errors naming the file."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import graspy
import numpy as np
import pytest
from conftest import OBJECTS
from graspy import datasets
from graspy.errors import GraspsFileError, GraspyError, InputError
from graspy.export import graspnet_score, to_dexnet, to_graspnet
from graspy.grasps import load_object_mesh, read_grasps
from graspy.hands import load_hand
from graspy.score import ScoreOptions, score_grasps

h5py = pytest.importorskip("h5py")

CUP = OBJECTS / "cup.obj"
BLOCK = OBJECTS / "block.obj"  # 5 cm cube, x, y in [-0.025, 0.025], z in [0, 0.05]


@pytest.fixture(scope="module")
def planned() -> dict:
    mesh = graspy.load_mesh(str(CUP))
    return graspy.plan(mesh, hand="panda", options=graspy.PlanOptions(samples=300, top=25, seed=3))


def _poses(grasps: list[dict]) -> np.ndarray:
    return np.array([g.get("T_object_gripper", g.get("pose")) for g in grasps], dtype=float)


def _acronym_file(path: Path, transforms: np.ndarray, *, labels=None, mesh: str | None = None, scale: float | None = None) -> Path:
    """An ACRONYM grasp file as the data set lays it out."""
    with h5py.File(path, "w") as h5:
        h5["grasps/transforms"] = transforms
        if labels is not None:
            h5["grasps/qualities/flex/object_in_gripper"] = np.asarray(labels, dtype=float)
            h5["grasps/qualities/flex/object_motion_during_shaking_linear"] = np.linspace(0, 1, len(labels))
        if mesh is not None:
            h5["object/file"] = mesh.encode()
        if scale is not None:
            h5["object/scale"] = scale
        h5["object/density"] = 150.0
        h5["object/friction"] = 1.0
        h5["gripper/type"] = b"panda"
    return path


def test_the_frame_conversion_by_hand() -> None:
    # An ACRONYM grasp from above: approach (its z) along world -z, fingers closing along world
    # x, so its y = z cross x = -y; its origin (the hand's base) 0.1034 m above the pads.
    top = np.eye(4)
    top[:3, :3] = np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]])
    top[:3, 3] = [0.0, 0.0, 0.04 + 0.1034]
    T = datasets.acronym_to_graspy(top)
    np.testing.assert_allclose(T[:3, 0], [0, 0, -1], atol=1e-15)  # graspy's approach: world -z
    np.testing.assert_allclose(T[:3, 1], [1, 0, 0], atol=1e-15)  # closing: world x
    np.testing.assert_allclose(T[:3, 2], np.cross(T[:3, 0], T[:3, 1]), atol=1e-15)
    np.testing.assert_allclose(T[:3, 3], [0, 0, 0.04], atol=1e-15)  # the pads' centre
    assert datasets.ACRONYM_TCP_OFFSET == 0.1034
    np.testing.assert_allclose(datasets.graspy_to_acronym(T), top, atol=1e-15)
    # Closed on the cube, the pads meet its x faces at the pads' centre height.
    grasp_set = datasets.grasps_from_acronym(_bytes_of(top[None]), "top.h5")
    scored = score_grasps(grasp_set, graspy.load_mesh(str(BLOCK)))
    contacts = np.asarray(scored["grasps"][0]["contacts"])
    np.testing.assert_allclose(sorted(contacts[:, 0]), [-0.025, 0.025], atol=1e-12)
    # ... at the pads' height: the patch is z in [0.03, 0.05] (tip to the cube's top), its
    # centroid 0.04 to a cell of the pad's grid.
    np.testing.assert_allclose(contacts[:, 1], [0, 0], atol=1e-12)
    np.testing.assert_allclose(contacts[:, 2], [0.04, 0.04], atol=5e-4)


def _bytes_of(transforms: np.ndarray, **keys: object) -> bytes:
    import io

    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as h5:
        h5["grasps/transforms"] = transforms
        for key, value in keys.items():
            h5[key.replace("__", "/")] = value
    return buffer.getvalue()


def test_an_acronym_file_reads_as_graspy_grasps(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    transforms = np.tile(np.eye(4), (3, 1, 1))
    for T in transforms:
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        T[:3, :3] = q * np.sign(np.linalg.det(q))
        T[:3, 3] = rng.normal(size=3) * 0.1
    (tmp_path / "meshes").mkdir()
    (tmp_path / "grasps").mkdir()
    (tmp_path / "meshes" / "cup.obj").write_bytes(CUP.read_bytes())
    path = _acronym_file(tmp_path / "grasps" / "cup.h5", transforms, labels=[1, 0, 1], mesh="meshes/cup.obj", scale=0.5)
    grasp_set = read_grasps(path)
    assert grasp_set.format == "acronym" and grasp_set.document["gripper"] == "panda"
    assert grasp_set.scale == 0.5 and grasp_set.document["object"]["mesh"] == "meshes/cup.obj"
    # ACRONYM's layout: grasps/ beside meshes/, object/file relative to the data set's root.
    assert grasp_set.mesh_path() is not None and grasp_set.mesh_path().resolve() == (tmp_path / "meshes" / "cup.obj").resolve()
    assert grasp_set.document["acronym"]["object"] == {"density": 150.0, "friction": 1.0}
    for T, g, held in zip(transforms, grasp_set.grasps, [1, 0, 1]):
        np.testing.assert_allclose(g["T_object_gripper"], T @ np.asarray(datasets.ACRONYM_TO_GRASPY), atol=1e-15)
        assert g["width"] == 0.08
        assert g["labels"]["object_in_gripper"] == held and isinstance(g["labels"]["object_in_gripper"], int)
        assert 0.0 <= g["labels"]["object_motion_during_shaking_linear"] <= 1.0
    # The mesh the grasps are on: the file's, times object/scale.
    mesh = load_object_mesh(grasp_set)
    assert mesh is not None and mesh.scale == 0.5
    np.testing.assert_allclose(mesh.vertices.max(axis=0), graspy.load_mesh(str(CUP)).vertices.max(axis=0) * 0.5, atol=1e-12)


def test_planned_grasps_written_as_acronym_close_on_the_same_contacts(tmp_path: Path, planned: dict) -> None:
    (tmp_path / "plan.json").write_text(json.dumps(planned))
    out = tmp_path / "cup.h5"
    assert datasets.convert(tmp_path / "plan.json", out).format == "json"
    with h5py.File(out, "r") as h5:
        transforms = h5["grasps/transforms"][()]
        assert transforms.shape == (len(planned["grasps"]), 4, 4)
        assert h5["gripper/type"][()] == b"panda" and h5["object/scale"][()] == 1.0
        # ACRONYM's frame: its z is graspy's approach x, its x graspy's closing y.
        P = _poses(planned["grasps"])
        np.testing.assert_allclose(transforms[:, :3, 2], P[:, :3, 0], atol=1e-15)
        np.testing.assert_allclose(transforms[:, :3, 0], P[:, :3, 1], atol=1e-15)
        np.testing.assert_allclose(transforms[:, :3, 3] + 0.1034 * transforms[:, :3, 2], P[:, :3, 3], atol=1e-15)
    back = read_grasps(out)
    assert back.mesh_path() is not None and back.mesh_path().resolve() == CUP.resolve()
    assert np.abs(_poses(back.grasps) - _poses(planned["grasps"])).max() <= 1e-12
    # Scored from the poses alone, read back from ACRONYM: the contacts plan found.
    mesh = graspy.load_mesh(str(CUP))
    scored = score_grasps(back, mesh, ScoreOptions(hand="panda", torsion=planned["scoring"]["torsion"]))
    for p, s in zip(planned["grasps"], scored["grasps"]):
        assert np.abs(np.asarray(s["contacts"]) - np.asarray(p["contacts"])).max() <= 1e-9
        assert s["scores"]["score"] == pytest.approx(p["scores"]["score"], rel=1e-9, abs=1e-12)


def test_acronym_grasps_fully_open_close_as_graspy_poses_do(tmp_path: Path, planned: dict) -> None:
    # A real ACRONYM file has no opening: the Franka hand arrives at 8 cm. The same poses at 8 cm
    # in graspy's own document close on the same contacts.
    transforms = datasets.graspy_to_acronym(_poses(planned["grasps"]))
    path = _acronym_file(tmp_path / "cup.h5", transforms, labels=[1] * len(transforms), mesh=str(CUP))
    back = read_grasps(path)
    assert {g["width"] for g in back.grasps} == {0.08}
    mesh = graspy.load_mesh(str(CUP))
    options = ScoreOptions(hand="panda")
    mine = graspy.grasps.parse_grasps(
        json.dumps({"gripper": "panda", "grasps": [{"T_object_gripper": g["T_object_gripper"], "width": 0.08} for g in planned["grasps"]]}),
        "mine.json",
    )
    a, b = score_grasps(back, mesh, options), score_grasps(mine, mesh, options)
    for x, y in zip(a["grasps"], b["grasps"]):
        assert x["scores"].get("contacts_found", True) == y["scores"].get("contacts_found", True)
        if "contacts" in y:
            assert np.abs(np.asarray(x["contacts"]) - np.asarray(y["contacts"])).max() <= 1e-9
    assert a["grasps"][0]["labels"] == {"object_in_gripper": 1, "object_motion_during_shaking_linear": 0.0}


def test_the_acronym_round_trip_is_exact_and_keeps_the_labels(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    transforms = np.tile(np.eye(4), (40, 1, 1))
    for T in transforms:
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        T[:3, :3] = q * np.sign(np.linalg.det(q))
        T[:3, 3] = rng.uniform(-0.2, 0.2, size=3)
    labels = rng.integers(0, 2, size=40)
    first = _acronym_file(tmp_path / "a.h5", transforms, labels=labels, mesh="m.obj", scale=0.0137)
    datasets.convert(first, tmp_path / "b.json")
    datasets.convert(tmp_path / "b.json", tmp_path / "c.h5")
    with h5py.File(tmp_path / "c.h5", "r") as h5:
        assert np.abs(h5["grasps/transforms"][()] - transforms).max() <= 1e-12
        np.testing.assert_array_equal(h5["grasps/qualities/flex/object_in_gripper"][()], labels)
        assert h5["object/scale"][()] == 0.0137 and h5["object/density"][()] == 150.0
        assert h5["object/file"][()].decode() == "m.obj"  # not found: kept as the source gave it
        assert "grasps/graspy" not in h5  # every opening is the Franka's 8 cm


def test_acronym_labels_from_simulate_and_hands_it_refuses(tmp_path: Path, planned: dict) -> None:
    document = {"gripper": "panda", "grasps": [{**g, "sim": {"held": i % 2 == 0}} for i, g in enumerate(planned["grasps"][:4])]}
    (tmp_path / "sim.json").write_text(json.dumps(document))
    datasets.convert(tmp_path / "sim.json", tmp_path / "sim.h5")
    with h5py.File(tmp_path / "sim.h5", "r") as h5:
        np.testing.assert_array_equal(h5["grasps/qualities/flex/object_in_gripper"][()], [1, 0, 1, 0])
    (tmp_path / "generic.json").write_text(json.dumps({**document, "gripper": "generic"}))
    with pytest.raises(InputError, match=r"generic\.json: an ACRONYM file holds Franka hand grasps; these grasps' gripper is 'generic'"):
        datasets.convert(tmp_path / "generic.json", tmp_path / "g.h5")
    assert not (tmp_path / "g.h5").exists()
    with pytest.raises(GraspsFileError, match=r"x\.h5: gripper/type 'robotiq_2f_85'"):
        datasets.grasps_from_acronym(_bytes_of(np.eye(4)[None], gripper__type=b"robotiq_2f_85"), "x.h5")


def test_the_scale_applies_to_the_documents_own_mesh(tmp_path: Path) -> None:
    mesh = graspy.load_mesh(str(BLOCK))
    document = {"object": {"mesh": str(BLOCK), "scale": 2.0}, "grasps": [{"contacts": [[0.05, 0, 0.04], [-0.05, 0, 0.04]]}]}
    (tmp_path / "g.json").write_text(json.dumps(document))
    grasp_set = read_grasps(tmp_path / "g.json")
    scored = score_grasps(grasp_set, mesh)
    # Normals from the doubled cube: the contacts lie on its faces at x = +-0.05.
    np.testing.assert_allclose(scored["grasps"][0]["normals"], [[-1, 0, 0], [1, 0, 0]], atol=1e-12)
    # Unscaled, the contacts lie 2.5 cm off the cube's faces, and score says so.
    with pytest.warns(UserWarning, match="contacts_on_surface false"):
        unscaled = score_grasps(read_grasps_unscaled(tmp_path), mesh)
    assert scored["scoring"]["torque_radius"] == pytest.approx(2 * unscaled["scoring"]["torque_radius"])
    assert scored["grasps"][0]["scores"]["contacts_on_surface"] and not unscaled["grasps"][0]["scores"]["contacts_on_surface"]
    # A mesh loaded with its own scale is the object as it is.
    assert graspy.grasps.object_mesh(grasp_set, graspy.load_mesh(str(BLOCK), scale=1.0)).scale == 1.0
    with pytest.raises(InputError, match="a mesh scale must be a finite number above 0"):
        mesh.scaled(-1.0)


def read_grasps_unscaled(tmp_path: Path):
    document = json.loads((tmp_path / "g.json").read_text())
    document["object"].pop("scale")
    (tmp_path / "u.json").write_text(json.dumps(document))
    return read_grasps(tmp_path / "u.json")


def test_dexnet_vectors_read_back_as_the_planned_poses(tmp_path: Path, planned: dict) -> None:
    hand = load_hand("panda")
    rows = to_dexnet(planned, hand)
    np.save(tmp_path / "d.npy", rows)
    back = read_grasps(tmp_path / "d.npy")
    assert back.format == "dexnet"
    assert np.abs(_poses(back.grasps) - _poses(planned["grasps"])).max() <= 1e-9
    assert [g["width"] for g in back.grasps] == pytest.approx([g["width"] for g in planned["grasps"]], abs=1e-15)
    # The JSON record `plan --format dexnet` prints reads back too, and convert writes either.
    (tmp_path / "d.json").write_text(json.dumps({"format": "dexnet", "fields": ["cx"], "rows": rows.tolist()}))
    assert np.abs(_poses(read_grasps(tmp_path / "d.json").grasps) - _poses(planned["grasps"])).max() <= 1e-9
    (tmp_path / "plan.json").write_text(json.dumps(planned))
    datasets.convert(tmp_path / "plan.json", tmp_path / "e.json", to="dexnet")
    assert json.loads((tmp_path / "e.json").read_text())["format"] == "dexnet"
    assert np.abs(_poses(read_grasps(tmp_path / "e.json").grasps) - _poses(planned["grasps"])).max() <= 1e-9
    scored = score_grasps(back, graspy.load_mesh(str(CUP)), ScoreOptions(hand=hand, torsion=planned["scoring"]["torsion"]))
    for p, s in zip(planned["grasps"], scored["grasps"]):
        assert np.abs(np.asarray(s["contacts"]) - np.asarray(p["contacts"])).max() <= 1e-9


def test_graspnet_scores_lie_in_0_1_in_plans_order(planned: dict) -> None:
    rows = to_graspnet(planned, load_hand("panda"))
    raw = [g["scores"]["score"] for g in planned["grasps"]]
    assert max(raw) > 1.0  # plan's rank score is not in [0, 1]
    assert ((rows[:, 0] > 0) & (rows[:, 0] < 1)).all()
    # The column is plan's p_hold: the logistic of the rank score plus the fitted intercept.
    np.testing.assert_allclose(rows[:, 0], [g["scores"]["p_hold"] for g in planned["grasps"]], rtol=1e-15)
    np.testing.assert_allclose(rows[:, 0], [1 / (1 + math.exp(-(s - 1.83))) for s in raw], rtol=1e-12)
    order = np.argsort(raw, kind="stable")
    assert (np.diff(rows[order, 0]) >= 0).all()
    assert graspnet_score(1.83) == 0.5 and graspnet_score(-1000.0) == 0.0 and graspnet_score(1000.0) == 1.0
    # The reader takes the pose and width, never the score: rows with any score read alike.
    changed = rows.copy()
    changed[:, 0] = 0.123
    a = graspy.grasps.grasps_from_graspnet(rows, "a.npy")
    b = graspy.grasps.grasps_from_graspnet(changed, "b.npy")
    assert [g["pose"] for g in a] == [g["pose"] for g in b] and [g["width"] for g in a] == [g["width"] for g in b]


@pytest.mark.parametrize("fmt", ["json", "jsonl", "graspnet", "dexnet", "acronym"])
def test_convert_between_every_format_keeps_the_poses(tmp_path: Path, planned: dict, fmt: str) -> None:
    (tmp_path / "plan.json").write_text(json.dumps(planned))
    suffix = {"json": ".json", "jsonl": ".jsonl", "graspnet": ".npy", "dexnet": ".npy", "acronym": ".h5"}[fmt]
    middle = tmp_path / f"middle{suffix}"
    datasets.convert(tmp_path / "plan.json", middle, to=fmt)
    for again, name in (("json", "back.json"), ("acronym", "back.h5"), ("graspnet", "back.npy"), ("jsonl", "back.jsonl")):
        datasets.convert(middle, tmp_path / name, to=again, hand="panda")
        back = read_grasps(tmp_path / name)
        assert np.abs(_poses(back.grasps) - _poses(planned["grasps"])).max() <= 1e-9, (fmt, again)
        assert [g["width"] for g in back.grasps] == pytest.approx([g["width"] for g in planned["grasps"]], abs=1e-12)


def test_convert_never_overwrites_its_input_and_writes_nothing_on_error(tmp_path: Path, planned: dict) -> None:
    src = tmp_path / "plan.json"
    src.write_text(json.dumps(planned))
    before = src.read_bytes()
    with pytest.raises(InputError, match="plan.json: refusing to overwrite the input file"):
        datasets.convert(src, src)
    (tmp_path / "link.json").symlink_to(src)
    with pytest.raises(InputError, match="refusing to overwrite"):
        datasets.convert(src, tmp_path / "link.json")
    with pytest.raises(InputError, match=r"out\.txt: cannot tell the grasps format from the extension '\.txt'"):
        datasets.convert(src, tmp_path / "out.txt")
    with pytest.raises(InputError, match="unknown grasps format 'yaml'"):
        datasets.convert(src, tmp_path / "out.json", to="yaml")
    contacts_only = tmp_path / "contacts.json"
    contacts_only.write_text(json.dumps({"grasps": [{"contacts": [[0, 0, 0], [1, 0, 0]]}]}))
    with pytest.raises(InputError, match=r"contacts\.json: grasps\[0\] has no pose"):
        datasets.convert(contacts_only, tmp_path / "rows.npy")
    assert src.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["contacts.json", "link.json", "plan.json"]


def _one_line(error: pytest.ExceptionInfo, name: str) -> str:
    message = str(error.value)
    assert "\n" not in message and message.startswith(name), message
    assert isinstance(error.value, GraspyError)
    return message


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("missing_transforms", "no 'grasps/transforms' in the file"),
        ("wrong_shape", r"'grasps/transforms' must be \(N, 4, 4\), got \(2, 3, 4\)"),
        ("nan", r"grasps/transforms\[1\] holds NaN or infinite values"),
        ("not_rotation", r"grasps/transforms\[0\]: the rotation part is not a rotation"),
        ("labels_shape", "'grasps/qualities/flex/object_in_gripper' must be 2 numbers"),
        ("scale", "'object/scale' must be above 0"),
        ("not_hdf5", "not an HDF5 file"),
        ("empty", "not an HDF5 file"),
        ("missing", "cannot read file: no such file"),
    ],
)
def test_bad_acronym_files_are_one_line_errors_naming_the_file(tmp_path: Path, case: str, expected: str) -> None:
    path = tmp_path / "bad.h5"
    good = np.tile(np.eye(4), (2, 1, 1))
    if case == "missing_transforms":
        with h5py.File(path, "w") as h5:
            h5["grasps/qualities/flex/object_in_gripper"] = [1.0, 0.0]
    elif case == "wrong_shape":
        with h5py.File(path, "w") as h5:
            h5["grasps/transforms"] = np.zeros((2, 3, 4))
    elif case == "nan":
        bad = good.copy()
        bad[1, 0, 3] = np.nan
        _acronym_file(path, bad)
    elif case == "not_rotation":
        bad = good.copy()
        bad[0, :3, :3] *= 2
        _acronym_file(path, bad)
    elif case == "labels_shape":
        with h5py.File(path, "w") as h5:
            h5["grasps/transforms"] = good
            h5["grasps/qualities/flex/object_in_gripper"] = [1.0, 0.0, 1.0]
    elif case == "scale":
        _acronym_file(path, good, scale=0.0)
    elif case == "not_hdf5":
        path.write_text(json.dumps({"grasps": []}))
    elif case == "empty":
        path.write_bytes(b"")
    with pytest.raises(GraspsFileError) as error:
        read_grasps(path)
    assert re.search(expected, _one_line(error, str(path)))


@pytest.mark.parametrize(
    ("rows", "expected"),
    [
        (np.zeros((2, 9)), r"must be \(N, 10\), got \(2, 9\)"),
        (np.array([[0, 0, 0, 0, 1, 0, 0.08, np.nan, 0.02, 0]]), "row 0 holds NaN or infinite values"),
        (np.array([[0, 0, 0, 0, 2, 0, 0.08, 0, 0.02, 0]]), "row 0: the closing axis must be a unit vector"),
    ],
)
def test_bad_dexnet_rows_are_one_line_errors(tmp_path: Path, rows: np.ndarray, expected: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"format": "dexnet", "rows": rows.tolist()}).replace("NaN", "1e999"))
    with pytest.raises(GraspsFileError, match=expected) as error:
        read_grasps(path)
    _one_line(error, str(path))


def test_without_h5py_the_message_names_the_extra(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "h5py", None)  # import h5py now raises ImportError
    with pytest.raises(InputError, match=r"pip install 'graspy\[datasets\]'"):
        read_grasps(tmp_path / "x.h5")
