"""``lenscraft view``: a trajectory as one self-contained HTML page (works offline)."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def view(
        trajectory: Path = typer.Argument(..., help="A lenscraft.trajectory JSON file."),
        out: Path | None = typer.Option(
            None, "--out", help="Where to write the page (default: TRAJ with .html)."),
        no_open: bool = typer.Option(
            False, "--no-open", help="Only write the page; do not open a browser."),
    ) -> None:
        """Write an HTML viewer of a trajectory (world view, camera view, timeline) and
        open it in the default browser."""
        from lenscraft.trajectory import Trajectory, warn
        from lenscraft.viewer import open_in_browser, write_page

        traj = Trajectory.load(trajectory)
        page = write_page(traj, out if out is not None else trajectory.with_suffix(".html"))
        typer.echo(str(page))
        if not no_open and not open_in_browser(page):
            warn(f"no browser could be started; open {page} yourself")
