"""Issue 23's hostile inputs, one row each: exit status 2, one line on stderr naming the input
and the problem, nothing else, no traceback, no Rust panic, and within a time limit (a FIFO or
/dev/zero used to hang the reader). The outputs' table tries every output option against the
targets that gave tracebacks. docs/reliability-table.md lists what each input gets."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import OBJECTS, REAL, REPO, Completed, requires_real

CUP = str(OBJECTS / "cup.obj")
BOX_FACES = "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n"


def run(*args: str, env: dict[str, str] | None = None, cwd: Path | None = None, timeout: float = 60) -> Completed:
    full = dict(os.environ, COLUMNS="120", NO_COLOR="1", **(env or {}))
    proc = subprocess.run(
        [sys.executable, "-m", "graspy", *args], capture_output=True, text=True, cwd=cwd or REPO, env=full, timeout=timeout
    )
    return Completed(proc.returncode, proc.stdout, proc.stderr)


def assert_one_line(result: Completed, *expected: str) -> str:
    assert result.code == 2, (result.code, result.stderr)
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("graspy: error: "), lines[0]
    for text in expected:
        assert text in lines[0], (text, lines[0])
    return lines[0]


def box(sx: float, sy: float | None = None, sz: float | None = None, offset: float = 0.0) -> list[tuple[float, float, float]]:
    sy = sx if sy is None else sy
    sz = sx if sz is None else sz
    return [(x * sx + offset, y * sy, z * sz) for z in (0, 1) for y in (0, 1) for x in (0, 1)]


def obj(vertices: list[tuple[float, float, float]], faces: str = BOX_FACES) -> bytes:
    return ("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vertices) + faces).encode()


def ply_175() -> bytes:
    """Issue 23's 175-byte PLY: three vertices and `element face 4294967295` without properties."""
    header = (
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        b"property float z\nelement face 4294967295\nend_header\n"
    )
    return header + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)


def two_cubes_apart() -> bytes:
    shifted = "".join("f " + " ".join(str(int(i) + 8) for i in line.split()[1:]) + "\n" for line in BOX_FACES.splitlines())
    return obj(box(0.05) + box(0.05, offset=50_000.0), BOX_FACES + shifted)


@dataclass
class MeshCase:
    id: str
    name: str
    content: bytes
    expected: tuple[str, ...]
    env: dict[str, str] | None = None


MESH_CASES = [
    MeshCase("ply-face-count", "faces.ply", ply_175(), ("faces.ply", "4294967295 faces", "GRASPY_MAX_FACES")),
    MeshCase(
        "ply-face-count-unlimited",
        "faces.ply",
        ply_175().replace(b"4294967295", b"2000000000"),
        ("faces.ply", "no triangles"),
        {"GRASPY_MAX_FACES": "2147483647"},
    ),
    MeshCase(
        "ply-vertex-count",
        "vertices.ply",
        ply_175().replace(b"vertex 3", b"vertex 999999").replace(b"element face 4294967295\n", b""),
        ("vertices.ply", "cannot hold them"),
    ),
    MeshCase("cube-1e308", "huge.obj", obj(box(1e308)), ("huge.obj", "beyond the 1e12 m")),
    MeshCase("cubes-50-km-apart", "far.obj", two_cubes_apart(), ("far.obj", "weld tolerance", "small pieces far apart")),
    MeshCase(
        "cancelling-faces",
        "cancel.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\nf 1 3 4\nf 4 3 1\n",
        ("cancel.obj", "faces cancel in 2 coincident pair(s)"),
    ),
    MeshCase("obj-texcoord-range", "vt.obj", obj(box(0.1)).replace(b"f 1 3 4 2", b"f 1/4 3/4 4/4 2/4"), ("vt.obj", "texture")),
    MeshCase(
        "obj-texcoord-index",
        "vt2.obj",
        b"vt 0 0\n" + obj(box(0.1)).replace(b"f 1 3 4 2", b"f 1/9 3/1 4/1 2/1"),
        ("vt2.obj", "texture coordinate"),
    ),
    MeshCase("obj-normal-range", "vn.obj", obj(box(0.1)).replace(b"f 1 3 4 2", b"f 1//2 3//2 4//2 2//2"), ("vn.obj", "normal")),
    MeshCase("face-limit", "cup.obj", (OBJECTS / "cup.obj").read_bytes(), ("cup.obj", "GRASPY_MAX_FACES"), {"GRASPY_MAX_FACES": "100"}),
    MeshCase(
        "byte-limit", "cup.obj", (OBJECTS / "cup.obj").read_bytes(), ("cup.obj", "GRASPY_MAX_FILE_BYTES"), {"GRASPY_MAX_FILE_BYTES": "1000"}
    ),
    MeshCase(
        "bad-limit", "cup.obj", (OBJECTS / "cup.obj").read_bytes(), ("GRASPY_MAX_VERTICES", "'many'"), {"GRASPY_MAX_VERTICES": "many"}
    ),
]


@pytest.mark.parametrize("case", MESH_CASES, ids=[c.id for c in MESH_CASES])
@pytest.mark.parametrize("command", ["analyze", "plan"])
def test_hostile_meshes(tmp_path: Path, case: MeshCase, command: str) -> None:
    (tmp_path / case.name).write_bytes(case.content)
    assert_one_line(run(command, case.name, env=case.env, cwd=tmp_path), *case.expected)


def _special_files(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "pipe.obj")
    (tmp_path / "zero.stl").symlink_to("/dev/zero")
    (tmp_path / "loop_a.ply").symlink_to(tmp_path / "loop_b.ply")
    (tmp_path / "loop_b.ply").symlink_to(tmp_path / "loop_a.ply")
    (tmp_path / "folder.obj").mkdir()
    (tmp_path / "folder").mkdir()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("pipe.obj", "is a FIFO (named pipe), not a regular file"),
        ("zero.stl", "is a device, not a regular file"),
        ("loop_a.ply", "symlink loop"),
        ("folder.obj", "is a directory"),
        ("folder", "is a directory"),
    ],
)
def test_only_regular_files_are_read(tmp_path: Path, name: str, expected: str) -> None:
    _special_files(tmp_path)
    line = assert_one_line(run("analyze", name, cwd=tmp_path, timeout=20), name, expected)
    assert "unknown mesh format" not in line


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_bench_over_a_folder_with_a_fifo_a_device_and_a_loop(tmp_path: Path) -> None:
    objects = tmp_path / "set"
    objects.mkdir()
    _special_files(objects)
    (objects / "folder.obj").rmdir()
    (objects / "cube.obj").write_bytes(obj(box(0.05)))
    result = run("bench", "run", str(objects), "-o", str(tmp_path / "run"), "-n", "50", "--workers", "1", timeout=60)
    assert "Traceback" not in result.stderr, result.stderr
    records = {r["name"]: r for r in map(json.loads, (tmp_path / "run" / "records.jsonl").read_text().splitlines())}
    assert records["cube.obj"]["status"] == "ok"
    for name, expected in [("pipe.obj", "FIFO"), ("zero.stl", "device"), ("loop_a.ply", "symlink loop")]:
        assert records[name]["status"] == "error", records[name]
        assert expected in records[name]["error"]["message"], records[name]["error"]


def test_bench_source_that_is_a_symlink_loop(tmp_path: Path) -> None:
    (tmp_path / "a.obj").symlink_to(tmp_path / "b.obj")
    (tmp_path / "b.obj").symlink_to(tmp_path / "a.obj")
    assert_one_line(run("bench", "run", str(tmp_path / "a.obj"), "-o", str(tmp_path / "run")), "a.obj", "symlink loop")


OPTION_CASES = [
    ("plan-seed-negative", ["plan", CUP, "--seed", "-1"], ("--seed", "-1")),
    ("plan-seed-2-64", ["plan", CUP, "--seed", "18446744073709551616"], ("--seed", "18446744073709551616")),
    ("plan-samples", ["plan", CUP, "-n", "3000000"], ("--samples", "limit of 1000000", "GRASPY_MAX_SAMPLES")),
    ("plan-samples-zero", ["plan", CUP, "-n", "0"], ("--samples", "at least 1, got 0")),
    ("plan-cone-edges", ["plan", CUP, "--cone-edges", "1000"], ("--cone-edges", "limit of 128", "GRASPY_MAX_CONE_EDGES")),
    ("score-cone-edges", ["score", "g.json", "--cone-edges", "3000"], ("--cone-edges", "limit of 128")),
    ("score-cone-edges-negative", ["score", "g.json", "--cone-edges", "-1"], ("--cone-edges", "at least 3, got -1")),
    ("bench-seed", ["bench", "run", str(OBJECTS), "-o", "run", "--seed", "-5"], ("--seed",)),
    ("validate-seed", ["validate", "exp.jsonl", "--seed", "-1"], ("--seed",)),
    # Non-finite numbers: float() takes them, and a NaN threshold compares false with everything.
    ("score-min-epsilon-nan", ["score", "g.json", "--min-epsilon", "nan"], ("'--min-epsilon'", "nan is not a finite number")),
    ("score-mu-nan", ["score", "g.json", "--mu", "nan"], ("'--mu'", "not a finite number")),
    ("score-torsion-inf", ["score", "g.json", "--torsion", "inf"], ("'--torsion'", "inf is not a finite number")),
    ("score-torque-radius-inf", ["score", "g.json", "--torque-radius", "-inf"], ("'--torque-radius'", "not a finite number")),
    ("score-pos-sigma-nan", ["score", "g.json", "--robustness", "--pos-sigma", "nan"], ("'--pos-sigma'", "not a finite number")),
    ("score-rot-sigma-inf", ["score", "g.json", "--robustness", "--rot-sigma", "inf"], ("'--rot-sigma'", "not a finite number")),
    ("plan-mu-nan", ["plan", CUP, "--mu", "nan"], ("'--mu'", "not a finite number")),
    ("plan-support-normal-nan", ["plan", CUP, "--support-normal", "0,nan,1"], ("--support-normal", "finite numbers")),
    ("render-noise-nan", ["render", CUP, "-o", "out", "--noise", "NaN"], ("'--noise'", "not a finite number")),
    ("cops-mass-inf", ["cops", "c.obj", "--mass", "inf"], ("'--mass'", "not a finite number")),
]


@pytest.mark.parametrize(("args", "expected"), [c[1:] for c in OPTION_CASES], ids=[c[0] for c in OPTION_CASES])
def test_bounded_options(tmp_path: Path, args: list[str], expected: tuple[str, ...]) -> None:
    assert_one_line(run(*args, cwd=tmp_path), *expected)


@pytest.mark.parametrize(
    ("section", "expected"),
    [
        ("[plan]\nsamples = 3000000\n", "samples 3000000 is more than the limit of 1000000"),
        ("[plan]\ncone_edges = 5000\n", "cone_edges 5000 is more than the limit of 128"),
        ("seed = -1\n", "seed must be a whole number in 0..2^64-1"),
    ],
)
def test_bench_run_files_are_bounded_too(tmp_path: Path, section: str, expected: str) -> None:
    (tmp_path / "run.toml").write_text(f'objects = ["{OBJECTS}"]\noutput = "run"\n{section}')
    assert_one_line(run("bench", "run", "--run-file", "run.toml", cwd=tmp_path), expected)


def test_limits_can_be_raised(tmp_path: Path) -> None:
    result = run("plan", CUP, "-n", "20", "--top", "1", "--json", env={"GRASPY_MAX_SAMPLES": "10"}, cwd=tmp_path)
    assert_one_line(result, "limit of 10 samples")
    result = run("plan", CUP, "-n", "20", "--top", "1", "--cone-edges", "200", "--json", env={"GRASPY_MAX_CONE_EDGES": "200"})
    assert result.code == 0, result.stderr
    assert json.loads(result.stdout)["scoring"]["cone_edges"] == 200


def test_a_grasps_file_asking_for_too_many_cone_edges(tmp_path: Path) -> None:
    planned = run("plan", CUP, "-n", "50", "--top", "2", "--json")
    document = json.loads(planned.stdout)
    document.setdefault("scoring", {})["cone_edges"] = 5000
    (tmp_path / "g.json").write_text(json.dumps(document))
    assert_one_line(run("score", "g.json", cwd=tmp_path), "g.json", "cone_edges 5000", "limit of 128")


# Every output option, with what it needs before its target is checked (a target is checked
# when the options are parsed, so the other inputs need not exist).
OUTPUT_OPTIONS = [
    ["analyze", CUP, "-o"],
    ["score", "g.json", "-o"],
    ["plan", CUP, "-o"],
    ["plan", CUP, "--view"],
    ["plan", CUP, "--png"],
    ["cops", "c.obj", "-o"],
    ["cops", "c.obj", "--npy"],
    ["cops", "c.obj", "--png"],
    ["learn", "exp.jsonl", "-o"],
    ["validate", "exp.jsonl", "-o"],
    ["validate", "exp.jsonl", "--png"],
    ["synth-experience", "c.obj", "-o"],
    ["reach", "build", "--arm", "ur5", "-o"],
    ["reach", "show", "map.npz", "--png"],
    ["path", "map.npz", "--goal", "0,0,0", "-o"],
    ["path", "map.npz", "--goal", "0,0,0", "--png"],
    ["detect", "m.obj", "--calib", "c.json", "--left", "l.png", "--overlay"],
    ["detect", "m.obj", "--calib", "c.json", "--left", "l.png", "-o"],
    ["bench", "compare", "a", "b", "-o"],
]
BAD_TARGETS = [
    ("proc", "/proc/x.json", "cannot write in /proc"),
    ("directory", "outdir", "is a directory"),
    ("empty", "", "an empty file name"),
    ("missing-directory", "nowhere/x.json", "output directory nowhere does not exist"),
    ("device", "/dev/null", "not a regular file"),
]


@pytest.mark.parametrize(("target", "expected"), [t[1:] for t in BAD_TARGETS], ids=[t[0] for t in BAD_TARGETS])
@pytest.mark.parametrize("args", OUTPUT_OPTIONS, ids=[" ".join(a[:1] + a[-1:]) for a in OUTPUT_OPTIONS])
def test_output_targets_are_checked_first(tmp_path: Path, args: list[str], target: str, expected: str) -> None:
    (tmp_path / "outdir").mkdir()
    line = assert_one_line(run(*args, target, cwd=tmp_path), expected)
    assert args[-1] in line, line  # the option is named


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["render", CUP, "-o"], "not a directory"),
        (["bench", "run", str(OBJECTS), "-o"], "not a directory"),
    ],
)
def test_output_directories_are_checked_first(tmp_path: Path, args: list[str], expected: str) -> None:
    (tmp_path / "file").write_text("x")
    assert_one_line(run(*args, "file", cwd=tmp_path), "file", expected)
    assert_one_line(run(*args, "", cwd=tmp_path), "an empty directory name")
    assert_one_line(run(*args, "/proc/sub/dir", cwd=tmp_path), "cannot write in /proc")


def test_output_through_a_symlink_writes_its_target(tmp_path: Path) -> None:
    (tmp_path / "data").mkdir()
    target = tmp_path / "data" / "cup.json"
    target.write_text("stale\n")
    link = tmp_path / "latest.json"
    link.symlink_to(target)
    result = run("analyze", CUP, "-o", str(link))
    assert result.code == 0, result.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert json.loads(target.read_text())["schema"] == "graspy.analysis"
    dangling = tmp_path / "new.json"
    dangling.symlink_to(tmp_path / "data" / "fresh.json")
    assert run("analyze", CUP, "-o", str(dangling)).code == 0
    assert dangling.is_symlink() and json.loads((tmp_path / "data" / "fresh.json").read_text())["schema"] == "graspy.analysis"
    loop = tmp_path / "loop.json"
    loop.symlink_to(loop)
    assert_one_line(run("analyze", CUP, "-o", str(loop)), "loop.json", "symlink loop")


def test_an_output_never_replaces_an_input(tmp_path: Path) -> None:
    mesh = tmp_path / "cup.obj"
    mesh.write_bytes((OBJECTS / "cup.obj").read_bytes())
    (tmp_path / "alias.json").symlink_to(mesh)
    assert_one_line(run("analyze", str(mesh), "-o", str(tmp_path / "alias.json")), "refusing to overwrite an input")
    assert mesh.read_bytes() == (OBJECTS / "cup.obj").read_bytes()


def test_size_hints(tmp_path: Path) -> None:
    (tmp_path / "banana.obj").write_bytes(obj(box(0.178, 0.04, 0.035)))
    result = run("analyze", "banana.obj", "--units", "mm", "--json", cwd=tmp_path)
    assert result.code == 0, result.stderr
    assert "implausibly small" in result.stderr and "leave out --units mm" in result.stderr
    assert "implausibly_small" in {w["code"] for w in json.loads(result.stdout)["warnings"]}
    (tmp_path / "genesis.obj").write_bytes(obj(box(4.2, 2.0, 1.0)))
    result = run("analyze", "genesis.obj", "--json", cwd=tmp_path)
    assert "large_for_metres" in {w["code"] for w in json.loads(result.stdout)["warnings"]}


@requires_real
def test_a_self_overlapping_body_is_not_called_one_of_several() -> None:
    result = run("analyze", str(REAL / "ocrtoc_book_1.ply"), "--json")
    assert result.code == 0, result.stderr
    assert "1 bodies" not in result.stderr, result.stderr
    assert "passes through itself" in result.stderr, result.stderr


def test_numpy_warnings_do_not_reach_the_terminal(tmp_path: Path) -> None:
    # A numpy warning raised inside a command (here from a patched load_mesh) is not printed.
    script = (
        "import importlib, numpy as np, graspy.cli as cli\n"
        "command = importlib.import_module('graspy.cli.analyze_cmd')\n"
        "real = command.load_mesh\n"
        "def noisy(*a, **k):\n"
        "    np.float64(1.0) / np.zeros(1)\n"
        "    np.mean(np.zeros(0))\n"
        "    return real(*a, **k)\n"
        "command.load_mesh = noisy\n"
        f"raise SystemExit(cli.run(['analyze', {CUP!r}, '--json']))\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "Warning" not in proc.stderr, proc.stderr


def _mutations(seed_text: bytes, count: int, rng_seed: int) -> list[bytes]:
    """Seeded mutations of a file (not coverage-guided: the contour reader is Python, outside
    cargo-fuzz): byte flips, truncations, repeats, and tokens readers trip on."""
    import random

    rng = random.Random(rng_seed)
    tokens = [b"nan", b"inf", b"-inf", b"1e309", b"-0", b"1" * 400, b"[" * 3000, b"{", b"\xff\xfe", b"\x00", b",", b"\n", b'"', b"\\ud800"]
    out = []
    for _ in range(count):
        data = bytearray(seed_text)
        for _ in range(rng.randint(1, 4)):
            op = rng.randrange(4)
            at = rng.randrange(len(data) + 1)
            if op == 0 and data:
                data[min(at, len(data) - 1)] = rng.randrange(256)
            elif op == 1:
                data[at:at] = rng.choice(tokens)
            elif op == 2:
                del data[at : at + rng.randint(1, 20)]
            else:
                data[at:at] = data[at : at + rng.randint(1, 40)] * rng.randint(2, 5)
        out.append(bytes(data))
    return out


@pytest.mark.parametrize("kind", ["contour.csv", "contour.json", "calibration.json"])
def test_text_readers_mutated(tmp_path: Path, kind: str) -> None:
    from graspy.cops import load_contour
    from graspy.errors import GraspyError
    from graspy.stereo import default_calibration, load_calibration

    square = [[0.0, 0.0], [0.05, 0.0], [0.05, 0.03], [0.0, 0.03]]
    calibration = default_calibration().to_dict()
    calibration["cameras"][0]["dist"] = [0.0, 0.0, 0.0, 0.0, 0.0]
    seed, read = {
        "contour.csv": (b"x,y\n" + b"".join(f"{x},{y}\n".encode() for x, y in square), lambda p: load_contour(p, points=0)),
        "contour.json": (json.dumps({"points": square, "height": 0.01}).encode(), lambda p: load_contour(p, points=0)),
        "calibration.json": (json.dumps(calibration).encode(), load_calibration),
    }[kind]
    path = tmp_path / kind
    for k, data in enumerate(_mutations(seed, 400, rng_seed=sum(kind.encode()))):
        path.write_bytes(data)
        try:
            read(path)
        except GraspyError as error:
            message = str(error)
            assert "\n" not in message and str(path) in message, (k, data, message)
        except Exception as error:  # noqa: BLE001 - any other exception is the finding
            raise AssertionError(f"mutation {k} {data!r}: {type(error).__name__}: {error}") from None


def test_deeply_nested_json_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "c.json").write_text("[" * 100_000)
    assert_one_line(run("cops", "c.json", cwd=tmp_path), "c.json", "nested too deeply")


@pytest.mark.parametrize("dist", ["abc", [[1, [2]]], {"k1": 0}])
def test_calibration_with_a_malformed_dist(tmp_path: Path, dist: object) -> None:
    from graspy.errors import GraspyError
    from graspy.stereo import default_calibration, load_calibration

    calibration = default_calibration().to_dict()
    calibration["cameras"][0]["dist"] = dist
    (tmp_path / "calib.json").write_text(json.dumps(calibration))
    with pytest.raises(GraspyError, match="'dist' must be a list of numbers"):
        load_calibration(tmp_path / "calib.json")


def test_a_parser_quoting_a_huge_line_is_cut(tmp_path: Path) -> None:
    # toml quotes the whole offending line: 400 KB on one line.
    (tmp_path / "deep.toml").write_text("a = " + "[" * 200_000 + "]" * 200_000 + "\n")
    line = assert_one_line(run("analyze", CUP, "--hand", "deep.toml", cwd=tmp_path), "deep.toml", "invalid hand description", " ... ")
    assert len(line) < 1100, len(line)


def _planned_cup(tmp_path: Path) -> dict:
    planned = run("plan", CUP, "-n", "400", "--top", "3", "--json")
    assert planned.code == 0, planned.stderr
    return json.loads(planned.stdout)


def test_contacts_off_the_object_are_flagged(tmp_path: Path) -> None:
    best = _planned_cup(tmp_path)["grasps"][0]
    grasps = [
        {"contacts": [[x + shift, y, z] for x, y, z in best["contacts"]], "normals": best["normals"]} for shift in (0.0, 10.0, 45_000.0)
    ]
    (tmp_path / "g.json").write_text(json.dumps({"grasps": grasps}))
    result = run("score", "g.json", "--object", CUP, "--torsion", "0.003", "--json", cwd=tmp_path)
    assert result.code == 0, result.stderr
    flags = [g["scores"]["contacts_on_surface"] for g in json.loads(result.stdout)["grasps"]]
    assert flags == [True, False, False]
    warnings = [line for line in result.stderr.splitlines() if "contacts_on_surface" in line]
    assert len(warnings) == 1 and "2 grasp(s)" in warnings[0] and "1.67 mm" in warnings[0], result.stderr
    # Streamed JSON Lines: the same flags, the warning once.
    (tmp_path / "g.jsonl").write_text("".join(json.dumps(g) + "\n" for g in grasps))
    result = run("score", "g.jsonl", "--object", CUP, "--jsonl", "--batch", "1", cwd=tmp_path)
    assert [json.loads(line)["scores"]["contacts_on_surface"] for line in result.stdout.splitlines()] == [True, False, False]
    assert sum("contacts_on_surface" in line for line in result.stderr.splitlines()) == 1, result.stderr
    # Without a mesh there is nothing to measure against: no key, no warning.
    document = {"object": {"center_of_mass": [0, 0, 0.03], "torque_radius": 0.07}, "grasps": grasps}
    (tmp_path / "bare.json").write_text(json.dumps(document))
    result = run("score", "bare.json", "--json", cwd=tmp_path)
    assert result.code == 0 and "contacts_on_surface" not in result.stdout + result.stderr, result.stderr


def test_force_closure_is_stable_for_any_mu_torsion_and_torque_radius(tmp_path: Path) -> None:
    (tmp_path / "g.json").write_text(json.dumps(_planned_cup(tmp_path)))

    def scores(*options: str) -> list[tuple[bool, float]]:
        result = run("score", "g.json", "--json", *options, cwd=tmp_path)
        assert result.code == 0, result.stderr
        return [(g["scores"]["force_closure"], g["scores"]["epsilon"]) for g in json.loads(result.stdout)["grasps"]]

    base = scores("--mu", "1")
    assert all(fc for fc, _ in base)
    for options in (["--mu", "10"], ["--mu", "1e3"], ["--mu", "1e10"], ["--torsion", "1e12"], ["--torque-radius", "1e-12"]):
        for (fc, epsilon), (_, before) in zip(scores(*options), base):
            assert fc and 0 < epsilon < 10, (options, fc, epsilon)
            if options[0] == "--mu":
                assert epsilon >= before * (1 - 1e-6), (options, epsilon, before)


def test_a_cops_section_in_separate_pieces_is_refused(tmp_path: Path) -> None:
    shifted = "".join("f " + " ".join(str(int(i) + 8) for i in line.split()[1:]) + "\n" for line in BOX_FACES.splitlines())
    (tmp_path / "pair.obj").write_bytes(obj(box(0.04, 0.02, 0.01) + box(0.04, 0.02, 0.01, offset=0.06), BOX_FACES + shifted))
    assert_one_line(run("cops", "pair.obj", cwd=tmp_path), "pair.obj", "no cross-section between 20 % and 80 %", "2 separate pieces")


PLATE = REAL / "ycb_029_plate.obj"


@pytest.mark.skipif(not PLATE.is_file(), reason="../shared/objects-real/ycb_029_plate.obj is not present")
def test_the_plate_is_cut_again_where_its_section_is_one_loop() -> None:
    # At mid-height the cut runs along the well wall: one zig-zag loop 1.08 m long.
    result = run("cops", str(PLATE), "--top", "1", "--json")
    assert result.code == 0, result.stderr
    assert "not one simple closed loop" in result.stderr and "cut at" in result.stderr, result.stderr
    from graspy.cops import load_contour

    contour = load_contour(PLATE)
    assert contour.perimeter < 0.9, contour.perimeter
    assert any("cut at" in w for w in contour.warnings), contour.warnings
