"""`graspy convert` and `graspy score --scale` from the command line: a planned grasp set sent
through ACRONYM's HDF5 and back keeps its poses; bad targets are one line and exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import OBJECTS

pytest.importorskip("h5py")


def test_plan_to_acronym_and_back_keeps_the_poses(cli, tmp_path: Path) -> None:
    planned = cli("plan", str(OBJECTS / "cup.obj"), "--hand", "panda", "--top", "8", "--json")
    assert planned.code == 0, planned.stderr
    h5 = tmp_path / "cup.h5"
    to_h5 = cli("convert", "-", str(h5), stdin=planned.stdout)
    assert to_h5.code == 0, to_h5.stderr
    back = tmp_path / "cup.json"
    assert cli("convert", str(h5), str(back)).code == 0
    before = [np.array(g["T_object_gripper"]) for g in json.loads(planned.stdout)["grasps"]]
    after = [np.array(g["T_object_gripper"]) for g in json.loads(back.read_text())["grasps"]]
    assert len(after) == len(before) == 8
    assert max(np.abs(a - b).max() for a, b in zip(after, before)) < 1e-12
    # The ACRONYM file scores with the mesh it names, as the planned document does.
    scored = cli("score", str(h5), "--object", str(OBJECTS / "cup.obj"), "--json")
    assert scored.code == 0, scored.stderr
    contacts = [g["contacts"] for g in json.loads(scored.stdout)["grasps"]]
    planned_contacts = [g["contacts"] for g in json.loads(planned.stdout)["grasps"]]
    assert np.abs(np.array(contacts) - np.array(planned_contacts)).max() < 1e-9


def test_convert_refuses_its_input_and_unknown_formats(cli, tmp_path: Path) -> None:
    src = tmp_path / "g.json"
    src.write_text(json.dumps({"grasps": [{"contacts": [[0, 0, 0], [0, 0.01, 0]]}]}))
    same = cli("convert", str(src), str(src))
    assert same.code == 2 and str(src) in same.stderr and len(same.stderr.strip().splitlines()) == 1
    unknown = cli("convert", str(src), str(tmp_path / "g.xyz"))
    assert unknown.code == 2 and "g.xyz" in unknown.stderr and "Traceback" not in unknown.stderr


def test_score_scale_multiplies_the_mesh(cli, tmp_path: Path) -> None:
    doc = {"grasps": [{"contacts": [[0.025, 0.0, 0.0], [-0.025, 0.0, 0.0]], "normals": [[-1, 0, 0], [1, 0, 0]]}]}
    path = tmp_path / "g.json"
    path.write_text(json.dumps(doc))
    block = str(OBJECTS / "block.obj")
    plain = cli("score", str(path), "--object", block, "--json")
    doubled = cli("score", str(path), "--object", block, "--scale", "2", "--json")
    assert plain.code == 0 and doubled.code == 0, plain.stderr + doubled.stderr
    # The torque radius is the largest vertex distance from the centre of mass: twice as far.
    r1 = json.loads(plain.stdout)["scoring"]["torque_radius"]
    r2 = json.loads(doubled.stdout)["scoring"]["torque_radius"]
    assert r2 == pytest.approx(2 * r1, rel=1e-12)
    bad = cli("score", str(path), "--object", block, "--scale", "-1")
    assert bad.code == 2 and "--scale" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
