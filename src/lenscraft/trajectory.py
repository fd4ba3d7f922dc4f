"""The ``Trajectory`` type and the ``lenscraft.trajectory`` file (DESIGN.md §3, version 1).

A Trajectory is a thin view of one shot: per-frame camera position (T, 3) in world metres,
rotation (T, 4) world_from_camera quaternions [x, y, z, w], focal length (T,) in mm on
``sensor_mm`` (2,), at ``fps``; optionally the subject's per-frame box and the shot (SCD)
that was asked for. Every exporter, preview and report derives from it.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from lenscraft.errors import InputError
from lenscraft.geometry.lens import DEFAULT_SENSOR_MM

FORMAT_NAME = "lenscraft.trajectory"
FORMAT_VERSION = 1


@dataclass
class SubjectTrack:
    """A subject's volume box per frame. ``center`` (T, 3) is the VBox centre in world
    metres, ``size`` (T, 3) its [w, h, d], ``yaw`` (T,) its heading about +Y (front = +Z);
    the attention box is fixed in the subject's frame (offset from the VBox centre)."""

    center: np.ndarray
    size: np.ndarray
    yaw: np.ndarray
    class_name: str = "human"
    attention_center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    attention_size: Optional[np.ndarray] = None  # None -> the whole VBox

    def __post_init__(self):
        self.center = np.asarray(self.center, float).reshape(-1, 3)
        t = len(self.center)
        self.size = np.broadcast_to(np.asarray(self.size, float), (t, 3)).copy()
        self.yaw = np.broadcast_to(np.asarray(self.yaw, float), (t,)).copy()
        self.attention_center = np.asarray(self.attention_center, float).reshape(3)
        if self.attention_size is None:
            self.attention_size = self.size[0].copy()
        self.attention_size = np.asarray(self.attention_size, float).reshape(3)

    @property
    def n_frames(self) -> int:
        return len(self.center)

    def to_dict(self) -> dict[str, Any]:
        return {
            "class": self.class_name,
            "center": self.center.tolist(),
            "size": self.size.tolist(),
            "yaw": self.yaw.tolist(),
            "attention_box": {
                "center": self.attention_center.tolist(),
                "size": self.attention_size.tolist(),
            },
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "SubjectTrack":
        ab = d.get("attention_box") or {}
        return cls(
            center=_array(d, "center", "subject.center"),
            size=_array(d, "size", "subject.size"),
            yaw=_array(d, "yaw", "subject.yaw"),
            class_name=str(d.get("class", "object")),
            attention_center=np.asarray(ab.get("center", [0.0, 0.0, 0.0]), float),
            attention_size=None if "size" not in ab else np.asarray(ab["size"], float),
        )


def _array(d: dict, key: str, where: str) -> np.ndarray:
    if key not in d:
        raise InputError(f"trajectory file: missing {where}")
    try:
        a = np.asarray(d[key], dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"trajectory file: {where} is not an array of numbers") from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"trajectory file: {where} holds NaN or infinite values")
    return a


@dataclass
class Trajectory:
    position: np.ndarray  # (T, 3) world metres
    rotation: np.ndarray  # (T, 4) world_from_camera [x, y, z, w]
    focal_length_mm: np.ndarray  # (T,)
    fps: float = 30.0
    sensor_mm: np.ndarray = field(default_factory=lambda: np.array(DEFAULT_SENSOR_MM))
    subject: Optional[SubjectTrack] = None
    shot: Optional[dict[str, Any]] = None
    engine: str = "simulator"
    extra: dict[str, Any] = field(default_factory=dict)  # any further top-level keys

    def __post_init__(self):
        self.position = np.asarray(self.position, float).reshape(-1, 3)
        t = len(self.position)
        self.rotation = np.asarray(self.rotation, float).reshape(-1, 4)
        focal = np.asarray(self.focal_length_mm, float)
        if focal.ndim == 0:
            focal = np.full(t, float(focal))
        self.focal_length_mm = focal.reshape(-1)
        self.sensor_mm = np.asarray(self.sensor_mm, float).reshape(2)
        self.fps = float(self.fps)
        self.validate()

    # --- checks -------------------------------------------------------------------

    def validate(self) -> None:
        """Raise ``InputError`` on inconsistent lengths, NaN, non-positive focal length or
        fps; re-normalize quaternions that are off unit length by < 1e-3, reject others."""
        t = len(self.position)
        if t < 1:
            raise InputError("trajectory: no frames")
        if len(self.rotation) != t or len(self.focal_length_mm) != t:
            raise InputError(
                f"trajectory: {t} positions but {len(self.rotation)} rotations and "
                f"{len(self.focal_length_mm)} focal lengths; every per-frame list needs one entry a frame"
            )
        for name in ("position", "rotation", "focal_length_mm"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise InputError(f"trajectory: camera.{name} holds NaN or infinite values")
        if np.any(self.focal_length_mm <= 0):
            raise InputError("trajectory: camera.focal_length_mm must be positive")
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise InputError(f"trajectory: fps must be positive, got {self.fps}")
        if np.any(self.sensor_mm <= 0):
            raise InputError("trajectory: camera.sensor_mm must be positive")
        norms = np.linalg.norm(self.rotation, axis=-1)
        if np.any(np.abs(norms - 1.0) > 1e-3):
            bad = int(np.argmax(np.abs(norms - 1.0)))
            raise InputError(
                f"trajectory: camera.rotation[{bad}] has norm {norms[bad]:.4f}; rotations must be "
                "unit quaternions [x, y, z, w]"
            )
        self.rotation = self.rotation / norms[:, None]
        if self.subject is not None and self.subject.n_frames != t:
            raise InputError(
                f"trajectory: subject has {self.subject.n_frames} frames, camera has {t}"
            )

    # --- basics -------------------------------------------------------------------

    @property
    def n_frames(self) -> int:
        return len(self.position)

    @property
    def times(self) -> np.ndarray:
        """Frame times in seconds (T,): frame i at i / fps."""
        return np.arange(self.n_frames) / self.fps

    @property
    def duration(self) -> float:
        return (self.n_frames - 1) / self.fps

    @property
    def segments(self) -> list[dict[str, Any]]:
        """The shot's segments (DESIGN.md §6): ``[{"first": i, "last": j, "cut": bool}, ...]``,
        frames i..j inclusive, every frame in exactly one segment, in order. A file without
        a ``segments`` key is one segment over every frame."""
        table = self.extra.get("segments")
        if table is None:
            return [{"first": 0, "last": self.n_frames - 1, "cut": False}]
        return check_segments(table, self.n_frames)

    # --- file ---------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "fps": self.fps,
            "camera": {
                "position": self.position.tolist(),
                "rotation": self.rotation.tolist(),
                "focal_length_mm": self.focal_length_mm.tolist(),
                "sensor_mm": self.sensor_mm.tolist(),
            },
        }
        if self.subject is not None:
            d["subject"] = self.subject.to_dict()
        if self.shot is not None:
            d["shot"] = self.shot
        d["engine"] = self.engine
        d.update(self.extra)
        return d

    @classmethod
    def from_dict(cls, d: Any) -> "Trajectory":
        if not isinstance(d, dict) or d.get("format") != FORMAT_NAME:
            raise InputError(
                f"not a {FORMAT_NAME} file (missing \"format\": \"{FORMAT_NAME}\"); "
                "use `lenscraft import` for other camera formats"
            )
        if d.get("version") != FORMAT_VERSION:
            raise InputError(f"{FORMAT_NAME} version {d.get('version')!r} is not supported (expected 1)")
        cam = d.get("camera")
        if not isinstance(cam, dict):
            raise InputError("trajectory file: missing camera")
        known = {"format", "version", "fps", "camera", "subject", "shot", "engine"}
        return cls(
            position=_array(cam, "position", "camera.position"),
            rotation=_array(cam, "rotation", "camera.rotation"),
            focal_length_mm=_array(cam, "focal_length_mm", "camera.focal_length_mm"),
            sensor_mm=np.asarray(cam.get("sensor_mm", DEFAULT_SENSOR_MM), float),
            fps=float(d.get("fps", 30.0)),
            subject=None if d.get("subject") is None else SubjectTrack.from_dict(d["subject"]),
            shot=d.get("shot"),
            engine=str(d.get("engine", "unknown")),
            extra={k: v for k, v in d.items() if k not in known},
        )

    def save(self, path: str | Path) -> Path:
        """Write the JSON file atomically (temporary name in the same folder, then rename)."""
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: str | Path) -> "Trajectory":
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except OSError as err:
            raise InputError(f"cannot read {path}: {err.strerror}") from None
        except json.JSONDecodeError as err:
            raise InputError(f"{path}: not JSON ({err})") from None
        try:
            return cls.from_dict(data)
        except InputError as err:
            raise InputError(f"{path}: {err}") from None

    # --- resampling ---------------------------------------------------------------

    def resample(self, n_frames: Optional[int] = None, fps: Optional[float] = None) -> "Trajectory":
        """The same motion over the same duration with ``n_frames`` frames, or at ``fps``
        (frame count from the duration). Positions and focal lengths are interpolated
        linearly, rotations by slerp, the subject likewise (yaw unwrapped)."""
        if (n_frames is None) == (fps is None):
            raise InputError("resample: give exactly one of n_frames or fps")
        if fps is not None:
            if not fps > 0:
                raise InputError(f"resample: fps must be positive, got {fps}")
            n_frames = int(round(self.duration * fps)) + 1
            new_fps = float(fps)
        else:
            if n_frames < 2:
                raise InputError(f"resample: need at least 2 frames, got {n_frames}")
            new_fps = (n_frames - 1) / self.duration if self.duration > 0 else self.fps
        t_old = self.times
        t_new = np.linspace(0.0, self.duration, n_frames)

        def lin(a):
            a = np.asarray(a, float)
            flat = a.reshape(len(a), -1)
            cols = [np.interp(t_new, t_old, flat[:, j]) for j in range(flat.shape[1])]
            return np.stack(cols, -1).reshape((n_frames,) + a.shape[1:])

        if self.n_frames > 1:
            rot = Slerp(t_old, Rotation.from_quat(self.rotation))(t_new).as_quat()
        else:
            rot = np.repeat(self.rotation, n_frames, 0)
        subj = None
        if self.subject is not None:
            s = self.subject
            subj = SubjectTrack(
                lin(s.center), lin(s.size), lin(np.unwrap(s.yaw)), s.class_name,
                s.attention_center, s.attention_size,
            )
        return Trajectory(
            lin(self.position), rot, lin(self.focal_length_mm), new_fps, self.sensor_mm,
            subj, self.shot, self.engine, dict(self.extra),
        )


_UMASK = os.umask(0)
os.umask(_UMASK)


def check_segments(table: Any, n_frames: int) -> list[dict[str, Any]]:
    """Validate a segment table against ``n_frames``; ``InputError`` naming the entry."""
    if not isinstance(table, list) or not table:
        raise InputError("trajectory: segments must be a non-empty list of {first, last, cut}")
    out, expect = [], 0
    for k, seg in enumerate(table):
        if not isinstance(seg, dict) or not {"first", "last"} <= set(seg):
            raise InputError(f"trajectory: segments[{k}] must be an object with first and last")
        first, last, cut = seg["first"], seg["last"], seg.get("cut", False)
        if any(isinstance(v, bool) or not isinstance(v, int) for v in (first, last)):
            raise InputError(f"trajectory: segments[{k}].first/last must be whole frame numbers")
        if first != expect or last < first:
            raise InputError(f"trajectory: segments[{k}] covers frames {first}..{last}; expected it "
                             f"to start at frame {expect} and end at or after it")
        if not isinstance(cut, bool):
            raise InputError(f"trajectory: segments[{k}].cut must be true or false")
        out.append({"first": first, "last": last, "cut": cut})
        expect = last + 1
    if expect != n_frames:
        raise InputError(f"trajectory: segments end at frame {expect - 1}, the camera has {n_frames} frames")
    return out


def write_text_atomic(path: str | Path, text: str | bytes) -> Path:
    """Write a file so that readers never see half of it: temporary file in the same
    folder, fsync, then ``os.replace``. Raises ``InputError`` if the folder is unwritable."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise InputError(f"cannot write to {path.parent}: {err.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(text.encode() if isinstance(text, str) else text)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file normal permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def warn(message: str) -> None:
    """Library-level warning (the CLI shows these on stderr)."""
    warnings.warn(message, UserWarning, stacklevel=2)
