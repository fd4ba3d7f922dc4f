"""The shot inspector: what a camera trajectory actually shows (DESIGN.md §1 and §3).

It is the oracle of the simulator's tests and the metric of generated trajectories, so it
reads only what a trajectory file holds — the camera (position, rotation, focal length,
sensor) and, when present, the subject's boxes — never anything an engine knows besides.

>>> import numpy as np
>>> from lenscraft.geometry.rotations import look_at_quat
>>> pos = np.array([[[0.0, 1.6, 3.0]] * 5])                       # (B=1, T=5, 3)
>>> rot = look_at_quat(pos, np.array([0.0, 1.6, 0.0]))            # (1, 5, 4)
>>> out = inspect_batch(pos, rot, np.full((1, 5), 37.52), (36.0, 20.25), 30.0)
>>> MOVEMENT_TYPES[out["movement_type"][0]]                        # no subject: camera only
'static'
"""

from __future__ import annotations

import json
import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.rotations import yaw_pitch_roll
from lenscraft.inspect.frames import SHOT_SCALE, SubjectArrays, measure_frames
from lenscraft.inspect.movement import CHANNELS, Thresholds, read_movement
from lenscraft.inspect.segments import read_segments
from lenscraft.language.vocabulary import (
    CAMERA_ANGLES,
    MOVEMENT_SPEEDS,
    MOVEMENT_TYPES,
    SHOT_SIZES,
    SUBJECT_FRAMINGS,
    SUBJECT_VIEWS,
)
from lenscraft.trajectory import MAX_DISTANCE_M

__all__ = ["inspect_batch", "inspect_trajectory", "check_scene_depth", "read_segments", "shot_v2", "Reading",
           "Thresholds", "SubjectArrays", "SETUP_CODES"]

#: per-frame setup readings -> the vocabulary their codes index
SETUP_CODES: dict[str, tuple[str, ...]] = {
    "camera_angle": CAMERA_ANGLES,
    "shot_size": SHOT_SIZES,
    "subject_view": SUBJECT_VIEWS,
    "subject_framing": SUBJECT_FRAMINGS,
}


def _camera_arrays(position, rotation, focal_length_mm, sensor_mm, fps):
    position = np.asarray(position, float)
    rotation = np.asarray(rotation, float)
    focal = np.asarray(focal_length_mm, float)
    if position.ndim != 3 or position.shape[-1] != 3:
        raise InputError(f"position: expected shape (B, T, 3), got {position.shape}")
    b, t = position.shape[:2]
    if t < 2:
        raise InputError(f"position: a shot needs at least 2 frames, got {t}")
    if rotation.shape != (b, t, 4):
        raise InputError(f"rotation: expected shape {(b, t, 4)}, got {rotation.shape}")
    try:
        focal = np.broadcast_to(focal, (b, t))
    except ValueError:
        raise InputError(f"focal_length_mm: expected shape {(b, t)}, got {focal.shape}") from None
    sensor = np.asarray(sensor_mm, float).reshape(-1)
    for name, a in (("position", position), ("rotation", rotation), ("focal_length_mm", focal)):
        if not np.all(np.isfinite(a)):
            raise InputError(f"{name} holds NaN or infinite values")
    if np.any(focal <= 0):
        raise InputError("focal_length_mm must be positive")
    if sensor.shape != (2,) or np.any(sensor <= 0):
        raise InputError(f"sensor_mm: expected two positive numbers, got {sensor.tolist()}")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps must be positive, got {fps}")
    norm = np.linalg.norm(rotation, axis=-1, keepdims=True)
    if np.any(norm < 1e-9):
        raise InputError("rotation: zero quaternion")
    return position, rotation / norm, focal, sensor


#: shots read per vectorized pass (bounds the memory of the projected points: ~190 a frame)
CHUNK = 256


def inspect_batch(position, rotation, focal_length_mm, sensor_mm, fps, subject=None, *,
                  prefer_shot_size=None, thresholds: Thresholds = Thresholds(),
                  chunk: int = CHUNK) -> dict[str, np.ndarray]:
    """Read B camera shots of T frames.

    Parameters
    ----------
    position : (B, T, 3) camera positions, world metres.
    rotation : (B, T, 4) world_from_camera quaternions [x, y, z, w].
    focal_length_mm : (B, T) focal lengths (or anything broadcasting to it).
    sensor_mm : (2,) sensor width and height in mm.
    fps : frames per second (readings are per frame; kept for the record and for speeds).
    subject : a ``SubjectBatch`` (center (B, T, 3), size (B, 3) or (B, T, 3), yaw (B, T),
        abox_offset (B, 3), abox_size (B, 3)), a dict with those keys, or None (a camera
        path alone: only movement and speed are read).
    prefer_shot_size : optional (B,) or (B, T) shot-size codes (-1 = none). Where several
        sizes fit a frame equally well (``shot_size_match``: e.g. a book, whose ABox is its
        VBox), read this one when it is among them; otherwise the tightest that fits. It
        never overrides a size that fits worse. Default None: a blind reading.
    thresholds : tolerances of the movement reading (``movement.Thresholds``).
    chunk : shots per vectorized pass; larger batches are read ``chunk`` shots at a time
        (the same result, less memory).

    Returns
    -------
    dict of arrays. Per frame (B, T): ``shot_size``, ``camera_angle``, ``subject_view``,
    ``subject_framing`` (int codes into the vocabulary, -1 = unreadable or no subject),
    ``visible_fraction`` (NaN without a subject), ``elevation_deg``, ``azimuth_deg``,
    ``yaw_deg``, ``pitch_deg``, ``roll_deg``; ``framing_ndc`` (B, T, 2);
    ``occupancy_ratio`` (B, T, K), ``shot_size_match`` (B, T, K). Per shot (B,): ``movement_type``, ``movement_speed``
    (codes; speed -1 for static), ``speed_channel`` (index into ``movement.CHANNELS``) and
    the movement channels (``zoom``, ``yaw``, ``pitch``, ``roll``, ``distance``, ...).
    """
    position, rotation, focal, sensor = _camera_arrays(
        position, rotation, focal_length_mm, sensor_mm, fps)
    b, t = position.shape[:2]
    subj = None if subject is None else SubjectArrays.from_any(subject, b, t)
    prefer = None if prefer_shot_size is None else np.broadcast_to(
        np.asarray(prefer_shot_size, int).reshape(b, -1), (b, t))
    parts = []
    for lo in range(0, b, max(1, chunk)):
        sl = slice(lo, lo + max(1, chunk))
        parts.append(_inspect(position[sl], rotation[sl], focal[sl], sensor,
                              None if subj is None else subj.subset(sl),
                              None if prefer is None else prefer[sl], thresholds))
    if len(parts) == 1:
        return parts[0]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def _inspect(position, rotation, focal, sensor, subj, prefer, thresholds) -> dict[str, np.ndarray]:
    """``inspect_batch`` on checked arrays, one vectorized pass."""
    b, t = position.shape[:2]
    yaw, pitch, roll = yaw_pitch_roll(rotation)
    out: dict[str, np.ndarray] = {
        "yaw_deg": np.degrees(yaw), "pitch_deg": np.degrees(pitch), "roll_deg": np.degrees(roll),
    }
    if subj is None:
        for name in SETUP_CODES:
            out[name] = np.full((b, t), -1)
        out["visible_fraction"] = np.full((b, t), np.nan)
        roi_offset = None
    else:
        out.update(measure_frames(position, rotation, focal, sensor, subj, prefer))
        roi_offset = out["roi_offset"][:, 0]
    out.update(read_movement(position, rotation, focal, subj, roi_offset, thresholds))
    return out


@dataclass
class Reading:
    """What one trajectory shows. ``shot`` is the measured description in the SCD schema
    (DESIGN.md §2; movement at ``shot["movement"]["type"]``), ``frames`` the per-frame
    readings as lists, ``channels`` the per-shot movement measurements, ``arrays`` the raw
    output of ``inspect_batch`` for the one shot."""

    shot: dict[str, Any]
    frames: dict[str, list]
    channels: dict[str, float] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    #: v2 details (``segments.read_segments``): the segment table with frames, rates
    #: (multiples of the normal pace per axis), pace ratio, jitter and pivot
    v2: dict[str, Any] = field(default_factory=dict)
    #: E.T.'s per-pair translation tags (``--tags et``), names
    et_tags: list[str] | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {"shot": self.shot, "frames": self.frames, "channels": self.channels}
        if self.v2:
            out["v2"] = self.v2
        if self.et_tags is not None:
            out["et_tags"] = self.et_tags
        return out

    def to_json(self, indent: int | None = 1) -> str:
        """JSON text; with ``indent``, one line per field and per per-frame list."""
        if indent is None:
            return json.dumps(self.to_dict())
        pad = " " * indent

        def block(d: dict, compact: bool) -> str:
            items = [f"{pad * 2}{json.dumps(k)}: {json.dumps(v)}" for k, v in d.items()]
            return "{\n" + ",\n".join(items) + f"\n{pad}}}" if compact else json.dumps(d)

        parts = [f'{pad}"shot": {json.dumps(self.shot)}',
                 f'{pad}"frames": {block(self.frames, True)}',
                 f'{pad}"channels": {block(self.channels, True)}']
        if self.v2:
            parts.append(f'{pad}"v2": {json.dumps(self.v2)}')
        if self.et_tags is not None:
            parts.append(f'{pad}"et_tags": {json.dumps(self.et_tags)}')
        return "{\n" + ",\n".join(parts) + "\n}"


def _name(table, code) -> str | None:
    return None if code < 0 else table[int(code)]


def _setup(arrays, frame: int) -> dict[str, str]:
    out = {}
    for name, table in SETUP_CODES.items():
        value = _name(table, arrays[name][0, frame])
        if value is not None:
            out[name] = value
    return out


def _floats(a, digits: int = 4) -> list:
    return [None if not np.isfinite(x) else round(float(x), digits) + 0.0 for x in np.asarray(a).ravel()]


def reading_from_arrays(arrays: dict[str, np.ndarray], focal_mm, has_subject: bool) -> Reading:
    """Turn the ``inspect_batch`` output of one shot (B = 1) into a ``Reading``."""
    movement = {"type": MOVEMENT_TYPES[int(arrays["movement_type"][0])]}
    speed = _name(MOVEMENT_SPEEDS, arrays["movement_speed"][0])
    if speed is not None:
        movement["speed"] = speed
    shot: dict[str, Any] = {}
    frames: dict[str, list] = {}
    if has_subject:
        shot["initial"] = _setup(arrays, 0)
    shot["movement"] = movement
    if has_subject:
        shot["final"] = _setup(arrays, -1)
        for name, table in SETUP_CODES.items():
            frames[name] = [_name(table, c) for c in arrays[name][0]]
        ratio = arrays["occupancy_ratio"][0]
        shot_idx = arrays["shot_size"][0]
        occ = [float(ratio[i, k] / SHOT_SCALE[k]) if k >= 0 else None
               for i, k in enumerate(shot_idx)]
        frames["roi_occupancy"] = [None if v is None else round(v, 4) for v in occ]
        frames["visible_fraction"] = _floats(arrays["visible_fraction"][0])
        frames["elevation_deg"] = _floats(arrays["elevation_deg"][0], 2)
        frames["azimuth_deg"] = _floats(arrays["azimuth_deg"][0], 2)
        frames["framing_ndc"] = [_floats(p) for p in arrays["framing_ndc"][0]]
    for key in ("yaw_deg", "pitch_deg", "roll_deg"):
        frames[key] = _floats(arrays[key][0], 2)
    frames["focal_length_mm"] = _floats(focal_mm, 3)
    skip = {"movement_type", "movement_speed", "speed_channel"}
    channels = {k: round(float(v[0]), 5) for k, v in arrays.items()
                if k not in skip and np.ndim(v) == 1}
    channels["speed_channel"] = CHANNELS[int(arrays["speed_channel"][0])]
    return Reading(shot=shot, frames=frames, channels=channels, arrays=arrays)


def inspect_trajectory(traj, *, thresholds: Thresholds = Thresholds(), tags: str | None = None,
                       scene_depth: float | None = None) -> Reading:
    """Read one ``Trajectory`` (with or without a subject) -> ``Reading``: the v1 readings
    and, over them, the v2 shot of DESIGN.md §6 (``shot_v2``). ``tags="et"`` adds E.T.'s
    per-pair translation tags (``et_tags``). ``scene_depth`` (the file's units; default the
    file's own ``scene_depth_m``, which the importers write where the source fixes its
    scene's scale): for a path without a subject, how far away what it films is
    (``segments.read_segments``)."""
    subject = None
    if traj.subject is not None:
        s = traj.subject
        subject = {
            "center": s.center[None], "size": s.size[None], "yaw": s.yaw[None],
            "abox_offset": s.attention_center[None], "abox_size": s.attention_size[None],
        }
    arrays = inspect_batch(traj.position[None], traj.rotation[None], traj.focal_length_mm[None],
                           traj.sensor_mm, traj.fps, subject, thresholds=thresholds)
    reading = reading_from_arrays(arrays, traj.focal_length_mm, traj.subject is not None)
    subj = None if subject is None else SubjectArrays.from_any(subject, 1, traj.n_frames)
    v2 = read_segments(traj.position[None], traj.rotation[None], traj.focal_length_mm[None],
                       traj.sensor_mm, traj.fps, subj, arrays.get("roi_offset"),
                       scene_depth=_scene_depth(traj, scene_depth))[0]
    reading.shot = shot_v2(reading.shot, v2, arrays, traj.fps, traj.n_frames)
    reading.v2 = v2
    if tags is not None:
        if tags != "et":
            raise InputError(f"tags: unknown tagger {tags!r}; the one there is: et")
        from lenscraft.inspect.et_tags import et_tags, names

        reading.et_tags = names(et_tags(traj.position[None], traj.rotation[None], traj.fps))[0]
    return reading


#: the scene depths a path can be read with (its units): up to its positions' limit
SCENE_DEPTH_RANGE = (1e-6, MAX_DISTANCE_M)


def check_scene_depth(value, where: str = "scene_depth") -> float:
    """``value`` as a scene depth (a positive distance in the trajectory's units within
    ``SCENE_DEPTH_RANGE``), or ``InputError`` naming ``where``."""
    lo, hi = SCENE_DEPTH_RANGE
    if (isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value)
            or not lo <= value <= hi):
        raise InputError(f"{where}: expected the distance to what the camera films, in the "
                         f"trajectory's units ({lo:g} to {hi:g}), got {value!r}")
    return float(value)


def _scene_depth(traj, given) -> float | None:
    """The scene depth to read a subject-less path with: ``given``, else the file's
    ``scene_depth_m`` (None where neither is)."""
    if given is not None:
        return check_scene_depth(given)
    value = traj.extra.get("scene_depth_m")
    return None if value is None else check_scene_depth(value, "scene_depth_m")


def _movement_v2(seg: dict) -> dict[str, Any]:
    names = seg["names"]
    movement: dict[str, Any] = {"type": names[0] if len(names) == 1 else list(names)}
    for key in ("speed", "pace", "amount"):
        if key in seg:
            movement[key] = seg[key]
    return movement


#: a one-segment compound reading gives way to v1's single name when that name's axes are
#: in the set and every other axis moves at under V1_MAIN_SHARE of its rate and under
#: V1_FOLD_EXTENT normal paces x seconds in all (about half a ``slight`` amount of any axis:
#: 7.5 deg of pan, 5 deg of arc, a zoom of x1.12): a lens or framing correction along a v1
#: move, not a second move
V1_MAIN_SHARE = 0.5
V1_FOLD_EXTENT = 0.5


def _v1_holds(v1_type: str, seg: dict) -> bool:
    from lenscraft.language.vocabulary import MOVEMENT_AXIS

    axes = {a for a, _ in MOVEMENT_AXIS.get(v1_type, ())}
    rates = seg.get("rates", {})
    if not axes or not axes <= set(rates):
        return False
    main = max(abs(rates[a]) for a in axes)
    seconds = seg.get("duration_s", 0.0)
    return all(abs(r) < V1_MAIN_SHARE * main and abs(r) * seconds < V1_FOLD_EXTENT
               for a, r in rates.items() if a not in axes)


def shot_v2(shot_v1: dict, v2: dict, arrays: dict, fps: float, n_frames: int) -> dict:
    """The measured SCD (DESIGN.md §6) from the v1 reading ``shot_v1`` and the v2 segments.

    One segment keeps the v1 shape (``initial``/``movement``/``final``); its movement is the
    v1 reading where the v2 one is a single name too, or a set holding v1's name whose
    other axes move at under ``V1_MAIN_SHARE`` of its rate (a one-move shot reads as it
    always did), else the v2 set; pace and amount come from v2, with ``duration_s`` and ``style``.
    Several segments: ``segments`` (movement, duration_s, cut, initial after a cut, final)
    and ``style``."""
    segs = v2["segments"]
    has_subject = "initial" in shot_v1
    out: dict[str, Any] = {}
    if len(segs) == 1:
        seg = segs[0]
        out.update({k: v for k, v in shot_v1.items() if k != "movement"})
        movement = dict(shot_v1["movement"])
        single = len(seg["names"]) == 1
        if not _v1_holds(movement["type"], seg) and not (single and has_subject):
            movement = _movement_v2(seg)
        elif movement["type"] != "static":
            for key in ("pace", "amount"):
                if key in seg:
                    movement[key] = seg[key]
        out["movement"] = movement
        out["duration_s"] = round((n_frames - 1) / fps, 4)
        out["style"] = v2["style"]
        return {k: out[k] for k in ("initial", "movement", "final", "duration_s", "style") if k in out}
    if has_subject:
        out["initial"] = shot_v1["initial"]
    rows = []
    for seg in segs:
        row: dict[str, Any] = {"movement": _movement_v2(seg), "duration_s": round(seg["duration_s"], 4)}
        if seg["cut"]:
            row["cut"] = True
            if has_subject:
                row["initial"] = _setup(arrays, seg["first"])
        if has_subject:
            row["final"] = _setup(arrays, seg["last"])
        rows.append(row)
    out["segments"] = rows
    out["style"] = v2["style"]
    return out
