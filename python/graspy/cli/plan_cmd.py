"""``graspy plan MESH``: ranked grasp candidates for a hand (:func:`graspy.plan.plan`), and with
``--planar`` seed 002's three-finger planar grasps; what it writes, ``graspy score`` reads."""

from __future__ import annotations

from typing import Any

import click

from graspy.cli.args import (
    CONE_EDGES,
    CONTEXT_SETTINGS,
    FINITE,
    OUTPUT_FILE,
    OUTPUT_OR_STDOUT,
    SAMPLES,
    SEED,
    analysis_options,
    quiet_option,
)
from graspy.cli.args import object_pose as _object_pose
from graspy.cli.args import pose_arg as _pose_arg
from graspy.cli.args import vector3 as _vector3
from graspy.cli.output import dumps, emit_json, emit_text, stderr_console, stdout_console, write_npy_atomic
from graspy.cli.output import print_warnings as _print_warnings
from graspy.cli.output import table_printers as _tables
from graspy.exit_codes import ExitCode, describe
from graspy.hands import load_hand
from graspy.mesh import load_mesh
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh", metavar="MESH")
@analysis_options
@click.option(
    "-n",
    "--samples",
    type=SAMPLES,
    default=2000,
    show_default=True,
    help="Surface points sampled for antipodal candidates (each gives up to --rotations).",
)
@click.option(
    "--rotations",
    type=int,
    default=4,
    show_default=True,
    help="Approach directions per antipodal pair, over the half circle that does not come from below.",
)
@click.option("--top", type=int, default=20, show_default=True, help="Grasps kept, best first (0: all feasible).")
@click.option(
    "--diverse",
    type=FINITE,
    default=0.001,
    show_default=True,
    metavar="M",
    help="Collapse grasps whose contacts all lie within M of a better grasp's (0: keep all).",
)
@click.option(
    "--min-hold",
    type=FINITE,
    default=0.5,
    show_default=True,
    metavar="P",
    help="Leave out grasps less likely than P to hold (their p_hold; 0: keep all). Only the default ranking has a p_hold.",
)
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the surface samples (recorded in the output).")
@click.option("--mu", type=FINITE, default=DEFAULT_MU, show_default=True, help="Friction coefficient.")
@click.option("--cone-edges", type=CONE_EDGES, default=DEFAULT_CONE_EDGES, show_default=True, help="Edges k of the friction pyramid.")
@click.option("--torsion", type=FINITE, default=None, metavar="M", help="Soft-finger torsion, m [default: the hand's contact_torsion].")
@click.option(
    "--torque-radius",
    type=FINITE,
    default=None,
    metavar="M",
    help="Torque radius r [default: largest distance from the centre of mass to a vertex].",
)
@click.option(
    "--weights",
    default=None,
    metavar="NAME=X,...",
    help="Ranking weights: force_closure, epsilon, com_distance, margin, concavity, balance, pad_offset, contact_patch, depth "
    "[default: the hand file's [weights], else docs/plan.md's].",
)
@click.option("--robustness", is_flag=True, help="Also score the kept grasps' robustness to object pose errors.")
@click.option("--json", "as_json", is_flag=True, help="Print the grasps document (schema graspy.grasps v1).")
@click.option("--jsonl", "as_jsonl", is_flag=True, help="Print one grasp per line.")
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["graspy", "graspnet", "dexnet"]),
    default="graspy",
    show_default=True,
    help="Output format: graspy's document, GraspNet's 17-value rows or Dex-Net's grasp vectors (.npy with -o FILE.npy, else JSON rows).",
)
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the output to FILE (atomically).")
@click.option(
    "--view",
    "view_path",
    type=OUTPUT_FILE,
    default=None,
    metavar="FILE.html",
    help="Write a self-contained HTML page with the mesh and the grasps, coloured by score.",
)
@click.option("--png", "png_path", type=OUTPUT_FILE, default=None, metavar="FILE.png", help="Write a static picture of the grasps.")
@click.option(
    "--reach",
    "reach_path",
    default=None,
    metavar="MAP",
    help="Check each grasp against a reachability map (graspy reach build) and rank reachable ones first.",
)
@click.option(
    "--object-pose",
    default=None,
    metavar="POSE",
    help="With --reach: the object's pose in the shoulder frame, 4x4 JSON (or a file), or x,y,z.",
)
@click.option(
    "--body-offsets",
    default=None,
    metavar="auto|X,Y,Z;...",
    help="With --reach: body (shoulder) offsets to try; 'auto': towards the map's region centres (seed 003 Fig. 6).",
)
@click.option(
    "--pose",
    "world_pose",
    default=None,
    metavar="POSE",
    help="The object's pose in the world (4x4 JSON, a file, or 'graspy detect --json' output): "
    "each grasp also gets T_world_gripper and world contacts.",
)
@click.option(
    "--planar",
    is_flag=True,
    help="Seed 002's three-finger planar grasps from above (a hand with [planar], e.g. barrett); MESH may also be a contour file.",
)
@click.option(
    "--model", "model_path", default=None, metavar="MODEL", help="--planar: rank by the reliability a model from 'graspy learn' predicts."
)
@click.option(
    "--error-table",
    type=click.Choice(["2a", "2b", "2c"]),
    default=None,
    help="--planar with --model: the error table of the risk [default: the model's].",
)
@quiet_option
@click.pass_context
def plan_command(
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
    samples: int,
    rotations: int,
    top: int,
    diverse: float,
    min_hold: float,
    seed: int,
    mu: float,
    cone_edges: int,
    torsion: float | None,
    torque_radius: float | None,
    weights: str | None,
    robustness: bool,
    as_json: bool,
    as_jsonl: bool,
    fmt: str,
    output: str | None,
    view_path: str | None,
    png_path: str | None,
    reach_path: str | None,
    object_pose: str | None,
    body_offsets: str | None,
    world_pose: str | None,
    planar: bool,
    model_path: str | None,
    error_table: str | None,
    quiet: int,
) -> int:
    """Ranked grasp candidates on MESH for a hand, as a grasps document.

    Candidates come from antipodal sampling, seed 000's grip rule for the object's shape class
    and seed 004's flat-object strategy (alpha, beta, gamma); each is executed with the hand's
    boxes (approach from the via-posture, fingers closing until they touch), scored and ranked
    (docs/plan.md). What it writes, 'graspy score' reads.

    \b
    Examples:
      graspy plan objects/cup.obj
      graspy plan objects/plate.obj --hand ramcip --top 5 --json > plate.json
      graspy plan m.obj --json | graspy score - --object m.obj
      graspy plan m.obj --format graspnet -o grasps.npy
      graspy plan objects/box_c.obj --hand barrett --planar --top 5
    """
    from graspy.plan import PlanOptions, parse_weights, plan

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    if as_json and as_jsonl:
        raise click.UsageError("choose one of --json and --jsonl")
    if planar:
        if fmt != "graspy" or view_path or png_path:
            raise click.UsageError("--planar writes graspy grasps only (no --format, --view or --png)")
        return _plan_planar(mesh, units, hand_spec, support_normal, top, model_path, error_table, as_json, as_jsonl, output, quiet)
    if model_path is not None:
        raise click.UsageError("--model ranks --planar grasps; to predict reliability of any grasps use 'graspy score --model'")
    if fmt != "graspy" and as_jsonl:
        raise click.UsageError("--jsonl writes graspy grasps; use --format graspy")
    normal = _vector3(support_normal, "--support-normal")
    hand = load_hand(hand_spec)
    loaded = load_mesh(mesh, units=units)
    _print_warnings(mesh, loaded.warnings, quiet)
    options = PlanOptions(
        samples=samples,
        rotations=rotations,
        mu=mu,
        cone_edges=cone_edges,
        torsion=torsion,
        seed=seed,
        top=top,
        torque_radius=torque_radius,
        diverse=diverse,
        min_hold=min_hold,
        weights=parse_weights(weights) if weights else {},
        analysis={
            "density": density,
            "hand_size": hand_size,
            "hand_spread": hand_spread,
            "sos_ks": sos_ks,
            "support_normal": list(normal),
            "top_reachable": top_reachable,
            "deformable": deformable,
            "deformation_allowed": deformation_allowed,
        },
    )
    document = _plan_with_progress(plan, loaded, hand, options, quiet)
    if reach_path is not None:
        _rank_by_reach(document, reach_path, object_pose, body_offsets, quiet)
    if world_pose is not None:
        _to_world(document, _pose_arg(world_pose, "--pose"))
    if robustness and document["grasps"]:
        from graspy.grasps import GraspSet
        from graspy.robustness import RobustnessOptions
        from graspy.score import ScoreOptions, score_grasps

        scoring = document["scoring"]
        scored = score_grasps(
            GraspSet(document=document, source=mesh),
            loaded,
            ScoreOptions(
                mu=mu,
                cone_edges=cone_edges,
                torsion=scoring["torsion"],
                torque_radius=scoring["torque_radius"],
                hand=hand,
                seed=seed,
                robustness=RobustnessOptions(seed=seed),
            ),
        )
        for g, s in zip(document["grasps"], scored["grasps"]):
            g["scores"]["robustness"] = s["scores"].get("robustness")
    inputs = [mesh]
    if view_path is not None or png_path is not None:
        from graspy import view

        if view_path is not None:
            view.write_html(document, loaded, hand, view_path, inputs=inputs)
        if png_path is not None:
            view.write_png(document, loaded, hand, png_path, inputs=inputs)
    if fmt != "graspy":
        from graspy.export import export_document, to_dexnet, to_graspnet

        rows = to_graspnet(document, hand) if fmt == "graspnet" else to_dexnet(document, hand)
        if output is not None and output.endswith(".npy"):
            write_npy_atomic(output, rows, inputs=inputs)
        else:
            emit_json(export_document(rows, fmt), output, inputs=inputs)
    elif as_jsonl:
        emit_text("".join(dumps(g, indent=None) + "\n" for g in document["grasps"]), output, inputs)
    elif as_json or output is not None:
        emit_json(document, output, inputs=inputs)
    else:
        _tables().print_plan(stdout_console(), document)
    stats = document["planning"]["stats"]
    if not document["grasps"] and quiet < 2 and stats["unlikely"]:
        stderr_console().print(
            f"graspy: warning: {mesh}: none of the {stats['unlikely']} feasible grasps for hand '{hand.name}' is likely to hold "
            f"(p_hold < {min_hold:g}); '--min-hold 0' lists them",
            markup=False,
        )
    elif not document["grasps"] and quiet < 2:
        stderr_console().print(
            f"graspy: warning: {mesh}: no feasible grasp for hand '{hand.name}' among {stats['candidates']} candidates "
            f"({stats['collides_object']} hit the object, {stats['collides_support']} the support, "
            f"{stats['too_wide']} too wide, {stats['missed']} closed on nothing)",
            markup=False,
        )
    return ExitCode.OK


plan_command.name = "plan"


def _to_world(document: dict[str, Any], pose: Any) -> None:
    """Adds world-frame copies of every grasp's pose and contacts (the object frame stays the
    document's frame, so 'graspy score' reads it as before)."""
    import numpy as np

    document.setdefault("object", {})["T_world_object"] = pose.tolist()
    for g in document["grasps"]:
        if "T_object_gripper" in g:
            g["T_world_gripper"] = (pose @ np.asarray(g["T_object_gripper"], dtype=float)).tolist()
        if g.get("contacts"):
            c = np.asarray(g["contacts"], dtype=float)
            g["contacts_world"] = (c @ pose[:3, :3].T + pose[:3, 3]).tolist()


def _rank_by_reach(document: dict[str, Any], reach_path: str, object_pose: str | None, body_offsets: str | None, quiet: int) -> None:
    from graspy.approach import load_map, select_grasps

    offsets: Any = None
    if body_offsets == "auto":
        offsets = "auto"
    elif body_offsets:
        offsets = [_vector3(item, "--body-offsets") for item in body_offsets.split(";") if item.strip()]
    counts = select_grasps(document, load_map(reach_path), _object_pose(object_pose), offsets=offsets)
    # Stable: reachable grasps first, each group in the planner's order; ranks renumbered.
    document["grasps"].sort(key=lambda g: not g.get("reach", {}).get("reachable", False))
    for rank, g in enumerate(document["grasps"]):
        if "rank" in g:
            g["rank"] = rank
    document["reach"] = {"map": reach_path, **counts}
    if quiet < 1:
        stderr_console().print(f"graspy plan: {counts['reachable']} of {counts['grasps']} grasps reachable with {reach_path}", markup=False)


def _plan_planar(
    object_path: str,
    units: Any,
    hand_spec: str,
    support_normal: str,
    top: int,
    model_path: str | None,
    error_table: str | None,
    as_json: bool,
    as_jsonl: bool,
    output: str | None,
    quiet: int,
) -> int:
    from graspy.cops import load_contour
    from graspy.reliability import load_model, plan_planar

    hand = load_hand(hand_spec)
    contour = load_contour(object_path, units=units, support_normal=_vector3(support_normal, "--support-normal"))
    if quiet < 2:
        for message in contour.warnings:
            stderr_console().print(f"graspy: warning: {object_path}: {message}", markup=False)
    model = load_model(model_path) if model_path else None
    document = plan_planar(contour, hand, top=top or None, model=model, table=error_table or (model.table if model else "2a"))
    inputs = [object_path] + ([model_path] if model_path else [])
    if as_jsonl:
        emit_text("".join(dumps(g, indent=None) + "\n" for g in document["grasps"]), output, inputs)
    elif as_json or output is not None:
        emit_json(document, output, inputs=inputs)
    else:
        _tables().print_planar(stdout_console(), document)
    if not document["grasps"] and quiet < 2:
        rejected = ", ".join(f"{n} {why}" for why, n in document["planner"]["rejected"].items() if n)
        stderr_console().print(
            f"graspy: warning: {object_path}: no feasible planar grasp for hand '{hand.name}' ({rejected})", markup=False
        )
    return ExitCode.OK


def _plan_with_progress(plan: Any, mesh: Any, hand: Any, options: Any, quiet: int) -> dict[str, Any]:
    """Runs the planner with a rich progress bar on stderr when stderr is a terminal."""
    import sys

    if quiet or not sys.stderr.isatty():
        return dict(plan(mesh, hand=hand, options=options))
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("planning"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), console=stderr_console(), transient=True
    ) as bar:
        task = bar.add_task("plan", total=None)

        def report(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total or None)

        return dict(plan(mesh, hand=hand, options=options, progress=report))
