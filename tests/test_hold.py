"""plan's probability of holding (`p_hold`, docs/plan.md): the logistic model's probability from
the ranking score and the fitted intercept, the grasps below `--min-hold` left out and counted,
physics' veto where the grip cannot carry the weight, and score writing the same number."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from graspy import _core, load_mesh
from graspy.plan import PlanOptions, plan

ROOT = Path(__file__).resolve().parents[1]
BLOCK = str(ROOT / "objects" / "block.obj")
INTERCEPT = _core.core_defaults()["hold_intercept"]


def logistic(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def graspy(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspy", *args], capture_output=True, text=True, input=stdin, timeout=300)


def test_p_hold_is_the_logistic_of_the_score_and_the_fitted_intercept() -> None:
    assert INTERCEPT == -1.83
    document = plan(load_mesh(BLOCK), hand="panda", options=PlanOptions(samples=300, top=0, min_hold=0.0))
    assert document["grasps"]
    for g in document["grasps"]:
        s = g["scores"]
        assert s["p_hold"] == pytest.approx(logistic(INTERCEPT + s["score"]), abs=1e-12)
    # Best first by score is best first by p_hold.
    p = [g["scores"]["p_hold"] for g in document["grasps"]]
    assert p == sorted(p, reverse=True)


def test_plan_keeps_the_grasps_at_least_as_likely_as_not_to_hold() -> None:
    mesh = load_mesh(BLOCK)
    everything = plan(mesh, hand="generic", options=PlanOptions(samples=300, top=0, min_hold=0.0))
    likely = plan(mesh, hand="generic", options=PlanOptions(samples=300, top=0))
    expected = [g["scores"]["score"] for g in everything["grasps"] if g["scores"]["p_hold"] >= 0.5]
    assert [g["scores"]["score"] for g in likely["grasps"]] == expected
    stats = likely["planning"]["stats"]
    assert stats["unlikely"] == len(everything["grasps"]) - len(likely["grasps"])
    assert everything["planning"]["stats"]["unlikely"] == 0
    # Stricter: fewer, all above.
    strict = plan(mesh, hand="generic", options=PlanOptions(samples=300, top=0, min_hold=0.99))
    assert all(g["scores"]["p_hold"] >= 0.99 for g in strict["grasps"])
    assert len(strict["grasps"]) + strict["planning"]["stats"]["unlikely"] == len(everything["grasps"])


def test_other_weights_have_no_probability_and_nothing_is_left_out() -> None:
    document = plan(load_mesh(BLOCK), hand="generic", options=PlanOptions(samples=300, top=0, weights={"load": 3.0}))
    assert document["grasps"]
    assert all(g["scores"]["p_hold"] is None for g in document["grasps"])
    assert document["planning"]["stats"]["unlikely"] == 0


def test_an_object_the_grip_cannot_carry_gets_no_grasp_and_one_line_saying_so() -> None:
    # A 5 cm cube at 10^6 kg/m^3 is 125 kg: the generic hand's 2 x 20 N at mu 0.5 carry 2 kg.
    result = graspy("plan", BLOCK, "-n", "300", "--density", "1e6", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["grasps"] == []
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "block.obj" in lines[0] and "likely to hold" in lines[0] and "--min-hold 0" in lines[0]
    listed = graspy("plan", BLOCK, "-n", "300", "--density", "1e6", "--min-hold", "0", "--json")
    grasps = json.loads(listed.stdout)["grasps"]
    assert grasps and all(g["scores"]["p_hold"] == 0.0 for g in grasps)


@pytest.mark.parametrize("value", ["1.5", "-0.1"])
def test_a_probability_outside_zero_one_is_refused(value: str) -> None:
    result = graspy("plan", BLOCK, "-n", "50", "--min-hold", value)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "[0, 1]" in lines[0], result.stderr


def test_score_writes_the_same_p_hold_for_plans_poses() -> None:
    planned = graspy("plan", BLOCK, "-n", "300", "--hand", "panda", "--top", "10", "--json")
    assert planned.returncode == 0, planned.stderr
    scored = graspy("score", "-", "--object", BLOCK, "--json", stdin=planned.stdout)
    assert scored.returncode == 0, scored.stderr
    before = [g["scores"]["p_hold"] for g in json.loads(planned.stdout)["grasps"]]
    after = [g["scores"]["p_hold"] for g in json.loads(scored.stdout)["grasps"]]
    assert before and after == pytest.approx(before, abs=1e-9)
