"""Lens and projection (DESIGN.md §1).

Focal length in mm on a sensor ``sensor_mm = [width, height]`` (default 36 x 20.25, 16:9).
Vertical FOV = 2 atan(h / 2f). NDC: x right, y up, both in [-1, 1] across the frame.
Occupancy of a box = max(projected width / frame width, projected height / frame height).
"""

from __future__ import annotations

import numpy as np

from lenscraft.geometry.rotations import quat_to_matrix, yaw_matrix

DEFAULT_SENSOR_MM = (36.0, 20.25)
DEFAULT_FOCAL_MM = 37.52  # the web simulator's lens: vertical FOV ~ 30.3 deg on 20.25 mm


def vertical_fov_rad(focal_mm, sensor_height_mm=DEFAULT_SENSOR_MM[1]):
    return 2.0 * np.arctan(np.asarray(sensor_height_mm) / (2.0 * np.asarray(focal_mm, float)))


def focal_from_vertical_fov(fov_rad, sensor_height_mm=DEFAULT_SENSOR_MM[1]):
    return np.asarray(sensor_height_mm) / (2.0 * np.tan(np.asarray(fov_rad, float) / 2.0))


#: the 8 corners of a box as signs of its half extents (8, 3), x slowest: the one home of
#: the corner order (simulator, inspector and losses take corners in this order)
BOX_CORNER_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                            float)
BOX_CORNER_SIGNS.setflags(write=False)


def box_corners(center, size, yaw) -> np.ndarray:
    """The 8 corners (..., 8, 3) of boxes with ``center`` (..., 3), ``size`` (..., 3) and
    heading ``yaw`` (...,) about +Y."""
    local = 0.5 * np.asarray(size, float)[..., None, :] * BOX_CORNER_SIGNS  # (..., 8, 3)
    rot = yaw_matrix(yaw)  # (..., 3, 3)
    return np.asarray(center, float)[..., None, :] + np.einsum("...ij,...nj->...ni", rot, local, optimize=True)


def project(points, position, rotation, focal_mm, sensor_mm=DEFAULT_SENSOR_MM):
    """Project world points (..., N, 3) into cameras at ``position`` (..., 3) with
    ``rotation`` (..., 4, world_from_camera) and ``focal_mm`` (...,).

    Returns ``ndc`` (..., N, 2) and ``depth`` (..., N) — distance along the view axis,
    positive in front of the camera. Points behind the camera have depth <= 0 and
    meaningless ndc."""
    r = quat_to_matrix(rotation)  # world_from_camera
    rel = np.asarray(points, float) - np.asarray(position, float)[..., None, :]
    cam = np.einsum("...ji,...nj->...ni", r, rel, optimize=True)  # camera_from_world = R^T
    depth = -cam[..., 2]
    f = np.asarray(focal_mm, float)[..., None]
    sensor = np.asarray(sensor_mm, float)
    safe = np.where(np.abs(depth) < 1e-12, 1e-12, depth)
    x = cam[..., 0] / safe * f / (sensor[..., 0:1] / 2.0)
    y = cam[..., 1] / safe * f / (sensor[..., 1:2] / 2.0)
    return np.stack([x, y], -1), depth


def occupancy(ndc) -> np.ndarray:
    """Occupancy (...,) of projected points (..., N, 2): max of the bounding box's width
    and height as fractions of the frame (the frame is 2 NDC units across)."""
    ext = ndc.max(axis=-2) - ndc.min(axis=-2)
    return np.max(ext, axis=-1) / 2.0
