"""Weightless training schedules (paper appendix "Implementation Details"), stepped once per
optimizer step: teacher forcing 0.7 -> 1.0, mask ratio 0.1 -> 0.8, noise 1.0 -> 0.0."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class LinearSchedule:
    """``value(step)`` goes linearly from ``start`` (step 0) to ``end`` (step ``n_steps``)
    and stays there."""

    start: float
    end: float
    n_steps: int

    def fraction(self, step: int) -> float:
        """How far through the schedule ``step`` is, in [0, 1]."""
        return min(max(step / max(self.n_steps, 1), 0.0), 1.0)

    def __call__(self, step: int) -> float:
        return self.start + (self.end - self.start) * self.fraction(step)


def sample_visible(frame_valid: torch.Tensor, mask_ratio: float, generator=None) -> torch.Tensor:
    """Which camera frames the encoder sees, (B, T) bool: each valid frame is masked with
    probability ``mask_ratio`` (padded frames are never visible)."""
    u = torch.rand(frame_valid.shape, generator=generator, device=frame_valid.device)
    return (u >= mask_ratio) & frame_valid


def add_noise(camera: torch.Tensor, visible: torch.Tensor, std: float, generator=None) -> torch.Tensor:
    """Gaussian noise of ``std`` (in normalized feature units) on the visible frames of
    camera features (B, T, C)."""
    if std <= 0:
        return camera
    noise = torch.randn(camera.shape, generator=generator, device=camera.device, dtype=camera.dtype)
    return camera + std * noise * visible[..., None]
