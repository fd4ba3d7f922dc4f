"""``lenscraft inspect FILE``: what a trajectory file actually shows."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def inspect(
        file: Path = typer.Argument(..., help="A lenscraft.trajectory JSON file."),
        as_json: bool = typer.Option(False, "--json", help="Print {\"shot\": ..., \"frames\": ...} as JSON."),
        every: int = typer.Option(0, "--every", min=0,
                                  help="Table: show every N-th frame (0 = about 10 rows)."),
    ) -> None:
        """Measure a trajectory: shot size, angle, view, framing and visibility per frame;
        movement type and speed for the shot (DESIGN.md §1). Without a subject in the file
        only the camera's own movement is read."""
        from lenscraft.inspect import inspect_trajectory
        from lenscraft.trajectory import Trajectory

        traj = Trajectory.load(file)
        reading = inspect_trajectory(traj)
        if as_json:
            typer.echo(reading.to_json())
            return
        _render(file, traj, reading, every)


def _render(file, traj, reading, every: int) -> None:
    from rich.console import Console
    from rich.table import Table

    from lenscraft.inspect import SETUP_CODES
    from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS

    console = Console() if Console().is_terminal else Console(width=150)
    subject = traj.subject.class_name if traj.subject is not None else "none (camera only)"
    console.print(f"[bold]{file}[/bold]: {traj.n_frames} frames at {traj.fps:g} fps, "
                  f"engine {traj.engine}, subject {subject}")
    asked = traj.shot if isinstance(traj.shot, dict) else {}
    shot = Table(title="Shot: measured vs asked")
    for col in ("field", "measured", "asked"):
        shot.add_column(col)
    for section, field in HIGH_LEVEL_FIELDS:
        measured = (reading.shot.get(section) or {}).get(field, "-")
        want = (asked.get(section) or {}).get(field, "")
        style = "" if not want or want == measured else "red"
        shot.add_row(f"{section}.{field}", measured, want, style=style)
    console.print(shot)

    f = reading.frames
    t = traj.n_frames
    step = every or max(1, (t - 1) // 9)
    rows = sorted(set(range(0, t, step)) | {t - 1})
    table = Table(title="Frames")
    heads = {"shot_size": "shot", "camera_angle": "angle", "subject_view": "view",
             "subject_framing": "framing", "roi_occupancy": "ROI occ.",
             "visible_fraction": "visible", "elevation_deg": "elev°", "azimuth_deg": "azim°",
             "yaw_deg": "yaw°", "pitch_deg": "pitch°", "roll_deg": "roll°",
             "focal_length_mm": "focal mm"}
    cols = [c for c in heads if c in f]
    table.add_column("frame", justify="right")
    for c in cols:
        table.add_column(heads[c], justify="left" if c in SETUP_CODES else "right")
    for i in rows:
        cells = [str(i)]
        for c in cols:
            v = f[c][i]
            cells.append("-" if v is None else (f"{v + 0.0:.3g}" if isinstance(v, float) else str(v)))
        table.add_row(*cells)
    console.print(table)
