"""``graspy completion SHELL``: the shell completion script (the same text as ``cli/completions/``).

:mod:`graspy.cli.docs` is imported when the command runs, not here: it imports the app, which
imports this module to register the command."""

from __future__ import annotations

import click

from graspy.cli.args import CONTEXT_SETTINGS
from graspy.exit_codes import ExitCode


@click.command(context_settings=CONTEXT_SETTINGS)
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
