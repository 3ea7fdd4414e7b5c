"""Generates what a shell user needs beside the program: the command reference and completion
scripts in ``cli/``. ``python -m graspy.cli.docs cli/`` rewrites them; a test checks they are
current."""

from __future__ import annotations

import sys
from pathlib import Path

import click
from click.shell_completion import get_completion_class

from graspy.cli.app import app

COMPLETION_FILES = {"bash": "graspy.bash", "zsh": "_graspy", "fish": "graspy.fish"}


def completion_script(shell: str) -> str:
    cls = get_completion_class(shell)
    if cls is None:
        raise click.UsageError(f"unsupported shell {shell}")
    return cls(app, {}, "graspy", "_GRASPY_COMPLETE").source()


def _help_text(command: click.Command, path: list[str]) -> str:
    # The command's own context settings (its -h), as a run of the program uses them: without
    # them the help option depended on whether a command had already run in this process.
    settings = {k: v for k, v in command.context_settings.items() if k not in ("terminal_width", "max_content_width")}
    ctx = click.Context(command, info_name=" ".join(path), terminal_width=100, max_content_width=100, **settings)
    return command.get_help(ctx)


def reference() -> str:
    """The command reference as Markdown: every command's --help."""
    lines = [
        "# graspy command reference",
        "",
        "Generated from the click application by `python -m graspy.cli.docs cli/`; do not edit.",
        "",
        "## graspy",
        "",
        "```text",
        _help_text(app, ["graspy"]),
        "```",
        "",
    ]
    assert isinstance(app, click.Group)
    for name in sorted(app.commands):
        command = app.commands[name]
        lines += [f"## graspy {name}", "", "```text", _help_text(command, ["graspy", name]), "```", ""]
    return "\n".join(lines)


def generated_files() -> dict[str, str]:
    files = {"reference.md": reference()}
    for shell, filename in COMPLETION_FILES.items():
        files[f"completions/{filename}"] = completion_script(shell)
    return files


def write(directory: Path) -> None:
    for relative, text in generated_files().items():
        target = directory / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    write(Path(sys.argv[1] if len(sys.argv) > 1 else "cli"))
