"""Shared fixtures: where the shipped and the real meshes are, and a CLI runner that checks
exit status, stdout and stderr together."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
OBJECTS = REPO / "objects"
#: Real scanned meshes beside the clone in CI; absent on a user's machine.
REAL = REPO.parent / "shared" / "objects-real"

requires_real = pytest.mark.skipif(not REAL.is_dir(), reason="../shared/objects-real is not present")


@dataclass
class Completed:
    code: int
    stdout: str
    stderr: str


def run_cli(*args: str, stdin: str | None = None, cwd: Path | None = None) -> Completed:
    """Runs the installed `graspy` entry point in a subprocess, as a shell user would."""
    env = dict(os.environ, COLUMNS="120", NO_COLOR="1")
    proc = subprocess.run(
        [sys.executable, "-m", "graspy", *args],
        input=stdin,
        capture_output=True,
        text=True,
        cwd=cwd or REPO,
        env=env,
        timeout=120,
    )
    return Completed(proc.returncode, proc.stdout, proc.stderr)


@pytest.fixture
def cli():
    return run_cli
