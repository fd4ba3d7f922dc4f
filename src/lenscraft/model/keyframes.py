"""Keyframe constraints, weightless: check user keyframes, and bend a generated track so it
passes through them exactly.

The network takes keyframes as unmasked encoder frames (the paper's "masked reference
trajectory"); its high-level tokens then carry what it read from them to the decoder, but 10
tokens in text space cannot pin a pose to the millimetre. ``project`` closes that gap: the
residual at every keyframe (position in metres, rotation as a rotation vector, log focal)
is interpolated linearly over the frames between keyframes (held constant before the first
and after the last) and added, so the output meets every keyframe and stays smooth.
docs/results.md reports the error before and after this step.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from lenscraft.errors import InputError

KEYFRAME_KEYS = ("frame", "position", "rotation", "focal_length_mm")


def _vector(kf: dict, key: str, n: int, where: str) -> np.ndarray:
    try:
        v = np.asarray(kf[key], dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{where}.{key}: expected {n} numbers, got {kf[key]!r}") from None
    if v.shape != (n,):
        raise InputError(f"{where}.{key}: expected {n} numbers, got {len(v)}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{where}.{key}: holds NaN or infinite values ({v.tolist()})")
    return v


def parse_keyframes(keyframes, n_frames: int) -> list[dict]:
    """Validate a list of ``{"frame": int, "position"?: [3], "rotation"?: [4] xyzw,
    "focal_length_mm"?: float}``; returns them sorted by frame with NumPy values.
    ``InputError`` for an index outside 0..n_frames-1, a repeated frame, NaN, a
    zero quaternion, a non-positive focal length, an unknown key or a keyframe with nothing."""
    if keyframes is None:
        return []
    if not isinstance(keyframes, (list, tuple)):
        raise InputError(f"keyframes: expected a list of objects, got {type(keyframes).__name__}")
    out, seen = [], set()
    for i, kf in enumerate(keyframes):
        where = f"keyframes[{i}]"
        if not isinstance(kf, dict):
            raise InputError(f"{where}: expected an object, got {kf!r}")
        unknown = set(kf) - set(KEYFRAME_KEYS)
        if unknown:
            raise InputError(f"{where}: unknown keys {sorted(unknown)}; allowed: {', '.join(KEYFRAME_KEYS)}")
        frame = kf.get("frame")
        if isinstance(frame, float) and frame.is_integer():
            frame = int(frame)
        if not isinstance(frame, (int, np.integer)) or isinstance(frame, bool):
            raise InputError(f"{where}.frame: expected an integer frame index, got {frame!r}")
        if not 0 <= frame < n_frames:
            raise InputError(f"{where}.frame: {frame} is out of range; the shot has frames 0..{n_frames - 1}")
        if frame in seen:
            raise InputError(f"{where}.frame: frame {frame} is given twice")
        seen.add(int(frame))
        k = {"frame": int(frame)}
        if "position" in kf:
            k["position"] = _vector(kf, "position", 3, where)
        if "rotation" in kf:
            q = _vector(kf, "rotation", 4, where)
            if np.linalg.norm(q) < 1e-6:
                raise InputError(f"{where}.rotation: a zero quaternion is no rotation")
            k["rotation"] = q / np.linalg.norm(q)
        if "focal_length_mm" in kf:
            f = kf["focal_length_mm"]
            if not isinstance(f, (int, float)) or isinstance(f, bool) or not math.isfinite(f) or f <= 0:
                raise InputError(f"{where}.focal_length_mm: expected a positive number, got {f!r}")
            k["focal_length_mm"] = float(f)
        if len(k) == 1:
            raise InputError(f"{where}: gives no position, rotation or focal_length_mm")
        out.append(k)
    return sorted(out, key=lambda k: k["frame"])


def _spread(frames: np.ndarray, values: np.ndarray, n_frames: int) -> np.ndarray:
    """Linear interpolation of per-keyframe values (K, D) over frames 0..n-1 -> (n, D)."""
    t = np.arange(n_frames)
    return np.stack([np.interp(t, frames, values[:, j]) for j in range(values.shape[1])], -1)


def project(position, rotation, focal_mm, keyframes: list[dict]):
    """Bend one track (position (T, 3), rotation (T, 4), focal_mm (T,)) through the parsed
    ``keyframes``; each component is corrected from the keyframes that give it."""
    position, rotation, focal_mm = (np.array(a, float) for a in (position, rotation, focal_mm))
    n = len(position)
    pos_k = [k for k in keyframes if "position" in k]
    if pos_k:
        f = np.array([k["frame"] for k in pos_k])
        res = np.stack([k["position"] for k in pos_k]) - position[f]
        position = position + _spread(f, res, n)
    rot_k = [k for k in keyframes if "rotation" in k]
    if rot_k:
        f = np.array([k["frame"] for k in rot_k])
        res = (Rotation.from_quat(np.stack([k["rotation"] for k in rot_k]))
               * Rotation.from_quat(rotation[f]).inv()).as_rotvec()
        rotation = (Rotation.from_rotvec(_spread(f, res, n)) * Rotation.from_quat(rotation)).as_quat()
        rotation = np.where(rotation[:, 3:4] < 0, -rotation, rotation)
    foc_k = [k for k in keyframes if "focal_length_mm" in k]
    if foc_k:
        f = np.array([k["frame"] for k in foc_k])
        res = np.log(np.array([k["focal_length_mm"] for k in foc_k]) / focal_mm[f])[:, None]
        focal_mm = focal_mm * np.exp(_spread(f, res, n)[:, 0])
    return position, rotation, focal_mm
