"""Parsing option values shared by the commands."""

from __future__ import annotations

from graspy.errors import InputError


def vector3(text: str, name: str) -> tuple[float, float, float]:
    """'x,y,z' (or space-separated) as three floats; InputError naming the option otherwise."""
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'") from None
    if len(values) != 3:
        raise InputError(f"{name} must be three numbers like 0,0,1, got '{text}'")
    return (values[0], values[1], values[2])
