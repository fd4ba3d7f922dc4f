"""Every conversion between LensCraft's conventions and another tool's, in one place.

LensCraft (DESIGN.md §1): world right-handed, **+Y up**, metres; camera looks down its local
**-Z**, +Y up, +X right (OpenGL / glTF); rotations are ``world_from_camera``.

Other conventions met by the formats:

- **OpenCV camera** (RealEstate10K, COLMAP, MotionCtrl, E.T./KITTI): camera x right,
  **y down, z forward**. ``opengl_from_opencv_camera`` = diag(1, -1, -1).
- **OpenCV world**: the worlds of those files come from structure-from-motion or SLAHMR,
  whose first camera is the identity, so their "up" is **-y** (and the first view is +z).
  We map them to ours by a half turn about X, ``world_from_opencv_world`` = diag(1, -1, -1):
  an identity pose in such a file is a level camera at the origin looking down our -Z.
- **Z-up worlds** (Blender, nerfstudio's world): ``zup_from_world`` maps (x, y, z) ->
  (x, -z, y), a quarter turn about X; cameras there still look down their local -Z.
- **Nuke**: +Y up, camera looks -Z like ours; only the Euler order needs care (ZXY).

Names read right to left like the matrices: ``a_from_b @ x_b = x_a``. Every function is
batch-first over leading dimensions ``...``. No other module flips a sign.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from lenscraft.errors import InputError
from lenscraft.geometry.rotations import matrix_to_quat, quat_to_matrix

# --- the fixed axis changes ----------------------------------------------------------

#: camera_opengl_from_camera_opencv (its own inverse): flips the camera's y and z axes.
OPENGL_FROM_OPENCV_CAMERA = np.diag([1.0, -1.0, -1.0])
#: world_from_opencv_world (its own inverse): a half turn about X (y-down -> +Y up).
WORLD_FROM_OPENCV_WORLD = np.diag([1.0, -1.0, -1.0])
#: zup_from_world: our +Y-up world -> a Z-up world (Blender, nerfstudio): (x, y, z) -> (x, -z, y).
ZUP_FROM_WORLD = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])

#: Nuke's default rotation order. Nuke's "ZXY" applies Z, then X, then Y about the parent's
#: fixed axes: R = Ry @ Rx @ Rz, i.e. SciPy's extrinsic "zxy".
NUKE_ROTATION_ORDER = "zxy"
#: Blender's default Euler mode "XYZ": R = Rz @ Ry @ Rx, SciPy's extrinsic "xyz".
BLENDER_ROTATION_ORDER = "xyz"


def _euler(matrices: np.ndarray, order: str, degrees: bool = False) -> np.ndarray:
    """Euler angles (T, 3) of rotation matrices (T, 3, 3). At gimbal lock SciPy sets the third
    angle to zero and warns; the angles still give back the same rotation, so we keep quiet."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Gimbal lock")
        return Rotation.from_matrix(np.asarray(matrices, float).reshape(-1, 3, 3)).as_euler(order, degrees=degrees)


def _apply(m: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("ij,...j->...i", m, np.asarray(v, float))


# --- OpenCV ---------------------------------------------------------------------------


def opencv_world_from_world_points(points: np.ndarray) -> np.ndarray:
    """Points or directions (..., 3) in our world -> the y-down OpenCV world."""
    return _apply(WORLD_FROM_OPENCV_WORLD.T, points)


def world_from_opencv_world_points(points: np.ndarray) -> np.ndarray:
    """Points or directions (..., 3) in a y-down OpenCV world -> ours."""
    return _apply(WORLD_FROM_OPENCV_WORLD, points)


def opencv_c2w_from_pose(position: np.ndarray, world_from_camera: np.ndarray) -> np.ndarray:
    """Our poses -> OpenCV camera-to-world 3x4 matrices (..., 3, 4) in the OpenCV world.

    position (..., 3) metres; world_from_camera (..., 3, 3) rotation matrices (OpenGL camera).
    """
    r = WORLD_FROM_OPENCV_WORLD.T @ np.asarray(world_from_camera, float) @ OPENGL_FROM_OPENCV_CAMERA
    t = opencv_world_from_world_points(position)
    return np.concatenate([r, t[..., None]], axis=-1)


def pose_from_opencv_c2w(c2w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV camera-to-world (..., 3, 4) -> (position (..., 3), world_from_camera (..., 3, 3))."""
    c2w = np.asarray(c2w, float)
    r = WORLD_FROM_OPENCV_WORLD @ c2w[..., :3, :3] @ OPENGL_FROM_OPENCV_CAMERA
    return world_from_opencv_world_points(c2w[..., :3, 3]), r


def opencv_w2c_from_pose(position: np.ndarray, world_from_camera: np.ndarray) -> np.ndarray:
    """Our poses -> OpenCV world-to-camera 3x4 matrices (..., 3, 4): x_cam = R x_world + t."""
    return invert_rigid(opencv_c2w_from_pose(position, world_from_camera))


def pose_from_opencv_w2c(w2c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV world-to-camera (..., 3, 4) -> (position (..., 3), world_from_camera (..., 3, 3))."""
    return pose_from_opencv_c2w(invert_rigid(w2c))


def invert_rigid(m: np.ndarray) -> np.ndarray:
    """Inverse of rigid 3x4 (or 4x4, top rows used) transforms (..., 3|4, 4) -> (..., 3, 4)."""
    m = np.asarray(m, float)
    r, t = m[..., :3, :3], m[..., :3, 3]
    rt = np.swapaxes(r, -1, -2)
    return np.concatenate([rt, -np.einsum("...ij,...j->...i", rt, t)[..., None]], axis=-1)


# --- OpenGL camera-to-world (nerfstudio) --------------------------------------------------


def opengl_c2w_from_pose(
    position: np.ndarray, world_from_camera: np.ndarray, file_from_world: np.ndarray = np.eye(3)
) -> np.ndarray:
    """Our poses -> 4x4 OpenGL camera-to-world (..., 4, 4) in a world ``file_from_world``
    (3, 3) away from ours (identity for a +Y-up file, ``ZUP_FROM_WORLD`` for nerfstudio)."""
    r = file_from_world @ np.asarray(world_from_camera, float)
    t = _apply(file_from_world, position)
    out = np.zeros(r.shape[:-2] + (4, 4))
    out[..., :3, :3], out[..., :3, 3], out[..., 3, 3] = r, t, 1.0
    return out


def pose_from_opengl_c2w(
    c2w: np.ndarray, file_from_world: np.ndarray = np.eye(3)
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of ``opengl_c2w_from_pose``: (..., 3|4, 4) -> (position (..., 3), world_from_camera)."""
    c2w = np.asarray(c2w, float)
    world_from_file = np.asarray(file_from_world, float).T
    return _apply(world_from_file, c2w[..., :3, 3]), world_from_file @ c2w[..., :3, :3]


def file_from_world_for_up(up: str) -> np.ndarray:
    """The rotation (3, 3) taking our +Y-up world to a file world whose up axis is ``up``
    (one of +x -x +y -y +z -z). Our +Y goes to that axis by the smallest turn."""
    axes = {"+x": [1, 0, 0], "-x": [-1, 0, 0], "+y": [0, 1, 0], "-y": [0, -1, 0], "+z": [0, 0, 1], "-z": [0, 0, -1]}
    if up not in axes:
        raise InputError(f"up: expected one of {', '.join(axes)}, got {up!r}")
    if up == "+y":
        return np.eye(3)
    if up == "-y":
        return WORLD_FROM_OPENCV_WORLD.T.copy()
    if up == "+z":
        return ZUP_FROM_WORLD.copy()
    target = np.asarray(axes[up], float)
    axis = np.cross([0.0, 1.0, 0.0], target)
    return Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.pi / 2).as_matrix()


# --- Z-up (Blender) -------------------------------------------------------------------------


def blender_from_world_points(points: np.ndarray) -> np.ndarray:
    """Points (..., 3) in our world -> Blender's Z-up world: (x, y, z) -> (x, -z, y)."""
    return _apply(ZUP_FROM_WORLD, points)


def world_from_blender_points(points: np.ndarray) -> np.ndarray:
    """Blender points (..., 3) -> ours: (x, y, z) -> (x, z, -y)."""
    return _apply(ZUP_FROM_WORLD.T, points)


def blender_from_world_rotation(world_from_local: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of an object in our world -> in Blender's world. Blender
    cameras also look down local -Z with +Y up, so the camera's own axes need no change."""
    return ZUP_FROM_WORLD @ np.asarray(world_from_local, float)


def world_from_blender_rotation(blender_from_local: np.ndarray) -> np.ndarray:
    """Inverse of ``blender_from_world_rotation``."""
    return ZUP_FROM_WORLD.T @ np.asarray(blender_from_local, float)


def blender_euler_from_rotation(blender_from_local: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, 3, 3) -> Blender XYZ Euler angles (T, 3) radians, unwrapped over
    frames so keyframe interpolation never spins the long way round."""
    e = _euler(blender_from_local, BLENDER_ROTATION_ORDER)
    return np.unwrap(e, axis=0)


def rotation_from_blender_euler(euler: np.ndarray) -> np.ndarray:
    """Blender XYZ Euler angles (..., 3) radians -> rotation matrices (..., 3, 3)."""
    e = np.asarray(euler, float)
    return Rotation.from_euler(BLENDER_ROTATION_ORDER, e.reshape(-1, 3)).as_matrix().reshape(e.shape[:-1] + (3, 3))


# --- Nuke -----------------------------------------------------------------------------------


def nuke_euler_deg_from_rotation(world_from_camera: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, 3, 3) -> Nuke (rx, ry, rz) in degrees (T, 3) for rotation order
    ZXY, unwrapped over frames. Nuke's camera, like ours, looks down -Z with +Y up."""
    zxy = _euler(world_from_camera, NUKE_ROTATION_ORDER, degrees=True)  # columns rz, rx, ry
    zxy = np.unwrap(zxy, axis=0, period=360.0)
    return zxy[:, [1, 2, 0]]


def rotation_from_nuke_euler_deg(rxyz_deg: np.ndarray) -> np.ndarray:
    """Nuke (rx, ry, rz) degrees (..., 3), rotation order ZXY -> matrices (..., 3, 3)."""
    a = np.asarray(rxyz_deg, float)
    flat = a.reshape(-1, 3)[:, [2, 0, 1]]
    return Rotation.from_euler(NUKE_ROTATION_ORDER, flat, degrees=True).as_matrix().reshape(a.shape[:-1] + (3, 3))


# --- quaternions ---------------------------------------------------------------------------


def quat_wxyz_from_xyzw(q: np.ndarray) -> np.ndarray:
    """[x, y, z, w] (..., 4) -> [w, x, y, z] (COLMAP, Blender, USD's GfQuat constructor order)."""
    q = np.asarray(q, float)
    return np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def quat_xyzw_from_wxyz(q: np.ndarray) -> np.ndarray:
    """[w, x, y, z] (..., 4) -> [x, y, z, w]."""
    q = np.asarray(q, float)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def continuous_quats(q: np.ndarray) -> np.ndarray:
    """Flip signs along frames (T, 4) so consecutive quaternions lie in one hemisphere
    (component-wise interpolation in glTF/USD/Blender then never takes the long way)."""
    q = np.array(q, float)
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


# --- checking rotations read from files -------------------------------------------------------

#: deviation of R^T R from I (max abs entry) below which a matrix is taken as it is
ORTHONORMAL_TOL = 1e-6
#: up to this deviation a matrix is re-orthonormalized (SVD) with a warning; beyond, an error
REORTHONORMALIZE_TOL = 0.05


def checked_rotations(
    matrices: np.ndarray, where: list[str]
) -> tuple[np.ndarray, list[str]]:
    """Check that matrices (T, 3, 3) read from a file are rotations.

    ``where`` names each one (e.g. "foo.txt line 3"). Returns (rotations (T, 3, 3), notes):
    matrices within ``ORTHONORMAL_TOL`` of orthonormal are kept; those within
    ``REORTHONORMALIZE_TOL`` with det > 0 are replaced by the nearest rotation (SVD) and a note
    says so; anything else (a reflection, det <= 0, a scaled or sheared matrix) raises
    ``InputError`` naming the first bad one.
    """
    m = np.asarray(matrices, float).reshape(-1, 3, 3)
    dev = np.abs(np.swapaxes(m, -1, -2) @ m - np.eye(3)).max(axis=(-1, -2))
    det = np.linalg.det(m)
    bad = np.flatnonzero((det <= 0) | (dev > REORTHONORMALIZE_TOL) | ~np.isfinite(dev))
    if len(bad):
        i = int(bad[0])
        raise InputError(
            f"{where[i]}: the rotation is not a rotation (det = {det[i]:.4g}, |R^T R - I| = "
            f"{dev[i]:.3g}); expected an orthonormal 3x3 with det = +1"
        )
    fix = np.flatnonzero(dev > ORTHONORMAL_TOL)
    notes = []
    if len(fix):
        u, _, vt = np.linalg.svd(m[fix])
        m = m.copy()
        m[fix] = u @ vt
        notes.append(
            f"{where[int(fix[0])]}: {len(fix)} rotation(s) not quite orthonormal (up to "
            f"{dev[fix].max():.2g}); replaced by the nearest rotation"
        )
    return m, notes


def quats_from_rotations(rotations: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> unit quaternions [x, y, z, w] (..., 4)."""
    return matrix_to_quat(rotations)


def rotations_from_quats(quats: np.ndarray) -> np.ndarray:
    """Quaternions [x, y, z, w] (..., 4) -> rotation matrices (..., 3, 3)."""
    return quat_to_matrix(quats)
