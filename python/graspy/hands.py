"""Hands: a named preset or a TOML/JSON hand file, one schema for every command.

The schema and its validation live in the Rust core (``rust/graspy-core/src/hand.rs``); the
presets are ``rust/graspy-core/hands/*.toml``. See ``docs/hands.md``.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field, fields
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
    """A gripper. Lengths in metres.

    Checked by the core when made (by :func:`load_hand`, or from these fields directly): the
    core's :class:`graspy._core.Hand` it holds (``core``) is what every call that needs a hand
    is given.
    """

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
    #: The core's hand, made from the fields above (so a ``dataclasses.replace`` is checked too).
    core: _core.Hand = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "core", _core.Hand.from_dict(_fields_dict(self), self.name))

    @classmethod
    def _from_core(cls, core: _core.Hand) -> Hand:
        data = core.to_dict()
        palm = data.pop("palm", None)
        planar = data.pop("planar", None)
        return cls(
            **data,
            palm=Palm((palm["size"][0], palm["size"][1], palm["size"][2])) if palm else None,
            planar=_planar_hand(planar) if planar else None,
        )

    def to_dict(self) -> dict[str, Any]:
        """The hand as the JSON object a hand file holds."""
        return self.core.to_dict()

    def to_json(self) -> str:
        """The hand as a JSON hand file's text (compact, every key)."""
        return json.dumps(self.to_dict(), separators=(",", ":"))


def _fields_dict(hand: Hand) -> dict[str, Any]:
    data: dict[str, Any] = {f.name: getattr(hand, f.name) for f in fields(hand) if f.name != "core"}
    for key in ("weights", "planar"):
        if data[key] is None:
            del data[key]
    if hand.palm is not None:
        data["palm"] = {"size": list(hand.palm.size)}
    if hand.planar is not None:
        planar = asdict(hand.planar)
        planar["thumb_base"] = list(hand.planar.thumb_base)
        planar["finger_base"] = list(hand.planar.finger_base)
        data["planar"] = planar
    return data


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
        return Hand._from_core(_core.Hand.preset(DEFAULT_HAND))
    name = os.fspath(spec)
    if name in _core.hand_presets():
        return Hand._from_core(_core.Hand.preset(name))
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
    return Hand._from_core(_core.Hand.from_text(name, text, suffix[1:]))
