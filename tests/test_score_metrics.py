"""graspy score --metrics / ScoreOptions.metrics: each metric present or absent as asked, its
value that of the full computation, the old --linf and --no-volume flags as aliases, bad names
rejected in one line."""

from __future__ import annotations

import json
from pathlib import Path

import graspy
import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from graspy.errors import InputError
from graspy.grasps import parse_grasps
from graspy.score import DEFAULT_METRICS, METRICS, POSE_SCORES, ScoreOptions, resolve_metrics, score_grasps

BLOCK = OBJECTS / "block.obj"
CONTACT_METRICS = ("force_closure", "epsilon", "rank", "volume", "epsilon_linf", "com_distance", "axis_alignment")
STATUS = {"contacts_found", "open_collision", "contacts_on_surface", "robust"}


def random_document(n: int = 12, seed: int = 5) -> dict:
    """Contacts on the cube's faces with their inward normals (a few in force closure), one pose
    that closes and one that misses."""
    rng = np.random.default_rng(seed)
    grasps = []
    for _ in range(n):
        contacts, normals = [], []
        for _ in range(3):
            axis, sign = int(rng.integers(3)), float(rng.choice([-1.0, 1.0]))
            p = rng.uniform(-0.025, 0.025, 3) + [0, 0, 0.025]
            p[axis] = (0.025 if axis == 2 else 0.0) + 0.025 * sign
            nrm = np.zeros(3)
            nrm[axis] = -sign
            contacts.append(p.tolist())
            normals.append(nrm.tolist())
        grasps.append({"contacts": contacts, "normals": normals})
    grasps.append({"pose": [[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0.02], [0, 0, 0, 1]], "width": 0.08})
    grasps.append({"pose": [[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.02], [0, 0, 0, 1]], "width": 0.08})
    return {"grasps": grasps}


@pytest.fixture(scope="module")
def block() -> graspy.Mesh:
    return graspy.load_mesh(BLOCK)


@pytest.fixture(scope="module")
def full(block: graspy.Mesh) -> dict:
    return score_grasps(parse_grasps(json.dumps(random_document()), "random.json"), block, ScoreOptions(metrics="all"))


def metric_keys(scores: dict) -> set[str]:
    return set(scores) & set(METRICS)


def test_the_default_set_leaves_out_volume_and_linf(block: graspy.Mesh, full: dict) -> None:
    assert DEFAULT_METRICS == frozenset(METRICS) - {"volume", "epsilon_linf"}
    doc = score_grasps(parse_grasps(json.dumps(random_document()), "random.json"), block)
    assert any(g["scores"]["force_closure"] for g in doc["grasps"])
    for g, f in zip(doc["grasps"], full["grasps"]):
        assert "volume" not in g["scores"] and "epsilon_linf" not in g["scores"]
        # Everything else is there, with the full computation's values.
        assert g["scores"] == {k: v for k, v in f["scores"].items() if k not in ("volume", "epsilon_linf")}
    assert all("volume" in g["scores"] for g in full["grasps"] if g["scores"].get("contacts_found", True))


@pytest.mark.parametrize("name", CONTACT_METRICS)
def test_each_metric_alone_equals_the_full_computation(block: graspy.Mesh, full: dict, name: str) -> None:
    doc = score_grasps(parse_grasps(json.dumps(random_document()), "random.json"), block, ScoreOptions(metrics=(name,)))
    for g, f in zip(doc["grasps"], full["grasps"]):
        if g["scores"].get("contacts_found") is False:
            assert metric_keys(g["scores"]) <= {name}
            continue
        assert metric_keys(g["scores"]) == {name}, g["scores"]
        assert g["scores"][name] == f["scores"][name]  # identical, not close
        assert set(g["scores"]) - {name} <= STATUS


def test_pose_scores_are_chosen_too(block: graspy.Mesh, full: dict) -> None:
    doc = score_grasps(parse_grasps(json.dumps(random_document()), "r.json"), block, ScoreOptions(metrics=frozenset({"score", "margin"})))
    posed, missed = doc["grasps"][-2]["scores"], doc["grasps"][-1]["scores"]
    assert metric_keys(posed) == {"score", "margin"}
    assert posed["score"] == full["grasps"][-2]["scores"]["score"] and posed["margin"] == full["grasps"][-2]["scores"]["margin"]
    assert missed == {"contacts_found": False, "open_collision": False}
    # The contacts the hand closed on are written whatever was asked.
    assert doc["grasps"][-2]["contacts"] == full["grasps"][-2]["contacts"]
    assert set(POSE_SCORES) <= DEFAULT_METRICS


def test_names_aliases_and_the_old_flags() -> None:
    assert resolve_metrics("epsilon, linf") == {"epsilon", "epsilon_linf"}
    assert resolve_metrics(["default", "volume"]) == DEFAULT_METRICS | {"volume"}
    assert resolve_metrics("all") == frozenset(METRICS)
    assert resolve_metrics(None, linf=True) == DEFAULT_METRICS | {"epsilon_linf"}
    assert resolve_metrics("all", volume=False) == frozenset(METRICS) - {"volume"}
    assert resolve_metrics(None, volume=True) == DEFAULT_METRICS | {"volume"}
    for bad in ("epsilom", "epsilon,", "", "volume", ["nope"]):
        if bad == "volume":
            with pytest.raises(InputError, match="no metrics"):
                resolve_metrics(bad, volume=False)
            continue
        with pytest.raises(InputError, match="unknown metric|no metrics"):
            resolve_metrics(bad)


def write(tmp_path: Path, doc: dict) -> Path:
    path = tmp_path / "grasps.json"
    path.write_text(json.dumps(doc))
    return path


def test_cli_metrics_and_aliases(tmp_path: Path, full: dict) -> None:
    path = write(tmp_path, random_document())
    chosen = run_cli("score", str(path), "--object", str(BLOCK), "--json", "--metrics", "epsilon,linf,volume")
    assert chosen.code == 0, chosen.stderr
    for g, f in zip(json.loads(chosen.stdout)["grasps"][:-2], full["grasps"]):
        assert metric_keys(g["scores"]) == {"epsilon", "epsilon_linf", "volume"}
        assert all(g["scores"][k] == f["scores"][k] for k in ("epsilon", "epsilon_linf", "volume"))
    old = run_cli("score", str(path), "--object", str(BLOCK), "--json", "--linf", "--no-volume")
    assert old.code == 0, old.stderr
    g = json.loads(old.stdout)["grasps"][0]["scores"]
    assert metric_keys(g) == {"force_closure", "epsilon", "rank", "epsilon_linf", "com_distance", "axis_alignment"}
    default = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl")
    assert default.code == 0 and all("volume" not in json.loads(line)["scores"] for line in default.stdout.splitlines())
    table = run_cli("score", str(path), "--object", str(BLOCK), "--metrics", "default,volume")
    assert table.code == 0 and "volume" in table.stdout


@pytest.mark.parametrize("value", ["epsilon,bogus", "", ","])
def test_cli_bad_metric_names(tmp_path: Path, value: str) -> None:
    result = run_cli("score", str(write(tmp_path, random_document())), "--object", str(BLOCK), "--json", "--metrics", value)
    assert result.code == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspy: error: ") and "metric" in lines[0], result.stderr


def test_cli_min_epsilon_needs_epsilon(tmp_path: Path) -> None:
    path = write(tmp_path, random_document())
    result = run_cli("score", str(path), "--object", str(BLOCK), "--metrics", "volume", "--min-epsilon", "0.1")
    assert result.code == 2 and "--min-epsilon needs the epsilon metric" in result.stderr
