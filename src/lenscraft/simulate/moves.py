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
- ``yaw`` (pan) about world +Y (+ = left), ``pitch`` (tilt) about the camera's own X
  (+ = up), ``roll`` (dutch) about its view axis (+ = the up vector leans left);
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

from lenscraft.language import vocabulary as V
from lenscraft.simulate.framing import _axis_angle, rot_x, rot_z

AXES = V.MOVEMENT_AXES
AX = {a: i for i, a in enumerate(AXES)}
#: the axes a camera moves along (the others turn it, zoom it or carry it)
TRANSLATION_AXES = ("forward", "lateral", "vertical")
ORBIT_AXES = ("azimuth", "elevation")
#: movement sets made only of these stay at a fixed point in the world
FIXED_POINT_AXES = ("yaw", "pitch", "roll", "focal")

_Y = np.array([0.0, 1.0, 0.0])


def horizontal_right(rotation):
    """The camera's right vector (..., 3) laid flat: its X column without the vertical part
    (world +X-like when looking straight down with X vertical, which cannot happen for a
    camera whose X column is horizontal at the start)."""
    x = rotation[..., :, 0].copy()
    x[..., 1] = 0.0
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    return np.where(n > 1e-9, x / np.maximum(n, 1e-12), np.array([1.0, 0.0, 0.0]))


def plan(p0, r0, f0, c0, amount, progress, dolly_zoom):
    """Camera poses of n segments planned against a subject frozen at its start pose.

    p0 (n, 3), r0 (n, 3, 3) world_from_camera, f0 (n,), c0 (n, 3) the pivot; amount (n, A)
    signed per axis of ``AXES`` (metres, radians, log focal ratio; ``ride`` unused here);
    progress (n, T) in [0, 1] (already eased); dolly_zoom (n,) rows whose focal length
    keeps the pivot's size instead of following ``amount[:, focal]``.

    Returns position (n, T, 3), rotation (n, T, 3, 3), focal (n, T)."""
    q = progress[..., None]  # (n, T, 1)
    to_pivot = c0 - p0
    dist0 = np.linalg.norm(to_pivot, axis=-1)
    forward = to_pivot / np.maximum(dist0, 1e-12)[:, None]
    right = horizontal_right(r0)
    shift = (amount[:, AX["forward"], None] * forward + amount[:, AX["lateral"], None] * right
             + amount[:, AX["vertical"], None] * _Y)  # (n, 3)
    pos = p0[:, None] + q * shift[:, None]
    # the orbit about the pivot: elevation about the start's right vector, then azimuth
    # about the vertical; orientation turns with it so the pivot keeps its place in frame
    el = -amount[:, AX["elevation"], None] * progress  # + elevation = up = -angle about right
    az = amount[:, AX["azimuth"], None] * progress
    orbit = _axis_angle(np.broadcast_to(_Y, el.shape + (3,)), az) @ _axis_angle(
        np.broadcast_to(right[:, None], el.shape + (3,)), el)  # (n, T, 3, 3)
    pos = c0[:, None] + np.einsum("ntij,ntj->nti", orbit, pos - c0[:, None])
    # the camera's own turns: pan about world Y (before), tilt and roll in its own frame
    yaw = amount[:, AX["yaw"], None] * progress
    pitch = amount[:, AX["pitch"], None] * progress
    roll = amount[:, AX["roll"], None] * progress
    pan = _axis_angle(np.broadcast_to(_Y, yaw.shape + (3,)), yaw)
    rot = pan @ orbit @ r0[:, None] @ rot_x(pitch) @ rot_z(roll)
    focal = f0[:, None] * np.exp(amount[:, AX["focal"], None] * progress)
    dz = np.flatnonzero(dolly_zoom)
    if len(dz):
        d = np.linalg.norm(pos[dz] - c0[dz, None], axis=-1)
        focal[dz] = f0[dz, None] * d / np.maximum(dist0[dz, None], 1e-12)
    return pos, rot, focal
