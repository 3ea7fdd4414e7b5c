"""Ctrl-C inside the core: each long command, sent SIGINT while it computes, exits with status
130 within half a second and leaves no output file (and no temporary file) behind.

Each command is given work that would take it many seconds (tens to hundreds without the core's
cancellation checks, docs/reliability-table.md "Interrupts"), is left running until it is well
inside the core, and is then interrupted. The latency is measured from the signal to the
process's exit.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = ROOT / "objects"

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGINT") or sys.platform == "win32", reason="needs POSIX SIGINT")

#: The brief's bound. Every loop of the core checks for cancellation at least every few
#: milliseconds, so the margin left is for a loaded 2-core machine's scheduling.
LIMIT = 0.5


def interrupt(args: list[str], cwd: Path, *, after: float = 2.0) -> tuple[float, str]:
    """Runs `graspy ARGS` in `cwd`, sends SIGINT after `after` seconds and returns (seconds from
    the signal to the exit, stderr); asserts it was still running then and exited with 130."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "graspy", *args], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env
    )
    try:
        time.sleep(after)
        assert proc.poll() is None, f"graspy {' '.join(args)} ended before the signal: give it more work"
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        latency = time.monotonic() - sent
        stderr = proc.stderr.read() if proc.stderr is not None else ""
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if proc.stderr is not None:
            proc.stderr.close()
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr, stderr
    return latency, stderr


def leftovers(directory: Path, inputs: set[str]) -> list[str]:
    """Files in `directory` (recursively) that are not inputs: outputs or temporary files."""
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*") if p.is_file() and p.name not in inputs)


def check(latency: float, stderr: str) -> None:
    sys.stderr.write(f"interrupt latency {latency:.3f} s\n")
    assert latency <= LIMIT, f"exited {latency:.3f} s after SIGINT (limit {LIMIT} s): {stderr}"


def test_plan(tmp_path: Path) -> None:
    # A million surface samples: ~30 s of closing candidates on the 2-core machine.
    latency, stderr = interrupt(["plan", str(OBJECTS / "cup.obj"), "-n", "1000000", "--json", "-o", "out.json"], tmp_path, after=3.0)
    check(latency, stderr)
    assert leftovers(tmp_path, set()) == []


def random_grasps(n: int) -> list[dict[str, list[list[float]]]]:
    """Three contacts each on random faces of a 5 cm cube, inward normals."""
    rng = np.random.default_rng(0)
    grasps = []
    for _ in range(n):
        points, normals = [], []
        for _ in range(3):
            axis, side = int(rng.integers(3)), float(rng.choice([-1.0, 1.0]))
            p = rng.uniform(-0.025, 0.025, 3)
            p[axis] = 0.025 * side
            normal = [0.0, 0.0, 0.0]
            normal[axis] = -side
            points.append(p.tolist())
            normals.append(normal)
        grasps.append({"contacts": points, "normals": normals})
    return grasps


def test_score(tmp_path: Path) -> None:
    # 128 pyramid edges: each grasp's 6-D hulls take tens of milliseconds, minutes in all.
    (tmp_path / "grasps.json").write_text(json.dumps({"grasps": random_grasps(4000)}))
    latency, stderr = interrupt(
        [
            "score",
            "grasps.json",
            "--object",
            str(OBJECTS / "block.obj"),
            "--cone-edges",
            "128",
            "--metrics",
            "all",
            "--json",
            "-o",
            "out.json",
        ],
        tmp_path,
        after=3.0,
    )
    check(latency, stderr)
    assert leftovers(tmp_path, {"grasps.json"}) == []


def test_cops_map(tmp_path: Path) -> None:
    # An 18,000 x 18,000 map: about 5 s and 2.6 GB in all (22,000 took 7 s and 3.8 GB).
    args = ["cops", str(OBJECTS / "cops_ellipse.obj"), "--points", "18000", "--json", "-o", "out.json"]
    latency, stderr = interrupt(args, tmp_path, after=2.0)
    check(latency, stderr)
    assert leftovers(tmp_path, set()) == []


def test_stereo_search(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "graspy", "render", str(OBJECTS / "cup.obj"), "--pose", "0.02,0,0", "-o", "scene"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
    )
    inputs = {p.name for p in (tmp_path / "scene").iterdir()}
    args = ["detect", str(OBJECTS / "cup.obj"), "--calib", "scene/calib.json", "--left", "scene/left.png", "--right", "scene/right.png"]
    # A wide cone of tilts and many yaws: a search of minutes.
    latency, stderr = interrupt([*args, "--tilt", "60", "--yaw-steps", "72", "--json", "-o", "out.json"], tmp_path)
    check(latency, stderr)
    assert leftovers(tmp_path, inputs) == []


def test_reachability_map(tmp_path: Path) -> None:
    # Two billion joint configurations: minutes.
    latency, stderr = interrupt(["reach", "build", "--arm", "ur5", "--samples", "2000000000", "-o", "map.npz"], tmp_path)
    check(latency, stderr)
    assert leftovers(tmp_path, set()) == []


def test_bench(tmp_path: Path) -> None:
    # Three objects planned at a million samples each, two at a time: a minute and more.
    objects = [str(OBJECTS / name) for name in ("cup.obj", "bottle.obj", "plate.obj")]
    latency, stderr = interrupt(["bench", *objects, "-n", "1000000", "--workers", "2", "-o", "run"], tmp_path, after=3.0)
    check(latency, stderr)
    # The run directory stays, resumable and marked interrupted; no object was finished, so none
    # has a result, and no temporary file is left.
    manifest = json.loads((tmp_path / "run" / "run.json").read_text())
    assert manifest["status"] == "interrupted" and manifest["counts"]["done"] == 0
    assert not [p for p in (tmp_path / "run").rglob("*.tmp")]
