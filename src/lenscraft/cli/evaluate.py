"""``lenscraft evaluate``: metrics on feature files, the independent judge, the report."""

from __future__ import annotations

import json
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    group = typer.Typer(
        help="Evaluate trajectories: metrics, the independent judge, the comparison report.",
        no_args_is_help=True,
    )
    judge = typer.Typer(help="The independent trajectory-text judge.", no_args_is_help=True)
    group.add_typer(judge, name="judge")
    app.add_typer(group, name="evaluate")

    @group.command()
    def metrics(
        real: Path = typer.Option(..., "--real", help="(N, D) .npy features of real trajectories."),
        fake: Path = typer.Option(..., "--fake", help="(M, D) .npy features of generated ones."),
        k: int = typer.Option(3, "--k", help="Nearest neighbours for precision/recall/density/coverage."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    ) -> None:
        """Fréchet distance, precision, recall, density, coverage (real set first)."""
        from lenscraft.evaluate.metrics import distribution_metrics, load_features

        out = distribution_metrics(load_features(real, "--real"), load_features(fake, "--fake"), k)
        if as_json:
            typer.echo(json.dumps(out))
        else:
            for key, value in out.items():
                typer.echo(f"{key:>10}  {value:.6g}")

    @judge.command("train")
    def judge_train(
        data: Path | None = typer.Option(
            None, "--data", help="A dataset directory (lenscraft dataset generate); default: simulate."
        ),
        out: Path | None = typer.Option(
            None, "--out", help="Weights file to write (default: the shipped judge weights)."
        ),
        samples: int = typer.Option(20000, help="Training samples when simulating."),
        steps: int = typer.Option(1500, help="Optimizer steps."),
        batch: int = typer.Option(128, help="Batch size (in-batch negatives)."),
        seed: int = typer.Option(7919, help="Judge data seed (must differ from the generators')."),
    ) -> None:
        """Train the independent judge and write its weights."""
        from lenscraft.evaluate.judge import DEFAULT_WEIGHTS, train_judge

        result = train_judge(
            out=out or DEFAULT_WEIGHTS, data_dir=data, samples=samples, steps=steps, seed=seed,
            batch=batch, progress=True,
        )
        typer.echo(json.dumps(result.summary(), indent=2))

    @group.command()
    def report(
        data: Path = typer.Option(..., "--data", help="Dataset directory whose test split is judged."),
        out: Path = typer.Option(..., "--out", help="Report directory (report.md + figures)."),
        samples: int = typer.Option(512, help="Test shots per subset (static, dynamic)."),
        engines: str = typer.Option("simulator,model,et,ccd", help="Comma-separated engines to run."),
        seed: int = typer.Option(0, help="Sampling seed of the generators."),
        judge_weights: Path | None = typer.Option(None, "--judge", help="Judge weights (default: shipped)."),
        model_weights: Path | None = typer.Option(None, "--model-weights", help="LensCraft checkpoint."),
        model_variant: list[str] | None = typer.Option(
            None, "--model-variant",
            help="Extra LensCraft checkpoint LABEL=PATH, reported as engine model@LABEL (repeatable)."),
        ablation: Path | None = typer.Option(None, "--ablation", help="Folder of ablation checkpoints."),
        speed: bool = typer.Option(True, "--speed/--no-speed", help="Measure the speed table."),
        ccd_steps: int | None = typer.Option(None, help="Time this many CCD steps and scale to 1000."),
        thirdparty: Path | None = typer.Option(None, help="Folder with et/ and datadop/ real samples."),
        speed_json: Path | None = typer.Option(
            None, help="Use a speed table measured earlier (benchmarks/bench_engines.py --json)."),
        ccd_sample_steps: int | None = typer.Option(
            None, help="Sample the CCD-style model with this many strided DDPM steps (default: all 1000)."),
    ) -> None:
        """Run every available engine on the test split and write report.md."""
        from lenscraft.dataset import open_dataset
        from lenscraft.evaluate.report import build_report

        open_dataset(data, verify=False)  # a bad --data fails before any progress bar

        path = build_report(
            data_dir=data, out_dir=out, samples=samples,
            engines=[e.strip() for e in engines.split(",") if e.strip()], seed=seed, progress=True,
            judge_path=judge_weights, model_weights=model_weights, ablation_dir=ablation, speed=speed,
            ccd_steps=ccd_steps, thirdparty=thirdparty, speed_json=speed_json,
            ccd_sample_steps=ccd_sample_steps, model_variants=model_variant,
        )
        typer.echo(str(path))

    baseline = typer.Typer(help="The E.T.-style and CCD-style baselines.", no_args_is_help=True)
    group.add_typer(baseline, name="baseline")

    @baseline.command("train")
    def baseline_train(
        kind: str = typer.Option(..., "--kind", help="'et' or 'ccd'."),
        data: Path = typer.Option(..., "--data", help="Dataset directory (its train split)."),
        out: Path | None = typer.Option(None, "--out", help="Weights file (default: where engines look)."),
        preset: str = typer.Option("small", help="Network size: paper, small, tiny."),
        steps: int = typer.Option(10000, help="Optimizer steps (match the LensCraft run's)."),
        batch: int = typer.Option(128, help="Batch size (match the LensCraft run's)."),
        lr: float = typer.Option(1e-4, help="AdamW learning rate."),
        limit: int | None = typer.Option(None, help="Use only the first N training shots."),
        seed: int = typer.Option(0),
    ) -> None:
        """Train a baseline on a dataset with a given step/batch budget."""
        from tqdm import tqdm

        from lenscraft.errors import InputError
        from lenscraft.evaluate.baselines import KINDS, default_weights_path, train_baseline
        from lenscraft.evaluate.judge import dataset_pairs

        if kind not in KINDS:  # before any data is read or a progress bar is drawn
            raise InputError(f"--kind: unknown baseline {kind!r}; allowed: {', '.join(KINDS)}")
        pairs = dataset_pairs(data, "train", limit=limit)
        bar = tqdm(total=steps, desc=f"train {kind}")

        def tick(step, loss):
            bar.update(1)
            if step % 20 == 0:
                bar.set_postfix(loss=f"{loss:.4f}")

        _, result = train_baseline(kind, pairs.shots, pairs.captions, preset=preset, steps=steps, batch=batch,
                                   lr=lr, seed=seed, out=out or default_weights_path(kind), progress=tick)
        bar.close()
        typer.echo(json.dumps(result.summary(), indent=2))
