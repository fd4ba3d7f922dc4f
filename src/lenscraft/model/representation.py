"""What the network sees: camera and subject tracks as feature arrays, and back.

Canonical frame (``frame="canonical"``, ``geometry/canonical.py``): origin at the subject's first-frame ground point
``(cx, 0, cz)``, axes yaw-aligned to its first-frame heading (subject front = +Z), lengths
divided by the subject's size ``s = max(w, h, d)`` of its VBox. An ant filmed in a close-up
and a building filmed in a close-up then give the same numbers. ``frame="world"`` (the
public code's choice, kept for the ablation) leaves world metres as they are.

Camera features per frame, (B, T, C): canonical position (3), rotation (6: the first two
columns of the ``canonical_from_camera`` matrix, Zhou et al. 2019; or 3: intrinsic XYZ Euler
angles), ``log(focal_mm / 37.52)`` (1). Subject features per frame, (B, T, 5): canonical
centre (3), sin and cos of the heading relative to frame 0. VBox features, (B, 9): size,
ABox offset and ABox size, each divided by ``s``.

Every function is NumPy, batch-first, exact: ``camera_from_features(camera_features(x)) == x``
up to float error (tests/test_model_representation.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from lenscraft.geometry.canonical import CanonicalFrame
from lenscraft.geometry.lens import DEFAULT_FOCAL_MM
from lenscraft.geometry.rotations import matrix_to_quat, quat_to_matrix

SUBJECT_DIM = 5
VBOX_DIM = 9


def frame_for(kind: str, center: np.ndarray, yaw: np.ndarray, size: np.ndarray) -> CanonicalFrame:
    """The transform of representation ``kind`` ("canonical" or "world") for a batch."""
    if kind == "world":
        return CanonicalFrame.identity(len(center))
    return CanonicalFrame.of_subject(center, yaw, size)


# --- rotations ---------------------------------------------------------------------------

def matrix_to_rot_features(m: np.ndarray, rotation: str) -> np.ndarray:
    """(..., 3, 3) -> (..., 6) first two columns, or (..., 3) intrinsic XYZ Euler angles."""
    if rotation == "6d":
        return np.concatenate([m[..., :, 0], m[..., :, 1]], axis=-1)
    flat = m.reshape(-1, 3, 3)
    return Rotation.from_matrix(flat).as_euler("XYZ").reshape(m.shape[:-2] + (3,))


def rot_features_to_matrix(r: np.ndarray, rotation: str) -> np.ndarray:
    """Inverse of ``matrix_to_rot_features`` (Gram-Schmidt for 6D) -> (..., 3, 3)."""
    if rotation == "6d":
        a, b = r[..., :3], r[..., 3:6]
        x = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-9)
        b = b - np.sum(x * b, -1, keepdims=True) * x
        y = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-9)
        return np.stack([x, y, np.cross(x, y)], axis=-1)
    flat = r.reshape(-1, 3)
    return Rotation.from_euler("XYZ", flat).as_matrix().reshape(r.shape[:-1] + (3, 3))


# --- tracks <-> features -----------------------------------------------------------------

def camera_features(frame: CanonicalFrame, position, rotation, focal_mm, rotation_kind: str) -> np.ndarray:
    """Camera track -> features (B, T, C).

    position (B, T, 3) world metres; rotation (B, T, 4) world_from_camera [x, y, z, w];
    focal_mm (B, T).
    """
    p = frame.points_to_canonical(np.asarray(position, float))
    m = frame.rotations_to_canonical(quat_to_matrix(np.asarray(rotation, float)))
    f = np.log(np.asarray(focal_mm, float) / DEFAULT_FOCAL_MM)[..., None]
    return np.concatenate([p, matrix_to_rot_features(m, rotation_kind), f], axis=-1)


def camera_from_features(frame: CanonicalFrame, features: np.ndarray, rotation_kind: str):
    """Features (B, T, C) -> (position (B, T, 3) metres, rotation (B, T, 4) world_from_camera
    quaternions, focal_mm (B, T)): the exact inverse of ``camera_features``."""
    features = np.asarray(features, float)
    p = frame.points_to_world(features[..., :3])
    m = frame.rotations_to_world(rot_features_to_matrix(features[..., 3:-1], rotation_kind))
    return p, matrix_to_quat(m), DEFAULT_FOCAL_MM * np.exp(features[..., -1])


def subject_features(frame: CanonicalFrame, center, yaw, size, abox_offset, abox_size):
    """Subject track -> (per-frame features (B, T, 5), VBox features (B, 9)).

    center (B, T, 3) world metres; yaw (B, T); size, abox_offset, abox_size (B, 3)."""
    c = frame.points_to_canonical(np.asarray(center, float))
    dyaw = np.asarray(yaw, float) - frame.yaw[:, None]
    per_frame = np.concatenate([c, np.sin(dyaw)[..., None], np.cos(dyaw)[..., None]], axis=-1)
    s = frame.scale[:, None]
    vbox = np.concatenate([np.asarray(size) / s, np.asarray(abox_offset) / s, np.asarray(abox_size) / s], -1)
    return per_frame, vbox


@dataclass
class Normalization:
    """Per-channel mean and std of the features, from the training data (saved with the
    checkpoint). Rotation, heading and log-focal channels are left as they are (mean 0,
    std 1): most shots keep the default lens, so the log-focal std is small (0.18) and
    dividing by it made a 2x zoom weigh 4 units in the losses, more than any camera move
    (docs/training.md)."""

    camera_mean: np.ndarray  # (C,)
    camera_std: np.ndarray
    subject_mean: np.ndarray  # (5,)
    subject_std: np.ndarray
    vbox_mean: np.ndarray  # (9,)
    vbox_std: np.ndarray

    @classmethod
    def fit(cls, camera: np.ndarray, subject: np.ndarray, vbox: np.ndarray) -> "Normalization":
        """From features camera (B, T, C), subject (B, T, 5), vbox (B, 9)."""
        def stats(x, keep):
            flat = x.reshape(-1, x.shape[-1])
            mean, std = flat.mean(0), np.maximum(flat.std(0), 1e-3)
            mean[keep], std[keep] = 0.0, 1.0
            return mean, std

        c = camera.shape[-1]
        cm, cs = stats(camera, list(range(3, c)))
        sm, ss = stats(subject, [3, 4])
        vm, vs = stats(vbox, [])
        return cls(cm, cs, sm, ss, vm, vs)

    @classmethod
    def identity(cls, camera_dim: int) -> "Normalization":
        z = np.zeros
        o = np.ones
        return cls(z(camera_dim), o(camera_dim), z(SUBJECT_DIM), o(SUBJECT_DIM), z(VBOX_DIM), o(VBOX_DIM))

    def tensors(self, device=None) -> dict:
        """The statistics as float32 torch tensors (for losses that need world units)."""
        import torch

        return {k: torch.as_tensor(np.asarray(v), dtype=torch.float32, device=device) for k, v in self.__dict__.items()}

    def to_dict(self) -> dict[str, list[float]]:
        return {k: np.asarray(v, float).tolist() for k, v in self.__dict__.items()}

    @classmethod
    def from_dict(cls, d: dict) -> "Normalization":
        return cls(**{k: np.asarray(d[k], float) for k in cls.__dataclass_fields__})
