"""graspy score FILE.jsonl --jsonl in batches: the streamed lines equal the whole file's, errors
name the line and grasp in the whole file, and an interrupted or failed run leaves no output
file. (That memory stays flat is shown by benches/bench_score.py, not asserted here.)"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import OBJECTS, run_cli
from graspy.io import atomic_writer
from test_score_metrics import random_document

BLOCK = OBJECTS / "block.obj"


def jsonl(tmp_path: Path, grasps: list[dict], name: str = "grasps.jsonl") -> Path:
    path = tmp_path / name
    path.write_text("".join(json.dumps(g) + "\n" for g in grasps))
    return path


def mixed_grasps() -> list[dict]:
    """Contacts with and without normals, then poses: the first batches have no pose, so the
    scoring block's torsion (the default hand's once a grasp has a pose) is the whole file's."""
    grasps = random_document(n=14, seed=9)["grasps"]
    contacts, poses = grasps[:-2], grasps[-2:]
    for g in contacts[::3]:
        del g["normals"]
    contacts[4]["id"] = "kept"
    contacts[5]["extra"] = {"nested": [1, 2, 3]}
    return contacts + poses


@pytest.mark.parametrize("extra", [[], ["--hand", "panda"], ["--metrics", "all"]])
def test_streamed_lines_equal_the_whole_files(tmp_path: Path, extra: list[str]) -> None:
    path = jsonl(tmp_path, mixed_grasps())
    whole = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl", *extra)
    assert whole.code == 0, whole.stderr
    for batch in ("1", "4", "5"):
        streamed = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl", "--batch", batch, *extra)
        assert streamed.code == 0, streamed.stderr
        assert streamed.stdout == whole.stdout
        assert streamed.stderr == whole.stderr
    # Standard input, and the atomic output file.
    piped = run_cli("score", "-", "--object", str(BLOCK), "--jsonl", "--batch", "4", *extra, stdin=path.read_text())
    assert piped.code == 0 and piped.stdout == whole.stdout
    out = tmp_path / "out.jsonl"
    written = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl", "--batch", "3", "-o", str(out), *extra)
    assert written.code == 0 and out.read_text() == whole.stdout
    lines = [json.loads(line) for line in whole.stdout.splitlines()]
    assert lines[4]["id"] == "kept" and lines[5]["extra"] == {"nested": [1, 2, 3]}


def test_blank_lines_and_a_later_bad_line(tmp_path: Path) -> None:
    grasps = mixed_grasps()
    text = "".join(json.dumps(g) + "\n" + ("\n" if i == 2 else "") for i, g in enumerate(grasps))
    path = tmp_path / "blank.jsonl"
    path.write_text(text)
    whole = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl")
    streamed = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl", "--batch", "2")
    assert whole.code == streamed.code == 0 and streamed.stdout == whole.stdout
    # A broken line 10 (grasps[8], after the blank line 4) and a bad grasp there.
    lines = text.splitlines(keepends=True)
    for broken, expected in (("{oops\n", "line 10: not valid JSON"), ('{"contacts": [[0, 0]]}\n', "grasps[8].contacts[0]")):
        bad = tmp_path / "bad.jsonl"
        bad.write_text("".join(lines[:9]) + broken + "".join(lines[10:]))
        out = tmp_path / "out.jsonl"
        result = run_cli("score", str(bad), "--object", str(BLOCK), "--jsonl", "--batch", "3", "-o", str(out))
        assert result.code == 2 and not out.exists()
        assert result.stderr.count("\n") == 1 and expected in result.stderr, result.stderr
        # Read whole, the same file names the same place.
        assert expected in run_cli("score", str(bad), "--object", str(BLOCK), "--jsonl").stderr


def test_the_min_epsilon_check_and_the_two_contact_note_see_every_batch(tmp_path: Path) -> None:
    pinch = {"contacts": [[0.025, 0.0, 0.02], [-0.025, 0.0, 0.02]]}
    path = jsonl(tmp_path, [pinch] * 7)
    whole = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl", "--min-epsilon", "0.01")
    streamed = run_cli("score", str(path), "--object", str(BLOCK), "--jsonl", "--min-epsilon", "0.01", "--batch", "2")
    assert whole.code == streamed.code == 1
    assert streamed.stdout == whole.stdout and streamed.stderr == whole.stderr
    assert "two hard point contacts" in streamed.stderr and "no grasp reaches epsilon 0.01" in streamed.stderr


def test_an_interrupted_writer_leaves_no_file(tmp_path: Path) -> None:
    out = tmp_path / "out.jsonl"
    with pytest.raises(KeyboardInterrupt):
        with atomic_writer(out) as handle:
            handle.write(b"first batch\n")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_within_a_batch_exits_130_without_an_output_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from graspy import score
    from graspy.cli import run

    path = jsonl(tmp_path, mixed_grasps())
    real = score.GraspScorer.score
    calls = []

    def interrupted(self: score.GraspScorer, batch: list[dict]) -> list[dict]:
        calls.append(len(batch))
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(self, batch)

    monkeypatch.setattr(score.GraspScorer, "score", interrupted)
    out = tmp_path / "out.jsonl"
    code = run(["score", str(path), "--object", str(BLOCK), "--jsonl", "--batch", "4", "-o", str(out), "-q"])
    assert code == 130 and calls == [4, 4]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grasps.jsonl"]
