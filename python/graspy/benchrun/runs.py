"""A run: :func:`run_bench` over an object set, with its run directory (:class:`RunDir`), the
resume (objects whose record has the same key are skipped), the tables written at the end, and
what Ctrl-C leaves behind."""

from __future__ import annotations

import csv
import io
import json
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from graspy import __version__
from graspy.benchrun.executors import Note, _import_optional, _run_dask, _run_local, _run_ray, _sigint_deferred
from graspy.benchrun.objects import BenchObject, discover, file_sha256, file_stem
from graspy.benchrun.records import RECORD_SCHEMA, SCHEMA_VERSION, ObjectResult, ObjectTask
from graspy.benchrun.settings import EXECUTORS, BenchSettings, resolve_settings, settings_hash
from graspy.errors import InputError
from graspy.io import dumps, write_atomic

RUN_SCHEMA = "graspy.bench.run"

#: Columns of ``summary.csv``.
SUMMARY_COLUMNS = (
    "name",
    "status",
    "grasps",
    "force_closure",
    "best_score",
    "best_p_hold",
    "best_epsilon",
    "epsilon_median",
    "epsilon_q25",
    "epsilon_q75",
    "best_strategy",
    "shape_class",
    "strategy",
    "candidates",
    "feasible",
    "simulated",
    "held",
    "time_load",
    "time_analyze",
    "time_plan",
    "time_score",
    "time_simulate",
    "time_total",
    "warnings",
    "error",
    "path",
    "sha256",
)


class RunDir:
    """A run directory's layout (docs/bench.md)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.records = self.path / "records"
        self.grasps = self.path / "grasps"
        self.manifest = self.path / "run.json"
        self.records_jsonl = self.path / "records.jsonl"
        self.summary_csv = self.path / "summary.csv"

    def create(self) -> None:
        if self.path.exists() and not self.path.is_dir():
            raise InputError(f"{self.path}: the run directory is a file")
        try:
            self.records.mkdir(parents=True, exist_ok=True)
            self.grasps.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot create the run directory: {exc.strerror}") from None

    def record_path(self, name: str) -> Path:
        return self.records / f"{file_stem(name)}.json"

    def read_record(self, name: str) -> dict[str, Any] | None:
        try:
            data = json.loads(self.record_path(name).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return data if isinstance(data, dict) and data.get("schema") == RECORD_SCHEMA else None

    def write_result(self, result: ObjectResult) -> None:
        """The grasps document, then the record (the record's presence says the object is done)."""
        name = result.record["name"]
        if result.grasps is not None:
            write_atomic(self.grasps / f"{file_stem(name)}.json", dumps(result.grasps, indent=None) + "\n")
        write_atomic(self.record_path(name), dumps(result.record) + "\n")

    def write_manifest(self, manifest: dict[str, Any]) -> None:
        write_atomic(self.manifest, dumps(manifest) + "\n")

    def write_tables(self, records: Sequence[dict[str, Any]]) -> None:
        ordered = sorted(records, key=lambda r: r["name"])
        write_atomic(self.records_jsonl, "".join(dumps(r, indent=None) + "\n" for r in ordered))
        write_atomic(self.summary_csv, summary_csv(ordered))


def summary_row(record: dict[str, Any]) -> dict[str, Any]:
    """One ``summary.csv`` row of a record."""
    t = record.get("timings") or {}
    g = record.get("grasps") or {}
    best = record.get("best") or {}
    eps = (record.get("scores") or {}).get("epsilon") or {}
    analysis = record.get("analysis") or {}
    sim = record.get("simulation") or {}
    error = record.get("error")
    return {
        "name": record["name"],
        "status": record["status"],
        "grasps": g.get("count"),
        "force_closure": g.get("force_closure"),
        "best_score": best.get("score"),
        "best_p_hold": best.get("p_hold"),
        "best_epsilon": record.get("best_epsilon"),
        "epsilon_median": eps.get("median"),
        "epsilon_q25": eps.get("q25"),
        "epsilon_q75": eps.get("q75"),
        "best_strategy": best.get("strategy"),
        "shape_class": analysis.get("shape_class"),
        "strategy": analysis.get("strategy"),
        "candidates": g.get("candidates"),
        "feasible": g.get("feasible"),
        "simulated": sim.get("simulated"),
        "held": sim.get("held"),
        "time_load": t.get("load"),
        "time_analyze": t.get("analyze"),
        "time_plan": t.get("plan"),
        "time_score": t.get("score"),
        "time_simulate": t.get("simulate"),
        "time_total": t.get("total"),
        "warnings": ";".join(w["code"] for w in record.get("warnings") or []),
        "error": f"{error['stage']}: {error['message']}" if error else None,
        "path": record.get("path"),
        "sha256": record.get("sha256"),
    }


def summary_csv(records: Sequence[dict[str, Any]]) -> str:
    """``summary.csv``'s text: a header and one row per record, in the order given."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for record in records:
        row = summary_row(record)
        writer.writerow({k: ("" if v is None else (repr(v) if isinstance(v, float) else v)) for k, v in row.items()})
    return buffer.getvalue()


@dataclass
class BenchResult:
    """What :func:`run_bench` did."""

    run_dir: Path
    #: Every object's record (run now or kept from before), ordered by name.
    records: list[dict[str, Any]]
    #: Names of the objects run now, in the order they finished.
    ran: list[str]
    #: Names of the objects skipped because their record had the same key.
    skipped: list[str]
    #: Names of the objects whose record is an error (run now or before).
    failed: list[str]
    interrupted: bool
    #: Seconds from the start of the call; ``startup`` of it went to starting the executor.
    wall_time: float
    startup_time: float
    manifest: dict[str, Any]


class BenchInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped :func:`run_bench`; every finished object is written. ``result`` is the run
    so far (its tables and manifest are written too)."""

    def __init__(self, result: BenchResult) -> None:
        super().__init__("interrupted")
        self.result = result


Progress = Callable[[int, int, "dict[str, Any] | None"], None]


def run_bench(
    objects: Sequence[BenchObject] | Sequence[str | os.PathLike[str]],
    run_dir: str | os.PathLike[str],
    settings: BenchSettings | None = None,
    *,
    workers: int | None = None,
    executor: str = "local",
    address: str | None = None,
    retry_errors: bool = False,
    progress: Progress | None = None,
    note: Note | None = None,
    inputs: Sequence[str] | None = None,
) -> BenchResult:
    """Runs :func:`run_object` over `objects` (BenchObjects, or sources for :func:`discover`),
    writing each result under `run_dir` as it finishes, and the run's tables at the end.

    Objects whose record in `run_dir` has the same key (file hash and settings hash) are skipped
    (failed ones too, unless `retry_errors`). `workers`: threads (``local``, default: the CPU
    count) or worker processes of a local Ray or Dask cluster; `address` joins an existing
    cluster instead. `progress(done, total, record)` is called with ``record`` None once before
    the first object and then as each finishes (total counts the objects to run, not the
    skipped ones); `note(text)` receives remarks (an interruption, a cancellation).

    Raises
    ------
    InputError : bad settings, an unknown executor, or a missing optional package (with the
        install command).
    BenchInterrupted : Ctrl-C (a KeyboardInterrupt); its ``result`` is the run so far.
    """
    start = time.perf_counter()
    started_at = datetime.now(timezone.utc).isoformat(timespec="seconds")
    settings = settings or BenchSettings()
    if executor not in EXECUTORS:
        raise InputError(f"unknown executor '{executor}' (local, ray or dask)")
    workers = int(workers or os.cpu_count() or 1)
    if workers < 1:
        raise InputError("--workers must be at least 1")
    if executor != "local":
        # Fail before any work when the package is missing.
        module, hint = (
            ("ray", "Ray: pip install ray")
            if executor == "ray"
            else ("dask.distributed", "Dask's distributed scheduler: pip install 'dask[distributed]'")
        )
        _import_optional(module, executor, hint)
    if objects and not isinstance(objects[0], BenchObject):
        objects = discover([os.fspath(o) for o in objects])  # type: ignore[arg-type]
    bench_objects: list[BenchObject] = list(objects)  # type: ignore[arg-type]
    if not bench_objects:
        raise InputError("no objects to run")
    resolved = resolve_settings(settings)
    digest = settings_hash(resolved)
    layout = RunDir(run_dir)
    layout.create()
    say: Note = note or (lambda text: None)

    with ThreadPoolExecutor(max_workers=min(8, workers)) as hashers:
        hashes = list(hashers.map(lambda o: file_sha256(o.path), bench_objects))
    tasks: list[ObjectTask] = []
    kept: dict[str, dict[str, Any]] = {}
    skipped: list[str] = []
    for obj, sha in zip(bench_objects, hashes):
        task = ObjectTask(name=obj.name, path=obj.path, file=os.path.abspath(obj.path), sha256=sha, settings=resolved, settings_hash=digest)
        old = layout.read_record(obj.name)
        if old is not None and old.get("key") == task.key:
            done_ok = old.get("status") == "ok" and (layout.path / str(old.get("grasps_file"))).is_file()
            if done_ok or (old.get("status") == "error" and not retry_errors):
                kept[obj.name] = old
                skipped.append(obj.name)
                continue
        tasks.append(task)

    manifest: dict[str, Any] = {
        "schema": RUN_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "graspy_version": __version__,
        "status": "running",
        "started": started_at,
        "finished": None,
        "inputs": list(inputs) if inputs is not None else None,
        "executor": executor,
        "address": address,
        "workers": workers,
        "objects": len(bench_objects),
        "settings_hash": digest,
        "settings": resolved,
    }
    layout.write_manifest(manifest)

    ran: list[str] = []
    records: dict[str, dict[str, Any]] = dict(kept)
    startup = [0.0]

    def started() -> None:
        startup[0] = time.perf_counter() - start

    def emit(result: ObjectResult) -> None:
        with _sigint_deferred():
            layout.write_result(result)
            records[result.record["name"]] = result.record
            ran.append(result.record["name"])
            if progress is not None:
                progress(len(ran), len(tasks), result.record)

    if progress is not None:
        progress(0, len(tasks), None)
    interrupted = False
    try:
        if tasks:
            if executor == "local":
                started()
                _run_local(tasks, workers, emit, say)
            elif executor == "dask":
                _run_dask(tasks, workers, address, emit, say, started)
            else:
                _run_ray(tasks, workers, address, emit, say, started)
    except KeyboardInterrupt:
        interrupted = True

    with _sigint_deferred():
        ordered = [records[o.name] for o in bench_objects if o.name in records]
        failed = [r["name"] for r in ordered if r["status"] != "ok"]
        wall = time.perf_counter() - start
        manifest.update(
            {
                "status": "interrupted" if interrupted else "complete",
                "finished": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                "counts": {
                    "objects": len(bench_objects),
                    "done": len(ordered),
                    "ran": len(ran),
                    "skipped": len(skipped),
                    "failed": len(failed),
                    "not_run": len(bench_objects) - len(ordered),
                },
                "wall_time": wall,
                "startup_time": startup[0],
                "objects_per_second": (len(ran) / (wall - startup[0])) if ran and wall > startup[0] else None,
            }
        )
        layout.write_tables(ordered)
        layout.write_manifest(manifest)
    result = BenchResult(
        run_dir=layout.path,
        records=ordered,
        ran=ran,
        skipped=skipped,
        failed=failed,
        interrupted=interrupted,
        wall_time=wall,
        startup_time=startup[0],
        manifest=manifest,
    )
    if interrupted:
        raise BenchInterrupted(result)
    return result
