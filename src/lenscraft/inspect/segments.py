"""Inspector v2 (DESIGN.md §6): segments, cuts, movement sets, pace, amount and style of
any camera path, with or without a subject.

How a path is read (arrays batch-first, B shots of T frames, N = T - 1 frame pairs):

1. **Pivot.** Moves are read about a pivot: with a subject, its ROI centre at the first
   frame of each setup (the frame after a cut starts a new one); without, the point the
   optical axes converge on (least-squares closest point to them, used when the axes
   spread and the point lies in front of the camera), else a point ``FALLBACK_DISTANCE_M``
   ahead of each frame, so an orbit round an unseen point still reads as an arc. Without
   a subject translations are read against the reference person at 3 m, or, where the
   scene's depth is known (``scene_depth``: scene units of unknown size), as far away as
   that depth.
2. **Cuts.** A pair whose jump (position over the pivot distance, rotation angle, log focal
   ratio) is far above the path's own frame-to-frame motion (``CUT_RATIO`` x its median,
   and above ``CUT_MIN``) is a cut; the jump is removed before anything is smoothed.
3. **Axis velocities.** Each pair's motion (velocity over the pivot distance, world angular
   velocity, log focal rate) is written in the camera's own basis of single-axis moves:
   forward (towards the pivot), lateral (horizontal right), vertical (world +Y), yaw (world
   +Y), pitch (camera X), roll (view axis), focal; signs those of
   ``vocabulary.MOVEMENT_AXIS``. Dividing by ``meaning.pace_speed(axis, "normal", size)``
   makes every axis 1.0 at its normal pace. Arcs and cranes are turns about the pivot:
   in this basis a lateral (vertical) move plus a turn; they are told apart in step 5.
   With a moving subject the same is done in the subject's carried frame.
4. **Segments.** The cheapest partition (dynamic programming over boundaries on a
   ``GRID_S`` grid, and at every cut) of the integrated velocities into pieces that each
   hold still or move along one direction with one easing's progress (the simulator's, and
   an operator's, beat). Each piece is costed in whichever frame of reference explains it
   best: the world's camera basis or fixed axes; for a moving subject its carried frame
   (both bases) or turns relative to the sight line to it; and, where the pivot stands
   still in a frame, polar rates about it (``polar_velocities``: a spiral, an arc with a
   dolly, is straight there and bends in every Cartesian basis). Channels are weighted by the
   measured shake (plus ``FLOOR``) and each segment costs ``BETA_MOVE`` / ``BETA_HOLD``,
   raised with the shake, so a split must explain more than shake can; pieces last
   ``MIN_SEGMENT_S`` at least (a path too short for two is one). The boundaries found on
   the grid are then moved jointly to their best frames within ``REACH_FRAC`` of a grid
   step, or dropped (``_refine``). Neighbours that read the same (without a cut between)
   are then merged until none do.
5. **Movement set.** A segment's mean normalized velocity (the ``TRIM`` pairs at a
   boundary without a cut left out), in the translation basis of its first frame (a truck goes along the start's right), is explained by the fewest of the
   nine axes (the seven of the basis, plus azimuth and elevation about the pivot) that fit
   it within a tolerance growing with the measured shake (at most three, no set whose axes
   cancel one another): a truck is one axis, an arc is one axis, and a truck with a pan the
   other way reads as the arc it is. Where the pivot stands still in the frame read, a set
   must also explain the distance to it at the segment's end (arcs and cranes keep it,
   translations change it: the second-order fact that tells a truck with a pan from an
   arc); between sets of one size that fit, the closer wins. With a moving subject a set of
   turns only is read in the world, relative to the operator's pan after the subject, or
   relative to its pan and tilt (``sight_turn``: a turn that only keeps it framed is no
   pan; the reading with fewest axes wins, in that order), a set that is nothing in the
   subject's carried frame is a ride (follow behind it, else track), anything else in that
   frame. Without a subject a reading of pan, tilt or roll alone under ``DRIFT`` x the
   slight amount and x the slow pace is a hold (its drift).
6. **Pace** = the largest mean speed over the set's axes / the normal pace, split at the
   geometric midpoints of ``meaning.PACE_FACTOR``. **Amount**: the measured turn (deg),
   travel (m and fraction of the pivot distance at the segment's start), focal ratio.
   **Speed profile**: the ``meaning.SPEED_EASING`` curve whose derivative best fits the
   segment's velocities. **Style**: the robust RMS of the rotation velocity left after
   fitting that curve and a cubic per segment (a line for a still subject's shot; in the
   frame the segment is read in, or with the operator's pan after a moving subject taken
   off where that leaves less; its 0.35 quantile, scaled), over
   the vertical field of view, against the levels ``meaning.STYLE``'s bands give.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from itertools import combinations
from math import comb

import numpy as np
from scipy import sparse
from scipy.ndimage import gaussian_filter1d
from scipy.stats import chi2

from lenscraft.geometry.rotations import quat_to_matrix
from lenscraft.inspect.frames import SubjectArrays
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V

#: the seven single-axis moves the per-pair motion is written in
BASIS = ("forward", "lateral", "vertical", "yaw", "pitch", "roll", "focal")
#: the nine axes a movement set is read over: the basis plus the two turns about the pivot
AXES = BASIS + ("azimuth", "elevation")
_AX = {a: i for i, a in enumerate(AXES)}
#: (axis, sign) -> the one-axis movement name
AXIS_NAME = {spec[0]: name for name, spec in V.MOVEMENT_AXIS.items() if len(spec) == 1}
#: the names that drive two axes at once (the dolly-zooms): frozenset -> name
PAIR_NAME = {frozenset(spec): name for name, spec in V.MOVEMENT_AXIS.items() if len(spec) == 2}
TURNS = {"yaw", "pitch", "roll", "focal"}

FALLBACK_DISTANCE_M = 3.0
#: the heading a moving subject carries the camera with: its yaw smoothed by a Gaussian of
#: this sigma (s; a 0.3 s box's spread, the grip's lag)
CARRY_SMOOTH_S = 0.3 / np.sqrt(12.0)
#: a sight line this close to the vertical (rad) has no usable azimuth (``sight_turn``)
SIGHT_STEEP = np.radians(8.0)
CUT_RATIO = 8.0
CUT_MIN = 0.05
SMOOTH_S = 0.15
STILL = 0.12
MIN_SEGMENT_S = 0.4
#: a still run (paths without a subject): the smoothed speed (normal paces) under this for
#: MIN_HOLD_S (s) at least
STILL_SPEED = 0.08
MIN_HOLD_S = MIN_SEGMENT_S  # a still run as long as the shortest segment


def min_segment_pairs(fps) -> int:
    """The shortest segment in frame pairs at ``fps``: ``MIN_SEGMENT_S``, 3 pairs at least."""
    return max(3, int(round(MIN_SEGMENT_S * fps)))


#: a set explains a segment when, in each of GROUPS, its residual is below FIT_ABS +
#: FIT_REL x that group's motion (plus the shake's share)
FIT_ABS = 0.06
FIT_REL = 0.12
#: the channel groups (slices of BASIS) a set must each explain within FIT_ABS + FIT_REL x
#: that group's motion: translations and the pan and tilt (the arc and the crane mix them),
#: the roll, the focal length
GROUPS = (slice(0, 5), slice(5, 6), slice(6, 7))
#: sets whose columns' Gram matrix has det / prod(diag) below this are dependent
HADAMARD_MIN = 0.05
#: an axis of a set carries at least this many normal paces
AXIS_MIN = 0.08
PACE_EDGES = np.sqrt(np.array([M.PACE_FACTOR[p] for p in V.PACES])[:-1]
                     * np.array([M.PACE_FACTOR[p] for p in V.PACES])[1:])
#: easing derivatives (progress rates over normalized time) in MOVEMENT_SPEEDS order
_RATE = {
    "linear": lambda t: np.ones_like(t),
    "easeInQuad": lambda t: 2 * t,
    "easeOutQuad": lambda t: 2 * (1 - t),
    "easeInOutSine": lambda t: 0.5 * np.pi * np.sin(np.pi * t),
}
PROFILE_RATE = tuple(_RATE[M.SPEED_EASING[s]] for s in V.MOVEMENT_SPEEDS)


#: shake on yaw and pitch at the full RMS and on roll at half of it (Cinemachine's
#: hand-held profiles roll least): the RMS of the three together, over one axis's
SHAKE_AXES = 1.5
#: the quantile of a shot's squared residual its jitter is read from, and that quantile of
#: 3-D Gaussian shake's over its mean (chi-square, 3 degrees of freedom, / 3)
STYLE_QUANTILE = 0.35
_CHI2_Q = float(chi2.ppf(STYLE_QUANTILE, 3) / 3)
#: the drift polynomial's order a still subject's shot is allowed when shake is measured
SHAKE_ORDER_STILL = 1


def _style_levels() -> np.ndarray:
    """Expected RMS rotation velocity (vertical FOVs per second) of each style's shake, as
    much energy per octave of its band: rot x 2 pi x sqrt(E[f^2]) x ``SHAKE_AXES``, with
    E[f^2] = (f1^2 - f0^2) / (2 ln(f1 / f0))."""
    out = []
    for s in V.STYLES:
        f0, f1 = M.STYLE[s]["band_hz"]
        ef2 = (f1 * f1 - f0 * f0) / (2 * np.log(f1 / f0)) if f1 > f0 > 0 else 0.0
        out.append(M.STYLE[s]["rot"] * 2 * np.pi * np.sqrt(ef2) * SHAKE_AXES)
    return np.array(out)


STYLE_LEVEL = _style_levels()
#: style boundaries: geometric midpoints of the levels; locked below a third of steadicam's
STYLE_EDGES = np.concatenate([[STYLE_LEVEL[1] / 3],
                              np.sqrt(STYLE_LEVEL[1:-1] * STYLE_LEVEL[2:])])


# --- geometry ---------------------------------------------------------------------------

def _cross(a, b):
    """np.cross for (..., 3) arrays, without its overhead."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def _unit(v, eps=1e-12):
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), eps)


def rotation_steps(world_from_cam) -> np.ndarray:
    """World-frame rotation vectors (B, N, 3) of R_{i+1} R_i^T."""
    m = np.einsum("btij,btkj->btik", world_from_cam[:, 1:], world_from_cam[:, :-1])
    skew = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                           m[..., 1, 0] - m[..., 0, 1]], -1)
    s = np.linalg.norm(skew, axis=-1, keepdims=True)
    c = 0.5 * (np.trace(m, axis1=-2, axis2=-1)[..., None] - 1.0)
    angle = np.arctan2(s, c)
    return skew * np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 1.0)


def convergence_point(position, forward):
    """Least-squares closest point (B, 3) to the optical axes (B, T, 3 origins and unit
    directions) and whether it is usable: the axes spread (smallest / largest eigenvalue of
    the normal matrix above 0.01) and the point lies ahead of every frame, further than the
    camera travels."""
    proj = np.eye(3) - forward[..., :, None] * forward[..., None, :]  # (B, T, 3, 3)
    a = proj.sum(1)
    b = np.einsum("btij,btj->bi", proj, position)
    w = np.linalg.eigvalsh(a)
    ok = w[:, 0] > 0.01 * w[:, -1]
    point = np.linalg.solve(a + 1e-9 * np.eye(3), b[..., None])[..., 0]
    depth = np.einsum("btj,btj->bt", point[:, None] - position, forward)
    travel = np.linalg.norm(position - position[:, :1], axis=-1).max(-1)
    ok &= (depth.min(-1) > np.maximum(0.5 * travel, 1e-6))
    return point, ok


def _solve3(cols, v, *more, eps=1e-9):
    """Coefficients (..., 3) of v (..., 3) in the basis whose columns are ``cols`` (..., 3, 3):
    the inverse from cross products, a regularized solve where the columns are near flat.
    With ``more`` right-hand sides, a tuple of coefficients, one per side (the cross
    products made once)."""
    a, b, c = cols[..., :, 0], cols[..., :, 1], cols[..., :, 2]
    bc, ca, ab = _cross(b, c), _cross(c, a), _cross(a, b)
    det = np.sum(a * bc, -1)
    flat = np.abs(det) <= 1e-3
    scale = 1.0 / np.where(flat, 1.0, det)[..., None]
    outs = []
    for w in (v,) + more:
        out = np.stack([np.sum(bc * w, -1), np.sum(ca * w, -1), np.sum(ab * w, -1)], -1) * scale
        if flat.any():
            g = np.swapaxes(cols[flat], -1, -2) @ cols[flat] + eps * np.eye(3)
            rhs = np.einsum("...ji,...j->...i", cols[flat], np.broadcast_to(w, v.shape)[flat])
            out[flat] = np.linalg.solve(g, rhs[..., None])[..., 0]
        outs.append(out)
    return tuple(outs) if more else outs[0]


def _inverse3(cols, eps=1e-9):
    """Inverses (..., 3, 3) of basis matrices (columns), regularized where near flat."""
    a, b, c = cols[..., :, 0], cols[..., :, 1], cols[..., :, 2]
    rows = np.stack([_cross(b, c), _cross(c, a), _cross(a, b)], -2)
    det = np.sum(a * rows[..., 0, :], -1)
    out = rows / np.where(np.abs(det) > 1e-3, det, 1.0)[..., None, None]
    flat = np.abs(det) <= 1e-3
    if flat.any():
        g = np.swapaxes(cols[flat], -1, -2) @ cols[flat] + eps * np.eye(3)
        out[flat] = np.linalg.solve(g, np.swapaxes(cols[flat], -1, -2))
    return out


def _solve_small(g, rhs):
    """Solve batches of k x k systems (k <= 3) in closed form: (..., k, k), (..., k) -> (..., k)
    and det / prod(diag), the Hadamard ratio (1 for orthogonal columns, 0 when they are
    dependent)."""
    k = g.shape[-1]
    diag = np.prod(np.diagonal(g, axis1=-2, axis2=-1), -1)
    if k == 1:
        return rhs / g[..., 0], np.ones(g.shape[:-2])
    if k == 2:
        det = g[..., 0, 0] * g[..., 1, 1] - g[..., 0, 1] * g[..., 1, 0]
        x0 = (g[..., 1, 1] * rhs[..., 0] - g[..., 0, 1] * rhs[..., 1]) / det
        x1 = (g[..., 0, 0] * rhs[..., 1] - g[..., 1, 0] * rhs[..., 0]) / det
        return np.stack([x0, x1], -1), det / diag
    c0, c1, c2 = g[..., :, 0], g[..., :, 1], g[..., :, 2]
    r0, r1, r2 = _cross(c1, c2), _cross(c2, c0), _cross(c0, c1)
    det = np.sum(c0 * r0, -1)
    x = np.stack([np.sum(r0 * rhs, -1), np.sum(r1 * rhs, -1), np.sum(r2 * rhs, -1)], -1) / det[..., None]
    return x, det / diag


def sight_turn(position, pivot, fps) -> np.ndarray:
    """World angular velocity (B, N, 3) of the turn a level pan-and-tilt head makes to keep
    the pivot where it was in the frame: the sight line's azimuth rate about world +Y plus
    its elevation rate about the horizontal axis across it. (The sight line's smallest
    turn would do as well for the aim, but for a camera looking down on a subject passing
    by its axis leans off the vertical, and taking it off leaves a roll the camera never
    made.) Within ``SIGHT_STEEP`` of straight up or down, where the azimuth spins, the
    smallest turn."""
    u = _unit(pivot - position)
    u0, u1 = u[:, :-1], u[:, 1:]
    axis = _cross(u0, u1)
    s = np.linalg.norm(axis, axis=-1, keepdims=True)
    c = np.sum(u0 * u1, -1)[..., None]
    smallest = axis / np.maximum(s, 1e-12) * np.arctan2(s, c) * fps
    az = np.unwrap(np.arctan2(-u[..., 0], -u[..., 2]), axis=1)
    el = np.arcsin(np.clip(u[..., 1], -1.0, 1.0))
    up = np.array([0.0, 1.0, 0.0])
    mid = _unit(u0 + u1)
    across = _unit(_cross(mid, np.broadcast_to(up, mid.shape)))
    head = (np.diff(az, axis=1)[..., None] * up + np.diff(el, axis=1)[..., None] * across) * fps
    steep = np.abs(mid[..., 1:2]) > np.cos(SIGHT_STEEP)
    return np.where(steep, smallest, head)


def _level_right(z_cam, y_cam):
    """The horizontal right (..., 3) of views whose camera Z (back) and Y (up) are given:
    across the view whatever the roll; looking straight up or down, the one the camera's
    up points from."""
    up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), z_cam.shape)
    x = _cross(-z_cam, up)
    flat = np.linalg.norm(x, axis=-1, keepdims=True) < 1e-3
    return _unit(np.where(flat, _cross(y_cam, up) * -1.0, x))


def axis_velocities(position, world_from_cam, logf, pivot, fps, cut):
    """Per-pair coefficients in ``BASIS`` (B, N, 7) (fraction of the pivot distance per
    second, rad/s, log ratio/s), the arc and crane directions in the same basis
    (B, N, 7, each per rad/s), and the pivot distance (B, N)."""
    p0, r0 = position[:, :-1], world_from_cam[:, :-1]
    rel = p0 - pivot[:, :-1]
    d = np.maximum(np.linalg.norm(rel, axis=-1), 1e-9)
    up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), rel.shape)
    z_cam = r0[..., :, 2]
    x_h = _level_right(z_cam, r0[..., :, 1])
    towards = -rel / d[..., None]
    trans = np.stack([towards, x_h, up], -1)  # (B, N, 3, 3) columns
    # turns about world up, the horizontal right and the view axis (the rates of the yaw,
    # pitch and roll angles): a tripod head tilts about the horizontal whatever the dutch.
    # The axes are those halfway through each pair: looking steeply down, up and the view
    # axis are nearly one, and the start's axes put a pan's own step into the roll
    z_mid = _unit(z_cam + world_from_cam[:, 1:, :, 2])
    x_m = _level_right(z_mid, r0[..., :, 1] + world_from_cam[:, 1:, :, 1])
    turns = np.stack([up, x_m, z_mid], -1)
    step = np.diff(position, axis=1) * fps
    omega = rotation_steps(world_from_cam) * fps
    zoom = np.diff(logf, axis=1) * fps
    keep = ~cut[..., None]
    step, omega, zoom = step * keep, omega * keep, zoom * keep[..., 0]
    move_t, arc_t, crane_t = _solve3(trans, step / d[..., None], _cross(up, rel) / d[..., None],
                                     -_cross(x_h, rel) / d[..., None])
    turn_r, arc_r, crane_r = _solve3(turns, omega, up, -x_m)
    coef = np.concatenate([move_t, turn_r, zoom[..., None]], -1)
    arc = np.concatenate([arc_t, arc_r, np.zeros(rel.shape[:2] + (1,))], -1)
    crane = np.concatenate([crane_t, crane_r, np.zeros(rel.shape[:2] + (1,))], -1)
    # what a segment's reading redoes in the translation basis of its first pair (a truck
    # goes along the start's right, a dolly along the start's line to the pivot)
    parts = dict(trans=trans, step=step, rel=rel, x_h=x_h, turns=turns)
    return coef, arc, crane, d, parts


def polar_velocities(position, pivot, turns_rel, size_len, fps, cut):
    """Per-pair rates (B, N, 7) of a camera about a pivot that stands still in the frame
    read: the distance to it (towards = +, m/s), its azimuth about world +Y and elevation
    (rad/s), each in normal paces, then the turns relative to the sight line
    (``turns_rel``: yaw, pitch, roll, focal in normal paces). The simulator composes an
    orbit after the translations, so an arc with a dolly (a spiral) moves on straight
    lines here and bends in every Cartesian basis."""
    rel = position - pivot
    r = np.maximum(np.linalg.norm(rel, axis=-1), 1e-9)
    az = np.unwrap(np.arctan2(rel[..., 0], rel[..., 2]), axis=1)
    el = np.arcsin(np.clip(rel[..., 1] / r, -1.0, 1.0))
    keep = ~cut
    radial = -np.diff(r, axis=1) * fps / (M.NORMAL_PACE["forward"] * np.asarray(size_len, float)[:, None])
    out = np.stack([radial, np.diff(az, axis=1) * fps / np.radians(M.NORMAL_PACE["azimuth"]),
                    np.diff(el, axis=1) * fps / np.radians(M.NORMAL_PACE["elevation"])], -1)
    return np.concatenate([out * keep[..., None], turns_rel], -1)


def pace_scale(size_len, d) -> np.ndarray:
    """Per-axis divisor (B, N, 9) turning basis coefficients (and the two pivot turns, rad/s)
    into multiples of the normal pace."""
    b, n = d.shape
    out = np.empty((b, n, len(AXES)))
    for i, a in enumerate(AXES):
        v = M.NORMAL_PACE[a]
        if V.AXIS_UNIT[a] == "distance":  # coefficient x d = m/s; pace = v x length
            out[..., i] = v * size_len[:, None] / d
        elif V.AXIS_UNIT[a] == "angle":
            out[..., i] = np.radians(v)
        else:
            out[..., i] = v
    return out


# --- segmentation -------------------------------------------------------------------------

#: the progress curves P(tau) of the four easings (``meaning.SPEED_EASING``) as cubics in
#: tau (coefficients of 1, tau, tau^2, tau^3); easeInOutSine as smoothstep (within 0.011)
PROGRESS_POLY = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 2, -1, 0], [0, 0, 3, -2]], float)
#: segment boundaries are placed on a grid this fine (s), and at every cut
GRID_S = 0.3
#: ... then each moved to the best frame within this share of a grid step of it
REACH_FRAC = 0.5
#: ... or dropped, up to this many in a row, beside a segment shorter than SHORT_FRAC x the
#: minimum length
DROP = 1
SHORT_FRAC = 3.0
#: pairs either side of a boundary without a cut left out of a segment's reading
TRIM = 1
#: a channel's tolerance: its measured shake and this floor (normal paces x s), in quadrature
FLOOR = 0.1
#: the cost of one more segment (a move; a hold), in units of the weighted residual
BETA_MOVE = 20.0
BETA_HOLD = 7.0
#: ... raised by this x the share of the weighted signal that is shake (a split fits shake)
KAPPA = 1.0
#: a move's residual is forgiven in proportion to its size (the frame of reference bends a
#: long compound move a little): divided by 1 + (RHO x its amount)^2; twice that for a path
#: without a subject (tracked footage: no planned easing, scene units)
RHO = 0.03
RHO_FREE = 0.06
#: the velocities are smoothed over this (s) before they are costed: the top of a shaky
#: shot's 3-10 Hz shake goes (a planned move, under 1 Hz, stays), so the shake that sets
#: the weights and raises the penalties is the part that could hide a beat, not the
#: frame-to-frame jitter (round trip, shaky shots' count: 81 / 91% -> 93 / 97%)
PATH_SMOOTH_S = 0.05


def noise_rms(vel, fps, smooth_s=0.15, robust=False):
    """Shake amplitude (B, C) of per-pair velocities (B, N, C), in their integrated units:
    the RMS of the path less its Gaussian smoothing over ``smooth_s``. ``robust``: the mean
    of the smaller ROBUST_Q share of the squares instead, scaled by ROBUST_SQ to a
    Gaussian's mean square, so one jerk (a boundary, a fast beat) does not pass for a shaky
    shot."""
    sm = gaussian_filter1d(vel, smooth_s * fps, axis=1, mode="nearest")
    drift = np.cumsum(vel - sm, 1) / fps
    sq = (drift - drift.mean(1, keepdims=True)) ** 2
    if robust:
        k = max(int(ROBUST_Q * sq.shape[1]), 1)
        kept = np.partition(sq, k - 1, axis=1)[:, :k].mean(1)  # the k smallest, unordered
        return np.sqrt(kept / ROBUST_SQ)
    return np.sqrt(np.mean(sq, 1))


#: the share of a shot's squared shake offsets kept (the largest left out), and a Gaussian's
#: mean square below that quantile over its whole mean square (x f_1(x) = f_3(x) for
#: chi-square densities)
ROBUST_Q = 0.5
ROBUST_SQ = float(chi2.cdf(chi2.ppf(ROBUST_Q, 1), 3) / ROBUST_Q)


@lru_cache(maxsize=64)
def _power_sums(n_max, k_max=6):
    """S[k, n] = sum_{j<n} j^k for n <= n_max (cached: read-only)."""
    j = np.arange(n_max + 1, dtype=float)
    out = np.stack([np.concatenate([[0.0], np.cumsum(j[:-1] ** k)]) for k in range(k_max + 1)])
    out.flags.writeable = False
    return out


def path_moments(x):
    """Prefix sums of weighted paths x (B, T, C): (4, B, T+1, C) of x t^j (j <= 3) and
    (B, T+1) of |x|^2 — all ``piece_costs`` needs."""
    bsz, t, c = x.shape
    tt = np.arange(t, dtype=float)
    mom = np.stack([np.concatenate([np.zeros((bsz, 1, c)), np.cumsum(x * tt[None, :, None] ** j, 1)], 1)
                    for j in range(4)])
    q = np.concatenate([np.zeros((bsz, 1)), np.cumsum(np.sum(x * x, -1), 1)], 1)
    return mom, q


def piece_costs(mom, q, shot, start, stop, beta_move, beta_hold, rho):
    """Cost of pieces [start, stop) of shots ``shot`` (integer arrays of one shape; the
    penalties and ``rho`` per piece) of the paths behind ``path_moments``: the best of a
    hold (x constant) and a move (x = c + a P(tau) for one easing's progress P), plus its
    penalty. Sums of x tau^k are binomial sums of the prefix moments."""
    a = start.astype(float)
    n = np.maximum(stop - start, 1).astype(float)  # the padding's 0s are refused later
    diff = mom[:, shot, stop] - mom[:, shot, start]  # (4, ..., C): sums over [a, b)
    # xs[k] = sum x tau^k, tau = (t - a) / n
    xs = [sum(comb(k, j) * ((-a) ** (k - j))[..., None] * diff[j] for j in range(k + 1)) / (n ** k)[..., None]
          for k in range(4)]
    ps = _power_sums(int(n.max()))
    st = [ps[k][n.astype(int)] / n ** k for k in range(7)]  # sum tau^k
    qq = q[shot, stop] - q[shot, start]
    # every fit below needs only the channels' inner products of the xs: gram[k][l]
    gram = [[None] * 4 for _ in range(4)]
    for k in range(4):
        for m in range(k, 4):
            gram[k][m] = gram[m][k] = np.einsum("...c,...c->...", xs[k], xs[m])
    best = qq - gram[0][0] / n + beta_hold
    rho2 = rho ** 2
    for poly in PROGRESS_POLY:
        s_p = sum(poly[k] * st[k] for k in range(4))
        s_pp = sum(poly[k] * poly[m] * st[k + m] for k in range(4) for m in range(4))
        # channel sums of sx * s_xp and s_xp^2, with s_xp = sum_k poly[k] xs[k]
        x_xp = sum(poly[k] * gram[0][k] for k in range(4) if poly[k])
        xp_xp = sum(poly[k] * poly[m] * gram[k][m] for k in range(4) for m in range(4) if poly[k] and poly[m])
        det = n * s_pp - s_p * s_p
        det = np.where(np.abs(det) > 1e-9, det, np.inf)
        # least squares on [1, P] per channel: the energy it explains, and |amount|^2
        explained = (s_pp * gram[0][0] - 2 * s_p * x_xp + n * xp_xp) / det
        amount2 = (n * n * xp_xp - 2 * n * s_p * x_xp + s_p * s_p * gram[0][0]) / (det * det)
        res = (qq - explained) / (1.0 + rho2 * amount2)
        best = np.minimum(best, res + beta_move)
    return best


def segment_costs(mom, q, rows, grid, beta_move, beta_hold, rho):
    """Cost (B, G, G) of one segment over samples [grid[a], grid[b]) of the paths ``rows``
    (B,) of ``path_moments``' (mom, q), grid (B, G) sample indices (``piece_costs``),
    penalties (B,); inf where b <= a. All pairs a < b at once. ``rho`` (B,): see ``RHO``."""
    bsz = len(rows)
    g_n = grid.shape[1]
    ia, ib = np.triu_indices(g_n, 1)  # the pairs a < b: P of them
    shot = np.broadcast_to(np.asarray(rows)[:, None], (bsz, len(ia)))
    best = piece_costs(mom, q, shot, grid[:, ia], grid[:, ib], beta_move[:, None], beta_hold[:, None],
                       rho[:, None])
    out = np.full((bsz, g_n, g_n), np.inf)
    out[:, ia, ib] = best
    return out


def _partition(cost):
    """The cheapest partition of each grid 0..G-1 under segment costs (B, G, G) (dynamic
    programming over the segments' ends) -> per shot, the grid indices segments start at."""
    bsz, gn, _ = cost.shape
    f = np.full((bsz, gn), np.inf)
    f[:, 0] = 0.0
    arg = np.zeros((bsz, gn), int)
    rows = np.arange(bsz)
    for j in range(1, gn):
        tot = f[:, :j] + cost[:, :j, j]
        arg[:, j] = np.argmin(tot, 1)
        f[:, j] = tot[rows, arg[:, j]]
    out = []
    for k in range(bsz):
        idx = [gn - 1]
        while idx[-1] > 0:
            idx.append(arg[k, idx[-1]])
        out.append(idx[::-1][:-1])
    return out


def weigh_signals(signals, fps) -> list:
    """The weighted paths ``change_points`` costs (see there): per signal that covers any
    shot, (rows, ``path_moments`` of the weighted path, move penalties, hold penalties)."""
    weighted = []
    for vel, use in signals:
        rows = np.flatnonzero(use)
        if not len(rows):
            continue
        v = gaussian_filter1d(vel[rows], PATH_SMOOTH_S * fps, axis=1, mode="nearest")
        shake = noise_rms(v, fps)
        sig = np.sqrt(shake ** 2 + FLOOR ** 2)  # (B', C)
        raise_by = 1.0 + KAPPA * np.sum(shake ** 2 / sig ** 2, -1)
        x = np.concatenate([np.zeros((len(rows), 1, v.shape[-1])), np.cumsum(v, 1)[:, :-1] / fps], 1) / sig[:, None]
        weighted.append((rows, path_moments(x), BETA_MOVE * raise_by, BETA_HOLD * raise_by))
    return weighted


def piece_cost_any(weighted, shot, start, stop, rho):
    """Cost (P,) of pieces [start, stop) of shots ``shot`` (P,) in whichever weighted signal
    explains each best, and that signal's move penalty (P,)."""
    best = np.full(len(shot), np.inf)
    beta = np.full(len(shot), np.inf)
    for rows, (mom, q), beta_move, beta_hold in weighted:
        loc = np.full(max(int(rows.max()), int(shot.max(initial=0))) + 1, -1)  # shot -> its row
        loc[rows] = np.arange(len(rows))
        use = np.flatnonzero(loc[shot] >= 0)
        if not len(use):
            continue
        at = loc[shot[use]]
        c = piece_costs(mom, q, at, start[use], stop[use], beta_move[at], beta_hold[at], rho[shot[use]])
        better = c < best[use]
        best[use] = np.where(better, c, best[use])
        beta[use] = np.where(better, beta_move[at], beta[use])
    return best, beta


def change_points(signals, cut, fps, rho=None, weighted=None) -> list[list[int]]:
    """Segment starts (pair indices, first 0) of B paths: the partition whose segments each
    hold still or move along one direction with one easing's progress, at least cost.

    ``signals``: (velocities (B, N, C) in normal paces, use (B,) bool) pairs, the same path
    in different frames of reference or bases; each segment is costed in the one that
    explains it best. The paths (integrated velocities, smoothed over ``PATH_SMOOTH_S``:
    shake stays small there, unlike in the velocities) are weighted per channel by
    1 / (shake + ``FLOOR``) so a split must explain more than the shake does. ``cut`` (B, N): a cut at pair i starts a segment at
    pair i + 1; no segment spans one. Segments last ``MIN_SEGMENT_S`` at least, but
    between cuts; a path too short for two such is one segment (or one between each pair
    of cuts). ``rho`` (B,): see ``RHO`` (its value by default). ``weighted``: the
    signals' ``weigh_signals``, if already made."""
    bsz, n = cut.shape
    rho = np.full(bsz, RHO) if rho is None else np.asarray(rho, float)
    step = max(1, int(round(GRID_S * fps)))
    base = list(range(0, n, step))
    if n - base[-1] < step / 2 and len(base) > 1:
        base[-1] = n
    else:
        base.append(n)
    cut_at = [(int(k), int(i) + 1) for k, i in zip(*np.nonzero(cut)) if 0 < int(i) + 1 < n]
    # each shot's grid: the base points and its cuts' starts, padded with the end (pieces of
    # no length are refused below)
    points = [set(base) for _ in range(bsz)]
    for k, s in cut_at:
        points[k].add(s)
    min_len = min_segment_pairs(fps)
    if n < 2 * min_len:  # too short for two segments: one (or the pieces between its cuts)
        min_len = n
    if weighted is None:
        weighted = weigh_signals(signals, fps)
    starts, winner = _grid_partition(points, weighted, cut_at, n, min_len, rho)
    return _refine(starts, winner, weighted, {(k, x) for k, x in cut_at}, n, min_len, rho,
                   int(REACH_FRAC * step))


def _refine(starts, winner, weighted, cuts, n, min_len, rho, reach) -> list[list[int]]:
    """The boundaries found on the grid (not the cuts) moved to the best frames within
    ``reach`` of each, jointly (a chain of windows, by dynamic programming): a segment read
    a grid step into its neighbour takes a share of that neighbour's move into its mean.
    Each segment is costed in the signal that explained it best on the grid (``winner``).
    A boundary beside a segment shorter than ``SHORT_FRAC`` minimum lengths may also be
    dropped (up to ``DROP`` in a row, never a cut), the piece that spans it costed in
    every signal: on the grid a beat that ends between two grid points can only be cut
    out with a short piece of its own, which costs less than either grid point would, yet
    more than the boundary at its own frame. All shots at once: windows padded to
    2 ``reach`` + 1 frames, costs (B, boundaries, frames, frames) per step."""
    where = []
    for rows, *_rest in weighted:
        loc = np.full(len(starts), -1)
        loc[rows] = np.arange(len(rows))
        where.append(loc)
    bsz = len(starts)
    n_seg = np.array([len(st) for st in starts])
    m = int(n_seg.max())
    width = 2 * reach + 1
    # window j of shot k: the frames its boundary j may take (the ends and cuts: one),
    # padded to ``width``; boundary n_seg[k] is the end
    edges = np.full((bsz, m + 1), n)
    pinned = np.ones((bsz, m + 1), bool)
    for k, st in enumerate(starts):
        edges[k, :len(st)] = st
        pinned[k, 1:len(st)] = [(k, int(x)) in cuts for x in st[1:]]
    lo = np.where(pinned, edges, np.maximum(1, edges - reach))
    hi = np.where(pinned, edges, np.minimum(n - 1, edges + reach))
    win = lo[..., None] + np.arange(width)
    win_ok = win <= hi[..., None]
    seg_len = np.diff(edges, axis=1)  # (B, m); 0 past a shot's end
    flat_winner = np.full((bsz, m), -1)
    for k, w in enumerate(winner):
        flat_winner[k, :len(w)] = w
    # the pieces from window j to window j + d (d - 1 boundaries dropped: never a cut, only
    # beside a short segment, the grid's artefact): cost (B, m + 1, width, width) by j + d
    costs = []
    for d in range(1, DROP + 2):
        cost = np.full((bsz, m + 1, width, width), np.inf)
        j = np.arange(m + 1 - d)
        ok = (j[None] + d) <= n_seg[:, None]
        if d > 1:
            inner = np.stack([pinned[:, j + e] for e in range(1, d)], -1).any(-1)
            short = np.stack([seg_len[:, j + e] for e in range(d)], -1).min(-1) < SHORT_FRAC * min_len
            ok &= ~inner & short
        kk, jj = np.nonzero(ok)
        if len(kk):
            shape = (len(kk), width, width)
            ia = np.broadcast_to(np.arange(width)[None, :, None], shape)
            ib = np.broadcast_to(np.arange(width)[None, None, :], shape)
            kk4 = np.broadcast_to(kk[:, None, None], shape)
            jj4 = np.broadcast_to(jj[:, None, None], shape)
            y0 = win[kk4, jj4, ia]
            y1 = win[kk4, jj4 + d, ib]
            good = win_ok[kk4, jj4, ia] & win_ok[kk4, jj4 + d, ib]
            fixed = pinned[kk4, jj4] & pinned[kk4, jj4 + d]
            good &= (y1 - y0 >= min_len) | (fixed & (y1 > y0))
            sel = np.flatnonzero(good.ravel())
            shot, jf, a_i, b_i = kk4.ravel()[sel], jj4.ravel()[sel], ia.ravel()[sel], ib.ravel()[sel]
            y0, y1 = y0.ravel()[sel], y1.ravel()[sel]
            sig = flat_winner[shot, jf] if d == 1 else np.full(len(shot), -1)
            c = np.full(len(shot), np.inf)
            for i, (_rows, (mom, q), beta_move, beta_hold) in enumerate(weighted):
                # one step: the signal that explained the segment on the grid; a dropped
                # boundary: every signal
                use = np.flatnonzero(((sig == i) | (sig < 0)) & (where[i][shot] >= 0))
                if not len(use):
                    continue
                at = where[i][shot[use]]
                c[use] = np.minimum(c[use], piece_costs(mom, q, at, y0[use], y1[use], beta_move[at],
                                                        beta_hold[at], rho[shot[use]]))
            cost[shot, jf + d, a_i, b_i] = c
        costs.append(cost)
    # the chain's cheapest path, all shots at once: f (B, m + 1, width) the cost so far
    f = np.full((bsz, m + 1, width), np.inf)
    f[:, 0, 0] = 0.0
    back_d = np.zeros((bsz, m + 1, width), int)
    back_a = np.zeros((bsz, m + 1, width), int)
    for j2 in range(1, m + 1):
        best = np.full((bsz, width), np.inf)
        for d, cost in enumerate(costs, 1):
            if j2 - d < 0:
                break
            c = f[:, j2 - d, :, None] + cost[:, j2]  # (B, a, b)
            a_best = np.argmin(c, 1)
            c_best = np.take_along_axis(c, a_best[:, None], 1)[:, 0]
            better = c_best < best
            best = np.where(better, c_best, best)
            back_d[:, j2] = np.where(better, d, back_d[:, j2])
            back_a[:, j2] = np.where(better, a_best, back_a[:, j2])
        f[:, j2] = best
    out = []
    for k, st in enumerate(starts):
        j, a = int(n_seg[k]), 0
        if not np.isfinite(f[k, j, a]):  # no path keeps every piece long enough: the grid's
            out.append(list(st))
            continue
        picks = []
        while j > 0:
            j, a = j - int(back_d[k, j, a]), int(back_a[k, j, a])
            picks.append(int(win[k, j, a]))
        out.append(picks[::-1])
    return out


def _grid_partition(points, weighted, cut_at, n, min_len, rho, chunk: int = 64):
    """``change_points`` on the candidate boundaries ``points`` (one set a shot, each with 0
    and n): every piece costed in each weighted signal that covers its shot, the cheapest
    partition -> (segment starts, the index into ``weighted`` of the signal each segment
    is cheapest in), per shot. Shots go in chunks of similar grid sizes ((B, G, G) arrays,
    padded to each chunk's widest)."""
    bsz = len(points)
    order = np.argsort([len(p) for p in points], kind="stable")
    where = [None] * len(weighted)  # per signal: each shot's row in its arrays (-1: none)
    for i, (rows, *_rest) in enumerate(weighted):
        where[i] = np.full(bsz, -1)
        where[i][rows] = np.arange(len(rows))
    cuts_of: dict = {}
    for k, x in cut_at:
        cuts_of.setdefault(k, []).append(x)
    out: list = [None] * bsz
    winner: list = [None] * bsz
    for c0 in range(0, bsz, chunk):
        ks = order[c0:c0 + chunk]
        width = max(len(points[k]) for k in ks)
        grid = np.array([sorted(points[k]) + [n] * (width - len(points[k])) for k in ks])
        cost = np.full((len(ks), width, width), np.inf)
        which = np.zeros((len(ks), width, width), int)  # the signal each piece is cheapest in
        for i_sig, ((_rows, (mom, q), beta_move, beta_hold), loc) in enumerate(zip(weighted, where)):
            have = np.flatnonzero(loc[ks] >= 0)
            if not len(have):
                continue
            r = loc[ks[have]]
            c = segment_costs(mom, q, r, grid[have], beta_move[r], beta_hold[r], rho[ks[have]])
            which[have] = np.where(c < cost[have], i_sig, which[have])
            cost[have] = np.minimum(cost[have], c)
        length = grid[:, None, :] - grid[:, :, None]
        forced = grid == n
        forced[:, 0] = True
        for i, k in enumerate(ks):
            for x in cuts_of.get(int(k), ()):
                gi = int(np.flatnonzero(grid[i] == x)[0])
                cost[i, :gi, gi + 1:] = np.inf  # no segment spans a cut
                forced[i, gi] = True
        # short pieces only between two forced boundaries (cuts, the ends)
        ok = (length >= min_len) | (forced[:, :, None] & forced[:, None, :] & (length > 0))
        cost = np.where(ok, cost, np.inf)
        for i, idx in enumerate(_partition(cost)):
            out[ks[i]] = sorted({int(grid[i, j]) for j in idx})
            ends = list(idx[1:]) + [width - 1]
            winner[ks[i]] = [int(which[i, a, b]) for a, b in zip(idx, ends)]
    return out, winner


# --- reading one set of segments ------------------------------------------------------------

def _subsets(n_axes: int, most: int = 3):
    out = [()]
    for k in range(1, most + 1):
        out += list(combinations(range(n_axes), k))
    return out


SUBSETS = _subsets(len(AXES))


def explain(mean_v, arc, crane, noise=None, radial=None, orbit=None):
    """Fewest axes explaining mean normalized velocities ``mean_v`` (S, 7) with the arc and
    crane directions (S, 7) -> (mask (S, 9) of axes used, coefficients (S, 9), residual (S,)).
    ``noise`` (S, 7): the shake's expected share of each mean (raises the tolerances).

    ``orbit``: (translation basis (S, 3, 3), its inverse, radians of azimuth and of
    elevation per normal pace over the segment (S,) each; zero where the pivot does not
    stand still). With it a set that holds an orbit and a translation is refitted with the
    translation turned by the orbit as it goes (``orbit_turned``): the simulator turns the
    translations with the orbit, so a truck beside an arc runs along the camera's right as
    it is at each moment, not as it was at the start.

    ``radial``: (start offset from the pivot (S, 3), end offset (S, 3), translation basis
    (S, 3, 3), metres per normal pace over the segment (S,)). With it a set must also
    explain the distance to the pivot at the end: the arc and the crane turn about the
    pivot and keep it, a dolly, truck or pedestal changes it by |r0 + shift|. The mean
    velocities cannot tell a truck with a pan from an arc (both move the camera across and
    turn it); the distance can, at second order (a truck of l from distance d ends
    sqrt(d^2 + l^2) away)."""
    s = len(mean_v)
    noise = np.zeros_like(mean_v) if noise is None else noise
    cols = np.concatenate([np.broadcast_to(np.eye(7), (s, 7, 7)), arc[..., None], crane[..., None]], -1)
    norm = np.linalg.norm(mean_v, axis=-1)
    tol = FIT_ABS + FIT_REL * norm + 2.0 * np.linalg.norm(noise, axis=-1)
    # each group of channels is held to its own tolerance: the relative part allows for
    # the columns' mismatch inside a group (the arc and the crane mix translations and
    # turns), which cannot leak into the roll or the focal length; a large arc must not
    # hide a zoom beside it
    tol_g = np.stack([FIT_ABS + FIT_REL * np.linalg.norm(mean_v[:, g], axis=-1)
                      + 2.0 * np.linalg.norm(noise[:, g], axis=-1) for g in GROUPS], -1)  # (S, G)
    # an axis must carry more than the shake could: per axis of the basis; the pivot turns
    # take the noise of the turn they include
    floor = AXIS_MIN + 2.0 * np.concatenate([noise, noise[:, 3:4], noise[:, 4:5]], -1)  # (S, 9)
    best_mask = np.zeros((s, len(AXES)), bool)
    best_coef = np.zeros((s, len(AXES)))
    best_res = norm.copy()
    done = norm < STILL
    by_size: dict[int, list] = {}
    for sub in SUBSETS[1:]:
        by_size.setdefault(len(sub), []).append(sub)
    for k in sorted(by_size):
        open_rows = np.flatnonzero(~done)  # only segments no smaller set explains
        if not len(open_rows):
            break
        subs = np.array(by_size[k])  # (Q, k)
        g = np.moveaxis(cols[open_rows][:, :, subs], 2, 1)  # (S', Q, 7, k)
        mv = mean_v[open_rows]
        gtg = np.swapaxes(g, -1, -2) @ g + 1e-9 * np.eye(k)
        rhs = np.einsum("sqji,sj->sqi", g, mv)
        coef, hadamard = _solve_small(gtg, rhs)  # (S', Q, k)
        if orbit is not None:
            g, coef, hadamard = _refit_orbiting(g, coef, hadamard, subs, mv, orbit, open_rows)
        miss = mv[:, None] - np.einsum("sqjk,sqk->sqj", g, coef)  # (S', Q, 7)
        miss *= miss
        res_g = np.stack([miss[..., gr].sum(-1) for gr in GROUPS], -1)  # (S', Q, G), squared
        if radial is not None:
            res_g[..., 0] += _radial_miss(radial, open_rows, subs, coef) ** 2
        res = np.sqrt(res_g.sum(-1))
        res_g = np.sqrt(res_g)
        weak = (np.abs(coef) < floor[open_rows][:, subs]).any(-1)
        weak |= (res_g > tol_g[open_rows][:, None]).any(-1)
        # sets whose axes can cancel one another (a truck, a pan and the arc they make)
        # explain noise with large opposite amounts: not a reading
        weak |= hadamard < HADAMARD_MIN
        res = np.where(weak, np.inf, res)
        # between sets of one size that both fit, the closer (the distance to the pivot
        # tells a truck with a pan from an arc)
        q = np.argmin(res, -1)
        r = res[np.arange(len(open_rows)), q]
        take = np.isfinite(r)
        local = np.flatnonzero(take)
        idx = open_rows[local]
        for j in range(k):
            best_mask[idx, subs[q[local], j]] = True
            best_coef[idx, subs[q[local], j]] = coef[local, q[local], j]
        best_res[idx] = r[local]
        done[idx] = True
    # nothing moves more than the shake could and the mean is within tolerance of none:
    # a hold
    done |= norm <= tol
    # nothing fits within tolerance: the best three
    rest = np.flatnonzero(~done)
    if len(rest):
        subs = np.array(by_size[3])
        g = np.moveaxis(cols[rest][:, :, subs], 2, 1)
        gtg = np.swapaxes(g, -1, -2) @ g + 1e-9 * np.eye(3)
        coef, _ = _solve_small(gtg, np.einsum("sqji,sj->sqi", g, mean_v[rest]))
        res = np.linalg.norm(mean_v[rest][:, None] - np.einsum("sqjk,sqk->sqj", g, coef), axis=-1)
        q = np.argmin(res, -1)
        for j in range(3):
            best_mask[rest, subs[q, j]] = True
            best_coef[rest, subs[q, j]] = coef[np.arange(len(rest)), q, j]
        best_res[rest] = res[np.arange(len(rest)), q]
    return best_mask, best_coef, best_res


def orbit_turned(angle_y, angle_h, h):
    """The mean over a move's progress p in [0, 1] of Ry(angle_y p) Rh(-angle_h p) (..., 3, 3):
    what a translation planned before an arc (``angle_y``, about world up) and a crane
    (``angle_h``, about the horizontal right ``h`` (..., 3); + = up, the camera turning down)
    averages to, as the simulator composes them (``simulate.moves.plan``). Rodrigues: the
    mean of R(a p) about a unit axis with cross matrix K is I + (1 - cos a)/a K +
    (1 - sin a / a) K^2; the mean of the product is taken as the product of the means (exact
    for one orbit; a second-order term off for both)."""
    def mean_turn(a, axis):
        small = np.abs(a) < 1e-6
        a_ = np.where(small, 1.0, a)
        c1 = np.where(small, a / 2.0, (1.0 - np.cos(a_)) / a_)
        c2 = np.where(small, a ** 2 / 6.0, 1.0 - np.sin(a_) / a_)
        x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
        zero = np.zeros_like(x)
        k = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1),
                      np.stack([-y, x, zero], -1)], -2)
        return np.eye(3) + c1[..., None, None] * k + c2[..., None, None] * (k @ k)

    up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), h.shape)
    return mean_turn(angle_y, up) @ mean_turn(-angle_h, h)


def _refit_orbiting(g, coef, hadamard, subs, mv, orbit, rows):
    """``explain``'s fit redone for the sets that hold an orbit and a translation, their
    translation columns turned by the orbit the first fit found (``orbit_turned``)."""
    basis, inv, az_per, el_per = (a[rows] for a in orbit)
    is_t, is_az, is_el = subs < 3, subs == _AX["azimuth"], subs == _AX["elevation"]
    q_sel = np.flatnonzero(is_t.any(-1) & (is_az | is_el).any(-1))
    if not len(q_sel):
        return g, coef, hadamard
    live = (az_per != 0) | (el_per != 0)
    si, qj = np.nonzero(np.broadcast_to(live[:, None], (len(live), len(q_sel))))
    if not len(si):
        return g, coef, hadamard
    qi = q_sel[qj]
    cp = coef[si, qi]  # (P, k)
    a_y = np.sum(cp * is_az[qi], -1) * az_per[si]
    a_h = np.sum(cp * is_el[qi], -1) * el_per[si]
    b = basis[si]
    r3 = inv[si] @ orbit_turned(a_y, a_h, b[:, :, 1]) @ b  # (P, 3, 3): normalized units, turned
    g2 = g[si, qi].copy()  # (P, 7, k)
    for j in range(subs.shape[1]):
        t = subs[qi, j]
        col = np.take_along_axis(r3, np.minimum(t, 2)[:, None, None], axis=2)[..., 0]
        g2[:, :3, j] = np.where((t < 3)[:, None], col, g2[:, :3, j])
    k = subs.shape[1]
    gtg = np.swapaxes(g2, -1, -2) @ g2 + 1e-9 * np.eye(k)
    rhs = np.einsum("pji,pj->pi", g2, mv[si])
    c2, h2 = _solve_small(gtg, rhs)
    # ``explain``'s arrays are its own (made for this size of set): changed in place
    g[si, qi], coef[si, qi], hadamard[si, qi] = g2, c2, h2
    return g, coef, hadamard


def _radial_miss(radial, rows, subs, coef):
    """(S', Q) how far (normal paces) each candidate set's translations miss the observed
    end distance to the pivot (``explain``'s ``radial``)."""
    r0, r1, basis, metres = (a[rows] for a in radial)
    read = np.isfinite(metres)
    metres = np.where(read, metres, 1.0)
    pick = (subs[..., None] == np.arange(3)).astype(float)  # (Q, k, 3): the set's translations
    shift = np.einsum("qkc,sqk->sqc", pick, coef)  # (S', Q, 3) normal paces along the basis
    end = r0[:, None] + np.einsum("sij,sqj->sqi", basis, shift) * metres[:, None, None]
    d_obs = np.linalg.norm(r1, axis=-1)[:, None]
    miss = np.abs(np.linalg.norm(end, axis=-1) - d_obs) / np.maximum(metres, 1e-12)[:, None]
    return np.where(read[:, None], miss, 0.0)


# --- the driver ----------------------------------------------------------------------------

def _carried(position, world_from_cam, subject):
    """Camera poses in the subject's carried frame, mapped back with its first-frame pose
    (a camera riding rigidly with the subject stands still there)."""
    rs = subject.world_from_subject()  # (B, T, 3, 3)
    c = subject.center
    to0 = np.einsum("bij,btkj->btik", rs[:, 0], rs)  # Rs0 Rs_t^T
    pos = c[:, :1] + np.einsum("btij,btj->bti", to0, position - c)
    return pos, to0 @ world_from_cam


def detect_cuts(position, world_from_cam, logf, d) -> np.ndarray:
    """Cut pairs (B, N): a jump far above the path's own motion in the pairs around it."""
    jump = np.maximum.reduce([
        np.linalg.norm(np.diff(position, axis=1), axis=-1) / d,
        np.linalg.norm(rotation_steps(world_from_cam), axis=-1),
        np.abs(np.diff(logf, axis=1))])
    n = jump.shape[1]
    w = 5
    pad = np.pad(jump, ((0, 0), (w, w)), mode="edge")
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * w + 1, axis=1).copy()
    win[..., w] = np.nan  # the pair itself does not count
    around = np.nanmedian(win, -1)
    return (jump > CUT_MIN) & (jump > CUT_RATIO * np.maximum(around, 1e-6)) & (n > 2)


def _segment_table(starts, n_pairs):
    """Flatten per-shot starts -> shot index (S,), first pair (S,), end pair (S,), k (S,)."""
    shot, first, end, k = [], [], [], []
    for b, st in enumerate(starts):
        bounds = list(st) + [n_pairs]
        shot += [b] * len(st)
        first += bounds[:-1]
        end += bounds[1:]
        k += list(range(len(st)))
    return (np.array(shot, int), np.array(first, int), np.array(end, int), np.array(k, int))


def _seg_sums(seg_id, weight, s, x):
    """Per-segment weighted sums (S, C) of x (P, C) with segment ids (P,): one sparse
    product (a bincount per channel costs a pass over the pairs each)."""
    m = sparse.csr_matrix((weight, (seg_id, np.arange(len(seg_id)))), shape=(s, len(seg_id)))
    return np.asarray(m @ x)


def _seg_mean(x, seg_id, weight, s):
    """Per-segment weighted means of x (P, C) with segment ids (P,)."""
    w = np.bincount(seg_id, weight, minlength=s)
    return _seg_sums(seg_id, weight, s, x) / np.maximum(w, 1e-12)[:, None], w


class _Frame:
    """Normalized axis velocities of one frame of reference (world, or the subject's)."""

    def __init__(self, position, world_from_cam, logf, pivot, fps, cut, size_len, still_pivot=None):
        b = position.shape[0]
        #: (B,) shots whose pivot stands still in this frame (their distance to it is read)
        self.still_pivot = np.ones(b, bool) if still_pivot is None else np.asarray(still_pivot, bool)
        self.coef, arc, crane, self.d, self.parts = axis_velocities(
            position, world_from_cam, logf, pivot, fps, cut)
        self.size_len = np.asarray(size_len, float)
        self.scale = pace_scale(size_len, self.d)
        self.norm = self.coef / self.scale[..., :7]
        self.arc = arc * np.radians(M.NORMAL_PACE["azimuth"]) / self.scale[..., :7]
        self.crane = crane * np.radians(M.NORMAL_PACE["elevation"]) / self.scale[..., :7]
        self.fps = fps
        # the shake's amplitude (normal paces x s): the integrated path less its smoothing
        self.amp = noise_rms(self.norm, fps, SMOOTH_S, robust=True)

    def following(self, rows, follow, cut) -> "_Frame":
        """This frame for shots ``rows``, its turns taken relative to ``follow`` (their (B', N,
        3) world angular velocity; the turn coefficients are linear in it, the rest stays),
        its pivot not standing still."""
        out = self.take(rows)
        out.coef = out.coef.copy()
        out.coef[..., 3:6] -= _solve3(out.parts["turns"], follow * ~cut[..., None])
        out.norm = out.coef / out.scale[..., :7]
        out.amp = noise_rms(out.norm, self.fps, SMOOTH_S, robust=True)
        out.still_pivot = np.zeros(len(rows), bool)
        return out

    def take(self, rows) -> "_Frame":
        """This frame for shots ``rows`` only."""
        out = copy.copy(self)
        for key in ("coef", "d", "scale", "norm", "arc", "crane", "amp", "size_len", "still_pivot"):
            setattr(out, key, getattr(self, key)[rows])
        out.parts = {k: v[rows] for k, v in self.parts.items()}
        return out

    def expand(self, rows, b: int) -> "_Frame":
        """This frame, computed for shots ``rows``, as a frame of all ``b`` shots (zeros
        elsewhere: those shots never read in it)."""
        def grow(a):
            out = np.zeros((b,) + a.shape[1:], a.dtype)
            out[rows] = a
            return out

        for key in ("coef", "d", "scale", "norm", "arc", "crane", "amp",
                    "size_len", "still_pivot"):
            setattr(self, key, grow(getattr(self, key)))
        self.d[self.d == 0] = 1.0
        self.scale[self.scale == 0] = 1.0
        self.size_len[self.size_len == 0] = 1.0
        self.parts = {k: grow(v) for k, v in self.parts.items()}
        others = np.setdiff1d(np.arange(b), rows)
        self.parts["trans"][others] = np.eye(3)
        self.parts["turns"][others] = np.eye(3)
        return self

    def read(self, table, keep, only=None):
        """Per segment: mean normalized velocity, the set that explains it (for the shots
        ``only`` (B,) bool marks, when given: the others read as nothing)."""
        shot, first, end, _ = table
        s = len(shot)
        b, n, _ = self.norm.shape
        pair_seg = _pair_segments(table, b, n)
        flat = pair_seg.ravel()
        w = keep.ravel().astype(float)
        # translations in the basis of each segment's first pair: the basis is fixed over
        # the segment, so the mean of the per-pair coefficients is the basis applied to
        # the mean velocity (m/s; arcs and cranes: their turn of the mean offset)
        start = shot * n + first
        inv = _inverse3(self.parts["trans"].reshape(-1, 3, 3)[start])  # (S, 3, 3)
        speed = M.NORMAL_PACE["forward"] * self.size_len[shot]  # all three: subject lengths/s
        # the five means in one pass: step, rel (3 each), norm, arc, crane (7 each)
        means, _ = _seg_mean(np.concatenate([self.parts["step"].reshape(-1, 3), self.parts["rel"].reshape(-1, 3),
                                             self.norm.reshape(-1, 7), self.arc.reshape(-1, 7),
                                             self.crane.reshape(-1, 7)], -1), flat, w, s)
        m_step, m_rel, mean_v, arc, crane = np.split(means, [3, 6, 13, 20], -1)
        x_h0 = self.parts["x_h"].reshape(-1, 3)[start]
        up = np.array([0.0, 1.0, 0.0])
        mean_v[:, :3] = np.einsum("sij,sj->si", inv, m_step) / speed[:, None]
        arc[:, :3] = np.einsum("sij,sj->si", inv, _cross(np.broadcast_to(up, m_rel.shape), m_rel)) * (
            np.radians(M.NORMAL_PACE["azimuth"]) / speed[:, None])
        crane[:, :3] = np.einsum("sij,sj->si", inv, -_cross(x_h0, m_rel)) * (
            np.radians(M.NORMAL_PACE["elevation"]) / speed[:, None])
        # shake left in a segment's mean velocity: the difference of two shake offsets
        # (start and end) over its duration
        seconds = np.maximum(end - first, 1) / self.fps
        noise = np.sqrt(2.0) * self.amp[shot] / seconds[:, None]
        last = shot * n + end - 1
        rel = self.parts["rel"].reshape(-1, 3)
        r1 = rel[last] + self.parts["step"].reshape(-1, 3)[last] / self.fps
        # where the pivot stands still in this frame (a moving subject's pivot walks on in
        # the world and in the frames of turns after it)
        metres = np.where(self.still_pivot[shot], speed * seconds, np.inf)
        basis = self.parts["trans"].reshape(-1, 3, 3)[start]
        radial = (rel[start], r1, basis, metres)
        still = self.still_pivot[shot]
        orbit = (basis, inv, np.where(still, np.radians(M.NORMAL_PACE["azimuth"]) * seconds, 0.0),
                 np.where(still, np.radians(M.NORMAL_PACE["elevation"]) * seconds, 0.0))
        if only is None:
            mask, coef, res = explain(mean_v, arc, crane, noise, radial, orbit)
        else:
            sel = np.flatnonzero(only[shot])
            mask = np.zeros((s, len(AXES)), bool)
            coef = np.zeros((s, len(AXES)))
            res = np.linalg.norm(mean_v, axis=-1)
            mask[sel], coef[sel], res[sel] = explain(mean_v[sel], arc[sel], crane[sel], noise[sel],
                                                     tuple(a[sel] for a in radial),
                                                     tuple(a[sel] for a in orbit))
        return dict(mean_v=mean_v, arc=arc, crane=crane, mask=mask, coef=coef, res=res)


def _replace_shots(table, result, rows, sub, got):
    """The segment table and readings with shots ``rows`` replaced by ``sub`` / ``got`` (a
    table and readings of those shots alone, numbered 0..len(rows)-1), in shot order."""
    old = ~np.isin(table[0], rows)
    shot = np.concatenate([table[0][old], rows[sub[0]]])
    order = np.lexsort((np.concatenate([table[3][old], sub[3]]), shot))
    new_table = tuple(np.concatenate([a[old], b_])[order] for a, b_ in zip(table, (rows[sub[0]],) + sub[1:]))
    out = {}
    for key, val in result.items():
        if key == "names":
            both = [v for v, o in zip(val, old) if o] + list(got[key])
            out[key] = [both[i] for i in order]
        else:
            out[key] = np.concatenate([val[old], got[key]])[order]
    return new_table, out


def _pair_segments(table, b, n):
    """Segment id (B, N) of every pair (segments tile each shot's pairs in order)."""
    shot, first, end, _ = table
    return np.repeat(np.arange(len(shot)), end - first).reshape(b, n)


def read_segments(position, rotation, focal_mm, sensor_mm, fps, subject=None,
                  roi_offset=None, scene_depth=None) -> list[dict]:
    """Read B paths as v2 shots -> one dict a shot: ``segments`` (each ``first``, ``last``
    (frames), ``cut``, ``names`` (movement names), ``pace``, ``speed``, ``amount`` (dict),
    ``duration_s``, ``rates`` (axis -> normal paces)), ``style``, ``jitter`` and ``pivot``
    ("subject", "convergence" or "ahead").

    ``scene_depth`` (scalar or (B,), the path's own units; paths without a subject only):
    how far away what the camera films is, where the file says (``scene_depth_m``, e.g.
    MonST3R's normalized scenes) or the user does. The point ahead is put that far, and the
    reference person stands as far as they would at ``FALLBACK_DISTANCE_M``: translations
    are read against that depth instead of metres. None: the path is in metres."""
    position = np.asarray(position, float)
    world_from_cam = quat_to_matrix(np.asarray(rotation, float))
    b, t = position.shape[:2]
    n = t - 1
    focal = np.broadcast_to(np.asarray(focal_mm, float), (b, t))
    logf = np.log(focal)
    forward = -world_from_cam[..., :, 2]
    sensor = np.asarray(sensor_mm, float)
    if subject is not None:
        offset = np.zeros((b, t, 3)) if roi_offset is None else np.asarray(roi_offset, float)
        if offset.ndim == 2:
            offset = np.broadcast_to(offset[:, None], (b, t, 3))
        pivot = subject.to_world(np.broadcast_to(offset[:, :1], (b, t, 3)))
        size_len = M.subject_length(subject.size[:, 0])
        pivot_kind = np.full(b, "subject", object)
    else:
        point, ok = convergence_point(position, forward)
        depth = np.broadcast_to(np.asarray(FALLBACK_DISTANCE_M if scene_depth is None else scene_depth,
                                           float), (b,))
        ahead = position + depth[:, None, None] * forward
        pivot = np.where(ok[:, None, None], np.broadcast_to(point[:, None], (b, t, 3)), ahead)
        # no subject: the reference person, at the scene's depth as at FALLBACK_DISTANCE_M
        size_len = M.REFERENCE_LENGTH_M * depth / FALLBACK_DISTANCE_M
        pivot_kind = np.where(ok, "convergence", "ahead")
    d0 = np.maximum(np.linalg.norm(position - pivot, axis=-1), 1e-9)
    cut = detect_cuts(position, world_from_cam, logf, d0[:, :-1])
    if subject is not None and cut.any():
        # each setup is read about its own ROI centre (that of its first frame)
        setup = np.concatenate([np.zeros((b, 1), int), np.cumsum(cut, 1)], 1)
        first_of = np.zeros((b, t), int)
        for k in range(b):
            starts = np.concatenate([[0], np.flatnonzero(cut[k]) + 1])
            first_of[k] = starts[setup[k]]
        off = np.take_along_axis(offset, first_of[..., None], 1)
        pivot = subject.to_world(off)
    keep = ~cut

    world = _Frame(position, world_from_cam, logf, pivot, fps, cut, size_len,
                   still_pivot=pivot_kind != "ahead")  # the point ahead goes with the camera
    moving_subject = np.zeros(b, bool)
    carried = aimed = pan_after = None
    if subject is not None:
        moving_subject = (np.linalg.norm(subject.center - subject.center[:, :1], axis=-1).max(-1)
                          / np.maximum(d0[:, 0], 1e-9)) > 0.05
        world.still_pivot &= ~moving_subject
        if moving_subject.any():
            # only the shots whose subject moves have frames of their own
            m = np.flatnonzero(moving_subject)
            sub = subject.subset(m)
            # carried with the subject's heading smoothed over CARRY_SMOOTH_S: a camera
            # carried with a weaving subject does not mirror every swing of its yaw
            sub = SubjectArrays(sub.center, sub.size, gaussian_filter1d(
                np.unwrap(sub.yaw, axis=1), CARRY_SMOOTH_S * fps, axis=1, mode="nearest"),
                sub.abox_offset, sub.abox_size)
            cpos, crot = _carried(position[m], world_from_cam[m], sub)
            rs = sub.world_from_subject()
            to0 = np.einsum("bij,btkj->btik", rs[:, 0], rs)
            cpivot = sub.center[:, :1] + np.einsum("btij,btj->bti", to0, pivot[m] - sub.center)
            carried = _Frame(cpos, crot, logf[m], cpivot, fps, cut[m], size_len[m]).expand(m, b)
            follow = sight_turn(position[m], pivot[m], fps)
            # turns relative to the sight line's (pan and tilt after the subject), and to its
            # pan alone (a fixed camera that only pans after it, as an operator on a head)
            aimed = tuple(world.following(m, f, cut[m]).expand(m, b)
                          for f in (follow, follow * np.array([0.0, 1.0, 0.0])))
    # change points: each segment in whichever frame of reference and basis explains it
    # best. Translations along the world's fixed axes (turns as in the camera basis); where
    # the pivot stands still (a still subject, the point the views converge on) the polar
    # rates about it (distance, azimuth, elevation, turns relative to the sight line: an
    # arc, and an arc with a dolly, are straight lines there), else the camera basis. For
    # a moving subject: its carried frame in the camera basis, fixed axes and polar form,
    # and turns relative to the operator's pan after it. (The camera basis of a still
    # pivot and the turns relative to the full pan and tilt after a moving one won no
    # shots the others did not: the round trip's count rose without them.)
    lin = 1.0 / (M.NORMAL_PACE["forward"] * np.asarray(size_len, float))[:, None, None]

    def fixed_axes(fr):  # translations along the world's axes, turns as in the camera basis
        return np.concatenate([fr.parts["step"] * lin, fr.norm[..., 3:]], -1)

    def polar(fr, rows, pos, rot, piv):  # the frame ``fr`` (of shots ``rows``) in polar form
        # the turns left after the sight line's, about world up, the horizontal right and
        # the view axis (the rates of the yaw, pitch and roll angles): a tilt with a dutch
        # turns about the horizontal, not about the rolling camera's own X
        omega = (rotation_steps(rot) * fps - sight_turn(pos, piv, fps)) * ~cut[rows][..., None]
        z_cam = rot[:, :-1, :, 2]
        up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), z_cam.shape)
        turns = _solve3(np.stack([up, fr.parts["x_h"], z_cam], -1), omega)
        rel = np.concatenate([turns / fr.scale[..., 3:6], fr.norm[..., 6:]], -1)
        out = np.zeros((b, n, 7))
        out[rows] = polar_velocities(pos, piv, rel, size_len[rows], fps, cut[rows])
        return out

    still = world.still_pivot
    signals = [(fixed_axes(world), ~moving_subject), (world.norm, ~moving_subject & ~still)]
    if still.any():
        rows = np.flatnonzero(still)
        signals.append((polar(world.take(rows), rows, position[rows], world_from_cam[rows], pivot[rows]), still))
    if carried is not None:
        m = np.flatnonzero(moving_subject)
        # the operator's pan only: the sight line's turn about world +Y, which is the turn
        # basis's first column, so it comes off the yaw channel alone
        pan_after = np.zeros((b, n))
        pan_after[m] = follow[..., 1] * ~cut[m]
        signals += [(carried.norm, moving_subject), (fixed_axes(carried), moving_subject),
                    (aimed[1].norm, moving_subject),
                    (polar(carried.take(m), m, cpos, crot, cpivot), moving_subject)]
    rho = np.where(pivot_kind == "subject", RHO, RHO_FREE)
    weighted = weigh_signals(signals, fps)
    starts = change_points(signals, cut, fps, rho, weighted)
    # on a path without a subject (tracked footage: no planned easing) the camera standing
    # nearly still for MIN_HOLD_S is a hold of its own, however cheaply a slow move's tail
    # would absorb it (a planned slow move's eased ends are that slow for longer)
    if subject is None:
        still = np.linalg.norm(gaussian_filter1d(world.norm, SMOOTH_S * fps, axis=1, mode="nearest"),
                               axis=-1) < STILL_SPEED
        starts = _split_still(starts, still, fps)

    # read, merge neighbours that read the same, read those shots again: each pass only
    # removes boundaries, so this ends
    table = _segment_table(starts, n)
    result = _read_table(table, starts, world, carried, moving_subject, subject, position,
                         pivot, keep, fps, n, aimed)
    protect = set()
    if subject is None:  # tracked footage: a change of course is a beat (``_split_courses``)
        def read_windows(rows, win_starts):
            return _read_table(_segment_table(win_starts, n), None, world.take(rows), None,
                               moving_subject[rows], None, position[rows], pivot[rows], keep[rows], fps, n)

        new, protect = _split_courses(starts, result, table, read_windows, weighted, rho, n, fps,
                                      world.amp, cut)
        rows = np.array([i for i in range(b) if new[i] != list(starts[i])], int)
        if len(rows):
            starts = new
            sub = _segment_table([new[i] for i in rows], n)
            table, result = _replace_shots(table, result, rows, sub, read_windows(rows, [new[i] for i in rows]))
    changed = None  # the shots read again by the last pass (None: all, the first time)
    while True:
        merged = _merge_same(starts, table, result["names"], cut)
        merged = _merge_related(merged, starts, result["names"], cut, weighted, rho, n, changed,
                                protect)
        rows = np.array([i for i in range(b) if merged[i] != starts[i]], int)
        changed = sorted(set(rows.tolist()))
        starts = merged
        if not len(rows):
            break
        sub = _segment_table([merged[i] for i in rows], n)
        got = _read_table(sub, None, world.take(rows), None if carried is None else carried.take(rows),
                          moving_subject[rows], None if subject is None else subject.subset(rows),
                          position[rows], pivot[rows], keep[rows], fps, n,
                          None if aimed is None else tuple(a.take(rows) for a in aimed))
        table, result = _replace_shots(table, result, rows, sub, got)
    return _assemble(table, result, cut, world, keep, focal, sensor, fps, t, pivot_kind, carried,
                     aimed, pan_after)


def _split_still(starts, still, fps):
    """Segment starts with a boundary added at both ends of every still run (B, N) of at
    least ``MIN_HOLD_S`` (ends nearer than ``MIN_SEGMENT_S`` to a boundary are left out)."""
    b, n = still.shape
    min_hold = max(2, int(round(MIN_HOLD_S * fps)))
    gap = min_segment_pairs(fps)
    out = []
    for k in range(b):
        st = list(starts[k])
        edges = np.flatnonzero(np.diff(np.concatenate([[0], still[k].astype(np.int8), [0]])))
        for a, e in zip(edges[::2], edges[1::2]):
            if e - a < min_hold:
                continue
            for x in (int(a), int(e)):
                if 0 < x < n and min(abs(x - y) for y in st + [n]) >= gap:
                    st.append(x)
        out.append(sorted(st))
    return out


#: the axes the camera travels along (a change of course between them makes a beat of
#: tracked footage, ``_split_courses``); the rest turn it (or zoom) where it stands
TRAVEL = [i for i, a in enumerate(AXES) if a not in TURNS]
#: ... read over windows of the shortest segment, a course held for this many windows in a
#: row on each side of the change (a move's eased first and last not counted)
COURSE_RUN = 2
#: ... and its direction (the runs' mean velocities over every channel, turns included, in
#: normal paces) turning by this much (deg): three times the share of a mean a reading may
#: miss by (``FIT_REL``, about 7 deg), so two readings of one course do not pass for two
COURSE_TURN = float(np.degrees(np.arctan(3.0 * FIT_REL)))
#: ... and the change in the mean velocity this many times the shake the two means keep
COURSE_CLEAR = 10.0
#: a move's first (last) window eases in (out) where its mean speed is under this share of
#: the next (previous) window's: a smoothstep beat of 2-8 s averages 0.35-0.45 of the next
#: over its first 0.4 s; DataDoP case 1's first window 0.48
COURSE_EASE = 0.7


def _course_turns(u0, u1, seconds0, seconds1, amp) -> bool:
    """Whether two stretches' mean velocities (7,) in normal paces, over ``seconds0`` and
    ``seconds1``, are two courses: their directions ``COURSE_TURN`` apart or more, and
    their difference ``COURSE_CLEAR`` times the shake (``amp`` (7,), ``_Frame.amp``) that
    two such means keep (``_Frame.read``'s noise model) or more."""
    cos = u0 @ u1 / max(np.linalg.norm(u0) * np.linalg.norm(u1), 1e-12)
    turn = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    shake = np.sqrt(2.0) * np.linalg.norm(amp) * np.hypot(1.0 / seconds0, 1.0 / seconds1)
    return bool(turn >= COURSE_TURN and np.linalg.norm(u1 - u0) >= COURSE_CLEAR * shake)


def _split_courses(starts, result, table, read_windows, weighted, rho, n, fps, amp, cut):
    """Starts of paths without a subject with a boundary added where a move's course
    changes, and the boundaries between two courses that ``_merge_related`` must leave.

    Tracked footage blends one beat into the next: DataDoP's case 1 arcs right (moving
    right while it yaws left) for a second, and its yaw fades as it goes on right and
    forward (a truck with a dolly); one move with one easing fits that within the
    segmenter's tolerance, so its costs alone read one compound move. So each move long
    enough for two runs (below) is read over consecutive windows of ``MIN_SEGMENT_S``:
    where its travel (the senses of the ``TRAVEL`` axes; an arc or a crane is travel with
    a turn back to the pivot, so a pan that fades on a truck makes an arc a truck) holds
    one value for ``COURSE_RUN`` windows or more, not counting the move's first and last
    where they ease in and out (``COURSE_EASE``), and then another for as many, and the
    two runs are two courses (``_course_turns``), a boundary goes between them, at the
    frame the segmenter's own cost (``piece_cost_any``) prefers. A boundary the costs found between
    two moves of two courses (by the same test) is kept as well: the two sides often share
    an axis (the dolly under a truck that fades), which the related-merge would take for
    one motion going on. A roll, or a pan or tilt on a dolly, that fades while the camera
    keeps its course is left to the costs (E.T. KAeAqaA0Llg's roll settles half way
    through what its caption calls one truck).

    ``result``, ``table``: the first reading of ``starts`` (``_read_table``, the
    ``_segment_table``); ``read_windows(rows, window_starts)`` reads shots ``rows`` over
    per-row starts the same way; ``amp`` (B, 7): each shot's shake (``_Frame.amp``);
    ``cut`` (B, N). Returns the new starts and the set of (shot, frame)
    boundaries to keep."""
    size = min_segment_pairs(fps)  # a window: the shortest segment
    shot, first, end, _ = table
    names = result["names"]

    def course_of(res, j):  # the travel axes' senses (0: not moving along it)
        return tuple(np.where(res["mask"][j, TRAVEL], np.sign(res["coef"][j, TRAVEL]), 0).astype(int))

    protect = set()
    for j in range(1, len(shot)):
        k, x = int(shot[j]), int(first[j])
        if (shot[j - 1] != k or cut[k, x - 1] or ("static",) in (names[j - 1], names[j])
                or course_of(result, j - 1) == course_of(result, j)):
            continue
        if _course_turns(result["mean_v"][j - 1], result["mean_v"][j], (end[j - 1] - first[j - 1]) / fps,
                         (end[j] - first[j]) / fps, amp[k]):
            protect.add((k, x))
    # the moves two runs fit in: COURSE_RUN windows each, and the move's first and last
    long = [j for j in range(len(shot))
            if names[j] != ("static",) and end[j] - first[j] >= (2 * COURSE_RUN + 2) * size]
    if not long:
        return starts, protect
    # one row per shot with such a move: its long moves in windows (the last takes the
    # remainder), the rest as it is
    rows, row_starts, owner = [], [], []  # owner: per window, its segment j, or -1
    for k in sorted({int(shot[j]) for j in long}):
        ws = []
        for j in np.flatnonzero(shot == k):
            a, e = int(first[j]), int(end[j])
            w = list(range(a, e - size + 1, size)) if j in long else [a]
            ws += w
            owner += [int(j) if j in long else -1] * len(w)
        rows.append(k)
        row_starts.append(ws)
    got = read_windows(np.array(rows), row_starts)
    wt = _segment_table(row_starts, n)
    seconds = np.maximum(wt[2] - wt[1] - 2 * TRIM, 1) / fps  # TRIM pairs left out either side
    spans: dict[int, list] = {}  # segment j -> [(lo, hi)] frames a boundary may go between
    i = 0
    while i < len(owner):
        j, m = owner[i], 1
        while i + m < len(owner) and owner[i + m] == j and wt[0][i + m] == wt[0][i]:
            m += 1
        if j >= 0:
            runs = []  # runs of one course: [course, first window, count]
            for w in range(i, i + m):
                c = course_of(got, w)
                if runs and runs[-1][0] == c:
                    runs[-1][2] += 1
                else:
                    runs.append([c, w, 1])
            # a run does not count the move's first or last window where that eases in
            # or out (under COURSE_EASE x the speed of the window beside it): at a
            # fraction of its pace a beat reads fewer axes (each under AXIS_MIN)
            speed = np.linalg.norm(got["mean_v"][i:i + m], axis=-1)
            ease_in = int(speed[0] < COURSE_EASE * speed[1])
            ease_out = int(speed[-1] < COURSE_EASE * speed[-2])
            held = [r for r in runs
                    if r[2] - ease_in * (r[1] == i) - ease_out * (r[1] + r[2] == i + m) >= COURSE_RUN]
            for r0, r1 in zip(held, held[1:]):
                if r0[0] == r1[0]:
                    continue
                w0, w1 = slice(r0[1], r0[1] + r0[2]), slice(r1[1], r1[1] + r1[2])
                u0 = np.average(got["mean_v"][w0], axis=0, weights=seconds[w0])
                u1 = np.average(got["mean_v"][w1], axis=0, weights=seconds[w1])
                if _course_turns(u0, u1, seconds[w0].sum(), seconds[w1].sum(), amp[int(shot[j])]):
                    # about the end of the first run to the start of the second
                    spans.setdefault(j, []).append((int(wt[2][w0.stop - 1]) - size // 2,
                                                    int(wt[1][w1.start]) + size // 2))
        i += m
    out = [list(st) for st in starts]
    for j, found in spans.items():
        k, a, e = int(shot[j]), int(first[j]), int(end[j])
        last = a
        for lo, hi in found:
            lo, hi = max(lo, last + size), min(hi, e - size)
            if hi < lo:
                continue
            ks = np.arange(lo, hi + 1)
            z = np.full(len(ks), k)
            c1, _ = piece_cost_any(weighted, z, np.full(len(ks), last), ks, rho)
            c2, _ = piece_cost_any(weighted, z, ks, np.full(len(ks), e), rho)
            last = int(ks[np.argmin(c1 + c2)])
            out[k].append(last)
            protect.add((k, last))
        out[k] = sorted(set(out[k]))
    return out, protect


def _read_table(table, starts, world, carried, moving_subject, subject, position, pivot, keep,
                fps, n, aimed=None):
    shot, first, end, _ = table
    s = len(shot)
    if TRIM:
        # the TRIM pairs either side of a boundary without a cut are left out of the means:
        # a boundary a frame off puts one pair of the neighbour's move (or its start's jerk)
        # into a segment, and one pair at a carried move's speed outweighs a hold's tolerance
        keep = keep.copy()
        inner = np.flatnonzero((first > 0) & keep[shot, np.maximum(first - 1, 0)])
        for d in range(TRIM):
            keep[shot[inner], np.minimum(first[inner] + d, keep.shape[1] - 1)] = False
            keep[shot[inner], first[inner] - 1 - d] = False
    rw = world.read(table, keep)
    frame_of = np.zeros(s, int)  # 0 world, 1 subject frame, 2 ride, 3 turns with the sight line (4: its pan)
    mask, coef, mean_v = rw["mask"].copy(), rw["coef"].copy(), rw["mean_v"].copy()
    if carried is not None:
        rc = carried.read(table, keep, moving_subject)
        ra = aimed[0].read(table, keep, moving_subject)
        moves_axes = [_AX[a] for a in AXES if a not in TURNS]

        def fixed_point(r):  # a set of turns only explaining the segment, or a hold
            return ~r["mask"][:, moves_axes].any(-1) & (
                (r["res"] <= FIT_ABS + FIT_REL * np.linalg.norm(r["mean_v"], axis=-1))
                | ~r["mask"].any(-1))

        # a turn that keeps a moving subject framed is no move of its own: of the fixed
        # point readings — in the world, with the operator's pan after the subject taken
        # off, or with the pan and tilt after it — the one with the fewest axes; on a tie
        # the pan-relative one, then the pan-and-tilt one, then the world's (a pan is how
        # far the subject moves across the view: a camera panning right after a subject
        # that runs left faster still pans right)
        cands = [rw, aimed[1].read(table, keep, moving_subject), ra]
        n_axes = np.stack([np.where(fixed_point(r), r["mask"].sum(-1), np.inf) for r in cands])
        n_axes[1:, ~moving_subject[shot]] = np.inf
        n_axes = n_axes + np.array([0.2, 0.0, 0.1])[:, None]  # the order on a tie
        pick = np.argmin(n_axes, 0)
        world_ok = np.isfinite(n_axes.min(0))
        use_a = world_ok & (pick > 0)
        for c in range(1, len(cands)):
            sel = world_ok & (pick == c)
            for key, arr in (("mask", mask), ("coef", coef), ("mean_v", mean_v)):
                arr[sel] = cands[c][key][sel]
        use_c = moving_subject[shot] & ~world_ok
        ride = use_c & ~rc["mask"].any(-1)
        frame_of = np.where(ride, 2, np.where(use_c, 1, np.where(use_a, 3, 0)))
        frame_of = np.where(use_a & (pick == 1), 4, frame_of)  # turns after the operator's pan
        for key, arr in (("mask", mask), ("coef", coef), ("mean_v", mean_v)):
            arr[use_c] = rc[key][use_c]
    # follow (behind the subject's travel) or track
    behind = np.zeros(s, bool)
    if subject is not None:
        vel = np.gradient(subject.center, axis=1)[..., [0, 2]]
        off = (position - subject.center)[..., [0, 2]]
        cosb = np.sum(vel * off, -1) / np.maximum(np.linalg.norm(vel, axis=-1) * np.linalg.norm(off, axis=-1), 1e-12)
        pair_seg = _pair_segments(table, *keep.shape)
        mean_cos, _ = _seg_mean(cosb[:, :-1].reshape(-1, 1), pair_seg.ravel(), np.ones(pair_seg.size), s)
        behind = mean_cos[:, 0] < np.cos(np.radians(M.BEHIND_MIN_DEG))
    # on a path without a subject (tracked footage, as the still runs): a reframe, turns
    # only, smaller and slower than the language's smallest words (DRIFT x "slight" and x
    # "slow" on every axis), is part of a hold. With a subject the turn is read as the
    # move it is (and v1's single-name reading of it stands, ``shot_v2``)
    if subject is None:
        drift = _drift(mask, coef, (first, end), fps)
        mask[drift] = False
        coef[drift] = 0.0
    names = []
    for j in range(s):
        if frame_of[j] == 2:
            names.append(("follow",) if behind[j] else ("track",))
            continue
        names.append(set_names(mask[j], coef[j]))
    return dict(names=names, mask=mask, coef=coef, mean_v=mean_v, frame_of=frame_of)


#: a turn under this share of both the smallest amount word ("slight") and the slowest pace
#: ("slow") of its axis, with no other move beside it, is a hold's drift (an operator's
#: reframe), not a move of its own
DRIFT = 0.75
_DRIFT_AXES = ("yaw", "pitch", "roll")


def _drift(mask, coef, bounds, fps) -> np.ndarray:
    """(S,) segments whose set is turns only (pan, tilt, roll), each under DRIFT x its
    axis' slowest pace and DRIFT x its smallest amount word."""
    first, end = bounds
    dur = (np.asarray(end) - np.asarray(first)) / fps
    turn_ix = [_AX[a] for a in _DRIFT_AXES]
    others = np.ones(len(AXES), bool)
    others[turn_ix] = False
    out = mask[:, turn_ix].any(-1) & ~mask[:, others].any(-1)
    slow = M.PACE_FACTOR["slow"]
    for a in _DRIFT_AXES:
        i = _AX[a]
        rate = np.abs(coef[:, i])
        deg = rate * M.NORMAL_PACE[a] * dur
        small = (rate < DRIFT * slow) & (deg < DRIFT * M.AMOUNT[M.AXIS_AMOUNT[a]]["slight"])
        out &= ~mask[:, i] | small
    return out


def set_names(mask, coef) -> tuple[str, ...]:
    """Movement names of a set of axes (mask (9,), signed normal paces (9,)), in the order of
    ``vocabulary.MOVEMENT_AXES``; the forward + focal pair of a dolly-zoom is its one name."""
    used = {(AXES[i], int(np.sign(coef[i]))) for i in np.flatnonzero(mask) if coef[i] != 0}
    if not used:
        return ("static",)
    out = []
    for pair, name in PAIR_NAME.items():
        if pair <= used:
            out.append(name)
            used -= pair
    order = {a: i for i, a in enumerate(V.MOVEMENT_AXES)}
    out += [AXIS_NAME[u] for u in sorted(used, key=lambda u: order[u[0]])]
    return tuple(out)


def _merge_same(starts, table, names, cut):
    """Drop the boundaries (not cuts) between neighbours that read the same set."""
    out = []
    j = 0
    for b, st in enumerate(starts):
        keep = [st[0]]
        prev = names[j]
        j += 1
        for x in st[1:]:
            cur = names[j]
            j += 1
            is_cut = x > 0 and cut[b, x - 1]
            if cur == prev and not is_cut:
                continue
            keep.append(x)
            prev = cur
        out.append(keep)
    return out


#: a boundary (not a cut) between neighbours whose sets share a movement (an axis in the
#: same sense) stays only if it saves more than this share of a move's penalty
RELATED_KEEP = 0.5


def _related(a: tuple, b: tuple) -> bool:
    """Whether two readings' movement sets share an axis in the same sense (holds: no)."""
    axes = [{ax for n in names for ax in V.MOVEMENT_AXIS[n]} for names in (a, b)]
    return bool(axes[0] & axes[1])


def _merge_related(merged, starts, names, cut, weighted, rho, n, only=None, protect=frozenset()):
    """Drop the boundaries of ``merged`` (not cuts) between neighbours that share a
    movement and whose split saves less than ``RELATED_KEEP`` of a move's penalty in the
    segmenter's own costs: the same motion going on, with an axis gained or lost, is where
    shake or a path that bends in every frame of reference most often puts an extra
    boundary (the round trip: 45 of its 85 extra boundaries, 214 of its 2,297 true
    ones). Only boundaries ``starts`` had between two read segments are weighed (``names``
    by ``starts``' segments); those ``_merge_same`` dropped stay dropped. One boundary of
    two adjacent candidates per pass (the caller reads again and repeats); ``only``: the
    shots to weigh (default all); ``protect``: (shot, frame) boundaries never dropped."""
    name_of = {}
    j = 0
    for k, st in enumerate(starts):
        for x in st:
            name_of[(k, x)] = names[j]
            j += 1
    cand = []  # (shot, index in merged[k]) of each boundary to weigh
    for k in range(len(merged)) if only is None else only:
        st = merged[k]
        for i in range(1, len(st)):
            x = st[i]
            if cut[k, x - 1] or (k, x) in protect or (k, st[i - 1]) not in name_of or (k, x) not in name_of:
                continue
            if _related(name_of[(k, st[i - 1])], name_of[(k, x)]):
                cand.append((k, i))
    if not cand:
        return merged
    shot = np.array([k for k, _ in cand])
    ends = [list(merged[k]) + [n] for k, _ in cand]
    a = np.array([e[i - 1] for e, (_, i) in zip(ends, cand)])
    x = np.array([e[i] for e, (_, i) in zip(ends, cand)])
    z = np.array([e[i + 1] for e, (_, i) in zip(ends, cand)])
    m = len(cand)
    cost, beta = piece_cost_any(weighted, np.tile(shot, 3), np.concatenate([a, a, x]),
                                np.concatenate([z, x, z]), rho)
    gain = (cost[:m] - cost[m:2 * m] - cost[2 * m:]) / beta[:m]
    out = [list(st) for st in merged]
    dropped = set()
    for (k, i), g in sorted(zip(cand, gain), key=lambda c: c[1]):
        if g >= RELATED_KEEP or (k, i - 1) in dropped or (k, i + 1) in dropped:
            continue
        dropped.add((k, i))
    for k, i in sorted(dropped, reverse=True):
        del out[k][i]
    return out


def _fit_profiles(values, tau, seg_id, w, s):
    """Best easing (S,) of per-pair speeds ``values`` (P,) along each segment's direction,
    and the fitted rate of every pair under it (P,)."""
    res, fits = [], []
    for rate_fn in PROFILE_RATE:
        g = rate_fn(tau)
        a = np.bincount(seg_id, w * g * values, minlength=s) / np.maximum(
            np.bincount(seg_id, w * g * g, minlength=s), 1e-12)
        fit = a[seg_id] * g
        res.append(np.bincount(seg_id, w * (values - fit) ** 2, minlength=s))
        fits.append(g)
    best = np.argmin(np.stack(res, -1), -1)
    return best, np.stack(fits, -1)[np.arange(len(tau)), best[seg_id]]


def _row_quantile(x, q):
    """The q-quantile of each row of x (R, N) over its non-NaN entries (each row has one),
    linear between order statistics as ``np.nanquantile`` (which loops over rows)."""
    k = np.sum(~np.isnan(x), -1)
    srt = np.sort(np.where(np.isnan(x), np.inf, x), -1)
    pos = q * (k - 1)
    lo = np.floor(pos).astype(int)
    hi = np.minimum(lo + 1, k - 1)
    r = np.arange(len(x))
    return srt[r, lo] + (pos - lo) * (srt[r, hi] - srt[r, lo])


def _shake(values, tau, rate, seg_id, w, s, order=None):
    """What is left of per-pair rates ``values`` (P, C) after fitting, per segment, the
    segment's easing rate and a polynomial in time of ``order`` (P,) (default 3: slow drift
    the plan may hold, a ride's smoothed heading, a subject's turns): the shake above
    ~1 / segment length."""
    order = np.full(len(tau), 3) if order is None else order
    basis = np.stack([rate, np.ones_like(tau), tau * (order >= 1), tau * tau * (order >= 2),
                      tau ** 3 * (order >= 3)], -1)  # (P, 5)
    q = basis.shape[1]
    ws = sparse.csr_matrix((w, (seg_id, np.arange(len(seg_id)))), shape=(s, len(seg_id)))
    gram = np.asarray(ws @ (basis[:, :, None] * basis[:, None, :]).reshape(-1, q * q)).reshape(s, q, q)
    c_n = values.shape[1]
    rhs = np.asarray(ws @ (basis[:, :, None] * values[:, None, :]).reshape(-1, q * c_n)).reshape(s, q, c_n)
    coef = np.linalg.solve(gram + 1e-9 * np.eye(q), rhs)  # (S, q, C)
    return values - np.einsum("pq,pqc->pc", basis, coef[seg_id])


def _assemble(table, result, cut, world, keep, focal, sensor, fps, t, pivot_kind, carried=None,
              aimed=None, aimed_pan=None):
    """The readings of every shot: ``aimed_pan`` (B, N) is the operator's pan after a
    moving subject (rad/s about +Y), zero where the subject stands still."""
    shot, first, end, k = table
    s = len(shot)
    b, n = keep.shape
    pair_seg = _pair_segments(table, b, n).ravel()
    w = keep.ravel().astype(float)
    idx = np.arange(n)[None].repeat(b, 0).ravel()
    length = (end - first)[pair_seg]
    tau = (idx - first[pair_seg] + 0.5) / np.maximum(length, 1)
    # speed profile along each segment's mean direction
    direction = _unit(result["mean_v"])
    along = np.einsum("pc,pc->p", world.norm.reshape(-1, 7), direction[pair_seg])
    profile, rate = _fit_profiles(along, tau, pair_seg, w, s)
    # style: the rotation velocity the planned motion does not explain, over the vertical
    # FOV, in the frame each segment is read in (a carried move turns with its subject)
    turn_rates = world.coef.reshape(-1, 7)[:, 3:6]
    edge = np.minimum(idx - first[pair_seg], end[pair_seg] - 1 - idx) >= 2
    vfov = 2 * np.arctan(sensor[1] / (2 * focal[:, :-1].ravel()))
    # a still subject's shot holds no drift but the plan's: a line at most (a cubic would
    # absorb much of steadicam's 0.3-1 Hz float on short segments)
    moving = np.zeros(b, bool) if aimed_pan is None else np.abs(aimed_pan).max(-1) > 0
    order = np.where(np.repeat(moving, n), 3, SHAKE_ORDER_STILL)
    r2 = (np.linalg.norm(_shake(turn_rates, tau, rate, pair_seg, w, s, order), axis=-1) / vfov) ** 2
    if carried is not None:
        # around a moving subject: the frame each segment is read in, or, where it leaves
        # less, the one with the operator's pan after the subject taken off (a fixed
        # camera's tilt does not follow the subject)
        frame_of = result["frame_of"][pair_seg]
        read_in = np.where(np.isin(frame_of, (1, 2))[:, None], carried.coef.reshape(-1, 7)[:, 3:6], turn_rates)
        read_in = np.where((frame_of == 3)[:, None], aimed[0].coef.reshape(-1, 7)[:, 3:6], read_in)
        read_in = np.where((frame_of == 4)[:, None], aimed[1].coef.reshape(-1, 7)[:, 3:6], read_in)
        panned = turn_rates.copy()
        panned[:, 0] -= aimed_pan.ravel()
        wide = np.where(edge, w, 0.0)
        r2 = None
        for cand in (read_in, panned):  # per segment, the candidate that leaves less
            c_r2 = (np.linalg.norm(_shake(cand, tau, rate, pair_seg, w, s, order), axis=-1) / vfov) ** 2
            c_mean = np.bincount(pair_seg, wide * c_r2, minlength=s)
            if r2 is None:
                r2, mean = c_r2, c_mean
            else:
                r2 = np.where((c_mean < mean)[pair_seg], c_r2, r2)
                mean = np.minimum(mean, c_mean)
    use = (w > 0) & edge
    # robust: a low quantile of the squared residual (STYLE_QUANTILE, scaled to the mean for
    # 3-D Gaussian shake), so frames of misfit at a boundary or a subject's turn do not count
    # as shake
    jitter = np.zeros(b)
    r2s = np.where(use, r2, np.nan).reshape(b, n)
    have = use.reshape(b, n).any(-1)
    if have.any():
        jitter[have] = np.sqrt(_row_quantile(r2s[have], STYLE_QUANTILE) / _CHI2_Q)
    style = np.searchsorted(STYLE_EDGES, jitter)

    # amounts: turns in degrees, travel in metres and over the start distance, focal ratio
    d_pair = world.d.ravel()
    metres = np.stack([np.bincount(pair_seg, w * world.coef.reshape(-1, 7)[:, c] * d_pair, minlength=s)
                       for c in range(3)], -1) / fps
    d_start = world.d[shot, first]
    turns = np.stack([np.bincount(pair_seg, w * world.coef.reshape(-1, 7)[:, c], minlength=s)
                      for c in range(3, 7)], -1) / fps
    n_used = np.bincount(pair_seg, w, minlength=s) / fps
    coef = result["coef"]
    out = [dict(segments=[], style=V.STYLES[int(style[i])], jitter=float(jitter[i]),
                pivot=str(pivot_kind[i])) for i in range(b)]
    for j in range(s):
        names = result["names"][j]
        mask = result["mask"][j]
        frame0 = int(first[j])
        seg = {"first": frame0, "last": (int(end[j]) - 1) if end[j] < n else t - 1,
               "cut": bool(frame0 > 0 and cut[shot[j], frame0 - 1]), "names": names}
        dur_end = end[j] if end[j] < n else n
        seg["duration_s"] = float((dur_end - frame0) / fps)
        moving = names != ("static",) and names[0] not in ("follow", "track")
        rates = {AXES[i]: float(coef[j, i]) for i in np.flatnonzero(mask)}
        seg["rates"] = rates
        if moving and rates:
            pace_axes = [a for a in rates if not ("focal" in rates and "forward" in rates and a == "focal"
                                                  and any(nm in PAIR_NAME.values() for nm in names))]
            ratio = max(abs(rates[a]) for a in pace_axes)
            seg["pace"] = V.PACES[int(np.searchsorted(PACE_EDGES, ratio))]
            seg["pace_ratio"] = float(ratio)
            seg["speed"] = V.MOVEMENT_SPEEDS[int(profile[j])]
            amount = {}
            angles = {"yaw": turns[j, 0], "pitch": turns[j, 1], "roll": turns[j, 2]}
            for a in ("azimuth", "elevation"):
                if a in rates:
                    angles[a] = rates[a] * np.radians(M.NORMAL_PACE[a]) * n_used[j]
            ang = [abs(np.degrees(angles[a])) for a in angles if a in rates]
            if ang and max(ang) > 1e-3:
                amount["angle_deg"] = round(float(min(max(ang), M.MAX_ANGLE_DEG)), 2)
            dist = [abs(metres[j, i]) for i, a in enumerate(("forward", "lateral", "vertical")) if a in rates]
            if dist and max(dist) > 1e-9:
                amount["distance_m"] = round(float(max(dist)), 4)
                amount["distance_ratio"] = round(float(max(dist) / max(d_start[j], 1e-9)), 4)
            if "focal" in rates and abs(turns[j, 3]) > 1e-6:
                amount["zoom_ratio"] = round(float(np.exp(turns[j, 3])), 4)
            if amount:
                seg["amount"] = amount
        elif names == ("static",) and result["frame_of"][j] == 0:
            # what the hold turns in the world (deg, its largest net pan, tilt or roll): a
            # real hold drifts, and without a subject a reframe under DRIFT x "slight" reads
            # as part of it (``_drift``). A hold read after a moving subject has none: its
            # turn is the subject's
            seg["drift_deg"] = round(float(np.degrees(np.abs(turns[j, :3]).max())), 2)
        out[shot[j]]["segments"].append(seg)
    return out
