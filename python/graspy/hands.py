"""Hands: a named preset or a TOML/JSON hand file, one schema for every command.

The schema and its validation live in the Rust core (``rust/graspy-core/src/hand.rs``); the
presets are ``rust/graspy-core/hands/*.toml``. See ``docs/hands.md``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from graspy import _core
from graspy.errors import HandFileNotFoundError, HandPermissionError, InputError, InputPermissionError
from graspy.io import read_text

HandKind = Literal["parallel_jaw", "three_finger", "tripod"]

#: The hand used when none is named (the core's).
DEFAULT_HAND = str(_core.core_defaults()["hand"])


@dataclass(frozen=True)
class Palm:
    """The palm as a box (approach, closing, third axis), metres."""

    size: tuple[float, float, float]


@dataclass(frozen=True)
class PlanarHand:
    """Seed 002's planar three-finger hand seen from above (hand frame: x across the spreading
    fingers, y closing from the thumb towards them); lengths in metres, angles in radians."""

    thumb_base: tuple[float, float]
    finger_base: tuple[float, float]
    spread_max: float
    min_extension: float
    max_extension: float
    #: eta: the largest extension that still gives a fingertip grip.
    optimal_extension: float
    #: lambda: the positioning error threshold.
    positioning_error: float
    #: mu: the lowest friction expected.
    friction: float
    #: psi: the most concave contact curvature allowed (weighted turning, rad).
    curvature_threshold: float
    region_length: float


@dataclass(frozen=True)
class Hand:
    """A gripper. Lengths in metres."""

    name: str
    kind: HandKind
    description: str
    max_opening: float
    min_opening: float
    finger_length: float
    finger_width: float
    finger_thickness: float
    hand_size: float
    inter_finger_distance: float
    flat_height_min: float
    flat_height_max: float
    safety_margin: float
    contact_torsion: float = 0.0
    #: The force each finger presses with when closed, N (``graspy simulate`` drives the fingers with it).
    grip_force: float = 20.0
    palm: Palm | None = None
    #: ``plan``'s ranking weights from the hand file (the rest keep their defaults).
    weights: dict[str, float] | None = None
    #: Seed 002's planar three-finger model (``[planar]`` in the hand file; docs/hands.md).
    planar: PlanarHand | None = None
    _json: str = field(default="", repr=False, compare=False)

    @classmethod
    def _from_canonical(cls, text: str) -> Hand:
        data: dict[str, Any] = json.loads(text)
        palm = data.pop("palm", None)
        planar = data.pop("planar", None)
        return cls(
            **data,
            palm=Palm((palm["size"][0], palm["size"][1], palm["size"][2])) if palm else None,
            planar=_planar_hand(planar) if planar else None,
            _json=text,
        )

    def to_dict(self) -> dict[str, Any]:
        """The hand as the JSON object a hand file holds."""
        data: dict[str, Any] = json.loads(self._json)
        return data

    def to_json(self) -> str:
        """Canonical JSON, as the core reads it."""
        return self._json


def _planar_hand(data: dict[str, Any]) -> PlanarHand:
    values = dict(data)
    thumb = values.pop("thumb_base")
    finger = values.pop("finger_base")
    return PlanarHand(
        thumb_base=(float(thumb[0]), float(thumb[1])),
        finger_base=(float(finger[0]), float(finger[1])),
        **{k: float(v) for k, v in values.items()},
    )


def hand_presets() -> list[str]:
    """Names of the built-in hands."""
    return list(_core.hand_presets())


def load_hand(spec: str | os.PathLike[str] | None = None) -> Hand:
    """A hand from a preset name, or a ``.toml`` / ``.json`` hand file.

    Raises
    ------
    HandError : unknown preset, unreadable or invalid file.
    """
    if spec is None:
        return Hand._from_canonical(_core.hand_json(DEFAULT_HAND))
    name = os.fspath(spec)
    if name in _core.hand_presets():
        return Hand._from_canonical(_core.hand_json(name))
    path = Path(name)
    if not path.exists():
        presets = ", ".join(_core.hand_presets())
        raise HandFileNotFoundError(f"{name}: no such hand preset or file (presets: {presets})")
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise _core.HandError(f"{name}: hand files are .toml or .json, not '{suffix or '(none)'}'")
    try:
        text = read_text(name)  # a regular file only: a FIFO would block, /dev/zero never end
    except InputError as exc:
        family = HandPermissionError if isinstance(exc, InputPermissionError) else _core.HandError
        raise family(str(exc).replace("cannot read file", "cannot read hand file", 1)) from None
    return Hand._from_canonical(_core.hand_json(name, text, suffix[1:]))
