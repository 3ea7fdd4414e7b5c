"""Upper bounds on counts whose cost grows without limit, each overridable by an environment
variable (docs/reliability-table.md). The mesh limits (GRASPY_MAX_VERTICES, GRASPY_MAX_FACES,
GRASPY_MAX_FILE_BYTES) are read by the core on every load; these are the command line's and the
bench settings'."""

from __future__ import annotations

import os

from graspy.errors import InputError

#: ``plan -n`` / bench ``samples``: about 2.2 GB per million samples.
MAX_SAMPLES = 1_000_000
#: ``--cone-edges`` / bench ``cone_edges`` / a grasps file's ``scoring.cone_edges``: 256 edges
#: took 2.4 s and 350 MB on 5 grasps, 1,000 took 47 s and 5.1 GB, 3,000 exhausted 24 GB.
MAX_CONE_EDGES = 128
#: Seeds are unsigned 64-bit integers (the core's generators take a u64).
MAX_SEED = 2**64 - 1

SAMPLES_ENV = "GRASPY_MAX_SAMPLES"
CONE_EDGES_ENV = "GRASPY_MAX_CONE_EDGES"


def bound(env: str, default: int, minimum: int = 1) -> int:
    """The bound `env` sets (a whole number >= `minimum`; ``_`` between digits allowed), else
    `default`.

    Raises
    ------
    InputError : the variable is set to something else.
    """
    text = os.environ.get(env)
    if text is None:
        return default
    try:
        value = int(text.replace("_", ""))
    except ValueError:
        value = minimum - 1
    if value < minimum:
        raise InputError(f"{env} must be a whole number >= {minimum}, got '{text}'")
    return value


def max_samples() -> int:
    return bound(SAMPLES_ENV, MAX_SAMPLES)


def max_cone_edges() -> int:
    return bound(CONE_EDGES_ENV, MAX_CONE_EDGES, 3)


__all__ = ["MAX_CONE_EDGES", "MAX_SAMPLES", "MAX_SEED", "bound", "max_cone_edges", "max_samples"]
