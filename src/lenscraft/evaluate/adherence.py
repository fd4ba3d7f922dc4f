"""Geometric adherence: does a generated shot show what was asked? Read by the inspector
(interface I), never by the engine that made the shot.

- per field: among the shots where a high-level field was asked, the share whose reading
  matches (initial fields at the first frame, final fields at the last, movement type and
  speed per shot). An unreadable reading (-1) counts as a miss.
- keyframe error: distance (in subject sizes) and angle (degrees) at the keyframes.
- motion statistics: mean speed, acceleration and jerk of the camera position in subject
  sizes per second^k, and their ratio to the reference (simulator) shots of the same
  requests -- jerk far above the simulator's is jitter.

Shapes: B batch, T frames.
"""

from __future__ import annotations

import numpy as np

from lenscraft.errors import InputError
from lenscraft.evaluate.features import ShotArrays, subject_scale
from lenscraft.language import vocabulary as V

#: reading names of the four setup fields and the two movement fields
_MOVEMENT_READING = {"type": "movement_type", "speed": "movement_speed"}


def subject_dict(shots: ShotArrays) -> dict[str, np.ndarray]:
    """The subject arrays in the inspector's dict form."""
    return {"center": shots.subject_center, "size": shots.subject_size, "yaw": shots.subject_yaw,
            "abox_offset": shots.abox_offset, "abox_size": shots.abox_size}


def read_shots(shots: ShotArrays) -> dict[str, np.ndarray]:
    """The inspector's readings of a batch (``lenscraft.inspect.inspect_batch``)."""
    from lenscraft.inspect import inspect_batch  # interface (I)

    return inspect_batch(shots.position, shots.rotation, shots.focal_length_mm, shots.sensor_mm,
                         shots.fps, subject_dict(shots))


def field_adherence(readings: dict[str, np.ndarray], codes: dict[str, np.ndarray]) -> dict[str, float]:
    """{dotted field: share of asked shots whose reading matches}; NaN when never asked.
    ``codes``: asked (B,) int codes per dotted field, -1 = not asked."""
    out = {}
    for section, fld in V.HIGH_LEVEL_FIELDS:
        key = V.field_key(section, fld)
        if key not in codes:
            continue
        asked = np.asarray(codes[key], int)
        if section == "movement":
            got = np.asarray(readings[_MOVEMENT_READING[fld]], int)
        else:
            per_frame = np.asarray(readings[fld], int)  # (B, T)
            got = per_frame[:, 0] if section == "initial" else per_frame[:, -1]
        m = asked >= 0
        out[key] = float(np.mean(got[m] == asked[m])) if m.any() else float("nan")
    return out


def motion_statistics(shots: ShotArrays) -> dict[str, float]:
    """Mean |velocity|, |acceleration|, |jerk| of the camera position, in subject sizes per
    s, s^2, s^3 (finite differences at the shots' fps), and mean angular speed in deg/s."""
    from lenscraft.geometry.rotations import rotation_angle_between

    if shots.n_frames < 4:
        raise InputError(f"motion statistics need at least 4 frames, got {shots.n_frames}")
    dt = 1.0 / shots.fps
    p = shots.position / subject_scale(shots)[:, None, None]
    v = np.diff(p, axis=1) / dt
    a = np.diff(v, axis=1) / dt
    j = np.diff(a, axis=1) / dt
    ang = rotation_angle_between(shots.rotation[:, 1:], shots.rotation[:, :-1]) / dt
    return {"speed": float(np.linalg.norm(v, axis=-1).mean()),
            "acceleration": float(np.linalg.norm(a, axis=-1).mean()),
            "jerk": float(np.linalg.norm(j, axis=-1).mean()),
            "angular_speed_deg": float(np.degrees(ang).mean())}


def keyframe_error(shots: ShotArrays, keyframes: list[list[dict]]) -> dict[str, float]:
    """Mean position error (subject sizes) and rotation error (deg) at the keyframes;
    ``keyframes[b]`` is sample b's list of {"frame", "position"?, "rotation"?}."""
    from lenscraft.geometry.rotations import rotation_angle_between

    if len(keyframes) != shots.batch_size:
        raise InputError(f"keyframes: {len(keyframes)} lists for {shots.batch_size} shots")
    scale = subject_scale(shots)
    dpos, dang = [], []
    for b, kfs in enumerate(keyframes):
        for kf in kfs:
            f = int(kf["frame"])
            if "position" in kf:
                dpos.append(np.linalg.norm(shots.position[b, f] - np.asarray(kf["position"])) / scale[b])
            if "rotation" in kf:
                dang.append(float(np.degrees(rotation_angle_between(shots.rotation[b, f], np.asarray(kf["rotation"])))))
    return {"position": float(np.mean(dpos)) if dpos else float("nan"),
            "rotation_deg": float(np.mean(dang)) if dang else float("nan")}


def adherence(shots: ShotArrays, codes: dict[str, np.ndarray], reference: ShotArrays | None = None,
              keyframes: list[list[dict]] | None = None) -> dict:
    """Everything above for one engine's batch: ``fields`` (per-field share), ``mean``
    (mean over the asked fields), ``motion`` and, with a reference, ``motion_ratio``
    (engine / reference); ``keyframes`` when given."""
    fields = field_adherence(read_shots(shots), codes)
    vals = [v for v in fields.values() if np.isfinite(v)]
    out = {"fields": fields, "mean": float(np.mean(vals)) if vals else float("nan"),
           "motion": motion_statistics(shots)}
    if reference is not None:
        ref = motion_statistics(reference)
        out["motion_ratio"] = {k: out["motion"][k] / ref[k] if ref[k] > 0 else float("nan") for k in ref}
    if keyframes is not None:
        out["keyframes"] = keyframe_error(shots, keyframes)
    return out
