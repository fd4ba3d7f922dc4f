"""Throughput of the v2 sequence simulator (``simulate.sequence``): sampled v2 shots of a
fixed segment count and duration, resolved and rendered in one batch.

    python benchmarks/bench_sequences.py [--shots 3000] [--segments 3] [--seconds 4] [--fps 30]

Shots come from ``dataset.sequences.sample_sequences`` (compound sets, holds, cuts, every
pace, amount and style; half around moving subjects), their durations scaled to
``--seconds``. Prints the best of ``--repeat`` runs in shots per second (sampling the
descriptions and the subjects is timed separately). Not a test: no thresholds.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from lenscraft.train.precision import cpu_name


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shots", type=int, default=3000)
    ap.add_argument("--segments", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    from lenscraft.dataset.sequences import sample_sequences
    from lenscraft.simulate import sequence as S
    from lenscraft.subject import sample_subjects

    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    seq, cls, mot = sample_sequences(args.shots, rng, segments=args.segments)
    seq.total_s[:] = args.seconds
    t_sample = time.perf_counter() - t0
    frames = int(round(args.seconds * args.fps)) + 1
    t0 = time.perf_counter()
    subjects = sample_subjects(cls, mot, frames, args.fps, np.random.default_rng(args.seed))
    t_subjects = time.perf_counter() - t0
    best, best_cpu = np.inf, np.inf
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = S.film(seq, subjects, args.fps, np.random.default_rng(1))
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    print(f"{cpu_name()}; {args.shots} shots x {args.segments} segments, {args.seconds:g} s at "
          f"{args.fps:g} fps ({frames} frames), valid {out.valid.mean():.1%}")
    print(f"film (resolve + render): {args.shots / best:,.0f} shots/s ({best:.3f} s wall; "
          f"CPU time {best_cpu:.3f} s: {args.shots / best_cpu:,.0f} shots/s)")
    print(f"load average while running: {os.getloadavg()[0]:.1f}")
    print(f"sample descriptions: {args.shots / t_sample:,.0f} shots/s; subjects: "
          f"{args.shots / t_subjects:,.0f} shots/s")


if __name__ == "__main__":
    main()
