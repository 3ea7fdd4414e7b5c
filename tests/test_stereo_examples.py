"""Issue 22 item 5: the examples of ``graspy detect --help``, ``graspy render --help`` and
docs/stereo.md run as written, at default settings, in a scratch directory (``objects/`` linked
to the shipped objects); the scene they render is found within 1 cm, and every command exits 0.
The README names the commands without an example of its own."""

from __future__ import annotations

import json
import shlex
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import OBJECTS, REPO, run_cli


def help_examples(command: str) -> list[str]:
    import graspy.cli.stereo_cmd as commands

    text = getattr(commands, command).help or ""
    lines = text.split("Examples:", 1)[1].splitlines()
    return [line.strip() for line in lines if line.strip().startswith("graspy ")]


def doc_examples() -> list[str]:
    text = (REPO / "docs" / "stereo.md").read_text()
    block = text.split("```console", 1)[1].split("```", 1)[0]
    commands, current = [], ""
    for line in block.splitlines():
        line = line.strip()
        if line.startswith("$ "):
            current = line[2:]
        elif current:
            current += " " + line
        else:
            continue
        if current.endswith("\\"):
            current = current[:-1].rstrip()
            continue
        commands.append(current.split("  #", 1)[0].strip())
        current = ""
    return commands


def run_example(command: str, cwd: Path) -> None:
    words = shlex.split(command)
    assert words[0] == "graspy", command
    out = None
    if ">" in words:
        k = words.index(">")
        words, out = words[:k], words[k + 1]
    r = run_cli(*words[1:], cwd=cwd)
    assert r.code == 0, (command, r.stdout[-2000:], r.stderr)
    if out is not None:
        (cwd / out).write_text(r.stdout)


def check_found(cwd: Path, detections: Path) -> None:
    truth = np.asarray(json.loads((cwd / "scene" / "truth.json").read_text())["T_world_object"])
    best = json.loads(detections.read_text())["detections"][0]
    assert np.linalg.norm(np.asarray(best["position"]) - truth[:3, 3]) < 0.01, best


@pytest.fixture
def scratch(tmp_path: Path) -> Path:
    (tmp_path / "objects").symlink_to(OBJECTS, target_is_directory=True)
    return tmp_path


def test_the_detect_help_examples_work(scratch: Path) -> None:
    examples = help_examples("detect")
    assert len(examples) == 3 and examples[0].startswith("graspy render")
    run_example(examples[0], scratch)
    run_example(examples[1] + " -o det.json", scratch)
    check_found(scratch, scratch / "det.json")
    # The tracking example's placeholder files: this scene's, starting from the found pose.
    for name, source in (("c.json", "scene/calib.json"), ("l.png", "scene/left.png"), ("r.png", "scene/right.png")):
        shutil.copy(scratch / source, scratch / name)
    (scratch / "pose.json").write_text(json.dumps(json.loads((scratch / "det.json").read_text())["detections"][0]["T_world_object"]))
    run_example(examples[2], scratch)


def test_the_render_help_examples_work(scratch: Path) -> None:
    examples = help_examples("render")
    run_example(examples[0], scratch)
    # The second names a calibration and a pose file of the user's: this scene's.
    shutil.copy(scratch / "scene" / "calib.json", scratch / "calib.json")
    (scratch / "pose.json").write_text(json.dumps(np.eye(4).tolist()))
    run_example(examples[1], scratch)


def test_the_stereo_doc_examples_work(scratch: Path) -> None:
    examples = doc_examples()
    assert len(examples) >= 3 and any("detect" in e for e in examples)
    for command in examples:
        run_example(command, scratch)
    check_found(scratch, scratch / "det.json")
    assert (scratch / "found.png").stat().st_size > 1000
