"""Batched shot arrays and the judge's canonical, subject-relative per-frame features.

A :class:`ShotArrays` holds a batch of camera trajectories with their subjects as plain
arrays (B batch, T frames); it is what the judge, the adherence measures and the baselines
read. :func:`canonical_features` turns it into (B, T, F) features that do not depend on
where the scene sits in the world, which way the subject faces at frame 0, or how big the
subject is (an ant and a building filmed the same way give the same features):

====  ==========================================================================
 idx  feature (per frame t)
====  ==========================================================================
 0-2  camera position minus ABox centre, in the subject's frame at t, / subject scale
 3    log(distance camera-ABox / subject scale)
 4-12 camera right, up, forward axes in the subject's frame at t (9 numbers)
 13   log(focal / 37.52 mm)
 14-15 NDC of the ABox centre (clipped to +-3)
 16   log occupancy of the ABox, 17 log occupancy of the VBox (clipped to [-5, 3])
 18   1 if the ABox centre is in front of the camera, else 0
 19-21 subject centre displacement since frame 0, in its frame at 0, / subject scale
 22-23 sin, cos of the subject's yaw change since frame 0
 24-26 camera displacement since frame 0, in the subject's frame at 0, / subject scale
====  ==========================================================================

The subject scale is the largest VBox extent at frame 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.lens import (
    DEFAULT_FOCAL_MM,
    DEFAULT_SENSOR_MM,
    box_corners,
    occupancy,
    project,
)
from lenscraft.geometry.rotations import quat_to_matrix, yaw_matrix

N_FEATURES = 27


@dataclass
class ShotArrays:
    """A batch of shots as arrays.

    position (B, T, 3) world metres; rotation (B, T, 4) world_from_camera [x, y, z, w];
    focal_length_mm (B, T); sensor_mm (2,); subject_center (B, T, 3) VBox centre;
    subject_size (B, 3) [w, h, d]; subject_yaw (B, T); abox_offset (B, 3) and abox_size
    (B, 3) in the subject frame; fps.
    """

    position: np.ndarray
    rotation: np.ndarray
    focal_length_mm: np.ndarray
    subject_center: np.ndarray
    subject_size: np.ndarray
    subject_yaw: np.ndarray
    abox_offset: np.ndarray
    abox_size: np.ndarray
    fps: float = 30.0
    sensor_mm: np.ndarray = None  # type: ignore[assignment]
    check: bool = True  # validate finiteness (off for raw simulator output, filtered after)

    def __post_init__(self):
        self.position = np.asarray(self.position, float)
        if self.position.ndim != 3 or self.position.shape[-1] != 3:
            raise InputError(f"position: expected (B, T, 3), got {self.position.shape}")
        b, t, _ = self.position.shape
        if t < 2:
            raise InputError(f"position: a shot needs at least 2 frames, got {t}")
        self.rotation = np.asarray(self.rotation, float).reshape(b, t, 4)
        self.focal_length_mm = np.broadcast_to(np.asarray(self.focal_length_mm, float), (b, t)).copy()
        self.subject_center = np.asarray(self.subject_center, float).reshape(b, t, 3)
        self.subject_size = np.asarray(self.subject_size, float).reshape(b, 3)
        self.subject_yaw = np.broadcast_to(np.asarray(self.subject_yaw, float), (b, t)).copy()
        self.abox_offset = np.asarray(self.abox_offset, float).reshape(b, 3)
        self.abox_size = np.asarray(self.abox_size, float).reshape(b, 3)
        self.sensor_mm = np.asarray(DEFAULT_SENSOR_MM if self.sensor_mm is None else self.sensor_mm, float)
        if not self.check:
            return
        for name in ("position", "rotation", "focal_length_mm", "subject_center", "subject_size"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise InputError(f"{name}: contains NaN or infinity")
        if np.any(self.subject_size <= 0):
            raise InputError("subject_size: every extent must be positive")

    @property
    def batch_size(self) -> int:
        return self.position.shape[0]

    @property
    def n_frames(self) -> int:
        return self.position.shape[1]

    def __getitem__(self, index) -> ShotArrays:
        """Select samples (an index array, a slice or a boolean mask)."""
        pick = np.arange(self.batch_size)[index]
        pick = np.atleast_1d(pick)
        return ShotArrays(
            self.position[pick], self.rotation[pick], self.focal_length_mm[pick],
            self.subject_center[pick], self.subject_size[pick], self.subject_yaw[pick],
            self.abox_offset[pick], self.abox_size[pick], self.fps, self.sensor_mm, self.check,
        )

    @classmethod
    def concat(cls, parts: Sequence[ShotArrays]) -> ShotArrays:
        """Stack batches with the same frame count along B."""
        if not parts:
            raise InputError("concat: no batches")
        cat = lambda name: np.concatenate([getattr(p, name) for p in parts])
        return cls(cat("position"), cat("rotation"), cat("focal_length_mm"), cat("subject_center"),
                   cat("subject_size"), cat("subject_yaw"), cat("abox_offset"), cat("abox_size"),
                   parts[0].fps, parts[0].sensor_mm)

    def abox_center_world(self) -> np.ndarray:
        """(B, T, 3) world centre of the attention box."""
        rot = yaw_matrix(self.subject_yaw)  # (B, T, 3, 3) world_from_subject
        return self.subject_center + np.einsum("btij,bj->bti", rot, self.abox_offset)

    @classmethod
    def from_trajectories(cls, trajectories: Sequence, n_frames: int | None = None) -> ShotArrays:
        """Stack ``Trajectory`` objects (each with a subject) resampled to ``n_frames``
        (default: the first one's length)."""
        if not trajectories:
            raise InputError("trajectories: need at least one")
        t = n_frames or trajectories[0].n_frames
        cols: dict[str, list] = {k: [] for k in ("p", "r", "f", "c", "s", "y", "ao", "as")}
        for i, traj in enumerate(trajectories):
            if traj.subject is None:
                raise InputError(
                    f"trajectories[{i}]: has no subject; the judge measures shots relative to "
                    "a subject (give imported paths a subject box first)"
                )
            if traj.n_frames != t:
                traj = traj.resample(n_frames=t)
            sub = traj.subject
            cols["p"].append(traj.position)
            cols["r"].append(traj.rotation)
            cols["f"].append(traj.focal_length_mm)
            cols["c"].append(sub.center)
            cols["s"].append(sub.size[0])
            cols["y"].append(sub.yaw)
            cols["ao"].append(sub.attention_center)
            cols["as"].append(sub.attention_size)
        st = {k: np.stack(v) for k, v in cols.items()}
        return cls(st["p"], st["r"], st["f"], st["c"], st["s"], st["y"], st["ao"], st["as"],
                   float(trajectories[0].fps), np.asarray(trajectories[0].sensor_mm, float))


def subject_scale(shots: ShotArrays) -> np.ndarray:
    """(B,) the largest VBox extent: the unit that makes features size-invariant."""
    return shots.subject_size.max(axis=-1)


def canonical_features(shots: ShotArrays) -> np.ndarray:
    """(B, T, 27) subject-relative features of a batch of shots (table in the module doc)."""
    b, t = shots.batch_size, shots.n_frames
    scale = subject_scale(shots)[:, None, None]  # (B, 1, 1)
    abox = shots.abox_center_world()  # (B, T, 3)
    subj_from_world = np.swapaxes(yaw_matrix(shots.subject_yaw), -1, -2)  # (B, T, 3, 3)
    rel = np.einsum("btij,btj->bti", subj_from_world, shots.position - abox) / scale
    dist = np.linalg.norm(rel, axis=-1, keepdims=True)
    axes = quat_to_matrix(shots.rotation)  # (B, T, 3, 3) columns: right, up, back(+Z)
    axes_subj = np.einsum("btij,btjk->btik", subj_from_world, axes)
    right, up, forward = axes_subj[..., 0], axes_subj[..., 1], -axes_subj[..., 2]
    log_focal = np.log(shots.focal_length_mm / DEFAULT_FOCAL_MM)[..., None]

    ndc, depth = project(abox[:, :, None, :], shots.position, shots.rotation,
                         shots.focal_length_mm, shots.sensor_mm)
    centre_ndc = np.clip(np.nan_to_num(ndc[:, :, 0, :], nan=3.0, posinf=3.0, neginf=-3.0), -3, 3)
    in_front = (depth[:, :, 0] > 0).astype(float)[..., None]
    abox_corners = box_corners(abox, np.broadcast_to(shots.abox_size[:, None], (b, t, 3)), shots.subject_yaw)
    vbox_corners = box_corners(shots.subject_center, np.broadcast_to(shots.subject_size[:, None], (b, t, 3)),
                               shots.subject_yaw)
    occ = []
    for corners in (abox_corners, vbox_corners):
        c_ndc, c_depth = project(corners, shots.position, shots.rotation, shots.focal_length_mm, shots.sensor_mm)
        o = occupancy(np.nan_to_num(c_ndc, nan=0.0, posinf=1e3, neginf=-1e3))
        o = np.where((c_depth > 0).all(-1), o, np.exp(3.0))  # camera inside/behind: "huge"
        occ.append(np.clip(np.log(np.maximum(o, 1e-6)), -5.0, 3.0)[..., None])

    subj0_from_world = subj_from_world[:, :1]  # (B, 1, 3, 3)
    subj_disp = np.einsum("btij,btj->bti", np.broadcast_to(subj0_from_world, (b, t, 3, 3)),
                          shots.subject_center - shots.subject_center[:, :1]) / scale
    dyaw = shots.subject_yaw - shots.subject_yaw[:, :1]
    cam_disp = np.einsum("btij,btj->bti", np.broadcast_to(subj0_from_world, (b, t, 3, 3)),
                         shots.position - shots.position[:, :1]) / scale
    feats = np.concatenate(
        [rel, np.log(np.maximum(dist, 1e-6)), right, up, forward, log_focal, centre_ndc,
         occ[0], occ[1], in_front, subj_disp, np.sin(dyaw)[..., None], np.cos(dyaw)[..., None], cam_disp],
        axis=-1,
    )
    assert feats.shape == (b, t, N_FEATURES), feats.shape
    return feats.astype(np.float32)


def resample_frames(x: np.ndarray, n_frames: int) -> np.ndarray:
    """Linearly resample (B, T, F) along T to (B, n_frames, F) (end frames kept)."""
    b, t, f = x.shape
    if t == n_frames:
        return x
    src = np.linspace(0.0, t - 1.0, n_frames)
    lo = np.floor(src).astype(int).clip(0, t - 1)
    hi = np.minimum(lo + 1, t - 1)
    w = (src - lo)[None, :, None]
    return (1 - w) * x[:, lo] + w * x[:, hi]
