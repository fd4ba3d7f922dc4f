"""Benchmark of the LensCraft network (docs/performance.md, "## Model").

    python benchmarks/bench_model.py [--config paper] [--batch 128] [--frames 30] [--repeats 5]

Reports, for an untrained network of the given config (speed does not depend on the weights):
generation time of a batch (prompt only: the decoder; with keyframes/source: encoder +
decoder), FLOPs per sample counted by ``torch.utils.flop_counter`` (a multiply-add = 2
FLOPs), and training throughput in shots/s (one optimizer step = forward, the cycle
re-encode, backward, AdamW) for the paper and small configs.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import torch
from torch.utils.flop_counter import FlopCounterMode

from lenscraft.model.config import preset
from lenscraft.model.losses import objective
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_key, field_values


def _phrases(dim=384):
    g = torch.Generator().manual_seed(0)
    vals = [field_values(s, f) for s, f in HIGH_LEVEL_FIELDS]
    embs = [torch.nn.functional.normalize(torch.randn(len(v), dim, generator=g), dim=-1).numpy() for v in vals]
    return PhraseTable([field_key(s, f) for s, f in HIGH_LEVEL_FIELDS], vals, embs)


def _inputs(cfg, b, t):
    g = torch.Generator().manual_seed(0)
    return dict(camera=torch.randn(b, t, cfg.camera_dim, generator=g), subject=torch.randn(b, t, 5, generator=g),
                vbox=torch.randn(b, 9, generator=g), frame_valid=torch.ones(b, t, dtype=torch.bool),
                codes=torch.randint(0, 4, (b, cfg.n_fields), generator=g),
                cond=torch.nn.functional.normalize(torch.randn(b, cfg.n_high, cfg.text_dim, generator=g), dim=-1))


def _time(fn, repeats):
    fn()  # warm-up
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.mean(ts), statistics.stdev(ts) if len(ts) > 1 else 0.0


def bench_generation(name, b, t, repeats):
    cfg = preset(name)
    net = LensCraftNet(cfg).eval()
    x = _inputs(cfg, b, t)
    decode = lambda: net.decode(x["cond"], x["subject"], x["vbox"], x["frame_valid"])  # noqa: E731

    def full():
        net.encode(x["camera"], x["subject"], x["vbox"], x["frame_valid"], x["frame_valid"])
        return decode()

    with torch.inference_mode():
        out = {"config": name, "params": net.num_parameters(), "batch": b, "frames": t}
        for label, fn in (("prompt_only", decode), ("encode_decode", full)):
            mean, sd = _time(fn, repeats)
            with FlopCounterMode(display=False) as fc:
                fn()
            out[label] = {"seconds": round(mean, 4), "sd": round(sd, 4),
                          "gflops_per_sample": round(fc.get_total_flops() / b / 1e9, 4)}
        # CPU bf16 autocast (AMX-BF16 where the CPU has it): time, and how far the output moves
        ref = decode().float()

        def decode_bf16():
            with torch.autocast("cpu", dtype=torch.bfloat16):
                return decode()

        mean, sd = _time(decode_bf16, repeats)
        diff = (decode_bf16().float() - ref).abs()
        out["prompt_only_bf16"] = {"seconds": round(mean, 4), "sd": round(sd, 4),
                                   "max_abs_diff_normalized_features": round(float(diff.max()), 4),
                                   "mean_abs_diff_normalized_features": round(float(diff.mean()), 5)}
    return out


def bench_training(name, b, t, steps, bf16=False):
    cfg = preset(name)
    torch.manual_seed(0)
    net = LensCraftNet(cfg).train()
    x = _inputs(cfg, b, t)
    ph = _phrases()
    opt = torch.optim.AdamW(net.parameters(), 1e-4, betas=(0.9, 0.95), weight_decay=0.1)

    def step():
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            out = objective(net, ph, x, teacher=0.8, mask_ratio=0.4, noise=0.5)
        opt.zero_grad()
        out["loss"].backward()
        opt.step()

    mean, _ = _time(step, steps)
    return {"config": name, "bf16": bf16, "batch": b, "seconds_per_step": round(mean, 3),
            "shots_per_second": round(b / mean, 1)}


def bf16_accuracy(name, b, t):
    """Relative difference of every loss under CPU bf16 autocast vs fp32, same batch and masks."""
    cfg = preset(name)
    torch.manual_seed(0)
    net = LensCraftNet(cfg).eval()
    x = _inputs(cfg, b, t)
    ph = _phrases()
    with torch.inference_mode():
        ref = objective(net, ph, x, teacher=0.8, mask_ratio=0.4, noise=0.5, generator=torch.Generator().manual_seed(3))
        with torch.autocast("cpu", dtype=torch.bfloat16):
            low = objective(net, ph, x, teacher=0.8, mask_ratio=0.4, noise=0.5, generator=torch.Generator().manual_seed(3))
    return {k: round(abs(float(low[k]) - float(ref[k])) / max(abs(float(ref[k])), 1e-9), 4) for k in ref}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--config", default="paper")
    p.add_argument("--batch", type=int, default=128)
    p.add_argument("--frames", type=int, default=30)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--train-steps", type=int, default=3)
    a = p.parse_args()
    res = {"threads": torch.get_num_threads(), "cpu_count": os.cpu_count(),
           "load_average": os.getloadavg(),
           "generation": bench_generation(a.config, a.batch, a.frames, a.repeats),
           "training": [bench_training(n, a.batch, a.frames, a.train_steps) for n in ("small", a.config)]
           + [bench_training("small", a.batch, a.frames, a.train_steps, bf16=True)],
           "bf16_relative_loss_difference_small": bf16_accuracy("small", a.batch, a.frames)}
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
