"""The hand-written stubs of graspy._core match the compiled module, and the package type-checks."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import REPO

mypy = pytest.importorskip("mypy")


def test_core_stubs_match_the_compiled_module() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "graspy._core", "--ignore-missing-stub"],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_package_type_checks_strictly() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "python/graspy"],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
