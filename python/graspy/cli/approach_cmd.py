"""Seed 003's approach and seed 000's corrections (:mod:`graspy.approach`): ``graspy reach build``
and ``graspy reach show`` (reachability maps), ``graspy path MAP`` (an A* approach path fitted
with a Bezier curve) and ``graspy correct OBJECT`` (tactile corrections)."""

from __future__ import annotations

from typing import Any

import click

from graspy import __version__
from graspy.cli.args import CONTEXT_SETTINGS, FINITE, OUTPUT_FILE, OUTPUT_OR_STDOUT, SEED, quiet_option
from graspy.cli.args import object_pose as _object_pose
from graspy.cli.args import vector3 as _vector3
from graspy.cli.output import emit_json, stderr_console, stdout_console
from graspy.cli.output import table_printers as _tables
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe
from graspy.hands import load_hand
from graspy.mesh import load_mesh


def _boxes(items: tuple[str, ...]) -> Any:
    import numpy as np

    rows = []
    for item in items:
        try:
            values = [float(v) for v in item.split(",")]
        except ValueError:
            values = []
        if len(values) != 6 or not all(np.isfinite(values)) or min(values[3:]) < 0:
            raise InputError(f"--box: '{item}' must be cx,cy,cz,hx,hy,hz (centre and half extents, m)")
        rows.append(values)
    return np.asarray(rows, dtype=float).reshape(-1, 6)


@click.group(context_settings=CONTEXT_SETTINGS)
def reach() -> None:
    """Seed 003's reachability maps: build one for an arm, draw it."""


@reach.command("build", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.option("--arm", "arm_spec", required=True, metavar="NAME|FILE", help="An arm preset (nao_left, ur5) or an arm JSON file.")
@click.option("-o", "--output", type=OUTPUT_FILE, required=True, metavar="MAP.npz", help="Write the map here (atomically).")
@click.option("--cells", type=int, default=50, show_default=True, help="Cells along each side of the cube.")
@click.option("--size", "half_size", type=FINITE, default=None, metavar="M", help="Half the cube's side [default: the arm's reach].")
@click.option("--bins", type=int, default=128, show_default=True, help="Approach directions per cell (a Fibonacci sphere).")
@click.option("--samples", type=int, default=1_000_000, show_default=True, help="Joint configurations sampled.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the samples.")
@quiet_option
@click.pass_context
def reach_build(
    ctx: click.Context, arm_spec: str, output: str, cells: int, half_size: float | None, bins: int, samples: int, seed: int, quiet: int
) -> int:
    """Sample an arm's forward kinematics into a reachability map (cells of reachable approach
    directions around the shoulder; docs/approach.md).

    \b
    Examples:
      graspy reach build --arm ur5 -o ur5.npz
      graspy reach build --arm my_arm.json --cells 30 --samples 200000 --seed 2 -o arm.npz
    """
    import sys

    from graspy.approach import build_map, load_arm

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    arm = load_arm(arm_spec)
    progress = None
    bar = None
    if quiet < 1 and sys.stderr.isatty():
        from rich.progress import Progress

        bar = Progress(console=stderr_console(), transient=True)
        task = bar.add_task("sampling the arm", total=samples)
        bar.start()

        def progress(done: int) -> None:
            bar.update(task, completed=done)

    try:
        reach_map = build_map(arm, cells=cells, half_size=half_size, bins=bins, samples=samples, seed=seed, progress=progress)
    finally:
        if bar is not None:
            bar.stop()
    reach_map.save(output)
    if quiet < 1:
        r = reach_map.reachability()
        stderr_console().print(
            f"graspy reach build: {arm.name}: {cells}^3 cells of {reach_map.cell * 100:.1f} cm, "
            f"{int((r > 0).sum())} reachable, {samples} samples -> {output}",
            markup=False,
        )
    return ExitCode.OK


@reach.command("show", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("map_path", metavar="MAP")
@click.option("--png", "png_path", type=OUTPUT_FILE, default=None, metavar="FILE.png", help="Draw the map as seed 003 Fig. 4(a) does.")
@click.option("--json", "as_json", is_flag=True, help="Print the map's summary as JSON.")
def reach_show(map_path: str, png_path: str | None, as_json: bool) -> int:
    """Summarise a reachability map, or draw it (cells coloured by how reachable they are).

    \b
    Examples:
      graspy reach show ur5.npz --png ur5.png
    """
    from graspy.approach import load_map

    reach_map = load_map(map_path)
    r = reach_map.reachability()
    top = float(r.max()) if r.size else 0.0
    # The same classes as the picture (graspy.approach_plot.map_png).
    levels = {
        "best": int((r >= 0.5 * top).sum()) if top > 0 else 0,
        "less": int(((r >= 0.2 * top) & (r < 0.5 * top)).sum()) if top > 0 else 0,
        "badly": int(((r > 0) & (r < 0.2 * top)).sum()),
    }
    summary: dict[str, Any] = {
        "map": map_path,
        "arm": reach_map.arm,
        "cells": reach_map.cells,
        "cell": reach_map.cell,
        "low": list(reach_map.core.low),
        "samples": int(reach_map.core.samples),
        "reachable_cells": int((r > 0).sum()),
        "mean_reachability": float(r[r > 0].mean()) if (r > 0).any() else 0.0,
        "levels": levels,
    }
    if png_path is not None:
        from graspy.approach_plot import write_map_png

        write_map_png(reach_map, png_path, inputs=[map_path])
    if as_json:
        emit_json(summary, None, inputs=[map_path])
    else:
        stdout_console().print(
            f"{map_path}: arm {summary['arm']}, {reach_map.cells}^3 cells of {reach_map.cell * 100:.1f} cm, "
            f"{summary['reachable_cells']} reachable (best {levels['best']}, less {levels['less']}, "
            f"badly {levels['badly']}), mean reachability {summary['mean_reachability']:.3f}",
            markup=False,
        )
    return ExitCode.OK


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("map_path", metavar="MAP")
@click.option("--start", required=True, metavar="X,Y,Z", help="The hand's start, shoulder frame, m.")
@click.option("--goal", required=True, metavar="X,Y,Z", help="The pre-grasp (via-posture) position, m.")
@click.option("--direction", default="0,0,-1", show_default=True, metavar="X,Y,Z", help="The approach direction at the goal.")
@click.option("--box", "boxes", multiple=True, metavar="CX,CY,CZ,HX,HY,HZ", help="An obstacle box (repeatable).")
@click.option("--object", "object_path", default=None, metavar="MESH", help="The object as an obstacle.")
@click.option("--object-pose", default=None, metavar="POSE", help="The object's pose: 4x4 JSON (or a file), or x,y,z.")
@click.option("--clearance", type=FINITE, default=0.02, show_default=True, metavar="M", help="Grow every cell by this for obstacles.")
@click.option("--turn-weight", type=FINITE, default=0.05, show_default=True, metavar="M/RAD", help="Cost of turning the approach, per rad.")
@click.option("--speed", type=FINITE, default=0.2, show_default=True, metavar="M/S", help="Speed along the fitted curve.")
@click.option("--samples", type=int, default=20, show_default=True, help="Poses sampled along the curve.")
@click.option("--json", "as_json", is_flag=True, help="Print waypoints, control points, samples and duration as JSON.")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option("--png", "png_path", type=OUTPUT_FILE, default=None, metavar="FILE.png", help="Plot waypoints, curve and commanded path.")
def path(
    map_path: str,
    start: str,
    goal: str,
    direction: str,
    boxes: tuple[str, ...],
    object_path: str | None,
    object_pose: str | None,
    clearance: float,
    turn_weight: float,
    speed: float,
    samples: int,
    as_json: bool,
    output: str | None,
    png_path: str | None,
) -> int:
    """Plan an approach path through a reachability map with A* and fit one cubic Bezier to it
    (seed 003 section 5.1).

    \b
    Examples:
      graspy path ur5.npz --start 0.3,0.2,0.3 --goal -0.3,0.3,0.2 --box 0,0.25,0.25,0.05,0.3,0.3
      graspy path ur5.npz --start 0.3,0,0.4 --goal 0.4,0.2,0.1 --object objects/cup.obj --object-pose 0.4,0.2,0 --json
    """
    from graspy.approach import fit_trajectory, load_map, plan_path

    reach_map = load_map(map_path)
    mesh = load_mesh(object_path) if object_path else None
    inputs = [map_path] + ([object_path] if object_path else [])
    found = plan_path(
        reach_map,
        _vector3(start, "--start"),
        _vector3(goal, "--goal"),
        _vector3(direction, "--direction"),
        boxes=_boxes(boxes),
        mesh=mesh,
        mesh_pose=_object_pose(object_pose) if mesh is not None else None,
        clearance=clearance,
        turn_weight=turn_weight,
    )
    if found is None:
        stderr_console().print(f"graspy: {map_path}: no approach path from {start} to {goal} through reachable, free cells", markup=False)
        return ExitCode.CHECK_FAILED
    if samples < 2:
        raise InputError("--samples must be >= 2")
    trajectory = fit_trajectory(found.waypoints, speed=speed)
    times, poses = trajectory.samples(samples)
    record = {
        "schema": "graspy.path",
        "schema_version": 1,
        "graspy_version": __version__,
        "map": map_path,
        "frame": "shoulder",
        "waypoints": found.waypoints.tolist(),
        "directions": found.directions.tolist(),
        "blocked_cells": found.blocked_cells,
        "bezier": {
            "control_points": trajectory.control.tolist(),
            "parameters": trajectory.parameters.tolist(),
            "length": trajectory.length,
            "rms_error": trajectory.rms_error(),
        },
        "duration": trajectory.duration,
        "speed": speed,
        "samples": [{"time": float(t), "position": p.tolist()} for t, p in zip(times, poses)],
    }
    if png_path is not None:
        from graspy.approach_plot import write_path_png

        write_path_png(record, png_path, inputs=inputs)
    if as_json or output is not None:
        emit_json(record, output, inputs=inputs)
    else:
        _tables().print_path(stdout_console(), record)
    return ExitCode.OK


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("object_path", metavar="OBJECT")
@click.option(
    "--offset",
    default="0.01,0.01,5",
    show_default=True,
    metavar="DX,DY,DEG",
    help="How far the object really is from where vision put it: m, m, degrees.",
)
@click.option("--inter-finger", type=FINITE, default=None, metavar="M", help="i of eq. (6.12) [default: the hand's inter_finger_distance].")
@click.option("--hand", "hand_spec", default="barrett", show_default=True, metavar="NAME|FILE", help="The three-finger hand.")
@click.option("--alpha-threshold", type=FINITE, default=2.0, show_default=True, metavar="DEG", help="Rotate only above this.")
@click.option("--z-threshold", type=FINITE, default=0.005, show_default=True, metavar="M", help="Translate only above this.")
@click.option("--max-corrections", type=int, default=10, show_default=True, help="Give up after this many corrections.")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh or contour file.")
@click.option("--json", "as_json", is_flag=True, help="Print the corrections as JSON.")
def correct(
    object_path: str,
    offset: str,
    inter_finger: float | None,
    hand_spec: str,
    alpha_threshold: float,
    z_threshold: float,
    max_corrections: int,
    units: Any,
    as_json: bool,
) -> int:
    """Simulate seed 000's tactile corrections (eqs. 6.12, 6.13): a three-finger hand closes on a
    planar OBJECT that is off its estimated pose, and corrects its orientation and position from
    the finger extensions until both are below threshold.

    \b
    Examples:
      graspy correct objects/box_c.obj --offset 0.01,0.015,8
      graspy correct objects/box_c.obj --offset 0.02,0,0 --json     # off the grasping axis: not seen
    """
    import math

    from graspy.approach import simulate_corrections
    from graspy.cops import load_contour

    contour = load_contour(object_path, units=units, points=0 if not object_path.lower().endswith((".obj", ".stl", ".ply")) else 360)
    hand = load_hand(hand_spec)
    i = inter_finger if inter_finger is not None else hand.inter_finger_distance
    if not (i and i > 0):
        raise InputError(f"hand '{hand.name}' has no inter_finger_distance; give --inter-finger")
    dx, dy, deg = _vector3(offset, "--offset")
    centred = contour.points - contour.barycenter
    result = simulate_corrections(
        centred,
        (dx, dy, math.radians(deg)),
        inter_finger=i,
        alpha_threshold=math.radians(alpha_threshold),
        z_threshold=z_threshold,
        max_corrections=max_corrections,
    )
    result.update({"object": object_path, "offset": {"x": dx, "y": dy, "angle": math.radians(deg)}, "hand": hand.name})
    if as_json:
        emit_json(result, None, inputs=[object_path])
    else:
        _tables().print_corrections(stdout_console(), result)
    return ExitCode.OK if result["outcome"] == "converged" else ExitCode.CHECK_FAILED
