"""The standardized cinematographic description (SCD) as typed pydantic models.

JSON shape (DESIGN.md §2)::

    {"initial":  {"camera_angle": "low", "shot_size": "closeUp",
                  "subject_view": "front", "subject_framing": "center"},
     "movement": {"type": "dollyIn", "speed": "smoothStartStop"},
     "final":    {"shot_size": "extremeCloseUp"}}

Every field is optional; values are normalized through ``vocabulary.normalize`` so aliases
(``CU``, ``push in``) are accepted case-insensitively. A *spec* (``lenscraft shoot --spec``)
is an SCD plus ``subject``, ``frames`` and ``fps``.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any, Literal, Optional, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from lenscraft.errors import InputError
from lenscraft.files import read_text
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.trajectory import MAX_FRAMES

_STRICT = ConfigDict(extra="forbid", frozen=True)


def _normalizer(field: str):
    def check(cls, value):
        return None if value is None else V.normalize(field, value)

    return field_validator(field, mode="before")(check)


class Setup(BaseModel):
    """Where the camera stands relative to the subject at one end of the shot."""

    model_config = _STRICT
    camera_angle: Optional[Literal[V.CAMERA_ANGLES]] = None  # type: ignore[valid-type]
    shot_size: Optional[Literal[V.SHOT_SIZES]] = None  # type: ignore[valid-type]
    subject_view: Optional[Literal[V.SUBJECT_VIEWS]] = None  # type: ignore[valid-type]
    subject_framing: Optional[Literal[V.SUBJECT_FRAMINGS]] = None  # type: ignore[valid-type]

    _n1 = _normalizer("camera_angle")
    _n2 = _normalizer("shot_size")
    _n3 = _normalizer("subject_view")
    _n4 = _normalizer("subject_framing")


MovementName = Literal[V.MOVEMENT_TYPES]  # type: ignore[valid-type]
#: one name, or a tuple of names performed at the same time (DESIGN.md §6)
MovementType = Union[MovementName, tuple[MovementName, ...]]
#: names that mean "a fast pan" (the pace is set to fast when none is given)
_WHIP = {"whippan", "whippanleft", "whippanright", "swishpan"}


def _fold(text: str) -> str:
    return re.sub(r"[\s_\-]+", "", text.strip().lower())


class Amount(BaseModel):
    """A numeric amount: degrees for turns and orbits, metres or a fraction of the
    camera-to-subject distance for translations, the focal ratio for zooms."""

    model_config = _STRICT
    angle_deg: Optional[float] = None
    distance_m: Optional[float] = None
    distance_ratio: Optional[float] = None
    zoom_ratio: Optional[float] = None

    @model_validator(mode="after")
    def _check(self):
        given = {k: v for k, v in self.model_dump().items() if v is not None}
        if not given:
            raise ValueError(f"give at least one of {', '.join(V.AMOUNT_KEYS)}")
        for key, v in given.items():
            if not math.isfinite(v):
                raise ValueError(f"{key}: must be a finite number, got {v}")
        a = given.get("angle_deg")
        if a is not None and not 0 < a <= M.MAX_ANGLE_DEG:
            raise ValueError(f"angle_deg: must be in (0, {M.MAX_ANGLE_DEG:g}] degrees, got {a:g}")
        for key in ("distance_m", "distance_ratio", "zoom_ratio"):
            v = given.get(key)
            if v is not None and v <= 0:
                raise ValueError(f"{key}: must be greater than 0, got {v:g}")
        z = given.get("zoom_ratio")
        if z is not None and abs(math.log(z)) < 1e-6:
            raise ValueError("zoom_ratio: 1 changes nothing; give the focal ratio, e.g. 2 (or 0.5)")
        if z is not None and not 1e-3 <= z <= 1e3:
            raise ValueError(f"zoom_ratio: must be within 0.001..1000, got {z:g}")
        return self


class Movement(BaseModel):
    """What the camera does: ``type`` one name or a list of names done together (one per
    axis, ``vocabulary.MOVEMENT_AXIS``), ``speed`` the profile over the segment, ``pace``
    how fast (mean speed, ``meaning.PACE_FACTOR``), ``amount`` how far (a word of
    ``meaning.AMOUNT`` or numbers)."""

    model_config = _STRICT
    type: Optional[MovementType] = None
    speed: Optional[Literal[V.MOVEMENT_SPEEDS]] = None  # type: ignore[valid-type]
    pace: Optional[Literal[V.PACES]] = None  # type: ignore[valid-type]
    amount: Optional[Union[Literal[V.AMOUNT_WORDS], Amount]] = None  # type: ignore[valid-type]

    _n2 = _normalizer("speed")
    _n3 = _normalizer("pace")

    @model_validator(mode="before")
    @classmethod
    def _whip(cls, data):
        # "whip pan" is a pan at a fast pace
        if isinstance(data, dict) and isinstance(data.get("type"), str) \
                and _fold(data["type"]) in _WHIP and data.get("pace") is None:
            data = {**data, "pace": "fast"}
        return data

    @field_validator("type", mode="before")
    @classmethod
    def _type(cls, value):
        if value is None:
            return None
        if isinstance(value, (list, tuple)):
            names = [V.normalize("type", v) for v in value]
            if not names:
                raise ValueError("an empty list; give one name or a list of names")
            if len(names) == 1:
                return names[0]
            if "static" in names:
                raise ValueError(f"static stands alone; it cannot be combined with {[n for n in names if n != 'static']}")
            seen: dict[str, str] = {}
            for n in names:
                for axis, _ in V.MOVEMENT_AXIS[n]:
                    if axis in seen:
                        raise ValueError(f"{seen[axis]} and {n} both drive the {axis} axis; "
                                         "give at most one name per axis")
                    seen[axis] = n
            return tuple(names)
        return V.normalize("type", value)

    @field_validator("amount", mode="before")
    @classmethod
    def _amount(cls, value):
        if value is None or isinstance(value, Amount):
            return value
        if isinstance(value, str):
            return V.normalize("amount", value)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            raise ValueError(f"a bare number ({value}) has no unit; give a word "
                             f"({', '.join(V.AMOUNT_WORDS)}) or e.g. {{\"angle_deg\": {value}}}")
        if isinstance(value, dict):
            try:
                return Amount.model_validate(value)
            except ValidationError as err:
                e = err.errors()[0]
                where = ".".join(str(p) for p in e["loc"])
                msg = e["msg"].removeprefix("Value error, ")
                if e["type"] == "extra_forbidden":
                    msg = f"unknown key; numeric amounts are {', '.join(V.AMOUNT_KEYS)}"
                raise ValueError(f"{where + ': ' if where else ''}{msg}") from None
        raise ValueError(f"expected a word ({', '.join(V.AMOUNT_WORDS)}) or numbers like "
                         f"{{\"angle_deg\": 30}}, got {value!r}")

    def names(self) -> tuple[str, ...]:
        """The movement names as a tuple (``()`` when unset)."""
        if self.type is None:
            return ()
        return self.type if isinstance(self.type, tuple) else (self.type,)


def _check_duration(v):
    if v is not None and not (math.isfinite(v) and v > 0):
        raise ValueError(f"must be a positive number of seconds, got {v}")
    if v is not None and v > M.MAX_TOTAL_S:
        raise ValueError(f"at most {M.MAX_TOTAL_S:g} s, got {v:g}")
    return v


class Segment(BaseModel):
    """One beat of a v2 shot: a movement over ``duration_s``, optionally ending on a
    ``final`` setup; ``cut: true`` starts a new shot from its own ``initial``."""

    model_config = _STRICT
    movement: Movement = Field(default_factory=Movement)
    duration_s: Optional[float] = None
    final: Optional[Setup] = None
    cut: bool = False
    initial: Optional[Setup] = None
    style: Optional[Literal[V.STYLES]] = None  # type: ignore[valid-type]

    _n_style = _normalizer("style")
    _d = field_validator("duration_s")(classmethod(lambda cls, v: _check_duration(v)))

    @model_validator(mode="after")
    def _initial_needs_cut(self):
        if self.initial is not None and not self.cut:
            raise ValueError("initial: only a cut starts from a new setup; add \"cut\": true "
                             "(or give the shot's start as the top-level initial)")
        return self


class Shot(BaseModel):
    """A high-level shot description (SCD). v1: ``initial``, ``movement``, ``final`` (one
    segment). v2 (DESIGN.md §6): ``segments`` instead of ``movement``/``final``, a
    ``style``, and ``duration_s`` (the whole shot's length; segments scale to it)."""

    model_config = _STRICT
    initial: Setup = Field(default_factory=Setup)
    movement: Movement = Field(default_factory=Movement)
    final: Optional[Setup] = None
    segments: Optional[tuple[Segment, ...]] = None
    style: Optional[Literal[V.STYLES]] = None  # type: ignore[valid-type]
    duration_s: Optional[float] = None

    _n_style = _normalizer("style")
    _d = field_validator("duration_s")(classmethod(lambda cls, v: _check_duration(v)))

    @model_validator(mode="before")
    @classmethod
    def _segments_or_movement(cls, data):
        if isinstance(data, dict) and data.get("segments") is not None:
            def given(v):
                return bool(v.model_dump(exclude_none=True) if isinstance(v, BaseModel) else v)

            both = [k for k in ("movement", "final") if given(data.get(k))]
            if both:
                raise ValueError(f"segments and {' and '.join(both)} given together: a v2 shot "
                                 f"puts each movement (and final) inside its segment; remove "
                                 f"the top-level {' and '.join(both)}")
        return data

    @model_validator(mode="after")
    def _segment_rules(self):
        if self.segments is None:
            return self
        if not self.segments:
            raise ValueError("segments: an empty list; give at least one segment (or leave segments out)")
        if len(self.segments) > M.MAX_SEGMENTS:
            raise ValueError(f"segments: at most {M.MAX_SEGMENTS} segments, got {len(self.segments)}")
        if self.segments[0].cut:
            raise ValueError("segments.0.cut: the first segment has nothing to cut from; "
                             "give its setup as the top-level initial")
        total = sum(s.duration_s or 0.0 for s in self.segments)
        if total > M.MAX_TOTAL_S:
            raise ValueError(f"segments: {total:g} s in all; a shot lasts at most {M.MAX_TOTAL_S:g} s")
        return self

    @property
    def is_v2(self) -> bool:
        """True when the shot says something v1 cannot (segments, a compound move, pace,
        amount, duration or style)."""
        m = self.movement
        return (self.segments is not None or self.style is not None or self.duration_s is not None
                or isinstance(m.type, tuple) or m.pace is not None or m.amount is not None)

    def segment_list(self) -> tuple[Segment, ...]:
        """The shot's segments; a v1 shot is one segment (its movement and final)."""
        if self.segments is not None:
            return self.segments
        return (Segment(movement=self.movement, final=self.final),)

    def get(self, section: str, field: str) -> Optional[str]:
        """Value of a high-level field, e.g. ``shot.get("final", "shot_size")`` (None if unset)."""
        part = getattr(self, section)
        return None if part is None else getattr(part, field)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict without unset fields (a segment's ``cut: false`` left out)."""
        out = self.model_dump(exclude_none=True)
        if "segments" in out and not out.get("movement"):
            out.pop("movement", None)
        for seg in out.get("segments", ()):
            if not seg.get("cut"):
                seg.pop("cut", None)
        _lists(out)
        return out

    @classmethod
    def from_fields(cls, values: dict[str, Optional[str]]) -> "Shot":
        """Build from dotted keys ``{"initial.shot_size": "closeUp", ...}``."""
        parts: dict[str, dict[str, str]] = {}
        for key, val in values.items():
            if val is None:
                continue
            section, field = key.split(".")
            parts.setdefault(section, {})[field] = val
        return parse_shot(parts)


def _lists(d: dict) -> None:
    """Compound movement types as JSON lists (pydantic dumps tuples as tuples)."""
    for part in [d.get("movement", {})] + [seg.get("movement", {}) for seg in d.get("segments", ())]:
        if isinstance(part.get("type"), tuple):
            part["type"] = list(part["type"])
    if "segments" in d:
        d["segments"] = list(d["segments"])


class AttentionBox(BaseModel):
    model_config = _STRICT
    center: tuple[float, float, float]
    size: tuple[float, float, float]

    @field_validator("size")
    @classmethod
    def _positive(cls, v):
        if not all(math.isfinite(x) and x > 0 for x in v):
            raise ValueError(f"every extent must be a positive number of metres, got {list(v)}")
        return v

    @field_validator("center")
    @classmethod
    def _finite(cls, v):
        if not all(math.isfinite(x) for x in v):
            raise ValueError(f"must be finite, got {list(v)}")
        return v


class SubjectSpec(BaseModel):
    """The subject of a spec file: a class (size prior), optional size override, motion."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)
    class_name: str = Field(default="human", alias="class")
    size: Optional[tuple[float, float, float]] = None
    motion: Literal[V.SUBJECT_MOTIONS] = "static"  # type: ignore[valid-type]
    attention_box: Optional[AttentionBox] = None
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)  # ground point at frame 0
    yaw: float = 0.0  # heading at frame 0, radians about +Y
    speed_mps: Optional[float] = None  # subject speed for moving motions; None = class default

    @field_validator("size")
    @classmethod
    def _positive(cls, v):
        if v is not None and not all(math.isfinite(x) and x > 0 for x in v):
            raise ValueError(f"every extent must be a positive number of metres, got {list(v)}")
        return v

    @field_validator("motion", mode="before")
    @classmethod
    def _motion(cls, v):
        if isinstance(v, str):
            for m in V.SUBJECT_MOTIONS:
                if m.lower() == v.replace("_", "").replace("-", "").lower():
                    return m
            raise ValueError(f"unknown motion {v!r}; allowed: {', '.join(V.SUBJECT_MOTIONS)}")
        return v


class Spec(Shot):
    """A shot plus its scene: what ``lenscraft shoot --spec FILE`` reads."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    subject: SubjectSpec = Field(default_factory=SubjectSpec)
    #: None: the shot lasts as long as its moves take at their pace (DESIGN.md §6);
    #: ``frames: 30`` gives the paper's one-second shots
    frames: Optional[int] = None
    fps: float = 30.0

    @field_validator("frames")
    @classmethod
    def _frames(cls, v):
        if v is None:
            return v
        if v > MAX_FRAMES:
            raise ValueError(f"{v:,} frames is more than the limit of {MAX_FRAMES:,} (20 minutes at 30 fps)")
        if v < 2:
            raise ValueError(f"a shot needs at least 2 frames, got {v}")
        return v

    @field_validator("fps")
    @classmethod
    def _fps(cls, v):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"fps must be a positive number, got {v}")
        return v

    def shot(self) -> Shot:
        return Shot(initial=self.initial, movement=self.movement, final=self.final,
                    segments=self.segments, style=self.style, duration_s=self.duration_s)


def _raise_input_error(err: ValidationError, what: str) -> None:
    lines = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"] if not str(p).startswith(("function-", "literal[")))
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; keys are snake_case)"
        last = loc.rsplit(".", 1)[-1]
        msg = msg.removeprefix(f"{last}: ") if last else msg  # vocabulary errors name the field too
        lines.append(f"{loc}: {msg}" if loc else msg)
    raise InputError(f"invalid {what}: " + "; ".join(lines)) from None


def parse_shot(data: Any) -> Shot:
    """Validate a dict as an SCD; errors become ``InputError`` naming the field."""
    try:
        return Shot.model_validate(data)
    except ValidationError as err:
        _raise_input_error(err, "shot description")
        raise  # unreachable


def parse_spec(data: Any) -> Spec:
    try:
        return Spec.model_validate(data)
    except ValidationError as err:
        _raise_input_error(err, "spec")
        raise


def read_document(path: str | Path) -> Any:
    """Read a JSON or YAML file (by extension; YAML otherwise) with a clear error."""
    path = Path(path)
    text = read_text(path)  # missing, a folder, binary, too large: an InputError naming it
    try:
        if path.suffix.lower() == ".json":
            return json.loads(text)
        return yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as err:
        raise InputError(f"{path}: not valid JSON/YAML: {err}") from None


def load_spec(path: str | Path) -> Spec:
    return parse_spec(read_document(path))


def dump_shot(shot: Shot, fmt: Literal["json", "yaml"] = "json") -> str:
    data = shot.model_dump(exclude_none=True, by_alias=True)
    _lists(data)
    if fmt == "yaml":
        return yaml.safe_dump(data, sort_keys=False)
    return json.dumps(data, indent=2)


def json_schema(kind: Literal["shot", "spec"] = "spec") -> dict[str, Any]:
    """The JSON Schema of an SCD (``shot``) or of a spec file (``spec``)."""
    model = Spec if kind == "spec" else Shot
    return model.model_json_schema(by_alias=True)
