"""The paper's pose discrepancy (§3 "Discrepancy Function"), computed on rotation matrices.

    ||C, Ĉ|| = sqrt(sum_i (p_i - p̂_i)^2) + sum_j tan(k (1 - <n(θ̂_j), n(θ_j)>)) + |f - f̂|

with j over the three columns of the rotation matrix (the camera's right, up and back axes:
the "normalized rotation directions"), ``k = π / 4.1`` (REFERENCE.md §1: the paper prints
``tan(π/(4+ε) + 1 - <>)``, which is not zero at equality; the public code's
``tan(π/4.1 · (1 - cos))`` is zero when aligned and finite since ``1 - cos <= 2`` gives an
argument below π/2). The focal term (not in the paper, which drops focal length) is the
absolute difference of normalized log focal lengths.

Offsets between frames (for L_rel and L_speed) are taken in the group: positions subtract,
rotations compose (``R_0^T R_i``), so that the same formula applies.
"""

from __future__ import annotations

import math

import torch

K_TAN = math.pi / 4.1


def rot6d_to_matrix(r: torch.Tensor) -> torch.Tensor:
    """(..., 6) -> (..., 3, 3) by Gram-Schmidt; columns x, y, z (Zhou et al. 2019)."""
    a, b = r[..., :3], r[..., 3:6]
    x = torch.nn.functional.normalize(a, dim=-1, eps=1e-6)
    y = torch.nn.functional.normalize(b - (x * b).sum(-1, keepdim=True) * x, dim=-1, eps=1e-6)
    return torch.stack([x, y, torch.cross(x, y, dim=-1)], dim=-1)


def euler_xyz_to_matrix(e: torch.Tensor) -> torch.Tensor:
    """(..., 3) intrinsic XYZ Euler angles (SciPy "XYZ") -> (..., 3, 3) = Rx @ Ry @ Rz."""
    cx, cy, cz = torch.cos(e).unbind(-1)
    sx, sy, sz = torch.sin(e).unbind(-1)
    o, z = torch.ones_like(cx), torch.zeros_like(cx)
    rx = torch.stack([o, z, z, z, cx, -sx, z, sx, cx], -1).reshape(e.shape[:-1] + (3, 3))
    ry = torch.stack([cy, z, sy, z, o, z, -sy, z, cy], -1).reshape(e.shape[:-1] + (3, 3))
    rz = torch.stack([cz, -sz, z, sz, cz, z, z, z, o], -1).reshape(e.shape[:-1] + (3, 3))
    return rx @ ry @ rz


def features_to_pose(x: torch.Tensor, rotation: str):
    """Camera features (..., C) -> (position (..., 3), rotation matrix (..., 3, 3), log focal (...))."""
    r = x[..., 3:-1]
    m = rot6d_to_matrix(r) if rotation == "6d" else euler_xyz_to_matrix(r)
    return x[..., :3], m, x[..., -1]


def discrepancy(p, m, f, p_hat, m_hat, f_hat) -> torch.Tensor:
    """Pose discrepancy (...,) between poses (p (..., 3), m (..., 3, 3), f (...)) and hats."""
    pos = torch.sqrt(((p - p_hat) ** 2).sum(-1) + 1e-9)
    cos = (m * m_hat).sum(-2)  # (..., 3): cosine between matching columns
    rot = torch.tan(K_TAN * (1.0 - cos.clamp(-1.0, 1.0))).sum(-1)
    return pos + rot + (f - f_hat).abs()


def relative(p, m, f, ref: int | None = 0):
    """Offsets of every frame from frame ``ref`` (ref=0: L_rel), or from the previous frame
    (ref=None: L_speed). Inputs (B, T, ...); outputs for frames 1..T-1."""
    if ref is None:
        return p[:, 1:] - p[:, :-1], m[:, :-1].transpose(-1, -2) @ m[:, 1:], f[:, 1:] - f[:, :-1]
    return (p[:, 1:] - p[:, :1], m[:, :1].transpose(-1, -2) @ m[:, 1:], f[:, 1:] - f[:, :1])
