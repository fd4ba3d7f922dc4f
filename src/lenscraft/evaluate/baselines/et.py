"""E.T.-style baseline: DIRECTOR variant C (Courant et al., "E.T. the Exceptional
Trajectories", ECCV 2024), reimplemented from the paper's description.

- data: per frame the camera in the scene frame (metres): position (3) + 6D rotation (6);
  conditioning: the caption's text *tokens* (MiniLM here; CLIP ViT-B/32 in E.T.) and the
  subject's centre track (3 per frame) -- a point, no volume, as E.T.'s characters.
- network: a diffusion transformer whose frame tokens (camera + subject centre + sinusoidal
  frame position) self-attend and cross-attend to [noise-level token, text tokens]
  (variant C: conditioning through cross-attention; paper size width 512, 8 blocks).
- diffusion: EDM (Karras et al. 2022) preconditioning and loss weighting, training noise
  ln(sigma) ~ N(-1.2, 1.2^2), deterministic 2nd-order Heun sampler with 10 steps
  (rho = 7, sigma in [0.002, 80]), classifier-free guidance 1.4 (text dropped 10% of the
  time in training; the subject track is always kept).

Shapes: B batch, T frames, L text tokens, W width.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import torch
from torch import nn

from lenscraft.errors import InputError
from lenscraft.evaluate.baselines.common import (
    ChannelStats,
    CrossBlock,
    TimeEmbedding,
    frame_positions,
    from_scene,
    quat_from_rot6d,
    rot6d_from_quat,
    scene_frame,
    to_scene,
)
from lenscraft.evaluate.text_features import TEXT_DIM, token_embeddings
from lenscraft.geometry.lens import DEFAULT_FOCAL_MM

X_DIM = 9


@dataclass(frozen=True)
class ETConfig:
    name: str = "paper"
    width: int = 512
    blocks: int = 8
    heads: int = 8
    mlp: int = 2048
    dropout: float = 0.1
    text_dim: int = TEXT_DIM
    sigma_data: float = 1.0  # data are z-scored per channel
    p_mean: float = -1.2
    p_std: float = 1.2
    sigma_min: float = 0.002
    sigma_max: float = 80.0
    rho: float = 7.0
    steps: int = 10
    guidance: float = 1.4
    cond_drop: float = 0.1


ET_PRESETS = {
    "paper": ETConfig(),
    "small": ETConfig(name="small", width=128, blocks=4, heads=4, mlp=512, dropout=0.0),
    "tiny": ETConfig(name="tiny", width=32, blocks=1, heads=2, mlp=64, dropout=0.0),
}


class ETNet(nn.Module):
    """The raw network F of EDM: (c_in x, c_noise, conditioning) -> (B, T, 9)."""

    def __init__(self, cfg: ETConfig):
        super().__init__()
        self.cfg = cfg
        w = cfg.width
        self.inp = nn.Linear(X_DIM, w)
        self.subj = nn.Linear(3, w)
        self.time = TimeEmbedding(w)
        self.text = nn.Linear(cfg.text_dim, w)
        self.null_text = nn.Parameter(torch.zeros(1, 1, w))
        self.blocks = nn.ModuleList(CrossBlock(w, cfg.heads, cfg.mlp, cfg.dropout) for _ in range(cfg.blocks))
        self.norm = nn.LayerNorm(w)
        self.out = nn.Linear(w, X_DIM)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def forward(self, x, c_noise, subj, text, text_pad, drop):
        """x (B, T, 9) scaled noisy sample; c_noise (B,); subj (B, T, 3); text (B, L, E);
        text_pad (B, L) True = padding; drop (B,) True = unconditional (null text)."""
        b, t, _ = x.shape
        temb = self.time(c_noise)  # (B, W)
        h = self.inp(x) + self.subj(subj) + frame_positions(t, self.cfg.width, x.device) + temb[:, None]
        txt = self.text(text)
        txt = torch.where(drop[:, None, None], self.null_text.expand_as(txt), txt)
        pad = text_pad | drop[:, None]
        pad = pad.clone()
        pad[:, 0] = False  # the null text keeps one visible token
        ctx = torch.cat([temb[:, None], txt], dim=1)  # (B, 1 + L, W)
        ctx_pad = torch.cat([torch.zeros(b, 1, dtype=torch.bool, device=x.device), pad], dim=1)
        for blk in self.blocks:
            h = blk(h, ctx, ctx_pad)
        return self.out(self.norm(h))


class ETStyle:
    """The E.T.-style engine: network + EDM (weightless algorithms) + normalization stats."""

    kind = "et"

    def __init__(self, cfg: ETConfig, stats_x: ChannelStats | None = None, stats_s: ChannelStats | None = None):
        self.cfg = cfg
        self.net = ETNet(cfg)
        self.stats_x, self.stats_s = stats_x, stats_s

    # --- data -------------------------------------------------------------------------
    @staticmethod
    def represent(shots) -> tuple[np.ndarray, np.ndarray]:
        """Camera (B, T, 9) and subject centre (B, T, 3) in the scene frame."""
        origin, rot = scene_frame(shots.subject_center, shots.subject_yaw)
        pos = to_scene(shots.position, origin, rot)
        x = np.concatenate([pos, rot6d_from_quat(shots.rotation, rot)], axis=-1)
        return x, to_scene(shots.subject_center, origin, rot)

    def fit_stats(self, shots) -> None:
        x, s = self.represent(shots)
        self.stats_x, self.stats_s = ChannelStats.fit(x), ChannelStats.fit(s)

    def prepare(self, shots, captions) -> dict[str, torch.Tensor]:
        x, s = self.represent(shots)
        tok, mask = token_embeddings(captions)
        return {
            "x": torch.from_numpy(self.stats_x.norm(x).astype(np.float32)),
            "subj": torch.from_numpy(self.stats_s.norm(s).astype(np.float32)),
            "text": torch.from_numpy(tok), "text_pad": torch.from_numpy(~mask),
        }

    # --- EDM --------------------------------------------------------------------------
    def denoise(self, x, sigma, batch, drop):
        """EDM's D(x; sigma) (eq. 7 of Karras et al.): (B, T, 9)."""
        sd = self.cfg.sigma_data
        s = sigma.reshape(-1, 1, 1)
        c_skip = sd**2 / (s**2 + sd**2)
        c_out = s * sd / torch.sqrt(s**2 + sd**2)
        c_in = 1.0 / torch.sqrt(s**2 + sd**2)
        f = self.net(c_in * x, torch.log(sigma) / 4.0, batch["subj"], batch["text"], batch["text_pad"], drop)
        return c_skip * x + c_out * f

    def loss(self, batch, generator=None) -> torch.Tensor:
        y = batch["x"]
        b = len(y)
        ln_sigma = self.cfg.p_mean + self.cfg.p_std * torch.randn(b, generator=generator)
        sigma = ln_sigma.exp()
        noisy = y + sigma.reshape(-1, 1, 1) * torch.randn(y.shape, generator=generator)
        drop = torch.rand(b, generator=generator) < self.cfg.cond_drop
        d = self.denoise(noisy, sigma, batch, drop)
        sd = self.cfg.sigma_data
        weight = (sigma**2 + sd**2) / (sigma * sd) ** 2
        return (weight.reshape(-1, 1, 1) * (d - y) ** 2).mean()

    def sigmas(self, steps: int) -> torch.Tensor:
        """Karras et al. eq. 5: ``steps`` noise levels from sigma_max down, then 0."""
        c = self.cfg
        i = torch.arange(steps, dtype=torch.float64)
        s = (c.sigma_max ** (1 / c.rho) + i / max(steps - 1, 1) * (c.sigma_min ** (1 / c.rho) - c.sigma_max ** (1 / c.rho))) ** c.rho
        return torch.cat([s, torch.zeros(1, dtype=torch.float64)]).float()

    def guided(self, x, sigma, batch, guidance):
        b = len(x)
        if guidance == 1.0:
            return self.denoise(x, sigma, batch, torch.zeros(b, dtype=torch.bool))
        both = {k: torch.cat([v, v]) for k, v in batch.items()}
        drop = torch.cat([torch.zeros(b, dtype=torch.bool), torch.ones(b, dtype=torch.bool)])
        d = self.denoise(torch.cat([x, x]), torch.cat([sigma, sigma]), both, drop)
        cond, uncond = d[:b], d[b:]
        return uncond + guidance * (cond - uncond)

    @torch.no_grad()
    def sample_normalized(self, batch, n_frames: int, seed: int = 0, steps: int | None = None,
                          guidance: float | None = None) -> torch.Tensor:
        """Heun sampler (Karras et al. algorithm 1, no churn) -> (B, T, 9) normalized."""
        steps = self.cfg.steps if steps is None else int(steps)
        guidance = self.cfg.guidance if guidance is None else float(guidance)
        self.net.eval()
        b = len(batch["subj"])
        g = torch.Generator().manual_seed(int(seed))
        t = self.sigmas(steps)
        x = torch.randn((b, n_frames, X_DIM), generator=g) * t[0]
        for i in range(steps):
            s_cur, s_next = t[i], t[i + 1]
            d_cur = (x - self.guided(x, s_cur.expand(b), batch, guidance)) / s_cur
            x_next = x + (s_next - s_cur) * d_cur
            if s_next > 0:
                d_next = (x_next - self.guided(x_next, s_next.expand(b), batch, guidance)) / s_next
                x_next = x + (s_next - s_cur) * 0.5 * (d_cur + d_next)
            x = x_next
        return x

    def generate(self, shots, captions, seed: int = 0, **kw):
        """Camera (position (B, T, 3), rotation (B, T, 4), focal (B, T)) for the subjects of
        ``shots`` (only its subject arrays are read) and ``captions``."""
        if self.stats_x is None:
            raise InputError("E.T.-style baseline: not trained (no normalization statistics)")
        origin, rot = scene_frame(shots.subject_center, shots.subject_yaw)
        subj = to_scene(shots.subject_center, origin, rot)
        tok, mask = token_embeddings(captions)
        batch = {"subj": torch.from_numpy(self.stats_s.norm(subj).astype(np.float32)),
                 "text": torch.from_numpy(tok), "text_pad": torch.from_numpy(~mask)}
        x = self.stats_x.denorm(self.sample_normalized(batch, shots.n_frames, seed, **kw).numpy().astype(np.float64))
        position = from_scene(x[..., :3], origin, rot)
        rotation = quat_from_rot6d(x[..., 3:], rot)
        focal = np.full(position.shape[:2], DEFAULT_FOCAL_MM)  # E.T. has no lens
        return position, rotation, focal

    def config_dict(self) -> dict:
        from dataclasses import asdict

        return asdict(self.cfg)

    @classmethod
    def from_config_dict(cls, d: dict) -> ETStyle:
        return cls(replace(ETConfig(), **d))
