"""Macro and micro alignment of one camera setup, vectorized (paper, "Instruction
Alignment"; DESIGN.md §1 "What the words mean").

Macro: the camera is placed on a sphere round the ROI centre (elevation from
``meaning.ANGLE_ELEVATION_DEG``, azimuth from ``meaning.VIEW_AZIMUTH`` in the subject's
frame) at the distance where the ROI's projected occupancy is ``meaning.target_occupancy``
(a fixed point on the distance, 8 steps, like the reference's iterative solve). Micro:
the framing cell is reached by orientation first (``compose``: look at the ROI centre,
then turn about the camera's own Y and X axes so the ROI centre lands at
``framing_target_ndc``; exact, closed form), then by a small position change where the
camera would enter the subject's box or go below the ground clearance, and last by the
focal length, which restores the occupancy lost to that change.

Shapes: B batch, T frames, ``...`` any leading dims.
"""

from __future__ import annotations

import numpy as np

from lenscraft.geometry.lens import DEFAULT_FOCAL_MM
from lenscraft.geometry.transforms import (  # noqa: F401  (re-exported: the simulator's kit)
    BOX_CORNER_SIGNS,
    SENSOR,
    box_corners_yaw,
    inside_box,
    matrix_to_quat_fast,
    occupancy_and_half,
    project,
    push_out,
    ray_exit,
    rot_x,
    rot_y,
    rot_z,
    spherical,
    yaw_apply,
    yaw_unapply,
)
from lenscraft.geometry.transforms import axis_angle as _axis_angle  # noqa: F401
from lenscraft.geometry.transforms import cross as _cross
from lenscraft.geometry.transforms import unit as _unit
from lenscraft.geometry.transforms import wrap_angle as _wrap
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V

BASE_FOCAL_MM = DEFAULT_FOCAL_MM
SHOT_FACTOR = np.array([M.SHOT_ROI[s][0] for s in V.SHOT_SIZES])
SHOT_OCCUPANCY = np.array([M.target_occupancy(s) for s in V.SHOT_SIZES])
ELEVATION_RAD = np.radians([M.ANGLE_ELEVATION_DEG[a] for a in V.CAMERA_ANGLES])
VIEW_AZ = np.array([M.VIEW_AZIMUTH[v] for v in V.SUBJECT_VIEWS])
FR_COL, FR_ROW = M.FRAMING_COL, M.FRAMING_ROW
#: the camera keeps this fraction of the subject's largest extent away from its box
BOX_MARGIN = 0.02
#: focal lengths the micro alignment may use (mm)
FOCAL_RANGE_MM = (6.0, 1200.0)
SOLVE_STEPS = 10
#: the horizon levelling fades out over this margin of its solvability (see ``compose``)
LEVEL_FADE = 0.2


def compose(position, target, ndc, focal_mm, roll=None):
    """``world_from_camera`` matrices (..., 3, 3) of cameras at ``position`` (..., 3) that see
    ``target`` (..., 3) at ``ndc`` (..., 2) with ``focal_mm`` (...,), rolled by ``roll``
    (...,) radians about the line of sight (+ = up leans to the camera's left).

    R = look_at(position, target) . Ry(a) . Rx(b) . Rot(v, level - roll): (a, b) turn the
    camera about its own Y then X axes so the target moves from the centre to ``ndc``
    (written out column by column: the batched 3x3 products are the simulator's hot path);
    then a turn about the line of sight ``v`` to the target keeps it there, levels the
    horizon (camera X horizontal, as on a pan-tilt head) and applies the dutch roll.
    Looking straight down or up, the look-at's up is world -Z / +Z as in
    ``geometry.rotations.look_at_matrix``."""
    f = np.asarray(focal_mm, float)
    vx = ndc[..., 0] * SENSOR[0] / (2.0 * f)
    vy = ndc[..., 1] * SENSOR[1] / (2.0 * f)
    # b = -atan(vy) (tan b = vy / vz with vz = -1), a = atan(vx / sqrt(1 + vy^2)): their
    # cosines and sines written algebraically
    ry = np.sqrt(1.0 + vy * vy)
    rxy = np.sqrt(1.0 + vx * vx + vy * vy)
    cb, sb = 1.0 / ry, -vy / ry
    ca, sa = ry / rxy, vx / rxy
    # look-at columns x, y, z (camera +Z points back at the eye)
    z = _unit(np.asarray(position, float) - np.asarray(target, float))
    x = np.stack([z[..., 2], np.zeros_like(z[..., 0]), -z[..., 0]], -1)  # cross(+Y, z)
    n = np.sqrt(np.sum(x * x, -1, keepdims=True))
    alt = np.where(z[..., 1:2] > 0, -1.0, 1.0)  # up = -Z world looking down, +Z looking up
    x_alt = np.stack([-alt[..., 0] * z[..., 1], alt[..., 0] * z[..., 0], np.zeros_like(z[..., 0])], -1)
    x = np.where(n < 1e-9, _unit(x_alt), x / np.maximum(n, 1e-300))
    y = _cross(z, x)
    ca, sa, cb, sb = (v[..., None] for v in (ca, sa, cb, sb))
    col_x = ca * x - sa * z
    col_y = sa * sb * x + cb * y + ca * sb * z
    col_z = sa * cb * x - sb * y + ca * cb * z
    # Level the horizon: turn about the line of sight to the target (which keeps the target's
    # NDC) until the camera's X axis is horizontal, as a pan-tilt head would hold it. Looking
    # nearly straight down with the target off-centre no turn levels it.
    v = np.stack([vx, vy, -np.ones_like(vx)], -1)
    v = v / np.sqrt(np.sum(v * v, -1, keepdims=True))  # target direction, camera coords
    up = np.stack([col_x[..., 1], col_y[..., 1], col_z[..., 1]], -1)  # world +Y in camera coords
    a_ = up[..., 0]
    c_ = v[..., 0] * np.sum(v * up, -1)
    b_ = v[..., 2] * up[..., 1] - v[..., 1] * up[..., 2]  # (v x e_x) . up
    k = np.sqrt((a_ - c_) ** 2 + b_**2)
    phi = np.arctan2(b_, a_ - c_)
    ratio = -c_ / np.maximum(k, 1e-300)
    acos = np.arccos(np.clip(ratio, -1.0, 1.0))
    g1, g2 = _wrap(phi + acos), _wrap(phi - acos)
    level = np.where(np.abs(g1) <= np.abs(g2), g1, g2)
    # fade the levelling out where it stops being possible (looking nearly straight down at
    # an off-centre target), so that the camera never jumps between the two ways
    margin = np.clip((1.0 - np.abs(ratio)) / LEVEL_FADE, 0.0, 1.0)
    level = level * margin * margin * (3.0 - 2.0 * margin)
    # dutch roll: about the same line (axis -v, close to the camera's +Z: + = up leans left)
    turn = level
    if roll is not None:
        turn = level - np.broadcast_to(np.asarray(roll, float), f.shape)
    # R . Rot(v, turn) = Rot(w, turn) . R with w = R v: turn each column about w (Rodrigues)
    w = col_x * v[..., :1] + col_y * v[..., 1:2] + col_z * v[..., 2:3]
    cg, sg = np.cos(turn)[..., None], np.sin(turn)[..., None]
    cols = []
    for col in (col_x, col_y, col_z):
        cols.append(col * cg + _cross(w, col) * sg + w * (np.sum(w * col, -1, keepdims=True) * (1.0 - cg)))
    return np.stack(cols, -1)


#: the framing targets: one definition, ``meaning.framing_target_ndc_codes``
target_ndc = M.framing_target_ndc_codes


def solve_setup(roi_center, roi_size, subject_rot, elevation, azimuth, occ_target, framing,
                clearance, vbox_center, vbox_half, focal_mm=None):
    """Solve B camera setups (macro then micro alignment).

    roi_center, roi_size (B, 3); subject_rot (B, 3, 3) world_from_subject (the ROI is
    oriented with the subject); elevation, azimuth (B,) radians (azimuth in world);
    occ_target (B,); framing (B,) codes; clearance (B,) lowest camera height; vbox_center,
    vbox_half (B, 3) the subject's box (the camera stays out of it, enlarged by
    ``BOX_MARGIN``).

    Returns a dict: position (B, 3), rotation (B, 3, 3), focal (B,), ndc (B, 2) the target
    of the ROI centre, half (B, 2) the ROI's projected half extents, distance (B,)."""
    b = len(roi_center)
    f = np.full(b, BASE_FOCAL_MM) if focal_mm is None else np.asarray(focal_mm, float).copy()
    corners = box_corners_yaw(roi_center, roi_size, subject_rot)
    tan_v, tan_h = SENSOR[1] / (2 * f), SENSOR[0] / (2 * f)
    d_local = np.einsum("bji,bj->bi", subject_rot, spherical(elevation, azimuth))
    delta = 0.5 * np.sum(np.abs(d_local) * roi_size, -1)
    d = delta + np.maximum(roi_size[:, 1] / (2 * tan_v), np.maximum(roi_size[:, 0], roi_size[:, 2]) / (2 * tan_h)) / occ_target
    half = np.zeros((b, 2))
    ndc_t = target_ndc(framing, half)
    outer = (np.abs(FR_COL[framing]) == 2) | (np.abs(FR_ROW[framing]) == 2)
    damp = np.where(outer, 0.8, 1.0)  # outer framings feed the ROI's extent back: damp them

    def place(dist, rows=slice(None)):
        lift = np.arcsin(np.clip((clearance[rows] - roi_center[rows, 1]) / dist, -1.0, 1.0))
        el = np.maximum(elevation[rows], lift)
        return roi_center[rows] + dist[:, None] * spherical(el, azimuth[rows]), el

    # the fixed point, iterated only on the rows that have not converged yet
    active = np.arange(b)
    for step in range(SOLVE_STEPS):
        r_ = active
        pos, _el = place(d[r_], r_)
        ndc_t = target_ndc(framing[r_], half[r_])
        rot = compose(pos, roi_center[r_], ndc_t, f[r_])
        ndc, _ = project(corners[r_], pos, rot, f[r_])
        occ, new_half = occupancy_and_half(ndc)
        # damped: outer framings feed the ROI's extent back into its position
        if step:
            new_half = np.where(np.isfinite(new_half), 0.5 * (half[r_] + new_half), half[r_])
        half[r_] = new_half
        new_d = delta[r_] + (d[r_] - delta[r_]) * (occ / occ_target[r_]) ** damp[r_]
        new_d = np.maximum(new_d, 1.05 * delta[r_] + 1e-9)
        moved = np.abs(new_d - d[r_]) > 1e-6 * new_d
        d[r_] = new_d
        active = r_[moved]
        if not len(active):
            break
    ndc_t = target_ndc(framing, half)
    pos, el = place(d)
    # micro: keep out of the subject's box by a small change of position, then focal length
    margin = BOX_MARGIN * vbox_half.max(-1)[:, None] * 2.0
    big_half = vbox_half + margin
    inside = inside_box(pos, vbox_center, big_half, subject_rot)
    if np.any(inside):
        direction = spherical(el, azimuth)
        centre_inside = inside_box(roi_center, vbox_center, big_half, subject_rot)
        t_exit = ray_exit(roi_center, direction, vbox_center, big_half * 1.001, subject_rot)
        along = roi_center + (t_exit[:, None] * 1.0001) * direction
        along[:, 1] = np.maximum(along[:, 1], clearance)
        new = np.where((inside & centre_inside)[:, None], along, pos)
        new = push_out(new, vbox_center, big_half * 1.0001, subject_rot)
        new[:, 1] = np.maximum(new[:, 1], clearance)
        pos = np.where(inside[:, None], new, pos)
        for _ in range(3):
            rot = compose(pos, roi_center, ndc_t, f)
            ndc, _ = project(corners, pos, rot, f)
            occ, half = occupancy_and_half(ndc)
            f = np.where(inside, np.clip(f * occ_target / occ, *FOCAL_RANGE_MM), f)
            ndc_t = target_ndc(framing, half)
    rot = compose(pos, roi_center, ndc_t, f)
    return {"position": pos, "rotation": rot, "focal": f, "ndc": ndc_t, "half": half,
            "distance": np.linalg.norm(pos - roi_center, axis=-1)}


def roll_and_reaim(world_from_cam, position, target, ndc, focal_mm, roll):
    """``world_from_camera`` (..., 3, 3): ``world_from_cam`` (..., 3, 3) rolled by ``roll``
    (...,) radians about its own view axis (+ = up leans to the camera's left), then turned
    by the smallest swing (no turn about any axis but one perpendicular to the two
    directions) that puts ``target`` (..., 3) seen from ``position`` (..., 3) at ``ndc``
    (..., 2) with ``focal_mm`` (...,).

    R' = R . Rz(roll) . S with S d = Rz(roll)^T R^T w (d: the wanted direction of the
    target in camera coordinates, w: its direction in the world), so R'^T w = d. With a
    zero roll and an R that already aims at the target, S is the identity. This is how a
    dutch rolls (about the view axis, so the up vector leans by the roll whatever the
    pitch) and how a camera that cannot keep its horizon level (looking steeply down at an
    off-centre subject) keeps its start orientation and only swings to keep its framing,
    never spinning about its view axis."""
    f = np.asarray(focal_mm, float)
    d = np.stack([ndc[..., 0] * SENSOR[0] / (2.0 * f), ndc[..., 1] * SENSOR[1] / (2.0 * f),
                  -np.ones_like(f)], -1)
    d = _unit(d)
    w = _unit(np.asarray(target, float) - np.asarray(position, float))
    u = np.einsum("...ji,...j->...i", world_from_cam, w)  # R^T w
    cr, sr = np.cos(roll), np.sin(roll)
    # Rz(roll)^T u
    u = np.stack([cr * u[..., 0] + sr * u[..., 1], -sr * u[..., 0] + cr * u[..., 1], u[..., 2]], -1)
    axis = _cross(d, u)
    s = np.sqrt(np.sum(axis * axis, -1))
    c = np.sum(d * u, -1)
    k = axis / np.maximum(s, 1e-12)[..., None]
    # Rodrigues: S = I + sin K + (1 - cos) K^2, K = [k]x
    kx, ky, kz = k[..., 0], k[..., 1], k[..., 2]
    zero = np.zeros_like(kx)
    K = np.stack([np.stack([zero, -kz, ky], -1), np.stack([kz, zero, -kx], -1),
                  np.stack([-ky, kx, zero], -1)], -2)
    eye = np.broadcast_to(np.eye(3), K.shape)
    S = eye + s[..., None, None] * K + (1.0 - c)[..., None, None] * (K @ K)
    Rz = np.zeros(K.shape)
    Rz[..., 0, 0], Rz[..., 0, 1], Rz[..., 1, 0], Rz[..., 1, 1], Rz[..., 2, 2] = cr, -sr, sr, cr, 1.0
    return world_from_cam @ Rz @ S
