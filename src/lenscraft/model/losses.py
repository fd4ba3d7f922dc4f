"""The five losses (paper §3 "Loss Function"):

    L = L_init + α L_rel + β L_speed + γ L_clip + λ L_cycle,   α=8, β=20, γ=50, λ=5

L_init: discrepancy at frame 0; L_rel: of every frame's offset from frame 0; L_speed: of
frame-to-frame offsets; L_clip: 1 - cos(encoder token, phrase embedding) over the present
high- and low-level fields; L_cycle: 1 - cos(high-level tokens, tokens of the re-encoded
output). The paper sums over frames; we average (over valid frames and present fields), so
that the weights do not depend on the number of frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F

from lenscraft.model.discrepancy import discrepancy, features_to_pose, relative
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.model.schedules import add_noise, sample_visible


@dataclass(frozen=True)
class LossWeights:
    init: float = 1.0
    rel: float = 8.0  # α
    speed: float = 20.0  # β
    clip: float = 50.0  # γ
    cycle: float = 5.0  # λ
    feat: float = 0.0  # not in the paper: MSE of normalized camera features (docs/training.md)


def _masked_mean(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    mask = mask.to(x.dtype)
    return (x * mask).sum() / mask.sum().clamp(min=1.0)


def pose_losses(pred: torch.Tensor, target: torch.Tensor, frame_valid: torch.Tensor, rotation: str):
    """L_init, L_rel, L_speed of camera features pred, target (B, T, C); frame_valid (B, T)."""
    p, m, f = features_to_pose(pred.float(), rotation)
    q, n, g = features_to_pose(target.float(), rotation)
    init = discrepancy(p[:, 0], m[:, 0], f[:, 0], q[:, 0], n[:, 0], g[:, 0]).mean()
    rel = discrepancy(*relative(p, m, f, 0), *relative(q, n, g, 0))
    speed = discrepancy(*relative(p, m, f, None), *relative(q, n, g, None))
    both = frame_valid[:, 1:] & frame_valid[:, :-1]
    return init, _masked_mean(rel, frame_valid[:, 1:]), _masked_mean(speed, both)


def cosine_loss(a: torch.Tensor, b: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    """Mean of 1 - cos over the last axis (…, E), restricted to ``mask`` (…) if given."""
    d = 1.0 - F.cosine_similarity(a.float(), b.float(), dim=-1)
    return d.mean() if mask is None else _masked_mean(d, mask)


def objective(net: LensCraftNet, phrases: PhraseTable, batch: dict, *, teacher: float,
              mask_ratio: float, noise: float, weights: LossWeights = LossWeights(),
              generator=None) -> dict[str, torch.Tensor]:
    """One training forward pass. ``batch``: camera (B, T, C), subject (B, T, 5), vbox (B, 9),
    frame_valid (B, T) bool, codes (B, F) long (-1 missing): the resolved fields, targets of
    the encoder; asked (B, 10) long, optional: the high-level fields as the description gave
    them (missing -> the field's mean embedding), the decoder's text. ``teacher`` is the
    teacher-forcing ratio: the decoder gets ``teacher * text + (1 - teacher) * encoder token``
    (both unit vectors in text space). Returns every loss and their weighted sum under "loss"."""
    cfg = net.cfg
    camera, valid = batch["camera"], batch["frame_valid"]
    visible = sample_visible(valid, mask_ratio, generator)
    tokens = net.encode(add_noise(camera, visible, noise, generator), batch["subject"],
                        batch["vbox"], visible, valid)  # (B, F, E)
    text, present = phrases.targets(batch["codes"][:, : cfg.n_fields])
    clip = cosine_loss(tokens, text, present)
    high = F.normalize(tokens[:, : cfg.n_high].float(), dim=-1)
    asked = batch.get("asked")
    given = text[:, : cfg.n_high] if asked is None else phrases.targets(asked)[0]
    cond = teacher * given + (1.0 - teacher) * high
    pred = net.decode(cond, batch["subject"], batch["vbox"], valid)
    init, rel, speed = pose_losses(pred, camera, valid, cfg.rotation)
    out = {"init": init, "rel": rel, "speed": speed, "clip": clip,
           "feat": _masked_mean(((pred.float() - camera.float()) ** 2).mean(-1), valid)}
    if weights.cycle > 0:
        re = net.encode(pred, batch["subject"], batch["vbox"], valid, valid)[:, : cfg.n_high]
        out["cycle"] = cosine_loss(re, high.detach())
    else:
        out["cycle"] = torch.zeros((), device=camera.device)
    out["loss"] = sum(getattr(weights, k) * out[k] for k in ("init", "rel", "speed", "clip", "cycle", "feat"))
    return out
