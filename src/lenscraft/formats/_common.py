"""What every exporter and importer shares: the prepared scene an exporter writes (resampled,
made first-frame-relative, scaled), number formatting, and line-by-line parsing that names
the file and line of any bad input."""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.lens import DEFAULT_FOCAL_MM, DEFAULT_SENSOR_MM, vertical_fov_rad
from lenscraft.geometry.rotations import quat_to_matrix, yaw_matrix
from lenscraft.trajectory import SubjectTrack, Trajectory


@dataclass
class Scene:
    """A trajectory ready to be written, still in LensCraft's axes (+Y up, camera looks -Z).

    position (T, 3) and subject_center (T, 3) are in scene units (metres x unit_scale);
    world_from_camera (T, 3, 3); focal_mm (T,); sensor_mm (2,); times (T,) seconds;
    subject_rotation (T, 3, 3) world_from_subject (a yaw unless the scene was made
    first-frame-relative); subject_size (T, 3) in scene units.
    """

    position: np.ndarray
    world_from_camera: np.ndarray
    focal_mm: np.ndarray
    sensor_mm: np.ndarray
    fps: float
    unit_scale: float
    relative: bool
    trajectory: Trajectory
    subject_center: Optional[np.ndarray] = None
    subject_rotation: Optional[np.ndarray] = None
    subject_size: Optional[np.ndarray] = None

    @property
    def n_frames(self) -> int:
        return len(self.position)

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_frames) / self.fps

    @property
    def vertical_fov_rad(self) -> np.ndarray:
        return vertical_fov_rad(self.focal_mm, self.sensor_mm[1])

    @property
    def aspect(self) -> float:
        return float(self.sensor_mm[0] / self.sensor_mm[1])


def prepare(
    traj: Trajectory,
    *,
    relative: bool = False,
    unit_scale: float = 1.0,
    frames: Optional[int] = None,
    fps: Optional[float] = None,
) -> Scene:
    """Resample (``frames`` and/or ``fps``; both = that many frames at that rate, i.e. retimed),
    express everything in frame 0's camera frame if ``relative`` (frame 0 becomes the identity
    pose at the origin), and scale lengths by ``unit_scale`` (scene units per metre)."""
    if not (isinstance(unit_scale, (int, float)) and math.isfinite(unit_scale) and unit_scale > 0):
        raise InputError(f"unit_scale: expected a positive number (scene units per metre), got {unit_scale!r}")
    if frames is not None and (int(frames) != frames or frames < 2):
        raise InputError(f"frames: expected an integer >= 2, got {frames!r}")
    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise InputError(f"fps: expected a positive number, got {fps!r}")
    if frames is not None:
        traj = traj.resample(n_frames=int(frames))
        if fps is not None:
            traj.fps = float(fps)
    elif fps is not None:
        traj = traj.resample(fps=float(fps))
    pos = traj.position.copy()
    rot = quat_to_matrix(traj.rotation)
    subj = traj.subject
    s_center = s_rot = s_size = None
    if subj is not None:
        s_center, s_rot, s_size = subj.center.copy(), yaw_matrix(subj.yaw), subj.size.copy()
    if relative:
        r0t, p0 = rot[0].T, pos[0].copy()
        pos = (pos - p0) @ r0t.T
        rot = r0t @ rot
        if subj is not None:
            s_center = (s_center - p0) @ r0t.T
            s_rot = r0t @ s_rot
    scale = float(unit_scale)
    return Scene(
        position=pos * scale, world_from_camera=rot, focal_mm=traj.focal_length_mm.copy(),
        sensor_mm=traj.sensor_mm.copy(), fps=traj.fps, unit_scale=scale, relative=bool(relative),
        trajectory=traj, subject_center=None if s_center is None else s_center * scale,
        subject_rotation=s_rot, subject_size=None if s_size is None else s_size * scale,
    )


# --- writing ------------------------------------------------------------------------------


def num(x: float) -> str:
    """Shortest text that reads back to the same float64 (so text formats round-trip exactly)."""
    x = float(x)
    if x == 0.0:
        return "0"
    return repr(x)


def nums(values) -> str:
    return " ".join(num(v) for v in np.asarray(values, float).ravel())


# --- reading ------------------------------------------------------------------------------


def read_text(path: Path) -> str:
    try:
        return Path(path).read_text()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file") from None
    except OSError as err:
        raise InputError(f"cannot read {path}: {err.strerror}") from None


def parse_numbers(path: Path, lineno: int, tokens: list[str]) -> np.ndarray:
    """Floats of one line; ``InputError`` naming file, line and the token on failure."""
    try:
        vals = np.array([float(t) for t in tokens])
    except ValueError:
        bad = next(t for t in tokens if not _is_float(t))
        raise InputError(f"{path} line {lineno}: {bad!r} is not a number") from None
    if not np.all(np.isfinite(vals)):
        raise InputError(f"{path} line {lineno}: NaN or infinite value")
    return vals


def _is_float(t: str) -> bool:
    try:
        float(t)
        return True
    except ValueError:
        return False


def numeric_rows(
    path: Path, text: str, columns: tuple[int, ...], *, what: str, skip: int = 0, comment: str = "#"
) -> list[tuple[int, np.ndarray]]:
    """(line number, floats) for each non-empty, non-comment line after the first ``skip``
    lines; every line must have one of ``columns`` numbers, else ``InputError`` naming the
    file, the line and the expected layout ``what``."""
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        if lineno <= skip:
            continue
        s = line.strip()
        if not s or s.startswith(comment):
            continue
        tokens = s.replace(",", " ").split()
        if len(tokens) not in columns:
            allowed = " or ".join(str(c) for c in columns)
            raise InputError(
                f"{path} line {lineno}: expected {allowed} numbers ({what}), got {len(tokens)}"
            )
        rows.append((lineno, parse_numbers(path, lineno, tokens)))
    if not rows:
        raise InputError(f"{path}: no camera lines found (expected {what})")
    return rows


def natural_key(name: str):
    """Sort key putting frame_2 before frame_10."""
    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name)]


def snap_fps(fps: float, rel_tol: float) -> float:
    """A frame rate recovered from rounded times, snapped to a common rate (an integer or an
    NTSC n x 1000/1001) when within ``rel_tol`` of it, the error the rounding can explain."""
    for base in range(1, 241):
        for cand in (float(base), base * 1000.0 / 1001.0):
            if abs(fps - cand) <= rel_tol * cand:
                return cand
    return fps


# --- building the result --------------------------------------------------------------------


def default_focal(fmt: str, path: Path, hint: str) -> float:
    warnings.warn(
        f"{path}: {fmt} holds no focal length; using the default {DEFAULT_FOCAL_MM} mm on a "
        f"{DEFAULT_SENSOR_MM[0]} x {DEFAULT_SENSOR_MM[1]} mm sensor ({hint})",
        UserWarning, stacklevel=3,
    )
    return DEFAULT_FOCAL_MM


def build_trajectory(
    fmt: str,
    path: Path,
    position: np.ndarray,
    world_from_camera: np.ndarray,
    focal_mm,
    *,
    fps: float,
    sensor_mm=DEFAULT_SENSOR_MM,
    unit_scale: float = 1.0,
    subject: Optional[SubjectTrack] = None,
    extra: Optional[dict] = None,
) -> Trajectory:
    """A Trajectory from imported poses in our axes; positions divided by ``unit_scale``."""
    from lenscraft.formats.conventions import quats_from_rotations

    if not (math.isfinite(unit_scale) and unit_scale > 0):
        raise InputError(f"unit_scale: expected a positive number, got {unit_scale!r}")
    position = np.asarray(position, float) / unit_scale
    t = len(position)
    info = {"format": fmt, "file": Path(path).name}
    info.update(extra or {})
    return Trajectory(
        position=position,
        rotation=quats_from_rotations(world_from_camera),
        focal_length_mm=np.broadcast_to(np.asarray(focal_mm, float), (t,)).copy(),
        fps=fps,
        sensor_mm=np.asarray(sensor_mm, float),
        subject=subject,
        shot=None,
        engine=f"import:{fmt}",
        extra={"imported_from": info},
    )


def warn_notes(notes: list[str]) -> None:
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=3)


def check_options(fmt: str, opts: dict, allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(opts) - set(allowed))
    if unknown:
        raise InputError(
            f"import {fmt}: unknown option(s) {', '.join(unknown)}; {fmt} accepts "
            f"{', '.join(allowed) if allowed else 'no options'}"
        )


def check_fps(fps) -> float:
    if fps is None:
        return None
    fps = float(fps)
    if not (math.isfinite(fps) and fps > 0):
        raise InputError(f"fps: expected a positive number, got {fps!r}")
    return fps


def lens_from_normalized(fx_n, fy_n, sensor_width_mm: float = DEFAULT_SENSOR_MM[0]):
    """Focal lengths (T,) in mm and the sensor (2,) from intrinsics normalized by the image
    size (fx / W, fy / H), on a sensor ``sensor_width_mm`` wide: focal = fx_n * width, and the
    sensor's height makes the vertical FOV match, height = focal / fy_n."""
    fx_n, fy_n = np.atleast_1d(np.asarray(fx_n, float)), np.atleast_1d(np.asarray(fy_n, float))
    if np.any(fx_n <= 0) or np.any(fy_n <= 0):
        raise InputError("intrinsics: focal lengths must be positive")
    focal = fx_n * sensor_width_mm
    height = float(np.median(focal / fy_n))
    return focal, np.array([float(sensor_width_mm), height])


def normalized_from_lens(focal_mm, sensor_mm):
    """Inverse of ``lens_from_normalized``: (fx / W (T,), fy / H (T,))."""
    focal_mm = np.asarray(focal_mm, float)
    return focal_mm / sensor_mm[0], focal_mm / sensor_mm[1]
