"""The grasps file's validation lives in the core (graspy_core::grasps_file); its JSON Schema
(python/graspy/schemas/grasps.schema.json) documents the format. This corpus holds the two
together: every document is accepted or rejected alike by the core and by jsonschema plus the
checks a schema cannot state (kept here as plain Python, the reference)."""

from __future__ import annotations

import json
import math
from typing import Any

import jsonschema
import pytest
from graspy import _core
from graspy.grasps import parse_grasps, schema

EYE = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
TURNED = [[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.02], [0, 0, 0, 1]]
C2 = [[0.02, 0, 0], [-0.02, 0, 0]]
N2 = [[-1, 0, 0], [1, 0, 0]]


def semantics_reference(doc: dict[str, Any]) -> bool:
    """What the schema cannot state (as graspy checked it in Python before the core did)."""
    for g in doc["grasps"]:
        contacts = g.get("contacts")
        for key in ("normals", "tangents"):
            if key in g and contacts is not None and len(g[key]) != len(contacts):
                return False
        mu = g.get("mu")
        if isinstance(mu, list) and contacts is not None and len(mu) != len(contacts):
            return False
        if any(math.hypot(*n) == 0.0 for n in g.get("normals") or []):
            return False
        pose = g.get("pose", g.get("T_object_gripper"))
        if pose is not None:
            r = [row[:3] for row in pose[:3]]
            for a in range(3):
                for b in range(3):
                    if abs(sum(r[k][a] * r[k][b] for k in range(3)) - (a == b)) > 1e-6:
                        return False
            if [abs(x) for x in pose[3][:3]] != [0, 0, 0] or abs(pose[3][3] - 1) > 1e-12:
                return False
    return True


def reference_accepts(doc: Any) -> bool:
    return jsonschema.Draft202012Validator(schema()).is_valid(doc) and semantics_reference(doc)


def grasp(**keys: Any) -> dict[str, Any]:
    return {"grasps": [keys]}


# (name, document): valid and invalid alike, one rule or corner each.
CORPUS: list[tuple[str, Any]] = [
    ("empty list of grasps", {"grasps": []}),
    ("contacts only", grasp(contacts=C2)),
    ("contacts and normals", grasp(contacts=C2, normals=N2)),
    ("contacts, normals, tangents", grasp(contacts=C2, normals=N2, tangents=[[0, 1, 0], [0, 1, 0]])),
    ("pose only", grasp(pose=EYE)),
    ("T_object_gripper only", grasp(T_object_gripper=TURNED)),
    ("pose and width", grasp(pose=TURNED, width=0.08)),
    (
        "everything plan writes",
        {
            "schema": "graspy.grasps",
            "schema_version": 2,
            "units": "m",
            "frame": "object",
            "object": {"mesh": "cup.obj", "units": "mm", "center_of_mass": [0, 0, 0.05], "torque_radius": 0.05, "scale": 1.0},
            "gripper": "panda",
            "grasps": [
                {
                    "contacts": C2,
                    "normals": N2,
                    "pose": EYE,
                    "width": 0.08,
                    "opening": 0.08,
                    "contact_span": 0.04,
                    "labels": {"object_in_gripper": 1},
                    "pads": [{}],
                    "scores": {"epsilon": 0.1},
                    "mu": [0.5, 0.4],
                }
            ],
        },
    ),
    ("schema version 1", {"schema_version": 1, "grasps": []}),
    ("schema version 2.0", {"schema_version": 2.0, "grasps": []}),
    ("unknown keys everywhere", {"x": [1, {"y": None}], "object": {"colour": "red"}, "grasps": [{"contacts": C2, "id": "a", "z": {}}]}),
    ("mu a number", grasp(contacts=C2, mu=0.3)),
    ("mu zero", grasp(contacts=C2, mu=0)),
    ("integer coordinates", grasp(contacts=[[0, 0, 0]])),
    ("huge integer in a pass-through key", {"grasps": [{"contacts": C2, "id": 2**70}]}),
    ("a reflection (the closing model refuses it)", grasp(pose=[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]])),
    ("a pose and contacts", grasp(pose=EYE, contacts=C2)),
    ("width zero", grasp(pose=EYE, width=0)),
    # Invalid.
    ("not an object", [1, 2]),
    ("a string", "grasps"),
    ("no grasps key", {"object": {}}),
    ("grasps not a list", {"grasps": {"contacts": C2}}),
    ("a grasp not an object", {"grasps": [5]}),
    ("a grasp with nothing", grasp(id=3)),
    ("schema misnamed", {"schema": "graspy.analysis", "grasps": []}),
    ("schema version 7", {"schema_version": 7, "grasps": []}),
    ("schema version a string", {"schema_version": "2", "grasps": []}),
    ("schema version true", {"schema_version": True, "grasps": []}),
    ("units mm at the top", {"units": "mm", "grasps": []}),
    ("frame gripper", {"frame": "gripper", "grasps": []}),
    ("object a list", {"object": [], "grasps": []}),
    ("object mesh a number", {"object": {"mesh": 3}, "grasps": []}),
    ("object units inches", {"object": {"units": "in"}, "grasps": []}),
    ("object centre of mass of 2", {"object": {"center_of_mass": [0, 0]}, "grasps": []}),
    ("object torque radius 0", {"object": {"torque_radius": 0}, "grasps": []}),
    ("object scale negative", {"object": {"scale": -1}, "grasps": []}),
    ("gripper a number", {"gripper": 1, "grasps": []}),
    ("contacts empty", grasp(contacts=[])),
    ("contact of 2", grasp(contacts=[[0, 0]])),
    ("contact of 4", grasp(contacts=[[0, 0, 0, 0]])),
    ("contact with a string", grasp(contacts=[[0, 0, "0"]])),
    ("contact with null", grasp(contacts=[[0, 0, None]])),
    ("contact with a boolean", grasp(contacts=[[0, 0, True]])),
    ("contacts not a list", grasp(contacts="here")),
    ("normals fewer than contacts", grasp(contacts=C2, normals=[[1, 0, 0]])),
    ("tangents more than contacts", grasp(contacts=C2, tangents=[[0, 1, 0]] * 3)),
    ("a zero normal", grasp(contacts=C2, normals=[[0, 0, 0], [1, 0, 0]])),
    ("normal of 2", grasp(contacts=C2, normals=[[1, 0], [1, 0, 0]])),
    ("mu negative", grasp(contacts=C2, mu=-0.1)),
    ("mu list too short", grasp(contacts=C2, mu=[0.5])),
    ("mu list with a negative", grasp(contacts=C2, mu=[0.5, -1])),
    ("mu a string", grasp(contacts=C2, mu="0.5")),
    ("pose of 3 rows", grasp(pose=EYE[:3])),
    ("pose row of 3", grasp(pose=[[1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])),
    ("pose not orthonormal", grasp(pose=[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])),
    ("pose last row", grasp(pose=[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]])),
    ("pose with a string", grasp(pose=[[1, 0, 0, "0"], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])),
    ("T_object_gripper not orthonormal", grasp(T_object_gripper=[[1, 1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])),
    (
        "pose good, T_object_gripper bad (pose wins)",
        grasp(pose=EYE, T_object_gripper=[[3, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
    ),
    ("width negative", grasp(pose=EYE, width=-0.01)),
    ("opening a string", grasp(pose=EYE, opening="wide")),
    ("contact span negative", grasp(contacts=C2, contact_span=-1)),
    ("labels a list", grasp(contacts=C2, labels=[1])),
    ("scores a number", grasp(contacts=C2, scores=0.5)),
    ("pads an object", grasp(contacts=C2, pads={})),
    ("the second grasp bad", {"grasps": [{"contacts": C2}, {"contacts": [[0, 0]]}]}),
]


def test_the_corpus_is_broad() -> None:
    verdicts = [reference_accepts(doc) for _, doc in CORPUS]
    assert len(CORPUS) >= 40 and sum(verdicts) >= 15 and len(verdicts) - sum(verdicts) >= 40
    assert len({name for name, _ in CORPUS}) == len(CORPUS)


@pytest.mark.parametrize(("name", "doc"), CORPUS, ids=[name for name, _ in CORPUS])
def test_the_core_accepts_what_the_schema_accepts(name: str, doc: Any) -> None:
    problem = _core.validate_grasps(json.dumps(doc))
    assert (problem is None) == reference_accepts(doc), problem


@pytest.mark.parametrize(
    ("name", "doc"), [c for c in CORPUS if reference_accepts(c[1]) and c[1]["grasps"]], ids=lambda x: x if isinstance(x, str) else ""
)
def test_valid_grasps_read_as_a_list_as_one_grasp_and_as_json_lines(name: str, doc: Any) -> None:
    grasps = doc["grasps"]
    assert _core.validate_grasps(json.dumps(grasps), "grasps") is None
    assert _core.validate_grasps(json.dumps(grasps[0]), "grasp") is None
    lines = "\n".join(json.dumps(g) for g in grasps) + "\n"
    assert parse_grasps(lines, "g.jsonl").grasps == grasps


def test_messages_name_the_grasp_in_the_whole_file() -> None:
    assert _core.validate_grasps(json.dumps([{"contacts": C2}, {"contacts": [[0, 0]]}]), "grasps", 10_000) == (
        "grasps[10001].contacts[0]: expected 3 numbers, got 2"
    )
    assert _core.validate_grasps('{"grasps": [{"contacts": [[1e400, 0, 0]]}]}').startswith("not valid JSON: number out of range")
    with pytest.raises(ValueError, match="unknown shape"):
        _core.validate_grasps("{}", "table")
