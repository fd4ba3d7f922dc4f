"""Subject motions: where a subject's VBox centre goes over a shot, batched.

Every motion of ``vocabulary.SUBJECT_MOTIONS`` is a ground-plane path written in the
subject's start frame (forward = local +Z, its own left = local +X), parameterized by the
distance travelled ``s = speed * time``. Speeds scale with the subject: by default a
subject covers 0.5-1.0 times its largest dimension per second (a 1.75 m human walks about
1.3 m/s, an ant a few millimetres a second). The heading follows the velocity (finite
differences), so a circling car turns with its circle. The centre sits on the ground at
``y = h / 2``.

Shapes: B batch, T frames.
"""

from __future__ import annotations

import numpy as np

from lenscraft.geometry.rotations import yaw_matrix
from lenscraft.language.vocabulary import SUBJECT_MOTIONS

#: default speed range, in largest-dimensions per second
SPEED_RANGE = (0.5, 1.0)


#: how sharp the zigzag's corners are (1 = a true triangle wave, instant turns)
ZIGZAG_ROUNDING = 0.8


def _paths(motion_index, s, size_l, side, radius_k):
    """Local ground-plane offsets (B, T, 2) as (x, z) for distances ``s`` (B, T).

    ``size_l`` (B,) characteristic length, ``side`` (B,) +-1 (which way the path bends),
    ``radius_k`` (B,) in [0, 1] picks each path's radius within its range."""
    L = size_l[:, None]
    sd = side[:, None]
    x = np.zeros_like(s)
    z = np.zeros_like(s)
    m = motion_index[:, None]
    # linear: straight ahead
    z = np.where(m == 1, s, z)
    # circular: radius 2-4 L, bending to ``side``
    r = (2.0 + 2.0 * radius_k[:, None]) * L
    th = s / r
    x = np.where(m == 2, sd * r * (1 - np.cos(th)), x)
    z = np.where(m == 2, r * np.sin(th), z)
    # zigzag: forward, with a triangle wave sideways (amplitude 0.25 L, period 1.5 L) whose
    # corners are rounded over about a seventh of the period (arcsin of a clipped cosine):
    # a subject whose heading follows its velocity cannot turn 70 degrees in no time, and
    # a camera riding with it would have to jump
    period = 1.5 * L
    tri = np.arcsin(ZIGZAG_ROUNDING * np.cos(2.0 * np.pi * s / period)) / np.arcsin(ZIGZAG_ROUNDING)
    x = np.where(m == 3, sd * 0.25 * L * (1.0 - tri), x)
    z = np.where(m == 3, s * 0.95, z)
    # spiral: a circle whose radius grows by 30 % a radian
    r0 = (1.5 + radius_k[:, None]) * L
    th = s / r0
    rad = r0 * (1.0 + 0.3 * th)
    cx = sd * r0
    x = np.where(m == 4, cx - sd * rad * np.cos(th), x)
    z = np.where(m == 4, rad * np.sin(th), z)
    # figure eight (lemniscate of Gerono), size 2 L
    a = 2.0 * L
    ph = s / (1.2 * a)
    x = np.where(m == 5, sd * 0.5 * a * np.sin(2 * ph), x)
    z = np.where(m == 5, a * np.sin(ph), z)
    # wave: forward with a sine sideways (amplitude 0.2 L, wavelength 2 L)
    x = np.where(m == 6, sd * 0.2 * L * np.sin(2 * np.pi * s / (2.0 * L)), x)
    z = np.where(m == 6, np.where(m == 6, s, z), z)
    return np.stack([x, z], -1)


def motion_tracks(
    motion_index, size, n_frames, fps, *, speed_mps=None, origin=None, yaw0=None, rng=None
):
    """Centres (B, T, 3) and headings (B, T) of subjects of ``size`` (B, 3) moving by
    ``motion_index`` (B,) (indices into ``SUBJECT_MOTIONS``) over ``n_frames`` at ``fps``.

    ``speed_mps`` (B,) overrides the size-scaled random speed; ``origin`` (B, 3) is the
    ground point at frame 0 (default the world origin), ``yaw0`` (B,) the heading at frame
    0 (default random). ``rng`` draws speeds, bend sides and radii."""
    rng = np.random.default_rng(0) if rng is None else rng
    motion_index = np.asarray(motion_index, int)
    size = np.asarray(size, float)
    b = len(motion_index)
    if np.any((motion_index < 0) | (motion_index >= len(SUBJECT_MOTIONS))):
        raise ValueError(f"motion_index must index SUBJECT_MOTIONS {SUBJECT_MOTIONS}")
    length = size.max(axis=-1)
    u_speed = rng.uniform(*SPEED_RANGE, b)
    side = np.where(rng.random(b) < 0.5, -1.0, 1.0)
    radius_k = rng.random(b)
    yaw_rand = rng.uniform(-np.pi, np.pi, b)
    speed = u_speed * length if speed_mps is None else np.broadcast_to(np.asarray(speed_mps, float), (b,))
    yaw0 = yaw_rand if yaw0 is None else np.broadcast_to(np.asarray(yaw0, float), (b,))
    origin = np.zeros((b, 3)) if origin is None else np.broadcast_to(np.asarray(origin, float), (b, 3))
    t = np.arange(n_frames) / float(fps)
    s = speed[:, None] * t[None, :]  # (B, T)
    xz = _paths(motion_index, s, length, side, radius_k)  # (B, T, 2)
    # heading = direction of the velocity in the start frame, unwrapped over time
    if n_frames > 1:
        vel = np.gradient(xz, axis=1)
    else:
        vel = np.zeros_like(xz)
    moving = np.linalg.norm(vel, axis=-1) > 1e-12 * np.maximum(length[:, None], 1e-12)
    local_heading = np.arctan2(vel[..., 0], vel[..., 1])
    local_heading = np.where(moving, local_heading, 0.0)
    local_heading = np.unwrap(local_heading, axis=1)
    yaw = yaw0[:, None] + local_heading  # (B, T)
    local = np.stack([xz[..., 0], np.broadcast_to(size[:, 1:2] / 2, s.shape), xz[..., 1]], -1)
    rot0 = yaw_matrix(yaw0)  # (B, 3, 3) world_from_start
    centre = origin[:, None, :] + np.einsum("bij,btj->bti", rot0, local)
    return centre, yaw
