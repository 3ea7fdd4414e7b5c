"""Parsing option values shared by the commands."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import click

from graspy import limits
from graspy.errors import InputError
from graspy.io import check_output, check_output_dir


def vector3(text: str, name: str) -> tuple[float, float, float]:
    """'x,y,z' (or space-separated) as three floats; InputError naming the option otherwise."""
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'") from None
    if len(values) != 3:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'")
    return (values[0], values[1], values[2])


# click 8.4 made ParamType generic in its value and input types; older versions (>= 8.1 is
# supported) cannot be subscripted at run time.
if TYPE_CHECKING:
    _TextType = click.ParamType[str, Any]
    _IntType = click.ParamType[int, Any]
else:
    _TextType = _IntType = click.ParamType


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
