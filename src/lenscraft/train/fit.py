"""``fit``: train the network with Lightning and export the best weights as safetensors.

Writes under ``out_dir``: ``checkpoints/`` (``last.ckpt`` for resume, the best by val loss),
``logs/version_*/metrics.csv`` (CSV logger), ``model.safetensors`` (the best weights with
config, normalization and phrase embeddings; ``lenscraft.model.checkpoint``) and
``summary.json``.

The precision (``TrainConfig.precision``, default "auto") is resolved here by
``train/precision.py``: bf16 autocast only where it is faster. The choice and its reason
are logged (logger ``lenscraft.train``), returned in ``FitResult`` and kept in the
checkpoint's ``info["precision"]``.
"""

from __future__ import annotations

import copy
import datetime
import json
import logging
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from lenscraft.model import checkpoint as ckpt_io
from lenscraft.model.config import ModelConfig
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.train.config import TrainConfig
from lenscraft.train.data import make_features
from lenscraft.train.precision import choose
from lenscraft.trajectory import write_text_atomic


@dataclass
class FitResult:
    weights: Path
    best_checkpoint: Path
    steps: int
    seconds: float
    shots_per_second: float
    best_val_loss: float | None
    precision: str = "32-true"
    precision_reason: str = ""


def _callbacks(out: Path, tcfg: TrainConfig, progress: bool, meter):
    from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint

    cbs = [ModelCheckpoint(dirpath=out / "checkpoints", monitor="val_loss", mode="min",
                           save_top_k=1, filename="best-{step}"),
           # "last" at every validation, whatever the score (resume, and the final weights)
           ModelCheckpoint(dirpath=out / "checkpoints", monitor=None, save_top_k=1, filename="last",
                           enable_version_counter=False,
                           every_n_train_steps=tcfg.val_every),
           EarlyStopping(monitor="val_loss", mode="min", patience=tcfg.patience), meter]
    if progress:
        from lightning.pytorch.callbacks import TQDMProgressBar
        cbs.append(TQDMProgressBar(refresh_rate=10))
    return cbs


def _strategy(accelerator: str, devices: int):
    if devices <= 1:
        return "auto"
    from lightning.pytorch.strategies import DDPStrategy

    if accelerator == "cpu":
        # Forked workers share the in-memory data (no pickling, no __main__ guard needed); gloo on CPU.
        return DDPStrategy(process_group_backend="gloo", start_method="fork")
    return DDPStrategy()


def fit(train_rows: dict, val_rows: dict, model_cfg: ModelConfig, train_cfg: TrainConfig,
        phrases: PhraseTable, out_dir: str | Path, *, devices: int = 1, accelerator: str = "auto",
        progress: bool = True, resume: bool = True, info: dict | None = None,
        init_weights: str | Path | None = None, max_seconds: float | None = None) -> FitResult:
    """Train on ``train_rows``, validate on ``val_rows`` (dicts of world arrays, see
    ``train/data.py``), export the best weights to ``out_dir/model.safetensors``.

    ``max_seconds``: a wall-clock limit on the training loop (Lightning's ``max_time``):
    training stops after the step that passes it, whatever ``max_steps`` says.

    ``init_weights``: a LensCraft safetensors checkpoint to start from (fine-tuning): its
    network weights and its feature normalization are used; its config must be
    ``model_cfg``. The optimizer and the schedules start afresh (step 0)."""
    import lightning as L
    from lightning.pytorch.loggers import CSVLogger

    from lenscraft.train.module import LensCraftModule, Throughput

    start_from = None
    if init_weights is not None:  # checked before anything is written
        start_from = checked_init_weights(init_weights, model_cfg, phrases)
        info = dict(info or {}, init_weights=str(init_weights),
                    init_steps=start_from.info.get("steps"))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    L.seed_everything(train_cfg.seed, workers=True, verbose=False)
    train_fs, norm = make_features(train_rows, model_cfg, None if start_from is None else start_from.normalization)
    val_fs, _ = make_features(val_rows, model_cfg, norm)
    module = LensCraftModule(model_cfg.to_dict(), train_cfg.to_dict(), phrases.fields,
                             [list(v) for v in phrases.values], norm.to_dict(), phrases.encoder_id)
    module.phrase_flat.copy_(phrases.flat)
    module.net.set_value_table(phrases.embeddings)
    if start_from is not None:
        module.net.load_state_dict(start_from.net.state_dict())
    loader = torch.utils.data.DataLoader(train_fs, batch_size=train_cfg.batch_size, shuffle=True,
                                         drop_last=len(train_fs) > train_cfg.batch_size)
    val_loader = torch.utils.data.DataLoader(val_fs, batch_size=max(train_cfg.batch_size, 256))
    meter = Throughput()
    if accelerator == "auto":
        accelerator = "cuda" if torch.cuda.is_available() else "cpu"
    chosen = choose(train_cfg.precision, accelerator=accelerator,
                    step=_probe_step(module, train_fs, train_cfg.batch_size))
    logging.getLogger("lenscraft.train").info("precision %s: %s", chosen.precision, chosen.reason)
    info = dict(info or {}, precision=chosen.to_dict())
    trainer = L.Trainer(
        max_steps=train_cfg.max_steps, accelerator=accelerator, devices=devices,
        strategy=_strategy(accelerator, devices), precision=chosen.precision,
        max_time=None if max_seconds is None else datetime.timedelta(seconds=max_seconds),
        val_check_interval=min(train_cfg.val_every, train_cfg.max_steps), check_val_every_n_epoch=None,
        logger=CSVLogger(out, name="logs"), callbacks=_callbacks(out, train_cfg, progress, meter),
        enable_progress_bar=progress, log_every_n_steps=max(1, min(10, train_cfg.val_every)), enable_model_summary=False,
        num_sanity_val_steps=0,
    )
    last = out / "checkpoints" / "last.ckpt"
    start = time.perf_counter()
    trainer.fit(module, loader, val_loader, ckpt_path=str(last) if resume and last.exists() else None)
    seconds = time.perf_counter() - start
    if devices <= 1:  # the final state (forked DDP workers saved theirs at the last validation)
        trainer.save_checkpoint(last)
    best = Path(trainer.checkpoint_callback.best_model_path or last)
    score = trainer.checkpoint_callback.best_model_score
    steps = int(trainer.global_step)
    if steps == 0 and last.exists():  # forked DDP workers trained; the parent holds no state
        steps = int(torch.load(last, map_location="cpu", weights_only=False)["global_step"])
    samples, span = meter.samples, (meter.t1 or 0) - (meter.t0 or 0)
    if samples == 0 or span <= 0:  # spawned workers: fall back to the whole fit's time
        samples, span = steps * train_cfg.batch_size * devices, seconds
    facts = dict(info or {}, steps=steps, train_samples=len(train_fs),
                 train_seconds=round(seconds, 1), train_config=train_cfg.to_dict())
    weights = export(best, out / "model.safetensors", facts)
    result = FitResult(weights, best, steps, seconds,
                       samples / span,
                       None if score is None else float(score), chosen.precision, chosen.reason)
    summary = {k: str(v) if isinstance(v, Path) else v for k, v in result.__dict__.items()}
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return result


def _probe_step(module, train_fs, batch_size: int):
    """One training step (forward + backward) of a copy of ``module`` on the first batch, for
    ``precision.choose`` to time in fp32 and bf16 (it only calls it on an AMX CPU). The copy
    and a forked RNG leave the real run as it would be without the probe."""
    def step():
        probe = getattr(step, "probe", None)
        if probe is None:
            probe = step.probe = copy.deepcopy(module)
            probe.on_fit_start()
        batch = train_fs[: min(batch_size, len(train_fs))]
        with torch.random.fork_rng(), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # self.log outside a Trainer
            probe.training_step(batch, 0).backward()
        probe.zero_grad(set_to_none=True)
    return step


def checked_init_weights(path, model_cfg: ModelConfig, phrases: PhraseTable):
    """The checkpoint to fine-tune from, checked against this run's settings."""
    from lenscraft.errors import InputError

    ck = ckpt_io.load(path)
    have, want = ck.net.cfg.to_dict(), model_cfg.to_dict()
    # the changes a fine-tune may make: add the motion gate (it starts as the identity), and
    # add v2 conditioning to v1 weights (new decoder layers: seg_*)
    added = {k: want[k] for k in ("motion_gate", "shot_language") if want.get(k) in (True, "v2")}
    if have != want and added and dict(have, **added) == want:
        net = LensCraftNet(model_cfg)
        missing, unexpected = net.load_state_dict(ck.net.state_dict(), strict=False)
        if unexpected or not all(k.startswith(("gate.", "seg_")) for k in missing):
            raise InputError(f"--init-weights: {path} does not fit this network ({missing}, {unexpected})")
        ck.net = net
        have = want
    if have != want:
        diff = sorted(k for k in set(have) | set(want) if have.get(k) != want.get(k))
        raise InputError(f"--init-weights: {path} was made for other model settings ({', '.join(diff)}: "
                         f"{[have.get(k) for k in diff]} there, {[want.get(k) for k in diff]} here); "
                         "pass the --config/--frame/--rotation/--condition/--motion-gate it was trained with")
    if ck.phrases.fields != phrases.fields or ck.phrases.encoder_id != phrases.encoder_id:
        raise InputError(f"--init-weights: {path} was trained with another phrase table or text encoder "
                         f"({ck.phrases.encoder_id!r}, here {phrases.encoder_id!r})")
    return ck


def export(lightning_ckpt: str | Path, path: str | Path, info: dict | None = None) -> Path:
    """A Lightning checkpoint -> a LensCraft safetensors checkpoint (the shipped format)."""
    from lenscraft.train.module import LensCraftModule

    module = LensCraftModule.load_from_checkpoint(str(lightning_ckpt), map_location="cpu")
    return ckpt_io.save(path, module.net, module.phrases(), module.normalization, info)


def phrase_table(low_fields: dict[str, tuple] | None = None, encoder: str = "minilm") -> PhraseTable:
    """Phrase embeddings of every field value from the text part (``lenscraft.text``)."""
    from lenscraft.errors import MissingDependencyError

    try:
        from lenscraft.text import get_encoder, phrase_embeddings
    except ImportError as err:
        raise MissingDependencyError(f"phrase embeddings need lenscraft.text ({err})") from None
    enc = get_encoder(encoder)
    keys, emb = phrase_embeddings(enc)
    return PhraseTable.from_keys(keys, np.asarray(emb), low_fields, enc.id)
