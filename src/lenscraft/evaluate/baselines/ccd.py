"""CCD-style baseline (Jiang et al., "Cinematographic Camera Diffusion Model", Eurographics
2024), reimplemented from the paper's description.

- data: 5 numbers a frame, relative to the subject: the camera position relative to the
  subject's centre in the subject's own frame at that frame (3, metres) and the subject
  centre's position on screen (NDC x, y). The camera is rebuilt from them: placed at the
  relative position, turned to look at the subject, then turned so the subject lands at the
  given screen position. No roll, no lens (focal fixed at 37.52 mm), no volume.
- network: MDM (Tevet et al. 2023): a transformer *encoder* over [one condition token =
  timestep embedding + projected sentence embedding of the caption] + frame tokens
  (sinusoidal positions); it predicts the clean sample x0. Paper size: 4 layers, width 256.
- diffusion: DDPM with 1000 steps, cosine noise schedule (as MDM), ancestral sampling,
  classifier-free guidance 2.0 (caption dropped 10% of the time in training).

Shapes: B batch, T frames, W width.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import torch
from torch import nn

from lenscraft.errors import InputError
from lenscraft.evaluate.baselines.common import ChannelStats, TimeEmbedding, frame_positions
from lenscraft.evaluate.text_features import TEXT_DIM, sentence_embeddings
from lenscraft.geometry.lens import DEFAULT_FOCAL_MM, DEFAULT_SENSOR_MM, project
from lenscraft.geometry.rotations import look_at_matrix, matrix_to_quat, yaw_matrix

X_DIM = 5
NDC_CLIP = 2.0


@dataclass(frozen=True)
class CCDConfig:
    name: str = "paper"
    width: int = 256
    layers: int = 4
    heads: int = 4
    mlp: int = 1024
    dropout: float = 0.1
    text_dim: int = TEXT_DIM
    steps: int = 1000
    guidance: float = 2.0
    cond_drop: float = 0.1


CCD_PRESETS = {
    "paper": CCDConfig(),
    "small": CCDConfig(name="small", width=128, layers=4, heads=4, mlp=512, dropout=0.0),
    "tiny": CCDConfig(name="tiny", width=32, layers=1, heads=2, mlp=64, dropout=0.0, steps=50),
}


def cosine_alphas_cumprod(steps: int, s: float = 0.008) -> torch.Tensor:
    """(steps,) cumulative alpha products of the cosine schedule (Nichol & Dhariwal 2021)."""
    t = torch.arange(steps + 1, dtype=torch.float64) / steps
    f = torch.cos((t + s) / (1 + s) * math.pi / 2) ** 2
    betas = (1 - f[1:] / f[:-1]).clamp(max=0.999)
    return torch.cumprod(1 - betas, 0)


class MDMNet(nn.Module):
    """(x_t (B, T, 5), t (B,), sentence embedding (B, E), drop (B,)) -> x0 (B, T, 5)."""

    def __init__(self, cfg: CCDConfig):
        super().__init__()
        self.cfg = cfg
        w = cfg.width
        self.inp = nn.Linear(X_DIM, w)
        self.time = TimeEmbedding(w)
        self.text = nn.Linear(cfg.text_dim, w)
        layer = nn.TransformerEncoderLayer(w, cfg.heads, cfg.mlp, cfg.dropout, activation="gelu",
                                           batch_first=True)
        self.encoder = nn.TransformerEncoder(layer, cfg.layers, enable_nested_tensor=False)
        self.out = nn.Linear(w, X_DIM)

    def forward(self, x, t, text, drop):
        b, n, _ = x.shape
        cond = self.time(t.float()) + self.text(text) * (~drop).float()[:, None]  # (B, W)
        h = self.inp(x) + frame_positions(n, self.cfg.width, x.device)
        h = self.encoder(torch.cat([cond[:, None], h], dim=1))
        return self.out(h[:, 1:])


class CCDStyle:
    """The CCD-style engine: MDM network + DDPM (weightless) + normalization stats."""

    kind = "ccd"

    def __init__(self, cfg: CCDConfig, stats_x: ChannelStats | None = None):
        self.cfg = cfg
        self.net = MDMNet(cfg)
        self.stats_x = stats_x
        self.alpha_bar = cosine_alphas_cumprod(cfg.steps).float()

    # --- the 5-number representation --------------------------------------------------
    @staticmethod
    def represent(shots) -> np.ndarray:
        """(B, T, 5): camera position in the subject's frame at t (metres), subject centre NDC."""
        subj_from_world = np.swapaxes(yaw_matrix(shots.subject_yaw), -1, -2)  # (B, T, 3, 3)
        rel = np.einsum("btij,btj->bti", subj_from_world, shots.position - shots.subject_center)
        ndc, depth = project(shots.subject_center[:, :, None], shots.position, shots.rotation,
                             shots.focal_length_mm, shots.sensor_mm)
        ndc = np.where(depth[..., None] > 0, ndc, NDC_CLIP)[:, :, 0]
        return np.concatenate([rel, np.clip(np.nan_to_num(ndc, nan=NDC_CLIP), -NDC_CLIP, NDC_CLIP)], -1)

    @staticmethod
    def rebuild(x: np.ndarray, subject_center: np.ndarray, subject_yaw: np.ndarray,
                sensor_mm=DEFAULT_SENSOR_MM):
        """Camera (position, rotation, focal) from 5-number frames ``x`` (B, T, 5)."""
        world_from_subj = yaw_matrix(subject_yaw)
        position = subject_center + np.einsum("btij,btj->bti", world_from_subj, x[..., :3])
        look = look_at_matrix(position, subject_center)  # (B, T, 3, 3), subject at NDC 0
        sensor = np.asarray(sensor_mm, float)
        tan_half = sensor / (2.0 * DEFAULT_FOCAL_MM)  # (2,) tan of half FOV, x and y
        ndc = np.clip(x[..., 3:5], -NDC_CLIP, NDC_CLIP)
        d = np.concatenate([ndc * tan_half, -np.ones(ndc.shape[:-1] + (1,))], -1)  # subject dir, camera
        # offset = a camera looking along d; world_from_camera = look @ offset^T puts the subject at d
        offset = look_at_matrix(np.zeros_like(d), d)
        rotation = matrix_to_quat(np.einsum("btij,btkj->btik", look, offset))
        return position, rotation, np.full(position.shape[:2], DEFAULT_FOCAL_MM)

    def fit_stats(self, shots) -> None:
        self.stats_x = ChannelStats.fit(self.represent(shots))

    def prepare(self, shots, captions) -> dict[str, torch.Tensor]:
        return {"x": torch.from_numpy(self.stats_x.norm(self.represent(shots)).astype(np.float32)),
                "text": torch.from_numpy(sentence_embeddings(captions))}

    # --- DDPM -------------------------------------------------------------------------
    def loss(self, batch, generator=None) -> torch.Tensor:
        x0 = batch["x"]
        b = len(x0)
        t = torch.randint(0, self.cfg.steps, (b,), generator=generator)
        ab = self.alpha_bar[t].reshape(-1, 1, 1)
        noise = torch.randn(x0.shape, generator=generator)
        xt = ab.sqrt() * x0 + (1 - ab).sqrt() * noise
        drop = torch.rand(b, generator=generator) < self.cfg.cond_drop
        return ((self.net(xt, t, batch["text"], drop) - x0) ** 2).mean()

    def _x0(self, xt, t, text, guidance):
        b = len(xt)
        if guidance == 1.0:
            return self.net(xt, t, text, torch.zeros(b, dtype=torch.bool))
        drop = torch.cat([torch.zeros(b, dtype=torch.bool), torch.ones(b, dtype=torch.bool)])
        out = self.net(torch.cat([xt, xt]), torch.cat([t, t]), torch.cat([text, text]), drop)
        return out[b:] + guidance * (out[:b] - out[b:])

    @torch.no_grad()
    def sample_normalized(self, text, n_frames: int, seed: int = 0, steps: int | None = None,
                          guidance: float | None = None) -> torch.Tensor:
        """Ancestral DDPM sampling over every one of the model's steps (or a respaced subset
        of ``steps`` timesteps, for tests) -> (B, T, 5) normalized."""
        guidance = self.cfg.guidance if guidance is None else float(guidance)
        self.net.eval()
        n = self.cfg.steps if steps is None else int(steps)
        ts = torch.linspace(self.cfg.steps - 1, 0, n).round().long().unique_consecutive()
        g = torch.Generator().manual_seed(int(seed))
        b = len(text)
        x = torch.randn((b, n_frames, X_DIM), generator=g)
        for i, t in enumerate(ts):
            ab_t = self.alpha_bar[t]
            ab_prev = self.alpha_bar[ts[i + 1]] if i + 1 < len(ts) else torch.tensor(1.0)
            x0 = self._x0(x, t.expand(b), text, guidance).clamp(-8, 8)
            beta = 1 - ab_t / ab_prev
            # posterior q(x_{t'} | x_t, x0) (Ho et al. 2020 eq. 7, for the strided step t -> t')
            mean = (ab_prev.sqrt() * beta / (1 - ab_t)) * x0 + ((1 - beta).sqrt() * (1 - ab_prev) / (1 - ab_t)) * x
            if i + 1 < len(ts):
                var = beta * (1 - ab_prev) / (1 - ab_t)
                x = mean + var.clamp(min=1e-20).sqrt() * torch.randn(x.shape, generator=g)
            else:
                x = mean
        return x

    def generate(self, shots, captions, seed: int = 0, **kw):
        """Camera (position (B, T, 3), rotation (B, T, 4), focal (B, T)) for the subjects of
        ``shots`` and ``captions``."""
        if self.stats_x is None:
            raise InputError("CCD-style baseline: not trained (no normalization statistics)")
        text = torch.from_numpy(sentence_embeddings(captions))
        x = self.sample_normalized(text, shots.n_frames, seed, **kw).numpy().astype(np.float64)
        return self.rebuild(self.stats_x.denorm(x), shots.subject_center, shots.subject_yaw, shots.sensor_mm)

    def config_dict(self) -> dict:
        from dataclasses import asdict

        return asdict(self.cfg)

    @classmethod
    def from_config_dict(cls, d: dict) -> CCDStyle:
        return cls(replace(CCDConfig(), **d))
