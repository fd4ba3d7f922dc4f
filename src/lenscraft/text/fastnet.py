"""NumPy inference of the translator's two networks: the frozen MiniLM encoder (a 6-layer
BERT) and ``TranslatorNet`` (translator.py), from the same safetensors files.

Why: importing torch and transformers costs ~9 s of a fresh ``lenscraft translate`` call
on this CPU, the forward pass of one prompt ~10 ms. This path imports only numpy,
``tokenizers`` (Rust) and ``safetensors``; it computes in float32 what torch computes in
float32 (tests/test_translator.py compares the two), so the torch path is only needed to
train.
"""

from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path

import numpy as np

from lenscraft.text.encoders import MAX_TOKENS

_SQRT2 = math.sqrt(2.0)
_BLAS: list = []


@contextlib.contextmanager
def one_blas_thread():
    """Run the matrix products on one BLAS thread: for one prompt's small matrices,
    OpenBLAS's threads cost more than they give (measured: 11 ms on one thread, 80-1000
    ms on two, on a loaded 2-core machine). threadpoolctl when installed, else no-op."""
    if not _BLAS:
        try:
            from threadpoolctl import ThreadpoolController

            _BLAS.append(ThreadpoolController())
        except ImportError:
            _BLAS.append(None)
    ctl = _BLAS[0]
    if ctl is None or os.environ.get("LENSCRAFT_BLAS_THREADS"):
        yield
        return
    with ctl.limit(limits=1, user_api="blas"):
        yield


def _layer_norm(x: np.ndarray, w: np.ndarray, b: np.ndarray, eps: float) -> np.ndarray:
    mu = x.mean(-1, keepdims=True)
    var = ((x - mu) ** 2).mean(-1, keepdims=True)
    return (x - mu) / np.sqrt(var + eps) * w + b


def _erf(x: np.ndarray) -> np.ndarray:
    """erf to 1.5e-7 absolute (Abramowitz-Stegun 7.1.26): numpy has no erf."""
    s = np.sign(x)
    a = np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t
                + 0.254829592) * t * np.exp(-a * a)
    return (s * y).astype(x.dtype)


def _gelu(x: np.ndarray) -> np.ndarray:
    """The exact (erf) GELU of BERT and of torch's nn.GELU."""
    return 0.5 * x * (1.0 + _erf(x / np.float32(_SQRT2)))


def _softmax(x: np.ndarray) -> np.ndarray:
    x = x - x.max(-1, keepdims=True)
    e = np.exp(x)
    return e / e.sum(-1, keepdims=True)


def _attention(q, k, v, n_heads: int, key_mask: np.ndarray) -> np.ndarray:
    """Multi-head attention on projected (B, Lq, d), (B, Lk, d), (B, Lk, d); key_mask
    (B, Lk) True on real tokens. -> (B, Lq, d)."""
    B, Lq, d = q.shape
    Lk = k.shape[1]
    h = d // n_heads
    q = q.reshape(B, Lq, n_heads, h).transpose(0, 2, 1, 3)
    k = k.reshape(B, Lk, n_heads, h).transpose(0, 2, 3, 1)
    v = v.reshape(B, Lk, n_heads, h).transpose(0, 2, 1, 3)
    scores = (q @ k) / np.float32(math.sqrt(h))                       # (B, H, Lq, Lk)
    scores = np.where(key_mask[:, None, None, :], scores, np.float32(-1e30))
    return (_softmax(scores) @ v).transpose(0, 2, 1, 3).reshape(B, Lq, d)


class MiniLM:
    """all-MiniLM-L6-v2 token features in NumPy: ``encode_tokens`` as ``TextEncoder``'s."""

    id = "minilm-l6-v2"
    precision = "numpy"  # cache keys of token features (training.token_features)
    token_dim = 384
    n_heads = 12
    eps = 1e-12

    def __init__(self, folder: str | Path) -> None:
        from safetensors.numpy import load_file
        from tokenizers import Tokenizer

        folder = Path(folder)
        self.tokenizer = Tokenizer.from_file(str(folder / "tokenizer.json"))
        self.tokenizer.no_padding()
        self.tokenizer.enable_truncation(MAX_TOKENS)
        w = load_file(str(folder / "model.safetensors"))
        self.w = {k: v for k, v in w.items() if v.dtype == np.float32}
        n = 0
        while f"encoder.layer.{n}.attention.self.query.weight" in self.w:
            n += 1
        self.n_layers = n
        # one (384, 3 x 384) product for query, key and value; weights stored transposed
        for i in range(n):
            p = f"encoder.layer.{i}.attention.self."
            self.w[p + "qkv.weight"] = np.ascontiguousarray(np.concatenate(
                [self.w[p + x + ".weight"] for x in ("query", "key", "value")]).T)
            self.w[p + "qkv.bias"] = np.concatenate([self.w[p + x + ".bias"] for x in ("query", "key", "value")])
            for name in ("attention.output.dense", "intermediate.dense", "output.dense"):
                key = f"encoder.layer.{i}.{name}.weight"
                self.w[key + ".T"] = np.ascontiguousarray(self.w[key].T)

    def vocab(self) -> set[str]:
        return set(self.tokenizer.get_vocab())

    def n_tokens(self, text: str) -> int:
        """Token count of ``text`` without truncation ([CLS] and [SEP] included)."""
        self.tokenizer.no_truncation()
        try:
            return len(self.tokenizer.encode(text).ids)
        finally:
            self.tokenizer.enable_truncation(MAX_TOKENS)

    def encode_tokens(self, texts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """(features (N, L, 384) float32, zero past each text's end; mask (N, L) bool)."""
        encs = self.tokenizer.encode_batch(list(texts))
        L = max((len(e.ids) for e in encs), default=0)
        ids = np.zeros((len(encs), L), np.int64)
        mask = np.zeros((len(encs), L), bool)
        for i, e in enumerate(encs):
            ids[i, :len(e.ids)] = e.ids
            mask[i, :len(e.ids)] = True
        w = self.w
        x = (w["embeddings.word_embeddings.weight"][ids]
             + w["embeddings.position_embeddings.weight"][:L][None]
             + w["embeddings.token_type_embeddings.weight"][0])
        x = _layer_norm(x, w["embeddings.LayerNorm.weight"], w["embeddings.LayerNorm.bias"], self.eps)
        for i in range(self.n_layers):
            p = f"encoder.layer.{i}."

            def lin(x, name, p=p):
                return x @ w[p + name + ".weight.T"] + w[p + name + ".bias"]

            qkv = x @ w[p + "attention.self.qkv.weight"] + w[p + "attention.self.qkv.bias"]
            d = qkv.shape[-1] // 3
            a = _attention(qkv[..., :d], qkv[..., d:2 * d], qkv[..., 2 * d:], self.n_heads, mask)
            x = _layer_norm(x + lin(a, "attention.output.dense"),
                            w[p + "attention.output.LayerNorm.weight"],
                            w[p + "attention.output.LayerNorm.bias"], self.eps)
            f = lin(_gelu(lin(x, "intermediate.dense")), "output.dense")
            x = _layer_norm(x + f, w[p + "output.LayerNorm.weight"], w[p + "output.LayerNorm.bias"],
                            self.eps)
        return (x * mask[..., None]).astype(np.float32), mask


class FieldNet:
    """``TranslatorNet`` (translator.py) in NumPy: token features -> per-field logits."""

    def __init__(self, state: dict[str, np.ndarray], n_heads: int, n_layers: int) -> None:
        self.w = {k: np.asarray(v, np.float32) for k, v in state.items()}
        self.n_heads = n_heads
        self.n_layers = n_layers
        self.n_fields = sum(1 for k in self.w if k.startswith("heads.") and k.endswith(".weight"))

    def _mha(self, prefix: str, q, kv, mask) -> np.ndarray:
        w = self.w
        W, b = w[prefix + "in_proj_weight"], w[prefix + "in_proj_bias"]
        d = q.shape[-1]
        a = _attention(q @ W[:d].T + b[:d], kv @ W[d:2 * d].T + b[d:2 * d],
                       kv @ W[2 * d:].T + b[2 * d:], self.n_heads, mask)
        return a @ w[prefix + "out_proj.weight"].T + w[prefix + "out_proj.bias"]

    def __call__(self, feats: np.ndarray, mask: np.ndarray) -> list[np.ndarray]:
        w = self.w
        L = feats.shape[1]
        x = feats @ w["proj.weight"].T + w["proj.bias"] + w["pos.weight"][:L]
        for i in range(self.n_layers):
            p = f"encoder.layers.{i}."
            h = _layer_norm(x, w[p + "norm1.weight"], w[p + "norm1.bias"], 1e-5)
            x = x + self._mha(p + "self_attn.", h, h, mask)
            h = _layer_norm(x, w[p + "norm2.weight"], w[p + "norm2.bias"], 1e-5)
            h = np.maximum(h @ w[p + "linear1.weight"].T + w[p + "linear1.bias"], 0.0)
            x = x + h @ w[p + "linear2.weight"].T + w[p + "linear2.bias"]
        x = _layer_norm(x, w["norm.weight"], w["norm.bias"], 1e-5)
        q = np.broadcast_to(w["queries"], (len(x),) + w["queries"].shape)
        h = q + self._mha("attn.", q, x, mask)
        m = _layer_norm(h, w["mlp.0.weight"], w["mlp.0.bias"], 1e-5)
        m = m @ w["mlp.1.weight"].T + w["mlp.1.bias"]
        m = _gelu(m) @ w["mlp.3.weight"].T + w["mlp.3.bias"]
        h = h + m
        return [h[:, f] @ w[f"heads.{f}.weight"].T + w[f"heads.{f}.bias"] for f in range(self.n_fields)]

    def probs(self, feats: np.ndarray, mask: np.ndarray) -> list[np.ndarray]:
        """Per-field distributions [(N, n_f)] float64."""
        return [_softmax(lg.astype(np.float64)) for lg in self(feats, mask)]
