"""``lenscraft export`` and ``lenscraft import``: camera paths out to other tools and in from them."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def register(app: typer.Typer) -> None:
    @app.command("export")
    def export_cmd(
        traj: Path = typer.Argument(..., help="A lenscraft.trajectory JSON file."),
        fmt: str = typer.Option(..., "--format", "-f", help="gltf, usd, blender, re10k, motionctrl, nerfstudio, colmap, chan, csv or kitti."),
        out: Path = typer.Option(..., "--out", "-o", help="File to write (a folder for colmap)."),
        relative: Optional[bool] = typer.Option(None, "--relative/--absolute", help="Poses relative to frame 0 (default: the format's custom; MotionCtrl is relative)."),
        unit_scale: float = typer.Option(1.0, "--unit-scale", help="Scene units per metre (100 = centimetres)."),
        frames: Optional[int] = typer.Option(None, "--frames", help="Resample to this many frames."),
        fps: Optional[float] = typer.Option(None, "--fps", help="Resample to this frame rate."),
    ) -> None:
        """Write a trajectory in another tool's camera format."""
        from lenscraft.formats import export
        from lenscraft.trajectory import Trajectory

        written = export(Trajectory.load(traj), fmt, out, relative=relative, unit_scale=unit_scale,
                         frames=frames, fps=fps)
        for path in written:
            typer.echo(str(path))

    @app.command("import")
    def import_cmd(
        file: Path = typer.Argument(..., help="A camera file (or a COLMAP folder)."),
        out: Path = typer.Option(..., "--out", "-o", help="The lenscraft.trajectory JSON to write."),
        fmt: Optional[str] = typer.Option(None, "--format", "-f", help="re10k, motionctrl, nerfstudio, colmap, kitti, csv, chan, gltf or usd (default: guessed)."),
        char: Optional[Path] = typer.Option(None, "--char", help="kitti: an E.T. character track .npy (T x 3) -> a 1.7 m human subject."),
        intrinsics: Optional[Path] = typer.Option(None, "--intrinsics", help="kitti: an E.T. intrinsics .npy (fx, fy, cx, cy pixels)."),
        fps: Optional[float] = typer.Option(None, "--fps", help="Frame rate where the file holds none (or to override it)."),
        focal_mm: Optional[float] = typer.Option(None, "--focal-mm", help="Focal length where the file holds none."),
        unit_scale: Optional[float] = typer.Option(None, "--unit-scale", help="Scene units per metre in the file."),
        up: Optional[str] = typer.Option(None, "--up", help="nerfstudio: the file's up axis (auto, +y, -y, +z ...)."),
    ) -> None:
        """Read another tool's camera path into a lenscraft.trajectory file."""
        from lenscraft.formats import import_file

        opts = {"char": char, "intrinsics": intrinsics, "fps": fps, "focal_mm": focal_mm,
                "unit_scale": unit_scale, "up": up}
        traj = import_file(file, fmt, **{k: v for k, v in opts.items() if v is not None})
        traj.save(out)
        typer.echo(f"{out}: {traj.n_frames} frames at {traj.fps:g} fps"
                   + (", with subject" if traj.subject is not None else ""))
