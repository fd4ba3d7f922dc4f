"""Shots of several segments: compound moves, pace, amount, duration, cuts and style
(shot language v2, DESIGN.md §6), batched.

A ``SequenceBatch`` is a table of segment rows (all segments of all shots, arrays of the
same length n) plus one row per shot. Filming it takes two passes over the segment index
k (a Python loop over at most 64 segment positions, vectorized over shots; nothing loops
over shots or frames):

1. ``resolve``: against each subject frozen at its start pose, every open amount is fixed
   (from the segment's ``final`` setup, its duration x pace, or the default word) and every
   open duration (the largest amount / pace over the segment's axes), segment after
   segment, each starting where the previous one ends. A top-level frame count or
   duration then scales the durations (the amounts stay).
2. ``render``: with the real subject track, each segment is planned by ``moves.plan``
   from its start state and carried with a moving subject (translation and heading; a
   move made only of turns and zoom, or a hold, stays at its fixed point and pans to keep
   the subject where the plan had it). Position, aim and lens are continuous at a boundary;
   a cut solves its own setup (``framing.solve_setup``) at its first frame.

Then the ground and the subject's box are kept clear, and the style layer (``style.py``)
adds its seeded noise. Frame i (time i / fps) belongs to the segment whose span holds it.

Shapes: n segment rows, B shots, T frames, A axes (``moves.AXES``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import gaussian_filter1d

from lenscraft.errors import InputError
from lenscraft.geometry.rotations import yaw_matrix
from lenscraft.geometry.transforms import push_out_radial, ray_enter
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate import moves
from lenscraft.simulate.framing import (
    BOX_MARGIN,
    ELEVATION_RAD,
    SENSOR,
    SHOT_FACTOR,
    SHOT_OCCUPANCY,
    VIEW_AZ,
    box_corners_yaw,
    matrix_to_quat_fast,
    occupancy_and_half,
    project,
    solve_setup,
)
from lenscraft.simulate.style import add_style
from lenscraft.subject.batch import SubjectBatch

AX = moves.AX
N_AX = len(moves.AXES)
MT = V.MOVEMENT_INDEX
EASE = {e: i for i, e in enumerate(V.EASINGS)}
#: requested amount kinds: none (from the duration x pace), a fraction of the camera-pivot
#: distance, an absolute amount in the axis's unit, or fixed by the segment's final setup
KIND_NONE, KIND_RATIO, KIND_ABS, KIND_FINAL = 0, 1, 2, 3
#: setup fields, in the order of the per-row code arrays
SETUP = tuple(V.SETUP_FIELDS)
#: a dolly in stops at this fraction of the distance to the pivot, at the most
DOLLY_IN_MAX = 0.85
#: cranes and tilts stop this short of straight up or down
MAX_ELEVATION = np.radians(85.0)
#: a camera moved more than this share of the subject's length by its box was shoved
SHOVE_MIN = 0.01
#: the heading that carries follow / track is smoothed over this many seconds
RIDE_SMOOTH_S = 0.3


@dataclass
class SequenceBatch:
    """Segment rows of B shots. Per row (n,): ``shot`` index, ``k`` its place in the shot,
    ``sign`` (n, A) the axes it drives (+1 / -1, 0 = not driven), ``kind`` / ``value``
    (n, A) the requested amounts (``KIND_*``; value in metres, radians or log focal ratio
    for KIND_ABS, a fraction for KIND_RATIO), ``final`` (n, 4) setup codes the segment ends
    on (-1 = open), ``duration`` (n,) seconds (NaN = open), ``pace`` (n,) factor, ``easing``
    (n,) code, ``cut`` (n,), ``cut_setup`` (n, 4) codes of a cut's new setup (-1 =
    inherited), ``dolly_zoom`` (n,), ``ride`` (n,), ``style`` (n,) code (-1 = the shot's).
    Per shot (B,): ``initial`` (B, 4) resolved setup codes, ``style`` (B,) code, ``total_s``
    (B,) a fixed total duration (NaN = the segments' own)."""

    shot: np.ndarray
    k: np.ndarray
    sign: np.ndarray
    kind: np.ndarray
    value: np.ndarray
    final: np.ndarray
    duration: np.ndarray
    pace: np.ndarray
    easing: np.ndarray
    cut: np.ndarray
    cut_setup: np.ndarray
    dolly_zoom: np.ndarray
    ride: np.ndarray
    seg_style: np.ndarray
    initial: np.ndarray
    style: np.ndarray
    total_s: np.ndarray
    names: list = field(default_factory=list)  # per row, the movement names (for captions)

    @property
    def n_shots(self) -> int:
        return len(self.initial)

    def rows_of(self, k: int) -> np.ndarray:
        return np.flatnonzero(self.k == k)


@dataclass
class Filmed:
    """What ``film`` returns: the cameras (B, T) padded to the longest shot, each shot's
    frame count, the per-row frame spans and resolved amounts / durations."""

    position: np.ndarray  # (B, T, 3)
    rotation: np.ndarray  # (B, T, 4) world_from_camera [x, y, z, w]
    focal_length_mm: np.ndarray  # (B, T)
    n_frames: np.ndarray  # (B,)
    first: np.ndarray  # (n,) first frame of each segment row
    last: np.ndarray  # (n,)
    amount: np.ndarray  # (n, A) signed, axis units, as filmed
    duration: np.ndarray  # (n,) seconds
    valid: np.ndarray  # (B,) False where a request cannot be filmed (reason in ``reason``)
    reason: list = field(default_factory=list)  # (B,) '' or why
    #: (B,) the first frame at which a moving subject ran into the camera and shoved it out
    #: of its box (-1: never): the path no longer does what its segments say
    shoved: np.ndarray | None = None


# --- the subject's ROI and the camera state ---------------------------------------------------


def _roi(shot_code, size, abox_off, abox_size):
    """ROI centre offset (subject frame) and size (n, 3) of shot sizes ``shot_code`` (n,)."""
    fac = SHOT_FACTOR[shot_code][:, None]
    return (1.0 - fac) * abox_off, (1.0 - fac) * abox_size + fac * size


def _pose_at(subjects: SubjectBatch, shot, t, fps):
    """The subject's centre (n, 3) and yaw (n,) of shots ``shot`` (n,) at times ``t`` (n,)
    seconds, linear between frames (clamped to the track)."""
    x = np.clip(np.asarray(t, float) * fps, 0.0, subjects.n_frames - 1.0)
    i0 = np.minimum(np.floor(x).astype(int), subjects.n_frames - 2) if subjects.n_frames > 1 else np.zeros_like(x, int)
    w = (x - i0)[:, None]
    c = subjects.center[shot, i0] * (1 - w) + subjects.center[shot, np.minimum(i0 + 1, subjects.n_frames - 1)] * w
    yu = subjects.yaw  # unwrapped by ``_unwrapped``
    yaw = yu[shot, i0] * (1 - w[:, 0]) + yu[shot, np.minimum(i0 + 1, subjects.n_frames - 1)] * w[:, 0]
    return c, yaw


def _moving(subjects: SubjectBatch) -> np.ndarray:
    """``subjects.moving`` (B,), computed once per batch (it scans every frame)."""
    cached = getattr(subjects, "_moving_cache", None)
    if cached is None:
        cached = np.asarray(subjects.moving)
        subjects._moving_cache = cached
    return cached


def _unwrapped(subjects: SubjectBatch) -> SubjectBatch:
    """The same subjects with headings unwrapped over time (so they interpolate)."""
    return SubjectBatch(subjects.center, subjects.size, np.unwrap(subjects.yaw, axis=1),
                        subjects.abox_offset, subjects.abox_size, subjects.class_index,
                        subjects.motion_index, subjects.class_names)


def _solve(codes, subjects: SubjectBatch, shot, c, yaw):
    """Camera setups (position, rotation, focal) of setup ``codes`` (n, 4) around subjects of
    rows ``shot`` standing at ``c`` (n, 3) with heading ``yaw`` (n,)."""
    ia, ishot, iview, ifr = codes.T
    size = subjects.size[shot]
    off, rsz = _roi(ishot, size, subjects.abox_offset[shot], subjects.abox_size[shot])
    srot = yaw_matrix(yaw)
    roi_c = c + np.einsum("bij,bj->bi", srot, off)
    s = solve_setup(roi_c, rsz, srot, ELEVATION_RAD[ia], yaw + VIEW_AZ[iview], SHOT_OCCUPANCY[ishot],
                    ifr, M.ground_clearance(size[:, 1]), c, size / 2.0)
    return s["position"], s["rotation"], s["focal"], off, rsz


@dataclass
class _State:
    """The camera at a segment boundary, per shot (B, ...), and the ROI it films."""

    p: np.ndarray  # (B, 3)
    r: np.ndarray  # (B, 3, 3)
    f: np.ndarray  # (B,)
    off: np.ndarray  # (B, 3) pivot offset in the subject frame
    roi_size: np.ndarray  # (B, 3)
    setup: np.ndarray  # (B, 4) codes of the setup this shot (or cut) started from


# --- pass 1: amounts and durations -------------------------------------------------------------


def _final_amount(seq, rows, st, shot, subjects, c, yaw):
    """Signed amounts (m, A) fixed by each row's final setup (NaN where the final says
    nothing about that axis), from the start state ``st`` (rows' shots)."""
    out = np.full((len(rows), N_AX), np.nan)
    fin = seq.final[rows]
    want = seq.kind[rows] == KIND_FINAL
    if not want.any():
        return out
    p, r, f = st.p[shot], st.r[shot], st.f[shot]
    srot = yaw_matrix(yaw)
    pivot = c + np.einsum("bij,bj->bi", srot, st.off[shot])
    rel = np.einsum("bij,bj->bi", srot.transpose(0, 2, 1), p - pivot)  # camera in subject frame
    dist = np.linalg.norm(rel, axis=-1)
    # shot size: the occupancy of the final size's ROI from here -> distance or focal ratio
    fs = np.where(fin[:, 1] >= 0, fin[:, 1], 0)
    off_f, size_f = _roi(fs, subjects.size[shot], subjects.abox_offset[shot], subjects.abox_size[shot])
    roi_f = c + np.einsum("bij,bj->bi", srot, off_f)
    occ = occupancy_and_half(project(box_corners_yaw(roi_f, size_f, srot), p, r, f)[0])[0]
    occ = np.where(np.isfinite(occ) & (occ > 0), occ, 1.0)
    d_f = np.linalg.norm(p - roi_f, axis=-1)
    out[:, AX["forward"]] = d_f - d_f * occ / SHOT_OCCUPANCY[fs]
    out[:, AX["focal"]] = np.log(SHOT_OCCUPANCY[fs] / occ)
    # view: azimuth round the subject (arcRight = + = azimuth grows)
    az_now = np.arctan2(rel[:, 0], rel[:, 2])
    az_to = VIEW_AZ[np.where(fin[:, 2] >= 0, fin[:, 2], 0)]
    s_az = seq.sign[rows, AX["azimuth"]]
    out[:, AX["azimuth"]] = np.where(s_az >= 0, np.mod(az_to - az_now, 2 * np.pi),
                                     -np.mod(az_now - az_to, 2 * np.pi))
    # angle: elevation seen from the pivot
    el_now = np.arcsin(np.clip(rel[:, 1] / np.maximum(dist, 1e-12), -1, 1))
    out[:, AX["elevation"]] = ELEVATION_RAD[np.where(fin[:, 0] >= 0, fin[:, 0], 1)] - el_now
    # framing: where the pivot sits in frame now and where the final cell puts it
    cam = np.einsum("bji,bj->bi", r, pivot - p)  # pivot in camera coords
    depth = np.maximum(-cam[:, 2], 1e-9)
    tx, ty = SENSOR[0] / (2 * f), SENSOR[1] / (2 * f)
    fr = np.where(fin[:, 3] >= 0, fin[:, 3], V.SUBJECT_FRAMINGS.index("center"))
    ndc = np.stack([M.framing_target_ndc(V.SUBJECT_FRAMINGS[i], (0.2, 0.2)) for i in range(len(V.SUBJECT_FRAMINGS))])[fr]
    out[:, AX["yaw"]] = np.arctan(ndc[:, 0] * tx) - np.arctan2(cam[:, 0], depth)
    out[:, AX["pitch"]] = np.arctan2(cam[:, 1], depth) - np.arctan(ndc[:, 1] * ty)
    out[:, AX["lateral"]] = cam[:, 0] - depth * ndc[:, 0] * tx
    out[:, AX["vertical"]] = cam[:, 1] - depth * ndc[:, 1] * ty
    return np.where(want, out, np.nan)


def _pace_speed(seq, rows, size):
    """Mean speed (m, A) of each axis at each row's pace: m/s, rad/s, log focal ratio/s."""
    normal = np.array([M.NORMAL_PACE.get(a, np.nan) for a in moves.AXES])
    unit = np.array([V.AXIS_UNIT[a] for a in moves.AXES])
    v = normal[None] * seq.pace[rows, None]
    v = np.where(unit == "angle", np.radians(v), v)
    return np.where(unit == "distance", v * M.subject_length(size)[:, None], v)


def _amounts(seq, rows, st, shot, subjects, c, yaw):
    """Signed amounts (m, A) in axis units and durations (m,) of segment rows ``rows``,
    plus a per-row reason ('' = fine) for requests that cannot be filmed."""
    sign = seq.sign[rows].astype(float)
    kind, value = seq.kind[rows], seq.value[rows]
    size = subjects.size[shot]
    srot = yaw_matrix(yaw)
    pivot = c + np.einsum("bij,bj->bi", srot, st.off[shot])
    dist = np.linalg.norm(st.p[shot] - pivot, axis=-1)
    mag = np.where(kind == KIND_RATIO, value * dist[:, None], value)
    amt = sign * np.abs(mag)
    fin = _final_amount(seq, rows, st, shot, subjects, c, yaw)
    amt = np.where(kind == KIND_FINAL, fin, amt)
    reason = np.where(np.any((kind == KIND_FINAL) & (sign * amt <= 1e-9), -1), "final", "")
    amt = np.where(kind == KIND_FINAL, sign * np.abs(amt), amt)
    speed = _pace_speed(seq, rows, size)
    timed = (kind != KIND_NONE) & (sign != 0) & np.isfinite(speed)
    need = np.where(timed, np.abs(amt) / speed, 0.0).max(-1)
    ride_only = seq.ride[rows] & ~timed.any(-1)
    default = np.where(ride_only, M.RIDE_S, M.HOLD_S)
    dur = np.where(np.isfinite(seq.duration[rows]), seq.duration[rows], np.where(need > 0, need, default))
    amt = np.where(kind == KIND_NONE, sign * speed * dur[:, None], amt)
    amt = np.where(sign == 0, 0.0, amt)
    return _clamp(amt, st, shot, subjects, pivot, dist, c, yaw), dur, reason


def _clamp(amt, st, shot, subjects, pivot, dist, c, yaw):
    """Keep planned moves physical: a dolly in stops short of the pivot and at the subject's
    box (with its margin) where its line enters it, a pedestal or crane above the ground
    clearance, a crane short of straight overhead and of a view straight down or up, a
    tilt (with the crane's own pitch) short of vertical."""
    amt = amt.copy()
    clear = M.ground_clearance(subjects.size[shot, 1])
    p = st.p[shot]
    size = subjects.size[shot]
    half = size / 2.0 + (BOX_MARGIN * size.max(-1))[:, None]
    towards = (pivot - p) / np.maximum(dist, 1e-12)[:, None]
    enter = ray_enter(p, towards, c, half, (np.cos(yaw), np.sin(yaw)))
    amt[:, AX["forward"]] = np.minimum(amt[:, AX["forward"]], np.minimum(DOLLY_IN_MAX * dist, enter))
    amt[:, AX["vertical"]] = np.maximum(amt[:, AX["vertical"]], clear - p[:, 1])
    el_now = np.arcsin(np.clip((p[:, 1] - pivot[:, 1]) / np.maximum(dist, 1e-12), -1, 1))
    el_low = np.arcsin(np.clip((clear - pivot[:, 1]) / np.maximum(dist, 1e-12), -1, 1))
    look = st.r[shot][:, :, 2]  # camera +Z (points back): pitch of the view = asin(-z_y)
    pitch_now = np.arcsin(np.clip(-look[:, 1], -1, 1))
    # the crane pitches the view down by the angle it climbs: it stops where the camera
    # stands overhead or the view points straight down, whichever comes first (a view
    # already tilted down by an earlier beat turns over sooner), and likewise going down
    amt[:, AX["elevation"]] = np.clip(
        amt[:, AX["elevation"]], np.minimum(np.maximum(el_low - el_now, pitch_now - MAX_ELEVATION), 0.0),
        np.maximum(np.minimum(MAX_ELEVATION - el_now, pitch_now + MAX_ELEVATION), 0.0))
    # the tilt adds its own pitch, and together they stop short of vertical (past it the
    # view turns over)
    pitch_base = pitch_now - amt[:, AX["elevation"]]
    amt[:, AX["pitch"]] = np.clip(amt[:, AX["pitch"]], np.minimum(-MAX_ELEVATION - pitch_base, 0.0),
                                  np.maximum(MAX_ELEVATION - pitch_base, 0.0))
    return amt


# --- one segment's frames ------------------------------------------------------------------------


def _progress(easing, u):
    """Eased progress (m, T) of easings (m,) at normalized times u (m, T) in [0, 1]."""
    from lenscraft.geometry.easing import ease

    out = np.empty_like(u)
    for e in np.unique(easing):
        rows = easing == e
        out[rows] = ease(V.EASINGS[int(e)], u[rows].ravel()).reshape(u[rows].shape)
    return out


def _segment(seq, rows, st, shot, amt, t0, t1, times, subjects, fps, frames=None):
    """Poses (m, T', ...) of segment rows at ``times`` (m, T') seconds in [t0, t1]
    (``frames`` (m, T'): the same as frame indices, when they are frames)."""
    u = np.clip((times - t0[:, None]) / np.maximum(t1 - t0, 1e-12)[:, None], 0.0, 1.0)
    prog = _progress(seq.easing[rows], u)
    c0, yaw0 = _pose_at(subjects, shot, t0, fps)
    srot0 = yaw_matrix(yaw0)
    pivot0 = c0 + np.einsum("bij,bj->bi", srot0, st.off[shot])
    pos, rot, focal = moves.plan(st.p[shot], st.r[shot], st.f[shot], pivot0, amt, prog,
                                 seq.dolly_zoom[rows])
    m, tn = times.shape
    if frames is not None:  # on the frames themselves: no interpolation
        c_t, yaw_t = subjects.center[shot[:, None], frames], subjects.yaw[shot[:, None], frames]
    else:
        c_t, yaw_t = _pose_at(subjects, np.repeat(shot, tn), times.ravel(), fps)
        c_t, yaw_t = c_t.reshape(m, tn, 3), yaw_t.reshape(m, tn)
    ride = seq.ride[rows]
    # a travel the clamps left under TRAVEL_MIN of its normal pace (a pedestal down already
    # at the ground) is no travel: the camera is not carried with a moving subject but
    # pans after it, as for a hold
    normal = _pace_speed(seq, rows, subjects.size[shot]) / seq.pace[rows, None]
    with np.errstate(invalid="ignore"):
        moved = np.abs(amt) >= TRAVEL_MIN * normal * np.maximum(t1 - t0, 1e-12)[:, None]
    travels = np.any((seq.sign[rows][:, _TRAVEL] != 0) & moved[:, _TRAVEL], -1) | ride
    # carried: the plan rides with the subject, its translation and its heading smoothed
    # over the whole track (a camera carried with a weaving subject does not mirror every
    # swing; one smoothed track keeps the heading continuous across segment boundaries)
    i = np.flatnonzero(travels)
    if len(i):
        heading = _heading(subjects, shot[i], fps)
        h_t = _interp_rows(heading, times[i] * fps)
        h0 = _interp_rows(heading, t0[i, None] * fps)
        d_yaw = h_t - h0
        pos[i] = c_t[i] + moves.turn_world_y_vec(pos[i] - c0[i, None], d_yaw)
        rot[i] = moves.turn_world_y(rot[i], d_yaw, inplace=True)
    # fixed point (turns, zooms and holds): keep the position, pan so that a moving pivot
    # stays where the plan had it — an operator holding a walking subject in frame
    j = np.flatnonzero(~travels & _moving(subjects)[shot])
    if len(j):
        pivot_t = c_t[j] + moves.turn_world_y_vec(
            np.broadcast_to(st.off[shot[j], None], (len(j), tn, 3)), yaw_t[j])
        rot[j] = moves.turn_world_y(rot[j], _bearing_change(pos[j], pivot0[j], pivot_t), inplace=True)
    return pos, rot, focal


#: a travel slower than this many normal paces (after the clamps) does not carry the camera
#: with a moving subject (the round trip leaves it out of the truth)
TRAVEL_MIN = 0.1
#: axes whose moves travel (and so ride with a moving subject)
_TRAVEL = [AX[a] for a in moves.TRANSLATION_AXES + moves.ORBIT_AXES]


def _bearing_change(pos, pivot0, pivot_t):
    """Change (m, T) of the bearing about world Y from ``pos`` (m, T, 3) to the pivot, from
    ``pivot0`` (m, 3) to ``pivot_t`` (m, T, 3): a fixed camera's pan that keeps a walking
    subject in place (a pan does not tilt: the elevation change is left)."""
    a = pivot0[:, None] - pos
    b = pivot_t - pos
    ang = np.arctan2(b[..., 0], b[..., 2]) - np.arctan2(a[..., 0], a[..., 2])
    return (ang + np.pi) % (2 * np.pi) - np.pi


def _heading(subjects: SubjectBatch, shot, fps):
    """The subjects' headings (n, T) of shots ``shot``: their unwrapped yaw smoothed over
    ``RIDE_SMOOTH_S`` (a Gaussian with that long a box's spread, width / sqrt(12))."""
    yaw = subjects.yaw[shot]
    sigma = RIDE_SMOOTH_S * fps / np.sqrt(12.0)
    return gaussian_filter1d(yaw, sigma, axis=1, mode="nearest") if sigma > 0.2 else yaw


def _interp_rows(track, x):
    """Rows of ``track`` (n, T) at fractional frame indices ``x`` (n, K), linear, clamped."""
    t_n = track.shape[1]
    x = np.clip(x, 0.0, t_n - 1.0)
    i0 = np.minimum(np.floor(x).astype(int), max(t_n - 2, 0))
    w = x - i0
    r = np.arange(len(track))[:, None]
    return track[r, i0] * (1 - w) + track[r, np.minimum(i0 + 1, t_n - 1)] * w


# --- the two passes --------------------------------------------------------------------------


def _start_state(seq, subjects, fps, t_start):
    """The state at each shot's first frame: its initial setup solved at time ``t_start``."""
    b = seq.n_shots
    shot = np.arange(b)
    c, yaw = _pose_at(subjects, shot, np.full(b, t_start), fps)
    p, r, f, off, rsz = _solve(seq.initial, subjects, shot, c, yaw)
    return _State(p, r, f, off, rsz, seq.initial.copy())


def _apply_cut(seq, rows, st, subjects, t0, fps):
    """Cut rows start a new setup: their own fields, the others inherited from the setup
    the previous shot started from."""
    cuts = rows[seq.cut[rows]]
    if not len(cuts):
        return
    shot = seq.shot[cuts]
    codes = np.where(seq.cut_setup[cuts] >= 0, seq.cut_setup[cuts], st.setup[shot])
    c, yaw = _pose_at(subjects, shot, t0[seq.cut[rows]], fps)
    p, r, f, off, rsz = _solve(codes, subjects, shot, c, yaw)
    st.p[shot], st.r[shot], st.f[shot], st.off[shot], st.roi_size[shot] = p, r, f, off, rsz
    st.setup[shot] = codes


def _end(seq, rows, st, shot, amt, t0, t1, subjects, fps):
    """Advance the state of rows' shots to the end of their segment (time t1)."""
    pos, rot, focal = _segment(seq, rows, st, shot, amt, t0, t1, t1[:, None], subjects, fps)
    st.p[shot], st.r[shot], st.f[shot] = pos[:, 0], rot[:, 0], focal[:, 0]


def resolve(seq: SequenceBatch, subjects: SubjectBatch, fps: float, *, start_out: list | None = None):
    """Pass 1: amounts (n, A) and durations (n,) of every row, and a reason per shot ('' =
    can be filmed), against each subject frozen at its first frame (``start_out``, a list,
    receives the shots' start states for ``render``)."""
    still = SubjectBatch(np.repeat(subjects.center[:, :1], 2, 1), subjects.size,
                         np.repeat(subjects.yaw[:, :1], 2, 1), subjects.abox_offset,
                         subjects.abox_size, subjects.class_index, subjects.motion_index)
    n = len(seq.k)
    amount, duration = np.zeros((n, N_AX)), np.zeros(n)
    reason = np.full(seq.n_shots, "", dtype=object)
    st = _start_state(seq, still, fps, 0.0)
    if start_out is not None:
        start_out.append(_State(*(np.copy(getattr(st, f)) for f in ("p", "r", "f", "off", "roi_size", "setup"))))
    zero = lambda m: np.zeros(m)  # noqa: E731  (the frozen subject: any time is frame 0)
    for k in range(int(seq.k.max()) + 1 if n else 0):
        rows = seq.rows_of(k)
        shot = seq.shot[rows]
        _apply_cut(seq, rows, st, still, zero(len(rows)), fps)
        c, yaw = still.center[shot, 0], still.yaw[shot, 0]
        amt, dur, why = _amounts(seq, rows, st, shot, still, c, yaw)
        amount[rows], duration[rows] = amt, dur
        bad = why != ""
        reason[shot[bad]] = [f"segments[{k}]: its movement cannot reach the final setup it names "
                             "(it moves the other way, or is already there)"] * int(bad.sum())
        _end(seq, rows, st, shot, amt, zero(len(rows)), zero(len(rows)) + 1.0, still, fps)
    # a fixed total stretches or squeezes every segment in proportion (amounts stay)
    total = np.bincount(seq.shot, duration, minlength=seq.n_shots)
    scale = np.where(np.isfinite(seq.total_s), seq.total_s / np.maximum(total, 1e-12), 1.0)
    return amount, duration * scale[seq.shot], reason


def frame_spans(seq: SequenceBatch, duration, fps: float):
    """Start times (n,), end times (n,), first and last frames (n,) of every row and each
    shot's frame count (B,): round(fps x total) + 1 frames; frame i at i / fps belongs to
    the segment whose span holds it."""
    t1 = np.empty(len(duration))
    t0 = np.empty(len(duration))
    cum = np.zeros(seq.n_shots)
    for k in range(int(seq.k.max()) + 1 if len(seq.k) else 0):
        rows = seq.rows_of(k)
        t0[rows] = cum[seq.shot[rows]]
        cum[seq.shot[rows]] += duration[rows]
        t1[rows] = cum[seq.shot[rows]]
    n_frames = np.round(cum * fps).astype(int) + 1
    # the last segment's end is the last frame's time, so its span holds it
    first = np.ceil(t0 * fps - 1e-6).astype(int)
    last_shot_row = np.zeros(seq.n_shots, int)
    np.maximum.at(last_shot_row, seq.shot, seq.k)
    is_last = seq.k == last_shot_row[seq.shot]
    last = np.where(is_last, n_frames[seq.shot] - 1, np.ceil(t1 * fps - 1e-6).astype(int) - 1)
    first = np.minimum(first, n_frames[seq.shot] - 1)
    return t0, t1, first, last, n_frames


def render(seq: SequenceBatch, subjects: SubjectBatch, fps: float, amount, duration,
           rng: np.random.Generator | None = None, start: _State | None = None) -> Filmed:
    """Pass 2: the frames of every shot (padded to the longest, the tail holding the last
    pose), with ``subjects`` covering at least each shot's frames. ``start``: the shots'
    start states when already solved (``resolve`` solves them against the same first
    frame)."""
    subjects = _unwrapped(subjects)
    t0, t1, first, last, n_frames = frame_spans(seq, duration, fps)
    b, t_max = seq.n_shots, int(n_frames.max())
    if subjects.n_frames < t_max:
        raise InputError(f"subjects: {subjects.n_frames} frames, the shots need {t_max}")
    pos = np.zeros((b, t_max, 3))
    rot = np.zeros((b, t_max, 3, 3))
    focal = np.zeros((b, t_max))
    st = _start_state(seq, subjects, fps, 0.0) if start is None else start
    frame_seg = np.full((b, t_max), -1)
    for k in range(int(seq.k.max()) + 1 if len(seq.k) else 0):
        rows = seq.rows_of(k)
        shot = seq.shot[rows]
        _apply_cut(seq, rows, st, subjects, t0[rows], fps)
        span = np.maximum(last[rows] - first[rows] + 1, 0)
        width = int(span.max()) if len(span) else 0
        if width:
            idx = first[rows, None] + np.arange(width)[None]  # (m, W)
            ok = idx <= last[rows, None]
            idx_c = np.minimum(idx, last[rows, None])
            p_, r_, f_ = _segment(seq, rows, st, shot, amount[rows], t0[rows], t1[rows],
                                  idx_c / fps, subjects, fps, frames=idx_c)
            sh = np.broadcast_to(shot[:, None], idx.shape)[ok]
            pos[sh, idx[ok]] = p_[ok]
            rot[sh, idx[ok]] = r_[ok]
            focal[sh, idx[ok]] = f_[ok]
            frame_seg[sh, idx[ok]] = rows[np.nonzero(ok)[0]]
        _end(seq, rows, st, shot, amount[rows], t0[rows], t1[rows], subjects, fps)
    # the tail of shorter shots holds their last frame
    tail = np.arange(t_max)[None] >= n_frames[:, None]
    if np.any(tail):
        lastf = n_frames - 1
        pos = np.where(tail[..., None], pos[np.arange(b), lastf][:, None], pos)
        rot = np.where(tail[..., None, None], rot[np.arange(b), lastf][:, None], rot)
        focal = np.where(tail, focal[np.arange(b), lastf][:, None], focal)
        frame_seg = np.where(tail, frame_seg[np.arange(b), lastf][:, None], frame_seg)
    # the ground and the subject's box, every frame
    size = subjects.size
    c = subjects.center[:, :t_max]
    yaw = subjects.yaw[:, :t_max]
    pos[..., 1] = np.maximum(pos[..., 1], M.ground_clearance(size[:, 1])[:, None])
    half = size / 2.0 + (BOX_MARGIN * size.max(-1))[:, None]
    # radially from the box's centre: continuous where a move crosses into the box (the
    # nearest face flips between front and back when the camera nears the middle)
    planned = pos
    pos = push_out_radial(pos, c, np.broadcast_to(half[:, None], pos.shape) * 1.0001, (np.cos(yaw), np.sin(yaw)))
    # a camera pushed out of a moving subject's box was run into (a dolly that reaches a
    # still subject is clamped before it gets there)
    hit = (np.linalg.norm(pos - planned, axis=-1) > SHOVE_MIN * size.max(-1)[:, None]) & _moving(subjects)[:, None]
    hit &= np.arange(t_max)[None] < n_frames[:, None]
    shoved = np.where(hit.any(1), np.argmax(hit, 1), -1)
    style = np.where(seq.seg_style >= 0, seq.seg_style, seq.style[seq.shot])
    frame_style = np.where(frame_seg >= 0, style[np.maximum(frame_seg, 0)], 0)
    pivot = c + np.einsum("btij,bj->bti", yaw_matrix(yaw), st.off)  # the last setup's ROI
    pos, rot = add_style(pos, rot, focal, frame_style, pivot, fps,
                         np.random.default_rng(0) if rng is None else rng)
    pos[..., 1] = np.maximum(pos[..., 1], M.ground_clearance(size[:, 1])[:, None])
    return Filmed(pos, matrix_to_quat_fast(rot), focal, n_frames, first, last, amount, duration,
                  np.ones(b, bool), [""] * b, shoved)


def film(seq: SequenceBatch, subjects: SubjectBatch, fps: float,
         rng: np.random.Generator | None = None) -> Filmed:
    """Both passes, for subjects whose tracks are long enough (``resolve`` first, then
    ``frame_spans`` says how long)."""
    start: list = []
    amount, duration, reason = resolve(seq, subjects, fps, start_out=start)
    out = render(seq, subjects, fps, amount, duration, rng, start=start[0])
    reason = [r or (shove_message(int(f), fps) if f >= 0 else "") for r, f in zip(reason, out.shoved)]
    out.valid = np.array([r == "" for r in reason])
    out.reason = reason
    return out


def shove_message(frame: int, fps: float) -> str:
    """Why a shot whose subject runs into the camera cannot be filmed as asked."""
    return (f"the subject runs into the camera at frame {frame} ({frame / fps:.2f} s) and would shove "
            "it out of its way; start the camera further from the subject's path, or let it travel "
            "(a travel is carried with the subject)")


# --- from descriptions ---------------------------------------------------------------------------

#: axis -> the final-setup field that fixes its amount (yaw/pitch before truck/pedestal)
_FIXED_BY = {"forward": 1, "focal": 1, "azimuth": 2, "elevation": 0, "yaw": 3, "pitch": 3,
             "lateral": 3, "vertical": 3}
_UNIT = {a: V.AXIS_UNIT[a] for a in moves.AXES}


def _word_amount(axis: str, word: str, where: str):
    """(kind, value) of an amount word on ``axis``."""
    table = M.AMOUNT[M.AXIS_AMOUNT[axis]]
    if word not in table:
        raise InputError(f"{where}: {word!r} has no meaning for a {axis} move; words for it: "
                         f"{', '.join(table)}")
    v = table[word]
    unit = _UNIT[axis]
    if unit == "distance":
        return KIND_RATIO, v
    if unit == "angle":
        return KIND_ABS, np.radians(v)
    return KIND_ABS, abs(np.log(v))


def _dolly_zoom_ratio(name: str, r: float) -> float:
    """Fraction of the distance a dolly-zoom travels for a distance ratio r = far / near."""
    r = max(r, 1.0 / r)
    return (r - 1.0) if name == "dollyOutZoomIn" else (1.0 - 1.0 / r)


def _segment_row(seg, k: int, where: str):
    """One segment's row of a ``SequenceBatch`` as plain values."""
    mv = seg.movement
    names = mv.names() or ("static",)
    sign = np.zeros(N_AX)
    for n in names:
        for axis, s in V.MOVEMENT_AXIS[n]:
            sign[AX[axis]] = s
    dz = [n for n in names if n in ("dollyOutZoomIn", "dollyInZoomOut")]
    if dz:
        sign[AX["focal"]] = 0.0  # the lens follows the distance (moves.plan)
    kind = np.zeros(N_AX, int)
    value = np.zeros(N_AX)
    driven = [a for a in moves.AXES if sign[AX[a]] != 0 and a != "ride"]
    amount = mv.amount
    explicit: set[str] = set()
    if amount is not None and not isinstance(amount, str):
        used = set()
        for a in driven:
            unit = _UNIT[a]
            if unit == "angle" and amount.angle_deg is not None:
                kind[AX[a]], value[AX[a]] = KIND_ABS, np.radians(amount.angle_deg)
                used.add("angle_deg")
            elif unit == "distance" and amount.distance_m is not None:
                kind[AX[a]], value[AX[a]] = KIND_ABS, amount.distance_m
                used.add("distance_m")
            elif unit == "distance" and amount.distance_ratio is not None:
                kind[AX[a]], value[AX[a]] = KIND_RATIO, amount.distance_ratio
                used.add("distance_ratio")
            elif a == "forward" and dz and amount.zoom_ratio is not None:
                kind[AX[a]], value[AX[a]] = KIND_RATIO, _dolly_zoom_ratio(dz[0], amount.zoom_ratio)
                used.add("zoom_ratio")
            elif unit == "zoom" and amount.zoom_ratio is not None:
                kind[AX[a]], value[AX[a]] = KIND_ABS, abs(np.log(amount.zoom_ratio))
                used.add("zoom_ratio")
            else:
                continue
            explicit.add(a)
        given = {key for key in V.AMOUNT_KEYS if getattr(amount, key) is not None}
        unused = sorted(given - used)
        if unused:
            raise InputError(f"{where}.movement.amount: {', '.join(unused)} applies to none of "
                             f"{list(names)}; angle_deg is for turns and orbits, distance_m and "
                             "distance_ratio for dolly, truck and pedestal, zoom_ratio for zooms")
    final = np.full(4, -1)
    if seg.final is not None:
        for i, f in enumerate(SETUP):
            v = getattr(seg.final, f)
            if v is not None:
                final[i] = V.SETUP_FIELDS[f].index(v)
    for a in driven:
        if a in explicit:
            continue
        fixer = _FIXED_BY.get(a)
        taken = (a == "focal" and "forward" in driven) or \
                (a == "lateral" and "yaw" in driven) or (a == "vertical" and "pitch" in driven)
        if fixer is not None and final[fixer] >= 0 and not taken:
            kind[AX[a]] = KIND_FINAL
        elif seg.duration_s is not None:
            kind[AX[a]] = KIND_NONE
        elif a == "forward" and dz:
            word = amount if isinstance(amount, str) else M.DEFAULT_AMOUNT
            r = M.AMOUNT["zoom_ratio"].get(word)
            if r is None:
                raise InputError(f"{where}.movement.amount: {word!r} has no meaning for a dolly-zoom")
            kind[AX[a]], value[AX[a]] = KIND_RATIO, _dolly_zoom_ratio(dz[0], r)
        else:
            word = amount if isinstance(amount, str) else M.DEFAULT_AMOUNT
            kind[AX[a]], value[AX[a]] = _word_amount(a, word, f"{where}.movement.amount")
    speed = mv.speed or "smoothStartStop"
    cut_setup = np.full(4, -1)
    if seg.initial is not None:
        for i, f in enumerate(SETUP):
            v = getattr(seg.initial, f)
            if v is not None:
                cut_setup[i] = V.SETUP_FIELDS[f].index(v)
    return dict(
        k=k, sign=sign, kind=kind, value=value, final=final,
        duration=np.nan if seg.duration_s is None else float(seg.duration_s),
        pace=M.PACE_FACTOR[mv.pace or "normal"], easing=EASE[M.SPEED_EASING[speed]],
        cut=bool(seg.cut), cut_setup=cut_setup, dolly_zoom=bool(dz),
        ride=any(n in ("follow", "track") for n in names),
        seg_style=-1 if seg.style is None else V.STYLES.index(seg.style), names=names,
    )


def _initial_codes(shot, moving: bool) -> np.ndarray:
    """The shot's start setup with the v1 compiler's defaults (follow starts behind, track
    beside, both at a full shot; everything else eye-level medium shot from the front)."""
    from lenscraft.language.schema import Movement, Shot
    from lenscraft.simulate.compiler import REJECT_REASONS, _explain, compile_codes, shot_codes

    first = shot.segment_list()[0].movement.names() or ("static",)
    probe = Shot(initial=shot.initial, movement=Movement(type=first[0]))
    res = compile_codes(shot_codes(probe), np.array([bool(moving)]))
    if not res.valid[0]:
        raise InputError(_explain(REJECT_REASONS[int(res.reason[0])], probe, res.resolved_codes))
    return np.array([int(res.resolved_codes[f"initial.{f}"][0]) for f in SETUP])


def from_shots(shots, moving, fps: float, frames=None) -> SequenceBatch:
    """A ``SequenceBatch`` of ``Shot`` s (v1 or v2; a v1 shot is one segment). ``moving``
    (B,) whether each subject moves; ``frames`` (B,) or None fixes the frame counts."""
    rows, initial, style, total = [], [], [], []
    for b, shot in enumerate(shots):
        segs = shot.segment_list()
        for k, seg in enumerate(segs):
            where = f"segments[{k}]" if shot.segments is not None else "shot"
            row = _segment_row(seg, k, where)
            row["shot"] = b
            if row["ride"] and not moving[b]:
                raise InputError(f"{where}.movement.type: follow and track ride with a moving "
                                 "subject; give the subject a motion (e.g. \"linear\")")
            rows.append(row)
        initial.append(_initial_codes(shot, bool(moving[b])))
        style.append(0 if shot.style is None else V.STYLES.index(shot.style))
        n = None if frames is None else frames[b]
        total.append((n - 1) / fps if n is not None else (shot.duration_s or np.nan))
    cols = {key: np.array([r[key] for r in rows]) for key in rows[0] if key != "names"}
    return SequenceBatch(
        shot=cols["shot"], k=cols["k"], sign=cols["sign"], kind=cols["kind"], value=cols["value"],
        final=cols["final"], duration=cols["duration"].astype(float), pace=cols["pace"].astype(float),
        easing=cols["easing"], cut=cols["cut"].astype(bool), cut_setup=cols["cut_setup"],
        dolly_zoom=cols["dolly_zoom"].astype(bool), ride=cols["ride"].astype(bool),
        seg_style=cols["seg_style"], initial=np.array(initial), style=np.array(style),
        total_s=np.array(total, float), names=[r["names"] for r in rows])


#: easing code -> the speed class whose default easing it is (the sequence simulator uses those)
SPEED_OF_EASING = {EASE[e]: sp for sp, e in M.SPEED_EASING.items()}


def resolved_shots(seq: SequenceBatch, amount, duration, subjects: SubjectBatch) -> list[dict]:
    """The descriptions the shots were filmed from, every open field filled (DESIGN.md §6
    ``shot_resolved``), one dict per shot: the start setup, each segment's movement with its
    amount (the largest per unit over its axes: ``angle_deg``, ``distance_m``,
    ``zoom_ratio``), profile, pace (the one the amount and the duration imply: the asked one
    unless a fixed duration changed it) and duration, its cut and final, and the style."""
    n = len(seq.k)
    normal = _pace_speed(seq, np.arange(n), subjects.size[seq.shot]) / seq.pace[:, None]
    driven = seq.sign != 0
    mag = np.abs(amount)
    unit = np.array([V.AXIS_UNIT[a] for a in moves.AXES])
    per_unit = {}
    for u, key in (("angle", "angle_deg"), ("distance", "distance_m"), ("zoom", "zoom_ratio")):
        m = driven & (unit == u)[None]
        big = np.where(m, mag, -1.0).max(-1)
        if u == "angle":
            val = np.degrees(big)
        elif u == "zoom":
            val = np.exp(np.where(m, amount, 0.0).sum(-1))  # one focal axis
        else:
            val = big
        per_unit[key] = (m.any(-1) & (big > 0), val)
    timed = driven & np.isfinite(normal) & (mag > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(timed, mag / normal, 0.0).max(-1) / np.maximum(duration, 1e-12)
    pace_idx = M.nearest_pace(factor)
    out: list[dict] = [{"initial": {f: V.SETUP_FIELDS[f][int(c)] for f, c in zip(SETUP, seq.initial[b])},
                        "segments": [], "style": V.STYLES[int(seq.style[b])]} for b in range(seq.n_shots)]
    for r in np.lexsort((seq.k, seq.shot)):
        names = seq.names[r]
        pace = V.PACES[int(pace_idx[r])] if timed[r].any() else M.PACE_OF_FACTOR.get(float(seq.pace[r]), "normal")
        movement = {"type": list(names) if len(names) > 1 else names[0],
                    "speed": SPEED_OF_EASING.get(int(seq.easing[r]), "smoothStartStop"), "pace": pace}
        amt = {key: round(float(val[r]), 6) for key, (has, val) in per_unit.items() if has[r]}
        if amt:
            movement["amount"] = amt
        seg: dict = {"movement": movement, "duration_s": round(float(duration[r]), 6)}
        if seq.cut[r]:
            seg["cut"] = True
            seg["initial"] = {f: V.SETUP_FIELDS[f][int(c)] for f, c in zip(SETUP, seq.cut_setup[r]) if c >= 0}
        final = {f: V.SETUP_FIELDS[f][int(c)] for f, c in zip(SETUP, seq.final[r]) if c >= 0}
        if final:
            seg["final"] = final
        if seq.seg_style[r] >= 0:
            seg["style"] = V.STYLES[int(seq.seg_style[r])]
        out[int(seq.shot[r])]["segments"].append(seg)
    return out


def resolved_shot(shot, seq: SequenceBatch, amount, duration, subjects: SubjectBatch, b: int) -> dict:
    """``resolved_shots`` of shot ``b`` alone."""
    return resolved_shots(seq, amount, duration, subjects)[b]
