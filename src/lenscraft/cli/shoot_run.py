"""What ``lenscraft shoot`` does, apart from parsing its flags: build the spec, call
``lenscraft.shoot``, write the outputs so that a failure leaves no partial files."""

from __future__ import annotations

import math
import os
import tempfile
import warnings
from pathlib import Path
from typing import Optional

from lenscraft.errors import InputError


def _spec_dict(spec: Optional[Path], flags: dict, subject, subject_size, subject_motion, frames, fps) -> dict:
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


def run_shoot(*, prompt, out: Path, spec, flags, subject, subject_size, subject_motion, frames,
              fps, seed, engine, keyframes, source, export) -> list[Path]:
    """Film and write; returns the files written."""
    from lenscraft.api import shoot
    from lenscraft.language.schema import parse_spec, read_document
    from lenscraft.trajectory import Trajectory, write_text_atomic

    data = _spec_dict(spec, flags, subject, subject_size, subject_motion, frames, fps)
    parsed = parse_spec(data)
    kf = None
    if keyframes is not None:
        kf = read_document(keyframes)
        if isinstance(kf, dict) and "keyframes" in kf:
            kf = kf["keyframes"]
    src = Trajectory.load(source) if source is not None else None
    exporter = None
    if export is not None:
        try:
            from lenscraft.formats import export as exporter  # noqa: F811
        except ImportError:
            raise InputError("--export: the formats module (lenscraft.formats) is not available") from None
    traj = shoot(parsed, prompt=prompt, engine=engine, keyframes=kf, source=src, seed=seed)

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    preview_tmp = None
    try:
        render = _storyboard()
        if render is not None:
            fd, name = tempfile.mkstemp(prefix=".preview.", suffix=".png", dir=out)
            os.close(fd)
            preview_tmp = Path(name)
            render(traj, preview_tmp)
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(preview_tmp, 0o666 & ~umask)
        if exporter is not None:
            written += [Path(p) for p in exporter(traj, export, _export_path(out, export))]
        written.insert(0, traj.save(out / "trajectory.json"))
        if preview_tmp is not None:
            os.replace(preview_tmp, out / "preview.png")
            preview_tmp = None
            written.insert(1, out / "preview.png")
        else:
            warnings.warn("no preview.png: the storyboard renderer (lenscraft.preview) is not available")
    finally:
        if preview_tmp is not None:
            preview_tmp.unlink(missing_ok=True)
    return written


def _storyboard():
    try:
        from lenscraft.preview import render_storyboard
    except ImportError:
        return None
    return render_storyboard


def _export_path(out: Path, fmt: str) -> Path:
    """Where ``--export FMT`` writes: OUT/trajectory_<fmt><ext> (the format's usual extension;
    COLMAP writes a folder)."""
    key = fmt.strip().lower()
    try:
        from lenscraft import formats

        key = formats._check_format(fmt, formats.EXPORT_FORMATS, "export")
        ext = formats._EXPORTERS[key][3]
    except (AttributeError, KeyError):
        ext = ".out"
    return out / f"trajectory_{key}" if ext == "/" else out / f"trajectory_{key}{ext}"
