"""Inspector throughput: read N shots of T frames (setups every frame, movement and speed
per shot) in one batched call and print shots/second.

    python benchmarks/bench_inspect.py [--shots 10000] [--frames 30] [--repeat 3]

The cameras orbit random subjects at random distances (the inspector's cost does not
depend on what the shot is); no simulator needed.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from lenscraft.geometry.rotations import look_at_quat
from lenscraft.inspect import inspect_batch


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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--shots", type=int, default=10000)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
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
