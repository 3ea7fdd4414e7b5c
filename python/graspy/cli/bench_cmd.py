"""``graspy bench``: benchmark runs over object sets (``graspy bench DIR_OR_LIST ...`` is
``graspy bench run DIR_OR_LIST ...``) and ``graspy bench compare RUN_A RUN_B``.

A thin layer over :mod:`graspy.benchrun`: options (and a TOML run file) to settings, a progress
bar on stderr, a summary table (or JSON) on stdout. This module does not import
:mod:`graspy.cli.app`, so the app can import it at any point to register the group.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any

import click
from click.core import ParameterSource

if TYPE_CHECKING:
    from rich.console import Console

from graspy.cli.args import CONE_EDGES, CONTEXT_SETTINGS, FINITE, OUTPUT_DIR, OUTPUT_OR_STDOUT, SAMPLES, SEED
from graspy.cli.args import vector3 as _vector3
from graspy.cli.output import dumps, emit_json, stderr_console, stdout_console
from graspy.cli.simulate_cmd import protocol_options, protocol_values
from graspy.defaults import DEFAULT_DENSITY, DEFAULT_SOS_KS
from graspy.exit_codes import ExitCode, describe
from graspy.hands import DEFAULT_HAND
from graspy.quality import DEFAULT_CONE_EDGES, DEFAULT_MU


class _RunByDefault(click.Group):
    """A group whose first argument, when it is not one of its commands, starts ``run``: so
    ``graspy bench objects/ --hand panda`` is ``graspy bench run objects/ --hand panda``."""

    default_command = "run"

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        completing = ctx.resilient_parsing and not args  # shell completion of the command names
        if not completing and (not args or (args[0] not in self.commands and args[0] not in ctx.help_option_names)):
            args = [self.default_command, *args]
        return super().parse_args(ctx, args)


@click.group(cls=_RunByDefault, context_settings=CONTEXT_SETTINGS, epilog=describe())
def bench() -> None:
    """Benchmark runs over object sets: analyze, plan and score every mesh (and with --simulate
    execute its grasps in MuJoCo), in parallel and resumably; compare two runs.

    'graspy bench DIR_OR_LIST ...' is short for 'graspy bench run DIR_OR_LIST ...'.

    \b
    Examples:
      graspy bench objects/ --hand panda -o runs/panda
      graspy bench objects/ --hand ramcip -o runs/ramcip --workers 2
      graspy bench objects/ --hand panda --simulate -o runs/panda-sim
      graspy bench --run-file ycb.toml
      graspy bench compare runs/panda runs/ramcip
    """


#: CLI parameter -> (run-file section, key); "" is the file's top level.
_RUN_FILE_PLACES: dict[str, tuple[str, str]] = {
    "run_dir": ("", "output"),
    "hand_spec": ("", "hand"),
    "units": ("", "units"),
    "seed": ("", "seed"),
    "workers": ("", "workers"),
    "executor": ("", "executor"),
    "address": ("", "address"),
    "retry_errors": ("", "retry_errors"),
    "density": ("analysis", "density"),
    "hand_size": ("analysis", "hand_size"),
    "hand_spread": ("analysis", "hand_spread"),
    "sos_ks": ("analysis", "sos_ks"),
    "support_normal": ("analysis", "support_normal"),
    "top_reachable": ("analysis", "top_reachable"),
    "deformable": ("analysis", "deformable"),
    "deformation_allowed": ("analysis", "deformation_allowed"),
    "samples": ("plan", "samples"),
    "rotations": ("plan", "rotations"),
    "top": ("plan", "top"),
    "mu": ("plan", "mu"),
    "cone_edges": ("plan", "cone_edges"),
    "torsion": ("plan", "torsion"),
    "torque_radius": ("plan", "torque_radius"),
    "weights": ("plan", "weights"),
    "no_volume": ("score", "volume"),
    "linf": ("score", "linf"),
}


def _merged_values(ctx: click.Context, file_values: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """The run file's values with every option given on the command line put over them."""
    from graspy.plan import parse_weights

    values: dict[str, Any] = {k: (dict(v) if isinstance(v, dict) else v) for k, v in file_values.items()}

    def put(section: str, key: str, value: Any) -> None:
        if section:
            values.setdefault(section, {})[key] = value
        else:
            values[key] = value

    def given(name: str) -> bool:
        return ctx.get_parameter_source(name) not in (ParameterSource.DEFAULT, ParameterSource.DEFAULT_MAP, None)

    def known(section: str, key: str) -> bool:
        return key in (values.get(section, {}) if section else values)

    for name, (section, key) in _RUN_FILE_PLACES.items():
        value = params[name]
        if not given(name) and known(section, key):
            continue
        if value is None and not given(name):
            continue
        if name == "support_normal":
            value = list(_vector3(value, "--support-normal"))
        elif name == "weights":
            value = parse_weights(value) if value else {}
        elif name == "no_volume":
            value = not value
        put(section, key, value)
    # The simulate stage: on with --simulate or the run file's [simulate] table, its options over
    # the file's.
    sim = protocol_values(params)
    stage = dict(values.get("simulate") or {})
    if params["simulate_flag"]:
        stage["enabled"] = True
    on = params["simulate_flag"] or ("simulate" in values and stage.get("enabled", True))
    if sim and not on:
        option = "--" + next(iter(sim)).replace("_", "-")
        raise click.UsageError(f"{option} is an option of the simulate stage: add --simulate")
    if on:
        stage.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in sim.items()})
        values["simulate"] = stage
    if given("simox") or not known("score", "simox_samples"):
        put("score", "simox_samples", params["ows_samples"] if params["simox"] else 0)
    if given("robustness") or not known("score", "robustness_samples"):
        put("score", "robustness_samples", params["robustness_samples"] if params["robustness"] else 0)
    return values


@bench.command("run", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("sources", nargs=-1, metavar="DIR_OR_LIST...")
@click.option(
    "-o",
    "--output",
    "run_dir",
    type=OUTPUT_DIR,
    default=None,
    metavar="RUN_DIR",
    help="The run directory (created; re-running into it skips finished objects).",
)
@click.option(
    "--run-file",
    default=None,
    metavar="FILE.toml",
    help="A TOML run file with the objects, the output and any option below (docs/bench.md); options given on the command line win.",
)
@click.option(
    "--hand",
    "hand_spec",
    default=DEFAULT_HAND,
    show_default=True,
    metavar="NAME|FILE",
    help="Hand preset (see 'graspy hands') or a .toml/.json hand file.",
)
@click.option(
    "--units",
    type=click.Choice(["m", "cm", "mm"]),
    default=None,
    help="Units of every mesh file [default: m, with a warning if one looks like mm or cm].",
)
@click.option("-n", "--samples", type=SAMPLES, default=2000, show_default=True, help="Surface points sampled per object (plan).")
@click.option("--rotations", type=int, default=4, show_default=True, help="Approach directions per antipodal pair (plan).")
@click.option("--top", type=int, default=20, show_default=True, help="Grasps kept per object, best first (0: all feasible).")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of every object's plan (and score samples).")
@click.option("--mu", type=FINITE, default=DEFAULT_MU, show_default=True, help="Friction coefficient.")
@click.option("--cone-edges", type=CONE_EDGES, default=DEFAULT_CONE_EDGES, show_default=True, help="Edges k of the friction pyramid.")
@click.option("--torsion", type=FINITE, default=None, metavar="M", help="Soft-finger torsion, m [default: the hand's].")
@click.option(
    "--torque-radius",
    type=FINITE,
    default=None,
    metavar="M",
    help="Torque radius r [default: per object, the largest distance from the centre of mass to a vertex].",
)
@click.option("--weights", default=None, metavar="NAME=X,...", help="Ranking weights (docs/plan.md).")
@click.option("--density", type=FINITE, default=DEFAULT_DENSITY, show_default=True, help="Density, kg/m^3.")
@click.option("--hand-size", type=FINITE, default=None, metavar="M", help="Seed 000's comfortable hand opening H, m.")
@click.option("--hand-spread", type=FINITE, default=None, metavar="M", help="Seed 004's hand spread s_hand, m.")
@click.option("--sos-ks", type=FINITE, default=DEFAULT_SOS_KS, show_default=True, help="Exponent k_s of the SOS symmetry term.")
@click.option("--support-normal", default="0,0,1", show_default=True, metavar="X,Y,Z", help="Normal of the support plane.")
@click.option(
    "--top-reachable/--not-top-reachable", default=True, show_default=True, help="Whether the hand can reach the objects from above."
)
@click.option("--deformable", is_flag=True, help="The objects are deformable.")
@click.option("--deformation-allowed", is_flag=True, help="The task allows deforming the objects.")
@click.option("--no-volume", is_flag=True, help="Score stage: skip the 6-D wrench-hull volume.")
@click.option("--linf", is_flag=True, help="Score stage: also the L-infinity epsilon.")
@click.option("--simox", is_flag=True, help="Score stage: also simox_quality (the object wrench space's fit).")
@click.option("--ows-samples", type=int, default=300, show_default=True, help="With --simox: surface samples of the OWS.")
@click.option("--robustness", is_flag=True, help="Score stage: also robustness to object pose errors.")
@click.option("--robustness-samples", type=int, default=50, show_default=True, help="With --robustness: pose errors per grasp.")
@click.option(
    "--simulate",
    "simulate_flag",
    is_flag=True,
    help="Simulate stage: execute each object's kept grasps in MuJoCo (graspy simulate; pip install 'graspy[sim]').",
)
@protocol_options
@click.option(
    "-w",
    "--workers",
    type=int,
    default=None,
    help="Objects at once: threads (local) or worker processes of a local Ray or Dask cluster [default: the CPU count].",
)
@click.option(
    "--executor",
    type=click.Choice(["local", "ray", "dask"]),
    default="local",
    show_default=True,
    help="Where objects run: a local thread pool, or a Ray or Dask cluster (optional packages).",
)
@click.option(
    "--address",
    default=None,
    metavar="ADDRESS",
    help="Join this Ray or Dask cluster instead of starting a local one (ray: auto or host:port; dask: tcp://host:8786).",
)
@click.option("--retry-errors", is_flag=True, help="Run again the objects whose record is an error.")
@click.option("--png", is_flag=True, help="Also write RUN_DIR/scores.png and RUN_DIR/times.png (pip install 'graspy[view]').")
@click.option("--json", "as_json", is_flag=True, help="Print the run (run.json and every record) as JSON instead of the table.")
@click.option("-q", "--quiet", count=True, help="-q hides progress and notes; -qq also hides warnings.")
@click.pass_context
def run_command(
    ctx: click.Context,
    /,
    sources: tuple[str, ...],
    run_dir: str | None,
    run_file: str | None,
    hand_spec: str,
    units: str | None,
    samples: int,
    rotations: int,
    top: int,
    seed: int,
    mu: float,
    cone_edges: int,
    torsion: float | None,
    torque_radius: float | None,
    weights: str | None,
    density: float,
    hand_size: float | None,
    hand_spread: float | None,
    sos_ks: float,
    support_normal: str,
    top_reachable: bool,
    deformable: bool,
    deformation_allowed: bool,
    no_volume: bool,
    linf: bool,
    simox: bool,
    ows_samples: int,
    robustness: bool,
    robustness_samples: int,
    workers: int | None,
    executor: str,
    address: str | None,
    retry_errors: bool,
    png: bool,
    as_json: bool,
    quiet: int,
    simulate_flag: bool,
    **protocol: Any,
) -> int:
    """Analyze, plan and score every mesh of DIR_OR_LIST (folders searched recursively for .obj,
    .stl and .ply files, globs, mesh files, or list files with one path per line) and write one
    record per object, each object's grasps, records.jsonl and summary.csv under RUN_DIR.

    Objects run in parallel; each result is written atomically as it finishes, so Ctrl-C (exit
    130) loses nothing finished and running the same command again skips finished objects (same
    file hash and settings). A mesh that fails is recorded with its error; the run goes on.

    --simulate adds a stage: each object's kept grasps (--top; 0: all feasible) executed in
    MuJoCo as graspy simulate does (close, lift, shake; the protocol options below, the
    friction --mu, the torsion --torsion, the density --density), and the record counts the
    held grasps and the reasons of the others.

    \b
    Examples:
      graspy bench objects/ -o runs/generic
      graspy bench objects/ --hand panda --simulate --top 50 -o runs/panda-sim
      graspy bench 'ycb/**/textured.obj' --hand panda -n 500 --top 10 -o runs/ycb-panda --png
      graspy bench objects.txt -o runs/a --executor dask --workers 4
      graspy bench --run-file ycb.toml --workers 8
    """
    from graspy import benchrun

    quiet = max(quiet, (ctx.find_root().obj or {}).get("quiet", 0))
    file = benchrun.load_run_file(run_file) if run_file else None
    params = dict(ctx.params)
    values = _merged_values(ctx, file.values if file else {}, params)
    if sources:
        source_list = list(sources)
    elif file is not None and file.objects:
        source_list = file.objects
    else:
        raise click.UsageError("give the objects: DIR_OR_LIST (a folder, a glob or a list file), or 'objects' in --run-file")
    output = values.get("output")
    if output is None:
        raise click.UsageError("give the run directory: -o RUN_DIR, or 'output' in --run-file")
    settings = benchrun.settings_from_values(values)
    if png:
        from graspy.bench_plot import require_matplotlib

        require_matplotlib()
    objects = benchrun.discover(source_list)
    err = stderr_console()
    show_progress = quiet < 1 and sys.stderr.isatty()
    bar: Any = None
    task_id: Any = None

    def note(text: str) -> None:
        if quiet < 1:
            (bar.console if bar is not None else err).print(f"graspy bench: {text}", markup=False)

    def progress(done: int, total: int, record: dict[str, Any] | None) -> None:
        nonlocal bar, task_id
        if not show_progress:
            return
        if bar is None:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            bar = Progress(
                TextColumn("bench"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("eta"),
                TimeRemainingColumn(),
                TextColumn("{task.fields[last]}"),
                console=err,
                transient=True,
            )
            task_id = bar.add_task("bench", total=total or None, last="")
            bar.start()
        last = "" if record is None else record["name"]
        sim = None if record is None else record.get("simulation")
        if sim and sim["simulated"]:
            last += f": held {sim['held']} of {sim['simulated']}"
        bar.update(task_id, completed=done, total=total or None, last=last)

    interrupted = False
    try:
        result = benchrun.run_bench(
            objects,
            output,
            settings,
            workers=values.get("workers"),
            executor=values.get("executor", "local"),
            address=values.get("address") or None,
            retry_errors=bool(values.get("retry_errors", False)),
            progress=progress,
            note=note,
            inputs=source_list,
        )
    except benchrun.BenchInterrupted as stop:
        result = stop.result
        interrupted = True
    finally:
        if bar is not None:
            bar.stop()
    if quiet < 2:
        for record in result.records:
            if record["status"] != "ok" and record["name"] in result.ran:
                e = record["error"]
                err.print(f"graspy: warning: {record['path']}: {e['stage']}: {_short(e['message'], record)}", markup=False)
    if interrupted:
        counts = result.manifest["counts"]
        err.print(
            f"graspy bench: interrupted: {counts['done']} of {counts['objects']} objects done and kept in "
            f"{result.run_dir}; run the same command again to resume",
            markup=False,
        )
        return ExitCode.INTERRUPTED
    if png:
        from graspy.bench_plot import write_run_pngs

        write_run_pngs(result.run_dir, result.records)
    if as_json:
        emit_json({"run": result.manifest, "records": result.records}, None, inputs=[])
    else:
        print_run(stdout_console(), result.manifest, result.records)
    if quiet < 1:
        counts = result.manifest["counts"]
        rate = result.manifest["objects_per_second"]
        err.print(
            f"graspy bench: {counts['objects']} objects: {counts['ran']} ran, {counts['skipped']} already done, "
            f"{counts['failed']} failed, in {result.wall_time:.2f} s"
            + (f" ({rate:.2f} objects/s)" if rate else "")
            + f" -> {result.run_dir}",
            markup=False,
        )
    return ExitCode.OK


run_command.name = "run"


def _short(message: str, record: dict[str, Any]) -> str:
    """An error message without the file name it starts with (the row or line names it)."""
    import os

    path = str(record.get("path"))
    for prefix in (f"{path}: ", f"{os.path.abspath(path)}: "):
        if message.startswith(prefix):
            return message[len(prefix) :]
    return message


def _f(x: Any, digits: int = 4) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def print_run(console: Console, manifest: dict[str, Any], records: list[dict[str, Any]]) -> None:
    """The run's summary table: one row per object, ordered by name, and a total."""
    from rich.table import Table

    s = manifest["settings"]
    counts = manifest["counts"]
    title = (
        f"graspy bench: {counts['objects']} objects with {s['hand']}, {manifest['executor']} x {manifest['workers']}: "
        f"{counts['ran']} ran, {counts['skipped']} already done, {counts['failed']} failed; "
        "score and epsilon of the best grasp, median epsilon of the kept grasps"
        + ("; held in the simulation" if any(r.get("simulation") for r in records) else "")
    )
    table = Table(title=title, header_style="bold", show_footer=len(records) > 1)
    grasps = sum(int((r.get("grasps") or {}).get("count") or 0) for r in records)
    fc = sum(int((r.get("grasps") or {}).get("force_closure") or 0) for r in records)
    best = [r["best_epsilon"] for r in records if r.get("best_epsilon") is not None]
    time_total = sum(float((r.get("timings") or {}).get("total") or 0.0) for r in records)
    columns = [
        ("object", "total / mean"),
        ("grasps", str(grasps)),
        ("FC", str(fc)),
        ("score", ""),
        ("epsilon", _f(sum(best) / len(best) if best else None, 3)),
        ("median", ""),
        ("time s", f"{time_total:.3g}"),
        ("notes", ""),
    ]
    rows = []
    simulated = any(r.get("simulation") for r in records)
    if simulated:
        held = sum(int((r.get("simulation") or {}).get("held") or 0) for r in records)
        runs = sum(int((r.get("simulation") or {}).get("simulated") or 0) for r in records)
        columns.insert(3, ("held", f"{held}/{runs}"))
    for r in records:
        g = r.get("grasps") or {}
        eps = (r.get("scores") or {}).get("epsilon") or {}
        error = r.get("error")
        notes = (
            f"error: {error['stage']}: {_short(error['message'], r)}" if error else ", ".join(w["code"] for w in r.get("warnings") or [])
        )
        sim = r.get("simulation")
        held_cell = [f"{sim['held']}/{sim['simulated']}" if sim else "-"] if simulated else []
        rows.append(
            [
                r["name"],
                str(g.get("count", "-")),
                str(g.get("force_closure", "-")),
                *held_cell,
                _f((r.get("best") or {}).get("score"), 3),
                _f(r.get("best_epsilon"), 3),
                _f(eps.get("median"), 3),
                _f((r.get("timings") or {}).get("total"), 2),
                notes,
            ]
        )
    if not any(row[-1] for row in rows):
        columns.pop()
        rows = [row[:-1] for row in rows]
    for name, footer in columns:
        table.add_column(
            name,
            footer=footer,
            justify="left" if name in ("object", "notes") else "right",
            no_wrap=name not in ("object", "notes"),
            overflow="fold",
        )
    for row in rows:
        table.add_row(*row)
    console.print(table)


@bench.command("compare", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("run_a", metavar="RUN_A")
@click.argument("run_b", metavar="RUN_B")
@click.option("--json", "as_json", is_flag=True, help="Print the comparison as JSON.")
@click.option("-o", "--output", type=OUTPUT_OR_STDOUT, default=None, metavar="FILE", help="Write the JSON comparison to FILE (atomically).")
@click.option(
    "--png",
    "png_path",
    default=None,
    metavar="FILE.png",
    help="Plot best epsilon and time per object, B against A (pip install 'graspy[view]').",
)
def compare_command(run_a: str, run_b: str, as_json: bool, output: str | None, png_path: str | None) -> int:
    """Per-object and overall differences between two runs (B minus A): grasp counts, grasps
    in force closure, best epsilon and time, and the settings that differ. RUN_A and RUN_B are
    run directories (or their records.jsonl); objects are matched by name, then by file hash.

    \b
    Examples:
      graspy bench compare runs/panda runs/ramcip
      graspy bench compare runs/v1 runs/v2 --json -o diff.json --png diff.png
    """
    from graspy.benchrun import compare

    comparison = compare(run_a, run_b)
    if png_path is not None:
        from graspy.bench_plot import write_compare_png

        write_compare_png(comparison, png_path, inputs=[run_a, run_b])
    if as_json or output is not None:
        emit_json(comparison, output, inputs=[run_a, run_b])
    else:
        print_comparison(stdout_console(), comparison)
    return ExitCode.OK


compare_command.name = "compare"


def _count(x: Any) -> str:
    return "-" if x is None else str(x)


def _signed(x: Any, digits: int = 4) -> str:
    return "-" if x is None else f"{x:+.{digits}g}"


def print_comparison(console: Console, c: dict[str, Any]) -> None:
    """The comparison as a table per object and a few overall lines."""
    from rich.table import Table

    table = Table(title=f"graspy bench compare: A = {c['a']}, B = {c['b']}", header_style="bold")
    for name in ("object", "grasps A", "grasps B", "FC A", "FC B", "best eps A", "best eps B", "diff", "time A s", "time B s", "B/A"):
        table.add_column(name, justify="left" if name == "object" else "right", overflow="fold")
    for row in c["objects"]:
        name = row["name"] + (f" = {row['name_b']}" if row["name_b"] else "")
        status = row["status"]
        if status["a"] != "ok" or status["b"] != "ok":
            name += f" ({status['a']} / {status['b']})"
        t = row["time"]
        table.add_row(
            name,
            str(row["grasps"]["a"] if row["grasps"]["a"] is not None else "-"),
            str(row["grasps"]["b"] if row["grasps"]["b"] is not None else "-"),
            str(row["force_closure"]["a"] if row["force_closure"]["a"] is not None else "-"),
            str(row["force_closure"]["b"] if row["force_closure"]["b"] is not None else "-"),
            _f(row["best_epsilon"]["a"]),
            _f(row["best_epsilon"]["b"]),
            _signed(row["best_epsilon"]["diff"], 3),
            _f(t["a"], 3),
            _f(t["b"], 3),
            "-" if t["ratio"] is None else f"{t['ratio']:.2f}",
        )
    console.print(table)
    o = c["overall"]
    n = o["objects"]
    e = o["best_epsilon"]
    t = o["time"]
    lines = [
        f"objects: {n['matched']} in both ({len(n['only_a'])} only in A, {len(n['only_b'])} only in B); "
        f"failed: {o['failed']['a']} in A, {o['failed']['b']} in B",
        f"grasps: {o['grasps']['a']} -> {o['grasps']['b']} ({o['grasps']['diff']:+d}); "
        f"in force closure: {o['force_closure']['a']} -> {o['force_closure']['b']} ({o['force_closure']['diff']:+d})",
        *(
            [f"held in the simulation: {_count(o['held']['a'])} -> {_count(o['held']['b'])}"]
            if o["held"]["a"] is not None or o["held"]["b"] is not None
            else []
        ),
        f"best epsilon: mean {_f(e['mean_a'])} -> {_f(e['mean_b'])} (median difference {_signed(e['median_diff'], 3)}); "
        f"B higher on {e['b_higher']}, lower on {e['b_lower']}, equal on {e['equal']}",
        f"time: {t['a']:.3g} s -> {t['b']:.3g} s" + ("" if t["ratio"] is None else f" (B/A {t['ratio']:.2f})"),
    ]
    differing = {k: v for k, v in o["settings"].items() if not k.startswith("hand_definition.")}
    if any(k.startswith("hand_definition.") for k in o["settings"]) and "hand" not in differing:
        differing["hand_definition"] = {"a": "(one definition)", "b": "(another)"}
    if differing:
        lines.append(
            "settings that differ: "
            + "; ".join(f"{k}: {dumps(v['a'], indent=None)} -> {dumps(v['b'], indent=None)}" for k, v in differing.items())
        )
    else:
        lines.append("settings: the same")
    for line in lines:
        console.print(line, markup=False)


__all__ = ["bench", "print_comparison", "print_run"]
