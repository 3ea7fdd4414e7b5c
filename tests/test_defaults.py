"""One source for every default: the core's table (graspy_core::defaults, `_core.core_defaults()`)
against each copy Python and the command line keep, so that a default changed in the core is
changed everywhere or fails here."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any

import click
import graspy
import pytest
from graspy import _core, cops, defaults, hands, quality, robustness
from graspy.analysis import analyze
from graspy.cli import app
from graspy.plan import DEFAULT_WEIGHTS, PlanOptions

CORE = _core.core_defaults()


def test_the_python_constants_are_the_cores() -> None:
    assert quality.DEFAULT_MU == CORE["mu"] == 0.5
    assert quality.DEFAULT_CONE_EDGES == CORE["cone_edges"] == 8
    assert defaults.DEFAULT_DENSITY == CORE["density"] == 1000.0
    assert defaults.DEFAULT_SOS_KS == CORE["sos_ks"]
    assert defaults.DEFAULT_NON_CONVEXITY_THRESHOLD == CORE["non_convexity_threshold"]
    assert defaults.DEFAULT_SPACING == CORE["stereo.spacing"]
    assert defaults.DEFAULT_CLIPPED_WEIGHT == CORE["stereo.clipped_weight"]
    assert defaults.DEFAULT_ITERATIONS == CORE["stereo.iterations"]
    assert defaults.DEFAULT_CREASE_DEG == CORE["stereo.crease_deg"]
    assert hands.DEFAULT_HAND == CORE["hand"]
    for name, (weight, exponent) in cops.DEFAULT_LAWS.items():
        assert (weight, exponent) == (CORE[f"cops.{name}.weight"], CORE[f"cops.{name}.exponent"])
    # Seed 001 eqs. (11), (12), as printed; the symmetric model is the branches' mean.
    assert cops.DEFAULT_LAWS == {
        "gamma": (1.0, 2.0),
        "alpha_cw": (1.77, 1.76),
        "alpha_ccw": (0.78, 1.9),
        "tau": (5.52e3, 1.82),
        "lambda": (4.87, 1.0),
    }
    assert cops.SYMMETRIC_ALPHA == pytest.approx((0.5 * (1.77 + 0.78), 0.5 * (1.76 + 1.9)), abs=0.0)


def test_the_option_classes_and_functions_default_to_the_core() -> None:
    plan = PlanOptions()
    assert (plan.mu, plan.cone_edges, plan.diverse) == (CORE["mu"], CORE["cone_edges"], CORE["diverse"])
    assert plan.min_hold == CORE["min_hold"] == 0.5
    assert DEFAULT_WEIGHTS == dict(_core.default_weights())
    robust = robustness.RobustQualityOptions()
    assert dataclasses.asdict(robust) == {**{k: v for k, v in _core.robust_defaults().items()}, "seed": 0}
    signature = inspect.signature(analyze).parameters
    assert signature["density"].default == CORE["density"]
    assert signature["sos_ks"].default == CORE["sos_ks"]
    assert signature["non_convexity_threshold"].default == CORE["non_convexity_threshold"]
    for function in (graspy.quality.evaluate,):
        parameters = inspect.signature(function).parameters
        assert parameters["mu"].default == CORE["mu"] and parameters["cone_edges"].default == CORE["cone_edges"]


# A command-line option's destination name, and the core's default it shows (None: the option
# has no default of its own and takes the hand's or the file's).
OPTION_DEFAULTS = {
    "mu": "mu",
    "cone_edges": "cone_edges",
    "density": "density",
    "sos_ks": "sos_ks",
    "diverse": "diverse",
    "min_hold": "min_hold",
    "hand_spec": "hand",
}


def _commands(group: click.Group, prefix: str = "graspy") -> Any:
    # Through list_commands and get_command: the CLI's group imports its commands when asked.
    context = click.Context(group)
    for name in group.list_commands(context):
        command = group.get_command(context, name)
        assert command is not None, name
        if isinstance(command, click.Group):
            yield from _commands(command, f"{prefix} {name}")
        else:
            yield f"{prefix} {name}", command


def test_every_command_line_default_is_the_cores() -> None:
    checked = 0
    for where, command in _commands(app):
        for param in command.params:
            key = OPTION_DEFAULTS.get(param.name or "")
            if key is None or param.default is None:
                continue
            value = param.default() if callable(param.default) else param.default
            if key == "hand" and value != CORE["hand"]:
                # Commands whose hand is another preset by design (seed 002's planar hand).
                assert where in {"graspy reliability"} or str(value) in _core.hand_presets(), (where, value)
                continue
            assert type(CORE[key])(value) == CORE[key], (where, param.name, value, CORE[key])
            checked += 1
    assert checked >= 12
