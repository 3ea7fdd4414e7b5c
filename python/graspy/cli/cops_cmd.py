"""``graspy cops OBJECT``: seed 001's human-like thumb and index-finger grasps on a planar object
(:func:`graspy.cops.penalty_map`)."""

from __future__ import annotations

from typing import Any

import click

from graspy.cli.args import CONTEXT_SETTINGS, FINITE, OUTPUT_FILE, OUTPUT_OR_STDOUT, quiet_option
from graspy.cli.args import vector2 as _vector2
from graspy.cli.args import vector3 as _vector3
from graspy.cli.output import emit_json, stderr_console, stdout_console, write_npy_atomic
from graspy.cli.output import table_printers as _tables
from graspy.defaults import DEFAULT_DENSITY
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe


def _name_values(text: str | None, option: str) -> dict[str, float]:
    """'a=1,b=2' as {'a': 1.0, 'b': 2.0}."""
    out: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in (text or "").split(","))):
        name, _, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"{option}: '{item}' must be NAME=NUMBER") from None
    return out


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("object_path", metavar="OBJECT")
@click.option(
    "--points",
    type=int,
    default=360,
    show_default=True,
    help="Contour points, evenly spaced by arc length (0 keeps a contour file's points).",
)
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh or contour file [default: m].")
@click.option(
    "--height",
    type=FINITE,
    default=None,
    metavar="M",
    help=f"A contour file's object height, m [default: the file's 'height', else {0.01}].",
)
@click.option(
    "--support-normal",
    default="0,0,1",
    show_default=True,
    metavar="X,Y,Z",
    help="A mesh's support normal: the contour is its cross-section at mid-height.",
)
@click.option(
    "--nga",
    type=FINITE,
    default=90.0,
    show_default=True,
    metavar="DEG",
    help="Natural grasp angle: of the thumb->index axis, degrees counter-clockwise from +x seen from above.",
)
@click.option("--symmetric-nga", is_flag=True, help="One NGA penalty for both directions (seed 001 Fig. 6's reduced model).")
@click.option("--rules", default="gamma,alpha,tau,lambda", show_default=True, help="The rules switched on (seed 001 Fig. 4's maps).")
@click.option(
    "--weight",
    "weights",
    default=None,
    metavar="NAME=A,...",
    help="Override penalty weights a of f = a x^b: gamma, alpha_cw, alpha_ccw, tau, lambda.",
)
@click.option("--exponent", "exponents", default=None, metavar="NAME=B,...", help="Override penalty exponents b, same names.")
@click.option("--start", default=None, metavar="X,Y", help="The hand's start point, m [default: 0.36 m along +x from the barycenter].")
@click.option("--mass", type=FINITE, default=None, metavar="KG", help="Object mass [default: density x volume, or x area x height].")
@click.option("--density", type=FINITE, default=DEFAULT_DENSITY, show_default=True, help="Density, kg/m^3.")
@click.option("--barycenter", default=None, metavar="X,Y", help="Override the barycenter (default: the contour's area centroid).")
@click.option("--top", type=int, default=5, show_default=True, help="The best grasp and the next local minima (0: all).")
@click.option(
    "--separation",
    type=FINITE,
    default=None,
    metavar="M",
    help="Minima closer than this contour length at both contacts are one grasp [default: 5% of the perimeter].",
)
@click.option(
    "--observed",
    default=None,
    metavar="GRASPS",
    help="Grasps people chose (thumb first, index second): their quality index q and its mean.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the best grasps as a grasps document.")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option(
    "--npy", "npy_path", type=OUTPUT_FILE, default=None, metavar="FILE", help="Write the raw N x N map (thumb rows, finger columns)."
)
@click.option(
    "--png", "png_path", type=OUTPUT_FILE, default=None, metavar="FILE", help="Draw the map in seed 001's layout beside the contour."
)
@quiet_option
@click.pass_context
def cops(
    ctx: click.Context,
    object_path: str,
    points: int,
    units: Any,
    height: float | None,
    support_normal: str,
    nga: float,
    symmetric_nga: bool,
    rules: str,
    weights: str | None,
    exponents: str | None,
    start: str | None,
    mass: float | None,
    density: float,
    barycenter: str | None,
    top: int,
    separation: float | None,
    observed: str | None,
    as_json: bool,
    output: str | None,
    npy_path: str | None,
    png_path: str | None,
    quiet: int,
) -> int:
    """Human-like thumb and index-finger grasps on a planar OBJECT (seed 001's CoPS model).

    OBJECT is a mesh (its cross-section parallel to the support plane at mid-height) or a contour
    file: JSON {"points": [[x, y], ...]} (optional "normals", "barycenter", "mass", "height") or
    CSV x,y lines, metres, counter-clockwise seen from above. Every ordered pair of contour
    points is a grasp, penalised by force closure, the natural grasp angle, torque and movement
    distance (docs/cops.md).

    \b
    Examples:
      graspy cops objects/cops_ellipse.obj
      graspy cops objects/cops_disc.obj --nga 60 --rules gamma,alpha --png map.png
      graspy cops shape.json --observed people.json
      graspy cops objects/cops_ellipse.obj --json | graspy score -
    """
    from graspy.cops import CopsOptions, load_contour, penalty_map, to_document

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    if top < 0:
        raise InputError("--top must be >= 0")
    normal = _vector3(support_normal, "--support-normal")
    contour = load_contour(object_path, points=points, units=units, height=height, support_normal=normal)
    if quiet < 2:
        for message in contour.warnings:
            stderr_console().print(f"graspy: warning: {object_path}: {message}", markup=False)
    options = CopsOptions(
        nga_deg=nga,
        start=_vector2(start, "--start") if start else None,
        mass=mass,
        density=density,
        barycenter=_vector2(barycenter, "--barycenter") if barycenter else None,
        rules=tuple(r.strip() for r in rules.split(",") if r.strip()),
        symmetric_nga=symmetric_nga,
        weights=_name_values(weights, "--weight"),
        exponents=_name_values(exponents, "--exponent"),
    )
    result = penalty_map(contour, options)
    document = to_document(result, top, separation)
    inputs = [object_path] + ([observed] if observed else [])
    if observed is not None:
        from graspy.cops import observed_quality

        document["observed"] = observed_quality(result, observed)
    if npy_path is not None:
        write_npy_atomic(npy_path, result.map, inputs=inputs)
    if png_path is not None:
        from graspy.cops_plot import write_png

        seen = [(g["thumb_index"], g["finger_index"]) for g in document["observed"]["grasps"]] if observed else None
        write_png(result, png_path, top=top, inputs=inputs, observed=seen, separation=separation)
    if as_json or output is not None:
        emit_json(document, output, inputs=inputs)
    else:
        _tables().print_cops(stdout_console(), document)
    return ExitCode.OK
