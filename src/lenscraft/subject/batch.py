"""``SubjectBatch``: B subjects over T frames as arrays (interface (S) of CONTRACTS.md).

Shapes: B batch, T frames. ``center`` (B, T, 3) VBox centre in world metres, ``size``
(B, 3) [w, h, d], ``yaw`` (B, T) heading about +Y (front = local +Z), ``abox_offset`` /
``abox_size`` (B, 3) the attention box in the subject frame, ``class_index`` (B,) into
``list(SUBJECT_CLASSES)`` (-1 = a class not in the table), ``motion_index`` (B,) into
``SUBJECT_MOTIONS`` (-1 = a user-given track).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.language.vocabulary import SUBJECT_MOTIONS
from lenscraft.subject.classes import (
    DEFAULT_SUBJECT_CLASS,
    SUBJECT_CLASSES,
    scaled_attention_box,
    subject_class,
)
from lenscraft.subject.motion import motion_tracks
from lenscraft.trajectory import SubjectTrack

CLASS_NAMES: tuple[str, ...] = tuple(SUBJECT_CLASSES)
#: sampled subjects get their class size times a random factor in this range
SIZE_JITTER = (0.85, 1.15)


@dataclass
class SubjectBatch:
    center: np.ndarray  # (B, T, 3)
    size: np.ndarray  # (B, 3)
    yaw: np.ndarray  # (B, T)
    abox_offset: np.ndarray  # (B, 3)
    abox_size: np.ndarray  # (B, 3)
    class_index: np.ndarray  # (B,)
    motion_index: np.ndarray  # (B,)
    class_names: list[str] | None = None  # names for class_index == -1 rows

    def __post_init__(self):
        self.center = np.asarray(self.center, float)
        b, t = self.center.shape[:2]
        self.size = np.broadcast_to(np.asarray(self.size, float), (b, 3)).copy()
        self.yaw = np.broadcast_to(np.asarray(self.yaw, float), (b, t)).copy()
        self.abox_offset = np.broadcast_to(np.asarray(self.abox_offset, float), (b, 3)).copy()
        self.abox_size = np.broadcast_to(np.asarray(self.abox_size, float), (b, 3)).copy()
        self.class_index = np.broadcast_to(np.asarray(self.class_index, int), (b,)).copy()
        self.motion_index = np.broadcast_to(np.asarray(self.motion_index, int), (b,)).copy()

    def __len__(self) -> int:
        return len(self.center)

    @property
    def n_frames(self) -> int:
        return self.center.shape[1]

    @property
    def moving(self) -> np.ndarray:
        """(B,) True where the subject's centre moves during the shot."""
        travel = np.linalg.norm(self.center - self.center[:, :1], axis=-1).max(axis=1)
        return travel > 1e-6 * self.size.max(axis=1)

    def class_name(self, i: int) -> str:
        ci = int(self.class_index[i])
        if ci >= 0:
            return CLASS_NAMES[ci]
        if self.class_names is not None:
            return self.class_names[i]
        return "object"

    def track(self, i: int) -> SubjectTrack:
        """Subject ``i`` as a ``SubjectTrack`` (the trajectory file's subject)."""
        return SubjectTrack(
            center=self.center[i].copy(), size=np.broadcast_to(self.size[i], (self.n_frames, 3)),
            yaw=self.yaw[i].copy(), class_name=self.class_name(i),
            attention_center=self.abox_offset[i].copy(), attention_size=self.abox_size[i].copy(),
        )

    def subset(self, index) -> SubjectBatch:
        """Rows ``index`` (a boolean mask or integer indices) as a new batch."""
        names = None if self.class_names is None else list(np.asarray(self.class_names, object)[index])
        return SubjectBatch(
            self.center[index], self.size[index], self.yaw[index], self.abox_offset[index],
            self.abox_size[index], self.class_index[index], self.motion_index[index], names,
        )

    @classmethod
    def from_tracks(cls, tracks: Sequence[SubjectTrack]) -> SubjectBatch:
        """Stack per-frame tracks (all with the same number of frames) into a batch. A track's
        size is taken from its first frame (boxes do not change size during a shot)."""
        if not tracks:
            raise InputError("SubjectBatch.from_tracks: no tracks given")
        n = {tr.n_frames for tr in tracks}
        if len(n) != 1:
            raise InputError(f"SubjectBatch.from_tracks: tracks have different frame counts {sorted(n)}")
        idx = [CLASS_NAMES.index(tr.class_name) if tr.class_name in CLASS_NAMES else -1 for tr in tracks]
        batch = cls(
            center=np.stack([tr.center for tr in tracks]),
            size=np.stack([tr.size[0] for tr in tracks]),
            yaw=np.stack([tr.yaw for tr in tracks]),
            abox_offset=np.stack([tr.attention_center for tr in tracks]),
            abox_size=np.stack([tr.attention_size for tr in tracks]),
            class_index=np.array(idx),
            motion_index=np.full(len(tracks), -1),
            class_names=[tr.class_name for tr in tracks],
        )
        batch.motion_index = np.where(batch.moving, -1, 0)
        return batch


def sample_subjects(class_index, motion_index, n_frames: int, fps: float, rng) -> SubjectBatch:
    """Random subjects: class ``class_index`` (B,) into ``list(SUBJECT_CLASSES)`` with its size
    prior times a random factor in ``SIZE_JITTER`` (ABox scaled alike), moving by
    ``motion_index`` (B,) into ``SUBJECT_MOTIONS`` with a speed scaled to its size, a random
    heading, starting at the world origin."""
    class_index = np.asarray(class_index, int)
    motion_index = np.asarray(motion_index, int)
    if np.any((class_index < 0) | (class_index >= len(CLASS_NAMES))):
        raise InputError(f"class_index must index {len(CLASS_NAMES)} subject classes")
    if np.any((motion_index < 0) | (motion_index >= len(SUBJECT_MOTIONS))):
        raise InputError(f"motion_index must index SUBJECT_MOTIONS {SUBJECT_MOTIONS}")
    _check_frames(n_frames, fps)
    prior = np.array([SUBJECT_CLASSES[n].size for n in CLASS_NAMES])[class_index]
    off = np.array([SUBJECT_CLASSES[n].abox_offset for n in CLASS_NAMES])[class_index]
    asz = np.array([SUBJECT_CLASSES[n].abox_size for n in CLASS_NAMES])[class_index]
    jitter = rng.uniform(*SIZE_JITTER, len(class_index))[:, None]
    size = prior * jitter
    centre, yaw = motion_tracks(motion_index, size, n_frames, fps, rng=rng)
    return SubjectBatch(centre, size, yaw, off * jitter, asz * jitter, class_index, motion_index)


def _check_frames(n_frames, fps) -> None:
    if not isinstance(n_frames, (int, np.integer)) or n_frames < 2:
        raise InputError(f"frames: a shot needs at least 2 frames, got {n_frames!r}")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps: must be a positive number, got {fps!r}")


def track_from_spec(spec, n_frames: int = 30, fps: float = 30.0, seed: int = 0) -> SubjectTrack:
    """A ``SubjectTrack`` from a ``SubjectSpec`` (or its dict / a class name / None = human):
    class prior or the given ``size``; the given attention box or the class's scaled to
    the size; ``motion`` from ``position`` and ``yaw`` at ``speed_mps`` (default a
    size-scaled speed drawn from ``seed``)."""
    from pydantic import ValidationError

    from lenscraft.language.schema import SubjectSpec

    _check_frames(n_frames, fps)
    if spec is None:
        spec = SubjectSpec()
    elif isinstance(spec, str):
        spec = SubjectSpec(**{"class": spec})
    elif isinstance(spec, dict):
        try:
            spec = SubjectSpec.model_validate(spec)
        except ValidationError as err:
            from lenscraft.language.schema import _raise_input_error

            _raise_input_error(err, "subject")
    name = spec.class_name.strip().lower()
    if spec.size is None:
        cls = subject_class(name)
        size = np.asarray(cls.size, float)
        off, asz = np.asarray(cls.abox_offset, float), np.asarray(cls.abox_size, float)
    else:
        size = np.asarray(spec.size, float)
        cls = SUBJECT_CLASSES.get(name, SUBJECT_CLASSES[DEFAULT_SUBJECT_CLASS] if name == "" else None)
        if cls is None:  # an unknown class with a size: the ABox is the whole VBox
            off, asz = np.zeros(3), size.copy()
        else:
            off, asz = scaled_attention_box(cls, size)
    if spec.attention_box is not None:
        off = np.asarray(spec.attention_box.center, float)
        asz = np.asarray(spec.attention_box.size, float)
    if spec.speed_mps is not None and not (np.isfinite(spec.speed_mps) and spec.speed_mps >= 0):
        raise InputError(f"subject.speed_mps: must be a non-negative number, got {spec.speed_mps}")
    motion = SUBJECT_MOTIONS.index(spec.motion)
    centre, yaw = motion_tracks(
        np.array([motion]), size[None], n_frames, fps,
        speed_mps=None if spec.speed_mps is None else np.array([spec.speed_mps]),
        origin=np.array([spec.position], float), yaw0=np.array([spec.yaw], float),
        rng=np.random.default_rng(seed),
    )
    return SubjectTrack(centre[0], size, yaw[0], name, off, asz)
