"""``graspy convert``: a grasps file in another format (:func:`graspy.datasets.convert`)."""

from __future__ import annotations

import click

from graspy.cli.args import CONTEXT_SETTINGS, FINITE, quiet_option
from graspy.exit_codes import ExitCode, describe
from graspy.formats import FORMATS


@click.command("convert", context_settings=CONTEXT_SETTINGS, epilog=describe())
@click.argument("source", metavar="IN")
@click.argument("target", metavar="OUT")
@click.option(
    "--to",
    "fmt",
    type=click.Choice(FORMATS),
    default=None,
    help="OUT's format [default: by OUT's extension: .json, .jsonl, .npy GraspNet rows, .h5/.hdf5 ACRONYM; dexnet by name only].",
)
@click.option(
    "--hand",
    default=None,
    metavar="H",
    help="The gripper, where IN names none (GraspNet and Dex-Net rows); a preset name or a hand file.",
)
@click.option(
    "--scale", type=FINITE, default=None, metavar="S", help="Set object.scale: the factor the mesh's coordinates are multiplied by."
)
@quiet_option
def convert_command(source: str, target: str, fmt: str | None, hand: str | None, scale: float | None, quiet: int) -> int:
    """Convert a grasps file between the formats graspy reads and writes.

    IN is anything `graspy score` reads (`-` for stdin): graspy JSON or JSON Lines, GraspNet or
    Dex-Net .npy rows, ACRONYM/GraspGen .h5 (`pip install 'graspy[datasets]'`). OUT is written
    atomically and is never IN. Frames are converted (docs/grasps.md): ACRONYM's gripper frame
    approaches along z and closes along x with the fingertip centre 0.1034 m out; graspy's
    approaches along x and closes along y from that centre.

    \b
    Examples:
      graspy convert grasps.h5 grasps.json
      graspy plan objects/cup.obj --hand panda --json | graspy convert - cup.h5
      graspy convert rows.npy rows.jsonl --hand panda
    """
    # Imported here: numpy and h5py cost every other command's start-up.
    from graspy.datasets import convert
    from graspy.hands import load_hand

    convert(source, target, to=fmt, hand=load_hand(hand) if hand is not None else None, scale=scale)
    return ExitCode.OK
