"""`graspy bench`: runs over object sets, parallel and serial alike, resumable, safe on bad meshes
and on Ctrl-C, the same on Ray and Dask as on the local thread pool, and comparisons of runs."""

from __future__ import annotations

import csv
import hashlib
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import graspy
import pytest
from conftest import OBJECTS, REPO
from graspy import benchrun
from graspy.benchrun import BenchSettings, compare, discover, records_equal, run_bench
from graspy.errors import InputError

#: Small and fast: four shipped objects, one of them (box_flat_b) with no feasible grasp.
NAMES = ("block.obj", "box_flat_b.obj", "cup.obj", "plate.obj")

#: Runs the command line with the bench group registered (whether or not app.py registers it).
CLI = (
    "import sys\n"
    "from graspy.cli.app import app\n"
    "from graspy.cli.bench_cmd import bench\n"
    "app.commands.setdefault('bench', bench)\n"
    "from graspy.cli import run\n"
    "if __name__ == '__main__':\n"
    "    sys.exit(run(sys.argv[1:]))\n"
)


def small_settings(**plan: Any) -> BenchSettings:
    s = BenchSettings()
    s.plan.samples = 200
    s.plan.top = 5
    for key, value in plan.items():
        setattr(s.plan, key, value)
    return s


def object_set(tmp_path: Path, names: tuple[str, ...] = NAMES) -> Path:
    folder = tmp_path / "set"
    folder.mkdir(exist_ok=True)
    for name in names:
        shutil.copy(OBJECTS / name, folder / name)
    return folder


def bench_cli(*args: str, cwd: Path | None = None, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, COLUMNS="160", NO_COLOR="1")
    return subprocess.run(
        [sys.executable, "-c", CLI, "bench", *args], capture_output=True, text=True, cwd=cwd or REPO, env=env, timeout=timeout
    )


@pytest.fixture(scope="module")
def shared_set(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return object_set(tmp_path_factory.mktemp("objects"))


@pytest.fixture(scope="module")
def serial_run(shared_set: Path, tmp_path_factory: pytest.TempPathFactory) -> benchrun.BenchResult:
    return run_bench(discover([shared_set]), tmp_path_factory.mktemp("serial") / "run", small_settings(), workers=1)


def assert_same_records(a: benchrun.BenchResult, b: benchrun.BenchResult) -> None:
    assert [r["name"] for r in a.records] == [r["name"] for r in b.records]
    for x, y in zip(a.records, b.records):
        assert benchrun.comparable(x) == benchrun.comparable(y), x["name"]
    assert records_equal(a.records, b.records)
    assert grasps_documents(a) == grasps_documents(b)


def grasps_documents(result: benchrun.BenchResult) -> list[Any]:
    out = []
    for r in result.records:
        if r["grasps_file"] is None:
            out.append(None)
            continue
        doc = json.loads((result.run_dir / r["grasps_file"]).read_text())
        doc["object"].pop("mesh")
        out.append(doc)
    return out


def test_two_workers_give_the_serial_records(serial_run: benchrun.BenchResult, shared_set: Path, tmp_path: Path) -> None:
    parallel = run_bench(discover([shared_set]), tmp_path / "run", small_settings(), workers=2)
    assert [r["name"] for r in serial_run.records] == list(NAMES)
    assert len(parallel.ran) == len(NAMES) and not parallel.skipped
    assert_same_records(serial_run, parallel)
    # records.jsonl and summary.csv are ordered by name whatever order the objects finished in.
    lines = (parallel.run_dir / "records.jsonl").read_text().splitlines()
    assert [json.loads(line)["name"] for line in lines] == list(NAMES)
    rows = list(csv.DictReader((parallel.run_dir / "summary.csv").read_text().splitlines()))
    assert [row["name"] for row in rows] == list(NAMES)
    assert rows[0]["status"] == "ok" and int(rows[0]["grasps"]) == 5


def test_a_record_is_what_plan_and_score_give(serial_run: benchrun.BenchResult) -> None:
    by_name = {r["name"]: r for r in serial_run.records}
    cup = by_name["cup.obj"]
    assert cup["schema"] == "graspy.bench.record" and cup["schema_version"] == 1
    assert cup["status"] == "ok" and cup["error"] is None
    assert cup["sha256"] == hashlib.sha256((OBJECTS / "cup.obj").read_bytes()).hexdigest()
    assert cup["key"] == f"{cup['sha256']}:{cup['settings_hash']}"
    assert cup["settings_hash"] == benchrun.settings_hash(cup["settings"])
    assert cup["seed"] == 0 and cup["settings"]["plan"]["samples"] == 200 and cup["hand"] == "generic"
    assert set(cup["timings"]) == {"load", "analyze", "plan", "score", "total"}
    assert cup["timings"]["total"] >= cup["timings"]["plan"] > 0
    # The planner's grasps with the run's seed: `graspy plan MESH -n 200 --top 5 --seed 0`.
    mesh = graspy.load_mesh(OBJECTS / "cup.obj")
    planned = graspy.plan(mesh, options=graspy.PlanOptions(samples=200, top=5, seed=0))
    document = graspy.grasps.read_grasps(serial_run.run_dir / cup["grasps_file"]).document
    assert [g["T_object_gripper"] for g in document["grasps"]] == [g["T_object_gripper"] for g in planned["grasps"]]
    epsilons = [g["scores"]["epsilon"] for g in planned["grasps"]]
    assert [g["scores"]["epsilon"] for g in document["grasps"]] == pytest.approx(epsilons, rel=1e-9, abs=1e-12)
    assert all("volume" in g["scores"] for g in document["grasps"])  # the score stage's addition
    assert cup["grasps"]["count"] == 5 and cup["grasps"]["candidates"] == planned["planning"]["stats"]["candidates"]
    assert cup["best_epsilon"] == pytest.approx(max(epsilons))
    assert cup["best"]["score"] == pytest.approx(planned["grasps"][0]["scores"]["score"])
    q = cup["scores"]["epsilon"]
    assert q["min"] <= q["q25"] <= q["median"] <= q["q75"] <= q["max"] == pytest.approx(max(epsilons))
    none = by_name["box_flat_b.obj"]
    assert none["status"] == "ok" and none["grasps"]["count"] == 0 and none["best"] is None
    assert [w["code"] for w in none["warnings"]] == ["no_feasible_grasp"]


def test_resume_skips_finished_objects(tmp_path: Path) -> None:
    folder = object_set(tmp_path)
    run_dir = tmp_path / "run"
    settings = small_settings()
    subset = [o for o in discover([folder]) if o.name in ("block.obj", "cup.obj")]
    first = run_bench(subset, run_dir, settings, workers=2)  # "interrupted" after two objects
    assert sorted(first.ran) == ["block.obj", "cup.obj"]
    stamps = {p.name: p.stat().st_mtime_ns for p in (run_dir / "records").iterdir()}
    stamps.update({"grasps/" + p.name: p.stat().st_mtime_ns for p in (run_dir / "grasps").iterdir()})
    full = run_bench(discover([folder]), run_dir, settings, workers=2)
    assert sorted(full.skipped) == ["block.obj", "cup.obj"]
    assert sorted(full.ran) == ["box_flat_b.obj", "plate.obj"]
    for name, stamp in stamps.items():
        path = run_dir / name if name.startswith("grasps/") else run_dir / "records" / name
        assert path.stat().st_mtime_ns == stamp, f"{name} was rewritten"
    assert [r["name"] for r in full.records] == list(NAMES)
    assert full.manifest["counts"] == {"objects": 4, "done": 4, "ran": 2, "skipped": 2, "failed": 0, "not_run": 0}
    # A changed mesh file changes its key: only that object runs again.
    (folder / "block.obj").write_text((OBJECTS / "box_c.obj").read_text())
    again = run_bench(discover([folder]), run_dir, settings, workers=2)
    assert again.ran == ["block.obj"]
    # Other settings change every key.
    seeded = run_bench(discover([folder]), run_dir, small_settings(top=3), workers=2)
    assert sorted(seeded.ran) == list(NAMES) and not seeded.skipped


def test_ctrl_c_keeps_finished_objects_and_exits_130(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-c", CLI, "bench", str(OBJECTS), "-o", str(run_dir), "-n", "3000", "-w", "1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=REPO,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if (run_dir / "records").is_dir() and len(list((run_dir / "records").glob("*.json"))) >= 3:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert out == ""
    assert "interrupted" in err and "run the same command again to resume" in err
    manifest = json.loads((run_dir / "run.json").read_text())
    done = sorted(p.stem for p in (run_dir / "records").glob("*.json"))
    assert manifest["status"] == "interrupted" and manifest["counts"]["done"] == len(done)
    assert 3 <= len(done) < 18
    kept = [json.loads(line) for line in (run_dir / "records.jsonl").read_text().splitlines()]
    assert [r["name"] for r in kept] == done and all(r["status"] == "ok" for r in kept)
    assert not list(run_dir.rglob("*.tmp")), "a half-written file was left behind"
    settings = BenchSettings()
    settings.plan.samples = 3000
    resumed = run_bench(discover([OBJECTS]), run_dir, settings, workers=2)
    assert sorted(resumed.skipped) == done
    assert len(resumed.ran) == 18 - len(done)


def test_a_corrupt_mesh_is_recorded_and_the_run_goes_on(tmp_path: Path) -> None:
    folder = object_set(tmp_path, ("cup.obj", "block.obj"))
    (folder / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    (folder / "empty.stl").write_bytes(b"")
    listing = tmp_path / "objects.txt"
    listing.write_text("# the set\nset/cup.obj\nset/broken.obj\n\nset/empty.stl\nset/missing.ply\nset/block.obj\n")
    result = bench_cli(str(listing), "-o", str(tmp_path / "run"), "-n", "200", "--top", "5", "--json")
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)
    records = {r["name"]: r for r in document["records"]}
    assert sorted(records) == ["set/block.obj", "set/broken.obj", "set/cup.obj", "set/empty.stl", "set/missing.ply"]
    for name in ("set/broken.obj", "set/empty.stl", "set/missing.ply"):
        r = records[name]
        assert r["status"] == "error" and r["error"]["stage"] == "load" and r["error"]["type"] == "MeshError", r["error"]
        assert r["grasps_file"] is None and r["grasps"] is None
    assert "not a valid OBJ file" in records["set/broken.obj"]["error"]["message"]
    assert "no such file" in records["set/missing.ply"]["error"]["message"]
    assert records["set/missing.ply"]["sha256"] is None
    assert records["set/cup.obj"]["status"] == records["set/block.obj"]["status"] == "ok"
    assert document["run"]["counts"]["failed"] == 3 and document["run"]["status"] == "complete"
    warnings = [line for line in result.stderr.splitlines() if line.startswith("graspy: warning: ")]
    assert len(warnings) == 3 and all(": load: " in line for line in warnings)
    rows = {row["name"]: row for row in csv.DictReader((tmp_path / "run" / "summary.csv").read_text().splitlines())}
    assert rows["set/broken.obj"]["status"] == "error" and rows["set/broken.obj"]["error"].startswith("load: ")
    # Failed objects are done too (same key), unless --retry-errors.
    again = run_bench(discover([listing]), tmp_path / "run", small_settings(), workers=2)
    assert again.ran == [] and sorted(again.failed) == ["set/broken.obj", "set/empty.stl", "set/missing.ply"]
    retried = run_bench(discover([listing]), tmp_path / "run", small_settings(), workers=2, retry_errors=True)
    assert sorted(retried.ran) == ["set/broken.obj", "set/empty.stl", "set/missing.ply"]


def test_compare_two_runs(serial_run: benchrun.BenchResult, shared_set: Path, tmp_path: Path) -> None:
    same = compare(serial_run.run_dir, serial_run.run_dir)
    assert same["overall"]["objects"]["matched"] == 4 and same["overall"]["settings"] == {}
    assert all(row["grasps"]["diff"] == 0 and row["best_epsilon"]["diff"] in (0, None) for row in same["objects"])
    assert same["overall"]["best_epsilon"]["equal"] == 3 and same["overall"]["time"]["ratio"] == pytest.approx(1.0)
    subset = [o for o in discover([shared_set]) if o.name != "plate.obj"]
    other = run_bench(subset, tmp_path / "run", small_settings(top=2), workers=2)
    c = compare(serial_run.run_dir, other.run_dir)
    assert c["overall"]["objects"] == {"a": 4, "b": 3, "matched": 3, "only_a": ["plate.obj"], "only_b": []}
    rows = {row["name"]: row for row in c["objects"]}
    assert rows["cup.obj"]["grasps"] == {"a": 5, "b": 2, "diff": -3}
    assert rows["cup.obj"]["best_epsilon"]["b"] <= rows["cup.obj"]["best_epsilon"]["a"]
    assert c["overall"]["grasps"] == {"a": 10, "b": 4, "diff": -6}
    assert c["overall"]["settings"] == {"plan.top": {"a": 5, "b": 2}}
    # The command line: a table on stdout, JSON with --json, a PNG with --png.
    table = bench_cli("compare", str(serial_run.run_dir), str(other.run_dir), "--png", str(tmp_path / "c.png"))
    assert table.returncode == 0, table.stderr
    assert "cup.obj" in table.stdout and "plan.top: 5 -> 2" in table.stdout and "only in A" in table.stdout
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    as_json = bench_cli("compare", str(serial_run.run_dir), str(other.run_dir / "records.jsonl"), "--json")
    assert json.loads(as_json.stdout)["overall"]["grasps"]["diff"] == -6


def test_run_file_and_command_line(tmp_path: Path) -> None:
    object_set(tmp_path, ("cup.obj", "block.obj"))
    run_file = tmp_path / "bench.toml"
    run_file.write_text(
        'objects = "set"\noutput = "out"\nhand = "panda"\nseed = 3\nworkers = 2\n[plan]\nsamples = 200\ntop = 4\n[score]\nvolume = false\n'
    )
    result = bench_cli("--run-file", str(run_file), "--top", "2", "--png")
    assert result.returncode == 0, result.stderr
    assert "cup.obj" in result.stdout and "panda" in result.stdout
    records = benchrun.load_records(tmp_path / "out")
    assert [r["name"] for r in records] == ["block.obj", "cup.obj"]
    s = records[0]["settings"]
    assert (s["hand"], s["seed"], s["plan"]["samples"], s["plan"]["top"], s["score"]["volume"]) == ("panda", 3, 200, 2, False)
    assert records[1]["grasps"]["count"] == 2
    assert "volume" not in records[1]["scores"]
    assert (tmp_path / "out" / "scores.png").is_file() and (tmp_path / "out" / "times.png").is_file()
    # `graspy bench run ...` is the same command.
    again = bench_cli("run", "--run-file", str(run_file), "--top", "2", "-q")
    assert again.returncode == 0 and "2 already done" in again.stdout and again.stderr == ""


@pytest.mark.parametrize(
    "args, message",
    [
        (["no/such/dir", "-o", "{tmp}/run"], "no/such/dir: no such file or directory"),
        (["{tmp}/empty", "-o", "{tmp}/run"], "no .obj, .stl or .ply file in this folder"),
        (["objects/*.nothing", "-o", "{tmp}/run"], "no .obj, .stl or .ply file matches"),
        (["objects"], "give the run directory"),
        (["--run-file", "{tmp}/missing.toml"], "missing.toml: cannot read run file: no such file"),
        (["--run-file", "{tmp}/bad_key.toml", "objects", "-o", "{tmp}/run"], "unknown key 'plan.sampels'"),
        (["--run-file", "{tmp}/bad_type.toml", "objects", "-o", "{tmp}/run"], "plan.samples must be an integer"),
        (["--run-file", "{tmp}/not_toml.toml", "objects", "-o", "{tmp}/run"], "not a valid TOML run file"),
        (["objects", "-o", "{tmp}/run", "--hand", "nohand"], "nohand: no such hand preset or file"),
        (["objects", "-o", "{tmp}/run", "-n", "0"], "at least 1"),
        (["compare", "{tmp}/run_a", "{tmp}/run_b"], "no such run directory"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    (tmp_path / "empty").mkdir()
    (tmp_path / "bad_key.toml").write_text("[plan]\nsampels = 3\n")
    (tmp_path / "bad_type.toml").write_text('[plan]\nsamples = "many"\n')
    (tmp_path / "not_toml.toml").write_text("hand = \n")
    result = bench_cli(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspy: error: ") and message in lines[0], result.stderr
    assert not (tmp_path / "run" / "records").exists() or not list((tmp_path / "run" / "records").iterdir())


def test_discover_folders_globs_and_list_files(tmp_path: Path) -> None:
    (tmp_path / "a" / "deep").mkdir(parents=True)
    (tmp_path / "b").mkdir()
    for path in ("a/cup.obj", "a/deep/cup.obj", "b/cup.obj", "a/notes.txt.bak"):
        shutil.copy(OBJECTS / "cup.obj", tmp_path / path)
    (tmp_path / "a" / ".hidden.obj").write_text("")
    names = [o.name for o in discover([tmp_path / "a"])]
    assert names == ["cup.obj", "deep/cup.obj"]
    assert [o.name for o in discover([str(tmp_path / "a" / "**" / "*.obj")])] == ["cup.obj", "deep/cup.obj"]
    # The same relative name from two inputs: both are named by their whole path.
    both = discover([tmp_path / "a", tmp_path / "b"])
    assert len(both) == 3 and len({o.name for o in both}) == 3 and len({o.stem for o in both}) == 3
    listing = tmp_path / "list.txt"
    listing.write_text("# comment\na/cup.obj\n\nb/*.obj\n")
    assert [o.name for o in discover([listing])] == ["a/cup.obj", "b/cup.obj"]
    assert benchrun.file_stem("deep/cup.obj") == "deep__cup.obj"
    assert benchrun.file_stem("../x y.obj").startswith("__x_y.obj-")
    with pytest.raises(InputError, match="no such file or directory"):
        discover([tmp_path / "nothing"])


def _has(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


@pytest.mark.skipif(not _has("dask.distributed"), reason="dask[distributed] is not installed (pip install 'dask[distributed]')")
@pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::ResourceWarning", "ignore::UserWarning")
def test_dask_local_cluster_gives_the_local_records(serial_run: benchrun.BenchResult, shared_set: Path, tmp_path: Path) -> None:
    result = run_bench(discover([shared_set]), tmp_path / "run", small_settings(), workers=2, executor="dask")
    assert result.manifest["executor"] == "dask" and len(result.ran) == len(NAMES)
    assert_same_records(serial_run, result)
    # The two worker processes ran the objects, not this one.
    assert {r["worker"]["pid"] for r in result.records} - {os.getpid()} == {r["worker"]["pid"] for r in result.records}


@pytest.mark.skipif(not _has("ray"), reason="ray is not installed (pip install ray)")
@pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::ResourceWarning", "ignore::UserWarning", "ignore::FutureWarning")
def test_ray_local_cluster_gives_the_local_records(serial_run: benchrun.BenchResult, shared_set: Path, tmp_path: Path) -> None:
    result = run_bench(discover([shared_set]), tmp_path / "run", small_settings(), workers=2, executor="ray")
    assert result.manifest["executor"] == "ray" and len(result.ran) == len(NAMES)
    assert_same_records(serial_run, result)
    assert os.getpid() not in {r["worker"]["pid"] for r in result.records}


def test_a_missing_executor_package_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    objects = discover([OBJECTS / "cup.obj"])
    with pytest.raises(InputError, match=r"--executor ray needs Ray: pip install ray"):
        run_bench(objects, tmp_path / "run", small_settings(), executor="ray")
    with pytest.raises(InputError, match=r"pip install 'dask\[distributed\]'"):
        run_bench(objects, tmp_path / "run", small_settings(), executor="dask")
    assert not (tmp_path / "run").exists()


# -- the simulate stage ---------------------------------------------------------------------------

#: Small and fast to simulate: a box (its own hull), the cup (CoACD, cached once per module) and
#: an object without a feasible grasp.
SIM_NAMES = ("block.obj", "box_flat_b.obj", "cup.obj")


def sim_settings(**protocol: Any) -> BenchSettings:
    s = small_settings(top=3)
    s.hand = "panda"
    s.simulate = dict(protocol)
    return s


@pytest.fixture(scope="module")
def sim_cache(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """Decompositions go to a fresh cache (inherited by Dask's and Ray's worker processes)."""
    pytest.importorskip("mujoco")
    mp = pytest.MonkeyPatch()
    mp.setenv("GRASPY_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def sim_set(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return object_set(tmp_path_factory.mktemp("sim_objects"), SIM_NAMES)


@pytest.fixture(scope="module")
def sim_serial(sim_cache: Any, sim_set: Path, tmp_path_factory: pytest.TempPathFactory) -> benchrun.BenchResult:
    return run_bench(discover([sim_set]), tmp_path_factory.mktemp("sim_serial") / "run", sim_settings(), workers=1)


def test_simulate_stage_records_held_counts_and_reasons(sim_serial: benchrun.BenchResult) -> None:
    by_name = {r["name"]: r for r in sim_serial.records}
    for name in ("block.obj", "cup.obj"):
        r = by_name[name]
        assert r["status"] == "ok", r["error"]
        sim = r["simulation"]
        assert sim["simulated"] == r["grasps"]["count"] == 3
        assert sum(sim["reasons"].values()) == sim["simulated"] - sim["held"]
        assert set(sim["reasons"]) == {"open_collision", "no_contact", "slipped", "dropped"}
        assert sim["held_share"] == pytest.approx(sim["held"] / 3)
        assert r["timings"]["simulate"] > 0 and r["settings"]["simulate"]["mujoco_version"]
        # the grasps file carries every grasp's sim record and the simulation block: the counts' source
        document = json.loads((sim_serial.run_dir / r["grasps_file"]).read_text())
        held = [g["sim"]["held"] for g in document["grasps"]]
        assert len(held) == 3 and sum(held) == sim["held"] == document["simulation"]["held"]
        assert document["simulation"]["protocol"]["lift_height"] == 0.1 and document["simulation"]["mu"] == 0.5
        # and they are what graspy simulate gives for the planned grasps
        mesh = graspy.load_mesh(OBJECTS / name)
        planned = graspy.plan(mesh, hand="panda", options=graspy.PlanOptions(samples=200, top=3, seed=0))
        from graspy.simulate import simulate

        assert [g["sim"] for g in document["grasps"]] == simulate(planned["grasps"], mesh, "panda")
    assert by_name["block.obj"]["simulation"]["collision"] == {"method": "convex_hull", "parts": 1}
    assert by_name["cup.obj"]["simulation"]["collision"]["method"] == "coacd"
    # no feasible grasp: nothing simulated, nothing decomposed
    assert by_name["box_flat_b.obj"]["simulation"] == {
        "simulated": 0,
        "held": 0,
        "held_share": None,
        "reasons": {"open_collision": 0, "no_contact": 0, "slipped": 0, "dropped": 0},
        "collision": None,
    }
    rows = {row["name"]: row for row in csv.DictReader((sim_serial.run_dir / "summary.csv").read_text().splitlines())}
    assert rows["cup.obj"]["simulated"] == "3" and int(rows["cup.obj"]["held"]) == by_name["cup.obj"]["simulation"]["held"]
    assert float(rows["cup.obj"]["time_simulate"]) > 0


def test_simulate_stage_two_workers_and_resume(sim_serial: benchrun.BenchResult, sim_set: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    parallel = run_bench(discover([sim_set]), run_dir, sim_settings(), workers=2)
    assert_same_records(sim_serial, parallel)
    again = run_bench(discover([sim_set]), run_dir, sim_settings(), workers=2)
    assert again.ran == [] and sorted(again.skipped) == list(SIM_NAMES)
    # a protocol option is part of the key: every object runs again, with it
    lower = run_bench(discover([sim_set]), run_dir, sim_settings(lift_height=0.05), workers=2)
    assert sorted(lower.ran) == list(SIM_NAMES)
    cup = next(r for r in lower.records if r["name"] == "cup.obj")
    assert cup["settings"]["simulate"]["lift_height"] == 0.05
    # and a run without the stage is another run (its key is what it was before the stage existed)
    plain = run_bench(discover([sim_set]), run_dir, small_settings(top=3), workers=2)
    assert sorted(plain.ran) == list(SIM_NAMES) and all(r["simulation"] is None for r in plain.records)
    assert "simulate" not in plain.records[0]["settings"]


@pytest.mark.skipif(not _has("dask.distributed"), reason="dask[distributed] is not installed (pip install 'dask[distributed]')")
@pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::ResourceWarning", "ignore::UserWarning")
def test_simulate_stage_on_dask_gives_the_local_records(sim_serial: benchrun.BenchResult, sim_set: Path, tmp_path: Path) -> None:
    result = run_bench(discover([sim_set]), tmp_path / "run", sim_settings(), workers=2, executor="dask")
    assert_same_records(sim_serial, result)


@pytest.mark.skipif(not _has("ray"), reason="ray is not installed (pip install ray)")
def test_simulate_stage_on_ray_gives_the_local_records(sim_serial: benchrun.BenchResult, sim_set: Path, tmp_path: Path) -> None:
    # From the command line, in a fresh process: this one has loaded coacd (the serial run
    # decomposed the cup here), and Ray's start-up aborts in a process that has (run_bench
    # refuses, below).
    done = bench_cli(
        str(sim_set),
        "-o",
        str(tmp_path / "run"),
        "--hand",
        "panda",
        "-n",
        "200",
        "--top",
        "3",
        "--simulate",
        "--executor",
        "ray",
        "-w",
        "2",
        "--json",
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["run"]["executor"] == "ray"
    assert [benchrun.comparable(r) for r in result["records"]] == [benchrun.comparable(r) for r in sim_serial.records]
    for r, serial in zip(result["records"], sim_serial.records):
        if r["grasps_file"] is not None:
            a = json.loads((tmp_path / "run" / r["grasps_file"]).read_text())
            b = json.loads((sim_serial.run_dir / serial["grasps_file"]).read_text())
            assert [g["sim"] for g in a["grasps"]] == [g["sim"] for g in b["grasps"]]
    if "coacd" in sys.modules:
        with pytest.raises(InputError, match="coacd is loaded in this process"):
            run_bench(discover([sim_set]), tmp_path / "again", sim_settings(), workers=2, executor="ray")


def test_simulate_stage_from_the_command_line(sim_cache: Any, tmp_path: Path) -> None:
    object_set(tmp_path, ("block.obj",))
    done = bench_cli(
        str(tmp_path / "set"),
        "-o",
        str(tmp_path / "a"),
        "--hand",
        "panda",
        "-n",
        "200",
        "--top",
        "2",
        "--simulate",
        "--grip-force",
        "30",
        "--json",
    )
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)["records"][0]
    assert record["simulation"]["simulated"] == 2 and record["settings"]["simulate"]["grip_force"] == 30.0
    run_file = tmp_path / "sim.toml"
    run_file.write_text(
        'objects = "set"\noutput = "b"\nhand = "panda"\n[plan]\nsamples = 200\ntop = 2\n[simulate]\nlift_height = 0.05\nsolref = [0.004, 1]\n'
    )
    table = bench_cli("--run-file", str(run_file))
    assert table.returncode == 0, table.stderr
    assert "held" in table.stdout and "2/2" in table.stdout
    s = benchrun.load_records(tmp_path / "b")[0]["settings"]["simulate"]
    assert s["lift_height"] == 0.05 and s["solref"] == [0.004, 1.0]
    off = tmp_path / "off.toml"
    off.write_text(run_file.read_text().replace('output = "b"', 'output = "c"').replace("[simulate]\n", "[simulate]\nenabled = false\n"))
    assert bench_cli("--run-file", str(off), "-q").returncode == 0
    assert benchrun.load_records(tmp_path / "c")[0]["simulation"] is None


@pytest.mark.parametrize(
    "args, message",
    [
        (["--grip-force", "30"], "--grip-force is an option of the simulate stage: add --simulate"),
        (["--simulate", "--lift-height", "-1"], "--lift-height must be zero or positive"),
        (["--simulate", "--solref", "0.004"], "--solref must be 2 numbers"),
    ],
)
def test_simulate_stage_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    result = bench_cli(str(OBJECTS / "block.obj"), "-o", str(tmp_path / "run"), *args)
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspy: error: ") and message in lines[0], result.stderr


def test_simulate_stage_without_the_extra_stops_before_any_work(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(InputError, match=r"graspy simulate needs the sim extra: pip install 'graspy\[sim\]'"):
        run_bench(discover([OBJECTS / "block.obj"]), tmp_path / "run", sim_settings())
    assert not (tmp_path / "run").exists()
