"""The v2 condition layout: what the network reads of a shot language v2 description
(DESIGN.md §6), for weights trained with ``ModelConfig.shot_language == "v2"``.

A shot becomes two things (``condition_of``):

- ``asked`` (10,) codes of the 10 high-level fields, as v1 weights read them: the shot's
  ``initial`` setup; ``movement.type`` / ``movement.speed`` and the ``final`` setup only
  when the shot is one segment of one movement name (else left open, -1: the segment
  rows say it);
- ``segments`` (S, SEG_DIM) float32, one row per segment, laid out as ``SEG_LAYOUT``:

  ======================  ====  ==========================================================
  block                   dims  meaning
  ======================  ====  ==========================================================
  span                    3     u0, u1, u1 - u0: where the segment starts and ends in the
                                shot's progress u = t / (n - 1) (the next segment's first
                                frame / (n - 1); the last ends at 1)
  duration                3     log(segment s), segment s / 10, log(shot s): seconds from
                                the span and the shot's frames and fps
  movement                23    open, static, then + and - of each of the 9 driven axes
                                (``moves.AXES`` without ride: forward, lateral, vertical,
                                azimuth, elevation, yaw, pitch, roll, focal), follow,
                                track, dolly-zoom: a multi-hot set, so a compound move is
                                the union of its names
  speed                   5     one-hot of the profile (``MOVEMENT_SPEEDS``) or open
  pace                    4     one-hot of slow / normal / fast or open
  amount                  11    one-hot of the word (slight .. full), "numbers" or open;
                                then angle_deg / 90, distance_ratio, distance_m / subject
                                size (its largest extent), log zoom_ratio (0 where absent)
  duration given          1     the description fixes this segment's duration_s
  cut                     1     a cut starts a new shot here
  cut setup               38    one-hot of each field of the cut's ``initial`` (camera
                                angle 5, shot size 8, view 8, framing 13) + open each
  final setup             38    the same for the segment's ``final``
  style                   4     one-hot of the segment's style (its own, else the shot's,
                                else locked)
  ======================  ====  ==========================================================

A v1 description is one segment spanning the whole shot (``Shot.segment_list``), so it and
its one-segment v2 form give the same condition (tests/test_model_v2.py). The network reads
the rows twice (``network.LensCraftNet.decode``): as extra tokens of the decoder's
cross-attention memory (the whole sequence at once), and per frame, the row of the segment
that holds the frame with the frame's progress through that segment added to its camera
query.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lenscraft.language import vocabulary as V
from lenscraft.model.config import HIGH_FIELD_KEYS

#: driven axes of the movement block (ride is said by follow / track)
AXES = tuple(a for a in V.MOVEMENT_AXES if a != "ride")
SETUP_FIELDS = tuple(V.SETUP_FIELDS)
_SETUP_DIM = sum(len(v) + 1 for v in V.SETUP_FIELDS.values())

#: block name -> width, in order
SEG_LAYOUT: dict[str, int] = {
    "span": 3, "duration": 3, "movement": 2 + 2 * len(AXES) + 3,
    "speed": len(V.MOVEMENT_SPEEDS) + 1, "pace": len(V.PACES) + 1,
    "amount": len(V.AMOUNT_WORDS) + 2 + 4, "duration_given": 1, "cut": 1,
    "cut_setup": _SETUP_DIM, "final_setup": _SETUP_DIM, "style": len(V.STYLES),
}
SEG_DIM = sum(SEG_LAYOUT.values())
_OFF = dict(zip(SEG_LAYOUT, np.cumsum([0, *SEG_LAYOUT.values()])[:-1].tolist()))


def block(name: str) -> slice:
    """Columns of block ``name`` in a segment row."""
    return slice(_OFF[name], _OFF[name] + SEG_LAYOUT[name])


@dataclass
class Condition:
    """``asked`` (10,) int64 high-level codes (-1 open); ``segments`` (S, SEG_DIM) float32."""

    asked: np.ndarray
    segments: np.ndarray


def spans_of(first, n_frames: int) -> np.ndarray:
    """(S, 2) progress spans [u0, u1] of segments whose first frames are ``first`` (S,) in a
    shot of ``n_frames``: u0 = first / (n - 1), u1 = the next segment's u0 (1 for the last)."""
    first = np.asarray(first, float)
    u0 = first / max(n_frames - 1, 1)
    u1 = np.append(u0[1:], 1.0)
    return np.stack([u0, u1], -1)


def _setup_hot(out: np.ndarray, at: int, setup) -> None:
    for f in SETUP_FIELDS:
        values = V.SETUP_FIELDS[f]
        v = None if setup is None else getattr(setup, f)
        out[at + (values.index(v) if v is not None else len(values))] = 1.0
        at += len(values) + 1


def segment_row(seg, u0: float, u1: float, seconds: float, shot_seconds: float,
                subject_extent: float, shot_style: str | None) -> np.ndarray:
    """One ``Segment`` (language/schema.py) as a (SEG_DIM,) row of ``SEG_LAYOUT``."""
    row = np.zeros(SEG_DIM, np.float32)
    row[block("span")] = (u0, u1, u1 - u0)
    row[block("duration")] = (math.log(max(seconds, 1e-3)), seconds / 10.0,
                              math.log(max(shot_seconds, 1e-3)))
    mv = seg.movement
    names = mv.names()
    m = _OFF["movement"]
    if not names:
        row[m] = 1.0  # open: the compiler picks
    for n in names:
        if n == "static":
            row[m + 1] = 1.0
        elif n in ("follow", "track"):
            row[m + 2 + 2 * len(AXES) + (0 if n == "follow" else 1)] = 1.0
        else:
            for axis, sign in V.MOVEMENT_AXIS[n]:
                row[m + 2 + 2 * AXES.index(axis) + (0 if sign > 0 else 1)] = 1.0
        if n in ("dollyOutZoomIn", "dollyInZoomOut"):
            row[m + 2 + 2 * len(AXES) + 2] = 1.0
    s = _OFF["speed"]
    row[s + (V.MOVEMENT_SPEEDS.index(mv.speed) if mv.speed else len(V.MOVEMENT_SPEEDS))] = 1.0
    p = _OFF["pace"]
    row[p + (V.PACES.index(mv.pace) if mv.pace else len(V.PACES))] = 1.0
    a, words = _OFF["amount"], len(V.AMOUNT_WORDS)
    amount = mv.amount
    if amount is None:
        row[a + words + 1] = 1.0
    elif isinstance(amount, str):
        row[a + V.AMOUNT_WORDS.index(amount)] = 1.0
    else:
        row[a + words] = 1.0
        nums = a + words + 2
        if amount.angle_deg is not None:
            row[nums] = amount.angle_deg / 90.0
        if amount.distance_ratio is not None:
            row[nums + 1] = amount.distance_ratio
        if amount.distance_m is not None:
            row[nums + 2] = amount.distance_m / max(subject_extent, 1e-9)
        if amount.zoom_ratio is not None:
            row[nums + 3] = math.log(amount.zoom_ratio)
    row[_OFF["duration_given"]] = float(seg.duration_s is not None)
    row[_OFF["cut"]] = float(bool(seg.cut))
    _setup_hot(row, _OFF["cut_setup"], seg.initial)
    _setup_hot(row, _OFF["final_setup"], seg.final)
    style = seg.style or shot_style or "locked"
    row[_OFF["style"] + V.STYLES.index(style)] = 1.0
    return row


def asked_codes(shot) -> np.ndarray:
    """(10,) high-level codes of a ``Shot`` under the v2 layout (module docstring)."""
    out = np.full(len(HIGH_FIELD_KEYS), -1, np.int64)
    segs = shot.segment_list()
    one = segs[0] if len(segs) == 1 and not isinstance(segs[0].movement.type, tuple) else None
    for i, key in enumerate(HIGH_FIELD_KEYS):
        section, field = key.split(".")
        if section == "initial":
            value = getattr(shot.initial, field)
        elif one is None:
            value = None
        elif section == "movement":
            value = getattr(one.movement, field)
        else:
            value = None if one.final is None else getattr(one.final, field)
        if value is not None:
            out[i] = V.field_values(section, field).index(value)
    return out


def condition_of(shot, first, n_frames: int, fps: float, subject_extent: float) -> Condition:
    """The condition of a ``Shot`` filmed in ``n_frames`` at ``fps`` whose segments start at
    frames ``first`` (S,) (``segment_table``; a one-segment shot: ``[0]``).
    ``subject_extent``: the subject's largest VBox extent (m)."""
    segs = shot.segment_list()
    if len(first) != len(segs):
        raise ValueError(f"{len(first)} segment starts for {len(segs)} segments")
    spans = spans_of(first, n_frames)
    total = (n_frames - 1) / fps
    rows = [segment_row(seg, float(u0), float(u1), (u1 - u0) * total, total, subject_extent, shot.style)
            for seg, (u0, u1) in zip(segs, spans)]
    return Condition(asked_codes(shot), np.stack(rows))


def segment_table(shot, subject, n_frames: int, fps: float) -> tuple[list[int], list[int], list[bool], dict | None]:
    """Where each segment of ``shot`` starts and ends when it is filmed in ``n_frames`` at
    ``fps`` around ``subject`` (a ``SubjectTrack``), as the sequence simulator times it
    (``simulate.sequence.resolve``: amount / pace, scaled to the frames): (first, last, cut,
    shot_resolved). A one-segment shot spans every frame (shot_resolved None: nothing to
    resolve beyond the v1 fields)."""
    segs = shot.segment_list()
    if len(segs) == 1:
        return [0], [n_frames - 1], [False], None
    from lenscraft.errors import InputError
    from lenscraft.simulate import sequence as S
    from lenscraft.subject import SubjectBatch

    batch = SubjectBatch.from_tracks([subject])
    seq = S.from_shots([shot], np.asarray(batch.moving), fps, frames=[n_frames])
    amount, duration, reason = S.resolve(seq, batch, fps)
    if reason[0]:
        raise InputError(reason[0])
    _, _, first, last, _ = S.frame_spans(seq, duration, fps)
    order = np.argsort(seq.k)
    first, last = first[order], last[order]
    if np.any(last < first):
        k = int(np.flatnonzero(last < first)[0])
        raise InputError(f"segments[{k}]: shorter than one frame in {n_frames} frames at {fps:g} fps; "
                         "give more frames or make it longer")
    resolved = S.resolved_shot(shot, seq, amount, duration, batch, 0)
    return first.tolist(), last.tolist(), seq.cut[order].tolist(), resolved


def pad_conditions(conds: list[Condition]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Conditions of one batch -> asked (B, 10), segments (B, S, SEG_DIM) zero-padded to the
    most segments, seg_valid (B, S) bool."""
    s = max(len(c.segments) for c in conds)
    segs = np.zeros((len(conds), s, SEG_DIM), np.float32)
    valid = np.zeros((len(conds), s), bool)
    for i, c in enumerate(conds):
        segs[i, : len(c.segments)] = c.segments
        valid[i, : len(c.segments)] = True
    return np.stack([c.asked for c in conds]), segs, valid
