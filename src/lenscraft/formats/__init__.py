"""Camera formats in and out: exporters for the tools people use (glTF, USD, Blender, Nuke,
camera-controlled video models, nerfstudio, COLMAP, E.T.), importers for the camera paths
they already have. Conventions and every axis change: ``formats/conventions.py`` and
docs/formats.md.

>>> import numpy as np
>>> from lenscraft.trajectory import Trajectory
>>> traj = Trajectory(np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)), 35.0)
>>> "gltf" in EXPORT_FORMATS and "re10k" in IMPORT_FORMATS
True
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Optional

from lenscraft.errors import InputError
from lenscraft.formats._common import prepare
from lenscraft.trajectory import Trajectory


def _writer(module: str, name: str) -> Callable:
    def call(scene, path):
        import importlib

        return getattr(importlib.import_module(f"lenscraft.formats.{module}"), name)(scene, path)

    return call


# format -> (module, writer, default first-frame-relative, what is written)
_EXPORTERS = {
    "gltf": ("gltf", "write_gltf", False, ".glb"),
    "usd": ("usd", "write_usd", False, ".usda"),
    "blender": ("blender", "write_blender", False, ".py"),
    "re10k": ("opencv_text", "write_re10k", False, ".txt"),
    "motionctrl": ("opencv_text", "write_motionctrl", True, ".json"),
    "nerfstudio": ("nerfstudio", "write_nerfstudio", False, ".json"),
    "colmap": ("opencv_text", "write_colmap", False, "/"),
    "chan": ("tables", "write_chan", False, ".chan"),
    "csv": ("tables", "write_csv", False, ".csv"),
    "kitti": ("opencv_text", "write_kitti", False, ".txt"),
}
_IMPORTERS = {
    "re10k": ("opencv_text", "read_re10k"),
    "motionctrl": ("opencv_text", "read_motionctrl"),
    "nerfstudio": ("nerfstudio", "read_nerfstudio"),
    "colmap": ("opencv_text", "read_colmap"),
    "kitti": ("opencv_text", "read_kitti"),
    "csv": ("tables", "read_csv"),
    "chan": ("tables", "read_chan"),
    "gltf": ("gltf", "read_gltf"),
    "usd": ("usd", "read_usd"),
}

EXPORT_FORMATS: tuple[str, ...] = tuple(_EXPORTERS)
IMPORT_FORMATS: tuple[str, ...] = tuple(_IMPORTERS)


def _check_format(fmt: str, allowed: tuple[str, ...], verb: str) -> str:
    key = str(fmt).strip().lower()
    key = {"glb": "gltf", "usda": "usd", "bpy": "blender", "nuke": "chan", "realestate10k": "re10k",
           "et": "kitti"}.get(key, key)
    if key not in allowed:
        raise InputError(f"--format: unknown {verb} format {fmt!r}; {verb} formats: {', '.join(allowed)}")
    return key


def export(
    traj: Trajectory,
    fmt: str,
    path,
    *,
    relative: Optional[bool] = None,
    unit_scale: float = 1.0,
    frames: Optional[int] = None,
    fps: Optional[float] = None,
) -> list[Path]:
    """Write ``traj`` in format ``fmt`` (one of ``EXPORT_FORMATS``) to ``path``; returns the
    files written (COLMAP writes a folder of three). Every file is written atomically.

    relative: poses relative to frame 0 (frame 0 = the identity at the origin); ``None``
    takes the format's custom (MotionCtrl: relative; the others: world poses).
    unit_scale: scene units per metre (100 for centimetres). frames / fps: resample first
    (``Trajectory.resample``); both = that many frames played at that rate.
    """
    key = _check_format(fmt, EXPORT_FORMATS, "export")
    module, name, default_relative, _ = _EXPORTERS[key]
    scene = prepare(traj, relative=default_relative if relative is None else bool(relative),
                    unit_scale=unit_scale, frames=frames, fps=fps)
    return _writer(module, name)(scene, Path(path))


def guess_format(path) -> str:
    """The import format of ``path`` from its extension and, for .txt / .json, its content."""
    path = Path(path)
    if path.is_dir():
        if (path / "images.txt").exists():
            return "colmap"
        raise InputError(f"{path}: a folder without images.txt; give --format")
    suffix = path.suffix.lower()
    by_suffix = {".glb": "gltf", ".gltf": "gltf", ".usda": "usd", ".usd": "usd", ".usdc": "usd",
                 ".usdz": "usd", ".chan": "chan", ".csv": "csv"}
    if suffix in by_suffix:
        return by_suffix[suffix]
    from lenscraft.formats._common import read_text

    text = read_text(path)
    if suffix == ".json" or text.lstrip().startswith(("{", "[")):
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError(f"{path}: not JSON ({err})") from None
        if isinstance(doc, dict) and ("camera_path" in doc or "frames" in doc):
            return "nerfstudio"
        if isinstance(doc, list):
            return "motionctrl"
        raise InputError(f"{path}: JSON that is neither nerfstudio nor MotionCtrl; give --format ({', '.join(IMPORT_FORMATS)})")
    if path.name == "images.txt":
        return "colmap"
    counts = [len(line.split()) for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    rows = counts[1:] if counts and counts[0] == 1 else counts  # a URL line first, or not
    if rows and set(rows) <= {18, 19}:
        return "re10k"
    if counts and set(counts) == {12}:
        return "kitti"
    if counts and set(counts) <= {7, 8}:
        return "chan"
    raise InputError(f"{path}: cannot tell the camera format; give --format ({', '.join(IMPORT_FORMATS)})")


def import_file(path, fmt: Optional[str] = None, **opts) -> Trajectory:
    """Read a camera path from ``path`` in ``fmt`` (one of ``IMPORT_FORMATS``; ``None``
    guesses from the extension and content) into a Trajectory (world +Y up, metres).

    Options (each format says which it takes): fps, unit_scale (scene units per metre of the
    file), sensor_width_mm, focal_mm, char and intrinsics (kitti / E.T.), up (nerfstudio).
    Unknown focal lengths fall back to the default lens with a warning.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file")
    key = guess_format(path) if fmt is None else _check_format(fmt, IMPORT_FORMATS, "import")
    opts = {k: v for k, v in opts.items() if v is not None}
    import importlib

    module, name = _IMPORTERS[key]
    return getattr(importlib.import_module(f"lenscraft.formats.{module}"), name)(path, **opts)


__all__ = ["EXPORT_FORMATS", "IMPORT_FORMATS", "export", "import_file", "guess_format"]
