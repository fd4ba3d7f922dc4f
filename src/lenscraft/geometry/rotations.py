"""Rotations in LensCraft's conventions (DESIGN.md §1, docs/conventions.md).

World: right-handed, +Y up, metres. Camera: looks down its local -Z, +Y up, +X right.
Rotations are camera-to-world (``world_from_camera``) unit quaternions, scalar last
``[x, y, z, w]`` (SciPy's order). Every function is batch-first over leading dims ``...``.
The heavy lifting is SciPy's ``Rotation``; these helpers add our axis conventions.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

WORLD_UP = np.array([0.0, 1.0, 0.0])


def _normalize(v: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), eps)


def look_at_matrix(eye: np.ndarray, target: np.ndarray, up: np.ndarray = WORLD_UP) -> np.ndarray:
    """``world_from_camera`` rotation matrices (..., 3, 3) of cameras at ``eye`` (..., 3)
    looking at ``target`` (..., 3) with no roll. Columns are the camera's +X, +Y, +Z axes
    in world coordinates; the camera looks along -Z. Looking straight down (or up), where
    ``up`` is parallel to the view, the camera's up is taken as world -Z (or +Z) so that
    the result stays continuous for bird's-eye shots."""
    eye, target = np.broadcast_arrays(np.asarray(eye, float), np.asarray(target, float))
    z = _normalize(eye - target)  # camera +Z points back, away from what it sees
    up = np.broadcast_to(np.asarray(up, float), z.shape)
    x = np.cross(up, z)
    degenerate = np.linalg.norm(x, axis=-1, keepdims=True) < 1e-9
    # Looking down: up -> -Z world keeps "forward" on screen as world -Z (top-down map view).
    alt_up = np.where(z[..., 1:2] > 0, np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0]))
    x = np.where(degenerate, np.cross(alt_up, z), x)
    x = _normalize(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def matrix_to_quat(matrix: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions [x, y, z, w], w >= 0."""
    m = np.asarray(matrix, float)
    q = Rotation.from_matrix(m.reshape(-1, 3, 3)).as_quat()
    q = np.where(q[:, 3:4] < 0, -q, q)
    return q.reshape(m.shape[:-2] + (4,))


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions [x, y, z, w] -> (..., 3, 3) matrices."""
    q = np.asarray(quat, float)
    return Rotation.from_quat(q.reshape(-1, 4)).as_matrix().reshape(q.shape[:-1] + (3, 3))


def look_at_quat(eye, target, up=WORLD_UP) -> np.ndarray:
    """Like ``look_at_matrix`` but returns quaternions (..., 4)."""
    return matrix_to_quat(look_at_matrix(eye, target, up))


def camera_axes(quat: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(right, up, forward) unit vectors (..., 3) in world coordinates; forward = -Z."""
    m = quat_to_matrix(quat)
    return m[..., :, 0], m[..., :, 1], -m[..., :, 2]


def yaw_pitch_roll(quat: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Camera heading angles in radians (each (...,)).

    yaw: rotation of the view direction about world +Y (0 = looking down world -Z,
    positive = turned left, i.e. counter-clockwise seen from above); pitch: elevation of
    the view direction (positive = looking up); roll: rotation about the view axis
    (positive = the camera's up vector leans to its own left).
    """
    right, up, fwd = camera_axes(quat)
    yaw = np.arctan2(-fwd[..., 0], -fwd[..., 2])
    pitch = np.arcsin(np.clip(fwd[..., 1], -1.0, 1.0))
    # roll: angle of camera up against the no-roll up for the same forward
    level_right = np.cross(fwd, WORLD_UP)
    n = np.linalg.norm(level_right, axis=-1, keepdims=True)
    level_right = np.where(n > 1e-9, level_right / np.maximum(n, 1e-12), right)
    level_up = np.cross(level_right, fwd)
    roll = np.arctan2(-np.sum(up * level_right, -1), np.sum(up * level_up, -1))
    return yaw, pitch, roll


def rotate_about_axis(quat: np.ndarray, axis_local: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate cameras (..., 4) about one of their own axes (3,) by ``angle`` (...,) radians
    (right-hand rule). E.g. axis (0,0,1) with a positive angle rolls the up vector to the
    camera's left (dutchLeft)."""
    quat = np.asarray(quat, float)
    angle = np.broadcast_to(np.asarray(angle, float), quat.shape[:-1])
    rotvec = np.asarray(axis_local, float) * angle[..., None]
    local = Rotation.from_rotvec(rotvec.reshape(-1, 3))
    out = (Rotation.from_quat(quat.reshape(-1, 4)) * local).as_quat()
    out = np.where(out[:, 3:4] < 0, -out, out)
    return out.reshape(quat.shape)


def yaw_matrix(yaw: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation about +Y by ``yaw`` (...,) radians: a subject's
    ``world_from_subject`` rotation (front = local +Z -> (sin yaw, 0, cos yaw))."""
    yaw = np.asarray(yaw, float)
    c, s = np.cos(yaw), np.sin(yaw)
    z, o = np.zeros_like(yaw), np.ones_like(yaw)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def rotation_angle_between(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Geodesic angle in radians (...,) between two batches of quaternions (..., 4)."""
    d = np.abs(np.sum(np.asarray(q1) * np.asarray(q2), axis=-1))
    return 2.0 * np.arccos(np.clip(d, 0.0, 1.0))
