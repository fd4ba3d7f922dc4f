"""The batched simulator: low-level instructions + subject tracks -> camera trajectories.

Every array is batch-first, (B, T, ...) with B shots and T frames; the hot path loops only
over the (few) easing names and fixed-point steps, never over shots or frames.

For each shot: the initial setup is solved at frame 0 and, for movements that end on a
new setup (dolly, arc, crane), the final one at frame T - 1 (``framing.solve_setup``:
macro then micro alignment). The other movements derive their end from the start: a pan
or tilt turns to the final framing from the same point, a truck or pedestal slides the
camera along its own X (or world Y) until the ROI centre reaches the final framing, a
zoom changes only the focal length, a dolly-zoom slides along the line of sight while the
focal length keeps the subject's size, a dutch roll turns about the line of sight.

Between the ends the progress p(t) follows the instruction's easing; positions follow
the movement's mode (fixed point, straight line, subject-aware curve, orbit round the
ROI centre, or carried by a moving subject for follow / track); the camera turns so the
ROI centre stays at the interpolated framing target (orientation first, as the paper's
micro alignment). Every frame keeps the ground clearance and stays out of the subject's
box. docs/simulator.md describes each choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.easing import ease
from lenscraft.geometry.rotations import yaw_matrix
from lenscraft.geometry.transforms import BOX_CORNER_SIGNS, rot_x, rot_y
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.language.instruction import Instruction
from lenscraft.simulate.framing import (
    BOX_MARGIN,
    ELEVATION_RAD,
    FOCAL_RANGE_MM,
    FR_COL,
    FR_ROW,
    SENSOR,
    SHOT_FACTOR,
    SHOT_OCCUPANCY,
    VIEW_AZ,
    box_corners_yaw,
    compose,
    inside_box,
    matrix_to_quat_fast,
    occupancy_and_half,
    project,
    push_out,
    ray_exit,
    roll_and_reaim,
    solve_setup,
    spherical,
    target_ndc,
    yaw_apply,
    yaw_unapply,
)
from lenscraft.simulate.instruction_batch import InstructionBatch
from lenscraft.subject.batch import SubjectBatch
from lenscraft.trajectory import SubjectTrack, Trajectory

_MT = V.MOVEMENT_INDEX
#: hand-held shake: rotation amplitude (radians) and position amplitude (fraction of the
#: camera-ROI distance), as a sum of three slow sines
HANDHELD_ROT_RAD = np.radians(0.35)
HANDHELD_POS = 0.004
HANDHELD_HZ = (0.9, 1.7, 2.9)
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


@dataclass
class CameraBatch:
    """B camera trajectories: position (B, T, 3) world metres, rotation (B, T, 4)
    world_from_camera [x, y, z, w], focal_length_mm (B, T), sensor_mm (2,)."""

    position: np.ndarray
    rotation: np.ndarray
    focal_length_mm: np.ndarray
    sensor_mm: np.ndarray
    #: (B,) the speed class each shot was filmed with (index into MOVEMENT_SPEEDS): the
    #: asked one, unless an acceleration limit flattened the profile past it
    speed_filmed: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.position)

    def trajectory(self, i: int, fps: float = 30.0, subject: SubjectTrack | None = None,
                   shot: dict | None = None, engine: str = "simulator") -> Trajectory:
        """Shot ``i`` as a ``Trajectory``."""
        return Trajectory(self.position[i], self.rotation[i], self.focal_length_mm[i], fps,
                          self.sensor_mm, subject, shot, engine)


#: the elevation (rad) a crane up to eye level reaches at least: 3/4 of the eye band
CRANE_EYE_TOP = np.radians(0.75 * M.EYE_BAND_DEG)


def _group(mt, names) -> np.ndarray:
    return np.isin(mt, [_MT[n] for n in names])


def _eased(easing, t):
    """Progress (B, T) of each row's easing over normalized times ``t`` (T,)."""
    p = np.empty((len(easing), len(t)))
    for e in np.unique(easing):
        p[easing == e] = ease(V.EASINGS[int(e)], t)[None, :]
    return p


def _smooth_yaw(yaw, width):
    """Box-filter (twice) unwrapped headings (B, T) over ``width`` frames, edges padded."""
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


#: speed class -> its gentlest easing (least peak acceleration for that profile)
GENTLEST = {"slowToFast": "easeInQuad", "fastToSlow": "easeOutQuad",
            "smoothStartStop": "easeInOutQuad", "constant": "linear"}


def _with_rows(p, rows, values):
    out = p.copy()
    out[rows] = values
    return out


def _lerp(a, b, p):
    """a, b (B, ...) and p (B, T) -> (B, T, ...)."""
    shape = p.shape + (1,) * (a.ndim - 1)
    return a[:, None] + p.reshape(shape) * (b - a)[:, None]


def simulate(instruction: InstructionBatch | Instruction, subjects: SubjectBatch,
             n_frames: int, fps: float, rng: np.random.Generator | None = None) -> CameraBatch:
    """Simulate B shots.

    ``instruction``: an ``InstructionBatch`` of B rows (or one ``Instruction``);
    ``subjects``: a ``SubjectBatch`` with the same B and ``n_frames`` frames; ``fps`` the
    frame rate (acceleration limits and hand-held shake are in seconds); ``rng`` draws the
    hand-held shake (default: seed 0). Deterministic for a given ``rng`` state."""
    if isinstance(instruction, Instruction):
        instruction = InstructionBatch.from_instructions([instruction])
    ins = instruction
    b, t_n = len(ins), int(n_frames)
    if t_n < 2:
        raise InputError(f"frames: a shot needs at least 2 frames, got {n_frames}")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps: must be a positive number, got {fps}")
    if len(subjects) != b or subjects.n_frames != t_n:
        raise InputError(
            f"simulate: {b} instructions and {t_n} frames, but subjects are "
            f"{len(subjects)} x {subjects.n_frames} frames")
    rng = np.random.default_rng(0) if rng is None else rng
    codes = ins.codes
    mt = codes["movement.type"]
    ia, ishot, iview, ifr = (codes[f"initial.{f}"] for f in V.SETUP_FIELDS)
    fa, fshot, fview, ffr = (codes[f"final.{f}"] for f in V.SETUP_FIELDS)

    c = subjects.center  # (B, T, 3)
    yaw = subjects.yaw  # (B, T)
    size = subjects.size  # (B, 3)
    half = size / 2.0
    cy, sy = np.cos(yaw), np.sin(yaw)  # (B, T): world_from_subject is a turn about +Y
    srot = {0: yaw_matrix(yaw[:, 0]), -1: yaw_matrix(yaw[:, -1])}  # (B, 3, 3) at both ends
    clear = M.ground_clearance(size[:, 1])  # (B,)
    margin = BOX_MARGIN * size.max(-1)
    box_half = half + margin[:, None]
    tt = np.linspace(0.0, 1.0, t_n)

    def roi(shot, k):
        fac = SHOT_FACTOR[shot][:, None]
        off = (1.0 - fac) * subjects.abox_offset  # subject frame
        sz = (1.0 - fac) * subjects.abox_size + fac * size
        return c[:, k] + np.einsum("bij,bj->bi", srot[k], off), sz, off

    roi0_c, roi0_s, off0 = roi(ishot, 0)
    roi1_c, roi1_s, off1 = roi(fshot, -1)
    s0 = solve_setup(roi0_c, roi0_s, srot[0], ELEVATION_RAD[ia], yaw[:, 0] + VIEW_AZ[iview],
                     SHOT_OCCUPANCY[ishot], ifr, clear, c[:, 0], half)
    p0, r0, f0 = s0["position"], s0["rotation"], s0["focal"]
    ndc0 = s0["ndc"]

    # --- the end of each movement ---------------------------------------------------
    def carry(point0):
        """A point (B, 3) placed at frame 0 carried to the last frame with the subject's pose."""
        local = np.einsum("bji,bj->bi", srot[0], point0 - c[:, 0])
        return c[:, -1] + np.einsum("bij,bj->bi", srot[-1], local)

    solve_end = _group(mt, ("dollyIn", "dollyOut", "arcLeft", "arcRight", "craneUp", "craneDown"))
    p1 = p0.copy()
    f1 = f0.copy()
    ndc1 = target_ndc(ffr, s0["half"])
    # a pan / truck to an outer column keeps the subject's row (and a tilt / pedestal to an
    # outer row its column): the outer cell has no row (column), so any height beyond the
    # edge is that cell, and re-centring the other axis would add a tilt (pan) that can be
    # larger than the asked move itself
    sideways = _group(mt, ("panLeft", "panRight", "truckLeft", "truckRight"))
    upways = _group(mt, ("tiltUp", "tiltDown", "pedestalUp", "pedestalDown"))
    keep_row = sideways & (np.abs(FR_COL[ffr]) == 2) & (np.abs(ndc0[:, 1]) <= 1.0)
    keep_col = upways & (np.abs(FR_ROW[ffr]) == 2) & (np.abs(ndc0[:, 0]) <= 1.0)
    ndc1[:, 1] = np.where(keep_row, ndc0[:, 1], ndc1[:, 1])
    ndc1[:, 0] = np.where(keep_col, ndc0[:, 0], ndc1[:, 0])
    roll1 = np.radians(ins.dutch_angle_deg) * _group(mt, ("dutchLeft", "dutchRight"))
    if np.any(solve_end):
        e = np.flatnonzero(solve_end)  # only these rows need a solved end (others: the start)
        part = solve_setup(roi1_c[e], roi1_s[e], srot[-1][e], ELEVATION_RAD[fa[e]],
                           yaw[e, -1] + VIEW_AZ[fview[e]], SHOT_OCCUPANCY[fshot[e]], ffr[e], clear[e],
                           c[e, -1], half[e])
        s1 = {"position": p0.copy(), "focal": f0.copy(), "ndc": ndc1.copy()}
        for k in s1:
            s1[k][e] = part[k]
        p1 = np.where(solve_end[:, None], s1["position"], p1)
        f1 = np.where(solve_end, s1["focal"], f1)
        ndc1 = np.where(solve_end[:, None], s1["ndc"], ndc1)
        rho0 = np.linalg.norm(p0 - roi0_c, axis=-1)
        rho1 = np.linalg.norm(s1["position"] - roi1_c, axis=-1)
        # dolly: to the final setup's line of sight, at least DOLLY_MIN_CHANGE nearer
        # (farther) than the start, the lens unchanged
        dolly = _group(mt, ("dollyIn", "dollyOut"))
        into = mt == _MT["dollyIn"]
        d1 = np.where(into, np.minimum(rho1, DOLLY_MIN_CHANGE * rho0), np.maximum(rho1, rho0 / DOLLY_MIN_CHANGE))
        # on the final setup's own line of sight (its angle and view about the final ROI)
        u = (s1["position"] - roi1_c) / rho1[:, None]
        centre_in = inside_box(roi1_c, c[:, -1], box_half, srot[-1])
        t_exit = np.where(centre_in, ray_exit(roi1_c, u, c[:, -1], box_half * 1.001, srot[-1]), 0.0)
        d1 = np.where(into, np.maximum(d1, np.minimum(1.001 * t_exit, rho1)), d1)
        p1 = np.where(dolly[:, None], roi1_c + d1[:, None] * u, p1)
        f1 = np.where(dolly, f0, f1)
        # arcs and cranes keep their distance (static distance); the lens makes up the size
        orbit_end = _group(mt, ("arcLeft", "arcRight", "craneUp", "craneDown"))
        p1 = np.where(orbit_end[:, None], roi1_c + (s1["position"] - roi1_c) * (rho0 / rho1)[:, None], p1)
        # ... but by less than half the angle travelled (in radians), so the orbit stays
        # the dominant motion
        turn = np.abs(ELEVATION_RAD[fa] - ELEVATION_RAD[ia]) + np.abs(np.angle(np.exp(1j * (VIEW_AZ[fview] - VIEW_AZ[iview]))))
        lens = np.clip(np.log(s1["focal"] * rho0 / rho1 / f0), -0.5 * turn, 0.5 * turn)
        f1 = np.where(orbit_end, np.clip(f0 * np.exp(lens), *FOCAL_RANGE_MM), f1)
    zoom = _group(mt, ("zoomIn", "zoomOut"))
    if np.any(zoom):
        # the occupancy with the ROI centred is exactly proportional to the focal length, so
        # the lens change is the ratio of the two ROIs' centred occupancies from the start
        centred = np.zeros_like(ndc0)
        occ_c = []
        for rc, rs, k in ((roi0_c, roi0_s, 0), (roi1_c, roi1_s, -1)):
            rz = compose(p0, rc, centred, f0)
            occ_c.append(occupancy_and_half(project(box_corners_yaw(rc, rs, srot[k]), p0, rz, f0)[0])[0])
        fz = f0 * (SHOT_OCCUPANCY[fshot] / SHOT_OCCUPANCY[ishot]) * occ_c[0] / occ_c[1]
        fz = np.where(mt == _MT["zoomIn"], np.maximum(fz, f0 / DOLLY_MIN_CHANGE), np.minimum(fz, f0 * DOLLY_MIN_CHANGE))
        f1 = np.where(zoom, np.clip(fz, *FOCAL_RANGE_MM), f1)
        rz = compose(p0, roi1_c, ndc1, f1)
        hz = occupancy_and_half(project(box_corners_yaw(roi1_c, roi1_s, srot[-1]), p0, rz, f1)[0])[1]
        ndc1 = np.where(zoom[:, None], target_ndc(ffr, hz), ndc1)
    dz = _group(mt, ("dollyOutZoomIn", "dollyInZoomOut"))
    if np.any(dz):
        u = p0 - roi0_c
        d0 = np.linalg.norm(u, axis=-1)
        u = u / d0[:, None]
        d1 = d0 * ins.dolly_zoom_ratio
        centre_in = inside_box(roi0_c, c[:, 0], box_half, srot[0])
        t_exit = np.where(centre_in, ray_exit(roi0_c, u, c[:, 0], box_half * 1.001, srot[0]), 0.0)
        d1 = np.maximum(d1, 1.001 * t_exit)
        # perspective: closer than ~2 ROI radii no focal length keeps a deep box's size
        radius = 0.5 * np.linalg.norm(roi0_s, axis=-1)
        d1 = np.where(ins.dolly_zoom_ratio < 1, np.minimum(np.maximum(d1, DOLLY_ZOOM_MIN_RADII * radius), 0.85 * d0), d1)
        p1 = np.where(dz[:, None], carry(roi0_c + d1[:, None] * u), p1)
        f1 = np.where(dz, f0 * d1 / d0, f1)
    truck = _group(mt, ("truckLeft", "truckRight"))
    ped = _group(mt, ("pedestalUp", "pedestalDown"))
    if np.any(truck | ped):
        cam = np.einsum("bji,bj->bi", r0, roi0_c - p0)  # ROI centre in camera coords
        depth = -cam[:, 2]
        kx, ky = f0 / (SENSOR[0] / 2), f0 / (SENSOR[1] / 2)
        dx = cam[:, 0] - ndc1[:, 0] * depth / kx
        p1 = np.where(truck[:, None], carry(p0 + dx[:, None] * r0[:, :, 0]), p1)
        up_cam = r0[:, 1, :]  # world +Y in camera coords (row 1 of R = column 1 of R^T)
        den = ndc1[:, 1] * up_cam[:, 2] + ky * up_cam[:, 1]
        den = np.where(np.abs(den) < 1e-6, 1e-6, den)
        dy = np.clip((ky * cam[:, 1] - ndc1[:, 1] * depth) / den, -0.6 * depth, 0.6 * depth)
        p1 = np.where(ped[:, None], carry(p0 + dy[:, None] * np.array([0.0, 1.0, 0.0])), p1)

    # --- positions over the shot ------------------------------------------------------
    follow = _group(mt, ("follow", "track"))
    arc = _group(mt, ("arcLeft", "arcRight", "craneUp", "craneDown"))
    carried = _group(mt, ("dollyIn", "dollyOut", "dollyOutZoomIn", "dollyInZoomOut")) | truck | ped
    aware = ins.interpolation == V.INTERPOLATIONS.index("subjectAware")
    ys = _smooth_yaw(yaw, max(2, int(round(HEADING_SMOOTHING * t_n)))) if np.any(follow) else None
    # ends in the subject's own frame, relative to its centre and to the ROI centres
    to_local = lambda k, v: np.einsum("bji,bj->bi", srot[k], v)
    l0, l1 = to_local(0, p0 - c[:, 0]), to_local(-1, p1 - c[:, -1])
    rel0, rel1 = to_local(0, p0 - roi0_c), to_local(-1, p1 - roi1_c)
    loc_roi0, loc_roi1 = to_local(0, roi0_c - c[:, 0]), to_local(-1, roi1_c - c[:, -1])

    i_line, i_arc, i_ride = np.flatnonzero(carried), np.flatnonzero(arc), np.flatnonzero(follow)
    if len(i_arc):
        rho0, rho1 = np.linalg.norm(rel0[i_arc], axis=-1), np.linalg.norm(rel1[i_arc], axis=-1)
        el0 = np.arcsin(np.clip(rel0[i_arc, 1] / rho0, -1, 1))
        el1 = np.arcsin(np.clip(rel1[i_arc, 1] / rho1, -1, 1))
        az0 = np.arctan2(rel0[i_arc, 0], rel0[i_arc, 2])
        az1 = np.arctan2(rel1[i_arc, 0], rel1[i_arc, 2])
        m_arc = mt[i_arc]
        # a crane up from a ground-limited low angle to eye level would rise a degree or two
        # (low is as low as the ground allows): it rises to CRANE_EYE_TOP instead, still eye
        # level, so that the crane is a visible move
        to_eye = (m_arc == _MT["craneUp"]) & (fa[i_arc] == V.CAMERA_ANGLES.index("eye"))
        el1 = np.where(to_eye, np.maximum(el1, CRANE_EYE_TOP), el1)
        daz = np.angle(np.exp(1j * (az1 - az0)))  # cranes: the short way (~0)
        daz = np.where(m_arc == _MT["arcLeft"], -np.mod(az0 - az1, 2 * np.pi), daz)
        daz = np.where(m_arc == _MT["arcRight"], np.mod(az1 - az0, 2 * np.pi), daz)
    i_ride_all = i_ride
    if len(i_ride):
        turn = ys[i_ride] - ys[i_ride, :1]
        ride_cs = (np.cos(turn), np.sin(turn))

    def positions(p, only=None):
        """Camera positions (B, T, 3) for progress ``p`` (B, T), each mode on its own rows
        (``only``: compute just these rows; the others hold the start position)."""
        pos = np.broadcast_to(p0[:, None], (b, t_n, 3)).copy()  # fixed point
        if only is not None:
            want = np.zeros(b, bool)
            want[only] = True
            return _positions(p, pos, i_line[want[i_line]], i_arc_sel(want), i_ride[want[i_ride]])
        return _positions(p, pos, i_line, np.arange(len(i_arc)), i_ride)

    def i_arc_sel(want):
        return np.flatnonzero(want[i_arc])

    def _positions(p, pos, i_line, k_arc, i_ride):
        if len(i_line):
            q = p[i_line]
            line = _lerp(l0[i_line], l1[i_line], q)
            bulge_dir = (loc_roi0 - l0 + loc_roi1 - l1)[i_line]  # d0 + d1 (docs/simulator.md)
            w = (ins.alpha * aware)[i_line, None] * q * (1 - q)
            line = line - w[..., None] * bulge_dir[:, None]
            pos[i_line] = c[i_line] + yaw_apply(cy[i_line], sy[i_line], line)
        if len(k_arc):
            rows = i_arc[k_arc]
            q = p[rows]
            r0_, r1_ = rho0[k_arc, None], rho1[k_arc, None]
            rho = r0_ * (r1_ / r0_) ** q  # equal ends: static distance
            el = el0[k_arc, None] + q * (el1 - el0)[k_arc, None]
            az = az0[k_arc, None] + q * daz[k_arc, None]
            local = rho[..., None] * spherical(el, az)
            pos[rows] = roi_c(p, rows) + yaw_apply(cy[rows], sy[rows], local)
        if len(i_ride):
            k = np.searchsorted(i_ride_all, i_ride)
            pos[i_ride] = c[i_ride] + yaw_apply(ride_cs[0][k], ride_cs[1][k], (p0 - c[:, 0])[i_ride, None])
        return pos

    def roi_c(p, rows=slice(None)):
        off = _lerp(off0[rows], off1[rows], p[rows])
        return c[rows] + yaw_apply(cy[rows], sy[rows], off)

    p = _eased(ins.easing, tt)
    pos = positions(p)
    speed_filmed = codes["movement.speed"].copy()
    # maximum acceleration: blend the progress towards linear until the path's peak
    # acceleration (relative to the subject's own translation) fits the limit
    limited = np.flatnonzero(np.isfinite(ins.max_acceleration) & ~(mt == _MT["static"]))
    if len(limited) and t_n >= 3:
        cap = ins.max_acceleration[limited] * size[limited, 1]
        # first towards the gentlest profile of the same speed class (so a slow-to-fast move
        # stays slow-to-fast), then, if even that is too sharp, towards constant speed
        speed = codes["movement.speed"][limited]
        gentle = _eased(np.array([V.EASINGS.index(GENTLEST[V.MOVEMENT_SPEEDS[k]]) for k in speed]), tt)

        def peak_of(pp):
            pos_l = positions(_with_rows(p, limited, pp), limited)[limited]
            rel = yaw_unapply(cy[limited], sy[limited], pos_l - c[limited])
            acc = np.linalg.norm(rel[:, 2:] - 2 * rel[:, 1:-1] + rel[:, :-2], axis=-1) * fps**2
            return acc.max(axis=1)

        mine, soft = p[limited], gentle
        peak, peak_soft = peak_of(mine), peak_of(soft)
        lam = np.clip((peak - cap) / np.maximum(peak - peak_soft, 1e-12), 0.0, 1.0)
        lam = np.where(peak > cap, lam, 0.0)
        q = (1 - lam[:, None]) * mine + lam[:, None] * soft
        for _ in range(2):  # the blend's peak is below the blend of the peaks: refine
            peak_q = peak_of(q)
            mu = np.where(peak_q > cap, 1.0 - cap / np.maximum(peak_q, 1e-12), 0.0)
            q = (1 - mu[:, None]) * q + mu[:, None] * tt[None, :]
        p[limited] = q
        pos = positions(p)
        # the profile actually filmed, by the speed words' own definition (meaning.speed_class)
        filmed = M.speed_class(q)
        speed_filmed[limited] = np.where(filmed >= 0, filmed, speed_filmed[limited])
    # ground clearance and the subject's box, every frame
    pos[..., 1] = np.maximum(pos[..., 1], clear[:, None])
    pos = push_out(pos, c, np.broadcast_to(box_half[:, None], (b, t_n, 3)) * 1.0001, (cy, sy))

    # --- orientation and focal length -------------------------------------------------
    target = roi_c(p)
    ndc = _lerp(ndc0, ndc1, p)
    focal = f0[:, None] * (f1 / f0)[:, None] ** p
    roll = roll1[:, None] * p
    fixed = _group(mt, ("static", "truckLeft", "truckRight", "pedestalUp", "pedestalDown"))
    rot = np.empty((b, t_n, 3, 3))
    aim = np.flatnonzero(~fixed)
    rot[aim] = compose(pos[aim], target[aim], ndc[aim], focal[aim])
    # a camera on a fixed point that cannot keep its horizon level in some frame (looking
    # steeply down at an off-centre subject, docs/simulator.md) keeps its start orientation
    # and only swings to hold the framing; dutch rolls turn about the view axis
    unlevel = np.any(np.abs(rot[:, :, 1, 0]) > 1e-3, axis=1) & ins.static_location & ~fixed
    # ... and so does one looking steeply down (or up) at a moving subject: there a level horizon
    # means swinging about the vertical as fast as the subject's bearing turns under it (a
    # gimbal swing); the smallest turn from the start keeps the up vector continuous
    steep = (np.any(np.abs(rot[:, :, 1, 2]) > STEEP_VIEW_SIN, axis=1) & ins.static_location
             & ~fixed & subjects.moving)
    unlevel = unlevel | steep
    rolled = np.flatnonzero(unlevel | (roll1 != 0.0))
    if len(rolled):
        ref = np.where(unlevel[rolled, None, None, None], rot[rolled, :1], rot[rolled])
        rot[rolled] = roll_and_reaim(ref, pos[rolled], target[rolled], ndc[rolled],
                                     focal[rolled], roll[rolled])
    if np.any(dz):
        roi_s = _lerp(roi0_s, roi0_s, p)
        sub = np.flatnonzero(dz)
        local = 0.5 * roi_s[sub][..., None, :] * BOX_CORNER_SIGNS  # (b, T, 8, 3)
        corners = target[sub][..., None, :] + yaw_apply(cy[sub][..., None], sy[sub][..., None], local)
        fz = focal[sub]
        want = SHOT_OCCUPANCY[ishot[sub]][:, None]
        args = (pos[sub], target[sub], ndc[sub])

        def size_error(fz):
            rz = compose(*args, fz, roll[sub])
            occ = occupancy_and_half(project(corners, pos[sub], rz, fz)[0])[0]
            return np.log(occ / want)

        # the size seen by a camera looking straight at the ROI centre is exactly
        # proportional to the focal length: hold it (one step, no search) ...
        f_sub = f0[sub, None]
        straight = compose(pos[sub], target[sub], np.zeros_like(ndc[sub]), f_sub)
        occ_c = occupancy_and_half(project(corners, pos[sub], straight, np.broadcast_to(f_sub, pos[sub].shape[:2]))[0])[0]
        fz = np.clip(f_sub * occ_c[:, :1] / occ_c, *FOCAL_RANGE_MM)
        # ... then correct for the off-axis framing with damped steps, keeping the best
        best, best_err = fz, np.abs(size_error(fz))
        for _ in range(3):
            fz = np.clip(fz * np.exp(-0.7 * size_error(fz)), *FOCAL_RANGE_MM)
            err = np.abs(size_error(fz))
            better = err < best_err
            best, best_err = np.where(better, fz, best), np.where(better, err, best_err)
        fz = best
        focal[sub] = fz
        rot[sub] = compose(pos[sub], target[sub], ndc[sub], fz, roll[sub])
    # a truck or pedestal keeps its orientation relative to the subject (fixed for a static one)
    hold = np.flatnonzero(fixed)
    d_yaw = np.where((mt[hold] == _MT["static"])[:, None], 0.0, yaw[hold] - yaw[hold, :1])
    cols = np.swapaxes(r0[hold], -1, -2)[:, None]  # (b, 1, 3 columns, 3)
    rot[hold] = np.swapaxes(yaw_apply(np.cos(d_yaw)[..., None], np.sin(d_yaw)[..., None], cols), -1, -2)
    focal = np.where(fixed[:, None], f0[:, None], focal)
    keep = fixed & ins.all_frames_visibility
    if np.any(keep):
        sub = np.flatnonzero(keep)
        seen, _ = project(target[sub][:, :, None], pos[sub], rot[sub], focal[sub])
        seen = seen[:, :, 0]
        clipped = np.clip(seen, -VISIBLE_NDC, VISIBLE_NDC)
        off = np.any(np.abs(seen - clipped) > 1e-9, axis=-1)
        if np.any(off):
            fix = compose(pos[sub], target[sub], clipped, focal[sub])
            rot[sub] = np.where(off[..., None, None], fix, rot[sub])
    shaky = (ins.easing == V.EASINGS.index("handHeld")) & (mt != _MT["static"])
    if np.any(shaky):
        sub = np.flatnonzero(shaky)
        secs = np.arange(t_n) / fps
        phase = rng.uniform(0, 2 * np.pi, (len(sub), 5, len(HANDHELD_HZ)))
        waves = np.sin(2 * np.pi * np.array(HANDHELD_HZ) * secs[:, None, None] + phase[:, None]).mean(-1)
        dist = np.linalg.norm(pos[sub] - target[sub], axis=-1)
        jit = rot_y(HANDHELD_ROT_RAD * waves[..., 0]) @ rot_x(HANDHELD_ROT_RAD * waves[..., 1])
        rot[sub] = rot[sub] @ jit
        # a hand-held camera with a static location only shakes in its orientation
        free = ~ins.static_location[sub]
        pos[sub] = pos[sub] + (HANDHELD_POS * free[:, None] * dist)[..., None] * waves[..., 2:5]
        pos[sub, :, 1] = np.maximum(pos[sub, :, 1], clear[sub, None])
    quat = matrix_to_quat_fast(rot)
    return CameraBatch(pos, quat, focal, SENSOR.copy(), speed_filmed)
