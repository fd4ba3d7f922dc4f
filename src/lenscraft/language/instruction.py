"""The low-level simulation instruction (paper, appendix "Instruction Alignment"): what the
compiler makes of an SCD and the simulator executes.

An ``Instruction`` holds the *resolved* initial and end setups (every field filled), the
movement (type, speed), and the low-level fields: movement mode, direction, scale,
easing, interpolation (linear or subject-aware with its alpha), the four constraints
(static location, static distance, visibility in all frames, maximum acceleration), the
dutch angle, the zoom direction and the dolly-zoom distance ratio.

``LOW_LEVEL_FIELDS`` lists the categorical low-level fields (name -> allowed values) and
``LOW_LEVEL_PHRASES`` a fixed short phrase per value: the model embeds them as text
targets beside the high-level phrases of ``captions.py``. Changing a phrase changes every
cached embedding (``low_level_phrase_hash``).
"""

from __future__ import annotations

import hashlib
import math
import re
from typing import Literal

from pydantic import BaseModel, ConfigDict, field_validator

from lenscraft.language import vocabulary as V

DIRECTION_VALUES = ("none",) + V.DIRECTIONS
BOOL_VALUES = ("no", "yes")
MAX_ACCELERATION_VALUES = ("unlimited", "limited")
DUTCH_VALUES = ("none", "slight", "moderate", "strong")
ZOOM_VALUES = ("none", "in", "out")
#: dutch-angle bins (degrees, absolute): slight below 15, moderate below 30, strong above
DUTCH_BINS_DEG = (0.5, 15.0, 30.0)

#: categorical low-level field -> allowed values (int codes index these tuples)
LOW_LEVEL_FIELDS: dict[str, tuple[str, ...]] = {
    "mode": V.MOVEMENT_MODES,
    "direction": DIRECTION_VALUES,
    "scale": V.MOVEMENT_SCALES,
    "easing": V.EASINGS,
    "interpolation": V.INTERPOLATIONS,
    "static_location": BOOL_VALUES,
    "static_distance": BOOL_VALUES,
    "all_frames_visibility": BOOL_VALUES,
    "max_acceleration": MAX_ACCELERATION_VALUES,
    "dutch_angle": DUTCH_VALUES,
    "zoom": ZOOM_VALUES,
}
#: float low-level columns of ``InstructionBatch.to_columns`` and what they mean
LOW_LEVEL_FLOATS: dict[str, str] = {
    "alpha": "subject-aware interpolation strength (0 for linear)",
    "max_acceleration_hps2": "acceleration limit in subject heights per s^2 (0 = unlimited)",
    "dutch_angle_deg": "roll at the end of the shot, degrees, + = up leans to the camera's left",
    "dolly_zoom_ratio": "camera distance end / start for dolly-zooms (1 otherwise)",
}


def _words(camel: str) -> str:
    return re.sub(r"(?<=[a-z])(?=[A-Z])", " ", camel).lower()


def _easing_phrase(name: str) -> str:
    special = {
        "linear": "with linear easing", "handHeld": "with a hand-held feel",
        "anticipation": "with a small wind-up before moving", "smooth": "with smooth easing",
    }
    return special.get(name, f"with {_words(name)} easing")


LOW_LEVEL_PHRASES: dict[str, dict[str, str]] = {
    "mode": {
        "transition": "moving the camera to a new place",
        "rotation": "turning the camera from a fixed point",
        "arc": "arcing around the subject",
    },
    "direction": {
        "none": "in no particular direction", "left": "towards the left",
        "right": "towards the right", "up": "upwards", "down": "downwards",
        "forward": "forwards", "backward": "backwards",
    },
    "scale": {
        "small": "by a small amount", "medium": "by a medium amount",
        "large": "by a large amount", "full": "by the full amount",
    },
    "easing": {e: _easing_phrase(e) for e in V.EASINGS},
    "interpolation": {
        "linear": "along a straight path",
        "subjectAware": "along a path curving around the subject",
    },
    "static_location": {"no": "the camera may change place", "yes": "the camera stays in place"},
    "static_distance": {
        "no": "the distance to the subject may change",
        "yes": "keeping a constant distance to the subject",
    },
    "all_frames_visibility": {
        "no": "the subject may leave the frame", "yes": "keeping the subject in every frame",
    },
    "max_acceleration": {
        "unlimited": "with no acceleration limit", "limited": "with limited acceleration",
    },
    "dutch_angle": {
        "none": "with a level horizon", "slight": "with a slight dutch tilt",
        "moderate": "with a moderate dutch tilt", "strong": "with a strong dutch tilt",
    },
    "zoom": {
        "none": "with a fixed focal length", "in": "zooming the lens in",
        "out": "zooming the lens out",
    },
}
assert all(tuple(LOW_LEVEL_PHRASES[k]) == v for k, v in LOW_LEVEL_FIELDS.items())


def low_level_phrase(field: str, value: str) -> str:
    """The fixed phrase of one low-level value, e.g. ``low_level_phrase("zoom", "in")``."""
    return LOW_LEVEL_PHRASES[field][value]


def all_low_level_phrases() -> dict[tuple[str, str], str]:
    """Every (field, value) -> phrase of the low-level fields."""
    return {(f, v): p for f, table in LOW_LEVEL_PHRASES.items() for v, p in table.items()}


def low_level_phrase_hash() -> str:
    text = "\n".join(f"{k}={v}" for k, v in sorted(all_low_level_phrases().items()))
    return hashlib.sha256((V.vocabulary_hash() + text).encode()).hexdigest()[:16]


def dutch_bin(angle_deg: float) -> str:
    """``DUTCH_VALUES`` name of a roll angle in degrees."""
    a = abs(angle_deg)
    if a < DUTCH_BINS_DEG[0]:
        return "none"
    return "slight" if a < DUTCH_BINS_DEG[1] else "moderate" if a < DUTCH_BINS_DEG[2] else "strong"


_STRICT = ConfigDict(extra="forbid", frozen=True)


class ResolvedSetup(BaseModel):
    """A setup with every field filled (what the simulator aims for)."""

    model_config = _STRICT
    camera_angle: Literal[V.CAMERA_ANGLES]  # type: ignore[valid-type]
    shot_size: Literal[V.SHOT_SIZES]  # type: ignore[valid-type]
    subject_view: Literal[V.SUBJECT_VIEWS]  # type: ignore[valid-type]
    subject_framing: Literal[V.SUBJECT_FRAMINGS]  # type: ignore[valid-type]


class Instruction(BaseModel):
    """One low-level simulation instruction."""

    model_config = _STRICT
    initial: ResolvedSetup
    final: ResolvedSetup
    movement_type: Literal[V.MOVEMENT_TYPES]  # type: ignore[valid-type]
    speed: Literal[V.MOVEMENT_SPEEDS]  # type: ignore[valid-type]
    mode: Literal[V.MOVEMENT_MODES]  # type: ignore[valid-type]
    direction: Literal[DIRECTION_VALUES] = "none"  # type: ignore[valid-type]
    scale: Literal[V.MOVEMENT_SCALES] = "small"  # type: ignore[valid-type]
    easing: Literal[V.EASINGS] = "linear"  # type: ignore[valid-type]
    interpolation: Literal[V.INTERPOLATIONS] = "linear"  # type: ignore[valid-type]
    alpha: float = 0.0
    static_location: bool = False
    static_distance: bool = False
    all_frames_visibility: bool = True
    #: acceleration limit in subject heights per second squared; None = unlimited
    max_acceleration: float | None = None
    dutch_angle_deg: float = 0.0
    zoom: Literal[ZOOM_VALUES] = "none"  # type: ignore[valid-type]
    dolly_zoom_ratio: float = 1.0

    @field_validator("alpha", "dutch_angle_deg", "dolly_zoom_ratio")
    @classmethod
    def _finite(cls, v):
        if not math.isfinite(v):
            raise ValueError(f"must be finite, got {v}")
        return v

    @field_validator("max_acceleration")
    @classmethod
    def _positive(cls, v):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"must be a positive number (subject heights / s^2) or null, got {v}")
        return v

    def low_level_values(self) -> dict[str, str]:
        """The categorical low-level fields as names of ``LOW_LEVEL_FIELDS`` values."""
        yn = lambda b: "yes" if b else "no"
        return {
            "mode": self.mode, "direction": self.direction, "scale": self.scale,
            "easing": self.easing, "interpolation": self.interpolation,
            "static_location": yn(self.static_location),
            "static_distance": yn(self.static_distance),
            "all_frames_visibility": yn(self.all_frames_visibility),
            "max_acceleration": "unlimited" if self.max_acceleration is None else "limited",
            "dutch_angle": dutch_bin(self.dutch_angle_deg), "zoom": self.zoom,
        }

    def phrases(self) -> list[str]:
        """The low-level phrases of this instruction, in ``LOW_LEVEL_FIELDS`` order."""
        return [low_level_phrase(k, v) for k, v in self.low_level_values().items()]
