"""The click application. Each command parses options, calls the graspy API, and prints."""

from __future__ import annotations

from typing import Any

import click

from graspy import __version__
from graspy.analysis import DEFAULT_DENSITY, Analysis, analyze
from graspy.cli import tables
from graspy.cli.output import emit_json, stderr_console, stdout_console
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe
from graspy.hands import DEFAULT_HAND, hand_presets, load_hand
from graspy.mesh import MeshWarning, load_mesh

CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


def _vector3(text: str, name: str) -> tuple[float, float, float]:
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'") from None
    if len(values) != 3:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'")
    return (values[0], values[1], values[2])


def _print_warnings(source: str, warnings: list[MeshWarning], quiet: int) -> None:
    if quiet >= 2:
        return
    console = stderr_console()
    for w in warnings:
        console.print(f"graspy: warning: {source}: {w.message}", markup=False)


def quiet_option(f: Any) -> Any:
    """-q/-qq on every command as well as before it."""
    return click.option(
        "-q", "--quiet", count=True, help="-q hides progress and notes; -qq also hides warnings."
    )(f)


@click.group(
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
      graspy hands
    """
    ctx.ensure_object(dict)
    ctx.obj["quiet"] = quiet


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh", metavar="MESH")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None,
              help="Units of the mesh file [default: m, with a warning if it looks like mm or cm].")
@click.option("--density", type=float, default=DEFAULT_DENSITY, show_default=True, help="Density, kg/m^3.")
@click.option("--hand", "hand_spec", default=DEFAULT_HAND, show_default=True, metavar="NAME|FILE",
              help="Hand preset (see 'graspy hands') or a .toml/.json hand file.")
@click.option("--hand-size", type=float, default=None, metavar="M",
              help="Seed 000's comfortable hand opening H, m [default: the hand's, 0.15].")
@click.option("--hand-spread", type=float, default=None, metavar="M",
              help="Seed 004's hand spread s_hand, m [default: the hand's max opening].")
@click.option("--sos-ks", type=float, default=1.0, show_default=True,
              help="Exponent k_s of the SOS symmetry term (2 for seed 000's neural fit).")
@click.option("--support-normal", default="0,0,1", show_default=True, metavar="X,Y,Z",
              help="Normal of the support plane; the object rests on its lowest point.")
@click.option("--top-reachable/--not-top-reachable", default=True, show_default=True,
              help="Whether the hand can reach the object from above (seed 004 section 4.1.3).")
@click.option("--deformable", is_flag=True, help="The object is deformable (seed 004 section 4.1.5).")
@click.option("--deformation-allowed", is_flag=True, help="The task allows deforming the object.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (schema graspy.analysis v1).")
@click.option("-o", "--output", default=None, metavar="FILE",
              help="Write the JSON record to FILE (atomically) instead of stdout.")
@quiet_option
@click.pass_context
def analyze_command(
    ctx: click.Context,
    mesh: str,
    units: Any,
    density: float,
    hand_spec: str,
    hand_size: float | None,
    hand_spread: float | None,
    sos_ks: float,
    support_normal: str,
    top_reachable: bool,
    deformable: bool,
    deformation_allowed: bool,
    as_json: bool,
    output: str | None,
    quiet: int,
) -> int:
    """Mass properties, principal axes, CIP shape code, grip and support strategy of MESH.

    MESH is an .obj, .stl or .ply file. Lengths are metres, mass kg, angles radians.

    \b
    Examples:
      graspy analyze objects/cup.obj
      graspy analyze objects/plate.obj --hand ramcip --json
      graspy analyze part.stl --units mm --density 2700
    """
    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    normal = _vector3(support_normal, "--support-normal")
    hand = load_hand(hand_spec)
    loaded = load_mesh(mesh, units=units)
    result: Analysis = analyze(
        loaded,
        hand=hand,
        density=density,
        hand_size=hand_size,
        hand_spread=hand_spread,
        sos_ks=sos_ks,
        support_normal=normal,
        top_reachable=top_reachable,
        deformable=deformable,
        deformation_allowed=deformation_allowed,
    )
    _print_warnings(mesh, result.warnings, quiet)
    if as_json or output is not None:
        emit_json(result.to_dict(), output, inputs=[mesh])
    else:
        tables.print_analysis(stdout_console(), result)
    return ExitCode.OK


analyze_command.name = "analyze"


@app.command(context_settings=CONTEXT_SETTINGS)
@click.option("--json", "as_json", is_flag=True, help="Print the hands as JSON.")
def hands(as_json: bool) -> int:
    """List the built-in hand presets.

    Any command's --hand takes a preset name or a .toml/.json file with the same keys.
    """
    loaded = [load_hand(name) for name in hand_presets()]
    if as_json:
        emit_json([h.to_dict() for h in loaded], None, inputs=[])
    else:
        tables.print_hands(stdout_console(), loaded)
    return ExitCode.OK


@app.command(context_settings=CONTEXT_SETTINGS)
@click.argument("shell", type=click.Choice(["bash", "zsh", "fish"]))
def completion(shell: str) -> int:
    """Print the shell completion script for SHELL.

    \b
    Install, e.g. for bash:
      graspy completion bash > ~/.local/share/bash-completion/completions/graspy
    """
    from graspy.cli.docs import completion_script

    click.echo(completion_script(shell), nl=False)
    return ExitCode.OK
