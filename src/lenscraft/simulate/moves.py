"""The movement families of shot language v2, one small unit per axis (DESIGN.md §6).

Every unit reads the same frozen context of a segment — the camera's start pose (P0, R0,
f0), the pivot C0 (the ROI centre it films) and the subject's pose at the segment's start —
and a signed amount in its axis's unit (metres, radians, natural-log focal ratio), and
moves only its own channel (``vocabulary.MOVEMENT_AXIS`` gives the signs):

- ``forward`` (dolly): along the line from P0 to C0, so the pivot keeps its place in frame;
- ``lateral`` (truck): along the camera's horizontal right vector at the start;
- ``vertical`` (pedestal): along world +Y;
- ``azimuth`` (arc): position and orientation turn together about the vertical through C0
  (+ = the camera goes to its own right);
- ``elevation`` (crane): about the horizontal axis through C0 along the camera's right
  vector (+ = up; the camera pitches down by the same angle, so C0 stays put in frame);
- ``yaw`` (pan) about world +Y (+ = left), ``pitch`` (tilt) about the view's horizontal
  right (+ = up; the camera's own X unless it is dutched), ``roll`` (dutch) about its view
  axis (+ = the up vector leans left);
- ``focal`` (zoom): the focal length times exp(amount); a dolly-zoom instead keeps the
  pivot's size, focal proportional to the distance to C0.

The units compose in one fixed order inside a segment (translations, then the orbit about
C0, then the camera's own turns), so compound moves — "truck right while panning left" —
are one pose per frame. Everything is planned in the subject's frame at the segment's start;
``sequence.py`` carries it with a moving subject and chains the segments.

Shapes: n segment rows, T frames. Axis order: ``AXES`` (``vocabulary.MOVEMENT_AXES``).
"""

from __future__ import annotations

import numpy as np

from lenscraft.geometry.transforms import axis_angle
from lenscraft.language import vocabulary as V

AXES = V.MOVEMENT_AXES
AX = {a: i for i, a in enumerate(AXES)}
#: the axes a camera moves along (the others turn it, zoom it or carry it)
TRANSLATION_AXES = ("forward", "lateral", "vertical")
ORBIT_AXES = ("azimuth", "elevation")
#: movement sets made only of these stay at a fixed point in the world
FIXED_POINT_AXES = ("yaw", "pitch", "roll", "focal")

_Y = np.array([0.0, 1.0, 0.0])


def horizontal_right(rotation):
    """The view's horizontal right (..., 3): across the line of sight and level,
    whatever the camera's roll (a dutch tilts the frame, not the track a truck runs on or
    the axis a crane swings about). Looking straight up or down, where the line of sight
    gives no horizontal, the camera's X column laid flat (world +X if that is vertical too)."""
    z = rotation[..., :, 2]
    x = np.stack([z[..., 2], np.zeros_like(z[..., 0]), -z[..., 0]], -1)  # -z x world up
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    flat = rotation[..., :, 0].copy()
    flat[..., 1] = 0.0
    nf = np.linalg.norm(flat, axis=-1, keepdims=True)
    flat = np.where(nf > 1e-9, flat / np.maximum(nf, 1e-12), np.array([1.0, 0.0, 0.0]))
    return np.where(n > 1e-3, x / np.maximum(n, 1e-12), flat)


def turn_world_y(rot, angle, inplace: bool = False):
    """Ry(angle) @ rot for rotations (..., 3, 3) and angles (...,): a turn about world +Y
    (+ = to the left seen from above), written out row by row (the hot path). ``inplace``
    overwrites ``rot``."""
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    out = rot if inplace else rot.copy()
    row0 = rot[..., 0, :].copy()
    out[..., 0, :] = c * row0 + s * rot[..., 2, :]
    out[..., 2, :] = -s * row0 + c * out[..., 2, :]
    return out


def turn_world_y_vec(v, angle):
    """Ry(angle) v for vectors (..., 3)."""
    c, s = np.cos(angle), np.sin(angle)
    out = v.copy()
    out[..., 0] = c * v[..., 0] + s * v[..., 2]
    out[..., 2] = -s * v[..., 0] + c * v[..., 2]
    return out


def turn_about(rot, axis, angle):
    """R_axis(angle) @ rot for rotations (n, T, 3, 3), a fixed world axis per row (n, 3)
    (unit) and angles (n, T): each column turned by Rodrigues' formula, written out (the
    hot path; no 3 x 3 matrix per frame)."""
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    k = axis[:, None, :]  # (n, 1, 3)
    out = np.empty_like(rot)
    for j in range(3):
        v = rot[..., :, j]
        kxv = np.stack([k[..., 1] * v[..., 2] - k[..., 2] * v[..., 1],
                        k[..., 2] * v[..., 0] - k[..., 0] * v[..., 2],
                        k[..., 0] * v[..., 1] - k[..., 1] * v[..., 0]], -1)
        out[..., :, j] = v * c + kxv * s + k * (np.sum(k * v, -1, keepdims=True) * (1.0 - c))
    return out


def turn_local(rot, angle, axis: int, inplace: bool = False):
    """rot @ R_axis(angle): a turn about the camera's own X (0), Y (1) or Z (2) axis
    (``inplace`` overwrites ``rot``)."""
    i, j = {0: (1, 2), 1: (2, 0), 2: (0, 1)}[axis]
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    out = rot if inplace else rot.copy()
    col_i = rot[..., :, i].copy()
    out[..., :, i] = c * col_i + s * rot[..., :, j]
    out[..., :, j] = -s * col_i + c * out[..., :, j]
    return out


def plan(p0, r0, f0, c0, amount, progress, dolly_zoom):
    """Camera poses of n segments planned against a subject frozen at its start pose.

    p0 (n, 3), r0 (n, 3, 3) world_from_camera, f0 (n,), c0 (n, 3) the pivot; amount (n, A)
    signed per axis of ``AXES`` (metres, radians, log focal ratio; ``ride`` unused here);
    progress (n, T) in [0, 1] (already eased); dolly_zoom (n,) rows whose focal length
    keeps the pivot's size instead of following ``amount[:, focal]``.

    R(t) = Ry(yaw + azimuth) . Rh(-elevation) . Rh(pitch) . R0 . Rz(roll): the pan and the
    arc both turn about world Y; the crane and the tilt about the start's horizontal right h
    (``horizontal_right``); the dutch about the view axis.
    Returns position (n, T, 3), rotation (n, T, 3, 3), focal (n, T)."""
    n, t_n = progress.shape
    q = progress[..., None]  # (n, T, 1)
    to_pivot = c0 - p0
    dist0 = np.linalg.norm(to_pivot, axis=-1)
    forward = to_pivot / np.maximum(dist0, 1e-12)[:, None]
    right = horizontal_right(r0)
    shift = (amount[:, AX["forward"], None] * forward + amount[:, AX["lateral"], None] * right
             + amount[:, AX["vertical"], None] * _Y)  # (n, 3)
    pos = p0[:, None] + q * shift[:, None]
    rot = np.broadcast_to(r0[:, None], (n, t_n, 3, 3)).copy()
    # the tilt: about the start's horizontal right h, as a tripod head tilts (a dutched
    # camera tilts its view straight up or down, not along its leaning X)
    i = np.flatnonzero(amount[:, AX["pitch"]] != 0)
    if len(i):
        rot[i] = turn_about(rot[i], right[i], amount[i, AX["pitch"], None] * progress[i])
    # the crane: position and orientation about the horizontal right through the pivot
    cr = np.flatnonzero(amount[:, AX["elevation"]] != 0)
    if len(cr):
        el = -amount[cr, AX["elevation"], None] * progress[cr]  # + elevation = up = -angle
        rh = axis_angle(np.broadcast_to(right[cr, None], el.shape + (3,)), el)
        pos[cr] = c0[cr, None] + np.einsum("ntij,ntj->nti", rh, pos[cr] - c0[cr, None])
        rot[cr] = rh @ rot[cr]
    # the arc: position about the vertical through the pivot; the view turns with it, and
    # the pan adds its own turn about the same axis
    az = amount[:, AX["azimuth"], None] * progress
    i = np.flatnonzero(amount[:, AX["azimuth"]] != 0)
    if len(i):
        pos[i] = c0[i, None] + turn_world_y_vec(pos[i] - c0[i, None], az[i])
    i = np.flatnonzero((amount[:, AX["azimuth"]] != 0) | (amount[:, AX["yaw"]] != 0))
    if len(i):
        rot[i] = turn_world_y(rot[i], (az[i] + amount[i, AX["yaw"], None] * progress[i]), inplace=True)
    i = np.flatnonzero(amount[:, AX["roll"]] != 0)
    if len(i):
        rot[i] = turn_local(rot[i], amount[i, AX["roll"], None] * progress[i], 2, inplace=True)
    focal = f0[:, None] * np.exp(amount[:, AX["focal"], None] * progress)
    dz = np.flatnonzero(dolly_zoom)
    if len(dz):
        d = np.linalg.norm(pos[dz] - c0[dz, None], axis=-1)
        focal[dz] = f0[dz, None] * d / np.maximum(dist0[dz, None], 1e-12)
    return pos, rot, focal
