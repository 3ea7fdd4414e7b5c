"""Reading a run's records back, and comparing two runs (``graspy bench compare``)."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from graspy.benchrun.records import RECORD_SCHEMA, SCHEMA_VERSION, comparable
from graspy.errors import InputError

COMPARISON_SCHEMA = "graspy.bench.comparison"


def load_records(run: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """A run's records: RUN_DIR/records.jsonl (or RUN_DIR/records/*.json when the run never
    wrote its tables), or a records.jsonl file itself. Ordered by name."""
    path = Path(run)
    text_source: Path | None = None
    if path.is_file():
        text_source = path
    elif (path / "records.jsonl").is_file():
        text_source = path / "records.jsonl"
    records: list[dict[str, Any]] = []
    if text_source is not None:
        try:
            lines = text_source.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"{text_source}: cannot read records: {exc}") from None
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            try:
                item = json.loads(line)
            except ValueError:
                raise InputError(f"{text_source}: line {number}: not valid JSON") from None
            if not isinstance(item, dict) or item.get("schema") != RECORD_SCHEMA:
                raise InputError(f"{text_source}: line {number}: not a {RECORD_SCHEMA} record")
            records.append(item)
    elif (path / "records").is_dir():
        for file in sorted((path / "records").glob("*.json")):
            try:
                item = json.loads(file.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if isinstance(item, dict) and item.get("schema") == RECORD_SCHEMA:
                records.append(item)
    elif not path.exists():
        raise InputError(f"{run}: no such run directory")
    else:
        raise InputError(f"{run}: not a bench run (no records.jsonl or records/)")
    return sorted(records, key=lambda r: r["name"])


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: value}


def _diff(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else b - a


def compare(run_a: str | os.PathLike[str], run_b: str | os.PathLike[str], *, tolerance: float = 1e-12) -> dict[str, Any]:
    """Per-object and overall differences of two runs (B minus A): grasp counts, grasps in force
    closure, best epsilon (the largest over an object's kept grasps) and total time, and the
    settings that differ. Objects are matched by name, then the unmatched ones by file hash."""
    a_records, b_records = load_records(run_a), load_records(run_b)
    b_by_name = {r["name"]: r for r in b_records}
    pairs: list[tuple[dict[str, Any], dict[str, Any]]] = []
    only_a: list[dict[str, Any]] = []
    for r in a_records:
        other = b_by_name.pop(r["name"], None)
        if other is None:
            only_a.append(r)
        else:
            pairs.append((r, other))
    b_by_hash: dict[str, list[dict[str, Any]]] = {}
    for r in b_by_name.values():
        if r.get("sha256"):
            b_by_hash.setdefault(r["sha256"], []).append(r)
    still_a: list[dict[str, Any]] = []
    for r in only_a:
        candidates = b_by_hash.get(r.get("sha256") or "", [])
        if candidates:
            other = candidates.pop(0)
            b_by_name.pop(other["name"], None)
            pairs.append((r, other))
        else:
            still_a.append(r)
    pairs.sort(key=lambda p: p[0]["name"])

    rows: list[dict[str, Any]] = []
    eps_diffs: list[float] = []
    better = worse = same = 0
    totals: dict[str, Any] = {
        "grasps_a": 0,
        "grasps_b": 0,
        "fc_a": 0,
        "fc_b": 0,
        "time_a": 0.0,
        "time_b": 0.0,
        "held_a": None,
        "held_b": None,
    }
    for a, b in pairs:
        ga, gb = (a.get("grasps") or {}), (b.get("grasps") or {})
        ea, eb = a.get("best_epsilon"), b.get("best_epsilon")
        ta, tb = (a.get("timings") or {}).get("total"), (b.get("timings") or {}).get("total")
        ha, hb = (a.get("simulation") or {}).get("held"), (b.get("simulation") or {}).get("held")
        row = {
            "name": a["name"],
            "name_b": b["name"] if b["name"] != a["name"] else None,
            "status": {"a": a["status"], "b": b["status"]},
            "grasps": {"a": ga.get("count"), "b": gb.get("count"), "diff": _diff(ga.get("count"), gb.get("count"))},
            "force_closure": {
                "a": ga.get("force_closure"),
                "b": gb.get("force_closure"),
                "diff": _diff(ga.get("force_closure"), gb.get("force_closure")),
            },
            "best_epsilon": {"a": ea, "b": eb, "diff": _diff(ea, eb)},
            "held": {"a": ha, "b": hb, "diff": _diff(ha, hb)},
            "time": {"a": ta, "b": tb, "ratio": (tb / ta) if ta and tb is not None else None},
            "same_file": a.get("sha256") == b.get("sha256"),
        }
        rows.append(row)
        for side, g, t, h in (("a", ga, ta, ha), ("b", gb, tb, hb)):
            if h is not None:
                totals[f"held_{side}"] = int(totals.get(f"held_{side}") or 0) + int(h)
            totals[f"grasps_{side}"] += int(g.get("count") or 0)
            totals[f"fc_{side}"] += int(g.get("force_closure") or 0)
            totals[f"time_{side}"] += float(t or 0.0)
        d = row["best_epsilon"]["diff"]
        if d is not None:
            eps_diffs.append(d)
            if d > tolerance:
                better += 1
            elif d < -tolerance:
                worse += 1
            else:
                same += 1
    sa = _flatten(a_records[0]["settings"]) if a_records else {}
    sb = _flatten(b_records[0]["settings"]) if b_records else {}
    settings_diff = {k: {"a": sa.get(k), "b": sb.get(k)} for k in sorted(set(sa) | set(sb)) if sa.get(k) != sb.get(k)}
    eps_a = [r["best_epsilon"]["a"] for r in rows if r["best_epsilon"]["a"] is not None]
    eps_b = [r["best_epsilon"]["b"] for r in rows if r["best_epsilon"]["b"] is not None]
    overall = {
        "objects": {
            "a": len(a_records),
            "b": len(b_records),
            "matched": len(pairs),
            "only_a": [r["name"] for r in still_a],
            "only_b": sorted(b_by_name),
        },
        "failed": {"a": sum(1 for r in a_records if r["status"] != "ok"), "b": sum(1 for r in b_records if r["status"] != "ok")},
        "grasps": {"a": totals["grasps_a"], "b": totals["grasps_b"], "diff": totals["grasps_b"] - totals["grasps_a"]},
        "force_closure": {"a": totals["fc_a"], "b": totals["fc_b"], "diff": totals["fc_b"] - totals["fc_a"]},
        # Grasps held in the simulate stage (null for a run without it).
        "held": {"a": totals["held_a"], "b": totals["held_b"], "diff": _diff(totals["held_a"], totals["held_b"])},
        "best_epsilon": {
            "mean_a": float(np.mean(eps_a)) if eps_a else None,
            "mean_b": float(np.mean(eps_b)) if eps_b else None,
            "mean_diff": float(np.mean(eps_diffs)) if eps_diffs else None,
            "median_diff": float(np.median(eps_diffs)) if eps_diffs else None,
            "b_higher": better,
            "b_lower": worse,
            "equal": same,
        },
        "time": {
            "a": totals["time_a"],
            "b": totals["time_b"],
            "ratio": totals["time_b"] / totals["time_a"] if totals["time_a"] > 0 else None,
        },
        "settings": settings_diff,
    }
    return {
        "schema": COMPARISON_SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "a": os.fspath(run_a),
        "b": os.fspath(run_b),
        "objects": rows,
        "overall": overall,
    }


def records_equal(a: Sequence[dict[str, Any]], b: Sequence[dict[str, Any]]) -> bool:
    """Whether two runs' records agree record for record, timings and workers aside."""
    return [comparable(r) for r in a] == [comparable(r) for r in b]
