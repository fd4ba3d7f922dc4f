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
from dataclasses import fields, replace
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
#: the description columns' JSON (``json.dumps(..., sort_keys=True)``)
_JSON = json.JSONEncoder(sort_keys=True)


#: axes that carry an amount (ride says only "with the subject")
_AMOUNT_AXES = np.array([a != "ride" for a in moves.AXES])
_AXIS_UNIT = [V.AXIS_UNIT[a] for a in moves.AXES]
_AMOUNT_WORDS = ("slight", "small", "medium", "large")


def _word_values() -> np.ndarray:
    """(words, A) each amount word's value on each axis (NaN where it has none: ride)."""
    out = np.full((len(_AMOUNT_WORDS), len(moves.AXES)), np.nan)
    for w, word in enumerate(_AMOUNT_WORDS):
        for a in moves.AXES:
            if a != "ride":
                out[w, moves.AX[a]] = Q._word_amount(a, word, "")[1]
    return out


_WORD_VALUES = _word_values()


def _asked_segments(seq: Q.SequenceBatch) -> list[dict]:
    """Each segment row's part of the asked description (JSON-ready): its movement names,
    profile, pace, amount (the word when every driven axis holds its word's value, else
    the numbers drawn) or duration, cut and new setup."""
    driven = (seq.sign != 0) & _AMOUNT_AXES[None]
    amounted = driven.any(1) & np.all(~driven | (seq.kind != Q.KIND_NONE), axis=1)
    # math.isclose(v, word value, rel_tol=1e-9) on every driven axis
    close = np.abs(seq.value[:, None] - _WORD_VALUES[None]) <= \
        1e-9 * np.maximum(np.abs(seq.value[:, None]), np.abs(_WORD_VALUES[None]))
    fits = np.all(~driven[:, None] | close, axis=2)  # (n, words)
    word = np.where(fits.any(1), fits.argmax(1), -1)
    timed = np.isfinite(seq.duration)
    dur = np.where(timed, seq.duration, 0.0).tolist()
    easing, pace = seq.easing.tolist(), seq.pace.tolist()
    cut, cut_setup = seq.cut.tolist(), seq.cut_setup.tolist()
    out = []
    for r, names in enumerate(seq.names):
        mv: dict[str, Any] = {"type": list(names) if len(names) > 1 else names[0]}
        if names != ("static",):
            mv["speed"] = Q.SPEED_OF_EASING[easing[r]]
            mv["pace"] = M.PACE_OF_FACTOR[pace[r]]
        if amounted[r]:
            mv["amount"] = _AMOUNT_WORDS[word[r]] if word[r] >= 0 else \
                _amount_numbers(seq.value[r], np.flatnonzero(driven[r]))
        seg: dict[str, Any] = {"movement": mv}
        if timed[r]:
            seg["duration_s"] = round(dur[r], 3)
        if cut[r]:
            seg["cut"] = True
            seg["initial"] = {f: V.SETUP_FIELDS[f][c] for f, c in zip(Q.SETUP, cut_setup[r]) if c >= 0}
        out.append(seg)
    return out


def _amount_numbers(value: np.ndarray, axes) -> dict[str, float]:
    """The amount asked in numbers, one per unit (the last driven axis of each unit)."""
    amt: dict[str, float] = {}
    for i in axes:
        v = float(value[i])
        unit = _AXIS_UNIT[i]
        if unit == "angle":
            amt["angle_deg"] = round(float(np.degrees(v)), 3)
        elif unit == "distance":
            amt["distance_ratio"] = round(v, 4)
        else:
            amt["zoom_ratio"] = round(float(np.exp(v)), 4)
    return amt


def _low_bodies(seq: Q.SequenceBatch, amount, duration) -> list[str]:
    """Each segment row's low-level words: its axes with signed amounts in units, the
    duration and the easing ("yaw +12.0 deg, focal x1.2 over 2.50 s, easeInOutSine")."""
    deg = np.degrees(amount).tolist()
    dist = amount.tolist()
    zoom = np.exp(amount).tolist()
    driven = (seq.sign != 0).tolist()
    dz = seq.dolly_zoom.tolist()
    easing = seq.easing.tolist()
    dur = np.asarray(duration, float).tolist()
    axes = list(enumerate(moves.AXES))
    out = []
    for r in range(len(dur)):
        bits = []
        on = driven[r]
        for i, a in axes:
            if not on[i]:
                continue
            unit = _AXIS_UNIT[i]
            if a == "ride":
                bits.append("ride with the subject")
            elif unit == "angle":
                bits.append(f"{a} {deg[r][i]:+.1f} deg")
            elif unit == "distance":
                bits.append(f"{a} {dist[r][i]:+.3g} m")
            else:
                bits.append(f"focal x{zoom[r][i]:.3g}")
        if dz[r]:
            bits.append("focal keeps the subject's size")
        out.append(f"{', '.join(bits) or 'hold'} over {dur[r]:.2f} s, {V.EASINGS[easing[r]]}")
    return out


def _low_join(bodies: list[str], cuts: list[bool]) -> str:
    return "; ".join(f"segment {j + 1}" + (" (cut to a new setup): " if c else ": ") + body
                     for j, (body, c) in enumerate(zip(bodies, cuts)))


_ROW_FIELDS = ("shot", "k", "sign", "kind", "value", "final", "duration", "pace", "easing", "cut",
               "cut_setup", "dolly_zoom", "ride", "seg_style")


def _masked_sums(canonical: dict[str, np.ndarray], valid: np.ndarray) -> dict[str, list]:
    """``normalization.partial_sums`` over the valid frames (B, T) only: the padding weighted
    0, a channel at a time (a 1-D sum is pairwise and fast; no BLAS, whose threads a
    one-worker run does not limit)."""
    w = valid.reshape(-1).astype(np.float64)
    n_valid = int(valid.sum())
    out = {}
    for name, ch in N.FEATURES.items():
        x = canonical[name]
        if x.shape[1] == valid.shape[1]:
            x = x.reshape(-1, ch)
            wx = [w * x[:, c] for c in range(ch)]
            out[name] = [n_valid, [float(v.sum()) for v in wx],
                         [float((v * x[:, c]).sum()) for c, v in enumerate(wx)]]
        else:
            x = x.reshape(-1, ch)
            out[name] = [len(x), x.sum(axis=0).tolist(), np.square(x).sum(axis=0).tolist()]
    return out


#: shots of one fps group are filmed in this many batches of like length (fewer padded
#: frames; each batch costs a pass over the segment index)
LENGTH_BATCHES = 3
#: a batch's subject tracks run this many seconds past its longest shot (the simulator
#: smooths the heading a carried camera turns with over the track: its end must not be near)
SUBJECT_SPARE_S = 1


class _Film:
    """One fps group filmed: per shot (B,) the frame count, subjects, validity and squeeze;
    per row the resolved amounts, durations and frame spans; and the batches of like length
    it was rendered in (``parts``: (shots of the group, ``Filmed``, trimmed subjects))."""

    def __init__(self, subjects, amount, duration, reason, squeeze, first, last, n_frames, parts):
        self.subjects, self.amount, self.duration, self.reason = subjects, amount, duration, reason
        self.squeeze, self.first, self.last, self.n_frames = squeeze, first, last, n_frames
        self.parts = parts


def _batches(n_frames: np.ndarray, seq: Q.SequenceBatch) -> list[np.ndarray]:
    """The shots of a group in ``LENGTH_BATCHES`` batches of like frame count (each sorted)."""
    order = np.argsort(n_frames, kind="stable")
    return [np.sort(b) for b in np.array_split(order, min(LENGTH_BATCHES, len(n_frames))) if len(b)]


def _film_group(seq: Q.SequenceBatch, cls, mot, fps: float, r_subject, r_sim) -> _Film:
    """Resolve, bound the durations, sample the subjects and film one fps group.

    ``resolve`` reads each subject at its first frame only, so it runs once, on a
    two-frame probe of the same subjects (same seed: same sizes, start poses and
    headings); a squeezed shot's durations are then scaled as ``resolve`` scales a fixed
    total (every segment in proportion, the amounts kept). The shots are rendered in
    ``LENGTH_BATCHES`` batches of like frame count, each padded only to its longest shot
    (the subjects trimmed alike, ``SUBJECT_SPARE_S`` to spare), drawing the style noise
    from ``r_sim`` batch after batch: only the style noise differs from one batch."""
    from lenscraft.subject import SubjectBatch, sample_subjects

    seed = int(r_subject.integers(2**31))
    probe = sample_subjects(cls, mot, 2, fps, np.random.default_rng(seed))
    start: list = []
    amount, duration, reason = Q.resolve(seq, probe, fps, start_out=start)
    total = np.bincount(seq.shot, duration, minlength=seq.n_shots)
    lo, hi = DURATION_RANGE_S
    squeeze = (total < lo) | (total > hi)
    seq.total_s = np.where(squeeze, np.clip(total, lo, hi), np.nan)
    scale = np.where(np.isfinite(seq.total_s), seq.total_s / np.maximum(total, 1e-12), 1.0)
    duration = duration * scale[seq.shot]
    frames = int(round(fps * min(max(total.max(), lo), hi))) + 1
    subjects = sample_subjects(cls, mot, frames, fps, np.random.default_rng(seed))
    _, _, first, last, n_frames = Q.frame_spans(seq, duration, fps)
    state = start[0]
    parts = []
    for shots in _batches(n_frames, seq):
        t_sub = min(int(n_frames[shots].max()) + SUBJECT_SPARE_S * int(round(fps)) + 2, subjects.n_frames)
        part, keep = _subset(seq, shots, rows_too=True)
        trimmed = SubjectBatch(subjects.center[shots, :t_sub], subjects.size[shots],
                               subjects.yaw[shots, :t_sub], subjects.abox_offset[shots],
                               subjects.abox_size[shots], subjects.class_index[shots],
                               subjects.motion_index[shots])
        st = replace(state, **{f.name: getattr(state, f.name)[shots] for f in fields(state)})
        out = Q.render(part, trimmed, fps, amount[keep], duration[keep], r_sim, start=st)
        parts.append((shots, out, trimmed))
    return _Film(subjects, amount, duration, reason, squeeze, first, last, n_frames, parts)


def _gather(parts: list[np.ndarray], lengths: list[np.ndarray], where: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Concatenated rows of ragged groups in shard order: ``parts[g]`` the group's rows
    back to back (sum(lengths[g]), ...), ``where`` (B, 2) each shard row's (group, index
    in the group) -> (values (sum, ...), offsets (B + 1,) int32)."""
    sizes = np.concatenate(lengths).astype(np.int64)  # every group's rows, group after group
    first = np.cumsum([0] + [len(n) for n in lengths])[where[:, 0]] + where[:, 1]
    n = sizes[first]
    src = (np.cumsum(sizes) - sizes)[first]
    offsets = np.concatenate([[0], np.cumsum(n)])
    idx = np.arange(offsets[-1]) - np.repeat(offsets[:-1] - src, n)
    return np.concatenate(parts)[idx], offsets.astype(np.int32)


def _frame_columns(batches: list[tuple[np.ndarray, dict[str, np.ndarray]]],
                   offsets: np.ndarray) -> dict[str, np.ndarray]:
    """float32 (sum of frames, C) or (sum,) per ``FRAME_ARRAYS`` column: the valid frames of
    padded batches ``(shard rows (B_i,), {column: (B_i, T_i, ...)})``, row after row in
    shard order (``offsets`` (rows + 1,) where each shard row starts)."""
    out = {name: np.empty((int(offsets[-1]),) + ((ch,) if ch else ()), np.float32)
           for name, ch in FRAME_ARRAYS.items()}
    for rows, arrays in batches:
        n = np.diff(offsets)[rows]
        t_n = next(iter(arrays.values())).shape[1]
        src = np.flatnonzero(np.arange(t_n)[None] < n[:, None])
        dst = np.arange(len(src)) - np.repeat(np.cumsum(n) - n - offsets[rows], n)
        for name, arr in arrays.items():
            out[name][dst] = arr.reshape((-1,) + out[name].shape[1:])[src]
    return out


def _list_array(values: np.ndarray, offsets: np.ndarray, channels: int, dtype) -> pa.Array:
    """list<fixed_size_list<T, C>> (or list<T>) from values (N, C) or (N,) and offsets."""
    flat: pa.Array = pa.array(np.ascontiguousarray(values, dtype).reshape(-1))
    if channels:
        flat = pa.FixedSizeListArray.from_arrays(flat, channels)
    return pa.ListArray.from_arrays(pa.array(offsets), flat)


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
    col: dict[str, Any] = {k: [None] * n for k in ("shot", "shot_resolved", "caption", "caption_low")}
    n_frames, valid_of = np.zeros(n, np.int32), np.zeros(n, bool)
    shoved_of = np.zeros(n, bool)
    moving_of, class_of, motion_of = np.zeros(n, bool), np.zeros(n, int), np.zeros(n, int)
    row_arrays = {name: np.zeros((n, 3)) for name in ROW_ARRAYS}
    where = np.zeros((n, 2), np.int64)  # (fps group, shot in the group)
    frames: list[tuple[np.ndarray, dict[str, np.ndarray]]] = []  # (shard rows, padded arrays)
    seg_parts: dict[str, list] = {"first": [], "last": [], "cut": []}
    n_segs: list[np.ndarray] = []
    sums = []
    random, integers = r_text.random, r_text.integers
    styles = [V.STYLES[int(s)] for s in seq_all.style]
    for fps in FPS_CHOICES:
        shots = np.flatnonzero(fps_of == fps)
        if not len(shots):
            continue
        g = len(n_segs)
        seq = _subset(seq_all, shots)
        film = _film_group(seq, cls_all[shots], mot_all[shots], fps, r_subject, r_sim)
        subjects, amount, duration, squeeze = film.subjects, film.amount, film.duration, film.squeeze
        resolved = Q.resolved_shots(seq, amount, duration, subjects)
        order = np.lexsort((seq.k, seq.shot))  # rows shot by shot, in segment order
        per_shot = np.bincount(seq.shot, minlength=len(shots))
        bounds = np.concatenate([[0], np.cumsum(per_shot)]).tolist()
        asked_segs = _asked_segments(seq)
        bodies = _low_bodies(seq, amount, duration)
        cut = seq.cut.tolist()
        initial = seq.initial.tolist()
        total_s = seq.total_s.tolist()
        order_l = order.tolist()
        for j, b in enumerate(shots.tolist()):
            rows = order_l[bounds[j]:bounds[j + 1]]
            # the asked start setup leaves each field open at OPEN_RATE (one draw a field)
            opened = {f: V.SETUP_FIELDS[f][c] for f, c in zip(Q.SETUP, initial[j]) if random() >= OPEN_RATE}
            asked: dict[str, Any] = {"initial": opened, "segments": [asked_segs[r] for r in rows],
                                     "style": styles[b]}
            if squeeze[j]:
                asked["duration_s"] = round(total_s[j], 3)
            col["shot"][b] = _JSON.encode(asked)
            col["shot_resolved"][b] = _JSON.encode(resolved[j])
            col["caption"][b] = caption_doc(asked, int(integers(3)))
            col["caption_low"][b] = _low_join([bodies[r] for r in rows], [cut[r] for r in rows])
        for part, out, trimmed in film.parts:
            t = out.n_frames
            t_n = out.position.shape[1]
            valid = np.arange(t_n)[None] < t[:, None]
            # the stored values (float32), once for the columns and for their statistics
            stored = {name: np.asarray(a, np.float32) for name, a in (
                ("camera.position", out.position), ("camera.rotation", out.rotation),
                ("camera.focal_length_mm", out.focal_length_mm),
                ("subject.center", trimmed.center[:, :t_n]), ("subject.yaw", trimmed.yaw[:, :t_n]))}
            frames.append((shots[part], stored))
            canonical = N.to_canonical(stored["camera.position"], stored["camera.rotation"],
                                       stored["camera.focal_length_mm"], stored["subject.center"],
                                       np.asarray(trimmed.size, np.float32), stored["subject.yaw"])
            sums.append(_masked_sums(canonical, valid))
        seg_parts["first"].append(film.first[order])
        seg_parts["last"].append(film.last[order])
        seg_parts["cut"].append(seq.cut[order])
        n_segs.append(per_shot)
        where[shots, 0], where[shots, 1] = g, np.arange(len(shots))
        n_frames[shots], valid_of[shots] = film.n_frames, film.reason == ""
        for part, out, _trimmed in film.parts:  # a subject that runs into the camera shoves it
            shoved_of[shots[part]] = out.shoved >= 0
        valid_of[shots] &= ~shoved_of[shots]
        moving_of[shots] = np.asarray(subjects.moving)
        class_of[shots], motion_of[shots] = subjects.class_index, subjects.motion_index
        for name, key in zip(ROW_ARRAYS, ("size", "abox_offset", "abox_size")):
            row_arrays[name][shots] = getattr(subjects, key)
    columns: dict[str, pa.Array] = {}
    frame_offsets = np.concatenate([[0], np.cumsum(n_frames)]).astype(np.int32)
    frame_values = _frame_columns(frames, frame_offsets)
    for name, ch in FRAME_ARRAYS.items():
        values = frame_values[name]
        if not np.all(np.isfinite(values)):
            raise LensCraftError(f"shard {index}: the simulator returned non-finite {name}")
        columns[name] = _list_array(values, frame_offsets, ch, np.float32)
    for key, dtype in (("first", np.int32), ("last", np.int32), ("cut", np.bool_)):
        values, offsets = _gather(seg_parts[key], n_segs, where)
        columns[f"segments.{key}"] = _list_array(values, offsets, 0, dtype)
    n_segments = np.diff(offsets)
    ids = index * settings.shard_size + np.arange(n, dtype=np.int64)
    table = _table(ids, settings, index, columns, col, row_arrays, fps_of, n_frames, n_segments,
                   moving_of, class_of, motion_of, seq_all.style)
    data = S.to_parquet_bytes(table)
    counts = {"n_segments": _count(n_segments.tolist()),
              "style": _count(styles),
              "fps": _count([f"{f:g}" for f in fps_of.tolist()]),
              "moving": {"static": int(n - moving_of.sum()), "moving": int(moving_of.sum())},
              "movement.type": _count([m for names in seq_all.names for m in names])}
    summary = {
        "index": int(index), "file": S.file_name(index), "rows": int(n),
        "sha256": S.sha256_bytes(data), "bytes": len(data), "sensor_mm": [36.0, 20.25],
        "value_counts": counts, "rejections": {"cannot_reach_final": int(n - valid_of.sum() - shoved_of.sum()),
                       "subject_runs_into_camera": int(shoved_of.sum())},
        "sums": N.merge_sums(sums),
    }
    return summary, data


def _count(values) -> dict[str, int]:
    out: dict[str, int] = {}
    for v in values:
        out[str(v)] = out.get(str(v), 0) + 1
    return dict(sorted(out.items()))


def _subset(seq: Q.SequenceBatch, shots: np.ndarray, rows_too: bool = False):
    """The rows of shots ``shots`` (renumbered 0..len-1) (and, with ``rows_too``, the
    indices of those rows in ``seq``)."""
    new = -np.ones(seq.n_shots, int)
    new[shots] = np.arange(len(shots))
    keep = np.flatnonzero(new[seq.shot] >= 0)
    per_row = {f: getattr(seq, f)[keep] for f in _ROW_FIELDS if f != "shot"}
    out = Q.SequenceBatch(shot=new[seq.shot[keep]], initial=seq.initial[shots], style=seq.style[shots],
                          total_s=seq.total_s[shots].copy(), names=[seq.names[i] for i in keep],
                          **per_row)
    return (out, keep) if rows_too else out


def _table(ids, settings, index: int, arrays: dict[str, pa.Array], text: dict[str, list],
           row_arrays: dict[str, np.ndarray], fps, n_frames, n_segments, moving, class_index,
           motion_index, style) -> pa.Table:
    cols: dict[str, pa.Array] = {
        "sample_id": pa.array(ids),
        "seed": pa.array(np.full(len(ids), settings.seed, np.int64)),
        "split": S.dictionary(S.split_of(ids), S.SPLITS),
        "moving": pa.array(moving),
        "subject.class": S.dictionary(class_index, S.CATEGORICAL["subject.class"]),
        "subject.motion": S.dictionary(motion_index, V.SUBJECT_MOTIONS),
        "fps": pa.array(np.asarray(fps, np.float32)),
        "n_frames": pa.array(np.asarray(n_frames, np.int32)),
        "n_segments": pa.array(np.asarray(n_segments, np.int8)),
        "style": S.dictionary(np.asarray(style), V.STYLES),
        "segments.first": arrays["segments.first"],
        "segments.last": arrays["segments.last"],
        "segments.cut": arrays["segments.cut"],
        "shot": pa.array(text["shot"], pa.string()),
        "shot_resolved": pa.array(text["shot_resolved"], pa.string()),
        "caption": pa.array(text["caption"], pa.string()),
        "caption_low": pa.array(text["caption_low"], pa.string()),
    }
    for name in FRAME_ARRAYS:
        cols[name] = arrays[name]
    for name in ROW_ARRAYS:
        cols[name] = S.fixed_list(row_arrays[name])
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
