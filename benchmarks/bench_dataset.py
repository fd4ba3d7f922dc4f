"""Benchmark of ``lenscraft dataset generate``: wall time and peak memory of the whole
process tree (the CLI process and its workers), at 1 and 2 workers.

Each configuration runs the real command in a fresh subprocess into a fresh folder; the
wall time includes interpreter start-up, every shard written and the manifest. Memory is
sampled every 0.1 s from /proc over the process and all its descendants: the sum of RSS
(an over-estimate: shared pages count once per process) and the sum of PSS (shared pages
split between the processes sharing them). Linux only (/proc).

    python benchmarks/bench_dataset.py --samples 100000 --workers 1 2
    python benchmarks/bench_dataset.py --mix v2 --samples 100000 --workers 2 --repeat 2

``--in-process N`` instead makes N shards spread over the run in this process (no CLI,
no workers) and reports the CPU seconds per shard and where they go: the simulator's
resolve and render, the subjects, the sampler, the statistics, Parquet, the rest.

    OMP_NUM_THREADS=1 python benchmarks/bench_dataset.py --mix v2 --in-process 10

Also reported: CPU seconds of the tree (user + sys; on a shared machine the wall time
depends on the others' load, the CPU time much less) and the load average around the run.

Targets: 100,000 shots of 30 frames (issue 3), and 100,000 shots of the v2 mix (1-12 s at
24/25/30 fps, issue 13), each in <= 60 s wall with peak memory <= 2 GB.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np


def _children(pid: int, table: dict[int, int]) -> list[int]:
    out, stack = [], [pid]
    while stack:
        p = stack.pop()
        out.append(p)
        stack.extend(c for c, parent in table.items() if parent == p)
    return out


def _ppid_table() -> dict[int, int]:
    table = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    stat = fh.read()
                table[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    return table


def _kib(path: str, key: str) -> int:
    try:
        with open(path) as fh:
            for line in fh:
                if line.startswith(key):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


class TreeMemory(threading.Thread):
    """Samples the memory of a process tree until stopped; keeps the peaks (bytes)."""

    def __init__(self, pid: int, every_s: float = 0.1):
        super().__init__(daemon=True)
        self.pid, self.every_s = pid, every_s
        self.peak_rss = self.peak_pss = 0
        self.max_processes = 0
        self._halt = threading.Event()

    def run(self) -> None:
        while not self._halt.is_set():
            pids = _children(self.pid, _ppid_table())
            rss = sum(_kib(f"/proc/{p}/status", "VmRSS:") for p in pids) * 1024
            pss = sum(_kib(f"/proc/{p}/smaps_rollup", "Pss:") for p in pids) * 1024
            self.peak_rss, self.peak_pss = max(self.peak_rss, rss), max(self.peak_pss, pss)
            self.max_processes = max(self.max_processes, len(pids))
            self._halt.wait(self.every_s)

    def stop(self) -> None:
        self._halt.set()
        self.join()


def run_once(samples: int, workers: int, frames: int, shard_size: int, seed: int, engine: str,
             mix: str = "paper") -> dict:
    out = Path(tempfile.mkdtemp(prefix="bench-dataset-"))
    cmd = [sys.executable, "-m", "lenscraft", "dataset", "generate", "--samples", str(samples),
           "--frames", str(frames), "--workers", str(workers), "--shard-size", str(shard_size),
           "--seed", str(seed), "--engine", engine, "--mix", mix, "--out", str(out / "data")]
    load_before = os.getloadavg()
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    mem = TreeMemory(proc.pid)
    mem.start()
    stdout, stderr = proc.communicate()
    wall = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)  # the CLI and its (waited-for) workers
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    mem.stop()
    if proc.returncode != 0:
        raise SystemExit(f"generate failed ({proc.returncode}): {stderr.strip()}")
    manifest = json.loads((out / "data" / "manifest.json").read_text())
    size = sum(p.stat().st_size for p in (out / "data").glob("shard-*.parquet"))
    shards = {k: v["sha256"] for k, v in manifest["shards"].items()}
    shutil.rmtree(out)
    return {
        "samples": samples, "mix": mix, "frames": frames if mix == "paper" else "1-12 s",
        "workers": workers, "engine": engine,
        "wall_s": round(wall, 2), "shots_per_s": round(samples / wall, 1),
        "generate_s": manifest["last_run"]["seconds"],
        "cpu_s": round(cpu, 2), "cpu_shots_per_s": round(samples / cpu, 1),
        "peak_rss_sum_mb": round(mem.peak_rss / 2**20, 1),
        "peak_pss_sum_mb": round(mem.peak_pss / 2**20, 1),
        "processes": mem.max_processes, "dataset_mb": round(size / 2**20, 1),
        "load_avg_before": [round(x, 2) for x in load_before],
        "load_avg_after": [round(x, 2) for x in os.getloadavg()],
        "shard_sha256": shards,
    }


def in_process(samples: int, shards: int, frames: int, shard_size: int, seed: int, mix: str) -> dict:
    """CPU seconds per shard of ``make_shard`` over ``shards`` shards spread over the run,
    and the share of each part (wrapped callables; the rest is the shard's own code)."""
    import collections
    import importlib

    from lenscraft.dataset.generate import GenerateSettings, make_shard

    acc: dict[str, float] = collections.defaultdict(float)

    def wrap(module: str, name: str, label: str) -> None:
        mod = importlib.import_module(module)
        fn = getattr(mod, name)

        def timed(*a, **k):
            t = time.process_time()
            try:
                return fn(*a, **k)
            finally:
                acc[label] += time.process_time() - t
        setattr(mod, name, timed)

    parts = [("lenscraft.simulate.sequence", "render", "simulator render"),
             ("lenscraft.simulate.sequence", "resolve", "simulator resolve"),
             ("lenscraft.simulate.sequence", "resolved_shots", "resolved descriptions"),
             ("lenscraft.subject", "sample_subjects", "subjects"),
             ("lenscraft.dataset.normalization", "to_canonical", "normalization features"),
             ("lenscraft.dataset.shard", "to_parquet_bytes", "Parquet"),
             ("lenscraft.language.captions", "caption_doc", "captions")]
    if mix == "v2":
        parts.append(("lenscraft.dataset.generate_v2", "sample_sequences", "sampler"))
    for module, name, label in parts:
        wrap(module, name, label)
    settings = GenerateSettings(samples=samples, seed=seed, frames=frames, shard_size=shard_size,
                                mix=mix).validate()
    make_shard(settings, settings.n_shards - 1)  # warm-up (first calls, caches)
    acc.clear()
    pick = sorted({int(i) for i in np.linspace(0, settings.n_shards - 1, shards)})
    t0 = time.process_time()
    for i in pick:
        make_shard(settings, i)
    total = time.process_time() - t0
    acc["the rest"] = total - sum(acc.values())
    return {"mix": mix, "shards": pick, "cpu_s_per_shard": round(total / len(pick), 3),
            "parts_s_per_shard": {k: round(v / len(pick), 3) for k, v in sorted(acc.items(), key=lambda kv: -kv[1])},
            "load_avg": [round(x, 2) for x in os.getloadavg()]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--shard-size", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--engine", default="local")
    ap.add_argument("--mix", default="paper", choices=("paper", "v2"))
    ap.add_argument("--repeat", type=int, default=1, help="runs of each worker count")
    ap.add_argument("--in-process", type=int, default=0, metavar="N",
                    help="make N shards in this process and say where the CPU time goes")
    args = ap.parse_args()
    if args.in_process:
        print(json.dumps(in_process(args.samples, args.in_process, args.frames, args.shard_size,
                                    args.seed, args.mix)))
        return
    results = []
    for _ in range(args.repeat):
        for w in args.workers:
            r = run_once(args.samples, w, args.frames, args.shard_size, args.seed, args.engine, args.mix)
            results.append(r)
            print(json.dumps({k: v for k, v in r.items() if k != "shard_sha256"}), flush=True)
    if len(results) > 1:
        same = all(r["shard_sha256"] == results[0]["shard_sha256"] for r in results)
        print(json.dumps({"same_bytes_across_runs_and_workers": same}))
    print(f"cpus: {os.cpu_count()}")


if __name__ == "__main__":
    main()
