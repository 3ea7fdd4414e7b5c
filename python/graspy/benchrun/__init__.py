"""``graspy bench``: analyze, plan and score every mesh of an object set, resumably and in parallel.

One call of :func:`run_object` does everything for one mesh (load, analyze, plan, score, with the
run's settings and seed) and returns one JSON-able record and the mesh's scored grasps document;
a mesh that fails gives a record with its error instead. :func:`run_bench` runs it over an object
set on an executor (a local thread pool by default, or a Ray or Dask cluster) and writes each
result as it arrives, atomically, under the run directory::

    RUN_DIR/run.json              the run: settings, inputs, executor, counts, status
    RUN_DIR/records/NAME.json     one record per object (written when the object finishes)
    RUN_DIR/grasps/NAME.json      the object's scored grasps document (docs/grasps.md)
    RUN_DIR/records.jsonl         every record of the run, one per line, ordered by name
    RUN_DIR/summary.csv           one row per object, ordered by name

A record is the resume key's witness: running the same set again skips every object whose
record has the same key (the mesh file's SHA-256 and the settings' hash). :func:`compare` reads
two runs and gives per-object and overall differences. Formats: ``docs/bench.md``.

The parts: :mod:`~graspy.benchrun.settings` (the settings, their hash and the run file),
:mod:`~graspy.benchrun.objects` (the object set and file hashes), :mod:`~graspy.benchrun.records`
(one object's stages and record), :mod:`~graspy.benchrun.executors` (local, Dask, Ray),
:mod:`~graspy.benchrun.runs` (a run: its directory, the resume, :func:`run_bench`) and
:mod:`~graspy.benchrun.comparison` (reading and comparing runs). Every public name is importable
from ``graspy.benchrun`` itself, as it was when this was one module.
"""

from __future__ import annotations

from graspy.benchrun.comparison import COMPARISON_SCHEMA as COMPARISON_SCHEMA
from graspy.benchrun.comparison import compare, load_records, records_equal
from graspy.benchrun.executors import Emit as Emit
from graspy.benchrun.executors import Note as Note
from graspy.benchrun.objects import MESH_SUFFIXES as MESH_SUFFIXES
from graspy.benchrun.objects import BenchObject, discover, file_sha256
from graspy.benchrun.objects import file_stem as file_stem
from graspy.benchrun.records import QUANTILES as QUANTILES
from graspy.benchrun.records import RECORD_SCHEMA as RECORD_SCHEMA
from graspy.benchrun.records import SCHEMA_VERSION as SCHEMA_VERSION
from graspy.benchrun.records import VOLATILE_KEYS as VOLATILE_KEYS
from graspy.benchrun.records import ObjectResult, ObjectTask, comparable, run_object
from graspy.benchrun.runs import RUN_SCHEMA as RUN_SCHEMA
from graspy.benchrun.runs import SUMMARY_COLUMNS as SUMMARY_COLUMNS
from graspy.benchrun.runs import BenchInterrupted, BenchResult, RunDir, run_bench, summary_csv
from graspy.benchrun.runs import Progress as Progress
from graspy.benchrun.runs import summary_row as summary_row
from graspy.benchrun.settings import EXECUTORS as EXECUTORS
from graspy.benchrun.settings import (
    SIMULATE_KEYS,
    AnalysisSettings,
    BenchSettings,
    PlanSettings,
    RunFile,
    ScoreSettings,
    load_run_file,
    resolve_settings,
    settings_from_values,
    settings_hash,
)

__all__ = [
    "AnalysisSettings",
    "BenchInterrupted",
    "BenchObject",
    "BenchResult",
    "BenchSettings",
    "ObjectResult",
    "ObjectTask",
    "PlanSettings",
    "RunDir",
    "RunFile",
    "SIMULATE_KEYS",
    "ScoreSettings",
    "comparable",
    "compare",
    "discover",
    "file_sha256",
    "load_records",
    "load_run_file",
    "records_equal",
    "resolve_settings",
    "run_bench",
    "run_object",
    "settings_from_values",
    "settings_hash",
    "summary_csv",
]
