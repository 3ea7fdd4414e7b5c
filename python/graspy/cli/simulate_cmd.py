"""``graspy simulate GRASPS``: every grasp with a pose executed in MuJoCo (close, lift, shake).

A thin layer over :mod:`graspy.simulate`: options to :class:`~graspy.simulate.SimOptions`, a
progress bar on stderr (on a terminal), the grasps document with a ``sim`` record per grasp on
stdout (JSON, JSON Lines, or a summary table). This module does not import :mod:`graspy.cli.app`,
so the app can import it at any point to register the command.
"""

from __future__ import annotations

import os
import sys
from typing import Any

import click

from graspy.cli.args import CONTEXT_SETTINGS, FINITE
from graspy.cli.output import dumps, emit_json, emit_text, stderr_console, stdout_console
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe
from graspy.io import same_file
from graspy.plotting import optional_module
from graspy.quality import DEFAULT_MU

#: SimOptions' defaults, for the help (graspy.simulate imports nothing heavy at module level).
_DEFAULTS: dict[str, Any] | None = None


def _default(name: str) -> Any:
    global _DEFAULTS
    if _DEFAULTS is None:
        from dataclasses import fields

        from graspy.simulate import SimOptions

        _DEFAULTS = {f.name: f.default for f in fields(SimOptions)}
    return _DEFAULTS[name]


def _numbers(text: str | None, count: int, option: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{option} must be {count} numbers separated by commas, got '{text}'") from None
    if len(values) != count:
        raise InputError(f"{option} must be {count} numbers separated by commas, got '{text}'")
    return values


#: The protocol's options, shared by `graspy simulate` and `graspy bench --simulate`: option,
#: SimOptions field, type (or the count of numbers for a list), metavar, help. The defaults in
#: the help are SimOptions' own.
_PROTOCOL: list[tuple[str, str, Any, str | None, str]] = [
    ("--grip-force", "grip_force", float, "N", "Force per finger, N [default: the hand's grip_force]."),
    ("--timestep", "timestep", float, "S", "MuJoCo time step"),
    ("--solref", "solref", 2, "T,ZETA", "Contact solref: time constant, damping ratio"),
    ("--solimp", "solimp", 5, "D0,D1,W,MID,P", "Contact solimp"),
    ("--impratio", "impratio", float, None, "Frictional-to-normal impedance ratio"),
    ("--noslip-iterations", "noslip_iterations", int, None, "MuJoCo's no-slip iterations"),
    ("--lift-height", "lift_height", float, "M", "Lift along the object frame's +z"),
    ("--shake-cycles", "shake_cycles", int, None, "Shake cycles, one per hand axis in turn"),
    ("--shake-translation", "shake_translation", float, "M", "Shake amplitude of translation"),
    ("--shake-rotation", "shake_rotation", float, "RAD", "Shake amplitude of rotation"),
    ("--shake-frequency", "shake_frequency", float, "HZ", "Shake frequency"),
    ("--max-displacement", "max_displacement", float, "M", "Held: moved less than this in the hand"),
    ("--max-rotation", "max_rotation", float, "RAD", "Held: turned less than this in the hand"),
    ("--coacd-threshold", "coacd_threshold", float, None, "CoACD concavity threshold"),
    ("--max-hulls", "max_hulls", int, None, "Most convex parts (-1: no limit)"),
    ("--preprocess", "preprocess", click.Choice(["auto", "on", "off"]), None, "CoACD's manifold preprocessing"),
]

#: The SimOptions fields these options set.
PROTOCOL_FIELDS = tuple(field for _, field, _, _, _ in _PROTOCOL)


def _shown(value: Any) -> str:
    if isinstance(value, (tuple, list)):
        return ",".join(_shown(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def protocol_options(command: Any) -> Any:
    """Adds the protocol's options (:data:`_PROTOCOL`) to a click command; each defaults to None
    (SimOptions' value, shown in the help)."""
    for option, field, kind, metavar, text in reversed(_PROTOCOL):
        help_text = text if text.endswith("].") else f"{text} [default: {_shown(_default(field))}]."
        if isinstance(kind, int) and not isinstance(kind, bool):
            decorator = click.option(option, field, default=None, metavar=metavar, help=help_text)
        else:
            decorator = click.option(option, field, type=kind, default=None, metavar=metavar, help=help_text)
        command = decorator(command)
    return command


def protocol_values(params: dict[str, Any]) -> dict[str, Any]:
    """The protocol options given (not None), as SimOptions fields; the lists of numbers parsed.

    Raises
    ------
    InputError : a list of numbers has the wrong count or is not numbers.
    """
    out: dict[str, Any] = {}
    for option, field, kind, _, _ in _PROTOCOL:
        value = params.get(field)
        if value is None:
            continue
        if isinstance(kind, int) and not isinstance(kind, bool) and isinstance(value, str):
            value = _numbers(value, kind, option)
        out[field] = value
    return out


def _run_with_progress(run: Any, quiet: int) -> dict[str, Any]:
    """Runs the simulation with a rich progress bar on stderr when stderr is a terminal."""
    if quiet or not sys.stderr.isatty():
        return dict(run(None))
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("simulating"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), console=stderr_console(), transient=True
    ) as bar:
        task = bar.add_task("simulate", total=None)

        def report(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total or None)

        return dict(run(report))


def _print_table(document: dict[str, Any], source: str, top: int) -> None:
    from rich.table import Table

    block = document["simulation"]
    title = (
        f"graspy simulate: {source} with {block['hand']}: {block['held']} of {block['simulated']} held"
        f" (mu {block['mu']:g}, mass {block['object']['mass']:.4g} kg, {block['collision']['parts']} {block['collision']['method']} parts)"
    )
    table = Table(title=title)
    for name, justify in (
        ("#", "right"),
        ("strategy", "left"),
        ("held", "center"),
        ("reason", "left"),
        ("moved mm", "right"),
        ("turned deg", "right"),
        ("sim s", "right"),
    ):
        table.add_column(name, justify=justify)  # type: ignore[arg-type]
    rows = [(i, g) for i, g in enumerate(document["grasps"]) if "sim" in g]
    shown = rows if top <= 0 else rows[:top]
    for i, g in shown:
        sim = g["sim"]
        moved = "" if sim["displacement"] is None else f"{1000 * sim['displacement']:.2f}"
        turned = "" if sim["rotation"] is None else f"{sim['rotation'] * 57.29577951308232:.2f}"
        table.add_row(
            str(i),
            str(g.get("strategy", "")),
            "yes" if sim["held"] else "no",
            sim["reason"] or "",
            moved,
            turned,
            f"{sim['sim_time']:.2f}",
        )
    if len(shown) < len(rows):
        table.caption = f"{len(rows) - len(shown)} more rows: --top 0 shows all"
    console = stdout_console()
    console.print(table)
    reasons = ", ".join(f"{count} {reason}" for reason, count in block["reasons"].items())
    skipped = len(document["grasps"]) - block["simulated"]
    console.print(
        f"held {block['held']} of {block['simulated']}; not held: {reasons}"
        + (f"; {skipped} {'not chosen by --index' if block.get('indices') is not None else 'without a pose'} skipped" if skipped else ""),
        markup=False,
    )


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("grasps_file", metavar="GRASPS")
@click.option("--object", "object_path", default=None, metavar="MESH", help="The object's mesh [default: object.mesh in the grasps file].")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh file.")
@click.option(
    "--hand",
    "hand_spec",
    default=None,
    metavar="NAME|FILE",
    help="Hand preset or file [default: the file's 'gripper', else generic].",
)
@click.option("--density", type=FINITE, default=None, metavar="KG/M3", help="Object density [default: 1000].")
@click.option("--mass", type=FINITE, default=None, metavar="KG", help="Object mass instead of density x volume (scales the inertia).")
@click.option("--mu", type=FINITE, default=None, help=f"Friction coefficient [default: the file's scoring.mu, else {DEFAULT_MU}].")
@click.option("--torsion", type=FINITE, default=None, metavar="M", help="Soft-finger torsion, m [default: the hand's contact_torsion].")
@protocol_options
@click.option("--workers", type=int, default=1, show_default=True, help="Worker processes (outcomes do not depend on it).")
@click.option("--json", "as_json", is_flag=True, help="Print the grasps document with a 'sim' record per grasp.")
@click.option("--jsonl", "as_jsonl", is_flag=True, help="Print one grasp per line.")
@click.option(
    "--index",
    "index_text",
    default=None,
    metavar="I,J,...",
    help="Simulate only these grasps (positions in GRASPS, from 0); the others pass through without a sim record.",
)
@click.option(
    "--top",
    type=int,
    default=None,
    help="Rows of the table [default: 20] and grasps in the pictures [default: 9, at most 12] (0: all).",
)
@click.option(
    "--png",
    "png_path",
    default=None,
    metavar="FILE.png",
    help="Draw the grasps' final states, a grid of the --index grasps or the first --top (pip install 'graspy[view]').",
)
@click.option("--view", "view_path", default=None, metavar="FILE.html", help="The same as a self-contained HTML page (3-D, plotly).")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option("-q", "--quiet", count=True, help="-q hides progress and notes; -qq also hides warnings.")
@click.pass_context
def simulate(
    ctx: click.Context,
    /,
    grasps_file: str,
    object_path: str | None,
    units: Any,
    hand_spec: str | None,
    density: float | None,
    mass: float | None,
    mu: float | None,
    torsion: float | None,
    workers: int,
    as_json: bool,
    as_jsonl: bool,
    index_text: str | None,
    top: int | None,
    png_path: str | None,
    view_path: str | None,
    output: str | None,
    quiet: int,
    **protocol: Any,
) -> int:
    """Execute every grasp of GRASPS in MuJoCo: close, lift, shake; is the object still held?

    GRASPS is a grasps file (JSON document or JSON Lines; '-' reads standard input) or a
    GraspNet .npy grasp array; every grasp with a pose is simulated with the hand the planner
    uses (docs/simulate.md: the protocol, its constants, the outcome reasons open_collision,
    no_contact, slipped, dropped). Needs the sim extra: pip install 'graspy[sim]'.

    --png and --view draw each chosen grasp as the simulation left it: the object at its final
    pose, the hand's boxes at the final finger travel, the contacts, and the centre of mass's
    displacement in the hand, titled with held or the reason, the displacement and rotation.

    \b
    Examples:
      graspy plan objects/cup.obj --hand panda --json | graspy simulate - --jsonl
      graspy simulate grasps.json --object scan.obj --units mm --mass 0.3 --workers 2 -o sim.json
      graspy simulate grasps.json --index 3,17 --png why.png --view why.html
    """
    from graspy.grasps import read_grasps
    from graspy.mesh import load_mesh
    from graspy.score import document_defaults
    from graspy.simulate import SimOptions, available, simulate_document

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    if as_json and as_jsonl:
        raise click.UsageError("choose one of --json and --jsonl")
    if density is not None and mass is not None:
        raise click.UsageError("choose one of --density and --mass")
    given: dict[str, Any] = {
        "density": density,
        "mass": mass,
        "torsion": torsion,
        **protocol_values(protocol),
        "workers": workers,
    }
    indices = _indices(index_text)
    if top is not None and top < 0:
        raise click.UsageError("--top must be 0 or more")
    if not available():
        from graspy.simulate import SIM_EXTRA_MESSAGE

        raise InputError(SIM_EXTRA_MESSAGE)
    # The picture's packages before the simulation, which may take minutes.
    if png_path is not None:
        optional_module("matplotlib.figure", "a PNG picture")
        optional_module("mpl_toolkits.mplot3d.art3d", "a PNG picture")
    if view_path is not None:
        optional_module("plotly.subplots", "an HTML view")
    grasp_set = read_grasps(grasps_file)
    planned = document_defaults(grasp_set)
    given["mu"] = planned.get("mu", _default("mu")) if mu is None else mu
    options = SimOptions(**{k: v for k, v in given.items() if v is not None})
    options.validate()
    mesh_source = object_path
    if mesh_source is None and grasp_set.mesh_path() is not None:
        mesh_source = str(grasp_set.mesh_path())
        units = units or grasp_set.document.get("object", {}).get("units")
    if mesh_source is None:
        raise InputError(f"{grasp_set.source}: no object mesh: pass --object MESH (the file has no object.mesh)")
    inputs = [grasps_file, mesh_source]
    for picture in (png_path, view_path):
        if picture is not None and any(same_file(picture, source) for source in inputs if os.path.exists(source)):
            raise InputError(f"{picture}: refusing to overwrite an input file")
    mesh = load_mesh(mesh_source, units=units)
    if quiet < 2:
        console = None
        for w in mesh.warnings:
            console = console or stderr_console()
            console.print(f"graspy: warning: {mesh_source}: {w.message}", markup=False)
    document = _run_with_progress(lambda report: simulate_document(grasp_set, mesh, hand_spec, options, report, indices), quiet)
    if png_path is not None or view_path is not None:
        _draw(document, mesh, hand_spec, grasp_set.document.get("gripper"), png_path, view_path, indices, top, inputs, quiet)
    if as_jsonl:
        emit_text("".join(dumps(g, indent=None) + "\n" for g in document["grasps"]), output, inputs)
    elif as_json or output is not None:
        emit_json(document, output, inputs=inputs)
    else:
        _print_table(document, mesh_source, 20 if top is None else top)
    return ExitCode.OK


def _indices(text: str | None) -> list[int] | None:
    """--index's grasps: comma-separated integers, 0 or more."""
    if text is None:
        return None
    try:
        values = [int(p) for p in text.replace(" ", ",").split(",") if p]
    except ValueError:
        raise InputError(f"--index must be grasp positions (integers from 0) separated by commas, got '{text}'") from None
    if not values or any(v < 0 for v in values):
        raise InputError(f"--index must be grasp positions (integers from 0) separated by commas, got '{text}'")
    return values


def _draw(
    document: dict[str, Any],
    mesh: Any,
    hand_spec: str | None,
    gripper: Any,
    png_path: str | None,
    view_path: str | None,
    indices: list[int] | None,
    top: int | None,
    inputs: list[str],
    quiet: int,
) -> None:
    """The pictures of the chosen grasps' final states (--index, else the first --top)."""
    from graspy import sim_view
    from graspy.hands import load_hand

    hand = load_hand(hand_spec if hand_spec is not None else gripper)
    chosen = [i for i in indices if "sim" in document["grasps"][i]] if indices is not None else None
    if chosen is not None and len(chosen) > sim_view.MAX_PANELS:
        if quiet < 1:
            stderr_console().print(
                f"graspy simulate: note: the pictures show the first {sim_view.MAX_PANELS} of the {len(chosen)} --index grasps",
                markup=False,
            )
        chosen = chosen[: sim_view.MAX_PANELS]
    if chosen is None:
        simulated = sum(1 for g in document["grasps"] if "sim" in g)
        wanted = sim_view.DEFAULT_PANELS if top is None else (simulated if top == 0 else top)
        if min(wanted, simulated) > sim_view.MAX_PANELS and quiet < 1:
            stderr_console().print(
                f"graspy simulate: note: the pictures show the first {sim_view.MAX_PANELS} of {min(wanted, simulated)} grasps"
                " (at most 12; --index picks others)",
                markup=False,
            )
    if not any("sim" in g for g in document["grasps"]):
        if quiet < 2:
            stderr_console().print("graspy: warning: no grasp was simulated: no picture drawn", markup=False)
        return
    if png_path is not None:
        sim_view.write_png(document, mesh, hand, png_path, inputs=inputs, indices=chosen, top=top)
    if view_path is not None:
        sim_view.write_html(document, mesh, hand, view_path, inputs=inputs, indices=chosen, top=top)
