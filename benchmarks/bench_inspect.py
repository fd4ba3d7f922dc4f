"""Inspector throughput: read N shots of T frames (setups every frame, movement and speed
per shot) in one batched call and print shots/second.

    python benchmarks/bench_inspect.py [--shots 10000] [--frames 30] [--repeat 3]
    python benchmarks/bench_inspect.py --v2 [--shots 2000] [--segments 3] [--seconds 4]
    python benchmarks/bench_inspect.py --v2 --no-subject [--shots 1000]

The cameras orbit random subjects at random distances (the inspector's cost does not
depend on what the shot is); no simulator needed. ``--v2`` times the v2 reading
(``inspect.read_segments``: segments, cuts, sets, pace, amount, profile, style) of v2
shots the sequence simulator films (``dataset.sequences`` mix, every duration scaled to
``--seconds``), alone and after the per-frame readings it takes its ROI from.
``--no-subject`` times the same cameras read without their subject, as tracked footage is
read (the still-run, drift and course rules of ``inspect.segments``), with the course
rule and without it (``_split_courses`` a no-op).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from lenscraft.geometry.rotations import look_at_quat
from lenscraft.inspect import inspect_batch
from lenscraft.train.precision import cpu_name


def shots(n: int, t: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    size = rng.uniform(0.2, 3.0, (n, 3))
    centre = np.zeros((n, t, 3))
    centre[..., 1] = size[:, None, 1] / 2
    yaw = rng.uniform(-np.pi, np.pi, (n, 1)) + np.linspace(0, 0.5, t)
    az = rng.uniform(-np.pi, np.pi, (n, 1)) + np.linspace(0, 1.0, t) * rng.uniform(-1, 1, (n, 1))
    el = rng.uniform(0.0, 1.2, (n, 1))
    dist = size.max(-1, keepdims=True) * rng.uniform(1.5, 6.0, (n, 1))
    pos = centre + dist[..., None] * np.stack(
        [np.sin(az) * np.cos(el), np.sin(el) + 0 * az, np.cos(az) * np.cos(el)], -1)
    rot = look_at_quat(pos, centre)
    subject = {"center": centre, "size": size, "yaw": yaw,
               "abox_offset": np.zeros((n, 3)), "abox_size": size * 0.5}
    return pos, rot, np.full((n, t), 37.52), subject


def bench_v2(args) -> None:
    from lenscraft.dataset.sequences import sample_sequences
    from lenscraft.inspect import read_segments
    from lenscraft.inspect.frames import SubjectArrays, measure_frames
    from lenscraft.simulate import sequence as S
    from lenscraft.subject import sample_subjects

    rng = np.random.default_rng(0)
    seq, cls, mot = sample_sequences(args.shots, rng, segments=args.segments)
    seq.total_s[:] = args.seconds
    t = int(round(args.seconds * 30.0)) + 1
    subjects = sample_subjects(cls, mot, t, 30.0, np.random.default_rng(0))
    out = S.film(seq, subjects, 30.0, np.random.default_rng(1))
    pos, rot, foc = out.position[:, :t], out.rotation[:, :t], out.focal_length_mm[:, :t]
    subj = SubjectArrays.from_any(subjects, args.shots, t)
    sensor = np.array([36.0, 20.25])
    roi = measure_frames(pos, rot, foc, sensor, subj)["roi_offset"]
    if args.no_subject:
        bench_no_subject(args, pos, rot, foc, sensor, t)
        return
    best = best_all = best_cpu = np.inf
    for _ in range(args.repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        read_segments(pos, rot, foc, sensor, 30.0, subj, roi)
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - start_cpu)
        start = time.perf_counter()
        arrays = inspect_batch(pos, rot, foc, sensor, 30.0, subjects)
        read_segments(pos, rot, foc, sensor, 30.0, subj, arrays["roi_offset"])
        best_all = min(best_all, time.perf_counter() - start)
    print(f"{cpu_name()}; {args.shots} v2 shots x {args.segments} segments, {args.seconds:g} s at 30 fps "
          f"({t} frames): v2 reading {args.shots / best:,.0f} shots/s wall ({best:.2f} s), "
          f"{args.shots / best_cpu:,.0f} shots/s per CPU second; with the "
          f"per-frame readings {args.shots / best_all:,.0f} shots/s ({best_all:.2f} s) "
          f"(best of {args.repeat}; load average {os.getloadavg()[0]:.1f})")


def bench_no_subject(args, pos, rot, foc, sensor, t) -> None:
    """The v2 reading of cameras without their subject, with the course rule and without
    it (``segments._split_courses`` a no-op), alternated round by round."""
    from lenscraft.inspect import read_segments
    from lenscraft.inspect import segments as SG

    rule = SG._split_courses
    best = {"with": np.inf, "without": np.inf}
    try:
        for _ in range(args.repeat):
            for label, split in (("with", rule), ("without", lambda starts, *rest: (starts, set()))):
                SG._split_courses = split
                start = time.perf_counter()
                read_segments(pos, rot, foc, sensor, 30.0)
                best[label] = min(best[label], time.perf_counter() - start)
    finally:
        SG._split_courses = rule
    print(f"{cpu_name()}; {args.shots} v2 shots x {args.segments} segments, {args.seconds:g} s at 30 fps "
          f"({t} frames), read without their subject: {args.shots / best['with']:,.0f} shots/s with the "
          f"course rule ({best['with']:.2f} s), {args.shots / best['without']:,.0f} without it "
          f"({best['without']:.2f} s) (best of {args.repeat}; load average {os.getloadavg()[0]:.1f})")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--shots", type=int, default=None)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--v2", action="store_true", help="time the v2 reading of filmed v2 shots")
    ap.add_argument("--segments", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--no-subject", action="store_true",
                    help="with --v2: read the cameras without their subject (tracked footage)")
    args = ap.parse_args()
    if args.no_subject and not args.v2:
        ap.error("--no-subject: only with --v2")
    if args.v2:
        args.shots = args.shots or 2000
        bench_v2(args)
        return
    args.shots = args.shots or 10000
    pos, rot, focal, subject = shots(args.shots, args.frames)
    best, best_cpu = np.inf, np.inf
    for _ in range(args.repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        inspect_batch(pos, rot, focal, (36.0, 20.25), 30.0, subject)
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - start_cpu)
    print(f"{args.shots} shots x {args.frames} frames: {best:.2f} s wall, {best_cpu:.2f} s CPU; "
          f"{args.shots / best:,.0f} shots/s wall, {args.shots / best_cpu:,.0f} shots/s per CPU "
          f"second (best of {args.repeat}; load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
