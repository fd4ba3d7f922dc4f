"""Simulator throughput: compile and simulate 10,000 shots of 30 frames in one process.

    python benchmarks/bench_simulator.py [--shots 10000] [--frames 30] [--repeat 3]

Shots are sampled across the whole vocabulary (a quarter of the fields left to the
compiler, as in the round trip), half around a moving subject. Prints the best of
``--repeat`` runs of ``simulate`` (and, separately, of ``compile_codes`` and
``sample_subjects``) in shots per second. Not a test: no thresholds.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shots", type=int, default=10_000)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    from lenscraft.language import vocabulary as V
    from lenscraft.simulate import compile_codes, simulate
    from lenscraft.subject import CLASS_NAMES, sample_subjects

    rng = np.random.default_rng(args.seed)

    def draw(n):
        codes = {}
        for section, f in V.HIGH_LEVEL_FIELDS:
            c = rng.integers(0, len(V.field_values(section, f)), n)
            codes[V.field_key(section, f)] = np.where(rng.random(n) < 0.25, -1, c)
        return codes, rng.random(n) < 0.5

    cpu = {}

    def best(fn):
        times, cpus = [], []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            out = fn()
            times.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        cpu[fn] = min(cpus)
        return min(times), out

    # uniformly drawn fields contradict each other often (dollyIn to a wider shot, ...):
    # time one compile of a large draw, then keep drawing until there are enough valid shots
    codes, moving = draw(5 * args.shots)
    t_compile, compiled = best(lambda: compile_codes(codes, moving, np.random.default_rng(1)))
    n = len(moving)
    parts, moves = [], []
    while sum(len(p) for p in parts) < args.shots:
        keep = np.flatnonzero(compiled.valid)
        parts.append(compiled.instruction.subset(keep))
        moves.append(moving[keep])
        codes, moving = draw(5 * args.shots)
        compiled = compile_codes(codes, moving, np.random.default_rng(len(parts)))
    instruction = _concat(parts).subset(np.arange(args.shots))
    moving = np.concatenate(moves)
    keep = np.arange(args.shots)
    mv = moving[keep]
    cls = rng.integers(0, len(CLASS_NAMES), args.shots)
    motion = np.where(mv, rng.integers(1, len(V.SUBJECT_MOTIONS), args.shots), 0)
    t_subj, subjects = best(lambda: sample_subjects(cls, motion, args.frames, args.fps, np.random.default_rng(2)))
    sim = lambda: simulate(instruction, subjects, args.frames, args.fps, np.random.default_rng(3))
    t_sim, cam = best(sim)
    assert cam.position.shape == (args.shots, args.frames, 3)
    print(f"machine: {os.cpu_count()} CPUs; numpy {np.__version__}")
    print(f"compile_codes   {n:>7} descriptions  {t_compile:7.3f} s  {n / t_compile:10.0f} descriptions/s")
    print(f"sample_subjects {args.shots:>7} subjects      {t_subj:7.3f} s  {args.shots / t_subj:10.0f} subjects/s")
    print(f"simulate        {args.shots:>7} shots x {args.frames} fr  {t_sim:7.3f} s  {args.shots / t_sim:10.0f} shots/s"
          f"  (CPU time {cpu[sim]:.3f} s: {args.shots / cpu[sim]:.0f} shots/s)")
    print(f"load average while running: {os.getloadavg()[0]:.1f}")


def _concat(parts):
    from dataclasses import fields

    from lenscraft.simulate import InstructionBatch

    kw = {}
    for f in fields(InstructionBatch):
        if f.name == "codes":
            kw["codes"] = {k: np.concatenate([p.codes[k] for p in parts]) for k in parts[0].codes}
        elif f.name == "extra":
            kw["extra"] = {}
        else:
            kw[f.name] = np.concatenate([getattr(p, f.name) for p in parts])
    return InstructionBatch(**kw)


if __name__ == "__main__":
    main()
