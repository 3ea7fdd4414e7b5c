"""The click application. Each command parses options, calls the graspy API, and prints."""

from __future__ import annotations

from typing import Any

import click

from graspy import __version__
from graspy import defaults as _defaults
from graspy.cli.args import vector3 as _vector3
from graspy.cli.output import dumps, emit_json, emit_text, stderr_console, stdout_console, write_npy_atomic
from graspy.defaults import DEFAULT_DENSITY
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe
from graspy.hands import DEFAULT_HAND, hand_presets, load_hand
from graspy.mesh import MeshWarning, load_mesh
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU


def _tables() -> Any:
    """graspy.cli.tables, imported when a table is printed (rich's tables cost about 20 ms of
    every command's start, and --json runs print none)."""
    from graspy.cli import tables

    return tables


CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


def _read_pose_pairs(path: str) -> list[tuple[Any, Any]]:
    """Reads [{"truth": 4x4, "estimate": 4x4}, ...] object pose pairs."""
    import json

    import numpy as np

    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise InputError(f"{path}: cannot read file: no such file") from None
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: not a valid pose pairs file: {error}") from None
    if not isinstance(data, list) or not data:
        raise InputError(f"{path}: expected a non-empty list of {{truth, estimate}} pose pairs")
    pairs = []
    for i, item in enumerate(data):
        try:
            truth, estimate = np.asarray(item["truth"], float), np.asarray(item["estimate"], float)
        except (KeyError, TypeError, ValueError):
            raise InputError(f"{path}: pair {i}: needs 'truth' and 'estimate' 4x4 matrices") from None
        finite = np.isfinite(truth).all() and np.isfinite(estimate).all()
        if truth.shape != (4, 4) or estimate.shape != (4, 4) or not finite:
            raise InputError(f"{path}: pair {i}: 'truth' and 'estimate' must be finite 4x4 matrices")
        pairs.append((truth, estimate))
    return pairs


def _print_warnings(source: str, warnings: list[MeshWarning], quiet: int) -> None:
    # No console (rich, about 15 ms) when there is nothing to print.
    if quiet >= 2 or not warnings:
        return
    console = stderr_console()
    for w in warnings:
        console.print(f"graspy: warning: {source}: {w.message}", markup=False)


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
        click.option("--density", type=float, default=DEFAULT_DENSITY, show_default=True, help="Density, kg/m^3."),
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
            type=float,
            default=None,
            metavar="M",
            help="Seed 000's comfortable hand opening H, m [default: the hand's, 0.15].",
        ),
        click.option(
            "--hand-spread",
            type=float,
            default=None,
            metavar="M",
            help="Seed 004's hand spread s_hand, m [default: the hand's max opening].",
        ),
        click.option(
            "--sos-ks",
            type=float,
            default=1.0,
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
      graspy plan objects/cup.obj --json | graspy score - --jsonl
      graspy hands
    """
    ctx.ensure_object(dict)
    ctx.obj["quiet"] = quiet


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh", metavar="MESH")
@analysis_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (schema graspy.analysis v1).")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON record to FILE (atomically) instead of stdout.")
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


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("grasps_file", metavar="GRASPS")
@click.option("--object", "object_path", default=None, metavar="MESH", help="The object's mesh [default: object.mesh in the grasps file].")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh file.")
@click.option(
    "--mu",
    type=float,
    default=None,
    help=f"Friction coefficient (a grasp's own 'mu' wins) [default: the file's scoring.mu, else {DEFAULT_MU}].",
)
@click.option(
    "--cone-edges",
    type=int,
    default=None,
    help=f"Edges k of the friction pyramid [default: the file's scoring.cone_edges, else {DEFAULT_CONE_EDGES}].",
)
@click.option(
    "--torsion",
    type=float,
    default=None,
    metavar="M",
    help="Soft-finger torsion: largest torsional moment per unit normal force, m (0: hard contacts) "
    "[default: the file's scoring.torsion, else 0].",
)
@click.option(
    "--torque-radius",
    type=float,
    default=None,
    metavar="M",
    help="Torque radius r [default: largest distance from the centre of mass to a vertex].",
)
@click.option("--linf", is_flag=True, help="Also compute the L-infinity (max-magnitude) epsilon.")
@click.option("--no-volume", is_flag=True, help="Skip the 6-D hull volume (epsilon is then about 3x faster).")
@click.option(
    "--hand",
    "hand_spec",
    default=None,
    metavar="NAME|FILE",
    help="Gripper for grasps given as a pose [default: the file's 'gripper', else generic].",
)
@click.option("--simox", is_flag=True, help="Also compute simox_quality: how the object wrench space fits in the GWS.")
@click.option("--ows-samples", type=int, default=300, show_default=True, help="Surface samples of the object wrench space.")
@click.option("--robustness", is_flag=True, help="Robustness to object pose errors (seed 004 section 3.2).")
@click.option(
    "--robust",
    is_flag=True,
    help="Dex-Net 2.0's robust quality of grasps with poses: P(force closure), mean and lower-decile epsilon "
    "under gripper pose, friction and centre-of-mass noise (docs/quality.md).",
)
@click.option("--robust-samples", type=int, default=32, show_default=True, help="--robust: samples per grasp.")
@click.option(
    "--pos-sigma",
    type=float,
    default=0.005,
    show_default=True,
    metavar="M",
    help="Robustness: std. dev. of the object's displacement per axis, m.",
)
@click.option(
    "--rot-sigma",
    type=float,
    default=0.0873,
    show_default=True,
    metavar="RAD",
    help="Robustness: std. dev. of the rotation vector per axis, rad (about the centre of mass).",
)
@click.option("--samples", type=int, default=50, show_default=True, help="Robustness: pose errors sampled per grasp.")
@click.option(
    "--perturb",
    type=click.Choice(["both", "position", "orientation"]),
    default="both",
    show_default=True,
    help="Robustness: which part of the pose error to apply.",
)
@click.option(
    "--pose-pairs",
    default=None,
    metavar="FILE",
    help="Robustness: JSON list of {truth, estimate} 4x4 object poses instead of the noise model.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the OWS samples and pose errors.")
@click.option(
    "--convention",
    type=click.Choice(["graspy", "graspit", "dexnet", "simox"]),
    default="graspy",
    show_default=True,
    help="Score as graspy defines the metrics, or reproduce a peer's numbers (docs/quality.md).",
)
@click.option(
    "--model",
    "model_path",
    default=None,
    metavar="MODEL",
    help="Predict each grasp's reliability class A-E from its seed 002 features with a model from 'graspy learn'.",
)
@click.option(
    "--error-table",
    type=click.Choice(["2a", "2b", "2c"]),
    default=None,
    help="With --model: the error table of the least-risk class [default: the model's].",
)
@click.option("--min-epsilon", type=float, default=None, metavar="X", help="Exit with status 1 unless some grasp reaches this epsilon.")
@click.option("--json", "as_json", is_flag=True, help="Print the scored grasps document.")
@click.option("--jsonl", "as_jsonl", is_flag=True, help="Print one scored grasp per line (streaming).")
@click.option("--top", type=int, default=20, show_default=True, help="Rows of the table (0: all).")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@quiet_option
@click.pass_context
def score(
    ctx: click.Context,
    grasps_file: str,
    object_path: str | None,
    units: Any,
    mu: float | None,
    cone_edges: int | None,
    torsion: float | None,
    torque_radius: float | None,
    linf: bool,
    no_volume: bool,
    hand_spec: str | None,
    simox: bool,
    ows_samples: int,
    robustness: bool,
    robust: bool,
    robust_samples: int,
    pos_sigma: float,
    rot_sigma: float,
    samples: int,
    perturb: str,
    pose_pairs: str | None,
    seed: int,
    convention: str,
    model_path: str | None,
    error_table: str | None,
    min_epsilon: float | None,
    as_json: bool,
    as_jsonl: bool,
    top: int,
    output: str | None,
    quiet: int,
) -> int:
    """Force closure, epsilon, volume and seed 000 criteria of every grasp in GRASPS.

    GRASPS is a grasps file (JSON document or JSON Lines; '-' reads standard input) or a
    GraspNet .npy grasp array. A grasp needs 'contacts' (m, object frame) or a gripper 'pose'
    (4x4 T_object_gripper, closed against the mesh); normals, tangents and mu are optional.
    Other keys pass through unchanged (docs/grasps.md).

    \b
    Examples:
      graspy score grasps.json --object objects/cup.obj
      graspy plan m.obj --json | graspy score - --object m.obj --jsonl
      graspy score grasps.json --object m.obj --min-epsilon 0.05 -q
    """
    from graspy.grasps import read_grasps
    from graspy.robustness import RobustnessOptions, RobustQualityOptions
    from graspy.score import ScoreOptions, document_defaults, score_grasps

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    if as_json and as_jsonl:
        raise click.UsageError("choose one of --json and --jsonl")
    grasp_set = read_grasps(grasps_file)
    planned = document_defaults(grasp_set)
    mu = planned.get("mu", DEFAULT_MU) if mu is None else mu
    cone_edges = planned.get("cone_edges", DEFAULT_CONE_EDGES) if cone_edges is None else cone_edges
    torsion = planned.get("torsion") if torsion is None else torsion
    mesh = None
    mesh_source = object_path
    if object_path is None and grasp_set.mesh_path() is not None:
        mesh_source = str(grasp_set.mesh_path())
        units = units or grasp_set.document.get("object", {}).get("units")
    if mesh_source is not None:
        mesh = load_mesh(mesh_source, units=units)
        _print_warnings(mesh_source, mesh.warnings, quiet)
    robust_options = None
    if robustness:
        pairs = _read_pose_pairs(pose_pairs) if pose_pairs else None
        robust_options = RobustnessOptions(
            samples=samples, position_sigma=pos_sigma, rotation_sigma=rot_sigma, kind=perturb, seed=seed, pairs=pairs
        )
    if simox and ows_samples < 1:
        raise InputError("--ows-samples must be at least 1")
    options = ScoreOptions(
        mu=mu,
        cone_edges=cone_edges,
        torsion=torsion,
        torque_radius=torque_radius,
        linf=linf,
        volume=not no_volume,
        hand=hand_spec,
        simox_samples=ows_samples if simox else 0,
        seed=seed,
        robustness=robust_options,
        robust=RobustQualityOptions(samples=robust_samples, seed=seed) if robust else None,
        convention=convention,
    )
    if robust and robust_samples < 1:
        raise InputError("--robust-samples must be at least 1")

    def warn(message: str) -> None:
        if quiet < 2:
            stderr_console().print(f"graspy: warning: {message}", markup=False)

    scored = score_grasps(grasp_set, mesh, options, on_warning=warn)
    if model_path is not None:
        from graspy.reliability import predict_document

        predict_document(scored, model_path, error_table, source=grasps_file)
    counts = {len(g.get("contacts", [])) for g in scored["grasps"] if g["scores"].get("contacts_found", True)}
    if counts == {2} and scored["scoring"]["torsion"] == 0.0 and convention in ("graspy", "graspit") and quiet < 2:
        stderr_console().print(
            "graspy: note: two hard point contacts can never be in force closure (their wrenches have rank 5); "
            "use --torsion for soft fingers or a three-finger hand",
            markup=False,
        )
    inputs = [grasps_file] + ([mesh_source] if mesh_source else []) + ([model_path] if model_path else [])
    if as_jsonl:
        # Each line carries the scoring block (mu, torsion, weights, ...) and the gripper, so
        # that a line read back alone is scored again identically.
        extra = {"gripper": scored["scoring"]["gripper"], "scoring": scored["scoring"]}
        lines = "".join(dumps({**g, **extra}, indent=None) + "\n" for g in scored["grasps"])
        emit_text(lines, output, inputs)
    elif as_json or output is not None:
        emit_json(scored, output, inputs=inputs)
    else:
        _tables().print_scores(stdout_console(), scored, top)
    if min_epsilon is not None:
        best = max((g["scores"]["epsilon"] for g in scored["grasps"]), default=0.0)
        if best < min_epsilon:
            if quiet < 2:
                stderr_console().print(f"graspy: no grasp reaches epsilon {min_epsilon:g} (best {best:.4g})", markup=False)
            return ExitCode.CHECK_FAILED
    return ExitCode.OK


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh", metavar="MESH")
@analysis_options
@click.option(
    "-n",
    "--samples",
    type=int,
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
    type=float,
    default=0.001,
    show_default=True,
    metavar="M",
    help="Collapse grasps whose contacts all lie within M of a better grasp's (0: keep all).",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the surface samples (recorded in the output).")
@click.option("--mu", type=float, default=DEFAULT_MU, show_default=True, help="Friction coefficient.")
@click.option("--cone-edges", type=int, default=DEFAULT_CONE_EDGES, show_default=True, help="Edges k of the friction pyramid.")
@click.option("--torsion", type=float, default=None, metavar="M", help="Soft-finger torsion, m [default: the hand's contact_torsion].")
@click.option(
    "--torque-radius",
    type=float,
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
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the output to FILE (atomically).")
@click.option(
    "--view",
    "view_path",
    default=None,
    metavar="FILE.html",
    help="Write a self-contained HTML page with the mesh and the grasps, coloured by score.",
)
@click.option("--png", "png_path", default=None, metavar="FILE.png", help="Write a static picture of the grasps.")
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
    if not document["grasps"] and quiet < 2:
        stats = document["planning"]["stats"]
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


def _vector2(text: str, name: str) -> tuple[float, float]:
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be two numbers like 0.1,0, got '{text}'") from None
    if len(values) != 2:
        raise InputError(f"{name} must be two numbers like 0.1,0, got '{text}'")
    return (values[0], values[1])


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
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
    type=float,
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
    type=float,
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
@click.option("--mass", type=float, default=None, metavar="KG", help="Object mass [default: density x volume, or x area x height].")
@click.option("--density", type=float, default=DEFAULT_DENSITY, show_default=True, help="Density, kg/m^3.")
@click.option("--barycenter", default=None, metavar="X,Y", help="Override the barycenter (default: the contour's area centroid).")
@click.option("--top", type=int, default=5, show_default=True, help="The best grasp and the next local minima (0: all).")
@click.option(
    "--separation",
    type=float,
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
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option("--npy", "npy_path", default=None, metavar="FILE", help="Write the raw N x N map (thumb rows, finger columns).")
@click.option("--png", "png_path", default=None, metavar="FILE", help="Draw the map in seed 001's layout beside the contour.")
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


def _conditions(items: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--where: '{item}' must be KEY=VALUE")
        out[key.strip()] = value.strip()
    return out


def _int_list(text: str | None, name: str) -> list[int] | None:
    if not text:
        return None
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"{name} must be integers like 1,3,5, got '{text}'") from None


def _float_list(text: str | None, name: str) -> list[float] | None:
    if not text:
        return None
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"{name} must be numbers like 0.1,1,10, got '{text}'") from None


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("experience_path", metavar="EXPERIENCE")
@click.option("-o", "--output", default=None, metavar="MODEL", help="Write the model to MODEL (atomically) [default: stdout].")
@click.option(
    "--error-table",
    type=click.Choice(["2a", "2b", "2c"]),
    default="2a",
    show_default=True,
    help="The error table K and T minimise (seed 002 Table 2).",
)
@click.option("--k", "k_grid", default=None, metavar="K,...", help="K values to try [default: 1,3,5,7,9,11,15,21,31].")
@click.option("--t", "t_grid", default=None, metavar="T,...", help="Kernel T values to try [default: 0.05 ... 100].")
@click.option("--scales", default=None, metavar="S1,...,S9", help="Feature scales (distances use q / scale) [default: all 1].")
@click.option(
    "--where",
    "where",
    multiple=True,
    metavar="KEY=VALUE",
    help="Only grasps with these conditions (repeatable), e.g. --where weight=light --where friction=high.",
)
@quiet_option
@click.pass_context
def learn(
    ctx: click.Context,
    experience_path: str,
    output: str | None,
    error_table: str,
    k_grid: str | None,
    t_grid: str | None,
    scales: str | None,
    where: tuple[str, ...],
    quiet: int,
) -> int:
    """Learn grasp reliability from EXPERIENCE (seed 002 section 4): keep the executed grasps, with
    K and T of the distance-weighted KNN chosen by leave-one-out under an error table.

    EXPERIENCE is JSON Lines, one executed grasp per line: {"configuration": ID, "features":
    {"q1": .., ..., "q9": ..}, "outcome": "A".."E", "conditions": {...}} (docs/reliability.md).

    \b
    Examples:
      graspy synth-experience objects/box_c.obj objects/cops_ellipse.obj -o exp.jsonl
      graspy learn exp.jsonl -o model.json
      graspy plan objects/box_c.obj --hand barrett --planar --json | graspy score - --model model.json
    """
    from graspy.reliability import DEFAULT_KS, DEFAULT_TS, read_experience
    from graspy.reliability import learn as learn_model

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    experience = read_experience(experience_path).select(_conditions(where))
    model = learn_model(
        experience,
        ks=_int_list(k_grid, "--k") or DEFAULT_KS,
        ts=_float_list(t_grid, "--t") or DEFAULT_TS,
        table=error_table,
        scales=_float_list(scales, "--scales"),
    )
    if quiet < 1:
        stderr_console().print(
            f"graspy learn: {experience_path}: {len(experience)} grasps, K = {model.k}, T = {model.t:g}, "
            f"leave-one-out error {model.loo_error:.3f} (table {error_table})",
            markup=False,
        )
    emit_json(model.to_dict(), output, inputs=[experience_path])
    return ExitCode.OK


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("experience_path", metavar="EXPERIENCE")
@click.option(
    "--error-table",
    type=click.Choice(["2a", "2b", "2c"]),
    default="2a",
    show_default=True,
    help="The table K and T minimise, and of the error types and the detailed table.",
)
@click.option("--k", "k_value", type=int, default=None, help="Fix K [default: chosen by leave-one-out].")
@click.option("--t", "t_value", type=float, default=None, help="Fix T [default: chosen by leave-one-out].")
@click.option("--sizes", default=None, metavar="N,...", help="Training-set sizes of the size-sensitivity curve.")
@click.option("--repeats", type=int, default=20, show_default=True, help="Random subsets per size.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random subsets.")
@click.option("--json", "as_json", is_flag=True, help="Print the validation as JSON.")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option("--png", "png_path", default=None, metavar="FILE.png", help="Plot the size-sensitivity curve (seed 002 Fig. 9).")
@click.option(
    "--where",
    "where",
    multiple=True,
    metavar="KEY=VALUE",
    help="Only grasps with these conditions (repeatable), e.g. --where weight=light --where friction=high.",
)
@quiet_option
@click.pass_context
def validate(
    ctx: click.Context,
    experience_path: str,
    error_table: str,
    k_value: int | None,
    t_value: float | None,
    sizes: str | None,
    repeats: int,
    seed: int,
    as_json: bool,
    output: str | None,
    png_path: str | None,
    where: tuple[str, ...],
    quiet: int,
) -> int:
    """Validate reliability prediction on EXPERIENCE as seed 002 section 4.3 does:
    leave-one-grasp-out error rates under tables 2a/2b/2c, error types against the random
    baseline, the detailed table, and error against training-set size.

    \b
    Examples:
      graspy validate exp.jsonl
      graspy validate exp.jsonl --sizes 25,50,100,200 --repeats 50 --seed 1 --png curve.png
    """
    from graspy.reliability import read_experience
    from graspy.reliability import validate as run_validation

    experience = read_experience(experience_path).select(_conditions(where))
    result = run_validation(
        experience, sizes=_int_list(sizes, "--sizes"), repeats=repeats, seed=seed, table=error_table, k=k_value, t=t_value
    )
    if png_path is not None:
        from graspy.reliability_plot import write_size_curve

        write_size_curve(result, png_path, inputs=[experience_path])
    if as_json or output is not None:
        emit_json(result, output, inputs=[experience_path])
    else:
        _tables().print_validation(stdout_console(), result)
    return ExitCode.OK


@app.command("synth-experience", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("objects", nargs=-1, required=True, metavar="OBJECT...")
@click.option("--hand", "hand_spec", default="barrett", show_default=True, metavar="NAME|FILE", help="A hand with [planar].")
@click.option("--configurations", type=int, default=10, show_default=True, help="Grasp configurations per object.")
@click.option("--trials", type=int, default=12, show_default=True, help="Executions per configuration (seed 002: 12).")
@click.option("--noise", type=float, default=0.35, show_default=True, help="Outcome noise, in units of the latent score's spread.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the choices, perturbations and noise.")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON Lines to FILE (atomically).")
def synth_experience(
    objects: tuple[str, ...], hand_spec: str, configurations: int, trials: int, noise: float, seed: int, output: str | None
) -> int:
    """Synthetic experience for demos and tests: grasps on OBJECTs (meshes or contour files)
    executed repeatedly, with outcomes from a documented hidden rule over the nine features
    plus noise (docs/reliability.md).

    \b
    Examples:
      graspy synth-experience objects/box_c.obj objects/cops_ellipse.obj objects/plate.obj -o exp.jsonl
    """
    from graspy.cops import load_contour
    from graspy.reliability import EXPERIENCE_SCHEMA, HIDDEN_WEIGHTS, SCHEMA_VERSION, synthetic_experience

    if configurations < 1 or trials < 1 or not noise >= 0:
        raise InputError("--configurations and --trials must be >= 1 and --noise >= 0")
    hand = load_hand(hand_spec)
    contours = [load_contour(o) for o in objects]
    rows = synthetic_experience(contours, hand, configurations=configurations, trials=trials, noise=noise, seed=seed)
    header = {
        "schema": EXPERIENCE_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "synthetic": True,
        "seed": seed,
        "hidden_weights": list(HIDDEN_WEIGHTS),
        "noise": noise,
        "hand": hand.name,
    }
    emit_text("".join(dumps(r, indent=None) + "\n" for r in [header, *rows]), output, list(objects))
    return ExitCode.OK


def _object_pose(text: str | None) -> Any:
    """--object-pose (see :func:`_pose_arg`); the identity when not given."""
    import numpy as np

    return np.eye(4) if text is None else _pose_arg(text, "--object-pose")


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


@app.group(context_settings=CONTEXT_SETTINGS)
def reach() -> None:
    """Seed 003's reachability maps: build one for an arm, draw it."""


@reach.command("build", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.option("--arm", "arm_spec", required=True, metavar="NAME|FILE", help="An arm preset (nao_left, ur5) or an arm JSON file.")
@click.option("-o", "--output", required=True, metavar="MAP.npz", help="Write the map here (atomically).")
@click.option("--cells", type=int, default=50, show_default=True, help="Cells along each side of the cube.")
@click.option("--size", "half_size", type=float, default=None, metavar="M", help="Half the cube's side [default: the arm's reach].")
@click.option("--bins", type=int, default=128, show_default=True, help="Approach directions per cell (a Fibonacci sphere).")
@click.option("--samples", type=int, default=1_000_000, show_default=True, help="Joint configurations sampled.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the samples.")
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
@click.option("--png", "png_path", default=None, metavar="FILE.png", help="Draw the map as seed 003 Fig. 4(a) does.")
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


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("map_path", metavar="MAP")
@click.option("--start", required=True, metavar="X,Y,Z", help="The hand's start, shoulder frame, m.")
@click.option("--goal", required=True, metavar="X,Y,Z", help="The pre-grasp (via-posture) position, m.")
@click.option("--direction", default="0,0,-1", show_default=True, metavar="X,Y,Z", help="The approach direction at the goal.")
@click.option("--box", "boxes", multiple=True, metavar="CX,CY,CZ,HX,HY,HZ", help="An obstacle box (repeatable).")
@click.option("--object", "object_path", default=None, metavar="MESH", help="The object as an obstacle.")
@click.option("--object-pose", default=None, metavar="POSE", help="The object's pose: 4x4 JSON (or a file), or x,y,z.")
@click.option("--clearance", type=float, default=0.02, show_default=True, metavar="M", help="Grow every cell by this for obstacles.")
@click.option("--turn-weight", type=float, default=0.05, show_default=True, metavar="M/RAD", help="Cost of turning the approach, per rad.")
@click.option("--speed", type=float, default=0.2, show_default=True, metavar="M/S", help="Speed along the fitted curve.")
@click.option("--samples", type=int, default=20, show_default=True, help="Poses sampled along the curve.")
@click.option("--json", "as_json", is_flag=True, help="Print waypoints, control points, samples and duration as JSON.")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option("--png", "png_path", default=None, metavar="FILE.png", help="Plot waypoints, curve and commanded path.")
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


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("object_path", metavar="OBJECT")
@click.option(
    "--offset",
    default="0.01,0.01,5",
    show_default=True,
    metavar="DX,DY,DEG",
    help="How far the object really is from where vision put it: m, m, degrees.",
)
@click.option("--inter-finger", type=float, default=None, metavar="M", help="i of eq. (6.12) [default: the hand's inter_finger_distance].")
@click.option("--hand", "hand_spec", default="barrett", show_default=True, metavar="NAME|FILE", help="The three-finger hand.")
@click.option("--alpha-threshold", type=float, default=2.0, show_default=True, metavar="DEG", help="Rotate only above this.")
@click.option("--z-threshold", type=float, default=0.005, show_default=True, metavar="M", help="Translate only above this.")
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


def _pose_arg(text: str, name: str) -> Any:
    """A 4x4 pose: JSON (inline or a file; a 'graspy detect --json' output gives its best pose),
    or 'x,y,z' (a translation)."""
    import json
    import os

    import numpy as np

    data: Any
    if "[" not in text and "{" not in text and not os.path.exists(text):
        x, y, z = _vector3(text, name)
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


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("mesh_path", metavar="MESH")
@click.option("--calib", "calib_path", required=True, metavar="CALIB.json", help="The cameras (docs/stereo.md).")
@click.option("--left", "left_path", required=True, metavar="LEFT.png", help="The first camera's image.")
@click.option("--right", "right_path", default=None, metavar="RIGHT.png", help="The second camera's image (omit for one camera).")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh file.")
@click.option("--top", type=int, default=3, show_default=True, help="Poses reported, best first.")
@click.option(
    "--threshold",
    type=float,
    default=_defaults.DEFAULT_THRESHOLD,
    show_default=True,
    help="Exit 1 unless the best stereo response reaches this (empty synthetic scenes: 0.15-0.33).",
)
@click.option(
    "--min-contrast", type=float, default=_defaults.DEFAULT_MIN_CONTRAST, show_default=True, metavar="GREY", help="sigma of the cns image."
)
@click.option(
    "--depth",
    default="0.25,1.0",
    show_default=True,
    metavar="NEAR,FAR",
    help="Search depths along the first camera's axis, m: give the workspace's (far hypotheses can match clutter).",
)
@click.option("--tilt", "tilt_deg", type=float, default=0.0, show_default=True, metavar="DEG", help="Cone of tilts from upright searched.")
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
    type=float,
    default=_defaults.DEFAULT_CREASE_DEG,
    show_default=True,
    metavar="DEG",
    help="Edges between visible faces bending more than this are contours (180: labels only).",
)
@click.option("--init-pose", default=None, metavar="POSE", help="Refine from this pose only (tracking): 4x4 JSON or a file.")
@click.option("--overlay", "overlay_path", default=None, metavar="FILE.png", help="Draw the best pose's contour over the left image.")
@click.option("--json", "as_json", is_flag=True, help="Print the poses as JSON.")
@click.option("-o", "--output", default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
def detect(
    mesh_path: str,
    calib_path: str,
    left_path: str,
    right_path: str | None,
    units: Any,
    top: int,
    threshold: float,
    min_contrast: float,
    depth: str,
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
    near, far = _vector2(depth, "--depth")
    if top < 1 or iterations < 0 or yaw_steps < 1:
        raise InputError("--top and --yaw-steps must be >= 1 and --iterations >= 0")
    options = DetectOptions(
        min_contrast=min_contrast,
        depth=(near, far),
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
        "detections": found,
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
    best = max((d["response"] for d in found), default=0.0)
    if best < threshold:
        stderr_console().print(f"graspy: no pose reaches the response threshold {threshold:g} (best {best:.3f})", markup=False)
        return ExitCode.CHECK_FAILED
    return ExitCode.OK


@app.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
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
@click.option("--noise", type=float, default=3.0, show_default=True, metavar="GREY", help="Image noise sigma.")
@click.option("--empty", is_flag=True, help="Render the background alone (for false-alarm tests).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the clutter and the noise.")
@click.option("-o", "--output", "out_dir", required=True, metavar="DIR", help="Write left.png, right.png, calib.json and truth.json here.")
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
        _tables().print_hands(stdout_console(), loaded)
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


from graspy.cli.bench_cmd import bench  # noqa: E402

app.add_command(bench)

from graspy.cli.simulate_cmd import simulate  # noqa: E402

app.add_command(simulate)
