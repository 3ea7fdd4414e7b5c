"""What the commands share on the way in: the context settings, the option decorators used by more
than one command, option types checked when the options are parsed, and parsers of option values
(vectors, poses)."""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any

import click

from graspy import limits
from graspy.defaults import DEFAULT_DENSITY, DEFAULT_SOS_KS
from graspy.errors import InputError
from graspy.hands import DEFAULT_HAND
from graspy.io import check_output, check_output_dir

#: Every command's: -h as well as --help, and help as wide as the reference (cli/reference.md).
CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


def vector3(text: str, name: str) -> tuple[float, float, float]:
    """'x,y,z' (or space-separated) as three floats; InputError naming the option otherwise."""
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'") from None
    if len(values) != 3:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'")
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{name} must be three finite numbers, got '{text}'")
    return (values[0], values[1], values[2])


def vector2(text: str, name: str) -> tuple[float, float]:
    """'x,y' (or space-separated) as two floats; InputError naming the option otherwise."""
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be two numbers like 0.1,0, got '{text}'") from None
    if len(values) != 2:
        raise InputError(f"{name} must be two numbers like 0.1,0, got '{text}'")
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{name} must be two finite numbers, got '{text}'")
    return (values[0], values[1])


def pose_arg(text: str, name: str) -> Any:
    """A 4x4 pose: JSON (inline or a file; a 'graspy detect --json' output gives its best pose),
    or 'x,y,z' (a translation)."""
    import json

    import numpy as np

    data: Any
    if "[" not in text and "{" not in text and not os.path.exists(text):
        x, y, z = vector3(text, name)
        pose = np.eye(4)
        pose[:3, 3] = (x, y, z)
        return pose
    try:
        data = json.loads(open(text, encoding="utf-8").read() if os.path.exists(text) else text)
    except (OSError, ValueError) as error:
        raise InputError(f"{name}: '{text}' is not a 4x4 JSON matrix, a file holding one, or x,y,z ({error})") from None
    if isinstance(data, dict):
        detections = data.get("detections")
        if isinstance(detections, list) and detections:
            data = detections[0].get("T_world_object")
        else:
            data = data.get("T_world_object", data.get("pose"))
    try:
        pose = np.asarray(data, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: not a 4x4 matrix") from None
    if pose.shape != (4, 4) or not np.isfinite(pose).all():
        raise InputError(f"{name}: not a finite 4x4 matrix")
    return pose


def object_pose(text: str | None) -> Any:
    """--object-pose (see :func:`pose_arg`); the identity when not given."""
    import numpy as np

    return np.eye(4) if text is None else pose_arg(text, "--object-pose")


# click 8.4 made ParamType generic in its value and input types; older versions (>= 8.1 is
# supported) cannot be subscripted at run time.
if TYPE_CHECKING:
    _TextType = click.ParamType[str, Any]
    _IntType = click.ParamType[int, Any]
    _FloatType = click.ParamType[float, Any]
else:
    _TextType = _IntType = _FloatType = click.ParamType


class FiniteFloat(_FloatType):
    """A number option's value, refused when not finite: Python's float() takes 'nan' and
    'inf', and a NaN threshold compares false with everything (``--min-epsilon nan`` passed
    every grasp set), a NaN friction or noise level poisons every score it touches."""

    name = "float"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a valid float.", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value} is not a finite number.", param, ctx)
        return number


#: The type of every number option: a finite float.
FINITE = FiniteFloat()


class OutputFile(_TextType):
    """An output file option's value, checked when the options are parsed (before any work):
    one line naming the option and the problem otherwise (graspy.io.check_output). With
    `stdout`, ``-`` means standard output and is passed through."""

    name = "file"

    def __init__(self, *, stdout: bool = False) -> None:
        self.stdout = stdout

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> str:
        text: str = os.fspath(value)
        if self.stdout and text == "-":
            return text
        try:
            return check_output(text)
        except InputError as error:
            self.fail(str(error), param, ctx)


class OutputDir(_TextType):
    """An output directory option's value (created when missing), checked when parsed."""

    name = "directory"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> str:
        try:
            return check_output_dir(os.fspath(value))
        except InputError as error:
            self.fail(str(error), param, ctx)


#: The type of every option naming an output file (``--png``, ``--view``, ``--npy``, ...).
OUTPUT_FILE = OutputFile()
#: The type of ``-o/--output`` where ``-`` means standard output.
OUTPUT_OR_STDOUT = OutputFile(stdout=True)
#: The type of options naming an output directory.
OUTPUT_DIR = OutputDir()


class BoundedInt(_IntType):
    """A whole number in [minimum, bound], the bound read from the environment variable `env`
    when set (else `default_max`), checked when the options are parsed: one line naming the
    option and the limit otherwise."""

    name = "integer"

    def __init__(self, minimum: int, default_max: int, env: str, what: str) -> None:
        self.minimum = minimum
        self.default_max = default_max
        self.env = env
        self.what = what

    def bound(self) -> int:
        try:
            return limits.bound(self.env, self.default_max, self.minimum)
        except InputError as error:
            raise click.UsageError(str(error)) from None

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> int:
        if isinstance(value, int):
            number = value
        else:
            try:
                number = int(str(value).strip())
            except ValueError:
                self.fail(f"'{value}' is not a whole number", param, ctx)
        if number < self.minimum:
            self.fail(f"must be at least {self.minimum}, got {number}", param, ctx)
        bound = self.bound()
        if number > bound:
            self.fail(f"{number} is more than the limit of {bound} {self.what} (set {self.env} to change it)", param, ctx)
        return number


#: ``plan -n/--samples`` (and bench's): at least 1, at most GRASPY_MAX_SAMPLES.
SAMPLES = BoundedInt(1, limits.MAX_SAMPLES, limits.SAMPLES_ENV, "samples")
#: ``--cone-edges``: a friction pyramid has at least 3 edges, at most GRASPY_MAX_CONE_EDGES.
CONE_EDGES = BoundedInt(3, limits.MAX_CONE_EDGES, limits.CONE_EDGES_ENV, "edges")
#: Seeds are unsigned 64-bit integers (the core's random generators take a u64).
SEED = click.IntRange(0, limits.MAX_SEED)


def quiet_option(f: Any) -> Any:
    """-q/-qq on every command as well as before it."""
    return click.option("-q", "--quiet", count=True, help="-q hides progress and notes; -qq also hides warnings.")(f)


def analysis_options(f: Any) -> Any:
    """The mesh, hand and support options that analyze and plan share."""
    options = [
        click.option(
            "--units",
            type=click.Choice(["m", "cm", "mm"]),
            default=None,
            help="Units of the mesh file [default: m, with a warning if it looks like mm or cm].",
        ),
        click.option("--density", type=FINITE, default=DEFAULT_DENSITY, show_default=True, help="Density, kg/m^3."),
        click.option(
            "--hand",
            "hand_spec",
            default=DEFAULT_HAND,
            show_default=True,
            metavar="NAME|FILE",
            help="Hand preset (see 'graspy hands') or a .toml/.json hand file.",
        ),
        click.option(
            "--hand-size",
            type=FINITE,
            default=None,
            metavar="M",
            help="Seed 000's comfortable hand opening H, m [default: the hand's, 0.15].",
        ),
        click.option(
            "--hand-spread",
            type=FINITE,
            default=None,
            metavar="M",
            help="Seed 004's hand spread s_hand, m [default: the hand's max opening].",
        ),
        click.option(
            "--sos-ks",
            type=FINITE,
            default=DEFAULT_SOS_KS,
            show_default=True,
            help="Exponent k_s of the SOS symmetry term (2 for seed 000's neural fit).",
        ),
        click.option(
            "--support-normal",
            default="0,0,1",
            show_default=True,
            metavar="X,Y,Z",
            help="Normal of the support plane; the object rests on its lowest point.",
        ),
        click.option(
            "--top-reachable/--not-top-reachable",
            default=True,
            show_default=True,
            help="Whether the hand can reach the object from above (seed 004 section 4.1.3).",
        ),
        click.option("--deformable", is_flag=True, help="The object is deformable (seed 004 section 4.1.5)."),
        click.option("--deformation-allowed", is_flag=True, help="The task allows deforming the object."),
    ]
    for option in reversed(options):
        f = option(f)
    return f
