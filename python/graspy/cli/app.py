"""The click application: the ``graspy`` group, with every command registered on it.

The commands live in one module each (or one per family): ``analyze_cmd``, ``plan_cmd``,
``score_cmd``, ``cops_cmd``, ``reliability_cmd`` (learn, validate, synth-experience),
``approach_cmd`` (reach, path, correct), ``stereo_cmd`` (detect, render), ``simulate_cmd``,
``bench_cmd``, ``hands_cmd`` and ``completion_cmd``. None of them imports this module (the app
imports them all to register them, so the other way round would be a cycle); what they share is
in :mod:`graspy.cli.args` (options, option types, value parsers) and :mod:`graspy.cli.output`
(where output goes).
"""

from __future__ import annotations

import click

from graspy import __version__
from graspy.cli.analyze_cmd import analyze_command
from graspy.cli.approach_cmd import correct, path, reach
from graspy.cli.args import CONTEXT_SETTINGS
from graspy.cli.bench_cmd import bench
from graspy.cli.completion_cmd import completion
from graspy.cli.convert_cmd import convert_command
from graspy.cli.cops_cmd import cops
from graspy.cli.hands_cmd import hands
from graspy.cli.plan_cmd import plan_command
from graspy.cli.reliability_cmd import learn, synth_experience, validate
from graspy.cli.score_cmd import score
from graspy.cli.simulate_cmd import simulate
from graspy.cli.stereo_cmd import detect, render
from graspy.exit_codes import describe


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


# The help lists commands sorted by name; this order is only the registration's.
for _command in (
    analyze_command,
    score,
    plan_command,
    cops,
    learn,
    validate,
    synth_experience,
    reach,
    path,
    correct,
    detect,
    render,
    hands,
    completion,
    bench,
    simulate,
    convert_command,
):
    app.add_command(_command)
