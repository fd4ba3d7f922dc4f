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
from pathlib import Path
from typing import Any, Literal, Optional

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V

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


class Movement(BaseModel):
    model_config = _STRICT
    type: Optional[Literal[V.MOVEMENT_TYPES]] = None  # type: ignore[valid-type]
    speed: Optional[Literal[V.MOVEMENT_SPEEDS]] = None  # type: ignore[valid-type]

    _n1 = _normalizer("type")
    _n2 = _normalizer("speed")


class Shot(BaseModel):
    """A high-level shot description (SCD). ``final`` is optional."""

    model_config = _STRICT
    initial: Setup = Field(default_factory=Setup)
    movement: Movement = Field(default_factory=Movement)
    final: Optional[Setup] = None

    def get(self, section: str, field: str) -> Optional[str]:
        """Value of a high-level field, e.g. ``shot.get("final", "shot_size")`` (None if unset)."""
        part = getattr(self, section)
        return None if part is None else getattr(part, field)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict without unset fields."""
        return self.model_dump(exclude_none=True)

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
    frames: int = 30
    fps: float = 30.0

    @field_validator("frames")
    @classmethod
    def _frames(cls, v):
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
        return Shot(initial=self.initial, movement=self.movement, final=self.final)


def _raise_input_error(err: ValidationError, what: str) -> None:
    lines = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"]) or what
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; keys are snake_case)"
        lines.append(f"{loc}: {msg}")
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
    try:
        text = path.read_text()
    except OSError as err:
        raise InputError(f"cannot read {path}: {err.strerror}") from None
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
    if fmt == "yaml":
        return yaml.safe_dump(data, sort_keys=False)
    return json.dumps(data, indent=2)


def json_schema(kind: Literal["shot", "spec"] = "spec") -> dict[str, Any]:
    """The JSON Schema of an SCD (``shot``) or of a spec file (``spec``)."""
    model = Spec if kind == "spec" else Shot
    return model.model_json_schema(by_alias=True)
