"""What the two baselines share: the scene frame, per-channel normalization, transformer
blocks, timestep embeddings, weights files and the subject arrays of one request.

Scene frame: origin at the subject's first-frame ground point, axes turned to its
first-frame heading, **metres** (not size-normalized: E.T. and CCD model a character as a
point of human size and never see a volume; that is part of what the comparison measures).

Shapes: B batch, T frames, L text tokens, W model width, C channels.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from lenscraft.errors import InputError
from lenscraft.geometry.rotations import matrix_to_quat, quat_to_matrix, yaw_matrix

# --------------------------------------------------------------------------- scene frame


def scene_frame(subject_center: np.ndarray, subject_yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """origin (B, 3) and world_from_scene rotation (B, 3, 3) of each sample's scene frame."""
    origin = subject_center[:, 0].copy()
    origin[:, 1] = 0.0
    return origin, yaw_matrix(subject_yaw[:, 0])


def to_scene(points: np.ndarray, origin: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """World points (B, T, 3) -> scene frame (B, T, 3)."""
    return np.einsum("bji,btj->bti", rot, points - origin[:, None])


def from_scene(points: np.ndarray, origin: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Scene points (B, T, 3) -> world (B, T, 3)."""
    return np.einsum("bij,btj->bti", rot, points) + origin[:, None]


def rot6d_from_quat(quat: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """(B, T, 6): first two columns of scene_from_camera for world_from_camera ``quat``."""
    m = np.einsum("bji,btjk->btik", rot, quat_to_matrix(quat))
    return np.concatenate([m[..., 0], m[..., 1]], axis=-1)


def quat_from_rot6d(r6: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rot6d_from_quat` (Gram-Schmidt, Zhou et al. 2019) -> (B, T, 4)."""
    a, b = r6[..., :3], r6[..., 3:]
    x = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-8)
    b = b - np.sum(x * b, axis=-1, keepdims=True) * x
    y = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-8)
    z = np.cross(x, y)
    m = np.stack([x, y, z], axis=-1)  # scene_from_camera
    return matrix_to_quat(np.einsum("bij,btjk->btik", rot, m))


# --------------------------------------------------------------------------- normalization


@dataclass
class ChannelStats:
    """Per-channel mean and std (C,), fitted on training data."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, min_std: float = 1e-3) -> ChannelStats:
        flat = np.asarray(x, np.float64).reshape(-1, x.shape[-1])
        return cls(flat.mean(0), np.maximum(flat.std(0), min_std))

    def norm(self, x):
        return (x - self.mean) / self.std

    def denorm(self, x):
        return x * self.std + self.mean

    def to_dict(self) -> dict:
        return {"mean": np.asarray(self.mean).tolist(), "std": np.asarray(self.std).tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> ChannelStats:
        return cls(np.asarray(d["mean"], np.float64), np.asarray(d["std"], np.float64))


# --------------------------------------------------------------------------- modules


def sinusoid(x: torch.Tensor, dim: int) -> torch.Tensor:
    """Sinusoidal embedding (..., dim) of real values ``x`` (...,) (frame index or noise level)."""
    half = dim // 2
    freqs = torch.exp(-math.log(10000.0) * torch.arange(half, device=x.device, dtype=torch.float32) / half)
    ang = x.float()[..., None] * freqs
    return torch.cat([torch.sin(ang), torch.cos(ang)], dim=-1)


def frame_positions(t: int, dim: int, device=None) -> torch.Tensor:
    """(T, dim) sinusoidal frame positions (any T: no learned table to outgrow)."""
    return sinusoid(torch.arange(t, device=device), dim)


class TimeEmbedding(nn.Module):
    """Noise level / timestep -> (B, W) through a sinusoid and a 2-layer MLP."""

    def __init__(self, width: int):
        super().__init__()
        self.width = width
        self.mlp = nn.Sequential(nn.Linear(width, width), nn.SiLU(), nn.Linear(width, width))

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        return self.mlp(sinusoid(t, self.width))


class CrossBlock(nn.Module):
    """Pre-norm self-attention, cross-attention to a context, MLP."""

    def __init__(self, width: int, heads: int, mlp: int, dropout: float):
        super().__init__()
        self.n1, self.n2, self.n3 = nn.LayerNorm(width), nn.LayerNorm(width), nn.LayerNorm(width)
        self.sa = nn.MultiheadAttention(width, heads, dropout=dropout, batch_first=True)
        self.ca = nn.MultiheadAttention(width, heads, dropout=dropout, batch_first=True)
        self.mlp = nn.Sequential(nn.Linear(width, mlp), nn.GELU(), nn.Dropout(dropout), nn.Linear(mlp, width))

    def forward(self, h, ctx, ctx_pad):  # h (B, T, W), ctx (B, L, W), ctx_pad (B, L) True = ignore
        x = self.n1(h)
        h = h + self.sa(x, x, x, need_weights=False)[0]
        h = h + self.ca(self.n2(h), ctx, ctx, key_padding_mask=ctx_pad, need_weights=False)[0]
        return h + self.mlp(self.n3(h))


# --------------------------------------------------------------------------- weights


def save_weights(path: str | Path, net: nn.Module, meta: dict) -> Path:
    """state_dict + JSON ``meta`` (config, stats, training record) in one safetensors file."""
    from safetensors.torch import save

    from lenscraft.trajectory import write_text_atomic

    state = {k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()}
    return write_text_atomic(path, save(state, metadata={"meta": json.dumps(meta, sort_keys=True)}))


def read_weights(path: str | Path) -> tuple[dict, dict]:
    """(state_dict, meta) of a file written by :func:`save_weights`."""
    from safetensors import safe_open
    from safetensors.torch import load_file

    path = Path(path)
    if not path.is_file():
        raise InputError(f"baseline weights: no file {str(path)!r}")
    with safe_open(str(path), framework="pt") as f:
        meta = json.loads((f.metadata() or {}).get("meta", "{}"))
    return load_file(str(path)), meta


def config_dict(cfg) -> dict:
    return asdict(cfg)


def check_request(engine: str, keyframes, source) -> None:
    """E.T. and CCD condition on text (and E.T. on the subject track) only."""
    if keyframes:
        raise InputError(f"engine {engine!r}: keyframes are not supported by this text-only baseline; "
                         "use engine 'model' or 'simulator'")
    if source is not None:
        raise InputError(f"engine {engine!r}: a source trajectory is not supported by this text-only "
                         "baseline; use engine 'model'")
