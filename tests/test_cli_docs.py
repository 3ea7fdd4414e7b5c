"""cli/ holds the command reference and completion scripts generated from the click app; they
must be current (regenerate with `python -m graspy.cli.docs cli/`)."""

from __future__ import annotations

from conftest import REPO
from graspy.cli.docs import generated_files


def test_generated_cli_files_are_current() -> None:
    for relative, text in generated_files().items():
        path = REPO / "cli" / relative
        assert path.exists(), f"{path} is missing: run python -m graspy.cli.docs cli/"
        assert path.read_text(encoding="utf-8") == text, f"{path} is stale: run python -m graspy.cli.docs cli/"
