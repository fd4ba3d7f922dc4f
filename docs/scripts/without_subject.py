"""LensCraft's own shots read without their subject, as a user reads an exported camera
path alone: how often the inspector v2 still finds each shot's segment count, with the
rules for paths without a subject (tracked footage) and without each of them.
docs/inspector.md ("Paths without a subject") quotes it.

    python docs/scripts/without_subject.py [--shots 2000] [--seed 0]

The shots are the v2 round trip's sample (``roundtrip_v2.film_sample``); those whose
subject stands still are read (a moving subject's follow is another motion without it).
Variants: as shipped; without the course rule (``segments._split_courses`` a no-op);
without the still-run rule (``segments._split_still`` a no-op).
"""
import argparse

import numpy as np

from lenscraft.inspect import roundtrip_v2 as RT
from lenscraft.inspect import segments as S


def read_all(out, fps=30.0):
    """v2 readings of every filmed shot without its subject (one pass per frame count)."""
    readings = [None] * len(out.n_frames)
    for t in np.unique(out.n_frames):
        idx = np.flatnonzero(out.n_frames == t)
        got = S.read_segments(out.position[idx, :t], out.rotation[idx, :t], out.focal_length_mm[idx, :t],
                              (36.0, 20.25), fps)
        for i, r in zip(idx, got):
            readings[i] = r
    return readings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shots", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.shots < 1:
        ap.error(f"--shots must be at least 1, got {args.shots}")
    out, seq, subjects, _ = RT.film_sample(args.shots, seed=args.seed)
    still = np.linalg.norm(subjects.center - subjects.center[:, :1], axis=-1).max(-1) < 1e-6
    rows = [b for b in range(len(out.n_frames)) if out.valid[b] and still[b]]
    truth = {b: int(np.sum(seq.shot == b)) for b in rows}
    variants = {"as shipped": {}, "without the course rule": {"_split_courses": lambda starts, *rest: (starts, set())},
                "without the still-run rule": {"_split_still": lambda starts, still, fps: starts}}
    base = None
    for label, patch in variants.items():
        saved = {k: getattr(S, k) for k in patch}
        for k, v in patch.items():
            setattr(S, k, v)
        try:
            readings = read_all(out)
        finally:
            for k, v in saved.items():
                setattr(S, k, v)
        right = sum(len(readings[b]["segments"]) == truth[b] for b in rows)
        line = f"{label:28s} segment count right in {right} of {len(rows)} ({100 * right / len(rows):.1f}%)"
        if base is None:
            base = readings
        else:
            differ = [b for b in rows if [s["names"] for s in readings[b]["segments"]]
                      != [s["names"] for s in base[b]["segments"]]]
            gain = sum(len(base[b]["segments"]) == truth[b] and len(readings[b]["segments"]) != truth[b]
                       for b in differ)
            loss = sum(len(base[b]["segments"]) != truth[b] and len(readings[b]["segments"]) == truth[b]
                       for b in differ)
            line += (f"; {len(differ)} shots read otherwise: the count right as shipped only in {gain},"
                     f" here only in {loss}")
        print(line)


if __name__ == "__main__":
    main()
