"""The embedding table of every field-value phrase, computed once per encoder and cached.

Keys are ``(section, field, value)`` for the 10 high-level fields (phrases from
``language.captions.all_field_phrases()``), followed by the low-level phrases of
``language.instruction`` when that module exists (section ``"low"``). The table is stored
under ``cache_dir()`` in a file named by the encoder id and a hash of every phrase
(``captions.phrase_table_hash()`` + the low-level phrases), so changing a phrase or the
vocabulary invalidates it and training never re-encodes phrases.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from lenscraft.language import captions


def cache_dir() -> Path:
    """Where LensCraft caches derived data: env ``LENSCRAFT_CACHE`` or ~/.cache/lenscraft."""
    return Path(os.environ.get("LENSCRAFT_CACHE") or Path.home() / ".cache" / "lenscraft")


def _low_level_phrases() -> dict[tuple[str, str, str], str]:
    """Low-level (field, value) -> phrase from language/instruction.py, if it exists."""
    try:
        from lenscraft.language import instruction
    except ImportError:
        return {}
    fn = getattr(instruction, "all_low_level_phrases", None) or getattr(instruction, "low_level_phrases", None)
    table = fn() if callable(fn) else getattr(instruction, "LOW_LEVEL_PHRASES", None)
    if not table:
        return {}
    out = {}
    for key, phrase in table.items():
        if isinstance(phrase, dict):  # {field: {value: phrase}}
            for value, text in phrase.items():
                out[("low", str(key), str(value))] = str(text)
        else:  # {(field, value): phrase}
            field, value = key[-2], key[-1]
            out[("low", str(field), str(value))] = str(phrase)
    return out


def all_phrases() -> dict[tuple[str, str, str], str]:
    """Every phrase the model embeds: high-level, then low-level ones."""
    return {**captions.all_field_phrases(), **_low_level_phrases()}


def phrases_hash() -> str:
    low = _low_level_phrases()
    text = captions.phrase_table_hash() + "\n".join(f"{k}={v}" for k, v in sorted(low.items()))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def phrase_embeddings(encoder=None, *, cache: bool = True) -> tuple[list[tuple[str, str, str]], np.ndarray]:
    """(keys, embeddings (K, D) float32, L2-normalized) of every field-value phrase.

    ``encoder``: a TextEncoder or a name for ``get_encoder`` (default "minilm").
    """
    from lenscraft.text.encoders import get_encoder

    if encoder is None or isinstance(encoder, str):
        encoder = get_encoder(encoder or "minilm")
    table = all_phrases()
    keys = list(table)
    path = cache_dir() / f"phrases-{encoder.id}-{phrases_hash()}.npz"
    if cache and path.exists():
        data = np.load(path)
        stored = [tuple(k) for k in json.loads(str(data["keys"]))]
        if stored == keys:
            return keys, data["embeddings"].astype(np.float32)
    emb = encoder.encode([table[k] for k in keys])
    if cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        with open(tmp, "wb") as fh:
            np.savez(fh, keys=np.array(json.dumps(keys)), embeddings=emb)
        os.replace(tmp, path)
    return keys, emb
