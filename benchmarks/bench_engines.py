"""Speed of every engine in one run (paper appendix "Speed Comparison"): seconds per batch
and GFLOPs per sample at batch 128, LensCraft `paper` config vs the E.T.-style and
CCD-style baselines (paper configs). See lenscraft/evaluate/speed.py for what is timed.

    python benchmarks/bench_engines.py                      # the full table (slow on CPU)
    python benchmarks/bench_engines.py --ccd-steps 50       # CCD timed on 50 steps, scaled
    python benchmarks/bench_engines.py --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=128)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--lenscraft-config", default="paper")
    ap.add_argument("--baseline-config", default="paper")
    ap.add_argument("--ccd-steps", type=int, default=None, help="time this many DDPM steps and scale to 1000")
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's choice)")
    ap.add_argument("--json", default=None, help="also write the rows to this JSON file")
    args = ap.parse_args()

    import torch

    from lenscraft.evaluate.speed import speed_markdown, speed_table

    if args.threads:
        torch.set_num_threads(args.threads)
    rows = speed_table(batch=args.batch, frames=args.frames, repeats=args.repeats,
                       lenscraft_config=args.lenscraft_config, baseline_config=args.baseline_config,
                       ccd_steps=args.ccd_steps)
    machine = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPU cores visible, "
               f"torch {torch.__version__} with {torch.get_num_threads()} threads, "
               f"{'CUDA' if torch.cuda.is_available() else 'no GPU'}")
    print(speed_markdown(rows, machine))
    if args.json:
        from lenscraft.trajectory import write_text_atomic

        write_text_atomic(args.json, json.dumps({"machine": machine, "rows": [r.to_dict() for r in rows]}, indent=1))


if __name__ == "__main__":
    main()
