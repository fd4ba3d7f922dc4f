"""``lenscraft shoot``: film a shot into a folder (trajectory.json + preview.png)."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from lenscraft.errors import InputError


def register(app: typer.Typer) -> None:
    @app.command()
    def shoot(
        prompt: str | None = typer.Argument(None, help="Free-text description of the shot (needs the translator)."),
        out: Path = typer.Option(..., "--out", help="Output folder (created): trajectory.json, preview.png."),
        spec: Path | None = typer.Option(None, "--spec", help="SCD / spec file (JSON or YAML; may hold subject, frames, fps)."),
        shot_size: str | None = typer.Option(None, "--shot", help="Initial shot size (closeUp, CU, mediumShot, ...)."),
        angle: str | None = typer.Option(None, "--angle", help="Initial camera angle (low, eye, high, overhead, birdsEye)."),
        view: str | None = typer.Option(None, "--view", help="Initial subject view (front, back, left, threeQuarterFrontLeft, ...)."),
        framing: str | None = typer.Option(None, "--framing", help="Initial framing (center, left, topRight, outerLeft, ...)."),
        movement: str | None = typer.Option(None, "--movement", help="Movement type (dollyIn, panLeft, arcRight, follow, zoomIn, ...); several at once with commas: truckRight,dollyIn."),
        speed: str | None = typer.Option(None, "--speed", help="Speed profile (slowToFast, fastToSlow, constant, smoothStartStop)."),
        pace: str | None = typer.Option(None, "--pace", help="How fast the move goes: slow, normal, fast (physical, scaled to the subject)."),
        amount: str | None = typer.Option(None, "--amount", help="How far: slight, small, medium, large, full (a whole turn)."),
        duration: float | None = typer.Option(None, "--duration", help="Seconds the shot lasts (default: as long as its move takes at its pace)."),
        style: str | None = typer.Option(None, "--style", help="Camera style: locked, steadicam, handheld, shaky."),
        end_shot: str | None = typer.Option(None, "--end-shot", help="Final shot size."),
        end_angle: str | None = typer.Option(None, "--end-angle", help="Final camera angle."),
        end_view: str | None = typer.Option(None, "--end-view", help="Final subject view."),
        end_framing: str | None = typer.Option(None, "--end-framing", help="Final framing."),
        subject: str | None = typer.Option(None, "--subject", help="Subject class (human, ant, car, building, ...)."),
        subject_size: tuple[float, float, float] | None = typer.Option(None, "--subject-size", help="Subject box W H D in metres."),
        subject_motion: str | None = typer.Option(None, "--subject-motion", help="static, linear, circular, zigzag, spiral, figureEight, wave."),
        frames: int | None = typer.Option(None, "--frames", help="Number of frames (default 30)."),
        fps: float | None = typer.Option(None, "--fps", help="Frames per second (default 30)."),
        seed: int = typer.Option(0, "--seed", help="Random seed of the engine."),
        engine: str = typer.Option("simulator", "--engine", help="simulator, model, et or ccd."),
        keyframes: Path | None = typer.Option(None, "--keyframes", help="JSON/YAML list of {frame, position?, rotation?, focal_length_mm?}."),
        source: Path | None = typer.Option(None, "--source", help="A lenscraft.trajectory file to condition on (learned engines)."),
        export: str | None = typer.Option(None, "--export", help="Also export to a format (gltf, usd, blender, nerfstudio, ...)."),
    ) -> None:
        """Film a shot: write OUT/trajectory.json and OUT/preview.png."""
        from lenscraft.api import save_shot
        from lenscraft.api import shoot as film
        from lenscraft.language.schema import parse_spec, read_document
        from lenscraft.trajectory import Trajectory

        if prompt is not None and spec is None and _spec_path(prompt):
            # `lenscraft shoot shot.yaml --out d`: a spec file, not a prompt
            spec, prompt = Path(prompt), None
        data = _spec_dict(spec, {
                ("initial", "shot_size"): shot_size, ("initial", "camera_angle"): angle,
                ("initial", "subject_view"): view, ("initial", "subject_framing"): framing,
                ("movement", "type"): _names(movement), ("movement", "speed"): speed,
                ("movement", "pace"): pace, ("movement", "amount"): amount,
                ("final", "shot_size"): end_shot, ("final", "camera_angle"): end_angle,
                ("final", "subject_view"): end_view, ("final", "subject_framing"): end_framing,
            }, subject, subject_size, subject_motion, frames, fps)
        if style is not None:
            data["style"] = style
        if duration is not None:
            if not (math.isfinite(duration) and duration > 0):
                raise InputError(f"--duration: must be a positive number of seconds, got {duration}")
            data["duration_s"] = duration
        kf = None if keyframes is None else read_document(keyframes)
        if isinstance(kf, dict) and "keyframes" in kf:
            kf = kf["keyframes"]
        src = None if source is None else Trajectory.load(source)
        if export is not None:
            try:
                import lenscraft.formats  # noqa: F401
            except ImportError:
                raise InputError("--export: the formats module (lenscraft.formats) is not available") from None
        traj = film(parse_spec(data), prompt=prompt, engine=engine, keyframes=kf, source=src, seed=seed)
        _say_reading(traj)
        for path in save_shot(traj, out, export=export):
            typer.echo(str(path))


def _spec_path(text: str) -> bool:
    """True when ``text`` names an existing JSON or YAML file (given where a prompt goes)."""
    p = Path(text)
    try:
        return p.suffix.lower() in (".json", ".yaml", ".yml") and p.is_file()
    except OSError:
        return False


def _names(movement: str | None):
    """``--movement a,b`` -> a list of names done together (one name stays a string)."""
    if movement is None or "," not in movement:
        return movement
    return [m.strip() for m in movement.split(",") if m.strip()]


def _say_reading(traj) -> None:
    """With a prompt: the reading that was filmed, and the phrases it could not film."""
    import json

    from lenscraft.trajectory import warn

    tr = traj.extra.get("translation")
    if not tr:
        return
    typer.echo(f"filmed reading #{tr.get('rank', 1)}: {json.dumps(tr.get('shot', {}))}", err=True)
    for phrase in tr.get("unsupported", []) or []:
        warn(f"the prompt asks for something LensCraft cannot film yet, left out: {phrase!r}")


def _spec_dict(spec: Path | None, flags: dict, subject, subject_size, subject_motion, frames, fps) -> dict:
    from lenscraft.language.schema import read_document

    data = {} if spec is None else read_document(spec)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{spec}: expected a mapping (an SCD or a spec), got {type(data).__name__}")
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for (section, field), value in flags.items():
        if value is not None:
            part = data.get(section) or {}
            part[field] = value
            data[section] = part
    subj = dict(data.get("subject") or {})
    if subject is not None:
        subj["class"] = subject
    if subject_size is not None:
        bad = [v for v in subject_size if not (math.isfinite(v) and v > 0)]
        if bad:
            raise InputError(f"--subject-size: every extent must be a positive number of metres, got {list(subject_size)}")
        subj["size"] = list(subject_size)
    if subject_motion is not None:
        subj["motion"] = subject_motion
    if subj:
        data["subject"] = subj
    if frames is not None:
        if frames < 2:
            raise InputError(f"--frames: a shot needs at least 2 frames, got {frames}")
        data["frames"] = frames
    if fps is not None:
        if not (math.isfinite(fps) and fps > 0):
            raise InputError(f"--fps: must be a positive number, got {fps}")
        data["fps"] = fps
    return data
