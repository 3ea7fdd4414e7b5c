"""Seed 002's grasp reliability: ``graspy learn EXPERIENCE`` (the KNN model), ``graspy validate
EXPERIENCE`` (the seed's validation) and ``graspy synth-experience OBJECT...`` (demo experience);
:mod:`graspy.reliability`. ``graspy plan --planar --model`` and ``graspy score --model`` use the
model."""

from __future__ import annotations

import click

from graspy.cli.args import CONTEXT_SETTINGS, FINITE, OUTPUT_FILE, OUTPUT_OR_STDOUT, SEED, quiet_option
from graspy.cli.output import dumps, emit_json, emit_text, stderr_console, stdout_console
from graspy.cli.output import table_printers as _tables
from graspy.errors import InputError
from graspy.exit_codes import ExitCode, describe
from graspy.hands import load_hand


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


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("experience_path", metavar="EXPERIENCE")
@click.option(
    "-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="MODEL", help="Write the model to MODEL (atomically) [default: stdout]."
)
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


@click.command(context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("experience_path", metavar="EXPERIENCE")
@click.option(
    "--error-table",
    type=click.Choice(["2a", "2b", "2c"]),
    default="2a",
    show_default=True,
    help="The table K and T minimise, and of the error types and the detailed table.",
)
@click.option("--k", "k_value", type=int, default=None, help="Fix K [default: chosen by leave-one-out].")
@click.option("--t", "t_value", type=FINITE, default=None, help="Fix T [default: chosen by leave-one-out].")
@click.option("--sizes", default=None, metavar="N,...", help="Training-set sizes of the size-sensitivity curve.")
@click.option("--repeats", type=int, default=20, show_default=True, help="Random subsets per size.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the random subsets.")
@click.option("--json", "as_json", is_flag=True, help="Print the validation as JSON.")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON to FILE (atomically).")
@click.option(
    "--png", "png_path", type=OUTPUT_FILE, default=None, metavar="FILE.png", help="Plot the size-sensitivity curve (seed 002 Fig. 9)."
)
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


@click.command("synth-experience", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("objects", nargs=-1, required=True, metavar="OBJECT...")
@click.option("--hand", "hand_spec", default="barrett", show_default=True, metavar="NAME|FILE", help="A hand with [planar].")
@click.option("--configurations", type=int, default=10, show_default=True, help="Grasp configurations per object.")
@click.option("--trials", type=int, default=12, show_default=True, help="Executions per configuration (seed 002: 12).")
@click.option("--noise", type=FINITE, default=0.35, show_default=True, help="Outcome noise, in units of the latent score's spread.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the choices, perturbations and noise.")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON Lines to FILE (atomically).")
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
