"""Per-frame readings: what each frame of a camera path shows of a subject.

Every reading follows DESIGN.md §1 "What the words mean", through the one table in
``language/meaning.py`` and the projection of ``geometry/lens.py``:

- **shot size** — for each entry of ``SHOT_ROI`` its ROI = lerp(ABox, VBox, factor) is
  projected; the measured size is the one whose ROI occupancy is closest to its target
  ``1 / scale`` in log ratio (``|log(occupancy * scale)|``). Sizes whose ROI has a corner
  behind the camera cannot be measured in that frame.
- **camera angle** — elevation of the camera seen from the measured ROI centre,
  ``meaning.angle_from_elevation`` (with the camera's height above the ground y = 0).
- **subject view** — azimuth of the camera seen from the ROI centre in the subject's own
  frame, ``meaning.view_from_azimuth``.
- **framing** — the rule-of-thirds cell of the projected ROI centre,
  ``meaning.framing_from_ndc``; unreadable (-1) when the ROI centre is behind the camera.
- **visible fraction** — the fraction of a 5 x 5 x 5 lattice of points filling the VBox
  (cell centres) that lie in front of the camera and project inside the frame: an estimate
  of the fraction of the subject's *volume* inside the view frustum (occlusion is not
  modelled; there is nothing else in the scene).

Readings that cannot be made are -1 (codes) or NaN (floats). Arrays are batch-first:
B shots, T frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.lens import box_corners, occupancy, project
from lenscraft.geometry.rotations import yaw_matrix
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V

#: (K,) interpolation factors and scales of the shot sizes, in SHOT_SIZES order.
SHOT_FACTOR = np.array([M.SHOT_ROI[s][0] for s in V.SHOT_SIZES])
SHOT_SCALE = np.array([M.SHOT_ROI[s][1] for s in V.SHOT_SIZES])
#: Points per axis of the lattice that samples the VBox volume for ``visible_fraction``.
VISIBILITY_LATTICE = 5
#: Shot sizes whose |log occupancy ratio| is within this of the best one fit equally well
#: (1%): the frame is a valid instance of each of them.
TIE_LOG_RATIO = np.log(1.01)


@dataclass
class SubjectArrays:
    """A batch of subject boxes, broadcast to the camera's (B, T).

    center (B, T, 3) VBox centre, world metres; size (B, T, 3) [w, h, d];
    yaw (B, T) heading about +Y (front = local +Z); abox_offset (B, 3) and abox_size (B, 3)
    the attention box in the subject frame (offset from the VBox centre)."""

    center: np.ndarray
    size: np.ndarray
    yaw: np.ndarray
    abox_offset: np.ndarray
    abox_size: np.ndarray

    @classmethod
    def from_any(cls, subject, batch: int, frames: int) -> "SubjectArrays":
        """Accept a ``SubjectBatch`` (size (B, 3)), anything with the same attributes, a
        dict with those keys, or per-frame sizes (B, T, 3); check shapes and values."""
        get = subject.get if isinstance(subject, dict) else lambda k, d=None: getattr(subject, k, d)
        missing = [k for k in ("center", "size", "yaw") if get(k) is None]
        if missing:
            raise InputError(f"subject: missing {', '.join(missing)}")
        try:
            center = np.broadcast_to(np.asarray(get("center"), float), (batch, frames, 3))
            size = np.asarray(get("size"), float)
            size = size[:, None, :] if size.ndim == 2 else size
            size = np.broadcast_to(size, (batch, frames, 3))
            yaw = np.broadcast_to(np.asarray(get("yaw"), float), (batch, frames))
            off = get("abox_offset")
            off = np.zeros((batch, 3)) if off is None else np.broadcast_to(np.asarray(off, float), (batch, 3))
            asize = get("abox_size")
            asize = size[:, 0] if asize is None else np.broadcast_to(np.asarray(asize, float), (batch, 3))
        except ValueError as err:
            raise InputError(
                f"subject: arrays do not match the camera's {batch} shots x {frames} frames ({err})"
            ) from None
        for name, a in (("center", center), ("size", size), ("yaw", yaw),
                        ("abox_offset", off), ("abox_size", asize)):
            if not np.all(np.isfinite(a)):
                raise InputError(f"subject.{name} holds NaN or infinite values")
        if np.any(size <= 0) or np.any(asize <= 0):
            raise InputError("subject: box sizes must be positive")
        return cls(center, size, yaw, off, asize)

    def subset(self, index) -> "SubjectArrays":
        """The shots ``index`` (a slice or index array) of the batch."""
        return SubjectArrays(self.center[index], self.size[index], self.yaw[index],
                             self.abox_offset[index], self.abox_size[index])

    def world_from_subject(self) -> np.ndarray:
        """(B, T, 3, 3) rotation of the subject frame into the world."""
        return yaw_matrix(self.yaw)

    def roi(self) -> tuple[np.ndarray, np.ndarray]:
        """ROI of every shot size: offsets (B, T, K, 3) from the VBox centre in the subject
        frame and sizes (B, T, K, 3); K = len(SHOT_SIZES)."""
        f = SHOT_FACTOR[:, None]  # (K, 1)
        offset = (1.0 - f) * self.abox_offset[:, None, None, :]  # (B, 1, K, 3); VBox offset is 0
        offset = np.broadcast_to(offset, self.size.shape[:2] + offset.shape[2:])
        size = (1.0 - f) * self.abox_size[:, None, None, :] + f * self.size[:, :, None, :]
        return offset, size

    def to_world(self, offset_local: np.ndarray) -> np.ndarray:
        """World points (B, T, ..., 3) of subject-frame offsets (B, T, ..., 3) from the VBox centre."""
        rot = self.world_from_subject()
        extra = offset_local.ndim - 3
        rot = rot.reshape(rot.shape[:2] + (1,) * extra + (3, 3))
        centre = self.center.reshape(self.center.shape[:2] + (1,) * extra + (3,))
        return centre + np.einsum("...ij,...j->...i", rot, offset_local, optimize=True)


def _shot_size(position, rotation, focal_mm, sensor_mm, subject: SubjectArrays, prefer=None):
    """Measured shot size (B, T), the occupancy ratio occupancy * scale (B, T, K) and the
    sizes that fit as well as the best (B, T, K). Among those, ``prefer`` (B,) or (B, T)
    codes (-1 = none) wins; otherwise the tightest."""
    offset, size = subject.roi()  # (B, T, K, 3)
    k = len(V.SHOT_SIZES)
    centre = subject.to_world(offset)  # (B, T, K, 3)
    yaw = np.broadcast_to(subject.yaw[:, :, None], centre.shape[:-1])
    corners = box_corners(centre, size, yaw)  # (B, T, K, 8, 3)
    b, t = position.shape[:2]
    ndc, depth = project(corners.reshape(b, t, k * 8, 3), position, rotation, focal_mm, sensor_mm)
    ndc = ndc.reshape(b, t, k, 8, 2)
    in_front = np.all(depth.reshape(b, t, k, 8) > 0, axis=-1)  # (B, T, K)
    ratio = occupancy(ndc) * SHOT_SCALE  # 1 when the ROI fills its target exactly
    ratio = np.where(in_front, ratio, np.nan)
    err = np.where(in_front, np.abs(np.log(np.where(in_front, ratio, 1.0))), np.inf)
    shot = np.where(np.any(in_front, -1), np.argmin(err, -1), -1)
    match = (err <= np.min(err, -1, keepdims=True) + TIE_LOG_RATIO) & in_front
    if prefer is not None:
        prefer = np.broadcast_to(np.asarray(prefer, int).reshape(b, -1), shot.shape)
        fits = np.take_along_axis(match, np.maximum(prefer, 0)[..., None], -1)[..., 0]
        shot = np.where((prefer >= 0) & fits, prefer, shot)
    return shot, ratio, match


def measure_frames(position, rotation, focal_mm, sensor_mm, subject: SubjectArrays,
                   prefer_shot_size=None) -> dict:
    """Per-frame readings of cameras (B, T) against a subject.

    Parameters: ``position`` (B, T, 3) world metres, ``rotation`` (B, T, 4) world_from_camera
    [x, y, z, w], ``focal_mm`` (B, T), ``sensor_mm`` (2,), ``subject`` SubjectArrays;
    ``prefer_shot_size`` (B,) or (B, T) codes: where several sizes fit equally well (their
    ROIs look alike from the camera), read this one if it is among them (default: the
    tightest). Angle, view and framing are measured about the measured size's ROI.

    Returns a dict of (B, T) arrays: ``shot_size``, ``camera_angle``, ``subject_view``,
    ``subject_framing`` (int codes into the vocabulary tuples, -1 unreadable),
    ``visible_fraction``, ``elevation_deg``, ``azimuth_deg`` (camera azimuth in the subject
    frame), ``camera_height`` (metres above y = 0), ``box_clearance`` (metres from the camera
    to the VBox, negative inside it); ``framing_ndc`` (B, T, 2) the projected
    ROI centre; ``occupancy_ratio`` (B, T, K) ROI occupancy x scale of every shot size
    (1 = that size exactly); ``shot_size_match`` (B, T, K) the sizes that fit as well as the
    measured one (within ``TIE_LOG_RATIO``: their ROIs look alike from there, e.g. a book
    whose ABox is its VBox, or a tall subject seen from straight above); ``roi_offset`` (B, T, 3) subject-frame offset of the measured
    ROI centre from the VBox centre.
    """
    shot, ratio, match = _shot_size(position, rotation, focal_mm, sensor_mm, subject,
                                    prefer_shot_size)
    offset_all, _ = subject.roi()
    # the measured shot's ROI; fall back to the VBox (fullShot) where no size is readable
    pick = np.where(shot >= 0, shot, V.SHOT_SIZES.index("fullShot"))
    roi_offset = np.take_along_axis(offset_all, pick[:, :, None, None], axis=2)[:, :, 0]
    roi_centre = subject.to_world(roi_offset)  # (B, T, 3)

    rel = position - roi_centre  # camera seen from the ROI centre, world axes
    horizontal = np.hypot(rel[..., 0], rel[..., 2])
    elevation = np.degrees(np.arctan2(rel[..., 1], horizontal))
    angle = M.angle_from_elevation(elevation, position[..., 1], subject.size[..., 1])
    rel_subject = np.einsum("...ji,...j->...i", subject.world_from_subject(), rel)
    azimuth = np.arctan2(rel_subject[..., 0], rel_subject[..., 2])
    view = M.view_from_azimuth(azimuth)

    ndc, depth = project(roi_centre[:, :, None], position, rotation, focal_mm, sensor_mm)
    ndc, depth = ndc[:, :, 0], depth[:, :, 0]
    framing = np.where(depth > 0, M.framing_from_ndc(ndc), -1)
    ndc = np.where(depth[..., None] > 0, ndc, np.nan)

    # the camera's clearance from the subject's box (negative inside it)
    q = np.abs(rel_subject + np.einsum("...ji,...j->...i", subject.world_from_subject(),
                                        roi_centre - subject.center)) - subject.size / 2
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    clearance = np.where(np.all(q < 0, axis=-1), q.max(-1), outside)

    return {
        "shot_size": shot,
        "camera_angle": angle,
        "subject_view": view,
        "subject_framing": framing,
        "visible_fraction": visible_fraction(position, rotation, focal_mm, sensor_mm, subject),
        "elevation_deg": elevation,
        "azimuth_deg": np.degrees(azimuth),
        "camera_height": position[..., 1].copy(),
        "box_clearance": clearance,
        "framing_ndc": ndc,
        "occupancy_ratio": ratio,
        "shot_size_match": match,
        "roi_offset": roi_offset,
    }


def _lattice(n: int) -> np.ndarray:
    """(n^3, 3) cell centres of an n x n x n lattice filling the unit box [-0.5, 0.5]^3."""
    u = (np.arange(n) + 0.5) / n - 0.5
    return np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3)


def visible_fraction(position, rotation, focal_mm, sensor_mm, subject: SubjectArrays) -> np.ndarray:
    """Fraction (B, T) of the VBox volume inside the view frustum, from a lattice of
    ``VISIBILITY_LATTICE``^3 points: in front of the camera and within NDC [-1, 1]^2."""
    local = _lattice(VISIBILITY_LATTICE) * subject.size[:, :, None, :]  # (B, T, N, 3)
    points = subject.to_world(local)
    ndc, depth = project(points, position, rotation, focal_mm, sensor_mm)
    inside = (depth > 0) & np.all(np.abs(ndc) <= 1.0, axis=-1)
    return inside.mean(-1)
