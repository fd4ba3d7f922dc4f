"""Training data for the network: world-metre shot arrays -> normalized feature tensors.

Rows are dicts of NumPy arrays named as the dataset's columns (``lenscraft.dataset.read_rows``):
``camera.position`` (N, T, 3), ``camera.rotation`` (N, T, 4), ``camera.focal_length_mm``
(N, T), ``subject.center`` (N, T, 3), ``subject.yaw`` (N, T), ``subject.size`` (N, 3),
``subject.abox_offset`` (N, 3), ``subject.abox_size`` (N, 3), the resolved high-level field
codes ``resolved.<section>.<field>`` (N,) (what the shot really is; -1 = unknown) and the
low-level codes under their field names. Sources: a dataset folder (``rows_from_dir``) or
the simulator in memory (``rows_from_simulator``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from lenscraft.errors import InputError, MissingDependencyError
from lenscraft.model.config import HIGH_FIELD_KEYS, ModelConfig
from lenscraft.model.representation import (
    Normalization,
    camera_features,
    frame_for,
    subject_features,
)

CAMERA_KEYS = ("camera.position", "camera.rotation", "camera.focal_length_mm")
SUBJECT_KEYS = ("subject.center", "subject.yaw", "subject.size", "subject.abox_offset", "subject.abox_size")


def field_codes(rows: dict, cfg: ModelConfig) -> np.ndarray:
    """(N, F) int64 codes of the high-level (resolved) and low-level fields; -1 missing."""
    n = len(rows["camera.position"])
    cols = []
    for key in HIGH_FIELD_KEYS:
        col = rows.get(f"resolved.{key}", rows.get(key))
        cols.append(np.full(n, -1) if col is None else np.asarray(col))
    for name in cfg.low_fields:
        col = rows.get(name, rows.get(f"low.{name}"))
        cols.append(np.full(n, -1) if col is None else np.asarray(col))
    return np.stack(cols, 1).astype(np.int64)


def asked_codes(rows: dict) -> np.ndarray:
    """(N, 10) codes of the high-level fields as the description *asked* for them (-1 = left
    to the compiler), falling back to the resolved codes where a source has no asked ones."""
    n = len(rows["camera.position"])
    cols = [np.asarray(rows.get(key, rows.get(f"resolved.{key}", np.full(n, -1)))) for key in HIGH_FIELD_KEYS]
    return np.stack(cols, 1).astype(np.int64)


def raw_features(rows: dict, cfg: ModelConfig):
    """World arrays -> (camera (N, T, C), subject (N, T, 5), vbox (N, 9), frame) unnormalized."""
    missing = [k for k in CAMERA_KEYS + SUBJECT_KEYS if k not in rows]
    if missing:
        raise InputError(f"training rows: missing columns {missing}")
    frame = frame_for(cfg.frame, rows["subject.center"], rows["subject.yaw"], rows["subject.size"])
    cam = camera_features(frame, rows["camera.position"], rows["camera.rotation"],
                          rows["camera.focal_length_mm"], cfg.rotation)
    sub, vbox = subject_features(frame, rows["subject.center"], rows["subject.yaw"], rows["subject.size"],
                                 rows["subject.abox_offset"], rows["subject.abox_size"])
    return cam, sub, vbox, frame


@dataclass
class FeatureSet:
    """Normalized training tensors: camera (N, T, C), subject (N, T, 5), vbox (N, 9),
    frame_valid (N, T) bool, codes (N, F) long (resolved high + low: the encoder's targets),
    asked (N, 10) long (the description as given: the decoder's text condition)."""

    camera: torch.Tensor
    subject: torch.Tensor
    vbox: torch.Tensor
    frame_valid: torch.Tensor
    codes: torch.Tensor
    asked: torch.Tensor

    def __len__(self) -> int:
        return len(self.camera)

    def __getitem__(self, i):
        return {k: getattr(self, k)[i] for k in ("camera", "subject", "vbox", "frame_valid", "codes", "asked")}


def make_features(rows: dict, cfg: ModelConfig, norm: Normalization | None = None):
    """Rows -> (FeatureSet, Normalization). ``norm`` None: fitted on these rows."""
    cam, sub, vbox, _ = raw_features(rows, cfg)
    ok = np.isfinite(cam).all((1, 2)) & np.isfinite(sub).all((1, 2)) & np.isfinite(vbox).all(1)
    cam, sub, vbox = cam[ok], sub[ok], vbox[ok]
    codes = field_codes(rows, cfg)[ok]
    if norm is None:
        norm = Normalization.fit(cam, sub, vbox)
    f32 = lambda x: torch.from_numpy(np.ascontiguousarray(x, np.float32))  # noqa: E731
    fs = FeatureSet(
        camera=f32((cam - norm.camera_mean) / norm.camera_std),
        subject=f32((sub - norm.subject_mean) / norm.subject_std),
        vbox=f32((vbox - norm.vbox_mean) / norm.vbox_std),
        frame_valid=torch.ones(cam.shape[:2], dtype=torch.bool),
        codes=torch.from_numpy(codes),
        asked=torch.from_numpy(asked_codes(rows)[ok]),
    )
    return fs, norm


def rows_from_dir(path, split: str) -> dict:
    """Rows of one split of a dataset folder written by ``lenscraft dataset generate``."""
    try:
        from lenscraft.dataset import read_rows
    except ImportError as err:
        raise MissingDependencyError(f"reading a dataset folder needs lenscraft.dataset.read_rows ({err})") from None
    return read_rows(path, split)


def rows_from_simulator(n: int, seed: int, n_frames: int = 30, fps: float = 30.0) -> dict:
    """``n`` shots generated in memory by the simulator, sampled like the dataset (random
    field codes, half moving subjects); rejected instructions are dropped."""
    try:
        from lenscraft.dataset.sampling import sample_shots
        from lenscraft.simulate import simulate
        from lenscraft.subject import sample_subjects
    except ImportError as err:
        raise MissingDependencyError(f"generating shots needs the simulator ({err})") from None
    rng = np.random.default_rng(seed)
    draw = sample_shots(n, rng)
    return _simulate_draw(draw, n_frames, fps, rng, simulate, sample_subjects)


def _simulate_draw(draw, n_frames, fps, rng, simulate, sample_subjects) -> dict:
    compiled = draw.compiled
    subjects = sample_subjects(draw.class_index, draw.motion_index, n_frames, fps, rng)
    cam = simulate(compiled.instruction, subjects, n_frames, fps, rng)
    rows = {
        "camera.position": cam.position, "camera.rotation": cam.rotation,
        "camera.focal_length_mm": cam.focal_length_mm,
        "subject.center": subjects.center, "subject.yaw": subjects.yaw, "subject.size": subjects.size,
        "subject.abox_offset": subjects.abox_offset, "subject.abox_size": subjects.abox_size,
    }
    for key, codes in draw.codes.items():
        rows[key] = np.asarray(codes)
    for key, codes in compiled.resolved_codes.items():
        rows[f"resolved.{key}"] = np.asarray(codes)
    for key, col in compiled.instruction.to_columns().items():
        rows[key] = np.asarray(col)
    return rows


def synthetic_rows(n: int, n_frames: int, seed: int, low_sizes: dict[str, int] | None = None) -> dict:
    """Random shots of the right shapes and units (a camera circling a box): for tests of the
    training machinery only, never for shipped weights."""
    from scipy.spatial.transform import Rotation

    from lenscraft.geometry.rotations import look_at_quat
    from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_values

    g = np.random.default_rng(seed)
    size = np.exp(g.uniform(-3, 2, (n, 1))) * g.uniform(0.5, 1.0, (n, 3))
    center = np.zeros((n, n_frames, 3))
    center[..., 1] = size[:, None, 1] / 2
    yaw = np.repeat(g.uniform(-np.pi, np.pi, (n, 1)), n_frames, 1)
    t = np.linspace(0, 1, n_frames)
    az = g.uniform(-np.pi, np.pi, (n, 1)) + g.uniform(-1, 1, (n, 1)) * t
    r = 3 * np.max(size, 1, keepdims=True)
    pos = np.stack([r * np.sin(az), np.broadcast_to(size[:, 1:2], az.shape), r * np.cos(az)], -1)
    rows = {
        "camera.position": pos, "camera.rotation": look_at_quat(pos, center),
        "camera.focal_length_mm": np.full((n, n_frames), 37.52),
        "subject.center": center, "subject.yaw": yaw, "subject.size": size,
        "subject.abox_offset": np.zeros((n, 3)), "subject.abox_size": size.copy(),
    }
    for s, f in HIGH_LEVEL_FIELDS:
        rows[f"resolved.{s}.{f}"] = g.integers(0, len(field_values(s, f)), n)
        rows[f"{s}.{f}"] = np.where(g.random(n) < 0.2, -1, rows[f"resolved.{s}.{f}"])
    for name, k in (low_sizes or {}).items():
        rows[name] = g.integers(0, k, n)
    del Rotation
    return rows
