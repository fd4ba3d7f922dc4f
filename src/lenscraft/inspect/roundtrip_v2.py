"""The v2 round trip (issue 13): sampled v2 shots filmed by the sequence simulator, read
back by the inspector alone (camera + subject boxes), compared segment by segment.

    python -m lenscraft.inspect.roundtrip_v2 [--shots 2000] [--seed 0]

Beats the sampler's amount and pace would make shorter than ``MIN_BEAT_S`` are given that
duration. Truth per segment: its movement names (``dataset.sequences`` draws them), as axis sets
(``vocabulary.MOVEMENT_AXIS``; a dolly-zoom is forward + focal), its frames, cut, the pace
its resolved amount and duration imply (as ``simulate.sequence.resolved_shot`` states it)
and the shot's style. The reading is matched segment for segment when the counts agree.
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from lenscraft.inspect.frames import SubjectArrays, measure_frames
from lenscraft.inspect.segments import read_segments
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate.sequence import TRAVEL_MIN

#: an axis moved slower than this many normal paces was not filmed (clamped; the sequence
#: simulator's own threshold for a travel)
FILMED_MIN = TRAVEL_MIN
#: the shortest beat sampled (s): the inspector's segments last 0.4 s at least, and under
#: shake a shorter beat cannot be told from it (docs/inspector.md)
MIN_BEAT_S = 0.5


#: axes whose moves make one another: a truck plus a pan is an arc (round the pivot), a
#: pedestal plus a tilt (and a dolly) a crane; over a segment they differ only in the
#: path's curvature
TRADES = ({"lateral", "yaw", "azimuth"}, {"forward", "vertical", "pitch", "elevation"})


def trade(want: frozenset, got: frozenset) -> bool:
    """True when two axis sets differ only inside one of ``TRADES``."""
    diff = {a for a, _ in want ^ got}
    return any(diff <= group for group in TRADES)


def filmed_sets(shot: dict) -> list[frozenset]:
    """The movement names of a v2 (or v1) shot's segments as film can show them: neighbours
    with the same names and no cut between are one segment (a hold then a hold is one
    hold), as the round trip counts the simulator's truth."""
    segs = shot.get("segments") or ([{"movement": shot["movement"]}] if shot.get("movement") else [])
    out: list[frozenset] = []
    for seg in segs:
        t = seg.get("movement", {}).get("type")
        names = frozenset([t] if isinstance(t, str) else (t or ()))
        if out and names == out[-1] and not seg.get("cut"):
            continue
        out.append(names)
    return out


def axis_set(names) -> frozenset:
    """Movement names -> their (axis, sign) set; a ride is one entry, static none."""
    return frozenset(a for n in names for a in V.MOVEMENT_AXIS[n])


def film_sample(n: int, seed: int = 0, fps: float = 30.0):
    """Sample and film ``n`` v2 shots -> (Filmed, SequenceBatch, SubjectBatch, true paces
    (rows,) as words)."""
    from lenscraft.dataset.sequences import sample_sequences
    from lenscraft.simulate import sequence as S
    from lenscraft.subject import sample_subjects

    rng = np.random.default_rng(seed)
    seq, cls, mot = sample_sequences(n, rng)
    # the longest shot fixes the subjects' track length
    probe = sample_subjects(cls, mot, 2, fps, np.random.default_rng(seed))
    _, duration, _ = S.resolve(seq, probe, fps)
    # a beat its amount and pace would make shorter than MIN_BEAT_S is given that duration
    # (its pace then reads slower): shorter beats are under the inspector's resolution
    short = ~np.isfinite(seq.duration) & (duration < MIN_BEAT_S)
    seq.duration[short] = MIN_BEAT_S
    _, duration, _ = S.resolve(seq, probe, fps)
    frames = int(np.round(np.bincount(seq.shot, duration, minlength=n).max() * fps)) + 2
    subjects = sample_subjects(cls, mot, frames, fps, np.random.default_rng(seed))
    out = S.film(seq, subjects, fps, np.random.default_rng(seed + 1))
    normal = S._pace_speed(seq, np.arange(len(seq.shot)), subjects.size[seq.shot]) / seq.pace[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.abs(out.amount) / normal / out.duration[:, None]
    ratio = np.where((seq.sign != 0) & np.isfinite(ratio), ratio, 0.0).max(-1)
    pace = np.array(V.PACES)[M.nearest_pace(ratio)]
    # axes the simulator could not move (a pedestal down stopped by the ground, an amount
    # clamped to nothing): under FILMED_MIN of their normal pace, they are not in the truth
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.abs(out.amount) / normal / out.duration[:, None]
    from lenscraft.simulate import moves

    names = []
    for r in range(len(seq.shot)):
        kept = []
        for name in seq.names[r]:
            axes = V.MOVEMENT_AXIS[name]
            if any(a == "ride" for a, _ in axes) or not axes:
                kept.append(name)
            elif all(rate[r, moves.AX[a]] >= FILMED_MIN for a, _ in axes if a in moves.AX):
                kept.append(name)
        names.append(tuple(kept) or ("static",))
    seq.filmed_names = names
    return out, seq, subjects, pace


def read_filmed(out, subjects, fps: float = 30.0) -> list[dict]:
    """Read every filmed shot (grouped by frame count: one vectorized pass a group)."""
    readings: list[dict | None] = [None] * len(out.n_frames)
    for t in np.unique(out.n_frames):
        idx = np.flatnonzero(out.n_frames == t)
        subj = SubjectArrays(subjects.center[idx, :t], np.broadcast_to(subjects.size[idx, None], (len(idx), t, 3)),
                             subjects.yaw[idx, :t], subjects.abox_offset[idx], subjects.abox_size[idx])
        pos, rot, foc = out.position[idx, :t], out.rotation[idx, :t], out.focal_length_mm[idx, :t]
        roi = measure_frames(pos, rot, foc, np.array([36.0, 20.25]), subj)["roi_offset"]
        for i, r in zip(idx, read_segments(pos, rot, foc, (36.0, 20.25), fps, subj, roi)):
            readings[i] = r
    return readings


def compare(out, seq, pace, readings) -> dict:
    """Recovery rates and misses by cause."""
    n = len(readings)
    count_ok = sets_ok = sets_n = pace_ok = pace_n = style_ok = traded = 0
    misses: Counter = Counter()
    for b in range(n):
        if not out.valid[b]:
            continue
        rows = np.flatnonzero(seq.shot == b)
        rows = rows[np.argsort(seq.k[rows])]
        r = readings[b]
        style_ok += r["style"] == V.STYLES[int(seq.style[b])]
        if r["style"] != V.STYLES[int(seq.style[b])]:
            misses[f"style {V.STYLES[int(seq.style[b])]} read {r['style']}"] += 1
        # neighbours the simulator filmed alike (a move clamped to nothing next to a hold)
        # are one segment on film
        rows = [row for i, row in enumerate(rows)
                if i == 0 or seq.cut[row] or seq.filmed_names[row] != seq.filmed_names[rows[i - 1]]]
        segs = r["segments"]
        if len(segs) != len(rows):
            misses[f"segments {len(rows)} read {len(segs)}"] += 1
            continue
        count_ok += 1
        for seg, row in zip(segs, rows):
            want = axis_set(seq.filmed_names[row])
            if seq.filmed_names[row] != tuple(seq.names[row]):
                misses["truth: an axis the simulator did not move (clamped), left out"] += 1
            got = axis_set(seg["names"])
            sets_n += 1
            if want == got:
                sets_ok += 1
            elif trade(want, got):
                traded += 1
                misses["set: a trade of equivalent axes (truck + pan = arc, pedestal + tilt = crane)"] += 1
            else:
                misses[f"set {'+'.join(seq.filmed_names[row])} read {'+'.join(seg['names'])}"] += 1
            # pace is read of what was filmed (a move clamped to nothing is a hold: no pace)
            moving = seq.filmed_names[row][0] not in ("static", "follow", "track")
            if moving and want == got:
                pace_n += 1
                pace_ok += seg.get("pace") == pace[row]
                if seg.get("pace") != pace[row]:
                    misses[f"pace {pace[row]} read {seg.get('pace')}"] += 1
    valid = int(out.valid.sum())
    return dict(shots=valid, count=count_ok / valid, sets=sets_ok / max(sets_n, 1),
                sets_or_trade=(sets_ok + traded) / max(sets_n, 1),
                pace=pace_ok / max(pace_n, 1), style=style_ok / valid, misses=misses)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shots", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--misses", type=int, default=40)
    args = ap.parse_args()
    if args.shots < 1:
        ap.error(f"--shots: expected at least 1, got {args.shots}")
    out, seq, subjects, pace = film_sample(args.shots, args.seed)
    res = compare(out, seq, pace, read_filmed(out, subjects))
    print(f"{res['shots']} valid shots: segment count {res['count']:.1%}, movement set "
          f"{res['sets']:.1%} ({res['sets_or_trade']:.1%} counting trades of equivalent axes), "
          f"pace {res['pace']:.1%}, style {res['style']:.1%}")
    for cause, k in res["misses"].most_common(args.misses):
        print(f"{k:5d}  {cause}")


if __name__ == "__main__":
    main()
