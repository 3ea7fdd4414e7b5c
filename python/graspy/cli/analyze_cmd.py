"""``graspy analyze MESH``: mass properties, principal axes, shape class, grip and support
strategy of one mesh (:func:`graspy.analysis.analyze`)."""

from __future__ import annotations

from typing import Any

import click

from graspy.cli.args import CONTEXT_SETTINGS, OUTPUT_OR_STDOUT, analysis_options, quiet_option
from graspy.cli.args import vector3 as _vector3
from graspy.cli.output import emit_json, stdout_console
from graspy.cli.output import print_warnings as _print_warnings
from graspy.cli.output import table_printers as _tables
from graspy.exit_codes import ExitCode, describe
from graspy.hands import load_hand
from graspy.mesh import load_mesh


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh", metavar="MESH")
@analysis_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (schema graspy.analysis v1).")
@click.option(
    "-o",
    "--output",
    type=OUTPUT_OR_STDOUT,
    default=None,
    metavar="FILE",
    help="Write the JSON record to FILE (atomically) instead of stdout.",
)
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
    from graspy.analysis import analyze

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    normal = _vector3(support_normal, "--support-normal")
    hand = load_hand(hand_spec)
    loaded = load_mesh(mesh, units=units)
    result = analyze(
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
        _tables().print_analysis(stdout_console(), result)
    return ExitCode.OK


analyze_command.name = "analyze"
