"""The batched simulator: low-level instructions + subject tracks -> camera trajectories.

Every array is batch-first, (B, T, ...) with B shots and T frames; the hot path loops only
over the movement families, the (few) easing names and fixed-point steps, never over shots
or frames.

``simulate`` is a short composition (docs/simulator.md, "Units"):

1. ``context.shot_context``: the frozen context — subject frames, both ROIs, the start
   setup solved at frame 0 (``framing.solve_setup``: macro then micro alignment) and, for
   the families that end on a new setup (dolly, arc, crane), the final one at frame T - 1;
2. each movement family of ``families.FAMILIES`` (static, turn, zoom, dolly, slide, orbit,
   ride, dolly-zoom) gives its rows' end, then their positions for the eased progress
   p(t), then their orientation and lens;
3. layers for the instruction's own options, over all families: the acceleration limit
   re-times the progress, every frame keeps the ground clearance and stays out of the
   subject's box, and ``handHeld`` adds its shake.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.easing import ease
from lenscraft.geometry.transforms import rot_x, rot_y
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.language.instruction import Instruction
from lenscraft.simulate.context import ShotContext, shot_context
from lenscraft.simulate.families import FAMILIES, End, Family, View
from lenscraft.simulate.framing import SENSOR, matrix_to_quat_fast, push_out, yaw_unapply
from lenscraft.simulate.instruction_batch import InstructionBatch
from lenscraft.subject.batch import SubjectBatch
from lenscraft.trajectory import SubjectTrack, Trajectory

_MT = V.MOVEMENT_INDEX
#: hand-held shake: rotation amplitude (radians) and position amplitude (fraction of the
#: camera-ROI distance), as a sum of three slow sines
HANDHELD_ROT_RAD = np.radians(0.35)
HANDHELD_POS = 0.004
HANDHELD_HZ = (0.9, 1.7, 2.9)
#: speed class -> its gentlest easing (least peak acceleration for that profile)
GENTLEST = {"slowToFast": "easeInQuad", "fastToSlow": "easeOutQuad",
            "smoothStartStop": "easeInOutQuad", "constant": "linear"}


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


def _eased(easing, t):
    """Progress (B, T) of each row's easing over normalized times ``t`` (T,)."""
    p = np.empty((len(easing), len(t)))
    for e in np.unique(easing):
        p[easing == e] = ease(V.EASINGS[int(e)], t)[None, :]
    return p


def _with_rows(p, rows, values):
    out = p.copy()
    out[rows] = values
    return out


Units = list[tuple[Family, np.ndarray]]  # each family with the rows (n,) it films


def _ends(ctx: ShotContext, units: Units) -> End:
    """Every row's end, each from its own family."""
    b = ctx.n_shots
    end = End(np.empty((b, 3)), np.empty(b), np.empty((b, 2)), np.empty(b))
    for fam, rows in units:
        part = fam.end(ctx, rows)
        end.position[rows], end.focal_mm[rows], end.ndc[rows], end.roll[rows] = (
            part.position, part.focal_mm, part.ndc, part.roll)
    return end


def _paths(ctx: ShotContext, units: Units, end: End, p, rows=None):
    """Camera positions (n, T, 3) of rows ``rows`` (sorted; default all) at progress p (B, T)."""
    rows = np.arange(ctx.n_shots) if rows is None else rows
    pos = np.empty((len(rows), ctx.n_frames, 3))
    for fam, fam_rows in units:
        sel = fam_rows[np.isin(fam_rows, rows)]
        if len(sel):
            pos[np.searchsorted(rows, sel)] = fam.path(ctx, end, sel, p)
    return pos


def _aims(ctx: ShotContext, units: Units, end: End, pos, view: View):
    """Every row's world_from_camera (B, T, 3, 3) and focal length (B, T), each from its family."""
    rot = np.empty((ctx.n_shots, ctx.n_frames, 3, 3))
    focal = np.empty((ctx.n_shots, ctx.n_frames))
    for fam, rows in units:
        rot[rows], focal[rows] = fam.aim(ctx, end, rows, pos, view)
    return rot, focal


def limit_acceleration(ctx: ShotContext, units: Units, end: End, p):
    """Blend the progress p (B, T) of acceleration-limited shots towards linear until the
    path's peak acceleration (relative to the subject's own translation) fits the limit
    (``max_acceleration`` subject heights / s^2): first towards the gentlest profile of the
    same speed class (so a slow-to-fast move stays slow-to-fast), then, if even that is too
    sharp, towards constant speed. Returns the progress and each shot's filmed speed class
    (B,) (``meaning.speed_class`` of the profile it got)."""
    ins, size = ctx.instruction, ctx.size
    speed_filmed = ins.codes["movement.speed"].copy()
    limited = np.flatnonzero(np.isfinite(ins.max_acceleration) & ~(ctx.movement == _MT["static"]))
    if not len(limited) or ctx.n_frames < 3:
        return p, speed_filmed
    tt, fps = ctx.times, ctx.fps
    cap = ins.max_acceleration[limited] * size[limited, 1]
    speed = ins.codes["movement.speed"][limited]
    gentle = _eased(np.array([V.EASINGS.index(GENTLEST[V.MOVEMENT_SPEEDS[k]]) for k in speed]), tt)
    cy, sy, c = ctx.cos_yaw[limited], ctx.sin_yaw[limited], ctx.center[limited]

    def peak_of(pp):
        rel = yaw_unapply(cy, sy, _paths(ctx, units, end, _with_rows(p, limited, pp), limited) - c)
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
    p = p.copy()
    p[limited] = q
    # the profile actually filmed, by the speed words' own definition (meaning.speed_class)
    filmed = M.speed_class(q)
    speed_filmed[limited] = np.where(filmed >= 0, filmed, speed_filmed[limited])
    return p, speed_filmed


def keep_clear(ctx: ShotContext, pos):
    """Every frame above the ground clearance and out of the subject's box (nearest
    non-bottom face); ``pos`` (B, T, 3) is changed in place and returned."""
    b, t_n = pos.shape[:2]
    pos[..., 1] = np.maximum(pos[..., 1], ctx.clearance[:, None])
    return push_out(pos, ctx.center, np.broadcast_to(ctx.box_half[:, None], (b, t_n, 3)) * 1.0001,
                    (ctx.cos_yaw, ctx.sin_yaw))


def hand_held(ctx: ShotContext, rot, pos, target, rng):
    """The ``handHeld`` easing's shake, in place: a slow three-sine turn about the camera's
    own Y and X (HANDHELD_ROT_RAD) and, unless the location is static, a drift of
    HANDHELD_POS of the camera-ROI distance. rot (B, T, 3, 3), pos (B, T, 3), target (B, T, 3)."""
    ins = ctx.instruction
    shaky = (ins.easing == V.EASINGS.index("handHeld")) & (ctx.movement != _MT["static"])
    if not np.any(shaky):
        return rot, pos
    sub = np.flatnonzero(shaky)
    secs = np.arange(ctx.n_frames) / ctx.fps
    phase = rng.uniform(0, 2 * np.pi, (len(sub), 5, len(HANDHELD_HZ)))
    waves = np.sin(2 * np.pi * np.array(HANDHELD_HZ) * secs[:, None, None] + phase[:, None]).mean(-1)
    dist = np.linalg.norm(pos[sub] - target[sub], axis=-1)
    jit = rot_y(HANDHELD_ROT_RAD * waves[..., 0]) @ rot_x(HANDHELD_ROT_RAD * waves[..., 1])
    rot[sub] = rot[sub] @ jit
    free = ~ins.static_location[sub]
    pos[sub] = pos[sub] + (HANDHELD_POS * free[:, None] * dist)[..., None] * waves[..., 2:5]
    pos[sub, :, 1] = np.maximum(pos[sub, :, 1], ctx.clearance[sub, None])
    return rot, pos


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
    mt = ins.codes["movement.type"]
    units = [(fam, rows) for fam in FAMILIES
             if len(rows := np.flatnonzero(np.isin(mt, [_MT[n] for n in fam.names])))]
    solve_final = np.isin(mt, [_MT[n] for fam in FAMILIES if fam.solves_final for n in fam.names])
    ctx = shot_context(ins, subjects, t_n, fps, solve_final)
    end = _ends(ctx, units)
    p, speed_filmed = limit_acceleration(ctx, units, end, _eased(ins.easing, ctx.times))
    pos = keep_clear(ctx, _paths(ctx, units, end, p))
    view = View.between(ctx, end, p)
    rot, focal = _aims(ctx, units, end, pos, view)
    rot, pos = hand_held(ctx, rot, pos, view.target, rng)
    return CameraBatch(pos, matrix_to_quat_fast(rot), focal, SENSOR.copy(), speed_filmed)
