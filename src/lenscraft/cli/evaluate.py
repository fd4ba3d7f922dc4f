"""``lenscraft evaluate``: metrics on feature files, the independent judge, the report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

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
        data: Optional[Path] = typer.Option(
            None, "--data", help="A dataset directory (lenscraft dataset generate); default: simulate."
        ),
        out: Optional[Path] = typer.Option(
            None, "--out", help="Weights file to write (default: the shipped judge weights)."
        ),
        samples: int = typer.Option(20000, help="Training samples when simulating."),
        steps: int = typer.Option(3000, help="Optimizer steps."),
        seed: int = typer.Option(7919, help="Judge data seed (must differ from the generators')."),
    ) -> None:
        """Train the independent judge and write its weights."""
        from lenscraft.evaluate.judge import DEFAULT_WEIGHTS, train_judge

        result = train_judge(
            out=out or DEFAULT_WEIGHTS, data_dir=data, samples=samples, steps=steps, seed=seed,
            progress=True,
        )
        typer.echo(json.dumps(result.summary(), indent=2))

    @group.command()
    def report(
        data: Path = typer.Option(..., "--data", help="Dataset directory whose test split is judged."),
        out: Path = typer.Option(..., "--out", help="Report directory (report.md + figures)."),
        samples: int = typer.Option(512, help="Test samples per subset."),
        engines: str = typer.Option(
            "simulator,model,et,ccd", help="Comma-separated engines to run."
        ),
        seed: int = typer.Option(0, help="Sampling seed of the generators."),
    ) -> None:
        """Run every available engine on the test split and write report.md."""
        from lenscraft.evaluate.report import build_report

        path = build_report(
            data_dir=data, out_dir=out, samples=samples,
            engines=[e.strip() for e in engines.split(",") if e.strip()], seed=seed, progress=True,
        )
        typer.echo(str(path))
