"""The typed boundary (issue 21 item 1): hands and options cross into the core as Rust-backed
objects built and checked once, never as JSON text; unknown or mistyped keys are errors naming
the key."""

from __future__ import annotations

import pickle
from dataclasses import replace

import pytest
from conftest import OBJECTS, REPO
from graspy import _core
from graspy.approach import Arm, load_arm
from graspy.cops import CopsOptions
from graspy.errors import GraspyError, HandError, InputError
from graspy.hands import Hand, hand_presets, load_hand
from graspy.mesh import load_mesh
from graspy.plan import PlanOptions, plan

# Stereo's cameras still cross as JSON text until the stereo rework lands (issue 21 item 1).
STEREO_JSON_PARAMETERS = {"cameras_json"}


def test_graspy_core_has_no_json_functions_or_parameters_but_the_stereo_ones() -> None:
    import inspect

    names = [n for n in dir(_core) if not n.startswith("__")]
    assert [n for n in names if n.endswith("_json") or n.startswith("json_")] == []
    for name in names:
        item = getattr(_core, name)
        if not callable(item) or isinstance(item, type):
            continue
        try:
            parameters = inspect.signature(item).parameters
        except (TypeError, ValueError):
            continue
        json_parameters = {p for p in parameters if p.endswith("_json")}
        if name.startswith("stereo_"):
            assert json_parameters <= STEREO_JSON_PARAMETERS, name
        else:
            assert not json_parameters, (name, json_parameters)
    assert not hasattr(_core, "hand_json")
    assert not hasattr(_core, "hand_boxes") and not hasattr(_core, "hand_fingers")
    assert not hasattr(_core, "arm_reach")


# ---- hands ----


@pytest.mark.parametrize("name", hand_presets())
def test_a_preset_is_a_core_hand_and_round_trips_through_its_dict(name: str) -> None:
    core = _core.Hand.preset(name)
    assert isinstance(core, _core.Hand) and core.name == name
    data = core.to_dict()
    again = _core.Hand.from_dict(data, "copy")
    assert again.to_dict() == data
    hand = load_hand(name)
    assert isinstance(hand.core, _core.Hand)
    assert hand.to_dict() == data
    # The dict lists the keys in a hand file's order, fixed-size arrays as lists.
    assert list(data)[:3] == ["name", "kind", "description"]
    if data.get("palm"):
        assert isinstance(data["palm"]["size"], list)


def test_a_hand_file_text_is_read_once_by_the_core() -> None:
    text = (REPO / "rust" / "graspy-core" / "hands" / "generic.toml").read_text()
    core = _core.Hand.from_text("mine.toml", text.replace('name = "generic"', 'name = "mine"'))
    assert core.name == "mine"
    json_core = _core.Hand.from_text("mine.json", load_hand("panda").to_json(), "json")
    assert json_core.to_dict() == _core.Hand.preset("panda").to_dict()
    with pytest.raises(HandError, match="unknown hand file format 'yaml'"):
        _core.Hand.from_text("mine.yaml", text, "yaml")


def test_unknown_or_mistyped_hand_keys_are_errors_naming_the_key() -> None:
    data = _core.Hand.preset("generic").to_dict()
    with pytest.raises(HandError, match="max_openin"):
        _core.Hand.from_dict({**data, "max_openin": 0.1}, "dict")
    with pytest.raises(HandError, match="invalid type"):
        _core.Hand.from_dict({**data, "max_opening": "wide"}, "dict")
    with pytest.raises(HandError, match="'max_opening' must be a positive length"):
        _core.Hand.from_dict({**data, "max_opening": -1.0}, "dict")
    with pytest.raises(HandError, match="dict: "):
        _core.Hand.from_dict({**data, "description": object()}, "dict")


def test_a_python_hand_made_or_replaced_from_fields_is_checked_by_the_core() -> None:
    hand = load_hand("panda")
    wider = replace(hand, max_opening=0.09)
    assert wider.core.to_dict()["max_opening"] == 0.09
    assert hand.core.to_dict()["max_opening"] == hand.max_opening
    with pytest.raises(HandError, match="min_opening"):
        replace(hand, min_opening=0.5)
    planar = load_hand("barrett")
    assert replace(planar, description="x").to_dict()["planar"] == planar.to_dict()["planar"]


def test_hands_pickle_for_worker_processes() -> None:
    for name in hand_presets():
        hand = load_hand(name)
        again = pickle.loads(pickle.dumps(hand))
        assert again == hand and again.core.to_dict() == hand.core.to_dict()
        core = pickle.loads(pickle.dumps(hand.core))
        assert isinstance(core, _core.Hand) and core.to_dict() == hand.to_dict()


def test_a_hands_fingers_and_boxes_are_its_methods() -> None:
    hand = load_hand("panda")
    assert hand.core.fingers(0.05).shape == (2, 6)
    boxes = hand.core.boxes(0.05)
    assert boxes.shape[1] == 7 and len(boxes) == 2 + (hand.palm is not None)
    with pytest.raises(InputError, match="the opening must be a length >= 0"):
        hand.core.boxes(-0.01)


# ---- analysis and plan options ----


def test_analysis_options_are_built_from_keywords_with_the_cores_defaults() -> None:
    defaults = _core.AnalysisOptions().to_dict()
    assert defaults["density"] == _core.core_defaults()["density"]
    assert defaults["hand_size"] is None and defaults["support_normal"] == [0.0, 0.0, 1.0]
    set_ = _core.AnalysisOptions(density=800.0, support_normal=(0, 1, 0), top_reachable=False, hand_size=None)
    data = set_.to_dict()
    assert (data["density"], data["support_normal"], data["top_reachable"]) == (800.0, [0.0, 1.0, 0.0], False)
    assert _core.AnalysisOptions(**data).to_dict() == data


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"densty": 800.0}, "analysis options: 'densty': unknown field"),
        ({"top_reachable": "no"}, "analysis options: 'top_reachable': invalid type: string \"no\", expected a boolean"),
        ({"support_normal": [0.0, 1.0]}, "analysis options: 'support_normal'"),
        ({"density": -1.0}, "density must be a positive finite number, got -1"),
        ({"non_convexity_threshold": 1.5}, "the non-convexity threshold must be in"),
    ],
)
def test_unknown_mistyped_or_bad_analysis_options_are_input_errors(options: dict[str, object], message: str) -> None:
    with pytest.raises(InputError) as info:
        _core.AnalysisOptions(**options)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


def test_plan_options_are_built_from_keywords_and_round_trip() -> None:
    data = _core.PlanOptions(samples=300, weights={"epsilon": 2.0}, torque_radius=None).to_dict()
    assert (data["samples"], data["rotations"], data["weights"], data["torsion"]) == (300, 4, {"epsilon": 2.0}, None)
    assert data["diverse"] == _core.core_defaults()["diverse"]
    assert _core.PlanOptions(**data).to_dict() == data


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"sampels": 10}, "plan options: 'sampels': unknown field"),
        ({"top": "all"}, "plan options: 'top': invalid type"),
        ({"weights": {"epsilom": 1.0}}, "unknown weight 'epsilom'"),
        ({"weights": {"epsilon": "high"}}, "plan options: 'weights': invalid type"),
        ({"cone_edges": 2}, "the friction pyramid needs at least 3 edges, got 2"),
    ],
)
def test_unknown_mistyped_or_bad_plan_options_are_input_errors(options: dict[str, object], message: str) -> None:
    with pytest.raises(InputError) as info:
        _core.PlanOptions(**options)
    assert str(info.value).startswith(message)


def test_plan_refuses_a_misspelt_or_mistyped_analysis_option() -> None:
    mesh = load_mesh(OBJECTS / "box_c.obj")
    for analysis, key in (({"densty": 500.0}, "densty"), ({"top_reachable": "no"}, "top_reachable")):
        with pytest.raises(InputError, match=f"'{key}'"):
            plan(mesh, hand="panda", options=PlanOptions(samples=50, analysis=analysis))
    # What plan reads it now uses: the non-convexity threshold too.
    document = plan(mesh, hand="panda", options=PlanOptions(samples=100, top=2, analysis={"non_convexity_threshold": 0.3}))
    assert document["planning"]["analysis_options"] == {"non_convexity_threshold": 0.3}


def test_plan_record_takes_the_typed_values_by_keyword() -> None:
    mesh = load_mesh(OBJECTS / "box_c.obj")
    hand = load_hand("panda")
    record = _core.plan_record(mesh._core, hand.core, _core.PlanOptions(samples=100, top=2), _core.AnalysisOptions())
    assert len(record["grasps"]) <= 2 and set(record["weights"]) == set(_core.default_weights())
    default = _core.plan_record(mesh._core, hand.core, options=_core.PlanOptions(samples=100, top=2))
    assert default["grasps"] == record["grasps"]
    with pytest.raises(TypeError):
        _core.plan_record(mesh._core, hand.to_json())  # type: ignore[arg-type]
    assert issubclass(InputError, GraspyError)


def test_analyze_record_takes_a_hand_and_options() -> None:
    mesh = load_mesh(OBJECTS / "box_c.obj")
    hand: Hand = load_hand("generic")
    record = _core.analyze_record(mesh._core, hand.core, _core.AnalysisOptions(density=500.0))
    assert record["density"] == 500.0 and record["hand"] == "generic"
    assert _core.analyze_record(mesh._core, hand.core)["density"] == _core.core_defaults()["density"]


# ---- arms ----


@pytest.mark.parametrize("name", _core.arm_presets())
def test_an_arm_preset_is_a_core_arm_and_round_trips(name: str) -> None:
    core = _core.Arm.preset(name)
    assert core.name == name and core.reach > 0
    data = core.to_dict()
    assert list(data) == ["name", "description", "joints"]
    assert _core.Arm.from_dict(data).to_dict() == data
    assert pickle.loads(pickle.dumps(core)).to_dict() == data
    arm = load_arm(name)
    assert isinstance(arm.core, _core.Arm) and arm.reach == core.reach
    assert pickle.loads(pickle.dumps(arm)) == arm


def test_unknown_or_mistyped_arm_keys_are_errors() -> None:
    joint = {"a": 0.1, "alpha": 0.0, "d": 0.0, "lower": -1.0, "upper": 1.0}
    with pytest.raises(InputError, match="unknown field `offst`"):
        _core.Arm.from_dict({"name": "x", "joints": [{**joint, "offst": 0.0}]})
    with pytest.raises(InputError, match="not a valid arm description: invalid type"):
        _core.Arm.from_dict({"name": "x", "joints": [{**joint, "a": "long"}]})
    with pytest.raises(InputError, match="an arm needs at least one joint"):
        Arm("x", ())
    with pytest.raises(InputError, match="no such arm preset"):
        _core.Arm.preset("r2d2")


def test_reach_build_takes_an_arm_by_keyword() -> None:
    arm = _core.Arm.preset("ur5")
    m = _core.reach_build(arm, cells=4, half_size=1.0, bins=8, samples=1000, seed=0)
    assert m.cells == 4
    with pytest.raises(InputError, match="cells must be 1..400"):
        _core.reach_build(arm, cells=0, half_size=1.0, bins=8, samples=10, seed=0)
    with pytest.raises(TypeError):
        _core.reach_build(arm, 4, 1.0, 8, 1000, 0)  # type: ignore[misc]


# ---- CoPS rules ----


def test_cops_rules_are_built_from_keywords_and_round_trip() -> None:
    default = _core.CopsRules().to_dict()
    assert set(default) == {"gamma", "alpha", "tau", "lambda"}
    assert default["gamma"] == {"weight": 1.0, "exponent": 2.0}
    assert set(default["alpha"]) == {"clockwise", "counter_clockwise"}
    off = _core.CopsRules(tau=None, gamma={"weight": 2.0, "exponent": 2.0}).to_dict()
    assert off["tau"] is None and off["gamma"]["weight"] == 2.0
    assert _core.CopsRules(**off).to_dict() == off
    options = CopsOptions(rules=("gamma", "tau"), weights={"tau": 3e3})
    rules = options.core_rules().to_dict()
    assert rules["alpha"] is None and rules["lambda"] is None and rules["tau"]["weight"] == 3e3


@pytest.mark.parametrize(
    ("rules", "message"),
    [
        ({"gama": None}, "rules: 'gama': unknown field"),
        ({"tau": {"weight": 1.0, "exponent": 2.0, "wieght": 1.0}}, "rules: 'tau': unknown field `wieght`"),
        ({"tau": {"weight": "heavy", "exponent": 2.0}}, "rules: 'tau': invalid type"),
        ({"tau": {"weight": 1.0, "exponent": 0.0}}, "the tau rule's exponent must be finite and > 0"),
    ],
)
def test_unknown_mistyped_or_bad_cops_rules_are_input_errors(rules: dict[str, object], message: str) -> None:
    with pytest.raises(InputError) as info:
        _core.CopsRules(**rules)
    assert str(info.value).startswith(message)


# ---- results by name ----


def test_results_come_back_by_name_not_as_tuples_or_column_slices() -> None:
    import numpy as np

    mesh = load_mesh(OBJECTS / "box_c.obj")
    section = _core.cops_section(mesh._core, [0.0, 0.0, 1.0])
    assert {"points", "loops", "u", "w", "normal", "base", "cut", "top", "fraction", "recut"} == set(section)
    contour = _core.cops_prepare(np.ascontiguousarray(section["points"]), 40)
    assert {"points", "normals", "area", "barycenter", "reversed", "perimeter"} == set(contour)
    assert contour["points"].shape == (40, 2)
    outline = _core.planar_outline(contour["points"])
    assert {"area", "centroid", "major_length", "minor_length", "major_axis"} == set(outline)
    hand = load_hand("barrett").core
    poses = np.ascontiguousarray(_core.planar_candidates(contour["points"], hand, [4, 2, 2, 2])[:20])
    planar = _core.planar_evaluate(contour["points"], hand, poses)
    assert planar["contacts"].shape == planar["forces"].shape == (20, 3, 2)
    assert planar["status"].shape == (20,) and planar["features"].shape[0] == 20
    labels = np.array([0, 1, 2, 3, 4, 0, 1], dtype=np.uint8)
    summary = _core.knn_summary(labels, labels, "2a")
    assert set(summary) == {"error_types", "confusion", "random_error_types", "priors", "mean_error"}
    assert summary["mean_error"] == 0.0
    decided = _core.knn_decide(np.full((3, 5), 0.2), "2a")
    assert set(decided) == {"most_probable", "least_risk", "risks"}
    errors = _core.sample_perturbations(
        5, position_sigma=0.01, rotation_sigma=0.05, kind="both", center=[0.0, 0.0, 0.0], diagonal=0.1, seed=0
    )
    assert set(errors) == {"deltas", "position_errors", "orientation_errors"} and errors["deltas"].shape == (5, 16)
    square = np.ascontiguousarray([[0.0, 0.0], [0.05, 0.0], [0.05, 0.05], [0.0, 0.05]])
    run = _core.tactile_simulate(
        square,
        object=[0.0, 0.0, 0.0],
        start=[0.025, 0.025, 0.0],
        inter_finger=0.05,
        alpha_threshold=0.035,
        z_threshold=0.005,
        max_corrections=10,
    )
    assert set(run) == {"steps", "outcome", "missed_finger"}
    if run["steps"]:
        assert list(run["steps"][0]) == ["hand", "extensions", "alpha", "z", "corrected", "object_in_hand"]


def test_pairs_and_triples_come_back_by_name_too() -> None:
    import numpy as np

    mesh = load_mesh(OBJECTS / "box_c.obj")
    hit = mesh._core.closest_points(np.ascontiguousarray([[0.0, 0.0, 1.0]]))
    assert set(hit) == {"points", "normals", "distances"} and hit["normals"].shape == (1, 3)
    contacts = np.ascontiguousarray([[0.01, 0.0, 0.0], [-0.01, 0.0, 0.0]])
    criteria = _core.visual_criteria(contacts, 2, [0.0, 0.0, 0.0], np.eye(3))
    assert set(criteria) == {"com_distance", "axis_alignment"} and criteria["com_distance"].shape == (1,)
    fit = _core.bezier_fit(np.ascontiguousarray([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.1, 0.0], [0.3, 0.1, 0.1]]))
    assert fit["control"].shape == (4, 3) and fit["parameters"].shape == (4,)
    disc = np.ascontiguousarray([[np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 24, endpoint=False)]) * 0.03
    setup = {"nga": 0.0, "mass": 0.1, "barycenter": [0.0, 0.0], "start": [0.3, 0.0], "rules": _core.CopsRules()}
    terms = _core.cops_terms(disc, -disc / 0.03, np.ascontiguousarray([[0, 12]], dtype=np.int64), **setup)
    assert terms["terms"].shape == (1, 4) and terms["penalties"].shape == (1, 5)
