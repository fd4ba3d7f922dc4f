"""What a trajectory's camera sees, as 2-D line work: the pieces of the storyboard that are
geometry, not drawing (NumPy only; matplotlib lives in ``storyboard.py``).

Lines are clipped against the camera's near plane in world space before projecting, so a
box or a ground line that passes behind the camera still draws correctly: depth along the
view axis is affine in the world point, so the crossing point of a segment is found by
linear interpolation of the endpoints' depths. Perspective maps straight lines to straight
lines, so a clipped segment projects to the segment between its projected endpoints.

Shapes: N segments, 2 endpoints, 3 world coordinates; NDC per ``geometry/lens.py``.
"""

from __future__ import annotations

import math

import numpy as np

from lenscraft.geometry.lens import box_corners, project
from lenscraft.geometry.rotations import quat_to_matrix, yaw_matrix

# The 12 edges of a box, as index pairs into ``box_corners`` (corner k has signs
# (x, y, z) = bits (k>>2, k>>1, k) of k, 0 -> -1, 1 -> +1).
BOX_EDGES = np.array(
    [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
)
#: corners on the box's local +Z face (the subject's front), in drawing order
FRONT_FACE = np.array([1, 3, 7, 5])


def nice_step(span: float, target_count: int = 8) -> float:
    """A 1-2-5 x 10^k step so that ``span`` holds about ``target_count`` steps."""
    raw = max(span, 1e-9) / max(target_count, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * mag * 1.0001:
            return m * mag
    return 10.0 * mag


def clip_segments(segments, position, rotation, focal_mm, sensor_mm, near: float):
    """Clip world segments (N, 2, 3) to the part in front of the camera's near plane
    (depth >= ``near``) and project them. Returns ndc (M, 2, 2) for the M <= N segments
    that keep any length."""
    segments = np.asarray(segments, float).reshape(-1, 2, 3)
    if len(segments) == 0:
        return np.zeros((0, 2, 2))
    _, depth = project(segments.reshape(-1, 3), position, rotation, focal_mm, sensor_mm)
    depth = depth.reshape(-1, 2)
    keep = np.any(depth >= near, axis=1)
    seg, d = segments[keep].copy(), depth[keep]
    for end in (0, 1):
        other = 1 - end
        behind = d[:, end] < near
        t = (near - d[behind, end]) / (d[behind, other] - d[behind, end])
        seg[behind, end] = seg[behind, end] + t[:, None] * (seg[behind, other] - seg[behind, end])
    ndc, _ = project(seg.reshape(-1, 3), position, rotation, focal_mm, sensor_mm)
    return ndc.reshape(-1, 2, 2)


def clip_polygon(points, position, rotation, focal_mm, sensor_mm, near: float):
    """Clip a planar convex polygon (P, 3) against the near plane (Sutherland-Hodgman with
    one plane) and project it: ndc (Q, 2), Q = 0 when it lies wholly behind the camera."""
    points = np.asarray(points, float)
    _, depth = project(points, position, rotation, focal_mm, sensor_mm)
    out = []
    for i in range(len(points)):
        a, b = points[i], points[(i + 1) % len(points)]
        da, db = depth[i], depth[(i + 1) % len(points)]
        if da >= near:
            out.append(a)
        if (da >= near) != (db >= near):
            out.append(a + (near - da) / (db - da) * (b - a))
    if len(out) < 3:
        return np.zeros((0, 2))
    ndc, _ = project(np.array(out), position, rotation, focal_mm, sensor_mm)
    return ndc


def box_segments(center, size, yaw) -> np.ndarray:
    """The 12 edges (12, 2, 3) of one box (centre (3,), size (3,), yaw ())."""
    corners = box_corners(center, size, yaw)
    return corners[BOX_EDGES]


def attention_box(subject, frame: int) -> tuple[np.ndarray, np.ndarray, float]:
    """World centre (3,), size (3,) and yaw of a SubjectTrack's ABox at ``frame``."""
    yaw = float(subject.yaw[frame])
    world_off = yaw_matrix(yaw) @ subject.attention_center  # world_from_subject
    return subject.center[frame] + world_off, subject.attention_size, yaw


def ground_grid(center_xz, half_extent: float, step: float) -> np.ndarray:
    """Grid lines (N, 2, 3) on the ground plane y = 0, every ``step`` metres, covering a
    square of ``half_extent`` around ``center_xz`` (2,), snapped to multiples of ``step``."""
    lo = np.floor((np.asarray(center_xz) - half_extent) / step) * step
    hi = np.ceil((np.asarray(center_xz) + half_extent) / step) * step
    xs = np.arange(lo[0], hi[0] + step / 2, step)
    zs = np.arange(lo[1], hi[1] + step / 2, step)
    along_z = [[[x, 0.0, lo[1]], [x, 0.0, hi[1]]] for x in xs]
    along_x = [[[lo[0], 0.0, z], [hi[0], 0.0, z]] for z in zs]
    return np.array(along_z + along_x, float)


def frustum_points(position, rotation, focal_mm, sensor_mm, depth: float) -> np.ndarray:
    """Apex and the 4 far corners (5, 3) of a camera's view pyramid cut at ``depth``
    metres: index 0 = apex, then (-x,-y), (+x,-y), (+x,+y), (-x,+y) in camera terms."""
    r = quat_to_matrix(np.asarray(rotation, float))
    half = np.asarray(sensor_mm, float) / (2.0 * float(focal_mm)) * depth
    local = np.array(
        [[0, 0, 0], [-half[0], -half[1], -depth], [half[0], -half[1], -depth],
         [half[0], half[1], -depth], [-half[0], half[1], -depth]], float
    )
    return np.asarray(position, float) + local @ r.T


def scene_scale(traj) -> float:
    """A length (metres) that sets the scale of drawings: the subject's largest extent,
    or without a subject the camera path's extent (1 m for a still camera)."""
    if traj.subject is not None:
        return float(np.max(traj.subject.size))
    ext = float(np.max(np.ptp(traj.position, axis=0))) if traj.n_frames > 1 else 0.0
    return ext if ext > 1e-6 else 1.0


def view_depth(traj, frame: int) -> float:
    """How far a drawn frustum reaches at ``frame``: to the subject's depth when the
    subject is in front, otherwise a distance proportional to the scene's scale."""
    if traj.subject is not None:
        _, d = project(traj.subject.center[frame][None], traj.position[frame],
                       traj.rotation[frame], traj.focal_length_mm[frame], traj.sensor_mm)
        if d[0] > 0:
            return float(d[0])
    extent = float(np.max(np.ptp(traj.position, axis=0))) if traj.n_frames > 1 else 0.0
    reach = max(0.5 * extent, float(np.median(np.abs(traj.position[:, 1]))))
    return reach if reach > 1e-6 else 1.0


def ground_step(traj) -> float:
    """Spacing (metres) of the ground grid drawn in camera views: about half the larger
    of the subject's height and the camera's typical height, on a 1-2-5 scale (1 m for a
    person filmed at eye level, millimetres for an ant)."""
    height = float(np.median(np.abs(traj.position[:, 1])))
    if traj.subject is not None:
        height = max(height, float(np.max(traj.subject.size[:, 1])))
    return nice_step(height if height > 1e-6 else 1.0, 2)


def fade_grid(segments, eye_xz, reach: float, pieces_per_line: int = 32):
    """Split ground grid lines (N, 2, 3) into pieces (N*P, 2, 3) and give each an opacity
    (N*P,) falling from 1 at the camera to 0 at ``reach`` metres, so that the far grid
    melts into the ground instead of crowding the horizon."""
    segments = np.asarray(segments, float)
    u = np.linspace(0.0, 1.0, pieces_per_line + 1)[None, :, None]  # (1, P+1, 1)
    a, b = segments[:, None, 0], segments[:, None, 1]
    pts = a + u * (b - a)  # (N, P+1, 3)
    pieces = np.stack([pts[:, :-1], pts[:, 1:]], 2).reshape(-1, 2, 3)
    mid = pieces.mean(1)[:, [0, 2]]
    dist = np.linalg.norm(mid - np.asarray(eye_xz, float), axis=-1)
    return pieces, np.clip(1.0 - dist / reach, 0.0, 1.0)
