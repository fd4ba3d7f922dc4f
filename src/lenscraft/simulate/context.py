"""The frozen context a v1 shot's movement units read (``families.py``).

Everything a movement needs to know before it moves, solved once per batch: the subject's
frames (its pose at every frame, its box and ground clearance), the two ROIs (start and end
shot sizes, oriented with the subject), the start setup (macro then micro alignment at
frame 0) and, for the rows whose movement ends on a new setup (dolly, arc, crane), the
final setup solved at frame T - 1. Its arrays are read-only: a unit that writes into the
context fails loudly instead of leaking into another family's rows.

Conventions: world metres, +Y up; ``world_from_subject`` is a turn about +Y by the yaw;
``world_from_camera`` matrices (3, 3) have the camera's X, Y, Z axes as columns (OpenGL:
the camera looks down -Z). NDC in [-1, 1] across the sensor. Shapes: B batch, T frames,
n the rows one unit films.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from lenscraft.geometry.rotations import yaw_matrix
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate.framing import (
    BOX_MARGIN,
    ELEVATION_RAD,
    SHOT_FACTOR,
    SHOT_OCCUPANCY,
    VIEW_AZ,
    solve_setup,
    yaw_apply,
)
from lenscraft.simulate.instruction_batch import InstructionBatch
from lenscraft.subject.batch import SubjectBatch


def lerp(a, b, p):
    """a, b (B, ...) and progress p (B, T) -> (B, T, ...)."""
    shape = p.shape + (1,) * (a.ndim - 1)
    return a[:, None] + p.reshape(shape) * (b - a)[:, None]


@dataclass(frozen=True)
class ShotContext:
    """What every movement unit of a batch of B v1 shots reads; nothing in it changes."""

    instruction: InstructionBatch
    fps: float
    times: np.ndarray  # (T,) normalized time 0 ... 1 of each frame
    movement: np.ndarray  # (B,) codes into MOVEMENT_TYPES
    initial: dict  # setup field -> (B,) codes of the start setup
    final: dict  # setup field -> (B,) codes of the end setup
    # the subject's frames
    center: np.ndarray  # (B, T, 3) the subject's box centre, world m
    yaw: np.ndarray  # (B, T) heading about +Y, rad
    cos_yaw: np.ndarray  # (B, T)
    sin_yaw: np.ndarray  # (B, T)
    subject_rot0: np.ndarray  # (B, 3, 3) world_from_subject at frame 0
    subject_rot1: np.ndarray  # (B, 3, 3) ... at frame T - 1
    size: np.ndarray  # (B, 3) the subject's box [w, h, d], m
    clearance: np.ndarray  # (B,) the lowest camera height, m (meaning.ground_clearance)
    box_half: np.ndarray  # (B, 3) half the box the camera keeps out of (BOX_MARGIN added)
    moving: np.ndarray  # (B,) bool, the subject's centre moves
    # the two ROIs, oriented with the subject
    roi0_center: np.ndarray  # (B, 3) world m, at frame 0, of the initial shot size
    roi0_size: np.ndarray  # (B, 3)
    roi0_offset: np.ndarray  # (B, 3) its centre in the subject's frame
    roi1_center: np.ndarray  # (B, 3) at frame T - 1, of the final shot size
    roi1_size: np.ndarray  # (B, 3)
    roi1_offset: np.ndarray  # (B, 3)
    # the start setup (frame 0)
    p0: np.ndarray  # (B, 3) camera position, world m
    r0: np.ndarray  # (B, 3, 3) world_from_camera
    f0_mm: np.ndarray  # (B,) focal length
    ndc0: np.ndarray  # (B, 2) where the ROI centre is framed
    half0: np.ndarray  # (B, 2) the ROI's projected half extents (NDC)
    # the final setup at frame T - 1, solved where ``final_solved`` (elsewhere: the start's)
    final_solved: np.ndarray  # (B,) bool
    final_position: np.ndarray  # (B, 3)
    final_focal_mm: np.ndarray  # (B,)
    final_ndc: np.ndarray  # (B, 2)

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            for a in v.values() if isinstance(v, dict) else (v,):
                if isinstance(a, np.ndarray):
                    a.flags.writeable = False

    @property
    def n_shots(self) -> int:
        return len(self.movement)

    @property
    def n_frames(self) -> int:
        return len(self.times)

    def to_local(self, k: int, v, rows):
        """World vectors (n, 3) of rows ``rows`` (n,) in the subject's frame at frame ``k``
        (0 or -1)."""
        rot = self.subject_rot0 if k == 0 else self.subject_rot1
        return np.einsum("bji,bj->bi", rot[rows], v)

    def carry(self, point0, rows):
        """Points (n, 3) placed at frame 0, carried to the last frame with the subject's pose
        (so a move planned against the subject ends where it would had it stood still)."""
        local = np.einsum("bji,bj->bi", self.subject_rot0[rows], point0 - self.center[rows, 0])
        return self.center[rows, -1] + np.einsum("bij,bj->bi", self.subject_rot1[rows], local)

    def roi_center(self, p, rows=slice(None)):
        """The ROI centre (n, T, 3) at progress ``p`` (B, T): its offset in the subject's frame
        interpolated between the two shot sizes, carried with the subject every frame."""
        off = lerp(self.roi0_offset[rows], self.roi1_offset[rows], p[rows])
        return self.center[rows] + yaw_apply(self.cos_yaw[rows], self.sin_yaw[rows], off)


def _roi(subjects: SubjectBatch, shot, center, subject_rot):
    """ROI centre (B, 3) world, size (B, 3) and offset (B, 3) in the subject's frame of shot
    sizes ``shot`` (B,): lerp(ABox, VBox, factor) (meaning.SHOT_ROI)."""
    fac = SHOT_FACTOR[shot][:, None]
    off = (1.0 - fac) * subjects.abox_offset  # subject frame
    sz = (1.0 - fac) * subjects.abox_size + fac * subjects.size
    return center + np.einsum("bij,bj->bi", subject_rot, off), sz, off


def shot_context(ins: InstructionBatch, subjects: SubjectBatch, n_frames: int, fps: float,
                 solve_final) -> ShotContext:
    """Solve the frozen context of B shots. ``solve_final`` (B,) bool: the rows whose movement
    ends on its own solved setup (``Family.solves_final``)."""
    codes = ins.codes
    # views: the context freezes its own arrays, never the caller's
    initial = {f: codes[f"initial.{f}"].view() for f in V.SETUP_FIELDS}
    final = {f: codes[f"final.{f}"].view() for f in V.SETUP_FIELDS}
    c, yaw, size = subjects.center, subjects.yaw, subjects.size
    half = size / 2.0
    rot0, rot1 = yaw_matrix(yaw[:, 0]), yaw_matrix(yaw[:, -1])
    clear = M.ground_clearance(size[:, 1])
    box_half = half + (BOX_MARGIN * size.max(-1))[:, None]
    roi0_c, roi0_s, off0 = _roi(subjects, initial["shot_size"], c[:, 0], rot0)
    roi1_c, roi1_s, off1 = _roi(subjects, final["shot_size"], c[:, -1], rot1)
    s0 = solve_setup(roi0_c, roi0_s, rot0, ELEVATION_RAD[initial["camera_angle"]],
                     yaw[:, 0] + VIEW_AZ[initial["subject_view"]], SHOT_OCCUPANCY[initial["shot_size"]],
                     initial["subject_framing"], clear, c[:, 0], half)
    # one call for every row that needs its end solved: solve_setup's micro step re-reads
    # the projected extents of all its rows when any one is inside the box, so splitting
    # the call per family would change outputs (docs/simulator.md)
    solve_final = np.asarray(solve_final, bool)
    fin_p, fin_f = s0["position"].copy(), s0["focal"].copy()
    fin_ndc = M.framing_target_ndc_codes(final["subject_framing"], s0["half"])
    e = np.flatnonzero(solve_final)
    if len(e):
        s1 = solve_setup(roi1_c[e], roi1_s[e], rot1[e], ELEVATION_RAD[final["camera_angle"][e]],
                         yaw[e, -1] + VIEW_AZ[final["subject_view"][e]], SHOT_OCCUPANCY[final["shot_size"][e]],
                         final["subject_framing"][e], clear[e], c[e, -1], half[e])
        fin_p[e], fin_f[e], fin_ndc[e] = s1["position"], s1["focal"], s1["ndc"]
    return ShotContext(
        instruction=ins, fps=float(fps), times=np.linspace(0.0, 1.0, int(n_frames)),
        movement=codes["movement.type"].view(), initial=initial, final=final,
        center=c.view(), yaw=yaw.view(), cos_yaw=np.cos(yaw), sin_yaw=np.sin(yaw),
        subject_rot0=rot0, subject_rot1=rot1, size=size.view(), clearance=clear, box_half=box_half,
        moving=np.asarray(subjects.moving),
        roi0_center=roi0_c, roi0_size=roi0_s, roi0_offset=off0,
        roi1_center=roi1_c, roi1_size=roi1_s, roi1_offset=off1,
        p0=s0["position"], r0=s0["rotation"], f0_mm=s0["focal"], ndc0=s0["ndc"], half0=s0["half"],
        final_solved=solve_final, final_position=fin_p, final_focal_mm=fin_f, final_ndc=fin_ndc,
    )
