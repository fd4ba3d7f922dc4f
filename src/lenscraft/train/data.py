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

    segments: torch.Tensor | None = None  # (N, S, SEG_DIM) v2 segment rows (model/condition.py)
    seg_valid: torch.Tensor | None = None  # (N, S) bool

    def __getitem__(self, i):
        keys = ("camera", "subject", "vbox", "frame_valid", "codes", "asked", "segments", "seg_valid")
        return {k: getattr(self, k)[i] for k in keys if getattr(self, k) is not None}


def make_features(rows: dict, cfg: ModelConfig, norm: Normalization | None = None):
    """Rows -> (FeatureSet, Normalization). ``norm`` None: fitted on these rows. v2 weights
    (``cfg.shot_language == "v2"``) take v2 rows, v1 rows or both (``concat_rows``)."""
    if cfg.shot_language == "v2":
        return make_features_v2(rows, cfg, norm)
    if is_v2_rows(rows):
        raise InputError("--data: these are v2 rows (shot language v2: segments, variable length); "
                         "train v2 weights with --data-mix v2")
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
    """Rows of one split of a dataset folder written by ``lenscraft dataset generate`` (the
    paper mix as (N, T, ...) arrays; the v2 mix as v2 rows, ``rows_from_v2_tables``)."""
    try:
        from lenscraft.dataset import read_rows
        from lenscraft.dataset import shard as S
        from lenscraft.dataset.readers import open_dataset
    except ImportError as err:
        raise MissingDependencyError(f"reading a dataset folder needs lenscraft.dataset.read_rows ({err})") from None
    info = open_dataset(path)
    if info.shards and "n_frames" in S.open_shard(info.shards[0]).schema_arrow.names:
        return rows_from_v2_tables([S.read_table(p) for p in info.shards], split)
    return read_rows(path, split)


# --- v2 rows: variable length, segments --------------------------------------------------
#
# A v2 row set is a dict like the paper mix's rows but ragged: the per-frame columns
# (``camera.*``, ``subject.center``, ``subject.yaw``) are lists of (T_i, ...) arrays, and
# each row adds ``fps`` (N,), ``segments.first`` (a list of each row's segment starts),
# ``shot`` (N,) the asked ``Shot`` objects, ``resolved`` (N, 10) the resolved high-level
# codes (-1 unknown) and optionally low-level codes under their names.

RAGGED_KEYS = ("camera.position", "camera.rotation", "camera.focal_length_mm", "subject.center", "subject.yaw")


def is_v2_rows(rows: dict) -> bool:
    return "segments.first" in rows


def _ragged(table, name: str) -> list[np.ndarray]:
    """A list<...> column -> a list of per-row NumPy arrays (T_i, ...) float64."""
    col = table.column(name).combine_chunks()
    offsets = col.offsets.to_numpy()
    values = col.values
    ch = values.type.list_size if hasattr(values.type, "list_size") else 0
    flat = (values.flatten() if ch else values).to_numpy(zero_copy_only=False).astype(np.float64)
    flat = flat.reshape(-1, ch) if ch else flat
    return [flat[a:b] for a, b in zip(offsets[:-1], offsets[1:])]


def _resolved_high(resolved: dict) -> np.ndarray:
    """(10,) resolved high-level codes of a v2 ``shot_resolved`` dict: the start setup; the
    movement type and speed of a one-segment, one-name shot (the rest -1)."""
    from lenscraft.language.vocabulary import field_values

    out = np.full(len(HIGH_FIELD_KEYS), -1, np.int64)
    segs = resolved.get("segments", [])
    one = segs[0]["movement"] if len(segs) == 1 and isinstance(segs[0]["movement"].get("type"), str) else None
    for i, key in enumerate(HIGH_FIELD_KEYS):
        section, field = key.split(".")
        value = resolved.get("initial", {}).get(field) if section == "initial" else \
            (one or {}).get(field) if section == "movement" else None
        if value is not None:
            out[i] = field_values(section, field).index(value)
    return out


def rows_from_v2_tables(tables, split: str | None) -> dict:
    """v2 rows of ``split`` ("train", "val", "test"; None = all) from v2 shard tables
    (``dataset/generate_v2.py``)."""
    import json

    from lenscraft.dataset import shard as S
    from lenscraft.language.schema import parse_shot

    parts: dict[str, list] = {}
    for table in tables:
        if split is not None:
            keep = np.flatnonzero(S.column_numpy(table, "split") == S.SPLITS.index(split))
            table = table.take(keep)
        if not table.num_rows:
            continue
        for name in RAGGED_KEYS:
            parts.setdefault(name, []).extend(_ragged(table, name))
        for name in ("subject.size", "subject.abox_offset", "subject.abox_size"):
            parts.setdefault(name, []).append(S.column_numpy(table, name).astype(np.float64))
        parts.setdefault("fps", []).append(S.column_numpy(table, "fps").astype(np.float64))
        parts.setdefault("segments.first", []).extend(table.column("segments.first").to_pylist())
        parts.setdefault("shot", []).extend(parse_shot(json.loads(t)) for t in table.column("shot").to_pylist())
        parts.setdefault("resolved", []).extend(_resolved_high(json.loads(t))
                                                for t in table.column("shot_resolved").to_pylist())
    if not parts:
        raise InputError(f"--data: no v2 rows in split {split!r}")
    rows = {k: parts[k] for k in (*RAGGED_KEYS, "segments.first", "shot")}
    for k in ("subject.size", "subject.abox_offset", "subject.abox_size", "fps"):
        rows[k] = np.concatenate(parts[k])
    rows["resolved"] = np.stack(parts["resolved"])
    return rows


def rows_from_v2_simulator(n: int, seed: int) -> dict:
    """``n`` shots of the v2 mix (``lenscraft dataset generate --mix v2``) generated in
    memory, every split."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from lenscraft.dataset.generate import GenerateSettings
    from lenscraft.dataset.generate_v2 import make_shard_v2

    settings = GenerateSettings(samples=n, seed=seed, shard_size=min(n, 2000), mix="v2").validate()
    tables = [pq.read_table(pa.BufferReader(make_shard_v2(settings, i)[1])) for i in range(settings.n_shards)]
    return rows_from_v2_tables(tables, None)


def v1_rows_as_v2(rows: dict, cfg: ModelConfig, fps: float = 30.0) -> dict:
    """Paper-mix rows (N, T, ...) as v2 rows: each a one-segment shot of its asked fields."""
    from lenscraft.language.schema import parse_shot
    from lenscraft.language.vocabulary import field_values

    n = len(rows["camera.position"])
    asked = asked_codes(rows)
    shots = []
    for i in range(n):
        d: dict = {}
        for j, key in enumerate(HIGH_FIELD_KEYS):
            if asked[i, j] >= 0:
                section, field = key.split(".")
                d.setdefault(section, {})[field] = field_values(section, field)[asked[i, j]]
        shots.append(parse_shot(d))
    out = {k: list(np.asarray(rows[k], np.float64)) for k in RAGGED_KEYS}
    for k in ("subject.size", "subject.abox_offset", "subject.abox_size"):
        out[k] = np.asarray(rows[k], np.float64)
    out["fps"] = np.full(n, float(fps))
    out["segments.first"] = [[0]] * n
    out["shot"] = shots
    codes = field_codes(rows, cfg)
    out["resolved"] = codes[:, : len(HIGH_FIELD_KEYS)]
    for j, name in enumerate(cfg.low_fields):
        out[name] = codes[:, len(HIGH_FIELD_KEYS) + j]
    return out


def concat_rows(a: dict, b: dict) -> dict:
    """Two v2 row sets as one (low-level codes missing in one are -1 there)."""
    na, nb = len(a["shot"]), len(b["shot"])
    out = {}
    for k in set(a) | set(b):
        if k in a and k in b:
            out[k] = a[k] + b[k] if isinstance(a[k], list) else np.concatenate([a[k], b[k]])
        else:
            have = a.get(k, b.get(k))
            fill = np.full(nb if k in a else na, -1, np.int64)
            out[k] = np.concatenate([have, fill] if k in a else [fill, have])
    return out


def _resample(x: np.ndarray, w: int) -> np.ndarray:
    """(T, ...) per-frame values at ``w`` frames evenly over the same span, linear between
    neighbouring frames."""
    t = len(x)
    if w == t:
        return x
    pos = np.linspace(0.0, t - 1.0, w)
    i0 = np.minimum(np.floor(pos).astype(int), t - 2)
    a = (pos - i0).reshape(-1, *([1] * (x.ndim - 1)))
    return (1.0 - a) * x[i0] + a * x[i0 + 1]


def _resample_quat(q: np.ndarray, w: int) -> np.ndarray:
    """Quaternions (T, 4) at ``w`` frames: normalized blend of the two neighbouring frames,
    signs aligned (neighbouring frames are a fraction of a degree apart, where this equals
    SLERP to well under 1e-4 rad)."""
    t = len(q)
    if w == t:
        return q
    q = q.copy()
    for i in range(1, t):  # one hemisphere along the track
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    out = _resample(q, w)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def make_features_v2(rows: dict, cfg: ModelConfig, norm: Normalization | None = None):
    """v2 rows (or paper-mix rows, as one-segment shots) -> (FeatureSet with segment rows,
    Normalization).

    Lengths: a row of T frames is resampled to W = min(T, ``cfg.max_frames``) frames over the
    same span (the network's window, as ``pipeline.generate`` films a longer shot: at the
    window, then upsampled), and rows are padded to the longest W with ``frame_valid``
    False. Padding keeps every short shot at its own frames (1 s at 24 fps is 25 frames,
    not stretched to 64); resampling the long ones keeps the whole move in one window (a
    crop would cut segments off and teach half moves)."""
    from lenscraft.model.condition import condition_of, pad_conditions

    if not is_v2_rows(rows):
        rows = v1_rows_as_v2(rows, cfg)
    n = len(rows["shot"])
    lengths = np.array([len(x) for x in rows["camera.position"]])
    widths = np.minimum(lengths, cfg.max_frames)
    p = int(widths.max())

    def stack(key, quat=False):
        out = []
        for x, w in zip(rows[key], widths):
            y = _resample_quat(x, w) if quat else _resample(x, w)
            out.append(np.concatenate([y, np.repeat(y[-1:], p - w, 0)]))  # pad: the last frame held
        return np.stack(out)

    yaw = [np.unwrap(y) for y in rows["subject.yaw"]]
    world = {"camera.position": stack("camera.position"), "camera.rotation": stack("camera.rotation", True),
             "camera.focal_length_mm": np.exp(stack_log(rows["camera.focal_length_mm"], widths, p)),
             "subject.center": stack("subject.center"),
             "subject.yaw": np.stack([np.concatenate([_resample(y, w), np.repeat(_resample(y, w)[-1:], p - w)])
                                      for y, w in zip(yaw, widths)]),
             "subject.size": rows["subject.size"], "subject.abox_offset": rows["subject.abox_offset"],
             "subject.abox_size": rows["subject.abox_size"]}
    valid = np.arange(p)[None] < widths[:, None]
    cam, sub, vbox, _ = raw_features(world, cfg)
    ok = np.isfinite(cam).all((1, 2)) & np.isfinite(sub).all((1, 2)) & np.isfinite(vbox).all(1)
    conds = [condition_of(rows["shot"][i], rows["segments.first"][i], int(lengths[i]), float(rows["fps"][i]),
                          float(np.max(rows["subject.size"][i]))) for i in range(n)]
    asked, segs, seg_valid = pad_conditions(conds)
    codes = np.full((n, cfg.n_fields), -1, np.int64)
    codes[:, : len(HIGH_FIELD_KEYS)] = rows["resolved"]
    for j, name in enumerate(cfg.low_fields):
        if name in rows:
            codes[:, len(HIGH_FIELD_KEYS) + j] = rows[name]
    cam, sub, vbox, valid = cam[ok], sub[ok], vbox[ok], valid[ok]
    if norm is None:
        norm = Normalization.fit(cam[valid][None], sub[valid][None], vbox)
    f32 = lambda x: torch.from_numpy(np.ascontiguousarray(x, np.float32))  # noqa: E731
    fs = FeatureSet(
        camera=f32((cam - norm.camera_mean) / norm.camera_std),
        subject=f32((sub - norm.subject_mean) / norm.subject_std),
        vbox=f32((vbox - norm.vbox_mean) / norm.vbox_std),
        frame_valid=torch.from_numpy(valid),
        codes=torch.from_numpy(codes[ok]),
        asked=torch.from_numpy(asked[ok]),
        segments=f32(segs[ok]),
        seg_valid=torch.from_numpy(seg_valid[ok]),
    )
    return fs, norm


def stack_log(focal: list, widths: np.ndarray, p: int) -> np.ndarray:
    """Log focal lengths of ragged rows resampled to ``widths`` and padded to ``p``."""
    out = []
    for f, w in zip(focal, widths):
        y = _resample(np.log(f), w)
        out.append(np.concatenate([y, np.repeat(y[-1:], p - w)]))
    return np.stack(out)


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
