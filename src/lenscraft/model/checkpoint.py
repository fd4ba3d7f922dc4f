"""Shipped weights: one safetensors file holding the network's tensors, the high- and
low-level phrase embeddings (``phrases.flat``), and in its metadata header the model config,
the feature normalization, the phrase fields, the text encoder id and the hashes of the
vocabulary and phrase table it was trained with. Loading checks all of these before any
compute, so that a checkpoint made for other settings is refused with an ``InputError``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError
from lenscraft.files import WEIGHTS_DIR
from lenscraft.language.captions import phrase_table_hash
from lenscraft.language.vocabulary import vocabulary_hash
from lenscraft.model.config import ModelConfig
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.model.representation import Normalization


def _low_phrase_hash() -> str:
    try:
        from lenscraft.language.instruction import low_level_phrase_hash
    except ImportError:
        return "none"
    return low_level_phrase_hash()


FORMAT = "lenscraft.model"
VERSION = "1"
DEFAULT_WEIGHTS = WEIGHTS_DIR / "model_small.safetensors"
#: environment variable naming the model engine's weights instead of the shipped ones
WEIGHTS_ENV = "LENSCRAFT_MODEL_WEIGHTS"


def default_path() -> Path:
    """``$LENSCRAFT_MODEL_WEIGHTS`` when set, else the shipped small weights."""
    import os

    env = os.environ.get(WEIGHTS_ENV)
    return Path(env) if env else DEFAULT_WEIGHTS


@dataclass
class Checkpoint:
    """A loaded model: network (eval mode), phrases, normalization and what it was trained on."""

    net: LensCraftNet
    phrases: PhraseTable
    normalization: Normalization
    info: dict  # training facts: fps, n_frames, samples, steps, text encoder id, hashes

    @property
    def config(self) -> ModelConfig:
        return self.net.cfg


def save(path: str | Path, net: LensCraftNet, phrases: PhraseTable, normalization: Normalization,
         info: dict | None = None) -> Path:
    """Write ``path`` (.safetensors) atomically."""
    from safetensors.torch import save

    from lenscraft.trajectory import write_text_atomic

    path = Path(path)
    tensors = {f"net.{k}": v.detach().cpu().contiguous() for k, v in net.state_dict().items()}
    tensors["phrases.flat"] = phrases.flat.float().contiguous()
    meta = {
        "format": FORMAT, "version": VERSION,
        "config": json.dumps(net.cfg.to_dict()),
        "normalization": json.dumps(normalization.to_dict()),
        "phrases": json.dumps(phrases.state()),
        "text_encoder": phrases.encoder_id,
        "vocabulary_hash": vocabulary_hash(),
        "phrase_table_hash": phrase_table_hash(),
        "low_phrase_hash": _low_phrase_hash(),
        "info": json.dumps(info or {}),
    }
    return write_text_atomic(path, save(tensors, metadata=meta))


def weights_from_env(path: Path) -> bool:
    import os

    return os.environ.get(WEIGHTS_ENV) == str(path)


def load(path: str | Path | None = None) -> Checkpoint:
    """Load a checkpoint (default: the shipped ``small`` weights). ``InputError`` when the file
    is missing, not a LensCraft model, or made for another vocabulary / phrase table /
    network shape."""
    from safetensors import safe_open

    path = Path(path) if path is not None else default_path()
    if not path.is_file():
        raise InputError(f"model weights: {path} does not exist"
                         + (f" (named by ${WEIGHTS_ENV})" if weights_from_env(path) else "")
                         + ("; train with `lenscraft train` or reinstall LensCraft" if path == DEFAULT_WEIGHTS else ""))
    try:
        with safe_open(str(path), framework="pt") as fh:
            meta = fh.metadata() or {}
            tensors = {k: fh.get_tensor(k) for k in fh.keys()}
    except Exception as err:  # safetensors raises its own error types for a bad header
        raise InputError(f"model weights: {path} is not a safetensors file ({err})") from None
    if meta.get("format") != FORMAT or meta.get("version") != VERSION:
        raise InputError(f"model weights: {path} is not a {FORMAT} v{VERSION} checkpoint "
                         f"(format={meta.get('format')!r}, version={meta.get('version')!r})")
    checks = [("vocabulary_hash", vocabulary_hash()), ("phrase_table_hash", phrase_table_hash())]
    if json.loads(meta.get("config", "{}")).get("low_fields"):
        checks.append(("low_phrase_hash", _low_phrase_hash()))
    for key, now in checks:
        if meta.get(key) != now:
            raise InputError(f"model weights: {path} was trained with {key} {meta.get(key)!r} but this "
                             f"LensCraft has {now!r}; retrain with `lenscraft train`")
    cfg = ModelConfig.from_dict(json.loads(meta["config"]))
    ph = json.loads(meta["phrases"])
    flat = tensors.pop("phrases.flat").numpy()
    sizes = np.cumsum([len(v) for v in ph["values"]])[:-1]
    phrases = PhraseTable(ph["fields"], ph["values"], np.split(flat, sizes), ph.get("encoder_id", "unknown"))
    if len(phrases.fields) != cfg.n_fields:
        raise InputError(f"model weights: {path} has {len(phrases.fields)} phrase fields for {cfg.n_fields} tokens")
    net = LensCraftNet(cfg)
    state = {k[4:]: v for k, v in tensors.items() if k.startswith("net.")}
    try:
        net.load_state_dict(state, strict=True)
    except RuntimeError as err:
        raise InputError(f"model weights: {path} does not fit its own config: {err}") from None
    net.eval()
    return Checkpoint(net, phrases, Normalization.from_dict(json.loads(meta["normalization"])),
                      json.loads(meta.get("info", "{}")))
