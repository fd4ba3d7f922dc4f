"""One shard of the v2 mix (``lenscraft dataset generate --mix v2``): sequences of 1-4
segments with compound moves, holds and cuts, every pace, amount and style, 1 to 12 s at
24, 25 or 30 fps (``dataset.sequences`` draws them; ``simulate.sequence`` films them).

The shard format is the paper mix's (``dataset.shard``) with variable-length rows: the
per-frame arrays are lists of frames (``list<fixed_size_list<float32, 3>>``, ...), and
each row adds ``fps``, ``n_frames``, its segment table (``segments.first``,
``segments.last``, ``segments.cut``), the asked description as JSON (``shot``, v2 schema),
the resolved one (``shot_resolved``), a caption saying every segment and a low-level
caption with each segment's axes, amounts (in units), duration and easing. Deterministic
for (seed, shard index), like the paper mix.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pyarrow as pa

from lenscraft.dataset import normalization as N
from lenscraft.dataset import shard as S
from lenscraft.dataset.sequences import sample_sequences
from lenscraft.errors import LensCraftError
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate import moves
from lenscraft.simulate import sequence as Q

#: frame rates the v2 mix films at, uniformly
FPS_CHOICES = (24.0, 25.0, 30.0)
#: a v2 shot lasts this long at least / at most (a longer one is squeezed: its pace rises)
DURATION_RANGE_S = (1.0, 12.0)
#: share of the setup fields the asked description leaves open
OPEN_RATE = 0.15
#: per-frame array columns of a v2 row -> channels (the frame count varies per row)
FRAME_ARRAYS = {"camera.position": 3, "camera.rotation": 4, "camera.focal_length_mm": 0,
                "subject.center": 3, "subject.yaw": 0}
ROW_ARRAYS = ("subject.size", "subject.abox_offset", "subject.abox_size")


def _asked(seq: Q.SequenceBatch, b: int, rows, total_s: float | None, rng) -> dict:
    """The description a director would have written for shot ``b`` (JSON-ready): its
    start setup (some fields open), each segment's movement names, pace, profile, amount
    (the word or the numbers drawn) or duration, cut and new setup, and the style."""
    initial = {f: V.SETUP_FIELDS[f][int(c)] for f, c in zip(Q.SETUP, seq.initial[b])
               if rng.random() >= OPEN_RATE}
    segs = []
    for r in rows:
        names = seq.names[r]
        mv: dict[str, Any] = {"type": list(names) if len(names) > 1 else names[0]}
        if names != ("static",):
            mv["speed"] = Q.SPEED_OF_EASING[int(seq.easing[r])]
            mv["pace"] = M.PACE_OF_FACTOR[float(seq.pace[r])]
        driven = [a for a in moves.AXES if seq.sign[r, moves.AX[a]] != 0 and a != "ride"]
        if driven and np.all(seq.kind[r, [moves.AX[a] for a in driven]] != Q.KIND_NONE):
            mv["amount"] = _amount_of(seq, r, driven)
        seg: dict[str, Any] = {"movement": mv}
        if np.isfinite(seq.duration[r]):
            seg["duration_s"] = round(float(seq.duration[r]), 3)
        if seq.cut[r]:
            seg["cut"] = True
            seg["initial"] = {f: V.SETUP_FIELDS[f][int(c)] for f, c in zip(Q.SETUP, seq.cut_setup[r]) if c >= 0}
        segs.append(seg)
    out: dict[str, Any] = {"initial": initial, "segments": segs, "style": V.STYLES[int(seq.style[b])]}
    if total_s is not None:
        out["duration_s"] = round(total_s, 3)
    return out


def _amount_of(seq, r, driven):
    """The amount as asked: the word when every axis holds its word's value, else numbers."""
    for word in ("slight", "small", "medium", "large"):
        if all(math.isclose(seq.value[r, moves.AX[a]], Q._word_amount(a, word, "")[1], rel_tol=1e-9)
               for a in driven):
            return word
    amt: dict[str, float] = {}
    for a in driven:
        v = float(seq.value[r, moves.AX[a]])
        unit = V.AXIS_UNIT[a]
        if unit == "angle":
            amt["angle_deg"] = round(float(np.degrees(v)), 3)
        elif unit == "distance":
            amt["distance_ratio"] = round(v, 4)
        else:
            amt["zoom_ratio"] = round(float(np.exp(v)), 4)
    return amt


def _low_caption(seq, rows, amount, duration) -> str:
    """Each segment's axes with signed amounts in units, duration, easing, cut."""
    parts = []
    for j, r in enumerate(rows):
        bits = []
        for a in moves.AXES:
            if seq.sign[r, moves.AX[a]] == 0:
                continue
            v = amount[r, moves.AX[a]]
            unit = V.AXIS_UNIT[a]
            if a == "ride":
                bits.append("ride with the subject")
            elif unit == "angle":
                bits.append(f"{a} {np.degrees(v):+.1f} deg")
            elif unit == "distance":
                bits.append(f"{a} {v:+.3g} m")
            else:
                bits.append(f"focal x{np.exp(v):.3g}")
        if seq.dolly_zoom[r]:
            bits.append("focal keeps the subject's size")
        head = f"segment {j + 1}" + (" (cut to a new setup)" if seq.cut[r] else "")
        parts.append(f"{head}: {', '.join(bits) or 'hold'} over {duration[r]:.2f} s, "
                     f"{V.EASINGS[int(seq.easing[r])]}")
    return "; ".join(parts)


def _list_column(arrays: list[np.ndarray], channels: int) -> pa.Array:
    """list<fixed_size_list<float32, C>> (or list<float32>) from per-row (T_i, C) arrays."""
    offsets = np.concatenate([[0], np.cumsum([len(a) for a in arrays])]).astype(np.int32)
    flat = np.concatenate(arrays).astype(np.float32) if arrays else np.zeros((0, channels), np.float32)
    values: pa.Array = pa.array(flat.reshape(-1))
    if channels:
        values = pa.FixedSizeListArray.from_arrays(values, channels)
    return pa.ListArray.from_arrays(pa.array(offsets), values)


def _masked_sums(canonical: dict[str, np.ndarray], valid: np.ndarray) -> dict[str, list]:
    """``normalization.partial_sums`` over the valid frames (B, T) only."""
    out = {}
    for name, ch in N.FEATURES.items():
        x = canonical[name]
        x = x[valid] if x.shape[1] == valid.shape[1] else x.reshape(-1, ch)
        x = x.reshape(-1, ch)
        out[name] = [len(x), x.sum(axis=0).tolist(), np.square(x).sum(axis=0).tolist()]
    return out


def _film_group(seq: Q.SequenceBatch, cls, mot, fps: float, r_subject, r_sim):
    """Resolve, bound the durations, sample the subjects and film one fps group."""
    from lenscraft.subject import sample_subjects

    seed = int(r_subject.integers(2**31))
    probe = sample_subjects(cls, mot, 2, fps, np.random.default_rng(seed))
    _, duration, reason = Q.resolve(seq, probe, fps)
    total = np.bincount(seq.shot, duration, minlength=seq.n_shots)
    lo, hi = DURATION_RANGE_S
    squeeze = (total < lo) | (total > hi)
    seq.total_s = np.where(squeeze, np.clip(total, lo, hi), np.nan)
    frames = int(round(fps * min(max(total.max(), lo), hi))) + 1
    subjects = sample_subjects(cls, mot, frames, fps, np.random.default_rng(seed))
    start: list = []
    amount, duration, reason = Q.resolve(seq, subjects, fps, start_out=start)
    out = Q.render(seq, subjects, fps, amount, duration, r_sim, start=start[0])
    return out, subjects, amount, duration, reason, squeeze


def make_shard_v2(settings, index: int) -> tuple[dict[str, Any], bytes]:
    """Generate v2 shard ``index``: (summary, Parquet bytes), as ``generate.make_shard``."""
    from lenscraft.language.captions import caption_doc

    n = settings.shard_rows(index)
    if n <= 0:
        raise LensCraftError(f"shard {index} is past the end of {settings.samples} samples")
    seeds = np.random.SeedSequence([int(settings.seed), int(index), 2]).spawn(4)
    r_shot, r_subject, r_sim, r_text = (np.random.default_rng(s) for s in seeds)
    fps_of = np.asarray(FPS_CHOICES)[r_shot.integers(0, len(FPS_CHOICES), n)]
    seq_all, cls_all, mot_all = sample_sequences(n, r_shot)
    per_row: list[dict[str, Any]] = [None] * n  # type: ignore[list-item]
    sums = []
    for fps in FPS_CHOICES:
        shots = np.flatnonzero(fps_of == fps)
        if not len(shots):
            continue
        seq = _subset(seq_all, shots)
        out, subjects, amount, duration, reason, squeeze = _film_group(
            seq, cls_all[shots], mot_all[shots], fps, r_subject, r_sim)
        moving = np.asarray(subjects.moving)
        resolved = Q.resolved_shots(seq, amount, duration, subjects)
        for j, b in enumerate(shots):
            rows = np.flatnonzero(seq.shot == j)
            rows = rows[np.argsort(seq.k[rows])]
            t = int(out.n_frames[j])
            asked = _asked(seq, j, rows, float(seq.total_s[j]) if squeeze[j] else None, r_text)
            per_row[b] = {
                "fps": fps, "n_frames": t, "valid": reason[j] == "",
                "first": out.first[rows].tolist(), "last": out.last[rows].tolist(),
                "cut": seq.cut[rows].tolist(), "shot": json.dumps(asked, sort_keys=True),
                "resolved": json.dumps(resolved[j], sort_keys=True),
                "caption": caption_doc(asked, int(r_text.integers(3))),
                "caption_low": _low_caption(seq, rows, amount, duration),
                "camera.position": out.position[j, :t], "camera.rotation": out.rotation[j, :t],
                "camera.focal_length_mm": out.focal_length_mm[j, :t],
                "subject.center": subjects.center[j, :t], "subject.yaw": subjects.yaw[j, :t],
                "subject.size": subjects.size[j], "subject.abox_offset": subjects.abox_offset[j],
                "subject.abox_size": subjects.abox_size[j], "class": int(subjects.class_index[j]),
                "motion": int(subjects.motion_index[j]), "moving": bool(moving[j]),
                "n_segments": len(rows), "style": int(seq.style[j]),
            }
        valid = np.arange(out.position.shape[1])[None] < out.n_frames[:, None]
        f32 = lambda a: np.asarray(a, np.float32)  # noqa: E731  (stats of the stored values)
        canonical = N.to_canonical(f32(out.position), f32(out.rotation), f32(out.focal_length_mm),
                                   f32(subjects.center[:, :out.position.shape[1]]), f32(subjects.size),
                                   f32(subjects.yaw[:, :out.position.shape[1]]))
        sums.append(_masked_sums(canonical, valid))
    for row in per_row:
        for name in FRAME_ARRAYS:
            if not np.all(np.isfinite(row[name])):
                raise LensCraftError(f"shard {index}: the simulator returned non-finite {name}")
    ids = index * settings.shard_size + np.arange(n, dtype=np.int64)
    table = _table(per_row, ids, settings, index)
    data = S.to_parquet_bytes(table)
    counts = {"n_segments": _count([r["n_segments"] for r in per_row]),
              "style": _count([V.STYLES[r["style"]] for r in per_row]),
              "fps": _count([f"{r['fps']:g}" for r in per_row]),
              "moving": {"static": sum(not r["moving"] for r in per_row),
                         "moving": sum(r["moving"] for r in per_row)},
              "movement.type": _count([n for r in range(len(seq_all.names)) for n in seq_all.names[r]])}
    summary = {
        "index": int(index), "file": S.file_name(index), "rows": int(n),
        "sha256": S.sha256_bytes(data), "bytes": len(data), "sensor_mm": [36.0, 20.25],
        "value_counts": counts, "rejections": {"cannot_reach_final": sum(not r["valid"] for r in per_row)},
        "sums": N.merge_sums(sums),
    }
    return summary, data


def _count(values) -> dict[str, int]:
    out: dict[str, int] = {}
    for v in values:
        out[str(v)] = out.get(str(v), 0) + 1
    return dict(sorted(out.items()))


def _subset(seq: Q.SequenceBatch, shots: np.ndarray) -> Q.SequenceBatch:
    """The rows of shots ``shots`` (renumbered 0..len-1)."""
    new = -np.ones(seq.n_shots, int)
    new[shots] = np.arange(len(shots))
    keep = np.flatnonzero(new[seq.shot] >= 0)
    per_row = {f: getattr(seq, f)[keep] for f in ("k", "sign", "kind", "value", "final", "duration",
                                                  "pace", "easing", "cut", "cut_setup",
                                                  "dolly_zoom", "ride", "seg_style")}
    return Q.SequenceBatch(shot=new[seq.shot[keep]], initial=seq.initial[shots], style=seq.style[shots],
                           total_s=seq.total_s[shots].copy(), names=[seq.names[i] for i in keep],
                           **per_row)


def _table(rows: list[dict], ids, settings, index: int) -> pa.Table:
    cols: dict[str, pa.Array] = {
        "sample_id": pa.array(ids),
        "seed": pa.array(np.full(len(ids), settings.seed, np.int64)),
        "split": S.dictionary(S.split_of(ids), S.SPLITS),
        "moving": pa.array([r["moving"] for r in rows]),
        "subject.class": S.dictionary(np.array([r["class"] for r in rows]), S.CATEGORICAL["subject.class"]),
        "subject.motion": S.dictionary(np.array([r["motion"] for r in rows]), V.SUBJECT_MOTIONS),
        "fps": pa.array(np.array([r["fps"] for r in rows], np.float32)),
        "n_frames": pa.array(np.array([r["n_frames"] for r in rows], np.int32)),
        "n_segments": pa.array(np.array([r["n_segments"] for r in rows], np.int8)),
        "style": S.dictionary(np.array([r["style"] for r in rows]), V.STYLES),
        "segments.first": pa.array([r["first"] for r in rows], pa.list_(pa.int32())),
        "segments.last": pa.array([r["last"] for r in rows], pa.list_(pa.int32())),
        "segments.cut": pa.array([r["cut"] for r in rows], pa.list_(pa.bool_())),
        "shot": pa.array([r["shot"] for r in rows], pa.string()),
        "shot_resolved": pa.array([r["resolved"] for r in rows], pa.string()),
        "caption": pa.array([r["caption"] for r in rows], pa.string()),
        "caption_low": pa.array([r["caption_low"] for r in rows], pa.string()),
    }
    for name, ch in FRAME_ARRAYS.items():
        cols[name] = _list_column([np.asarray(r[name]).reshape(len(r[name]), -1) if ch else
                                   np.asarray(r[name]) for r in rows], ch)
    for name in ROW_ARRAYS:
        cols[name] = S.fixed_list(np.stack([r[name] for r in rows]))
    meta = {"format": S.FORMAT_NAME, "format_version": S.FORMAT_VERSION, "mix": "v2",
            "shard": int(index), "seed": int(settings.seed), "shard_size": int(settings.shard_size),
            "fps_choices": list(FPS_CHOICES), "duration_range_s": list(DURATION_RANGE_S),
            "sensor_mm": [36.0, 20.25]}
    schema_meta = {S.META_KEY: json.dumps(meta, sort_keys=True).encode()}
    return pa.Table.from_arrays(list(cols.values()), names=list(cols)).replace_schema_metadata(schema_meta)


def row_trajectory_v2(table: pa.Table, index: int):
    """A one-row v2 table as a ``Trajectory``: camera, subject, the asked v2 description in
    ``shot``, ``segments`` and ``shot_resolved`` (DESIGN.md §6), the rest under ``dataset``."""
    from lenscraft.trajectory import SubjectTrack, Trajectory

    row = table.to_pylist()[0]
    arr = {k: np.asarray(row[k], float) for k in (*FRAME_ARRAYS, *ROW_ARRAYS)}
    subject = SubjectTrack(
        center=arr["subject.center"], size=arr["subject.size"], yaw=arr["subject.yaw"],
        class_name=row["subject.class"], attention_center=arr["subject.abox_offset"],
        attention_size=arr["subject.abox_size"])
    segments = [{"first": int(a), "last": int(b), "cut": bool(c)}
                for a, b, c in zip(row["segments.first"], row["segments.last"], row["segments.cut"])]
    extra = {"segments": segments, "shot_resolved": json.loads(row["shot_resolved"]),
             "dataset": {"sample_id": int(row["sample_id"]), "split": row["split"],
                         "seed": int(row["seed"]), "row": int(index), "moving": bool(row["moving"]),
                         "subject_motion": row["subject.motion"], "mix": "v2",
                         "caption": row["caption"], "caption_low": row["caption_low"]}}
    return Trajectory(position=arr["camera.position"], rotation=arr["camera.rotation"],
                      focal_length_mm=arr["camera.focal_length_mm"], fps=float(row["fps"]),
                      subject=subject, shot=json.loads(row["shot"]), engine="simulator", extra=extra)
