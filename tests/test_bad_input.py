"""Bad input: one line on stderr naming the file and the problem, exit status 2, nothing on
stdout, no traceback and no panic."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import OBJECTS, run_cli

BOX = """v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1
f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n"""


def _binary_stl_prefix() -> bytes:
    header = b"binary stl".ljust(80, b"\0")
    return header + (12).to_bytes(4, "little") + b"\0" * 120  # announces 12 triangles, holds 2


CASES: list[tuple[str, bytes, str]] = [
    ("empty.obj", b"", "empty"),
    ("garbage.obj", bytes(range(256)) * 20, "not a valid OBJ"),
    ("garbage.ply", bytes(range(256)) * 20, "not a valid PLY"),
    ("garbage.stl", bytes(range(7, 256)) * 20, "STL"),
    ("truncated.stl", _binary_stl_prefix(), "truncated binary STL"),
    ("words.obj", b"hello\nthis is no mesh\n", "empty"),
    ("nan.obj", BOX.replace("v 1 1 1", "v nan 1 1").encode(), "NaN or infinite"),
    ("inf.obj", BOX.replace("v 1 1 1", "v 1 inf 1").encode(), "NaN or infinite"),
    ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n", "zero volume"),
    ("badindex.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "vertex"),
    ("mesh.xyz", b"0 0 0\n", "unknown mesh format"),
    ("noext", b"v 0 0 0\n", "unknown mesh format"),
    (
        "hostile.ply",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\n"
        b"property float y\nproperty float z\nend_header\n\0\0\0\0",
        "2000000000 vertices, more than the limit",
    ),
]


def assert_one_line_error(result, name: str, expected: str) -> None:
    assert result.code == 2, (result.code, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("graspy: error: ")
    assert name in lines[0], lines[0]
    assert expected in lines[0], lines[0]
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr


@pytest.mark.parametrize(("name", "content", "expected"), CASES, ids=[c[0] for c in CASES])
def test_bad_mesh_files(tmp_path: Path, name: str, content: bytes, expected: str) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    assert_one_line_error(run_cli("analyze", str(path)), name, expected)


def test_missing_file() -> None:
    assert_one_line_error(run_cli("analyze", "nonsense.obj"), "nonsense.obj", "no such file")


def test_directory(tmp_path: Path) -> None:
    d = tmp_path / "folder.obj"
    d.mkdir()
    assert_one_line_error(run_cli("analyze", str(d)), "folder.obj", "is a directory")


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--density", "nan"], "density"),
        (["--density", "-3"], "density"),
        (["--hand-size", "0"], "hand size"),
        (["--units", "km"], "--units"),
        (["--support-normal", "0,0,0"], "support normal"),
        (["--support-normal", "up"], "--support-normal"),
        (["--hand", "no-such-hand"], "no-such-hand"),
        (["--sos-ks", "inf"], "'--sos-ks': inf is not a finite number"),
    ],
)
def test_bad_options(args: list[str], expected: str) -> None:
    result = run_cli("analyze", str(OBJECTS / "block.obj"), *args)
    assert result.code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspy: error: "), result.stderr
    assert expected in lines[0]


def test_bad_hand_files(tmp_path: Path) -> None:
    bad_toml = tmp_path / "hand.toml"
    bad_toml.write_text('name = "x"\nkind = "parallel_jaw"\nmax_opening = "wide"\n')
    result = run_cli("analyze", str(OBJECTS / "block.obj"), "--hand", str(bad_toml))
    assert_one_line_error(result, "hand.toml", "invalid hand description")
    bad_json = tmp_path / "hand.json"
    bad_json.write_text("{not json")
    assert_one_line_error(run_cli("analyze", str(OBJECTS / "block.obj"), "--hand", str(bad_json)), "hand.json", "invalid hand")
    other = tmp_path / "hand.yaml"
    other.write_text("name: x")
    assert_one_line_error(run_cli("analyze", str(OBJECTS / "block.obj"), "--hand", str(other)), "hand.yaml", ".toml or .json")


def test_output_never_overwrites_the_input(tmp_path: Path) -> None:
    mesh = tmp_path / "m.obj"
    mesh.write_text(BOX)
    before = mesh.read_bytes()
    result = run_cli("analyze", str(mesh), "-o", str(mesh))
    assert_one_line_error(result, "m.obj", "refusing to overwrite an input")
    assert mesh.read_bytes() == before
