"""``lenscraft shoot``: film a shot into a folder (trajectory.json + preview.png)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Tuple

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def shoot(
        prompt: Optional[str] = typer.Argument(None, help="Free-text description of the shot (needs the translator)."),
        out: Path = typer.Option(..., "--out", help="Output folder (created): trajectory.json, preview.png."),
        spec: Optional[Path] = typer.Option(None, "--spec", help="SCD / spec file (JSON or YAML; may hold subject, frames, fps)."),
        shot_size: Optional[str] = typer.Option(None, "--shot", help="Initial shot size (closeUp, CU, mediumShot, ...)."),
        angle: Optional[str] = typer.Option(None, "--angle", help="Initial camera angle (low, eye, high, overhead, birdsEye)."),
        view: Optional[str] = typer.Option(None, "--view", help="Initial subject view (front, back, left, threeQuarterFrontLeft, ...)."),
        framing: Optional[str] = typer.Option(None, "--framing", help="Initial framing (center, left, topRight, outerLeft, ...)."),
        movement: Optional[str] = typer.Option(None, "--movement", help="Movement type (dollyIn, panLeft, arcRight, follow, zoomIn, ...)."),
        speed: Optional[str] = typer.Option(None, "--speed", help="Speed (slowToFast, fastToSlow, constant, smoothStartStop)."),
        end_shot: Optional[str] = typer.Option(None, "--end-shot", help="Final shot size."),
        end_angle: Optional[str] = typer.Option(None, "--end-angle", help="Final camera angle."),
        end_view: Optional[str] = typer.Option(None, "--end-view", help="Final subject view."),
        end_framing: Optional[str] = typer.Option(None, "--end-framing", help="Final framing."),
        subject: Optional[str] = typer.Option(None, "--subject", help="Subject class (human, ant, car, building, ...)."),
        subject_size: Optional[Tuple[float, float, float]] = typer.Option(None, "--subject-size", help="Subject box W H D in metres."),
        subject_motion: Optional[str] = typer.Option(None, "--subject-motion", help="static, linear, circular, zigzag, spiral, figureEight, wave."),
        frames: Optional[int] = typer.Option(None, "--frames", help="Number of frames (default 30)."),
        fps: Optional[float] = typer.Option(None, "--fps", help="Frames per second (default 30)."),
        seed: int = typer.Option(0, "--seed", help="Random seed of the engine."),
        engine: str = typer.Option("simulator", "--engine", help="simulator, model, et or ccd."),
        keyframes: Optional[Path] = typer.Option(None, "--keyframes", help="JSON/YAML list of {frame, position?, rotation?, focal_length_mm?}."),
        source: Optional[Path] = typer.Option(None, "--source", help="A lenscraft.trajectory file to condition on (learned engines)."),
        export: Optional[str] = typer.Option(None, "--export", help="Also export to a format (gltf, usd, blender, nerfstudio, ...)."),
    ) -> None:
        """Film a shot: write OUT/trajectory.json and OUT/preview.png."""
        from lenscraft.cli.shoot_run import run_shoot

        written = run_shoot(
            prompt=prompt, out=out, spec=spec, flags={
                ("initial", "shot_size"): shot_size, ("initial", "camera_angle"): angle,
                ("initial", "subject_view"): view, ("initial", "subject_framing"): framing,
                ("movement", "type"): movement, ("movement", "speed"): speed,
                ("final", "shot_size"): end_shot, ("final", "camera_angle"): end_angle,
                ("final", "subject_view"): end_view, ("final", "subject_framing"): end_framing,
            }, subject=subject, subject_size=subject_size, subject_motion=subject_motion,
            frames=frames, fps=fps, seed=seed, engine=engine, keyframes=keyframes,
            source=source, export=export,
        )
        for path in written:
            typer.echo(str(path))
