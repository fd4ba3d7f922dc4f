"""The normalization the model needs, in one place: the canonical subject-relative frame
and the dataset statistics in it, computed at generation time and saved as
``DIR/normalization.json`` beside the shards.

Canonical frame of a shot: ``geometry.canonical.CanonicalFrame``, the frame the network's
features use (why: subject sizes span 1 cm to 30 m and headings are arbitrary, so world
coordinates mix "what the shot is" with "where and how big the subject is"):

- origin at the subject's first-frame ground point ``(cx, 0, cz)``, axes turned by the
  subject's heading at frame 0 (so +Z is the subject's front, +X its own left, +Y up),
  lengths divided by the subject's **characteristic length** ``L = max(w, h, d)`` of its
  VBox (the ground stays at y = 0: a camera's height above it is part of the shot);
- camera rotations expressed in that frame (``subject0_from_camera``);
- focal length as ``log(focal_mm / DEFAULT_FOCAL_MM)``; subject size as ``log(size / L)``
  plus ``log L`` itself.

These statistics describe a dataset (``DIR/normalization.json``, the torch dataset's
``canonical=True`` items); the network fits its own ``model.representation.Normalization``
on its feature layout (rotation as 6D or Euler, per config) from the same frame.

Statistics are per-channel mean and standard deviation of each feature over every frame
of every shot (``FEATURES``), accumulated from per-shard float64 sums merged in shard
order, so they do not depend on the number of workers. World-frame camera positions get
statistics too (the paper's z-scoring, REFERENCE.md §2).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError
from lenscraft.files import write_text_atomic
from lenscraft.geometry.canonical import CanonicalFrame
from lenscraft.geometry.lens import DEFAULT_FOCAL_MM

FILE_NAME = "normalization.json"
FORMAT = "lenscraft.normalization"
VERSION = 1

#: feature -> number of channels
FEATURES: dict[str, int] = {
    "camera_position": 3,  # canonical frame, units of L
    "camera_rotation": 4,  # canonical frame quaternion [x, y, z, w] (stats for reference)
    "log_focal": 1,
    "subject_center": 3,  # canonical frame, units of L (displacement since frame 0)
    "subject_yaw": 1,  # heading relative to frame 0, radians
    "log_size": 3,  # log(size / L)
    "log_length": 1,  # log L (metres)
    "world_camera_position": 3,  # world metres
}


def characteristic_length(size):
    """``L = max(w, h, d)`` of VBox sizes (..., 3) -> (...,), metres."""
    return np.max(np.asarray(size, float), axis=-1)


def _unyaw_quats(q, yaw0):
    """q_y(-yaw0) * q for quaternions (B, T, 4) [x, y, z, w] and yaw0 (B,)."""
    h = -0.5 * yaw0[:, None]
    bw, by = np.cos(h), np.sin(h)  # the yaw quaternion (0, by, 0, bw)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([bw * x + by * z, bw * y + by * w, bw * z - by * x, bw * w - by * y], axis=-1)


def to_canonical(camera_position, camera_rotation, focal_length_mm, subject_center,
                 subject_size, subject_yaw) -> dict[str, np.ndarray]:
    """Express shots in their canonical subject frames.

    Parameters: camera_position (B, T, 3) world metres; camera_rotation (B, T, 4)
    world_from_camera [x, y, z, w]; focal_length_mm (B, T); subject_center (B, T, 3);
    subject_size (B, 3); subject_yaw (B, T).

    Returns a dict keyed like ``FEATURES``: (B, T, C) arrays for per-frame features,
    (B, 1, C) for ``log_size`` and ``log_length``.

    >>> import numpy as np
    >>> c = to_canonical(np.array([[[0., 1., 5.]]]), np.array([[[0, 0, 0, 1.]]]),
    ...                  np.array([[50.]]), np.zeros((1, 1, 3)), np.array([[1., 2., 1.]]),
    ...                  np.zeros((1, 1)))
    >>> c["camera_position"].round(3).tolist()
    [[[0.0, 0.5, 2.5]]]
    """
    pos = np.asarray(camera_position, float)
    b, t, _ = pos.shape
    center = np.asarray(subject_center, float)
    size = np.asarray(subject_size, float).reshape(b, 3)
    yaw = np.asarray(subject_yaw, float).reshape(b, t)
    length = characteristic_length(size)  # (B,)
    frame = CanonicalFrame.of_subject(center, yaw, size)
    cam = frame.points_to_canonical(pos)
    subj = frame.points_to_canonical(center)
    quat = _unyaw_quats(np.asarray(camera_rotation, float), frame.yaw)
    quat = np.where(quat[..., 3:4] < 0, -quat, quat)  # one hemisphere (w >= 0)
    return {
        "camera_position": cam,
        "camera_rotation": quat,
        "log_focal": np.log(np.asarray(focal_length_mm, float) / DEFAULT_FOCAL_MM)[..., None],
        "subject_center": subj,
        "subject_yaw": np.unwrap(yaw - yaw[:, :1], axis=1)[..., None],
        "log_size": np.log(size / length[:, None])[:, None, :],
        "log_length": np.log(length)[:, None, None],
        "world_camera_position": pos,
    }


def partial_sums(canonical: dict[str, np.ndarray]) -> dict[str, list]:
    """Sufficient statistics of one shard: per feature [count, sum (C,), sum of squares (C,)]
    as JSON-ready float lists (float64)."""
    out = {}
    for name, ch in FEATURES.items():
        x = canonical[name].reshape(-1, ch)
        out[name] = [len(x), x.sum(axis=0).tolist(), np.square(x).sum(axis=0).tolist()]
    return out


def merge_sums(parts: list[dict[str, list]]) -> dict[str, list]:
    """Add shard sums in the order given (callers pass shard order)."""
    total = {n: [0, np.zeros(c), np.zeros(c)] for n, c in FEATURES.items()}
    for part in parts:
        for name in FEATURES:
            n, s, q = part[name]
            total[name][0] += n
            total[name][1] = total[name][1] + np.asarray(s)
            total[name][2] = total[name][2] + np.asarray(q)
    return {k: [v[0], v[1].tolist(), v[2].tolist()] for k, v in total.items()}


@dataclass(frozen=True)
class Normalization:
    """Per-feature mean and std (``FEATURES``). ``normalize(name, x)`` -> (x - mean) / std
    over the last axis; ``denormalize`` inverts it."""

    mean: dict[str, tuple[float, ...]]
    std: dict[str, tuple[float, ...]]
    count: dict[str, int]

    @classmethod
    def from_sums(cls, sums: dict[str, list], min_std: float = 1e-6) -> Normalization:
        mean, std, count = {}, {}, {}
        for name, (n, s, q) in sums.items():
            n_ = max(int(n), 1)
            m = np.asarray(s) / n_
            var = np.maximum(np.asarray(q) / n_ - m * m, 0.0)
            mean[name] = tuple(float(v) for v in m)
            std[name] = tuple(float(max(v, min_std)) for v in np.sqrt(var))
            count[name] = int(n)
        return cls(mean, std, count)

    def normalize(self, name: str, x):
        return (np.asarray(x) - np.asarray(self.mean[name])) / np.asarray(self.std[name])

    def denormalize(self, name: str, x):
        return np.asarray(x) * np.asarray(self.std[name]) + np.asarray(self.mean[name])

    def to_dict(self) -> dict:
        return {
            "format": FORMAT, "version": VERSION,
            "frame": "subject ground point and heading at frame 0, lengths / max(w, h, d) of the VBox",
            "features": {
                n: {"mean": list(self.mean[n]), "std": list(self.std[n]), "count": self.count[n]}
                for n in self.mean
            },
        }

    @classmethod
    def from_dict(cls, d: dict) -> Normalization:
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise InputError(f"not a {FORMAT} file")
        feats = d.get("features", {})
        return cls(
            {n: tuple(v["mean"]) for n, v in feats.items()},
            {n: tuple(v["std"]) for n, v in feats.items()},
            {n: int(v.get("count", 0)) for n, v in feats.items()},
        )

    def save(self, path: str | Path) -> Path:
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> Normalization:
        path = Path(path)
        if path.is_dir():
            path = path / FILE_NAME
        try:
            return cls.from_dict(json.loads(path.read_text()))
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as err:
            raise InputError(f"{path}: cannot read normalization statistics ({err})") from None
        except InputError as err:
            raise InputError(f"{path}: {err}") from None
