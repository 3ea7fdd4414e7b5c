"""The command line: exit status, stdout and stderr checked together."""

from __future__ import annotations

import json
import os
from pathlib import Path

import graspy
from conftest import OBJECTS, REAL, requires_real, run_cli


def test_analyze_json_is_one_object_on_stdout_only() -> None:
    result = run_cli("analyze", str(OBJECTS / "cup.obj"), "--json")
    assert result.code == 0, result.stderr
    assert result.stderr == ""
    record = json.loads(result.stdout)
    assert record["schema"] == "graspy.analysis" and record["schema_version"] == 1
    for key in (
        "volume",
        "mass",
        "center_of_mass",
        "inertia",
        "principal_axes",
        "extents",
        "watertight",
        "sos",
        "aos",
        "shape_class",
        "grip",
        "support",
    ):
        assert key in record
    for key in ("height", "spread", "flat", "two_dimensional", "directly_graspable", "non_convex_with_surface", "strategy"):
        assert key in record["support"]
    # What the library returns is what the command prints.
    api = graspy.analyze(graspy.load_mesh(OBJECTS / "cup.obj")).to_dict()
    api["source"] = record["source"]
    assert api == record


def test_analyze_table_goes_to_stdout() -> None:
    result = run_cli("analyze", str(OBJECTS / "pill_box.obj"))
    assert result.code == 0
    assert result.stderr == ""
    assert "strategy" in result.stdout and "alpha" in result.stdout
    assert "SOS / AOS" in result.stdout


def test_warnings_go_to_stderr_and_into_the_json(tmp_path: Path) -> None:
    mm = tmp_path / "box_mm.obj"
    mm.write_text(
        "v 0 0 0\nv 100 0 0\nv 0 100 0\nv 100 100 0\nv 0 0 100\nv 100 0 100\nv 0 100 100\nv 100 100 100\n"
        "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n"
    )
    result = run_cli("analyze", str(mm), "--json")
    assert result.code == 0
    assert "probably in mm or cm" in result.stderr
    assert result.stderr.startswith("graspy: warning: ")
    record = json.loads(result.stdout)
    assert [w["code"] for w in record["warnings"]] == ["probably_not_metres"]
    quiet = run_cli("analyze", str(mm), "--json", "-qq")
    assert quiet.stderr == "" and json.loads(quiet.stdout) == record
    in_mm = run_cli("analyze", str(mm), "--units", "mm", "--json")
    assert in_mm.stderr == ""
    assert abs(json.loads(in_mm.stdout)["volume"] - 1e-3) < 1e-15


def test_output_file_is_written_atomically(tmp_path: Path) -> None:
    out = tmp_path / "cup.json"
    result = run_cli("analyze", str(OBJECTS / "cup.obj"), "-o", str(out))
    assert result.code == 0 and result.stdout == "" and result.stderr == ""
    assert json.loads(out.read_text())["schema"] == "graspy.analysis"
    assert [p.name for p in tmp_path.iterdir()] == ["cup.json"]


def test_help_lists_exit_codes() -> None:
    result = run_cli("--help")
    assert result.code == 0
    assert "Exit status: 0 ok; 1 a requested check failed; 2 usage or input error; 130 interrupted." in " ".join(result.stdout.split())
    sub = run_cli("analyze", "--help")
    assert "Exit status" in sub.stdout and "--support-normal" in sub.stdout


def test_version() -> None:
    result = run_cli("--version")
    assert result.code == 0 and graspy.__version__ in result.stdout


def test_usage_errors_are_one_line() -> None:
    result = run_cli("analyze")
    assert result.code == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and "Missing argument" in result.stderr
    unknown = run_cli("frobnicate")
    assert unknown.code == 2 and unknown.stderr.startswith("graspy: error: ")


def test_hands_lists_presets() -> None:
    result = run_cli("hands", "--json")
    assert result.code == 0
    names = [h["name"] for h in json.loads(result.stdout)]
    assert names == graspy.hand_presets()
    assert {"generic", "panda", "barrett", "ramcip"} <= set(names)


def test_custom_hand_file(tmp_path: Path) -> None:
    hand = graspy.load_hand("generic").to_dict()
    hand.update(name="wide", max_opening=0.3)
    path = tmp_path / "wide.json"
    path.write_text(json.dumps(hand))
    result = run_cli("analyze", str(OBJECTS / "box_flat_a.obj"), "--hand", str(path), "--json")
    assert result.code == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["hand"] == "wide"
    assert record["support"]["directly_graspable"] is True
    assert record["support"]["strategy"] == "alpha"


def test_completion_scripts() -> None:
    for shell in ("bash", "zsh", "fish"):
        result = run_cli("completion", shell)
        assert result.code == 0 and "_GRASPY_COMPLETE" in result.stdout


def test_every_shipped_object_analyses_cleanly() -> None:
    for path in sorted(OBJECTS.glob("*.obj")):
        result = run_cli("analyze", str(path), "--json")
        assert result.code == 0, (path, result.stderr)
        assert result.stderr == "", (path, result.stderr)
        record = json.loads(result.stdout)
        assert record["watertight"] and record["mass_source"] == "mesh", path


@requires_real
def test_every_real_mesh_analyses_with_honest_warnings() -> None:
    for path in sorted(p for p in REAL.iterdir() if p.suffix in (".obj", ".stl", ".ply")):
        result = run_cli("analyze", str(path), "--json")
        assert result.code == 0, (path, result.stderr)
        assert "Traceback" not in result.stderr
        record = json.loads(result.stdout)
        stderr_lines = [line for line in result.stderr.splitlines() if line]
        assert len(stderr_lines) == len(record["warnings"])
        if not record["watertight"]:
            assert record["warnings"], path
        if record["mass_source"] == "convex_hull":
            assert any(w["code"] == "mass_from_convex_hull" for w in record["warnings"])


def test_openblas_threads_sleep_at_once_unless_the_user_chose() -> None:
    """graspy imported before numpy shortens OpenBLAS's idle spin (see graspy/__init__.py); a
    value the user set, or numpy imported first, is left alone."""
    import os
    import subprocess
    import sys

    probe = "import os, {first}; import numpy; print(os.environ.get('OPENBLAS_THREAD_TIMEOUT'))"

    def timeout(first: str, env: dict[str, str]) -> str:
        clean = {k: v for k, v in os.environ.items() if k != "OPENBLAS_THREAD_TIMEOUT"}
        out = subprocess.run(
            [sys.executable, "-c", probe.format(first=first)], env={**clean, **env}, capture_output=True, text=True, check=True
        )
        return out.stdout.strip()

    assert timeout("graspy", {}) == "4"
    assert timeout("graspy", {"OPENBLAS_THREAD_TIMEOUT": "12"}) == "12"
    assert timeout("numpy, graspy", {}) == "None"


#: Libraries a `graspy plan --json` has no use for; importing numpy alone cost 50-70 ms of its start.
HEAVY_MODULES = ("numpy", "scipy", "trimesh", "rich", "PIL", "matplotlib", "plotly", "jsonschema")
# graspy's own modules that planning never needs (their option defaults are in graspy.defaults).
UNNEEDED_FOR_PLAN = ("graspy.analysis", "graspy.stereo", "graspy.score", "graspy.robustness")


def test_plan_json_imports_no_numpy_nor_rich(tmp_path: Path) -> None:
    """`graspy plan MESH --json [-o FILE] -q` runs in the Rust core and writes JSON: it imports
    neither numpy nor rich (nor the other heavy libraries, nor graspy's modules it does not
    use), in a fresh interpreter since this one has numpy loaded."""
    import subprocess
    import sys

    out = tmp_path / "plan.json"
    probe = (
        "import sys\n"
        "from graspy.cli import run\n"
        "code = run(sys.argv[1:])\n"
        f"heavy = [m for m in {HEAVY_MODULES + UNNEEDED_FOR_PLAN!r} if m in sys.modules]\n"
        "print(code, *heavy, file=sys.stderr)\n"
    )
    for args in (["--json", "-o", str(out), "-q"], ["--json"]):
        proc = subprocess.run(
            [sys.executable, "-c", probe, "plan", str(OBJECTS / "cup.obj"), *args], capture_output=True, text=True, timeout=120
        )
        assert proc.stderr.split() == ["0"], (args, proc.stderr)
        document = json.loads(out.read_text(encoding="utf-8") if "-o" in args else proc.stdout)
        assert document["schema"] == "graspy.grasps" and document["grasps"]


def test_lazy_names_are_the_api() -> None:
    """graspy's names imported when first used (graspy/__init__.py) are the same objects as
    before, listed by dir(), and graspy.plan stays the function after `import graspy.plan`."""
    import subprocess
    import sys

    probe = (
        "import sys, types, graspy, graspy.plan, graspy.analysis\n"
        "assert isinstance(graspy.plan, types.FunctionType) and graspy.plan.__module__ == 'graspy.plan'\n"
        "assert graspy.analyze is graspy.analysis.analyze and graspy.Analysis is graspy.analysis.Analysis\n"
        "assert graspy.cip_responses is graspy.analysis.cip_responses\n"
        "from graspy import analyze, quality, Mesh\n"
        "assert set(graspy.__all__) <= set(dir(graspy)) and all(getattr(graspy, n) is not None for n in graspy.__all__)\n"
        "try:\n"
        "    graspy.no_such_name\n"
        "except AttributeError as e:\n"
        "    print(e)\n"
    )
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "module 'graspy' has no attribute 'no_such_name'"
    fresh = subprocess.run(
        [sys.executable, "-c", "import graspy; print(sorted(set(graspy.__all__) - set(dir(graspy))))"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert fresh.stdout.strip() == "[]", fresh.stderr


def test_fast_exit_flushes_runs_exit_handlers_and_waits_for_threads() -> None:
    """The console script ends without Python's finalisation (graspy.cli._exit), but as an
    ordinary exit would: exit handlers run, piped (fully buffered) output is complete, the
    status is kept, and a thread still running is waited for."""
    import subprocess
    import sys

    probe = (
        "import atexit, sys, threading, time\n"
        "from graspy.cli import _exit\n"
        "atexit.register(lambda: print('handler ran'))\n"
        "if sys.argv[1] == 'thread':\n"
        "    threading.Thread(target=lambda: (time.sleep(0.3), print('thread done'))).start()\n"
        "sys.stdout.write('x' * 100000 + '\\n')\n"
        "_exit(3)\n"
    )
    # Buffered as a user's pipe is (this machine sets PYTHONUNBUFFERED).
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    for mode, tail in (("plain", ["handler ran"]), ("thread", ["thread done", "handler ran"])):
        proc = subprocess.run([sys.executable, "-c", probe, mode], capture_output=True, text=True, timeout=60, env=env)
        lines = proc.stdout.splitlines()
        assert proc.returncode == 3, (mode, proc.stderr)
        assert lines[0] == "x" * 100000 and lines[1:] == tail, (mode, lines[1:])
