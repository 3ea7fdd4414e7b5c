"""The click application: the ``graspy`` group, with every command registered on it by name.

The commands live in one module each (or one per family): ``analyze_cmd``, ``plan_cmd``,
``score_cmd``, ``cops_cmd``, ``reliability_cmd`` (learn, validate, synth-experience),
``approach_cmd`` (reach, path, correct), ``stereo_cmd`` (detect, render), ``simulate_cmd``,
``bench_cmd``, ``hands_cmd``, ``completion_cmd`` and ``convert_cmd``. A command's module is
imported only when the command runs (or when the help lists every command): `graspy plan` does
not pay for bench's or simulate's imports (14 ms of a 0.24 s run). None of the modules imports
this one; what they share is in :mod:`graspy.cli.args` (options, option types, value parsers)
and :mod:`graspy.cli.output` (where output goes).
"""

from __future__ import annotations

import importlib
from typing import Any

import click

from graspy import __version__
from graspy.cli.args import CONTEXT_SETTINGS
from graspy.exit_codes import describe

#: Each command's name, its module in graspy.cli and the click object's name there.
COMMANDS: dict[str, tuple[str, str]] = {
    "analyze": ("analyze_cmd", "analyze_command"),
    "score": ("score_cmd", "score"),
    "plan": ("plan_cmd", "plan_command"),
    "cops": ("cops_cmd", "cops"),
    "learn": ("reliability_cmd", "learn"),
    "validate": ("reliability_cmd", "validate"),
    "synth-experience": ("reliability_cmd", "synth_experience"),
    "reach": ("approach_cmd", "reach"),
    "path": ("approach_cmd", "path"),
    "correct": ("approach_cmd", "correct"),
    "detect": ("stereo_cmd", "detect"),
    "render": ("stereo_cmd", "render"),
    "hands": ("hands_cmd", "hands"),
    "completion": ("completion_cmd", "completion"),
    "bench": ("bench_cmd", "bench"),
    "simulate": ("simulate_cmd", "simulate"),
    "convert": ("convert_cmd", "convert_command"),
}


def _load(name: str) -> click.Command:
    module, attribute = COMMANDS[name]
    command: click.Command = getattr(importlib.import_module(f"graspy.cli.{module}"), attribute)
    return command


class _LazyGroup(click.Group):
    """A group whose commands are imported when first asked for."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*COMMANDS, *self.commands})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in self.commands and cmd_name in COMMANDS:
            self.add_command(_load(cmd_name), cmd_name)
        return self.commands.get(cmd_name)


@click.group(
    cls=_LazyGroup,
    context_settings=CONTEXT_SETTINGS,
    epilog=describe(),
)
@click.version_option(__version__, "-V", "--version", prog_name="graspy")
@click.option("-q", "--quiet", count=True, help="-q hides progress and notes; -qq also hides warnings.")
@click.pass_context
def app(ctx: click.Context, quiet: int) -> None:
    """Analyse object meshes, plan robot grasps and score grasp sets.

    \b
    Examples:
      graspy analyze objects/cup.obj
      graspy analyze scan.stl --units mm --json > scan.json
      graspy plan objects/cup.obj --json | graspy score - --jsonl
      graspy hands
    """
    ctx.ensure_object(dict)
    ctx.obj["quiet"] = quiet


def __getattr__(name: str) -> Any:
    # `from graspy.cli.app import detect`: a command object by its attribute name.
    for command, (_module, attribute) in COMMANDS.items():
        if attribute == name:
            return _load(command)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
