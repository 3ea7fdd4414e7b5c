"""Sums fuzz/runs.tsv (written by `FUZZ_RECORD=1 fuzz/run.sh`) per target into the table of
docs/reliability-table.md, between its `<!-- fuzz-table -->` markers:

    python fuzz/summarize.py            # print the table
    python fuzz/summarize.py --write    # and put it in the docs
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOC = HERE.parent / "docs" / "reliability-table.md"
MARK = "<!-- fuzz-table -->"
TARGETS = ["obj", "stl", "ply", "clean", "hand", "calibration"]
READERS = {"obj", "stl", "ply"}


def table() -> str:
    runs: dict[str, list[dict[str, str]]] = {t: [] for t in TARGETS}
    with open(HERE / "runs.tsv", encoding="utf-8") as handle:
        for row in csv.DictReader(handle, delimiter="\t"):
            runs.setdefault(row["target"], []).append(row)
    lines = [
        MARK,
        "| target | runs | seconds | executions run clean | goal | runs that ended in a finding |",
        "|---|---:|---:|---:|---|---:|",
    ]
    for target, rows in runs.items():
        clean = [r for r in rows if r["result"] == "clean"]
        seconds = sum(int(r["seconds"]) for r in clean)
        executions = sum(int(r["executions"]) for r in clean)
        goal = "10,000,000" if target in READERS else ""
        lines.append(f"| `{target}` | {len(clean)} | {seconds:,} | {executions:,} | {goal} | {len(rows) - len(clean)} |")
    first = min((r["date"] for rows in runs.values() for r in rows), default="")
    last = max((r["date"] for rows in runs.values() for r in rows), default="")
    lines += ["", f"Runs from {first} to {last} (UTC), one core each, on the 2-core development machine.", MARK]
    return "\n".join(lines)


def main() -> None:
    text = table()
    print(text)
    if "--write" in sys.argv:
        doc = DOC.read_text(encoding="utf-8")
        start = doc.index(MARK)
        end = doc.find(MARK, start + len(MARK))
        end = start + len(MARK) if end < 0 else end + len(MARK)
        DOC.write_text(doc[:start] + text + doc[end:], encoding="utf-8")


if __name__ == "__main__":
    main()
