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


#: ``--data-mix``: what is trained on, and the condition layout (docs/model.md "v2 conditioning")
DATA_MIXES = ("paper", "v2", "mixed")


def load_rows(data: str, split: str, simulate_n: int, seed: int, data_mix: str = "paper",
              cfg=None) -> dict:
    """Rows of ``split`` from a dataset folder, or ``simulate_n`` shots simulated in memory
    when ``data`` is "simulate": the paper mix, the v2 mix (``data_mix`` "v2"), or half of
    each ("mixed": v1 descriptions as one-segment shots beside v2 ones; with a dataset
    folder, as many shots of the other mix are simulated beside its rows)."""
    from lenscraft.train import data as D

    if data == "simulate":
        share = {"train": 1.0, "val": 0.05, "test": 0.05}[split]
        n = max(int(simulate_n * share), 64)
        s = seed + {"train": 0, "val": 1, "test": 2}[split]
        if data_mix == "paper":
            return D.rows_from_simulator(n, s)
        if data_mix == "v2":
            return D.rows_from_v2_simulator(n, s)
        return D.concat_rows(D.v1_rows_as_v2(D.rows_from_simulator(n - n // 2, s), cfg),
                             D.rows_from_v2_simulator(n // 2, s))
    if not Path(data).is_dir():
        raise InputError(f"--data: {data} is not a dataset folder (or say 'simulate')")
    rows = D.rows_from_dir(data, split)
    if D.is_v2_rows(rows) and data_mix == "paper":
        raise InputError(f"--data: {data} is a v2 dataset (shot language v2, variable length); "
                         "train on it with --data-mix v2")
    if data_mix == "mixed":  # as many paper-mix shots beside them, simulated (v2 rows) or read
        s = seed + {"train": 0, "val": 1, "test": 2}[split]
        if D.is_v2_rows(rows):
            return D.concat_rows(D.v1_rows_as_v2(D.rows_from_simulator(len(rows["shot"]), s), cfg), rows)
        n = len(rows["camera.position"])
        return D.concat_rows(D.v1_rows_as_v2(rows, cfg), D.rows_from_v2_simulator(n, s))
    return rows


def run(data: str, config: str = "small", *, out: str | Path = "runs/model", devices: int = 1,
        max_steps: int = 10_000, batch_size: int = 128, simulate_n: int = 50_000,
        frame: str | None = None, rotation: str | None = None, condition: str | None = None,
        motion_gate: bool = False, progress: bool = True, data_mix: str = "paper",
        accelerator: str = "auto", init_weights: str | Path | None = None, **train_overrides) -> FitResult:
    """Train a model; ``train_overrides`` are TrainConfig fields (alpha, teacher_forcing, ...).
    ``data_mix`` "v2" or "mixed" trains v2 weights (``ModelConfig.shot_language`` "v2")."""
    if data_mix not in DATA_MIXES:
        raise InputError(f"--data-mix: unknown mix {data_mix!r}; allowed: {', '.join(DATA_MIXES)}")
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
    if data_mix != "paper":
        changes["shot_language"] = "v2"
    mcfg = preset(config, **changes)
    tcfg = TrainConfig(max_steps=max_steps, batch_size=batch_size, **train_overrides)
    seed = tcfg.seed
    phrases = phrase_table(low)
    if init_weights is not None:  # refuse a checkpoint for other settings before the data work
        checked_init_weights(init_weights, mcfg, phrases)
    train_rows = load_rows(data, "train", simulate_n, seed, data_mix, mcfg)
    val_rows = load_rows(data, "val", simulate_n, seed, data_mix, mcfg)
    return fit(train_rows, val_rows, mcfg, tcfg, phrases, out, devices=devices, accelerator=accelerator,
               progress=progress, info={"data": str(data), "config": config, "data_mix": data_mix},
               init_weights=init_weights)
