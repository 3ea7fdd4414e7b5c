"""Seed 003's stereo vision (:mod:`graspy.stereo`): ``graspy detect MESH`` finds a known object's
pose in a calibrated pair; ``graspy render MESH`` makes synthetic scenes to test it with."""

from __future__ import annotations

from typing import Any

import click

from graspy import __version__
from graspy import defaults as _defaults
from graspy.cli.args import CONTEXT_SETTINGS, FINITE, OUTPUT_DIR, OUTPUT_FILE, OUTPUT_OR_STDOUT, SEED
from graspy.cli.args import pose_arg as _pose_arg
from graspy.cli.args import vector2 as _vector2
from graspy.cli.output import emit_json, stderr_console, stdout_console
from graspy.cli.output import table_printers as _tables
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe
from graspy.mesh import load_mesh


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh_path", metavar="MESH")
@click.option("--calib", "calib_path", required=True, metavar="CALIB.json", help="The cameras (docs/stereo.md).")
@click.option("--left", "left_path", required=True, metavar="LEFT.png", help="The first camera's image.")
@click.option("--right", "right_path", default=None, metavar="RIGHT.png", help="The second camera's image (omit for one camera).")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh file.")
@click.option("--top", type=int, default=3, show_default=True, help="Poses reported, best first.")
@click.option(
    "--threshold",
    type=FINITE,
    default=_defaults.DEFAULT_THRESHOLD,
    show_default=True,
    help="Exit 1 unless the best pose's confidence (how clearly it beats the next distinct pose, 0-1) reaches this.",
)
@click.option(
    "--min-contrast", type=FINITE, default=_defaults.DEFAULT_MIN_CONTRAST, show_default=True, metavar="GREY", help="sigma of the cns image."
)
@click.option(
    "--depth",
    default=None,
    metavar="NEAR,FAR",
    help="Search depths along the cameras' axis, m [default: from --support-plane, else where every camera sees the whole object].",
)
@click.option(
    "--support-plane",
    "support_plane",
    default=None,
    metavar="A,B,C,D",
    help="The table the object rests on: the plane A x + B y + C z = D (world, normal towards the cameras); narrows the depths.",
)
@click.option("--tilt", "tilt_deg", type=FINITE, default=0.0, show_default=True, metavar="DEG", help="Cone of tilts from upright searched.")
@click.option("--yaw-steps", type=int, default=12, show_default=True, help="Yaws searched (one when --symmetric z).")
@click.option(
    "--symmetric",
    type=click.Choice(["none", "z", "full"]),
    default="none",
    show_default=True,
    help="The object's symmetry: refinement and search skip the rotations it does not see.",
)
@click.option("--iterations", type=int, default=_defaults.DEFAULT_ITERATIONS, show_default=True, help="Refinement rounds.")
@click.option("--no-occlusion", is_flag=True, help="Keep contour samples hidden behind nearer faces (seed 003's rule).")
@click.option(
    "--crease",
    "crease_deg",
    type=FINITE,
    default=_defaults.DEFAULT_CREASE_DEG,
    show_default=True,
    metavar="DEG",
    help="Edges between visible faces bending more than this are contours (180: labels only).",
)
@click.option("--init-pose", default=None, metavar="POSE", help="Refine from this pose only (tracking): 4x4 JSON or a file.")
@click.option(
    "--overlay",
    "overlay_path",
    type=OUTPUT_FILE,
    default=None,
    metavar="FILE.png",
    help="Draw the best pose's contour over the left image.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the poses as JSON.")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
def detect(
    mesh_path: str,
    calib_path: str,
    left_path: str,
    right_path: str | None,
    units: Any,
    top: int,
    threshold: float,
    min_contrast: float,
    depth: str | None,
    support_plane: str | None,
    tilt_deg: float,
    yaw_steps: int,
    symmetric: str,
    iterations: int,
    no_occlusion: bool,
    crease_deg: float,
    init_pose: str | None,
    overlay_path: str | None,
    as_json: bool,
    output: str | None,
) -> int:
    """Find a known object's pose in a calibrated stereo pair (seed 003 section 4.1): the mesh's
    contour is scored against each image's contrast-normalised Sobel image over a global search
    and refined (docs/stereo.md).

    \b
    Examples:
      graspy render objects/cup.obj --pose 0.02,0,0 -o scene
      graspy detect objects/cup.obj --calib scene/calib.json --left scene/left.png --right scene/right.png --symmetric z
      graspy detect objects/cup.obj --calib c.json --left l.png --right r.png --init-pose pose.json --json
    """
    from graspy.stereo import DetectOptions, contours, load_calibration, load_grey, overlay_png
    from graspy.stereo import detect as run_detect

    calibration = load_calibration(calib_path)
    paths = [left_path] + ([right_path] if right_path else [])
    if len(paths) != len(calibration.cameras):
        raise InputError(f"{calib_path}: {len(calibration.cameras)} cameras but {len(paths)} images given")
    images = [load_grey(p, (c["width"], c["height"])) for p, c in zip(paths, calibration.cameras)]
    mesh = load_mesh(mesh_path, units=units)
    depths = _vector2(depth, "--depth") if depth is not None else None
    plane = _plane(support_plane) if support_plane is not None else None
    if top < 1 or iterations < 0 or yaw_steps < 1:
        raise InputError("--top and --yaw-steps must be >= 1 and --iterations >= 0")
    options = DetectOptions(
        min_contrast=min_contrast,
        depth=depths,
        support_plane=plane,
        tilt_deg=tilt_deg,
        yaw_steps=yaw_steps,
        symmetric=symmetric,
        top=top,
        iterations=iterations,
        occlusion=not no_occlusion,
        crease_deg=crease_deg,
        init_pose=_pose_arg(init_pose, "--init-pose") if init_pose else None,
    )
    found = run_detect(mesh, calibration, images, options)
    inputs = [mesh_path, calib_path, *paths]
    record = {
        "schema": "graspy.detections",
        "schema_version": 1,
        "graspy_version": __version__,
        "mesh": mesh_path,
        "calibration": calib_path,
        "images": paths,
        "threshold": threshold,
        "min_contrast": min_contrast,
        "mode": "refine" if init_pose else "search",
        "confidence": found.confidence,
        "found": found.confidence >= threshold,
        "detections": list(found),
        "candidates": found.candidates,
    }
    if overlay_path is not None and found:
        import numpy as np

        points = contours(mesh, calibration, np.asarray(found[0]["T_world_object"]))[0][0]
        from graspy.io import write_atomic

        write_atomic(overlay_path, overlay_png(images[0], points), inputs=inputs)
    if as_json or output is not None:
        emit_json(record, output, inputs=inputs)
    else:
        _tables().print_detections(stdout_console(), record)
    if not record["found"]:
        scores = [c["score"] for c in found.candidates]
        best = f"best score {scores[0]:.1f}" if scores else "no pose"
        stderr_console().print(
            f"graspy: unsure: confidence {found.confidence:.3f} < threshold {threshold:g} ({best}; the candidates are in the JSON)",
            markup=False,
        )
        return ExitCode.CHECK_FAILED
    return ExitCode.OK


def _plane(text: str) -> tuple[float, float, float, float]:
    import math

    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 4 or not all(math.isfinite(v) for v in values) or not any(values[:3]):
        raise InputError(f"--support-plane must be four finite numbers A,B,C,D with (A, B, C) not zero, got '{text}'")
    return (values[0], values[1], values[2], values[3])


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh_path", metavar="MESH")
@click.option(
    "--calib",
    "calib_path",
    default=None,
    metavar="CALIB.json",
    help="The cameras [default: the notes' 320x240 NAO-like pair, 6 cm baseline].",
)
@click.option(
    "--pose", "pose_text", default="0,0,0", show_default=True, metavar="POSE", help="T_world_object: 4x4 JSON (or a file), or x,y,z."
)
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh file.")
@click.option(
    "--clutter",
    type=click.Choice(["none", "moderate", "dense"]),
    default="moderate",
    show_default=True,
    help="Background clutter (rectangles, lines, discs: 0/0/0, 8/4/3, 25/15/8).",
)
@click.option("--noise", type=FINITE, default=3.0, show_default=True, metavar="GREY", help="Image noise sigma.")
@click.option("--empty", is_flag=True, help="Render the background alone (for false-alarm tests).")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the clutter and the noise.")
@click.option(
    "-o",
    "--output",
    "out_dir",
    type=OUTPUT_DIR,
    required=True,
    metavar="DIR",
    help="Write left.png, right.png, calib.json and truth.json here.",
)
def render(
    mesh_path: str, calib_path: str | None, pose_text: str, units: Any, clutter: str, noise: float, empty: bool, seed: int, out_dir: str
) -> int:
    """Render a synthetic stereo pair of MESH at a pose over a cluttered background, with the
    ground truth beside it (for tests, demos and checking a calibration).

    \b
    Examples:
      graspy render objects/cup.obj --pose 0.02,0,0 -o scene
      graspy render objects/cup.obj --calib calib.json --pose pose.json --clutter dense --seed 3 -o scene
    """
    from graspy.stereo import default_calibration, load_calibration, write_scene
    from graspy.stereo import render as run_render

    calibration = load_calibration(calib_path) if calib_path else default_calibration()
    mesh = load_mesh(mesh_path, units=units)
    pose = _pose_arg(pose_text, "--pose")
    counts = {"none": (0, 0, 0), "moderate": (8, 4, 3), "dense": (25, 15, 8)}[clutter]
    if not noise >= 0:
        raise InputError("--noise must be >= 0")
    images = run_render(mesh, calibration, pose, clutter=counts, noise=noise, seed=seed, with_object=not empty)
    truth = {
        "mesh": mesh_path,
        "T_world_object": None if empty else pose.tolist(),
        "empty": empty,
        "seed": seed,
        "clutter": clutter,
        "noise": noise,
    }
    written = write_scene(out_dir, calibration, images, truth)
    stderr_console().print(f"graspy render: wrote {', '.join(written)}", markup=False)
    return ExitCode.OK
