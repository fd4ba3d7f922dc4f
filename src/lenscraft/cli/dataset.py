"""``lenscraft dataset generate | stats | show``: thin commands over ``lenscraft.dataset``."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    group = typer.Typer(help="Make and look at training datasets of simulated shots.",
                        no_args_is_help=True)
    app.add_typer(group, name="dataset")

    @group.command()
    def generate(
        samples: int = typer.Option(..., "--samples", help="Number of shots (rows)."),
        out: Path = typer.Option(..., "--out", help="Dataset directory (created; a rerun resumes)."),
        seed: int = typer.Option(0, "--seed", help="Generator seed; same seed, same bytes."),
        frames: int = typer.Option(30, "--frames", help="Frames per shot."),
        fps: float = typer.Option(30.0, "--fps", help="Frame rate."),
        workers: int | None = typer.Option(
            None, "--workers", help="Processes (local, default 1) or CPUs of a local Ray (default 2)."),
        engine: str = typer.Option("local", "--engine", help="'local' (processes) or 'ray'."),
        ray_address: str | None = typer.Option(None, "--ray-address", help="Existing Ray cluster (engine ray)."),
        shard_size: int = typer.Option(2000, "--shard-size", help="Rows per Parquet shard."),
        mix: str = typer.Option("paper", "--mix", help="paper (the paper's 30-frame one-movement shots) or v2 (sequences, compound moves, pace, amount, style, cuts; 1-12 s at 24/25/30 fps)."),
    ) -> None:
        """Simulate a balanced dataset of shots into Parquet shards with a manifest."""
        from lenscraft.dataset import generate as run

        with _progress() as progress:
            manifest = run(out, samples, seed=seed, frames=frames, workers=workers, engine=engine,
                           shard_size=shard_size, fps=fps, ray_address=ray_address, progress=progress,
                           mix=mix)
        last = manifest["last_run"]
        rej = sum(manifest["rejections"].values())
        typer.echo(
            f"{manifest['rows']} shots in {manifest['n_shards']} shards at {out} "
            f"({last['shards_made']} made, {last['shards_kept']} kept, {last['seconds']:.1f} s; "
            f"{rej} rejected draws redrawn)"
        )

    @group.command()
    def stats(
        root: Path = typer.Argument(..., help="Dataset directory."),
        plots: Path | None = typer.Option(None, "--plots", help="Folder for the PNG histograms (default DIR/stats)."),
        as_json: bool = typer.Option(False, "--json", help="Print the counts as JSON instead of a table."),
    ) -> None:
        """Print per-field value counts and rejections; write histograms (PNG)."""
        from lenscraft.dataset.stats import dataset_stats, write_histograms

        st = dataset_stats(root)
        written = write_histograms(st, plots if plots is not None else Path(root) / "stats")
        if as_json:
            typer.echo(json.dumps({k: st[k] for k in ("rows", "shards", "value_counts", "rejections")}, indent=1))
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"{st['rows']:,} shots in {st['shards']} shards")
        table.add_column("column")
        table.add_column("value")
        table.add_column("count", justify="right")
        table.add_column("share", justify="right")
        for col, counts in st["value_counts"].items():
            total = sum(counts.values()) or 1
            for i, (value, c) in enumerate(counts.items()):
                table.add_row(col if i == 0 else "", value, f"{c:,}", f"{100 * c / total:.1f}%",
                              end_section=i == len(counts) - 1)
        for i, (reason, c) in enumerate(st["rejections"].items()):
            table.add_row("rejections" if i == 0 else "", reason, f"{c:,}", "")
        console = Console()
        console.print(table)
        console.print("histograms: " + ", ".join(str(p) for p in written))

    @group.command()
    def show(
        root: Path = typer.Argument(..., help="Dataset directory."),
        index: int = typer.Option(..., "--index", help="Row number (0-based, in sample-id order)."),
        out: Path | None = typer.Option(None, "--out", help="Write the lenscraft.trajectory file here."),
    ) -> None:
        """Write one row as a lenscraft.trajectory file (stdout without --out)."""
        from lenscraft.dataset import row_trajectory

        traj = row_trajectory(root, index)
        if out is None:
            typer.echo(json.dumps(traj.to_dict(), indent=1))
        else:
            traj.save(out)


class _progress:
    """A rich progress bar on stderr when it is a terminal; otherwise nothing."""

    def __enter__(self):
        self.bar = None
        if sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )

            self.bar = Progress(TextColumn("shots"), BarColumn(), MofNCompleteColumn(),
                                TimeRemainingColumn(), console=Console(stderr=True), transient=True)
            self.bar.start()
            self.task = self.bar.add_task("generate", total=None)
        return self.update if self.bar else None

    def update(self, done: int, total: int) -> None:
        self.bar.update(self.task, completed=done, total=total)

    def __exit__(self, *exc):
        if self.bar:
            self.bar.stop()
        return False
