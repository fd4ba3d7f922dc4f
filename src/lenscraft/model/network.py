"""The LensCraft network: a denoising masked autoencoder transformer (paper §3 "Architecture").

Encoder tokens, in this order (``encoder_layout``)::

    [F field queries: 10 high-level, then the low-level fields]
    [T subject frames] [1 VBox] [T camera frames (masked frames -> a learned mask token)]

Its first F outputs, projected to the text encoder's width, are the description embeddings
E_k trained towards the phrase embeddings of the field values (L_clip). The decoder sees only
the 10 high-level embeddings (in text space, projected to the model width) through
cross-attention, plus the subject; its tokens are::

    [T subject frames] [1 VBox] [T camera queries]

and the last T outputs are the camera features.

Condition readout (``cfg.condition == "readout"``): MiniLM embeds the values of one field
very close together (cosine up to 0.98 between framing values, 0.99 between movement
types; docs/model.md), so one linear projection separates them only slowly. Each condition
token is therefore also read as a distribution over its field's values (softmax of
``READOUT_SCALE`` x cosine to each value's phrase, the phrases held in the ``value_table``
buffer) that weights a learned embedding per value; a field the description leaves open
(``present`` False) gets a learned "open" embedding instead. The token stays in text
space, so encoder tokens (a source, keyframes) feed the same path. Every token gets a token-type embedding
(``TokenType``); frame tokens get a time encoding of their progress through the shot,
``u = t / (n_valid - 1)`` in [0, 1]: ``[u, sin(pi k u), cos(pi k u)]`` for k = 1..8 through
a linear layer (``time_encoding``). A learned per-frame embedding at nanoGPT's 0.02 init
made every camera query nearly the same vector, so the decoder learnt almost no motion in
600 steps (docs/model.md "Time encoding"); a smooth basis of unit amplitude makes a camera
move a low-frequency function of u from the first step, and a shot of another length is the
same curve sampled more or less densely. Padding (frames beyond a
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

from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_values
from lenscraft.model.config import ModelConfig
from lenscraft.model.representation import SUBJECT_DIM, VBOX_DIM

#: Inverse temperature of the condition readout: cosines 0.99 vs 1.0 give odds ~150:1.
READOUT_SCALE = 500.0


#: Frequencies of the time encoding.
TIME_FREQS = 8


def progress(frame_valid: torch.Tensor) -> torch.Tensor:
    """(B, T) bool -> (B, T) each frame's progress u = t / (n_valid - 1) (frames past the
    valid ones get u > 1; they are masked anyway)."""
    b, t = frame_valid.shape
    n = frame_valid.sum(1, keepdim=True).clamp(min=2).to(torch.float32)
    return torch.arange(t, device=frame_valid.device, dtype=torch.float32)[None] / (n - 1)


def encode_progress(u: torch.Tensor) -> torch.Tensor:
    """(...) progress -> (..., 1 + 2 TIME_FREQS): [u, sin(pi k u), cos(pi k u)], k = 1..K."""
    k = torch.arange(1, TIME_FREQS + 1, device=u.device, dtype=torch.float32)
    a = torch.pi * u[..., None] * k
    return torch.cat([u[..., None], torch.sin(a), torch.cos(a)], dim=-1)


def time_encoding(frame_valid: torch.Tensor) -> torch.Tensor:
    """(B, T) bool -> (B, T, 1 + 2 TIME_FREQS) features of each frame's progress."""
    return encode_progress(progress(frame_valid))


def frame_segments(segments: torch.Tensor, seg_valid: torch.Tensor, frame_valid: torch.Tensor):
    """Which segment holds each frame, and how far through it the frame is.

    segments (B, S, SEG_DIM) rows of ``model/condition.py`` (columns 0, 1: the span u0, u1,
    in order), seg_valid (B, S) bool (valid rows first), frame_valid (B, T) -> (rows
    (B, T, SEG_DIM) of the segment holding each frame: the last whose u0 <= u; local
    progress (B, T) in [0, 1] through it)."""
    u = progress(frame_valid)  # (B, T)
    u0, u1 = segments[..., 0].float(), segments[..., 1].float()  # (B, S)
    starts = (u[:, :, None] >= u0[:, None, :] - 1e-6) & seg_valid[:, None, :]
    idx = (starts.sum(-1) - 1).clamp(min=0)  # (B, T)
    rows = torch.gather(segments, 1, idx[..., None].expand(-1, -1, segments.shape[-1]))
    a, b = torch.gather(u0, 1, idx), torch.gather(u1, 1, idx)
    local = ((u - a) / (b - a).clamp(min=1e-6)).clamp(0.0, 1.0)
    return rows, local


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

    def forward(self, x, key_pad=None, memory=None, memory_pad=None):
        h = self.ln1(x)
        x = x + self.attn(h, h, key_pad)
        if self.cross:
            x = x + self.xattn(self.ln_x(x), memory, memory_pad)
        return x + self.mlp(self.ln2(x))


class LensCraftNet(nn.Module):
    """Encoder (trajectory -> description embeddings) and decoder (high-level embeddings +
    subject -> trajectory). Holds weights only; schedules, masking and losses live elsewhere."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.cfg = cfg
        d = cfg.d_model
        self.type_emb = nn.Embedding(len(TokenType), d)
        self.time_in = nn.Linear(1 + 2 * TIME_FREQS, d)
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
        if cfg.condition == "readout":
            sizes = [len(field_values(s, f)) for s, f in HIGH_LEVEL_FIELDS]
            vmax = max(sizes)
            # Filled from the phrase table by set_value_table; saved with the weights.
            self.register_buffer("value_table", torch.zeros(cfg.n_high, vmax, cfg.text_dim))
            self.register_buffer("value_valid", torch.arange(vmax)[None] < torch.tensor(sizes)[:, None])
            self.value_emb = nn.Parameter(0.02 * torch.randn(cfg.n_high, vmax, d))
            self.open_emb = nn.Parameter(0.02 * torch.randn(cfg.n_high, d))
        self.camera_query = nn.Parameter(0.02 * torch.randn(d))
        self.decoder = nn.ModuleList(Block(cfg, cross=True) for _ in range(cfg.n_dec_layers))
        self.dec_ln = nn.LayerNorm(d)
        self.camera_out = nn.Linear(d, cfg.camera_dim)
        if cfg.motion_gate:
            # zero init: every gate starts at 1, the identity (a checkpoint fine-tuned with
            # the gate added starts from its own output)
            self.gate = nn.Linear(cfg.n_high * d, 3)
            nn.init.zeros_(self.gate.weight)
            nn.init.zeros_(self.gate.bias)
        if cfg.shot_language == "v2":
            from lenscraft.model.condition import SEG_DIM

            # segment rows (model/condition.py): tokens of the decoder's memory, and per
            # frame (the row holding the frame + its progress through it) on the camera query
            self.seg_in = nn.Linear(SEG_DIM, d)
            self.seg_type = nn.Parameter(0.02 * torch.randn(d))
            self.seg_frame = nn.Linear(SEG_DIM + 1 + 2 * TIME_FREQS, d)
            # zero init: the per-frame term starts at nothing (random weights on the local
            # progress's sin/cos would add frame-to-frame wobble to every camera query; a
            # fine-tune of v1 weights starts from their camera queries)
            nn.init.zeros_(self.seg_frame.weight)
            nn.init.zeros_(self.seg_frame.bias)
        # Small embeddings (as nanoGPT's 0.02): torch's N(0, 1) default would drown the
        # inputs and the text condition under constant type vectors of norm ~sqrt(d).
        nn.init.normal_(self.type_emb.weight, std=0.02)

    def _subject_tokens(self, subject, vbox, frame_valid):
        pos = self.time_in(time_encoding(frame_valid)).to(subject.dtype)  # (B, T, D)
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
        s, v, pos = self._subject_tokens(subject, vbox, frame_valid)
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

    def set_value_table(self, embeddings) -> None:
        """The phrase embeddings of the high-level field values, [(V_f, E)] in field order
        (``PhraseTable.embeddings[:10]``), into the readout buffers."""
        if self.cfg.condition != "readout":
            return
        self.value_table.zero_()
        for f, e in enumerate(embeddings[: self.cfg.n_high]):
            e = torch.as_tensor(e, dtype=self.value_table.dtype)
            if len(e) != int(self.value_valid[f].sum()):
                raise ValueError(f"value table: field {f} has {len(e)} phrases, the vocabulary {int(self.value_valid[f].sum())}")
            self.value_table[f, : len(e)] = e

    def readout(self, condition, present=None):
        """(B, 10, E) text-space tokens -> (B, 10, D): the learned embedding of the values
        each token is nearest to (soft), or the field's "open" embedding where ``present``
        (B, 10) bool is False."""
        sims = torch.einsum("bfe,fve->bfv", F.normalize(condition.float(), dim=-1), self.value_table)
        p = torch.softmax((READOUT_SCALE * sims).masked_fill(~self.value_valid, float("-inf")), dim=-1)
        val = torch.einsum("bfv,fvd->bfd", p.to(self.value_emb.dtype), self.value_emb)
        if present is not None:
            val = torch.where(present[..., None], val, self.open_emb)
        return val

    def decode(self, condition, subject, vbox, frame_valid, present=None, segments=None,
               seg_valid=None):
        """condition (B, 10, E) high-level embeddings in text space; present (B, 10) bool,
        optional: False where the description leaves the field open (its condition is then
        the field's mean embedding); subject, vbox, frame_valid as in ``encode``;
        segments (B, S, SEG_DIM) and seg_valid (B, S) bool: the segment rows of
        ``model/condition.py``, needed (only) by ``shot_language == "v2"`` weights.
        Returns camera features (B, T, C)."""
        b, t, _ = subject.shape
        s, v, pos = self._subject_tokens(subject, vbox, frame_valid)
        cam = self.camera_query + pos + self.type_emb.weight[TokenType.CAMERA_QUERY]
        mem = self.cond_in(condition) + self.cond_field + self.type_emb.weight[TokenType.CONDITION]
        if self.cfg.condition == "readout":
            mem = mem + self.readout(condition, present)
        high, mem_pad = mem, None
        if self.cfg.shot_language == "v2":
            if segments is None or seg_valid is None:
                raise ValueError("v2 weights decode with segment rows (segments, seg_valid)")
            segments = segments.to(cam.dtype)
            rows, local = frame_segments(segments, seg_valid, frame_valid)
            cam = cam + self.seg_frame(torch.cat([rows, encode_progress(local).to(rows.dtype)], -1))
            mem = torch.cat([mem, self.seg_in(segments) + self.seg_type], dim=1)
            mem_pad = torch.cat([torch.zeros(b, high.shape[1], dtype=torch.bool, device=mem.device),
                                 ~seg_valid], dim=1)
        x = torch.cat([s, v, cam], dim=1)  # (B, 2T + 1, D), see decoder_layout
        pad = padding_mask(frame_valid, decoder_layout(t))
        for block in self.decoder:
            x = block(x, pad, mem, mem_pad)
        out = self.camera_out(self.dec_ln(x[:, decoder_layout(t)["camera"]]))
        return self.gate_motion(out, high) if self.cfg.motion_gate else out

    def gate_motion(self, out, mem):
        """Scale each frame's offset from frame 0 (B, T, C) by three per-shot gates in (0, 2)
        read from the condition memory (B, 10, D): position, rotation features, log focal.
        A gate near 0 holds that part of the pose at its frame-0 value exactly (a static or
        panning camera does not drift; a trucking one does not turn)."""
        g = 2.0 * torch.sigmoid(self.gate(mem.flatten(1))).to(out.dtype)  # (B, 3)
        r = self.cfg.rot_dim
        scale = torch.cat([g[:, :1].expand(-1, 3), g[:, 1:2].expand(-1, r), g[:, 2:3]], dim=-1)  # (B, C)
        first = out[:, :1]
        return first + scale[:, None] * (out - first)

    def num_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())
