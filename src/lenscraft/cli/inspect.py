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
        tags: str = typer.Option(None, "--tags",
                                 help="Also tag every frame pair: 'et' = E.T.'s 27 camera "
                                      "translation tags (REFERENCE.md §4)."),
        scene_depth: float = typer.Option(None, "--scene-depth",
                                          help="A path without a subject: how far away what it "
                                               "films is, in the file's units (default: the file's "
                                               "scene_depth_m, else metres are assumed and 3 m)."),
    ) -> None:
        """Measure a trajectory: shot size, angle, view, framing and visibility per frame;
        movement type and speed for the shot (DESIGN.md §1). Without a subject in the file
        only the camera's own movement is read."""
        from lenscraft.errors import InputError
        from lenscraft.inspect import check_scene_depth, inspect_trajectory
        from lenscraft.trajectory import Trajectory

        if tags is not None and tags.strip().lower() != "et":
            raise InputError(f"--tags: unknown tagger {tags!r}; the one there is: et")
        if scene_depth is not None:
            check_scene_depth(scene_depth, "--scene-depth")
        traj = Trajectory.load(file)
        if scene_depth is not None and traj.subject is not None:
            typer.echo("note: --scene-depth is for paths without a subject; this file has one, "
                       "so distances are read against it", err=True)
        reading = inspect_trajectory(traj, tags=None if tags is None else "et", scene_depth=scene_depth)
        if as_json:
            typer.echo(reading.to_json())
            return
        _render(file, traj, reading, every)
        _render_v2(reading)
        if reading.et_tags is not None:
            _render_tags(reading.et_tags, traj.fps)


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


def _render_v2(reading) -> None:
    """One line a segment: frames, movement, pace, profile, amount; then the style."""
    v2 = reading.v2
    lines = []
    for k, seg in enumerate(v2["segments"]):
        amount = ", ".join(f"{key} {val:g}" for key, val in seg.get("amount", {}).items())
        words = [f"segment {k}: frames {seg['first']}-{seg['last']}", f"{seg['duration_s']:.2f} s",
                 "+".join(seg["names"])]
        words += [seg[key] for key in ("pace", "speed") if key in seg]
        if amount:
            words.append(amount)
        if seg.get("drift_deg", 0.0) >= 0.5:
            words.append(f"drifts {seg['drift_deg']:g} deg")
        if seg["cut"]:
            words.insert(1, "cut")
        lines.append(", ".join(words))
    lines.append(f"style: {v2['style']} (jitter {v2['jitter']:.3g} vertical FOVs/s; "
                 f"pivot: {v2['pivot']})")
    typer.echo("\n".join(lines))


def _render_tags(names, fps) -> None:
    """E.T. tags as runs: one line each."""
    start = 0
    for i in range(1, len(names) + 1):
        if i == len(names) or names[i] != names[start]:
            typer.echo(f"et: pairs {start}-{i - 1} ({(i - start) / fps:.2f} s): {names[start]}")
            start = i
