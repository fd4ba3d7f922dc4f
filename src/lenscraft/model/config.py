"""Configuration of the LensCraft network: one frozen dataclass, saved beside every checkpoint.

Two presets: ``paper`` (the paper's appendix "Implementation Details": width 512, 4 encoder +
4 decoder layers, 8 heads, MLP 2048) and ``small`` (trains on a 2-core CPU). ``tiny`` is for
tests. The representation choices of the issue's ablation are options here:
``frame`` = "canonical" (subject-centred, yaw-aligned, size-normalized; ours) or "world"
(the public code's), ``rotation`` = "6d" (continuous, Zhou et al. 2019; ours) or "euler"
(XYZ Euler angles, the public code's).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from lenscraft.errors import InputError
from lenscraft.language.vocabulary import FIELD_KEYS

FRAMES = ("canonical", "world")
ROTATIONS = ("6d", "euler")
CONDITIONS = ("readout", "linear")
SHOT_LANGUAGES = ("v1", "v2")

#: Dotted names of the 10 high-level fields in token order ("initial.camera_angle", ...).
HIGH_FIELD_KEYS: tuple[str, ...] = FIELD_KEYS


@dataclass(frozen=True)
class ModelConfig:
    """Shape of the network and of its inputs.

    Attributes
    ----------
    name: preset name, for messages only.
    d_model: transformer width (paper: 512).
    n_enc_layers, n_dec_layers: encoder / decoder depth (paper: 4 + 4).
    n_heads: attention heads (paper: 8).
    d_mlp: MLP hidden width (paper: 2048).
    dropout: dropout in attention and MLP.
    max_frames: the most frames a sequence may have (positions are learned up to this).
    text_dim: width of the text encoder's phrase embeddings (MiniLM: 384).
    low_fields: names of the low-level instruction fields that get a token each, in order.
    frame: "canonical" or "world" coordinates of camera and subject.
    rotation: "6d" or "euler" rotation features of the camera.
    condition: how the decoder reads its 10 text-space condition tokens: "linear" (the
        paper's: one linear projection to the model width) or "readout" (ours: the linear
        projection plus a learned embedding of the field's values, weighted by a sharp
        softmax over the token's cosine to each value's phrase; docs/model.md "Condition
        readout").
    motion_gate: ours, off by default: three per-shot gates read from the condition scale
        every frame's position, rotation and focal offset from frame 0 (docs/model.md
        "Motion gate"), so that "the camera does not travel / turn / zoom" is one decision.
    shot_language: "v1" (the paper's and the shipped weights': the decoder reads the 10
        high-level field tokens) or "v2" (ours: also one row per segment with its time span,
        movement set, pace, amount, style and cut, ``model/condition.py``; docs/model.md
        "v2 conditioning"). A checkpoint without the key is v1.
    """

    name: str = "small"
    d_model: int = 128
    n_enc_layers: int = 2
    n_dec_layers: int = 2
    n_heads: int = 4
    d_mlp: int = 256
    dropout: float = 0.0
    max_frames: int = 64
    text_dim: int = 384
    low_fields: tuple[str, ...] = ()
    frame: str = "canonical"
    rotation: str = "6d"
    condition: str = "readout"
    motion_gate: bool = False
    shot_language: str = "v1"

    def __post_init__(self):
        if self.frame not in FRAMES:
            raise InputError(f"model config frame: got {self.frame!r}; allowed: {', '.join(FRAMES)}")
        if self.rotation not in ROTATIONS:
            raise InputError(
                f"model config rotation: got {self.rotation!r}; allowed: {', '.join(ROTATIONS)}"
            )
        if self.condition not in CONDITIONS:
            raise InputError(
                f"model config condition: got {self.condition!r}; allowed: {', '.join(CONDITIONS)}"
            )
        if self.shot_language not in SHOT_LANGUAGES:
            raise InputError(f"model config shot_language: got {self.shot_language!r}; "
                             f"allowed: {', '.join(SHOT_LANGUAGES)}")
        if self.d_model % self.n_heads:
            raise InputError(f"model config: d_model {self.d_model} not divisible by n_heads {self.n_heads}")
        object.__setattr__(self, "low_fields", tuple(self.low_fields))

    # --- token layout --------------------------------------------------------------
    @property
    def n_high(self) -> int:
        return len(HIGH_FIELD_KEYS)

    @property
    def n_fields(self) -> int:
        """Number of description tokens the encoder emits: 10 high-level + low-level."""
        return self.n_high + len(self.low_fields)

    @property
    def rot_dim(self) -> int:
        return 6 if self.rotation == "6d" else 3

    @property
    def camera_dim(self) -> int:
        """Per-frame camera features: position (3) + rotation (6 or 3) + log focal (1)."""
        return 3 + self.rot_dim + 1

    # --- persistence ---------------------------------------------------------------
    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["low_fields"] = list(self.low_fields)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "ModelConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise InputError(f"model config: unknown keys {sorted(unknown)}; known: {sorted(known)}")
        return cls(**d)

    def replace(self, **changes) -> "ModelConfig":
        return dataclasses.replace(self, **changes)


PRESETS: dict[str, ModelConfig] = {
    "paper": ModelConfig(name="paper", d_model=512, n_enc_layers=4, n_dec_layers=4, n_heads=8,
                         d_mlp=2048, dropout=0.1),
    "small": ModelConfig(name="small"),
    "tiny": ModelConfig(name="tiny", d_model=32, n_enc_layers=1, n_dec_layers=1, n_heads=2,
                        d_mlp=64),
}


def preset(name: str, **changes) -> ModelConfig:
    """A preset config by name (``paper``, ``small``, ``tiny``), with optional changes."""
    if name not in PRESETS:
        raise InputError(f"--config: unknown model config {name!r}; allowed: {', '.join(PRESETS)}")
    return PRESETS[name].replace(**changes) if changes else PRESETS[name]
