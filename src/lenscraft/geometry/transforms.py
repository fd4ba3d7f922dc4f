"""Batched geometry for cameras and boxes: turns about the axes, a pinhole projection,
boxes oriented by a heading, Shepperd's matrix-to-quaternion. The one copy the simulator
(and anything else) uses; the inspector keeps its own projection on purpose, as an
independent oracle (inspect/frames.py).

Conventions (DESIGN.md §1): world +Y up; a camera looks down its local -Z with +Y up
(``world_from_camera`` matrices map camera coordinates to world ones); headings (yaw) turn
about +Y, front = local +Z. Shapes: ``...`` any leading dims, N points.
"""

from __future__ import annotations

import numpy as np

from lenscraft.geometry.lens import BOX_CORNER_SIGNS, DEFAULT_SENSOR_MM
from lenscraft.geometry.rotations import yaw_matrix

SENSOR = np.array(DEFAULT_SENSOR_MM, float)
# BOX_CORNER_SIGNS (8, 3), x slowest, z fastest: defined in geometry/lens.py, re-exported here

#: a turn about +Y is a subject's heading: one definition (geometry.rotations.yaw_matrix)
rot_y = yaw_matrix

def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], -1)


def unit(v):
    return v / np.maximum(np.sqrt(np.sum(v * v, -1, keepdims=True)), 1e-300)


def wrap_angle(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def axis_angle(axis, angle):
    """Rotation matrices (..., 3, 3) about unit ``axis`` (..., 3) by ``angle`` (...,) (Rodrigues)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    return np.stack([
        np.stack([c + x * x * t, x * y * t - z * s, x * z * t + y * s], -1),
        np.stack([y * x * t + z * s, c + y * y * t, y * z * t - x * s], -1),
        np.stack([z * x * t - y * s, z * y * t + x * s, c + z * z * t], -1),
    ], -2)


def project(points, position, world_from_camera, focal_mm):
    """NDC (..., N, 2) and depth (..., N) of world ``points`` (..., N, 3) seen by cameras at
    ``position`` (..., 3) with ``world_from_camera`` (..., 3, 3) and ``focal_mm`` (...,)."""
    cam = (points - position[..., None, :]) @ world_from_camera  # rows of R^T (p - c)
    depth = -cam[..., 2]
    safe = np.where(np.abs(depth) < 1e-12, 1e-12, depth)
    f = np.asarray(focal_mm, float)[..., None]
    ndc = np.stack([cam[..., 0] / safe * (f / (SENSOR[0] / 2)),
                    cam[..., 1] / safe * (f / (SENSOR[1] / 2))], -1)
    return ndc, depth


def yaw_apply(cos_yaw, sin_yaw, v):
    """``world_from_subject`` applied to subject-frame vectors (..., 3) (a rotation about +Y
    by the yaw whose cosine and sine are (...,)): cheaper than 3x3 products."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    xw, zw = cos_yaw * x + sin_yaw * z, cos_yaw * z - sin_yaw * x
    return np.stack([xw, np.broadcast_to(y, xw.shape), zw], -1)


def yaw_unapply(cos_yaw, sin_yaw, v):
    """``subject_from_world`` of world vectors (..., 3)."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    xs, zs = cos_yaw * x - sin_yaw * z, sin_yaw * x + cos_yaw * z
    return np.stack([xs, np.broadcast_to(y, xs.shape), zs], -1)


def box_corners_yaw(center, size, yaw_rot):
    """Corners (..., 8, 3) of boxes with centre (..., 3), size (..., 3) and subject rotation
    matrices ``yaw_rot`` (..., 3, 3)."""
    local = 0.5 * size[..., None, :] * BOX_CORNER_SIGNS
    return center[..., None, :] + local @ np.swapaxes(yaw_rot, -1, -2)


def spherical(elevation, azimuth):
    """Unit directions (..., 3) at ``elevation`` above the horizontal and world ``azimuth``
    (direction (sin az, 0, cos az) horizontally)."""
    ce = np.cos(elevation)
    return np.stack([ce * np.sin(azimuth), np.sin(elevation), ce * np.cos(azimuth)], -1)


def occupancy_and_half(ndc):
    """Occupancy (...,) and projected half extents (..., 2) of points ``ndc`` (..., N, 2)."""
    cols = np.moveaxis(ndc, -2, 0)  # reduce over N as a sequence of (..., 2) slices: faster
    ext = np.maximum.reduce(cols) - np.minimum.reduce(cols)
    return np.maximum(ext[..., 0], ext[..., 1]) / 2.0, ext / 2.0


def _yaw_cs(box_rot):
    """(cos, sin) of a subject rotation given as matrices (..., 3, 3) or as a (cos, sin) pair."""
    if isinstance(box_rot, tuple):
        return box_rot
    return box_rot[..., 0, 0], box_rot[..., 0, 2]


def inside_box(points, box_center, box_half, box_rot):
    """(...,) True where ``points`` (..., 3) lie inside boxes (centre (..., 3), half sizes
    (..., 3), rotation world_from_subject as matrices (..., 3, 3) or (cos, sin) of the yaw)."""
    local = yaw_unapply(*_yaw_cs(box_rot), points - box_center)
    return np.all(np.abs(local) < box_half, axis=-1)


def ray_exit(origin, direction, box_center, box_half, box_rot):
    """Distance (...,) along unit ``direction`` from ``origin`` (inside the box) to where the
    ray leaves the box (the largest root of the slab test)."""
    cs = _yaw_cs(box_rot)
    o = yaw_unapply(*cs, origin - box_center)
    d = yaw_unapply(*cs, direction)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(np.abs(d) > 1e-12, (np.sign(d) * box_half - o) / d, np.inf)
    return np.min(t, axis=-1)


def ray_enter(origin, direction, box_center, box_half, box_rot):
    """Distance (...,) along unit ``direction`` from ``origin`` to where the ray enters the
    box (the slab test's near root): 0 from inside, inf where the ray misses it."""
    cs = _yaw_cs(box_rot)
    o = yaw_unapply(*cs, origin - box_center)
    d = yaw_unapply(*cs, direction)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(np.abs(d) > 1e-12, (-box_half - o) / d, -np.inf)
        t2 = np.where(np.abs(d) > 1e-12, (box_half - o) / d, np.inf)
    parallel_out = (np.abs(d) <= 1e-12) & (np.abs(o) >= box_half)
    near = np.max(np.minimum(t1, t2), axis=-1)
    far = np.min(np.maximum(t1, t2), axis=-1)
    hit = (near <= far) & (far > 0) & ~parallel_out.any(-1)
    return np.where(hit, np.maximum(near, 0.0), np.inf)


def push_out(points, box_center, box_half, box_rot):
    """Points (..., 3) moved out of the box through its nearest face other than the bottom
    (the ground); points outside are returned unchanged."""
    cs = _yaw_cs(box_rot)
    local = yaw_unapply(*cs, points - box_center)
    inside = np.all(np.abs(local) < box_half, axis=-1)
    if not np.any(inside):
        return points
    gap = box_half - np.abs(local)  # distance to each pair of faces
    gap_y_top = box_half[..., 1] - local[..., 1]
    axis = np.argmin(np.stack([gap[..., 0], gap_y_top, gap[..., 2]], -1), -1)
    moved = local.copy()
    for a in (0, 2):
        sel = inside & (axis == a)
        sgn = np.where(local[..., a] >= 0, 1.0, -1.0)
        moved[..., a] = np.where(sel, sgn * box_half[..., a], moved[..., a])
    sel = inside & (axis == 1)
    moved[..., 1] = np.where(sel, box_half[..., 1], moved[..., 1])
    world = box_center + yaw_apply(*cs, moved)
    return np.where(inside[..., None], world, points)


def push_out_radial(points, box_center, box_half, box_rot):
    """Points (..., 3) inside the box moved out along the line from its centre, to the face
    that line crosses (not the bottom: the ground; below the centre, horizontally through a
    side at the same height); points outside are returned unchanged.

    Unlike ``push_out`` (the nearest face), this is continuous along a path that crosses
    the box off its centre: a dolly into a long subject stops at the face it came through
    instead of flipping between the front and back faces from frame to frame."""
    cs = _yaw_cs(box_rot)
    local = yaw_unapply(*cs, points - box_center)
    inside = np.all(np.abs(local) < box_half, axis=-1)
    if not np.any(inside):
        return points
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(np.abs(local) > 1e-12, box_half / np.abs(local), np.inf)
    scale[..., 1] = np.where(local[..., 1] > 0, scale[..., 1], np.inf)  # never out through the bottom
    t = scale.min(-1)
    # straight below the centre (or at it) the line leaves through no side: the nearest face
    fallback = inside & ~np.isfinite(t)
    moved = np.where(inside[..., None], local * np.where(np.isfinite(t), t, 1.0)[..., None], local)
    # below the centre only the horizontal part goes out (through a side), the height stays:
    # scaled, it would go down with it (continuous: at the centre's height both agree)
    moved[..., 1] = np.where(local[..., 1] < 0, local[..., 1], moved[..., 1])
    world = box_center + yaw_apply(*cs, moved)
    out = np.where(inside[..., None], world, points)
    if np.any(fallback):
        out = np.where(fallback[..., None], push_out(points, box_center, box_half, box_rot), out)
    return out


def matrix_to_quat_fast(m):
    """(..., 3, 3) rotation matrices -> (..., 4) quaternions [x, y, z, w] with w >= 0
    (Shepperd's method, branch per element on the largest diagonal term)."""
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    tr = m00 + m11 + m22
    # w-branch wherever it is well conditioned (trace > -0.5, i.e. w > 0.35): most rows
    s = np.sqrt(np.maximum(1.0 + tr, 0.25)) * 2
    q = np.stack([(m[..., 2, 1] - m[..., 1, 2]) / s, (m[..., 0, 2] - m[..., 2, 0]) / s,
                  (m[..., 1, 0] - m[..., 0, 1]) / s, 0.25 * s], -1)
    bad = tr <= -0.5
    if np.any(bad):
        r = m[bad]
        d = np.stack([r[:, 0, 0], r[:, 1, 1], r[:, 2, 2]], -1)
        k = np.argmax(d, -1)
        out = np.empty((len(r), 4))
        for axis, (i, j2, k2) in enumerate(((0, 1, 2), (1, 2, 0), (2, 0, 1))):
            sel = k == axis
            rr = r[sel]
            sq = np.sqrt(np.maximum(1.0 + rr[:, i, i] - rr[:, j2, j2] - rr[:, k2, k2], 1e-300)) * 2
            o = np.empty((len(rr), 4))
            o[:, i] = 0.25 * sq
            o[:, j2] = (rr[:, i, j2] + rr[:, j2, i]) / sq
            o[:, k2] = (rr[:, i, k2] + rr[:, k2, i]) / sq
            o[:, 3] = (rr[:, k2, j2] - rr[:, j2, k2]) / sq
            out[sel] = o
        q[bad] = out
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)
