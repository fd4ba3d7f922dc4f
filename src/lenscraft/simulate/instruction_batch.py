"""``InstructionBatch``: B low-level instructions as a struct of (B,) arrays.

``codes`` holds the 10 resolved high-level fields (dotted keys ``"initial.camera_angle"``
... ``"final.subject_framing"``, indices into each field's vocabulary tuple, never -1);
the categorical low-level fields are int codes into ``LOW_LEVEL_FIELDS`` (booleans as
0/1), the rest floats.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from lenscraft.language import vocabulary as V
from lenscraft.language.instruction import (
    DIRECTION_VALUES,
    DUTCH_BINS_DEG,
    LOW_LEVEL_FIELDS,
    ZOOM_VALUES,
    Instruction,
    ResolvedSetup,
)

HIGH_KEYS: tuple[str, ...] = V.FIELD_KEYS


@dataclass
class InstructionBatch:
    codes: dict[str, np.ndarray]  # 10 resolved high-level fields, each (B,) int
    mode: np.ndarray  # (B,) int into MOVEMENT_MODES
    direction: np.ndarray  # (B,) int into DIRECTION_VALUES
    scale: np.ndarray  # (B,) int into MOVEMENT_SCALES
    easing: np.ndarray  # (B,) int into EASINGS
    interpolation: np.ndarray  # (B,) int into INTERPOLATIONS
    alpha: np.ndarray  # (B,) float
    static_location: np.ndarray  # (B,) bool
    static_distance: np.ndarray  # (B,) bool
    all_frames_visibility: np.ndarray  # (B,) bool
    max_acceleration: np.ndarray  # (B,) float, subject heights / s^2, inf = unlimited
    dutch_angle_deg: np.ndarray  # (B,) float
    zoom: np.ndarray  # (B,) int into ZOOM_VALUES
    dolly_zoom_ratio: np.ndarray  # (B,) float
    extra: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.mode)

    @property
    def movement_type(self) -> np.ndarray:
        return self.codes["movement.type"]

    def to_columns(self) -> dict[str, np.ndarray]:
        """Flat columns: the 10 resolved high-level codes (dotted keys), the categorical
        low-level fields of ``LOW_LEVEL_FIELDS`` as int codes, and the floats of
        ``LOW_LEVEL_FLOATS`` (``max_acceleration_hps2`` 0 = unlimited)."""
        lim = np.isfinite(self.max_acceleration)
        a = np.abs(self.dutch_angle_deg)
        dutch = np.searchsorted(np.array(DUTCH_BINS_DEG), a, side="right")
        cols = {k: np.asarray(self.codes[k], np.int64) for k in HIGH_KEYS}
        cols.update({
            "mode": self.mode.astype(np.int64), "direction": self.direction.astype(np.int64),
            "scale": self.scale.astype(np.int64), "easing": self.easing.astype(np.int64),
            "interpolation": self.interpolation.astype(np.int64),
            "static_location": self.static_location.astype(np.int64),
            "static_distance": self.static_distance.astype(np.int64),
            "all_frames_visibility": self.all_frames_visibility.astype(np.int64),
            "max_acceleration": lim.astype(np.int64),
            "dutch_angle": dutch.astype(np.int64), "zoom": self.zoom.astype(np.int64),
            "alpha": self.alpha.astype(np.float64),
            "max_acceleration_hps2": np.where(lim, self.max_acceleration, 0.0),
            "dutch_angle_deg": self.dutch_angle_deg.astype(np.float64),
            "dolly_zoom_ratio": self.dolly_zoom_ratio.astype(np.float64),
        })
        assert set(LOW_LEVEL_FIELDS) <= set(cols)
        return cols

    def subset(self, index) -> InstructionBatch:
        kw = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "codes":
                kw["codes"] = {k: a[index] for k, a in v.items()}
            elif f.name == "extra":
                kw["extra"] = dict(v)
            else:
                kw[f.name] = v[index]
        return InstructionBatch(**kw)

    def instruction(self, i: int) -> Instruction:
        """Row ``i`` as a pydantic ``Instruction``."""
        def setup(section):
            return ResolvedSetup(**{
                f: V.field_values(section, f)[int(self.codes[f"{section}.{f}"][i])]
                for f in V.SETUP_FIELDS
            })
        ma = float(self.max_acceleration[i])
        return Instruction(
            initial=setup("initial"), final=setup("final"),
            movement_type=V.MOVEMENT_TYPES[int(self.codes["movement.type"][i])],
            speed=V.MOVEMENT_SPEEDS[int(self.codes["movement.speed"][i])],
            mode=V.MOVEMENT_MODES[int(self.mode[i])], direction=DIRECTION_VALUES[int(self.direction[i])],
            scale=V.MOVEMENT_SCALES[int(self.scale[i])], easing=V.EASINGS[int(self.easing[i])],
            interpolation=V.INTERPOLATIONS[int(self.interpolation[i])], alpha=float(self.alpha[i]),
            static_location=bool(self.static_location[i]), static_distance=bool(self.static_distance[i]),
            all_frames_visibility=bool(self.all_frames_visibility[i]),
            max_acceleration=ma if np.isfinite(ma) else None,
            dutch_angle_deg=float(self.dutch_angle_deg[i]), zoom=ZOOM_VALUES[int(self.zoom[i])],
            dolly_zoom_ratio=float(self.dolly_zoom_ratio[i]),
        )

    @classmethod
    def from_instructions(cls, items: Sequence[Instruction]) -> InstructionBatch:
        """Stack pydantic ``Instruction``s into a batch."""
        items = list(items)
        codes = {}
        for section, f in V.HIGH_LEVEL_FIELDS:
            key = V.field_key(section, f)
            vals = V.field_values(section, f)
            if section == "movement":
                attr = "movement_type" if f == "type" else "speed"
                codes[key] = np.array([vals.index(getattr(it, attr)) for it in items])
            else:
                codes[key] = np.array([vals.index(getattr(getattr(it, section), f)) for it in items])
        arr = lambda fn, dt=float: np.array([fn(it) for it in items], dt)
        return cls(
            codes=codes,
            mode=arr(lambda it: V.MOVEMENT_MODES.index(it.mode), int),
            direction=arr(lambda it: DIRECTION_VALUES.index(it.direction), int),
            scale=arr(lambda it: V.MOVEMENT_SCALES.index(it.scale), int),
            easing=arr(lambda it: V.EASINGS.index(it.easing), int),
            interpolation=arr(lambda it: V.INTERPOLATIONS.index(it.interpolation), int),
            alpha=arr(lambda it: it.alpha),
            static_location=arr(lambda it: it.static_location, bool),
            static_distance=arr(lambda it: it.static_distance, bool),
            all_frames_visibility=arr(lambda it: it.all_frames_visibility, bool),
            max_acceleration=arr(lambda it: np.inf if it.max_acceleration is None else it.max_acceleration),
            dutch_angle_deg=arr(lambda it: it.dutch_angle_deg),
            zoom=arr(lambda it: ZOOM_VALUES.index(it.zoom), int),
            dolly_zoom_ratio=arr(lambda it: it.dolly_zoom_ratio),
        )
