"""The LensCraft network: a denoising masked autoencoder transformer (paper §3 "Architecture").

Encoder tokens, in this order (``encoder_layout``)::

    [F field queries: 10 high-level, then the low-level fields]
    [T subject frames] [1 VBox] [T camera frames (masked frames -> a learned mask token)]

Its first F outputs, projected to the text encoder's width, are the description embeddings
E_k trained towards the phrase embeddings of the field values (L_clip). The decoder sees only
the 10 high-level embeddings (in text space, projected to the model width) through
cross-attention, plus the subject; its tokens are::

    [T subject frames] [1 VBox] [T camera queries]

and the last T outputs are the camera features. Every token gets a token-type embedding
(``TokenType``); frame tokens get a learned time embedding. Padding (frames beyond a
sequence's length) is one key-padding mask built from the layout, so it lands on exactly the
padded subject and camera tokens (the public code's was shifted by one; see
tests/test_model_network.py).

Shapes: B batch, T frames, F fields, C camera features, D model width, E text width.
"""

from __future__ import annotations

import enum

import torch
import torch.nn as nn
import torch.nn.functional as F

from lenscraft.model.config import ModelConfig
from lenscraft.model.representation import SUBJECT_DIM, VBOX_DIM


class TokenType(enum.IntEnum):
    HIGH = 0
    LOW = 1
    SUBJECT = 2
    VBOX = 3
    CAMERA = 4
    CAMERA_QUERY = 5
    CONDITION = 6


def encoder_layout(n_fields: int, n_frames: int) -> dict[str, slice]:
    """Token index ranges of the encoder sequence (length F + 2T + 1)."""
    f, t = n_fields, n_frames
    return {"fields": slice(0, f), "subject": slice(f, f + t), "vbox": slice(f + t, f + t + 1),
            "camera": slice(f + t + 1, f + 2 * t + 1)}


def decoder_layout(n_frames: int) -> dict[str, slice]:
    """Token index ranges of the decoder sequence (length 2T + 1)."""
    t = n_frames
    return {"subject": slice(0, t), "vbox": slice(t, t + 1), "camera": slice(t + 1, 2 * t + 1)}


def padding_mask(frame_valid: torch.Tensor, layout: dict[str, slice]) -> torch.Tensor:
    """Key-padding mask (B, N), True = ignore this token, from frame_valid (B, T) bool:
    the subject and camera tokens of invalid frames; never a field or VBox token."""
    b, t = frame_valid.shape
    n = max(s.stop for s in layout.values())
    pad = torch.zeros(b, n, dtype=torch.bool, device=frame_valid.device)
    for name in ("subject", "camera"):
        pad[:, layout[name]] = ~frame_valid
    return pad


class Attention(nn.Module):
    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.n_heads, self.dropout = cfg.n_heads, cfg.dropout
        self.q = nn.Linear(cfg.d_model, cfg.d_model)
        self.kv = nn.Linear(cfg.d_model, 2 * cfg.d_model)
        self.proj = nn.Linear(cfg.d_model, cfg.d_model)

    def forward(self, x, ctx, key_pad=None):
        """x (B, Nq, D) attends to ctx (B, Nk, D); key_pad (B, Nk) True = ignore."""
        b, nq, d = x.shape
        h = self.n_heads
        q = self.q(x).view(b, nq, h, d // h).transpose(1, 2)  # (B, h, Nq, d/h)
        k, v = self.kv(ctx).view(b, ctx.shape[1], 2, h, d // h).permute(2, 0, 3, 1, 4)
        mask = None if key_pad is None else ~key_pad[:, None, None, :]  # True = attend
        y = F.scaled_dot_product_attention(q, k, v, attn_mask=mask,
                                           dropout_p=self.dropout if self.training else 0.0)
        return self.proj(y.transpose(1, 2).reshape(b, nq, d))


class Block(nn.Module):
    """Pre-LN transformer block: self-attention, optional cross-attention, MLP."""

    def __init__(self, cfg: ModelConfig, cross: bool):
        super().__init__()
        self.ln1, self.attn = nn.LayerNorm(cfg.d_model), Attention(cfg)
        self.cross = cross
        if cross:
            self.ln_x, self.xattn = nn.LayerNorm(cfg.d_model), Attention(cfg)
        self.ln2 = nn.LayerNorm(cfg.d_model)
        self.mlp = nn.Sequential(nn.Linear(cfg.d_model, cfg.d_mlp), nn.GELU(),
                                 nn.Linear(cfg.d_mlp, cfg.d_model), nn.Dropout(cfg.dropout))

    def forward(self, x, key_pad=None, memory=None):
        h = self.ln1(x)
        x = x + self.attn(h, h, key_pad)
        if self.cross:
            x = x + self.xattn(self.ln_x(x), memory)
        return x + self.mlp(self.ln2(x))


class LensCraftNet(nn.Module):
    """Encoder (trajectory -> description embeddings) and decoder (high-level embeddings +
    subject -> trajectory). Holds weights only; schedules, masking and losses live elsewhere."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.cfg = cfg
        d = cfg.d_model
        self.type_emb = nn.Embedding(len(TokenType), d)
        self.time_emb = nn.Embedding(cfg.max_frames, d)
        self.field_query = nn.Parameter(0.02 * torch.randn(cfg.n_fields, d))
        self.subject_in = nn.Linear(SUBJECT_DIM, d)
        self.vbox_in = nn.Linear(VBOX_DIM, d)
        self.camera_in = nn.Linear(cfg.camera_dim, d)
        self.mask_token = nn.Parameter(0.02 * torch.randn(d))
        self.encoder = nn.ModuleList(Block(cfg, cross=False) for _ in range(cfg.n_enc_layers))
        self.enc_ln = nn.LayerNorm(d)
        self.token_head = nn.Linear(d, cfg.text_dim)  # model width -> text space
        self.cond_in = nn.Linear(cfg.text_dim, d)  # text space -> model width (decoder)
        self.cond_field = nn.Parameter(0.02 * torch.randn(cfg.n_high, d))
        self.camera_query = nn.Parameter(0.02 * torch.randn(d))
        self.decoder = nn.ModuleList(Block(cfg, cross=True) for _ in range(cfg.n_dec_layers))
        self.dec_ln = nn.LayerNorm(d)
        self.camera_out = nn.Linear(d, cfg.camera_dim)
        # Small embeddings (as nanoGPT's 0.02): torch's N(0, 1) default would drown the
        # inputs and the text condition under constant type vectors of norm ~sqrt(d).
        for emb in (self.type_emb, self.time_emb):
            nn.init.normal_(emb.weight, std=0.02)

    def _subject_tokens(self, subject, vbox):
        t = subject.shape[1]
        pos = self.time_emb.weight[:t]
        s = self.subject_in(subject) + pos + self.type_emb.weight[TokenType.SUBJECT]
        v = self.vbox_in(vbox)[:, None] + self.type_emb.weight[TokenType.VBOX]
        return s, v, pos

    def encode(self, camera, subject, vbox, camera_visible, frame_valid):
        """camera (B, T, C), subject (B, T, 5), vbox (B, 9) normalized features;
        camera_visible (B, T) bool (False = masked: the mask token replaces the frame);
        frame_valid (B, T) bool (False = padding). Returns embeddings (B, F, E)."""
        b, t, _ = camera.shape
        if t > self.cfg.max_frames:
            raise ValueError(f"{t} frames > max_frames {self.cfg.max_frames}")
        cfg = self.cfg
        s, v, pos = self._subject_tokens(subject, vbox)
        cam = torch.where(camera_visible[..., None], self.camera_in(camera), self.mask_token)
        cam = cam + pos + self.type_emb.weight[TokenType.CAMERA]
        types = torch.full((cfg.n_fields,), int(TokenType.LOW), device=camera.device)
        types[: cfg.n_high] = int(TokenType.HIGH)
        q = (self.field_query + self.type_emb(types)).expand(b, -1, -1)
        x = torch.cat([q, s, v, cam], dim=1)  # (B, F + 2T + 1, D), see encoder_layout
        pad = padding_mask(frame_valid, encoder_layout(cfg.n_fields, t))
        for block in self.encoder:
            x = block(x, pad)
        return self.token_head(self.enc_ln(x[:, : cfg.n_fields]))

    def decode(self, condition, subject, vbox, frame_valid):
        """condition (B, 10, E) high-level embeddings in text space; subject, vbox, frame_valid
        as in ``encode``. Returns camera features (B, T, C)."""
        b, t, _ = subject.shape
        s, v, pos = self._subject_tokens(subject, vbox)
        cam = (self.camera_query + pos + self.type_emb.weight[TokenType.CAMERA_QUERY]).expand(b, -1, -1)
        x = torch.cat([s, v, cam], dim=1)  # (B, 2T + 1, D), see decoder_layout
        mem = self.cond_in(condition) + self.cond_field + self.type_emb.weight[TokenType.CONDITION]
        pad = padding_mask(frame_valid, decoder_layout(t))
        for block in self.decoder:
            x = block(x, pad, mem)
        return self.camera_out(self.dec_ln(x[:, decoder_layout(t)["camera"]]))

    def num_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())
