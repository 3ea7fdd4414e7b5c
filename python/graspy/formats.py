"""The names of the grasps file formats graspy reads and writes (docs/grasps.md), kept apart from
:mod:`graspy.datasets` so that the CLI can list them without importing numpy."""

from __future__ import annotations

#: graspy JSON, JSON Lines, GraspNet rows, Dex-Net vectors, ACRONYM/GraspGen HDF5.
FORMATS = ("json", "jsonl", "graspnet", "dexnet", "acronym")
