"""Add-ons for other tools, written out from the package: ``lenscraft addon blender``.

The Blender add-on's source is ``addon/lenscraft_blender/`` (Blender's own Python runs it;
it never imports lenscraft). ``build_blender_zip`` packs it the way Blender's
Preferences -> Add-ons -> Install from Disk expects: a zip holding the module's folder.

>>> import tempfile, zipfile, pathlib
>>> out = build_blender_zip(pathlib.Path(tempfile.mkdtemp()) / "lenscraft_blender.zip")
>>> sorted(zipfile.ZipFile(out).namelist())
['lenscraft_blender/__init__.py']
"""

from __future__ import annotations

import zipfile
from importlib import resources
from pathlib import Path

from lenscraft.errors import InputError
from lenscraft.trajectory import write_text_atomic

BLENDER_MODULE = "lenscraft_blender"


def blender_addon_files() -> dict[str, bytes]:
    """The add-on's files: path inside the zip -> bytes."""
    root = resources.files("lenscraft.addon").joinpath(BLENDER_MODULE)
    return {f"{BLENDER_MODULE}/{f.name}": f.read_bytes() for f in sorted(root.iterdir(), key=lambda f: f.name)
            if f.is_file() and f.name.endswith(".py")}


def build_blender_zip(out: str | Path) -> Path:
    """Write the Blender add-on zip to ``out`` (atomically) and return the path."""
    out = Path(out)
    if out.is_dir():
        raise InputError(f"--out: {out} is a folder; give the zip's file name")
    if out.suffix.lower() != ".zip":
        raise InputError(f"--out: {out} should end in .zip (Blender installs add-ons from a zip)")
    import io

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in blender_addon_files().items():
            info = zipfile.ZipInfo(name, date_time=(2024, 7, 16, 0, 0, 0))  # reproducible bytes
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, data)
    return write_text_atomic(out, buf.getvalue())


__all__ = ["BLENDER_MODULE", "blender_addon_files", "build_blender_zip"]
