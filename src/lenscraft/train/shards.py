"""A LensCraft checkpoint split into shards no larger than a file limit, and put back.

The GPU machine returns at most 8 files of at most 16 MiB (docs/training.md "A GPU run");
the ``paper`` config's checkpoint is 120 MB in fp32. ``write_shards`` splits the tensors of
one ``model.safetensors`` (``lenscraft.model.checkpoint``) over files
``model-00001-of-0000N.safetensors``, each a safetensors file with the checkpoint's whole
metadata header plus ``shard_index``, ``shard_count`` and ``shard_dtype``. When fp32 needs
more shards than allowed, float tensors are stored as fp16 (``shard_dtype`` "float16"; a
tensor beyond fp16's range stays fp32). ``assemble`` reads every shard of a folder, checks
that they belong together, casts fp16 back to fp32 and writes one checkpoint that
``lenscraft.model.checkpoint.load`` (and ``--weights``) reads.

    python -m lenscraft.train.gpu assemble OUT_DIR --out model.safetensors
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import torch

from lenscraft.errors import InputError

MIB = 1024 * 1024
SHARD_NAME = "model-{:05d}-of-{:05d}.safetensors"
SHARD_RE = re.compile(r"model-(\d{5})-of-(\d{5})\.safetensors$")
FP16_MAX = 65504.0
_ENTRY_BYTES = 256  # room for one tensor's entry in a safetensors header (name, dtype, shape, offsets)


def _read(path: Path) -> tuple[dict, dict]:
    from safetensors import safe_open

    with safe_open(str(path), framework="pt") as fh:
        return {k: fh.get_tensor(k) for k in fh.keys()}, dict(fh.metadata() or {})


def _store(t: torch.Tensor, dtype: str) -> torch.Tensor:
    if dtype == "float16" and t.is_floating_point() and float(t.abs().max()) <= FP16_MAX:
        return t.to(torch.float16).contiguous()
    return t.contiguous()


def _pack(tensors: dict, limit: int) -> list[list[str]]:
    """Tensor names in order, greedily grouped so that each group's bytes stay under
    ``limit``."""
    groups, size = [[]], 0
    for name, t in tensors.items():
        n = t.numel() * t.element_size()
        if n > limit:
            raise InputError(f"shards: tensor {name} has {n:,} bytes, more than a shard may hold ({limit:,})")
        if size + n > limit and groups[-1]:
            groups.append([])
            size = 0
        groups[-1].append(name)
        size += n
    return groups


def write_shards(weights: str | Path, out_dir: str | Path, *, max_bytes: int = 16 * MIB,
                 max_shards: int = 6, dtype: str = "auto") -> list[Path]:
    """Split the checkpoint ``weights`` into shards under ``out_dir``.

    max_bytes: the most bytes one shard file may have (header included).
    max_shards: the most shard files; with ``dtype`` "auto", fp16 is used when fp32 would need
        more (and ``InputError`` when fp16 does too).
    dtype: "auto", "float32" or "float16" (how float tensors are stored).
    Returns the shard paths, in order."""
    from safetensors.torch import save

    from lenscraft.trajectory import write_text_atomic

    if dtype not in ("auto", "float32", "float16"):
        raise InputError(f"shards dtype: got {dtype!r}; allowed: auto, float32, float16")
    tensors, meta = _read(Path(weights))
    limit = max_bytes - len(json.dumps(meta)) - 1024 - _ENTRY_BYTES * len(tensors)
    if limit <= 0:
        raise InputError(f"shards: {max_bytes} bytes cannot even hold the metadata header")
    choices = [dtype] if dtype != "auto" else ["float32", "float16"]
    for chosen in choices:
        stored = {k: _store(v, chosen) for k, v in sorted(tensors.items())}
        groups = _pack(stored, limit)
        if len(groups) <= max_shards:
            break
    else:
        total = sum(t.numel() * t.element_size() for t in stored.values())
        raise InputError(f"shards: {total / MIB:.1f} MiB of tensors need {len(groups)} shards of "
                         f"{max_bytes / MIB:g} MiB; at most {max_shards} allowed")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, names in enumerate(groups, 1):
        shard_meta = dict(meta, shard_index=str(i), shard_count=str(len(groups)), shard_dtype=chosen)
        path = out / SHARD_NAME.format(i, len(groups))
        write_text_atomic(path, save({k: stored[k] for k in names}, metadata=shard_meta))
        if path.stat().st_size > max_bytes:  # the reserve is generous; this is a guard
            raise InputError(f"shards: {path.name} came out at {path.stat().st_size} bytes, over {max_bytes}")
        paths.append(path)
    return paths


def shard_files(shard_dir: str | Path) -> list[Path]:
    """The shards in ``shard_dir`` in order; ``InputError`` when none, or some are missing."""
    found = sorted(p for p in Path(shard_dir).iterdir() if SHARD_RE.match(p.name))
    if not found:
        raise InputError(f"shards: no model-NNNNN-of-NNNNN.safetensors in {shard_dir}")
    counts = {int(SHARD_RE.match(p.name).group(2)) for p in found}
    want = [SHARD_NAME.format(i, max(counts)) for i in range(1, max(counts) + 1)]
    if len(counts) != 1 or [p.name for p in found] != want:
        missing = sorted(set(want) - {p.name for p in found})
        raise InputError(f"shards: {shard_dir} holds {[p.name for p in found]}; missing {missing}")
    return found


def assemble(shard_dir: str | Path, out: str | Path) -> Path:
    """Join the shards of ``shard_dir`` into the single checkpoint ``out`` (fp32)."""
    from safetensors.torch import save

    from lenscraft.trajectory import write_text_atomic

    tensors, first = {}, None
    for path in shard_files(shard_dir):
        part, meta = _read(path)
        core = {k: v for k, v in meta.items() if not k.startswith("shard_")}
        if first is None:
            first = core
        elif core != first:
            raise InputError(f"shards: {path.name} belongs to another checkpoint (its metadata differs)")
        tensors.update({k: v.float() if v.dtype == torch.float16 else v for k, v in part.items()})
    return write_text_atomic(Path(out), save(tensors, metadata=first))

