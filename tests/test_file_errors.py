"""A missing (or unreadable) input file raises a graspy error that is also Python's
FileNotFoundError (PermissionError): `except FileNotFoundError` works as it does for `open`, and
the message stays graspy's one line naming the file."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import graspy
import pytest
from graspy import errors
from graspy.benchrun.settings import load_run_file
from graspy.cops import load_contour
from graspy.grasps import read_grasps
from graspy.io import read_text
from graspy.stereo import load_calibration, load_grey

CASES: list[tuple[str, Callable[[str], Any], type[Exception], str]] = [
    ("mesh.obj", graspy.load_mesh, errors.MeshFileNotFoundError, "MeshError"),
    ("hand.toml", graspy.load_hand, errors.HandFileNotFoundError, "HandError"),
    ("grasps.json", read_grasps, errors.GraspsFileNotFoundError, "GraspsFileError"),
    ("grasps.npy", read_grasps, errors.GraspsFileNotFoundError, "GraspsFileError"),
    ("contour.csv", load_contour, errors.InputFileNotFoundError, "InputError"),
    ("calib.json", load_calibration, errors.InputFileNotFoundError, "InputError"),
    ("left.png", load_grey, errors.InputFileNotFoundError, "InputError"),
    ("run.toml", load_run_file, errors.InputFileNotFoundError, "InputError"),
    ("notes.txt", read_text, errors.InputFileNotFoundError, "InputError"),
]


@pytest.mark.parametrize(("name", "reader", "expected", "family"), CASES, ids=[c[0] for c in CASES])
def test_a_missing_file_is_a_file_not_found_error(
    tmp_path: Path, name: str, reader: Callable[[str], Any], expected: type, family: str
) -> None:
    path = str(tmp_path / name)
    with pytest.raises(FileNotFoundError) as caught:
        reader(path)
    error = caught.value
    assert isinstance(error, expected) and isinstance(error, getattr(errors, family)) and isinstance(error, errors.GraspyError)
    message = str(error)
    assert message.startswith(path) and "\n" not in message, message


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads any file")
@pytest.mark.parametrize(("reader", "expected"), [(graspy.load_mesh, errors.MeshPermissionError), (read_text, errors.InputPermissionError)])
def test_an_unreadable_file_is_a_permission_error(tmp_path: Path, reader: Callable[[str], Any], expected: type) -> None:
    path = tmp_path / "locked.obj"
    path.write_text("v 0 0 0\n")
    path.chmod(0)
    with pytest.raises(PermissionError) as caught:
        reader(str(path))
    assert isinstance(caught.value, expected) and "permission denied" in str(caught.value)


def test_the_other_read_failures_are_not_os_errors(tmp_path: Path) -> None:
    # A directory, or a file of the wrong kind, is the graspy family alone.
    with pytest.raises(errors.MeshError) as caught:
        graspy.load_mesh(str(tmp_path))
    assert not isinstance(caught.value, OSError)
