"""The ``Trajectory`` type and the ``lenscraft.trajectory`` file (DESIGN.md §3, version 1).

A Trajectory is a thin view of one shot: per-frame camera position (T, 3) in world metres,
rotation (T, 4) world_from_camera quaternions [x, y, z, w], focal length (T,) in mm on
``sensor_mm`` (2,), at ``fps``; optionally the subject's per-frame box and the shot (SCD)
that was asked for. Every exporter, preview and report derives from it.
"""

from __future__ import annotations

import json
import math
import numbers
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from lenscraft.errors import InputError
from lenscraft.files import read_text, write_text_atomic
from lenscraft.geometry.lens import DEFAULT_SENSOR_MM

FORMAT_NAME = "lenscraft.trajectory"
FORMAT_VERSION = 1

# --- limits of a trajectory (one table; the validator, the resampler, the dataset
# generator and the CLI refuse what lies outside, naming the limit) ---------------------
#: most frames of one trajectory: 20 minutes at 30 fps
MAX_FRAMES = 36_000
#: farthest a camera or subject may be from the origin, metres (float32 keeps ~6 cm here)
MAX_DISTANCE_M = 1e6
#: frame rates, frames per second
FPS_RANGE = (1e-3, 1000.0)
#: focal length, mm (a 0.1 mm lens on a 36 mm sensor sees ~180 degrees)
FOCAL_RANGE_MM = (0.1, 1e5)
#: sensor width and height, mm
SENSOR_RANGE_MM = (0.1, 1000.0)
#: a subject's volume-box extents, metres (an ant is 3 mm tall, a building 30 m)
SUBJECT_SIZE_RANGE_M = (1e-4, 1e4)
#: |yaw| of the subject, radians (unwrapped headings grow; this only keeps them finite)
MAX_YAW_RAD = 1e6
#: a rotation quaternion may be off unit length by this much (it is then re-normalized)
QUATERNION_TOLERANCE = 1e-3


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
        self.center = _shaped(self.center, (-1, 3), "subject.center", "[x, y, z] a frame")
        t = len(self.center)
        self.size = _broadcast(self.size, (t, 3), "subject.size", "[w, h, d] (or one a frame)")
        self.yaw = _broadcast(self.yaw, (t,), "subject.yaw", "one number (or one a frame)")
        self.attention_center = _shaped(self.attention_center, (3,), "subject.attention_box.center",
                                        "[x, y, z]")
        if self.attention_size is None:
            self.attention_size = self.size[0].copy()
        self.attention_size = _shaped(self.attention_size, (3,), "subject.attention_box.size",
                                      "[w, h, d]")
        self.class_name = str(self.class_name)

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
    def from_dict(cls, d: Any) -> "SubjectTrack":
        if not isinstance(d, dict):
            raise InputError("trajectory file: subject must be an object {class, center, size, yaw}")
        ab = d.get("attention_box") or {}
        if not isinstance(ab, dict):
            raise InputError("trajectory file: subject.attention_box must be an object {center, size}")
        name = d.get("class", "object")
        if not isinstance(name, str):
            raise InputError(f"trajectory file: subject.class must be a name, got {name!r}")
        return cls(
            center=_array(d, "center", "subject.center"),
            size=_array(d, "size", "subject.size"),
            yaw=_array(d, "yaw", "subject.yaw"),
            class_name=name,
            attention_center=_array(ab, "center", "subject.attention_box.center", [0.0, 0.0, 0.0]),
            attention_size=None if "size" not in ab else _array(ab, "size", "subject.attention_box.size"),
        )

    def validate(self) -> None:
        """``InputError`` naming the field on a value outside the limits of this module."""
        _check_range(self.center, "subject.center", -MAX_DISTANCE_M, MAX_DISTANCE_M, "m", absolute=True)
        _check_range(self.size, "subject.size", *SUBJECT_SIZE_RANGE_M, "m")
        _check_range(self.yaw, "subject.yaw", -MAX_YAW_RAD, MAX_YAW_RAD, "rad", absolute=True)
        _check_range(self.attention_center, "subject.attention_box.center", -MAX_DISTANCE_M,
                     MAX_DISTANCE_M, "m", absolute=True)
        _check_range(self.attention_size, "subject.attention_box.size", 0.0,
                     SUBJECT_SIZE_RANGE_M[1], "m")


def _array(d: dict, key: str, where: str, default: Any = None) -> np.ndarray:
    """``d[key]`` as a float array; ``InputError`` naming ``where`` if it is missing, not
    numbers, or not finite."""
    if key not in d:
        if default is not None:
            return np.asarray(default, float)
        raise InputError(f"trajectory file: missing {where}")
    value = d[key]
    if isinstance(value, (str, bytes, dict)) or isinstance(value, bool):
        raise InputError(f"trajectory file: {where} must be numbers, got {type(value).__name__}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"trajectory file: {where} is not an array of numbers "
                         "(every row needs the same length)") from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"trajectory file: {where} holds NaN or infinite values")
    return a


def _number(d: dict, key: str, where: str, default: float) -> float:
    """A finite number field of a document (``"fps": "thirty"`` is an ``InputError``)."""
    value = d.get(key, default)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"trajectory file: {where} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"trajectory file: {where} must be finite, got {value}")
    return value


def _shaped(value: Any, shape: tuple[int, ...], where: str, expected: str) -> np.ndarray:
    try:
        a = np.asarray(value, float)
        return a.reshape(shape)
    except (TypeError, ValueError, OverflowError):
        got = np.shape(value) if not isinstance(value, str) else "text"
        raise InputError(f"trajectory: {where} must be {expected}, got shape {got}") from None


def _broadcast(value: Any, shape: tuple[int, ...], where: str, expected: str) -> np.ndarray:
    try:
        return np.broadcast_to(np.asarray(value, float), shape).copy()
    except (TypeError, ValueError, OverflowError):
        got = np.shape(value) if not isinstance(value, str) else "text"
        raise InputError(f"trajectory: {where} must be {expected} for {shape[0]} frames, got shape "
                         f"{got}; the subject track needs as many frames as the camera") from None


def _check_range(a: np.ndarray, where: str, lo: float, hi: float, unit: str,
                 absolute: bool = False) -> None:
    """``InputError`` naming ``where``, its worst entry and the limit unless every value of
    ``a`` is finite and in [lo, hi]."""
    a = np.asarray(a, float)
    if not np.all(np.isfinite(a)):
        raise InputError(f"trajectory: {where} holds NaN or infinite values")
    bad = (a < lo) | (a > hi)
    if np.any(bad):
        index = np.unravel_index(int(np.argmax(bad)), a.shape) if a.ndim else ()
        at = "".join(f"[{int(i)}]" for i in index)
        limit = f"|value| <= {hi:g}" if absolute else f"{lo:g} to {hi:g}"
        raise InputError(f"trajectory: {where}{at} = {float(a[index]):g} {unit} is out of range "
                         f"(limit: {limit} {unit})")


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
        self.position = _shaped(self.position, (-1, 3), "camera.position", "[x, y, z] a frame")
        t = len(self.position)
        self.rotation = _shaped(self.rotation, (-1, 4), "camera.rotation", "[x, y, z, w] a frame")
        focal = _shaped(self.focal_length_mm, (-1,), "camera.focal_length_mm", "one number a frame")
        if focal.size == 1 and t != 1:
            focal = np.full(t, float(focal[0]))
        self.focal_length_mm = focal
        self.sensor_mm = _shaped(self.sensor_mm, (2,), "camera.sensor_mm", "[width, height] in mm")
        if isinstance(self.fps, bool) or not isinstance(self.fps, numbers.Real):
            raise InputError(f"trajectory: fps must be a number, got {self.fps!r}")
        self.fps = float(self.fps)
        if self.shot is not None and not isinstance(self.shot, dict):
            raise InputError(f"trajectory: shot must be an object (a shot description), "
                             f"got {type(self.shot).__name__}")
        self.engine = str(self.engine)
        self.validate()

    # --- checks -------------------------------------------------------------------

    def validate(self) -> None:
        """The one check of a trajectory (every constructor, file, importer and engine
        output goes through it). ``InputError`` naming the field on: fewer than 2 or more
        than ``MAX_FRAMES`` frames, per-frame lists of different lengths, NaN or infinite
        values, values outside this module's limits (positions, focal lengths, sensor,
        fps, subject sizes), a subject track of another length than the camera, and
        rotations off unit length by more than ``QUATERNION_TOLERANCE`` (smaller errors
        are re-normalized)."""
        t = len(self.position)
        if t < 2:
            raise InputError(f"trajectory: {t} frame{'s' if t != 1 else ''}; a trajectory needs at "
                             "least 2 (camera.position holds one [x, y, z] a frame)")
        if t > MAX_FRAMES:
            raise InputError(f"trajectory: {t:,} frames is more than the limit of {MAX_FRAMES:,} "
                             "(20 minutes at 30 fps)")
        if len(self.rotation) != t or len(self.focal_length_mm) != t:
            raise InputError(
                f"trajectory: {t} positions but {len(self.rotation)} rotations and "
                f"{len(self.focal_length_mm)} focal lengths; every per-frame list needs one entry a frame"
            )
        _check_range(self.position, "camera.position", -MAX_DISTANCE_M, MAX_DISTANCE_M, "m",
                     absolute=True)
        if not np.all(np.isfinite(self.rotation)):
            raise InputError("trajectory: camera.rotation holds NaN or infinite values")
        _check_range(self.focal_length_mm, "camera.focal_length_mm", *FOCAL_RANGE_MM, "mm")
        _check_range(self.sensor_mm, "camera.sensor_mm", *SENSOR_RANGE_MM, "mm")
        _check_range(np.float64(self.fps), "fps", *FPS_RANGE, "frames/s")
        norms = np.linalg.norm(self.rotation, axis=-1)
        if np.any(np.abs(norms - 1.0) > QUATERNION_TOLERANCE):
            bad = int(np.argmax(np.abs(norms - 1.0)))
            raise InputError(
                f"trajectory: camera.rotation[{bad}] has norm {norms[bad]:.4g}; rotations must be "
                f"unit quaternions [x, y, z, w] (within {QUATERNION_TOLERANCE:g})"
            )
        self.rotation = self.rotation / norms[:, None]
        if self.subject is not None:
            if not isinstance(self.subject, SubjectTrack):
                raise InputError("trajectory: subject must be a SubjectTrack")
            if self.subject.n_frames != t:
                raise InputError(
                    f"trajectory: subject.center has {self.subject.n_frames} frames, the camera "
                    f"has {t}; the subject track needs one entry a camera frame"
                )
            self.subject.validate()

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
        shot = d.get("shot")
        if shot is not None and not isinstance(shot, dict):
            raise InputError(f"trajectory file: shot must be an object, got {type(shot).__name__}")
        engine = d.get("engine", "unknown")
        if not isinstance(engine, str):
            raise InputError(f"trajectory file: engine must be a name, got {engine!r}")
        position = _array(cam, "position", "camera.position")
        subj = d.get("subject")
        if isinstance(subj, dict) and isinstance(subj.get("center"), list) \
                and len(subj["center"]) != len(position):
            raise InputError(f"trajectory file: subject.center has {len(subj['center'])} frames, "
                             f"camera.position has {len(position)}; the subject track needs one "
                             "entry a camera frame")
        traj = cls(
            position=position,
            rotation=_array(cam, "rotation", "camera.rotation"),
            focal_length_mm=_array(cam, "focal_length_mm", "camera.focal_length_mm"),
            sensor_mm=_array(cam, "sensor_mm", "camera.sensor_mm", DEFAULT_SENSOR_MM),
            fps=_number(d, "fps", "fps", 30.0),
            subject=None if d.get("subject") is None else SubjectTrack.from_dict(d["subject"]),
            shot=shot,
            engine=engine,
            extra={k: v for k, v in d.items() if k not in known},
        )
        if "segments" in traj.extra:
            traj.segments  # noqa: B018 (checks the table against the frame count)
        return traj

    def save(self, path: str | Path) -> Path:
        """Write the JSON file atomically (temporary name in the same folder, then rename)."""
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: str | Path) -> "Trajectory":
        path = Path(path)
        try:
            data = json.loads(read_text(path))
        except json.JSONDecodeError as err:
            raise InputError(f"{path}: not JSON ({err})") from None
        except RecursionError:
            raise InputError(f"{path}: JSON nested too deeply") from None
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
            if isinstance(fps, bool) or not isinstance(fps, numbers.Real) or not (
                    FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
                raise InputError(f"--fps: must be a number from {FPS_RANGE[0]:g} to "
                                 f"{FPS_RANGE[1]:g}, got {fps!r}")
            count = round(self.duration * fps) + 1
            if count > MAX_FRAMES:
                raise InputError(f"--fps: {fps:g} fps over {self.duration:g} s makes {count:,} "
                                 f"frames, more than the limit of {MAX_FRAMES:,}")
            n_frames = int(count)
            new_fps = float(fps)
        else:
            if isinstance(n_frames, bool) or not isinstance(n_frames, numbers.Integral):
                raise InputError(f"--frames: expected a whole number of frames, got {n_frames!r}")
            if not 2 <= n_frames <= MAX_FRAMES:
                raise InputError(f"--frames: expected 2 to {MAX_FRAMES:,} frames (the limit), "
                                 f"got {n_frames:,}")
            n_frames = int(n_frames)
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
        extra = dict(self.extra)
        if "segments" in extra:
            extra["segments"] = remap_segments(self.segments, t_old, t_new)
        return Trajectory(
            lin(self.position), rot, lin(self.focal_length_mm), new_fps, self.sensor_mm,
            subj, self.shot, self.engine, extra,
        )


def remap_segments(segments: list[dict[str, Any]], t_old, t_new) -> list[dict[str, Any]]:
    """A segment table (``Trajectory.segments``) on frames at times ``t_old`` carried to frames
    at ``t_new`` (same span): each segment starts at the first new frame at or after its old
    first frame's time; segments left with no frame merge into the next (a cut is kept)."""
    t_new = np.asarray(t_new, float)
    starts = [int(np.searchsorted(t_new, t_old[seg["first"]] - 1e-9)) for seg in segments]
    out: list[dict[str, Any]] = []
    for k, seg in enumerate(segments):
        first = 0 if k == 0 else starts[k]
        last = len(t_new) - 1 if k == len(segments) - 1 else starts[k + 1] - 1
        if last < first:
            if k + 1 < len(segments) and seg.get("cut"):
                segments[k + 1] = {**segments[k + 1], "cut": True}
            continue
        if out and out[-1]["last"] >= first:
            continue
        out.append({"first": first, "last": last, "cut": bool(seg.get("cut", False)) and k > 0})
    out[-1]["last"] = len(t_new) - 1
    return out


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


__all__ = ["SubjectTrack", "Trajectory", "check_segments", "read_text", "warn",
           "write_text_atomic"]


def warn(message: str) -> None:
    """Library-level warning (the CLI shows these on stderr)."""
    warnings.warn(message, UserWarning, stacklevel=2)
