"""``graspy hands``: the built-in hand presets."""

from __future__ import annotations

import click

from graspy.cli.args import CONTEXT_SETTINGS
from graspy.cli.output import emit_json, stdout_console
from graspy.cli.output import table_printers as _tables
from graspy.exit_codes import ExitCode
from graspy.hands import hand_presets, load_hand


@click.command(context_settings=CONTEXT_SETTINGS)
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
