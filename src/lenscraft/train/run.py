"""``run``: what ``lenscraft train`` does: read (or simulate) the data, get the phrase
embeddings, build the configs, call ``fit``."""

from __future__ import annotations

from pathlib import Path

from lenscraft.errors import InputError
from lenscraft.model.config import preset
from lenscraft.train.config import TrainConfig
from lenscraft.train.fit import FitResult, checked_init_weights, fit, phrase_table


def low_level_fields() -> dict[str, tuple]:
    """The categorical low-level instruction fields (language/instruction.py), name -> values;
    empty while that module is absent."""
    try:
        from lenscraft.language.instruction import LOW_LEVEL_FIELDS
    except ImportError:
        return {}
    return {k: tuple(v) for k, v in LOW_LEVEL_FIELDS.items() if isinstance(v, (tuple, list)) and v}


def load_rows(data: str, split: str, simulate_n: int, seed: int) -> dict:
    """Rows of ``split`` from a dataset folder, or ``simulate_n`` shots simulated in memory
    when ``data`` is "simulate"."""
    from lenscraft.train import data as D

    if data == "simulate":
        share = {"train": 1.0, "val": 0.05, "test": 0.05}[split]
        return D.rows_from_simulator(max(int(simulate_n * share), 64), seed + {"train": 0, "val": 1, "test": 2}[split])
    if not Path(data).is_dir():
        raise InputError(f"--data: {data} is not a dataset folder (or say 'simulate')")
    return D.rows_from_dir(data, split)


def run(data: str, config: str = "small", *, out: str | Path = "runs/model", devices: int = 1,
        max_steps: int = 10_000, batch_size: int = 128, simulate_n: int = 50_000,
        frame: str | None = None, rotation: str | None = None, condition: str | None = None,
        motion_gate: bool = False, progress: bool = True,
        accelerator: str = "auto", init_weights: str | Path | None = None, **train_overrides) -> FitResult:
    """Train a model; ``train_overrides`` are TrainConfig fields (alpha, teacher_forcing, ...)."""
    low = low_level_fields()
    changes = {"low_fields": tuple(low)}
    if frame:
        changes["frame"] = frame
    if rotation:
        changes["rotation"] = rotation
    if condition:
        changes["condition"] = condition
    if motion_gate:
        changes["motion_gate"] = True
    mcfg = preset(config, **changes)
    tcfg = TrainConfig(max_steps=max_steps, batch_size=batch_size, **train_overrides)
    seed = tcfg.seed
    phrases = phrase_table(low)
    if init_weights is not None:  # refuse a checkpoint for other settings before the data work
        checked_init_weights(init_weights, mcfg, phrases)
    train_rows = load_rows(data, "train", simulate_n, seed)
    val_rows = load_rows(data, "val", simulate_n, seed)
    return fit(train_rows, val_rows, mcfg, tcfg, phrases, out, devices=devices, accelerator=accelerator,
               progress=progress, info={"data": str(data), "config": config}, init_weights=init_weights)
