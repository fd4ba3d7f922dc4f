"""Training settings: one frozen dataclass, saved in every checkpoint's ``info``.

Defaults are the paper's (appendix "Implementation Details"): AdamW lr 1e-4, betas
(0.9, 0.95), weight decay 0.1, batch 128; loss weights α=8, β=20, γ=50, λ=5; teacher forcing
0.7 -> 1.0, mask ratio 0.1 -> 0.8, noise 1.0 -> 0.0, stepped per optimizer step over
``schedule_steps`` (default: all of ``max_steps``).

Two settings are ours, not the paper's (docs/training.md): ``lr_schedule`` "cosine" (a
linear warm-up over the first 2% of ``max_steps``, then a cosine decay to 5% of ``lr`` at
``max_steps``; "constant" is the paper's) and ``field_dropout``, the probability that each
asked high-level field is hidden from the decoder in a training step, so that it also
learns to film a description that leaves fields open (the dataset's descriptions give all
ten).

``precision`` "auto" (the default) runs bf16 autocast only where it is faster: a CUDA GPU
with bf16, or a CPU with AMX-BF16 (``train/precision.py``); elsewhere fp32, the paper's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from lenscraft.errors import InputError
from lenscraft.train.precision import check_precision


@dataclass(frozen=True)
class TrainConfig:
    lr: float = 1e-4
    betas: tuple[float, float] = (0.9, 0.95)
    weight_decay: float = 0.1
    batch_size: int = 128
    max_steps: int = 10_000
    schedule_steps: int | None = None  # None -> max_steps
    w_init: float = 1.0
    alpha: float = 8.0  # L_rel
    beta: float = 20.0  # L_speed
    gamma: float = 50.0  # L_clip
    lam: float = 5.0  # L_cycle
    w_feat: float = 0.0  # extra MSE on normalized camera features (0 = the paper's five losses)
    w_screen: float = 0.0  # L_screen, subject points on screen (0 = the paper's five losses);
    # ramped from 0 with the schedules: before the camera distance is learnt, a camera far
    # away (every point at the centre) is L_screen's easy way down (docs/training.md)
    w_motion: float = 0.0  # L_motion, change since frame 0 in the inspector's units (0 = off)
    w_size: float = 0.0  # L_size, log occupancy of every shot size's ROI (0 = off)
    teacher_start: float = 0.7
    teacher_end: float = 1.0
    teacher_forcing: bool = True  # False: the decoder always gets the encoder's tokens (ablation)
    mask_start: float = 0.1
    mask_end: float = 0.8
    noise_start: float = 1.0
    noise_end: float = 0.0
    lr_schedule: str = "constant"  # or "cosine"
    field_dropout: float = 0.0
    val_every: int = 200  # optimizer steps between validations
    patience: int = 10  # validations without improvement before early stop
    precision: str = "auto"  # "auto" (train/precision.py: bf16 where it is faster), "32-true",
    # "bf16-mixed" (CPU autocast / CUDA) or "16-mixed" (CUDA)
    seed: int = 0

    def __post_init__(self):
        object.__setattr__(self, "betas", tuple(self.betas))
        if self.batch_size < 1 or self.max_steps < 1:
            raise InputError("train config: batch_size and max_steps must be >= 1")
        if self.lr_schedule not in ("constant", "cosine"):
            raise InputError(f"train config lr_schedule: got {self.lr_schedule!r}; allowed: constant, cosine")
        if min(self.w_screen, self.w_feat, self.w_motion, self.w_size) < 0:
            raise InputError(f"train config: loss weights must be >= 0 (w_screen {self.w_screen}, "
                             f"w_feat {self.w_feat}, w_motion {self.w_motion}, w_size {self.w_size})")
        check_precision(self.precision, "train config precision")
        if not 0.0 <= self.field_dropout < 1.0:
            raise InputError(f"train config field_dropout: got {self.field_dropout}; expected 0 <= p < 1")

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["betas"] = list(self.betas)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TrainConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        if set(d) - known:
            raise InputError(f"train config: unknown keys {sorted(set(d) - known)}")
        return cls(**d)

    def replace(self, **changes) -> "TrainConfig":
        return dataclasses.replace(self, **changes)
