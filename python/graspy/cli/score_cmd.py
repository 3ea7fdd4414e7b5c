"""``graspy score GRASPS``: force closure, epsilon, volume and the other criteria of every grasp
in a grasps file (:func:`graspy.score.score_grasps`), optionally with robustness and a
reliability model's prediction."""

from __future__ import annotations

import math
from typing import Any

import click

from graspy.cli.args import CONE_EDGES, CONTEXT_SETTINGS, FINITE, OUTPUT_OR_STDOUT, SAMPLES, SEED, quiet_option
from graspy.cli.output import dumps, emit_json, emit_text, stderr_console, stdout_console
from graspy.cli.output import print_warnings as _print_warnings
from graspy.cli.output import table_printers as _tables
from graspy.errors import InputError, InputFileNotFoundError
from graspy.exit_codes import ExitCode, describe
from graspy.mesh import load_mesh
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU


def _read_pose_pairs(path: str) -> list[tuple[Any, Any]]:
    """Reads [{"truth": 4x4, "estimate": 4x4}, ...] object pose pairs."""
    import json

    import numpy as np

    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise InputFileNotFoundError(f"{path}: cannot read file: no such file") from None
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


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("grasps_file", metavar="GRASPS")
@click.option("--object", "object_path", default=None, metavar="MESH", help="The object's mesh [default: object.mesh in the grasps file].")
@click.option("--units", type=click.Choice(["m", "cm", "mm"]), default=None, help="Units of the mesh file.")
@click.option(
    "--scale",
    type=FINITE,
    default=None,
    metavar="S",
    help="Multiply the mesh's coordinates by S [default: the file's object.scale (ACRONYM's), else 1].",
)
@click.option(
    "--mu",
    type=FINITE,
    default=None,
    help=f"Friction coefficient (a grasp's own 'mu' wins) [default: the file's scoring.mu, else {DEFAULT_MU}].",
)
@click.option(
    "--cone-edges",
    type=CONE_EDGES,
    default=None,
    help=f"Edges k of the friction pyramid [default: the file's scoring.cone_edges, else {DEFAULT_CONE_EDGES}].",
)
@click.option(
    "--torsion",
    type=FINITE,
    default=None,
    metavar="M",
    help="Soft-finger torsion: largest torsional moment per unit normal force, m (0: hard contacts) "
    "[default: the file's scoring.torsion, else 0].",
)
@click.option(
    "--torque-radius",
    type=FINITE,
    default=None,
    metavar="M",
    help="Torque radius r [default: largest distance from the centre of mass to a vertex].",
)
@click.option(
    "--metrics",
    "metrics",
    default=None,
    metavar="NAMES",
    help="Comma-separated metrics to compute: force_closure, epsilon, rank, volume, linf (epsilon_linf), com_distance, "
    "axis_alignment and the pose scores (margin, ..., score); 'default' and 'all' name those sets "
    "[default: all but volume and linf, the costly ones (docs/quality.md)].",
)
@click.option("--linf", is_flag=True, help="Also compute the L-infinity (max-magnitude) epsilon (adds linf to --metrics).")
@click.option("--no-volume", is_flag=True, help="No 6-D hull volume even if --metrics names it (volume is no longer computed by default).")
@click.option(
    "--hand",
    "hand_spec",
    default=None,
    metavar="NAME|FILE",
    help="Gripper for grasps given as a pose [default: the file's 'gripper', else generic].",
)
@click.option("--simox", is_flag=True, help="Also compute simox_quality: how the object wrench space fits in the GWS.")
@click.option("--ows-samples", type=SAMPLES, default=300, show_default=True, help="Surface samples of the object wrench space.")
@click.option("--robustness", is_flag=True, help="Robustness to object pose errors (seed 004 section 3.2).")
@click.option(
    "--robust",
    is_flag=True,
    help="Dex-Net 2.0's robust quality of grasps with poses: P(force closure), mean and lower-decile epsilon "
    "under gripper pose, friction and centre-of-mass noise (docs/quality.md).",
)
@click.option("--robust-samples", type=SAMPLES, default=32, show_default=True, help="--robust: samples per grasp.")
@click.option(
    "--pos-sigma",
    type=FINITE,
    default=0.005,
    show_default=True,
    metavar="M",
    help="Robustness: std. dev. of the object's displacement per axis, m.",
)
@click.option(
    "--rot-sigma",
    type=FINITE,
    default=0.0873,
    show_default=True,
    metavar="RAD",
    help="Robustness: std. dev. of the rotation vector per axis, rad (about the centre of mass).",
)
@click.option("--samples", type=SAMPLES, default=50, show_default=True, help="Robustness: pose errors sampled per grasp.")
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
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the OWS samples and pose errors.")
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
@click.option("--min-epsilon", type=FINITE, default=None, metavar="X", help="Exit with status 1 unless some grasp reaches this epsilon.")
@click.option("--json", "as_json", is_flag=True, help="Print the scored grasps document.")
@click.option("--jsonl", "as_jsonl", is_flag=True, help="Print one scored grasp per line (streaming).")
@click.option(
    "--batch",
    "batch_size",
    type=click.IntRange(min=1),
    default=10_000,
    show_default=True,
    metavar="N",
    help="--jsonl of a JSON Lines file: grasps read, scored and written per batch (memory stays flat; docs/grasps.md).",
)
@click.option("--top", type=int, default=20, show_default=True, help="Rows of the table (0: all).")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@quiet_option
@click.pass_context
def score(
    ctx: click.Context,
    grasps_file: str,
    object_path: str | None,
    units: Any,
    scale: float | None,
    mu: float | None,
    cone_edges: int | None,
    torsion: float | None,
    torque_radius: float | None,
    metrics: str | None,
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
    batch_size: int,
    top: int,
    output: str | None,
    quiet: int,
) -> int:
    """Force closure, epsilon, volume and seed 000 criteria of every grasp in GRASPS.

    GRASPS is a grasps file (JSON document or JSON Lines; '-' reads standard input), a
    GraspNet or Dex-Net .npy grasp array, or an ACRONYM/GraspGen .h5 file (its frame converted,
    its mesh and scale honoured; `pip install 'graspy[datasets]'`). A grasp needs 'contacts' (m, object frame) or a gripper 'pose'
    (4x4 T_object_gripper, closed against the mesh); normals, tangents and mu are optional.
    Other keys pass through unchanged (docs/grasps.md).

    \b
    Examples:
      graspy score grasps.json --object objects/cup.obj
      graspy plan m.obj --json | graspy score - --object m.obj --jsonl
      graspy score grasps.json --object m.obj --min-epsilon 0.05 -q
    """
    from graspy.grasps import GraspLines, read_grasps, read_grasps_streaming
    from graspy.robustness import RobustnessOptions, RobustQualityOptions
    from graspy.score import ScoreOptions, document_defaults, resolve_metrics, score_grasps

    quiet = max(quiet, ctx.obj["quiet"] if ctx.obj else 0)
    if as_json and as_jsonl:
        raise click.UsageError("choose one of --json and --jsonl")
    # Before reading anything: an unknown name is a one-line error.
    chosen = resolve_metrics(metrics, linf=linf, volume=False if no_volume else None)
    if min_epsilon is not None and "epsilon" not in chosen:
        raise click.UsageError("--min-epsilon needs the epsilon metric (add it to --metrics)")
    # JSON Lines in, JSON Lines out: read, scored and written batch by batch, so that memory
    # does not grow with the file (robustness and robust quality seed their noise by a grasp's
    # index in its batch, and a reliability model reads the whole document: those read it whole).
    streamable = as_jsonl and not robustness and not robust and model_path is None
    read = read_grasps_streaming(grasps_file, batch_size) if streamable else read_grasps(grasps_file)
    lines = read if isinstance(read, GraspLines) else None
    grasp_set = read.header() if isinstance(read, GraspLines) else read
    planned = document_defaults(grasp_set)
    mu = planned.get("mu", DEFAULT_MU) if mu is None else mu
    if cone_edges is None:
        # The file's own value meets the option's bound, or a file could ask for 3,000 edges.
        cone_edges = planned.get("cone_edges", DEFAULT_CONE_EDGES)
        if isinstance(cone_edges, int) and cone_edges > CONE_EDGES.bound():
            raise InputError(
                f"{grasps_file}: scoring.cone_edges {cone_edges} is more than the limit of {CONE_EDGES.bound()} edges "
                f"(set {CONE_EDGES.env} to change it, or pass --cone-edges)"
            )
    torsion = planned.get("torsion") if torsion is None else torsion
    mesh = None
    mesh_source = object_path
    if object_path is None and grasp_set.mesh_path() is not None:
        mesh_source = str(grasp_set.mesh_path())
        units = units or grasp_set.document.get("object", {}).get("units")
    if mesh_source is not None:
        if scale is not None and not (math.isfinite(scale) and scale > 0):
            raise InputError(f"--scale must be a finite number above 0, got {scale}")
        mesh = load_mesh(mesh_source, units=units, scale=scale)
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
        metrics=chosen,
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

    inputs = [grasps_file] + ([mesh_source] if mesh_source else []) + ([model_path] if model_path else [])
    if lines is not None:
        return _score_streaming(lines, grasp_set, mesh, options, output, inputs, min_epsilon, convention, quiet, warn)
    scored = score_grasps(grasp_set, mesh, options, on_warning=warn)
    if model_path is not None:
        from graspy.reliability import predict_document

        predict_document(scored, model_path, error_table, source=grasps_file)
    counts = {len(g.get("contacts", [])) for g in scored["grasps"] if g["scores"].get("contacts_found", True)}
    _two_contacts_note(counts, scored["scoring"], convention, quiet)
    if as_jsonl:
        # Each line carries the scoring block (mu, torsion, weights, ...) and the gripper, so
        # that a line read back alone is scored again identically.
        extra = {"gripper": scored["scoring"]["gripper"], "scoring": scored["scoring"]}
        text = "".join(dumps({**g, **extra}, indent=None) + "\n" for g in scored["grasps"])
        emit_text(text, output, inputs)
    elif as_json or output is not None:
        emit_json(scored, output, inputs=inputs)
    else:
        _tables().print_scores(stdout_console(), scored, top)
    best = max((g["scores"]["epsilon"] for g in scored["grasps"]), default=0.0) if min_epsilon is not None else 0.0
    return _min_epsilon_status(min_epsilon, best, quiet)


def _two_contacts_note(counts: set[int], scoring: dict[str, Any], convention: str, quiet: int) -> None:
    if counts == {2} and scoring["torsion"] == 0.0 and convention in ("graspy", "graspit") and quiet < 2:
        stderr_console().print(
            "graspy: note: two hard point contacts can never be in force closure (their wrenches have rank 5); "
            "use --torsion for soft fingers or a three-finger hand",
            markup=False,
        )


def _min_epsilon_status(min_epsilon: float | None, best: float, quiet: int) -> int:
    if min_epsilon is not None and best < min_epsilon:
        if quiet < 2:
            stderr_console().print(f"graspy: no grasp reaches epsilon {min_epsilon:g} (best {best:.4g})", markup=False)
        return ExitCode.CHECK_FAILED
    return ExitCode.OK


def _score_streaming(
    lines: Any,
    header: Any,
    mesh: Any,
    options: Any,
    output: str | None,
    inputs: list[str],
    min_epsilon: float | None,
    convention: str,
    quiet: int,
    warn: Any,
) -> int:
    """``--jsonl`` of a JSON Lines file: batch after batch read, scored and its lines written
    before the next is read (graspy.grasps.GraspLines), the lines those of scoring the file
    whole. To a file, atomically: Ctrl-C or an error in a later batch leaves no output file."""
    import sys

    from graspy.grasps import GraspSet, has_posed_grasps
    from graspy.io import atomic_writer
    from graspy.score import GraspScorer, score_grasps

    scorer = GraspScorer(header, mesh, options)
    posed_any: bool | None = False
    if not scorer.hand_named and options.torsion is None and scorer.torsion != scorer.contacts_torsion:
        # The scoring block's torsion is the hand's if any grasp of the file has a pose.
        if lines.source == "<stdin>":
            posed_any = None
        else:
            posed_any = has_posed_grasps(lines.source)
    if posed_any is None:
        # Standard input cannot be read twice: read the rest, score it whole.
        grasps = [g for batch in lines.batches() for g in batch]
        scored = score_grasps(GraspSet(document={"grasps": grasps}, source=lines.source), mesh, options, on_warning=warn)
        batches: Any = [scored["grasps"]]
        scoring = scored["scoring"]
    else:
        batches = (scorer.score(batch) for batch in lines.batches())
        scoring = scorer.scoring(posed_any=posed_any)
    extra = {"gripper": scoring["gripper"], "scoring": scoring}
    counts: set[int] = set()
    best = float("-inf")
    done = 0
    progress = sys.stderr.isatty() and quiet == 0

    def write_all(write: Any) -> None:
        nonlocal best, done
        for scored in batches:
            write("".join(dumps({**g, **extra}, indent=None) + "\n" for g in scored))
            for g in scored:
                s = g["scores"]
                if s.get("contacts_found", True):
                    counts.add(len(g.get("contacts", [])))
                if "epsilon" in s:
                    best = max(best, s["epsilon"])
            done += len(scored)
            if progress:
                sys.stderr.write(f"\rgraspy: scored {done:,} grasps")
                sys.stderr.flush()

    try:
        if output is None or output == "-":

            def to_stdout(text: str) -> None:
                sys.stdout.write(text)
                sys.stdout.flush()

            write_all(to_stdout)
        else:
            with atomic_writer(output, inputs=inputs) as handle:
                write_all(lambda text: handle.write(text.encode("utf-8")))
    finally:
        if progress and done:
            sys.stderr.write("\n")
    for message in scorer.warnings():
        warn(message)
    _two_contacts_note(counts, scoring, convention, quiet)
    return _min_epsilon_status(min_epsilon, best if done and best > float("-inf") else 0.0, quiet)
