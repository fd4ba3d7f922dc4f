"""The Lightning module: the network, its phrase table and normalization as buffers, the
schedules, the five losses and AdamW. ``trainer.fit`` does the rest (progress bar, CSV logs,
checkpoints, resume, early stop, DDP)."""

from __future__ import annotations

import dataclasses
import math
import time

import lightning as L
import numpy as np
import torch

from lenscraft.model.config import ModelConfig
from lenscraft.model.losses import GENERATION_TERMS, LossWeights, objective
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.model.representation import Normalization
from lenscraft.model.schedules import LinearSchedule
from lenscraft.train.config import TrainConfig


class LensCraftModule(L.LightningModule):
    def __init__(self, model_config: dict, train_config: dict, phrase_fields: list[str],
                 phrase_values: list[list[str]], normalization: dict, encoder_id: str = "unknown"):
        super().__init__()
        self.save_hyperparameters()
        self.mcfg = ModelConfig.from_dict(model_config)
        self.tcfg = TrainConfig.from_dict(train_config)
        self.net = LensCraftNet(self.mcfg)
        sizes = [len(v) for v in phrase_values]
        # Embeddings live in a buffer so that Lightning checkpoints carry them.
        self.register_buffer("phrase_flat", torch.zeros(sum(sizes), self.mcfg.text_dim))
        self.normalization = Normalization.from_dict(normalization)
        t = self.tcfg
        n = t.schedule_steps or t.max_steps
        self.teacher = LinearSchedule(t.teacher_start, t.teacher_end, n)
        self.mask = LinearSchedule(t.mask_start, t.mask_end, n)
        self.noise = LinearSchedule(t.noise_start, t.noise_end, n)
        self.weights = LossWeights(t.w_init, t.alpha, t.beta, t.gamma, t.lam, t.w_feat, t.w_screen,
                                   t.w_motion, t.w_size)

    def phrases(self) -> PhraseTable:
        h = self.hparams
        sizes = np.cumsum([len(v) for v in h.phrase_values])[:-1]
        flat = self.phrase_flat.detach().cpu().numpy()
        table = PhraseTable(h.phrase_fields, h.phrase_values, np.split(flat, sizes), h.encoder_id)
        table.flat, table.mean = table.flat.to(self.device), table.mean.to(self.device)
        return table

    def on_fit_start(self):
        self._phrases = self.phrases()
        self._norm = self.normalization.tensors(self.device)

    def _schedule(self):
        step = self.global_step
        teacher = self.teacher(step) if self.tcfg.teacher_forcing else 0.0
        return teacher, self.mask(step), self.noise(step)

    def training_step(self, batch, batch_idx):
        teacher, mask, noise = self._schedule()
        if self.tcfg.field_dropout > 0:  # hide asked fields from the decoder (open fields)
            hide = torch.rand(batch["asked"].shape, device=self.device) < self.tcfg.field_dropout
            batch = dict(batch, asked=batch["asked"].masked_fill(hide, -1))
        weights = self.weights
        if weights.screen > 0:  # ramped in with the schedules: pose first, then the screen
            weights = dataclasses.replace(weights, screen=weights.screen * self.mask.fraction(self.global_step))
        out = objective(self.net, self._phrases, batch, teacher=teacher, mask_ratio=mask,
                        noise=noise, weights=weights, norm=self._norm)
        self.log_dict({f"train/{k}": v for k, v in out.items()}, prog_bar=False, sync_dist=False)
        self.log("loss", out["loss"], prog_bar=True)
        self.log_dict({"sched/teacher": teacher, "sched/mask": mask, "sched/noise": noise})
        return out["loss"]

    def validation_step(self, batch, batch_idx):
        # Inference conditions of a prompt-only generation: no camera frames seen, the
        # decoder gets the text embeddings only.
        if not hasattr(self, "_phrases"):
            self._phrases = self.phrases()
            self._norm = self.normalization.tensors(self.device)
        out = objective(self.net, self._phrases, batch, teacher=1.0, mask_ratio=1.0, noise=0.0,
                        weights=self.weights, norm=self._norm)
        self.log_dict({f"val/{k}": v for k, v in out.items()}, sync_dist=True)
        # The generation part only: with every frame masked, L_clip asks the encoder to guess
        # the description from the subject alone, which says nothing of the generator.
        self.log("val_loss", self.weights.total(out, GENERATION_TERMS), prog_bar=True, sync_dist=True)

    def configure_optimizers(self):
        t = self.tcfg
        opt = torch.optim.AdamW(self.net.parameters(), lr=t.lr, betas=t.betas, weight_decay=t.weight_decay)
        if t.lr_schedule == "constant":
            return opt
        warm = max(1, int(0.02 * t.max_steps))

        def factor(step: int) -> float:
            if step < warm:
                return (step + 1) / warm
            frac = min(1.0, (step - warm) / max(1, t.max_steps - warm))
            return 0.05 + 0.95 * 0.5 * (1.0 + math.cos(math.pi * frac))

        sched = torch.optim.lr_scheduler.LambdaLR(opt, factor)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}


class Throughput(L.Callback):
    """Counts training samples and wall time from the end of the first batch to the end of
    the last (the first, warm-up batch is left out: on a GPU it holds the kernels' start-up;
    in the process that runs it: with spawned DDP workers the parent sees nothing)."""

    def __init__(self):
        self.samples, self.t0, self.t1 = 0, None, None

    def on_train_batch_end(self, trainer, module, outputs, batch, batch_idx):
        if self.t0 is None:
            self.t0 = time.perf_counter()
            return
        self.samples += len(batch["camera"]) * trainer.world_size
        self.t1 = time.perf_counter()
