"""``lenscraft train``: train the LensCraft network (train/run.py does the work)."""

from __future__ import annotations

import logging
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def train(
        data: str = typer.Option(..., "--data", help="Dataset folder (lenscraft dataset generate), or 'simulate'."),
        config: str = typer.Option("small", "--config", help="Model preset: small | paper | tiny."),
        devices: int = typer.Option(1, "--devices", help="Processes/GPUs (DDP when > 1; gloo on CPU)."),
        max_steps: int = typer.Option(10_000, "--max-steps", help="Optimizer steps."),
        batch_size: int = typer.Option(128, "--batch-size", help="Shots per step (per device)."),
        out: Path = typer.Option(Path("runs/model"), "--out", help="Checkpoints, CSV logs, model.safetensors."),
        simulate_n: int = typer.Option(50_000, "--simulate-n", help="Shots to simulate with --data simulate."),
        data_mix: str = typer.Option("paper", "--data-mix",
                                     help="paper | v2 | mixed: v2 and mixed train v2-conditioned weights (docs/model.md)."),
        frame: str = typer.Option(None, "--frame", help="canonical | world (ablation)."),
        rotation: str = typer.Option(None, "--rotation", help="6d | euler (ablation)."),
        condition: str = typer.Option(None, "--condition",
                                      help="readout | linear: how the decoder reads the text (ablation)."),
        motion_gate: bool = typer.Option(False, "--motion-gate",
                                         help="Per-shot gates on the offsets from frame 0 (not in the paper; docs/model.md)."),
        precision: str = typer.Option("auto", "--precision",
                                      help="auto (bf16 where it is faster: a bf16 GPU, an AMX CPU; else fp32) "
                                           "| 32-true | bf16-mixed | 16-mixed."),
        no_teacher: bool = typer.Option(False, "--no-teacher", help="Ablation: no teacher forcing."),
        weights: str = typer.Option(None, "--weights",
                                    help="Loss weights init,rel,speed,clip,cycle (default 1,8,20,50,5)."),
        accelerator: str = typer.Option("auto", "--accelerator", help="auto | cpu | cuda."),
        lr: float = typer.Option(1e-4, "--lr", help="AdamW learning rate (paper: 1e-4)."),
        schedule_steps: int = typer.Option(None, "--schedule-steps",
                                           help="Steps over which teacher/mask/noise schedules run (default: max steps)."),
        val_every: int = typer.Option(200, "--val-every", help="Optimizer steps between validations."),
        seed: int = typer.Option(0, "--seed", help="Seed of the data draw and the initialization."),
        lr_schedule: str = typer.Option("constant", "--lr-schedule",
                                        help="constant (paper) | cosine (2% warm-up, decay to 5% of --lr)."),
        field_dropout: float = typer.Option(0.0, "--field-dropout",
                                            help="Chance each asked field is hidden from the decoder per step (not in the paper)."),
        screen_weight: float = typer.Option(0.0, "--screen-weight",
                                            help="L_screen: subject points on screen (not in the paper; 0 = off)."),
        motion_weight: float = typer.Option(0.0, "--motion-weight",
                                            help="L_motion: change since frame 0 in the inspector's units (not in the paper; 0 = off)."),
        size_weight: float = typer.Option(0.0, "--size-weight",
                                          help="L_size: log apparent size of every shot size's ROI (not in the paper; 0 = off)."),
        init_weights: Path = typer.Option(None, "--init-weights",
                                          help="Fine-tune: start from this model.safetensors (same config; schedules restart)."),
        feat_weight: float = typer.Option(0.0, "--feat-weight",
                                          help="Extra MSE on camera features (not in the paper; 0 = off)."),
    ) -> None:
        """Train the network; writes OUT/model.safetensors (resumes from OUT/checkpoints/last.ckpt)."""
        from lenscraft.errors import InputError
        from lenscraft.train.precision import check_precision
        from lenscraft.train.run import run

        check_precision(precision, "--precision")
        log = logging.getLogger("lenscraft.train")  # fit says which precision it chose, and why
        if not log.handlers:
            log.addHandler(logging.StreamHandler())
            log.setLevel(logging.INFO)
        extra = {"precision": precision, "teacher_forcing": not no_teacher, "lr": lr,
                 "schedule_steps": schedule_steps, "val_every": val_every, "seed": seed,
                 "w_feat": feat_weight, "lr_schedule": lr_schedule, "field_dropout": field_dropout,
                 "w_screen": screen_weight, "w_motion": motion_weight, "w_size": size_weight}
        if weights:
            try:
                w = [float(x) for x in weights.split(",")]
            except ValueError:
                w = []
            if len(w) != 5:
                raise InputError(f"--weights: expected 5 comma-separated numbers, got {weights!r}")
            extra.update(zip(("w_init", "alpha", "beta", "gamma", "lam"), w))
        result = run(data, config, out=out, devices=devices, max_steps=max_steps, batch_size=batch_size,
                     simulate_n=simulate_n, frame=frame, rotation=rotation, condition=condition,
                     motion_gate=motion_gate, accelerator=accelerator, init_weights=init_weights,
                     data_mix=data_mix, **extra)
        typer.echo(f"trained {result.steps} steps in {result.seconds:.0f} s "
                   f"({result.shots_per_second:.0f} shots/s, precision {result.precision}: "
                   f"{result.precision_reason}); weights: {result.weights}")
