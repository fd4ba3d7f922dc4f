"""The v2 round trip of the learned engine: sampled v2 shots (``dataset.sequences``, as the
v2 mix draws them) filmed by the sequence simulator and by the model engine with v2
weights, both read back by the inspector alone and compared segment by segment with the
same truth (``inspect/roundtrip_v2.py``: segment count, movement set per segment, pace,
style), and each segment's frames read alone (``sets_on_spans``: movement sets even where
the segment count is misread).

    python -m lenscraft.train.roundtrip_v2 --weights runs/v2/model.safetensors [--shots 500] [--seed 9]

The model films each shot from its description (``asked_shot``: words or numbers, paces,
durations, cuts, style), around the same subject and at the simulator's frame count.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np


def asked_shot(seq, b: int, rows, asked_segments=None) -> dict:
    """The description of sampled shot ``b`` (segment ``rows`` in order), JSON-ready: its
    start setup, each segment's part as the v2 mix's ``shot`` column says it
    (``dataset.generate_v2._asked_segments``: movement names, profile, pace, amount word or
    numbers, or duration, cut and new setup) and the style, with no field left open.
    ``asked_segments``: that list for all of ``seq``'s rows, when already made."""
    from lenscraft.dataset.generate_v2 import _asked_segments
    from lenscraft.language import vocabulary as V
    from lenscraft.simulate import sequence as Q

    segs = _asked_segments(seq) if asked_segments is None else asked_segments
    initial = {f: V.SETUP_FIELDS[f][int(c)] for f, c in zip(Q.SETUP, seq.initial[b]) if c >= 0}
    return {"initial": initial, "segments": [segs[r] for r in rows], "style": V.STYLES[int(seq.style[b])]}


def film_model(weights, out, seq, subjects, fps: float, seed: int = 0):
    """The model engine's cameras for the shots of ``out`` (a ``Filmed`` of ``seq``), as a
    copy of ``out``; a shot the engine refuses is marked not valid."""
    from lenscraft.dataset.generate_v2 import _asked_segments
    from lenscraft.errors import InputError
    from lenscraft.language.schema import parse_shot
    from lenscraft.model.pipeline import generate
    from lenscraft.subject.classes import SUBJECT_CLASSES
    from lenscraft.trajectory import SubjectTrack

    names = list(SUBJECT_CLASSES)
    pos, rot, foc = out.position.copy(), out.rotation.copy(), out.focal_length_mm.copy()
    valid = out.valid.copy()
    asked_segments = _asked_segments(seq)
    for b in range(len(out.n_frames)):
        if not valid[b]:
            continue
        n = int(out.n_frames[b])
        rows = np.flatnonzero(seq.shot == b)
        rows = rows[np.argsort(seq.k[rows])]
        shot = parse_shot(asked_shot(seq, b, rows, asked_segments))
        track = SubjectTrack(center=subjects.center[b, :n], size=subjects.size[b], yaw=subjects.yaw[b, :n],
                             class_name=names[int(subjects.class_index[b])],
                             attention_center=subjects.abox_offset[b], attention_size=subjects.abox_size[b])
        try:
            traj = generate(shot, track, n, fps, seed=seed + b, weights=weights)
        except InputError:
            valid[b] = False
            continue
        pos[b, :n], rot[b, :n], foc[b, :n] = traj.position, traj.rotation, traj.focal_length_mm
    return dataclasses.replace(out, position=pos, rotation=rot, focal_length_mm=foc, valid=valid)


def sets_on_spans(filmed, seq, subjects, fps: float = 30.0) -> dict:
    """Movement sets read on the true segment spans: each segment's frames (the simulator's
    ``first`` .. ``last``, 3 frames or more) read alone by the inspector, its longest read
    segment's axis set against the truth. Unlike ``compare``'s sets, a shot whose segment
    count is misread still counts. {"segments": n, "sets": rate, "sets_or_trade": rate}."""
    from lenscraft.inspect.frames import SubjectArrays, measure_frames
    from lenscraft.inspect.roundtrip_v2 import axis_set, trade
    from lenscraft.inspect.segments import read_segments

    ok = traded = n = 0
    for r in range(len(seq.shot)):
        b, a, z = int(seq.shot[r]), int(filmed.first[r]), int(filmed.last[r]) + 1
        if not filmed.valid[b] or z - a < 3:
            continue
        subj = SubjectArrays(subjects.center[b:b + 1, a:z], np.broadcast_to(subjects.size[b:b + 1, None], (1, z - a, 3)),
                             subjects.yaw[b:b + 1, a:z], subjects.abox_offset[b:b + 1], subjects.abox_size[b:b + 1])
        pos, rot, foc = filmed.position[b:b + 1, a:z], filmed.rotation[b:b + 1, a:z], filmed.focal_length_mm[b:b + 1, a:z]
        roi = measure_frames(pos, rot, foc, np.array([36.0, 20.25]), subj)["roi_offset"]
        segs = read_segments(pos, rot, foc, (36.0, 20.25), fps, subj, roi)[0]["segments"]
        got = axis_set(max(segs, key=lambda g: g["last"] - g["first"])["names"])
        want = axis_set(seq.filmed_names[r])
        n += 1
        ok += got == want
        traded += got != want and trade(want, got)
    return {"segments": n, "sets": ok / max(n, 1), "sets_or_trade": (ok + traded) / max(n, 1)}


def roundtrip(weights, shots: int = 500, seed: int = 9) -> dict:
    """{"simulator": rates, "model": rates} on the same sampled v2 shots (``shots`` drawn;
    rates as ``inspect.roundtrip_v2.compare``, misses as their 10 commonest causes)."""
    from lenscraft.inspect.roundtrip_v2 import compare, film_sample, read_filmed

    fps = 30.0
    out, seq, subjects, pace = film_sample(shots, seed, fps)
    model = film_model(weights, out, seq, subjects, fps, seed)
    # the same shots for both: those the engine refuses (an initial setup the move cannot
    # start from, as lenscraft shoot refuses it) are left out of the simulator's figures too
    out = dataclasses.replace(out, valid=model.valid)
    res = {}
    for name, filmed in (("simulator", out), ("model", model)):
        r = compare(filmed, seq, pace, read_filmed(filmed, subjects, fps))
        r["misses"] = r["misses"].most_common(10)
        r["on_spans"] = sets_on_spans(filmed, seq, subjects, fps)
        res[name] = r
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", required=True, help="v2 model weights (lenscraft train --data-mix v2)")
    ap.add_argument("--shots", type=int, default=500)
    ap.add_argument("--seed", type=int, default=9)
    ap.add_argument("--json", action="store_true", help="print the full result as JSON")
    args = ap.parse_args()
    if args.shots < 1:
        ap.error(f"--shots: expected at least 1, got {args.shots}")
    from pathlib import Path

    from lenscraft.model.pipeline import takes_v2, v1_only_message

    if not Path(args.weights).is_file():
        ap.error(f"--weights: no such file: {args.weights}")
    if not takes_v2(args.weights):
        ap.error(f"--weights: {v1_only_message(args.weights)}")
    res = roundtrip(args.weights, args.shots, args.seed)
    if args.json:
        print(json.dumps(res, indent=2, default=str))
        return
    for name, r in res.items():
        print(f"{name:9s} {r['shots']} shots: segment count {r['count']:.1%}, movement set "
              f"{r['sets']:.1%} ({r['sets_or_trade']:.1%} with trades), pace {r['pace']:.1%}, "
              f"style {r['style']:.1%}; movement set on the true spans {r['on_spans']['sets']:.1%} "
              f"({r['on_spans']['sets_or_trade']:.1%} with trades, {r['on_spans']['segments']} segments)")
    print("model misses:")
    for cause, k in res["model"]["misses"]:
        print(f"{k:5d}  {cause}")


if __name__ == "__main__":
    main()
