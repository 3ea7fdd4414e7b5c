"""graspy score: the grasps file format, normals from the mesh, jaws closed against the mesh,
pass-through of unknown keys, exit codes and bad grasps files."""

from __future__ import annotations

import json
from pathlib import Path

import graspy
import jsonschema
import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from graspy.grasps import parse_grasps, schema
from graspy.quality import evaluate, torque_radius
from graspy.score import ScoreOptions, score_grasps

BLOCK = OBJECTS / "block.obj"  # 5 cm cube, x, y in [-0.025, 0.025], z in [0, 0.05]

GRASPS = {
    "grasps": [
        {"contacts": [[0.025, 0.0, 0.02], [-0.025, 0.0, 0.02]], "id": "pinch", "extra": {"kept": [1, 2]}},
        {"contacts": [[0.025, 0.0, 0.02], [-0.0125, 0.025, 0.02], [-0.0125, -0.025, 0.02]], "mu": 0.8},
        {"pose": [[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0.02], [0, 0, 0, 1]], "width": 0.08},
        {"pose": [[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.02], [0, 0, 0, 1]], "width": 0.08},
    ]
}


def write(tmp_path: Path, data: object, name: str = "grasps.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


def test_schema_is_a_valid_json_schema() -> None:
    jsonschema.Draft202012Validator.check_schema(schema())


def test_score_adds_scores_and_passes_everything_else_through(tmp_path: Path) -> None:
    path = write(tmp_path, GRASPS)
    result = run_cli("score", str(path), "--object", str(BLOCK), "--json")
    assert result.code == 0, result.stderr
    assert result.stderr == ""
    doc = json.loads(result.stdout)
    assert doc["schema"] == "graspy.grasps" and doc["schema_version"] == 2
    g = doc["grasps"]
    assert g[0]["id"] == "pinch" and g[0]["extra"] == {"kept": [1, 2]}
    # Normals from the mesh: the faces' inward normals.
    np.testing.assert_allclose(g[0]["normals"], [[-1, 0, 0], [1, 0, 0]], atol=1e-12)
    # Two hard contacts: rank 5, no force closure, epsilon 0 (not -1, not an error).
    assert g[0]["scores"]["rank"] == 5 and not g[0]["scores"]["force_closure"] and g[0]["scores"]["epsilon"] == 0
    assert g[1]["scores"]["force_closure"] and g[1]["scores"]["epsilon"] > 0
    # A pose closed against the cube: contacts on the y faces, inward normals, at the centre of
    # each pad's patch: the 5 cm fingers reach from their tip at z = 0.01 past the top (z = 0.05),
    # so the patch is z in [0.01, 0.05].
    np.testing.assert_allclose(g[2]["contacts"], [[0, 0.025, 0.03], [0, -0.025, 0.03]], atol=1e-12)
    np.testing.assert_allclose(g[2]["normals"], [[0, -1, 0], [0, 1, 0]], atol=1e-12)
    # A pose that misses the object has no contacts.
    assert g[3]["scores"] == {"force_closure": False, "epsilon": 0.0, "rank": 0, "contacts_found": False, "open_collision": False}
    assert doc["scoring"]["torque_radius"] > 0


def test_scores_equal_the_quality_api(tmp_path: Path) -> None:
    mesh = graspy.load_mesh(BLOCK)
    grasp_set = parse_grasps(json.dumps(GRASPS), "inline")
    # The volume (the whole hull) is computed when asked for (docs/quality.md).
    doc = score_grasps(grasp_set, mesh, ScoreOptions(metrics="default,volume"))
    g = doc["grasps"][1]
    com = graspy.analyze(mesh).center_of_mass
    q = evaluate(np.array([g["contacts"]]), np.array([g["normals"]]), center=com, torque_radius=torque_radius(mesh, com), mu=0.8)
    assert g["scores"]["epsilon"] == pytest.approx(float(q.epsilon[0]), rel=1e-12)
    assert g["scores"]["volume"] == pytest.approx(float(q.volume[0]), rel=1e-12)
    # The seed 000 criteria: the thumb-to-fingers axis runs along x at z = 0.02, 5 mm below the COM.
    assert g["scores"]["com_distance"] == pytest.approx(0.005, abs=1e-12)


def test_stdin_and_jsonl(tmp_path: Path) -> None:
    lines = "\n".join(json.dumps(g) for g in GRASPS["grasps"][:2]) + "\n"
    result = run_cli("score", "-", "--object", str(BLOCK), "--jsonl", stdin=lines)
    assert result.code == 0, result.stderr
    out = [json.loads(line) for line in result.stdout.splitlines()]
    assert len(out) == 2 and all("scores" in g for g in out)


def test_object_from_the_file_and_table(tmp_path: Path) -> None:
    doc = dict(GRASPS, object={"mesh": str(BLOCK)})
    result = run_cli("score", str(write(tmp_path, doc)))
    assert result.code == 0, result.stderr
    assert "FC" in result.stdout and "4 grasps" in result.stdout


def test_min_epsilon_exit_status(tmp_path: Path) -> None:
    path = write(tmp_path, GRASPS)
    ok = run_cli("score", str(path), "--object", str(BLOCK), "--min-epsilon", "0.01", "--json")
    assert ok.code == 0
    failing = run_cli("score", str(path), "--object", str(BLOCK), "--min-epsilon", "0.9", "--json")
    assert failing.code == 1
    assert json.loads(failing.stdout)["grasps"]
    assert "no grasp reaches epsilon 0.9" in failing.stderr


def test_without_a_mesh_the_frame_must_be_given(tmp_path: Path) -> None:
    doc = {
        "object": {"center_of_mass": [0, 0, 0.025], "torque_radius": 0.05},
        "grasps": [{"contacts": [[0.025, 0, 0.02], [-0.025, 0, 0.02]], "normals": [[-1, 0, 0], [1, 0, 0]]}],
    }
    result = run_cli("score", str(write(tmp_path, doc)), "--json")
    assert result.code == 0, result.stderr
    missing = run_cli("score", str(write(tmp_path, {"grasps": doc["grasps"]}, "bare.json")), "--json")
    assert missing.code == 2 and "--object" in missing.stderr


BAD = [
    ("empty.json", "", "empty"),
    ("garbage.json", "{{{ not json", "not valid JSON"),
    ("nan.json", '{"grasps": [{"contacts": [[NaN, 0, 0]]}]}', "NaN is not valid JSON"),
    ("shape.json", '{"grasps": [{"contacts": [[0, 0]]}]}', "grasps[0].contacts[0]"),
    ("nothing.json", '{"grasps": [{"id": 3}]}', "grasps[0]"),
    ("normals.json", '{"grasps": [{"contacts": [[0,0,0],[1,0,0]], "normals": [[1,0,0]]}]}', "normals: 1 entries for 2 contacts"),
    ("zero.json", '{"grasps": [{"contacts": [[0,0,0]], "normals": [[0,0,0]]}]}', "cannot be zero"),
    ("pose.json", '{"grasps": [{"pose": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}', "not orthonormal"),
    ("version.json", '{"schema_version": 7, "grasps": []}', "schema_version"),
    ("lines.jsonl", '{"contacts": [[0,0,0]]}\n{"contacts": oops}\n', "line 2"),
]


@pytest.mark.parametrize(("name", "text", "expected"), BAD, ids=[b[0] for b in BAD])
def test_bad_grasps_files(tmp_path: Path, name: str, text: str, expected: str) -> None:
    result = run_cli("score", str(write(tmp_path, text, name)), "--object", str(BLOCK))
    assert result.code == 2, result.stderr
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspy: error: "), result.stderr
    assert name in lines[0] and expected in lines[0], lines[0]


def test_missing_grasps_file() -> None:
    result = run_cli("score", "nope.json", "--object", str(BLOCK))
    assert result.code == 2 and "nope.json: cannot read file: no such file" in result.stderr


def test_graspnet_arrays_are_scored_as_they_are(tmp_path: Path) -> None:
    # Two GraspNet rows on the cube: closing along y at mid-height, 6 cm open; one far away.
    rows = []
    for x in (0.0, 0.5):
        r = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float)  # approach -z (from above), close along y
        rows.append([0.9, 0.06, 0.02, 0.02, *r.reshape(9), x, 0.0, 0.025, 3])
    path = tmp_path / "grasps.npy"
    np.save(path, np.array(rows))
    result = run_cli("score", str(path), "--object", str(BLOCK), "--json", "--torsion", "0.005")
    assert result.code == 0, result.stderr
    g = json.loads(result.stdout)["grasps"]
    # The patch of each 5 cm finger: from its tip at z = 0.015 to the cube's top at z = 0.05.
    np.testing.assert_allclose(g[0]["contacts"], [[0, 0.025, 0.0325], [0, -0.025, 0.0325]], atol=1e-12)
    assert g[0]["graspnet"] == {"score": 0.9, "height": 0.02, "depth": 0.02, "object_id": 3}
    assert g[0]["scores"]["force_closure"]  # soft fingers resist the torsion two hard points cannot
    assert g[1]["scores"]["contacts_found"] is False
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((2, 5)))
    failed = run_cli("score", str(bad), "--object", str(BLOCK))
    assert failed.code == 2 and "(N, 17)" in failed.stderr and failed.stderr.count("\n") == 1
