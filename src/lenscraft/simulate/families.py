"""The paper's movements as families of units, each behind one batch-first interface.

A family owns everything one kind of movement does, in one class, over the frozen
``ShotContext`` (subject frames, ROIs, start and solved final setups):

- ``end(ctx, rows) -> End``: where its rows end (position, focal length, framing target,
  roll at the last frame);
- ``path(ctx, end, rows, p) -> (n, T, 3)``: camera positions for progress ``p`` (B, T);
- ``aim(ctx, end, rows, pos, view) -> (rot (n, T, 3, 3), focal (n, T))``: the orientation
  and lens every frame, given the positions (ground and box already cleared) and the
  framing interpolated between the ends (``View``).

Every method takes full-batch arrays and the rows ``rows`` (n,) it films, and returns
arrays of those rows only. ``FAMILIES`` is the table: every movement type in exactly one
family. ``simulator.simulate`` composes them; the instruction's own options (acceleration
limit, hand-held shake) are layers there, not families.

The v2 units of ``moves.py`` cannot stand in for these without changing what v1 films:
they turn a start pose by per-axis amounts, while v1 solves both ends as setups and
re-aims at the moving ROI every frame (``compose``); only the held orientation is shared
(``moves.turn_world_y``). docs/simulator.md says why.

Shapes: B batch, T frames, n the rows of one family.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.geometry.transforms import BOX_CORNER_SIGNS
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate.context import ShotContext, lerp
from lenscraft.simulate.framing import (
    ELEVATION_RAD,
    FOCAL_RANGE_MM,
    FR_COL,
    FR_ROW,
    SENSOR,
    SHOT_OCCUPANCY,
    VIEW_AZ,
    box_corners_yaw,
    compose,
    inside_box,
    occupancy_and_half,
    project,
    ray_exit,
    roll_and_reaim,
    spherical,
    target_ndc,
    yaw_apply,
)
from lenscraft.simulate.moves import turn_world_y

MT = V.MOVEMENT_INDEX
#: a camera on a fixed point looking more steeply than this (sine of the view's pitch: 60
#: degrees) keeps its start orientation and turns the smallest way to hold its framing
STEEP_VIEW_SIN = np.sin(np.radians(60.0))
#: visibility constraint: the ROI centre is kept within this NDC range
VISIBLE_NDC = 0.9
#: the subject's heading that carries follow / track cameras is smoothed over this
#: fraction of the shot, so a zigzag's corners do not jerk the camera; otherwise it rides
#: with the subject (behind or beside it in the subject's own frame: DESIGN.md's follow /
#: track). A quarter of the shot left the camera neither with the subject nor steady in
#: the world on zigzags and waves (read as arcs: 0.2 points of the uniform round trip)
HEADING_SMOOTHING = 0.1
#: a dolly-in-zoom-out stops this many ROI radii (half diagonals) from the ROI centre
DOLLY_ZOOM_MIN_RADII = 2.5
#: dollies and zooms change the distance (focal length) by at least this factor, so a
#: subject whose shot sizes look alike (a book: ABox = VBox) still gets a visible move
DOLLY_MIN_CHANGE = 0.8
#: the elevation (rad) a crane up to eye level reaches at least: 3/4 of the eye band
CRANE_EYE_TOP = np.radians(0.75 * M.EYE_BAND_DEG)


@dataclass(frozen=True)
class End:
    """Where n shots end, at frame T - 1: ``position`` (n, 3) world m, ``focal_mm`` (n,),
    ``ndc`` (n, 2) the framing target of the ROI centre, ``roll`` (n,) rad about the view
    axis (+ = the up vector leans to the camera's left)."""

    position: np.ndarray
    focal_mm: np.ndarray
    ndc: np.ndarray
    roll: np.ndarray


@dataclass(frozen=True)
class View:
    """The framing of B shots every frame, interpolated between the ends by the progress:
    ``target`` (B, T, 3) the ROI centre (carried with the subject), ``ndc`` (B, T, 2) where
    it is framed (linear), ``focal_mm`` (B, T) (geometric), ``roll`` (B, T) rad (linear)."""

    target: np.ndarray
    ndc: np.ndarray
    focal_mm: np.ndarray
    roll: np.ndarray

    @classmethod
    def between(cls, ctx: ShotContext, end: End, p) -> View:
        focal = ctx.f0_mm[:, None] * (end.focal_mm / ctx.f0_mm)[:, None] ** p
        return cls(ctx.roi_center(p), lerp(ctx.ndc0, end.ndc, p), focal, end.roll[:, None] * p)


def _is(ctx, rows, *names):
    return np.isin(ctx.movement[rows], [MT[n] for n in names])


def framing_end(ctx: ShotContext, rows, keep_row=None, keep_col=None) -> End:
    """The start's position and lens, framed on the final cell. A move to an outer column
    (``keep_row`` rows) keeps the subject's row, one to an outer row (``keep_col``) its
    column: the outer cell has no row (column), so any height beyond the edge is that cell,
    and re-centring the other axis would add a tilt (pan) that can be larger than the asked
    move itself."""
    ffr, ndc0 = ctx.final["subject_framing"][rows], ctx.ndc0[rows]
    ndc1 = target_ndc(ffr, ctx.half0[rows])
    if keep_row is not None:
        keep_row = keep_row & (np.abs(FR_COL[ffr]) == 2) & (np.abs(ndc0[:, 1]) <= 1.0)
        ndc1[:, 1] = np.where(keep_row, ndc0[:, 1], ndc1[:, 1])
    if keep_col is not None:
        keep_col = keep_col & (np.abs(FR_ROW[ffr]) == 2) & (np.abs(ndc0[:, 0]) <= 1.0)
        ndc1[:, 0] = np.where(keep_col, ndc0[:, 0], ndc1[:, 0])
    return End(ctx.p0[rows].copy(), ctx.f0_mm[rows].copy(), ndc1, np.zeros(len(rows)))


def aim_at_roi(ctx: ShotContext, end: End, rows, pos, view: View):
    """Turn to hold the ROI centre on its framing every frame (``compose``: level horizon),
    then roll by the view's roll. A camera on a fixed point that cannot keep its horizon
    level in some frame (looking steeply down at an off-centre subject), or that looks
    steeply at a moving subject (a level horizon would swing about the vertical as fast as
    the subject's bearing turns under it: a gimbal swing), keeps its start orientation and
    only swings the smallest way to hold the framing (``roll_and_reaim``)."""
    ps, tg, nd, fc = pos[rows], view.target[rows], view.ndc[rows], view.focal_mm[rows]
    rot = compose(ps, tg, nd, fc)
    fixed_point = ctx.instruction.static_location[rows]
    unlevel = np.any(np.abs(rot[:, :, 1, 0]) > 1e-3, axis=1) & fixed_point
    steep = np.any(np.abs(rot[:, :, 1, 2]) > STEEP_VIEW_SIN, axis=1) & fixed_point & ctx.moving[rows]
    unlevel = unlevel | steep
    rolled = np.flatnonzero(unlevel | (end.roll[rows] != 0.0))
    if len(rolled):
        ref = np.where(unlevel[rolled, None, None, None], rot[rolled, :1], rot[rolled])
        rot[rolled] = roll_and_reaim(ref, ps[rolled], tg[rolled], nd[rolled], fc[rolled],
                                     view.roll[rows][rolled])
    return rot, fc


def hold_aim(ctx: ShotContext, rows, pos, view: View, d_yaw):
    """The start orientation turned about world +Y by ``d_yaw`` (n, T) rad, the start lens;
    with the visibility constraint, turned just enough to keep the ROI centre within
    ``VISIBLE_NDC``."""
    n, t_n = d_yaw.shape
    rot = turn_world_y(np.broadcast_to(ctx.r0[rows, None], (n, t_n, 3, 3)), d_yaw)
    focal = np.broadcast_to(ctx.f0_mm[rows, None], (n, t_n))
    keep = np.flatnonzero(ctx.instruction.all_frames_visibility[rows])
    if len(keep):
        sub = rows[keep]
        seen, _ = project(view.target[sub][:, :, None], pos[sub], rot[keep], focal[keep])
        seen = seen[:, :, 0]
        clipped = np.clip(seen, -VISIBLE_NDC, VISIBLE_NDC)
        off = np.any(np.abs(seen - clipped) > 1e-9, axis=-1)
        if np.any(off):
            fix = compose(pos[sub], view.target[sub], clipped, focal[keep])
            rot[keep] = np.where(off[..., None, None], fix, rot[keep])
    return rot, focal.copy()


def carried_line(ctx: ShotContext, end: End, rows, p):
    """A straight line from the start to the end in the subject's own frame, carried with its
    pose every frame (a moving subject is approached, passed or tracked as if it stood
    still); subject-aware rows bow away from it by alpha (1 - t) t (d0 + d1), d = ROI - P
    (the paper's term with the sign that bends: docs/simulator.md)."""
    c0, c1 = ctx.center[rows, 0], ctx.center[rows, -1]
    l0, l1 = ctx.to_local(0, ctx.p0[rows] - c0, rows), ctx.to_local(-1, end.position[rows] - c1, rows)
    roi0 = ctx.to_local(0, ctx.roi0_center[rows] - c0, rows)
    roi1 = ctx.to_local(-1, ctx.roi1_center[rows] - c1, rows)
    q = p[rows]
    line = lerp(l0, l1, q)
    bulge_dir = roi0 - l0 + roi1 - l1  # d0 + d1
    aware = ctx.instruction.interpolation[rows] == V.INTERPOLATIONS.index("subjectAware")
    w = (ctx.instruction.alpha[rows] * aware)[:, None] * q * (1 - q)
    line = line - w[..., None] * bulge_dir[:, None]
    return ctx.center[rows] + yaw_apply(ctx.cos_yaw[rows], ctx.sin_yaw[rows], line)


class Family:
    """A movement family: ``names`` (the movement types it films); by default it stays at
    the start's point, ends on the final framing with the start's lens and aims at the ROI.
    ``solves_final``: its end needs the final setup solved at the last frame."""

    names: tuple[str, ...] = ()
    solves_final = False

    def end(self, ctx: ShotContext, rows) -> End:
        return framing_end(ctx, rows)

    def path(self, ctx: ShotContext, end: End, rows, p):
        return np.broadcast_to(ctx.p0[rows, None], (len(rows), p.shape[1], 3)).copy()

    def aim(self, ctx: ShotContext, end: End, rows, pos, view: View):
        return aim_at_roi(ctx, end, rows, pos, view)


class Static(Family):
    """Nothing moves: the start pose, held in the world."""

    names = ("static",)

    def aim(self, ctx, end, rows, pos, view):
        return hold_aim(ctx, rows, pos, view, np.zeros((len(rows), ctx.n_frames)))


class Turn(Family):
    """Pan, tilt and dutch roll: from the start's point, the camera turns to the final
    framing (a pan keeps the row of an outer column, a tilt the column of an outer row);
    a dutch rolls about the view axis and swings back to keep its framing."""

    names = ("panLeft", "panRight", "tiltUp", "tiltDown", "dutchLeft", "dutchRight")

    def end(self, ctx, rows):
        end = framing_end(ctx, rows, keep_row=_is(ctx, rows, "panLeft", "panRight"),
                          keep_col=_is(ctx, rows, "tiltUp", "tiltDown"))
        roll = np.radians(ctx.instruction.dutch_angle_deg[rows]) * _is(ctx, rows, "dutchLeft", "dutchRight")
        return End(end.position, end.focal_mm, end.ndc, roll)


class Zoom(Family):
    """The lens alone: the focal length times the ratio of the two ROIs' centred
    occupancies seen from the start (the occupancy with the ROI centred is exactly
    proportional to the focal length), by at least 1 / DOLLY_MIN_CHANGE."""

    names = ("zoomIn", "zoomOut")

    def end(self, ctx, rows):
        p0, f0 = ctx.p0[rows], ctx.f0_mm[rows]
        centred = np.zeros((len(rows), 2))
        occ_c = []
        for rc, rs, rot in ((ctx.roi0_center, ctx.roi0_size, ctx.subject_rot0),
                            (ctx.roi1_center, ctx.roi1_size, ctx.subject_rot1)):
            rz = compose(p0, rc[rows], centred, f0)
            occ_c.append(occupancy_and_half(project(box_corners_yaw(rc[rows], rs[rows], rot[rows]), p0, rz, f0)[0])[0])
        fshot, ishot = ctx.final["shot_size"][rows], ctx.initial["shot_size"][rows]
        fz = f0 * (SHOT_OCCUPANCY[fshot] / SHOT_OCCUPANCY[ishot]) * occ_c[0] / occ_c[1]
        fz = np.where(ctx.movement[rows] == MT["zoomIn"], np.maximum(fz, f0 / DOLLY_MIN_CHANGE),
                      np.minimum(fz, f0 * DOLLY_MIN_CHANGE))
        f1 = np.clip(fz, *FOCAL_RANGE_MM)
        # the final framing target of an outer cell depends on the ROI's extent at the new lens
        roi1_c = ctx.roi1_center[rows]
        rz = compose(p0, roi1_c, framing_end(ctx, rows).ndc, f1)
        corners = box_corners_yaw(roi1_c, ctx.roi1_size[rows], ctx.subject_rot1[rows])
        hz = occupancy_and_half(project(corners, p0, rz, f1)[0])[1]
        return End(p0.copy(), f1, target_ndc(ctx.final["subject_framing"][rows], hz), np.zeros(len(rows)))


class Dolly(Family):
    """Dolly in / out: to the final setup's line of sight (its angle and view about the
    final ROI), at least DOLLY_MIN_CHANGE nearer (farther) than the start, the lens
    unchanged; a dolly in stops at the subject's box. The path is a line in the subject's
    frame."""

    names = ("dollyIn", "dollyOut")
    solves_final = True

    def end(self, ctx, rows):
        roi1_c, c1, rot1 = ctx.roi1_center[rows], ctx.center[rows, -1], ctx.subject_rot1[rows]
        rho0 = np.linalg.norm(ctx.p0[rows] - ctx.roi0_center[rows], axis=-1)
        rho1 = np.linalg.norm(ctx.final_position[rows] - roi1_c, axis=-1)
        into = ctx.movement[rows] == MT["dollyIn"]
        d1 = np.where(into, np.minimum(rho1, DOLLY_MIN_CHANGE * rho0), np.maximum(rho1, rho0 / DOLLY_MIN_CHANGE))
        u = (ctx.final_position[rows] - roi1_c) / rho1[:, None]
        box_half = ctx.box_half[rows]
        centre_in = inside_box(roi1_c, c1, box_half, rot1)
        t_exit = np.where(centre_in, ray_exit(roi1_c, u, c1, box_half * 1.001, rot1), 0.0)
        d1 = np.where(into, np.maximum(d1, np.minimum(1.001 * t_exit, rho1)), d1)
        return End(roi1_c + d1[:, None] * u, ctx.f0_mm[rows].copy(), ctx.final_ndc[rows].copy(),
                   np.zeros(len(rows)))

    path = staticmethod(carried_line)


class Slide(Family):
    """Truck and pedestal: the camera slides along its own X (truck) or world Y (pedestal)
    by the closed-form amount that brings the ROI centre to the final framing cell, on a
    line in the subject's frame, keeping its orientation relative to the subject."""

    names = ("truckLeft", "truckRight", "pedestalUp", "pedestalDown")

    def end(self, ctx, rows):
        truck = _is(ctx, rows, "truckLeft", "truckRight")
        end = framing_end(ctx, rows, keep_row=truck, keep_col=~truck)
        p0, r0, f0, ndc1 = ctx.p0[rows], ctx.r0[rows], ctx.f0_mm[rows], end.ndc
        cam = np.einsum("bji,bj->bi", r0, ctx.roi0_center[rows] - p0)  # ROI centre in camera coords
        depth = -cam[:, 2]
        kx, ky = f0 / (SENSOR[0] / 2), f0 / (SENSOR[1] / 2)
        dx = cam[:, 0] - ndc1[:, 0] * depth / kx
        up_cam = r0[:, 1, :]  # world +Y in camera coords (row 1 of R = column 1 of R^T)
        den = ndc1[:, 1] * up_cam[:, 2] + ky * up_cam[:, 1]
        den = np.where(np.abs(den) < 1e-6, 1e-6, den)
        dy = np.clip((ky * cam[:, 1] - ndc1[:, 1] * depth) / den, -0.6 * depth, 0.6 * depth)
        moved = np.where(truck[:, None], p0 + dx[:, None] * r0[:, :, 0], p0 + dy[:, None] * np.array([0.0, 1.0, 0.0]))
        return End(ctx.carry(moved, rows), end.focal_mm, ndc1, end.roll)

    path = staticmethod(carried_line)

    def aim(self, ctx, end, rows, pos, view):
        return hold_aim(ctx, rows, pos, view, ctx.yaw[rows] - ctx.yaw[rows, :1])


class Orbit(Family):
    """Arcs and cranes: azimuth, elevation and log distance about the ROI centre, in the
    subject's frame, from the start to the final setup's direction at the start's distance
    (static distance); the lens makes up the size, by less than half the angle travelled
    (in radians), so the orbit stays the dominant motion."""

    names = ("arcLeft", "arcRight", "craneUp", "craneDown")
    solves_final = True

    def end(self, ctx, rows):
        roi1_c, f0 = ctx.roi1_center[rows], ctx.f0_mm[rows]
        rho0 = np.linalg.norm(ctx.p0[rows] - ctx.roi0_center[rows], axis=-1)
        rho1 = np.linalg.norm(ctx.final_position[rows] - roi1_c, axis=-1)
        p1 = roi1_c + (ctx.final_position[rows] - roi1_c) * (rho0 / rho1)[:, None]
        ini, fin = ctx.initial, ctx.final
        turn = (np.abs(ELEVATION_RAD[fin["camera_angle"][rows]] - ELEVATION_RAD[ini["camera_angle"][rows]])
                + np.abs(np.angle(np.exp(1j * (VIEW_AZ[fin["subject_view"][rows]] - VIEW_AZ[ini["subject_view"][rows]])))))
        lens = np.clip(np.log(ctx.final_focal_mm[rows] * rho0 / rho1 / f0), -0.5 * turn, 0.5 * turn)
        return End(p1, np.clip(f0 * np.exp(lens), *FOCAL_RANGE_MM), ctx.final_ndc[rows].copy(), np.zeros(len(rows)))

    def path(self, ctx, end, rows, p):
        rel0 = ctx.to_local(0, ctx.p0[rows] - ctx.roi0_center[rows], rows)
        rel1 = ctx.to_local(-1, end.position[rows] - ctx.roi1_center[rows], rows)
        rho0, rho1 = np.linalg.norm(rel0, axis=-1), np.linalg.norm(rel1, axis=-1)
        el0 = np.arcsin(np.clip(rel0[:, 1] / rho0, -1, 1))
        el1 = np.arcsin(np.clip(rel1[:, 1] / rho1, -1, 1))
        az0, az1 = np.arctan2(rel0[:, 0], rel0[:, 2]), np.arctan2(rel1[:, 0], rel1[:, 2])
        mt = ctx.movement[rows]
        # a crane up from a ground-limited low angle to eye level would rise a degree or two
        # (low is as low as the ground allows): it rises to CRANE_EYE_TOP instead, still eye
        # level, so that the crane is a visible move
        to_eye = (mt == MT["craneUp"]) & (ctx.final["camera_angle"][rows] == V.CAMERA_ANGLES.index("eye"))
        el1 = np.where(to_eye, np.maximum(el1, CRANE_EYE_TOP), el1)
        daz = np.angle(np.exp(1j * (az1 - az0)))  # cranes: the short way (~0)
        daz = np.where(mt == MT["arcLeft"], -np.mod(az0 - az1, 2 * np.pi), daz)
        daz = np.where(mt == MT["arcRight"], np.mod(az1 - az0, 2 * np.pi), daz)
        q = p[rows]
        rho = rho0[:, None] * (rho1[:, None] / rho0[:, None]) ** q  # equal ends: static distance
        el = el0[:, None] + q * (el1 - el0)[:, None]
        az = az0[:, None] + q * daz[:, None]
        local = rho[..., None] * spherical(el, az)
        return ctx.roi_center(p, rows) + yaw_apply(ctx.cos_yaw[rows], ctx.sin_yaw[rows], local)


def _smooth_yaw(yaw, width):
    """Box-filter (twice) unwrapped headings (n, T) over ``width`` frames, edges padded."""
    y = np.unwrap(yaw, axis=1)
    if width < 2:
        return y
    for _ in range(2):
        pad = np.concatenate([np.repeat(y[:, :1], width, 1), y, np.repeat(y[:, -1:], width, 1)], 1)
        cs = np.cumsum(pad, axis=1)
        cs = np.concatenate([np.zeros((len(y), 1)), cs], 1)
        lo = width // 2
        n = y.shape[1]
        idx = np.arange(n) + width - lo
        y = (cs[:, idx + width] - cs[:, idx]) / width
    return y


class Ride(Family):
    """Follow and track: the camera rides with the subject, behind (follow) or beside
    (track) it in its own frame, turned by its heading smoothed over HEADING_SMOOTHING of
    the shot."""

    names = ("follow", "track")

    def path(self, ctx, end, rows, p):
        ys = _smooth_yaw(ctx.yaw[rows], max(2, int(round(HEADING_SMOOTHING * ctx.n_frames))))
        turn = ys - ys[:, :1]
        start = (ctx.p0[rows] - ctx.center[rows, 0])[:, None]
        return ctx.center[rows] + yaw_apply(np.cos(turn), np.sin(turn), start)


class DollyZoom(Family):
    """Dolly-zooms, all in one place. End: slide along the start's line of sight by
    ``dolly_zoom_ratio`` (a dolly in stops DOLLY_ZOOM_MIN_RADII ROI radii from the ROI
    centre, and at 85 % of the start distance: nearer, perspective makes a deep box grow
    whatever the lens), carried with the subject. Path: a line in the subject's frame.
    Aim: every frame the focal length that holds the ROI's projected size at the start
    shot's occupancy (one exact step for a centred ROI, then damped steps for off-axis
    framings, keeping the best)."""

    names = ("dollyOutZoomIn", "dollyInZoomOut")

    def end(self, ctx, rows):
        roi0_c, c0, rot0 = ctx.roi0_center[rows], ctx.center[rows, 0], ctx.subject_rot0[rows]
        ratio = ctx.instruction.dolly_zoom_ratio[rows]
        u = ctx.p0[rows] - roi0_c
        d0 = np.linalg.norm(u, axis=-1)
        u = u / d0[:, None]
        d1 = d0 * ratio
        box_half = ctx.box_half[rows]
        centre_in = inside_box(roi0_c, c0, box_half, rot0)
        t_exit = np.where(centre_in, ray_exit(roi0_c, u, c0, box_half * 1.001, rot0), 0.0)
        d1 = np.maximum(d1, 1.001 * t_exit)
        radius = 0.5 * np.linalg.norm(ctx.roi0_size[rows], axis=-1)
        d1 = np.where(ratio < 1, np.minimum(np.maximum(d1, DOLLY_ZOOM_MIN_RADII * radius), 0.85 * d0), d1)
        end = framing_end(ctx, rows)
        return End(ctx.carry(roi0_c + d1[:, None] * u, rows), ctx.f0_mm[rows] * d1 / d0, end.ndc, end.roll)

    path = staticmethod(carried_line)

    def aim(self, ctx, end, rows, pos, view):
        pos, target, ndc, roll = pos[rows], view.target[rows], view.ndc[rows], view.roll[rows]
        roi_s = np.broadcast_to(ctx.roi0_size[rows, None], target.shape)  # the start's ROI, held
        local = 0.5 * roi_s[..., None, :] * BOX_CORNER_SIGNS  # (n, T, 8, 3)
        corners = target[..., None, :] + yaw_apply(ctx.cos_yaw[rows][..., None], ctx.sin_yaw[rows][..., None], local)
        want = SHOT_OCCUPANCY[ctx.initial["shot_size"][rows]][:, None]

        def size_error(fz):
            rz = compose(pos, target, ndc, fz, roll)
            occ = occupancy_and_half(project(corners, pos, rz, fz)[0])[0]
            return np.log(occ / want)

        # the size seen by a camera looking straight at the ROI centre is exactly
        # proportional to the focal length: hold it (one step, no search) ...
        f_sub = ctx.f0_mm[rows, None]
        straight = compose(pos, target, np.zeros_like(ndc), f_sub)
        occ_c = occupancy_and_half(project(corners, pos, straight, np.broadcast_to(f_sub, pos.shape[:2]))[0])[0]
        fz = np.clip(f_sub * occ_c[:, :1] / occ_c, *FOCAL_RANGE_MM)
        # ... then correct for the off-axis framing with damped steps, keeping the best
        best, best_err = fz, np.abs(size_error(fz))
        for _ in range(3):
            fz = np.clip(fz * np.exp(-0.7 * size_error(fz)), *FOCAL_RANGE_MM)
            err = np.abs(size_error(fz))
            better = err < best_err
            best, best_err = np.where(better, fz, best), np.where(better, err, best_err)
        return compose(pos, target, ndc, best, roll), best


#: every movement type in exactly one family (checked below)
FAMILIES: tuple[Family, ...] = (Static(), Turn(), Zoom(), Dolly(), Slide(), Orbit(), Ride(), DollyZoom())
FAMILY_OF: dict[str, Family] = {name: fam for fam in FAMILIES for name in fam.names}
assert sorted(FAMILY_OF) == sorted(V.MOVEMENT_TYPES) and sum(len(f.names) for f in FAMILIES) == len(V.MOVEMENT_TYPES)
