"""Benchmark of the LensCraft network (docs/performance.md, "## Model").

    python benchmarks/bench_model.py [--config paper] [--batch 128] [--frames 30] [--repeats 3]
                                     [--et-batch N] [--train-steps 24] [--train-seconds 300]
                                     [--json out.json]

In one run, on an untrained network of each config (speed does not depend on the weights):

- the machine: CPU name, AMX-BF16 or not, torch threads, load average;
- batch generation (prompt only: the decoder) in fp32 and under CPU bf16 autocast, both
  timed, and the precision ``lenscraft.train.precision.choose`` picks here with its reason
  (bf16 only where the CPU has AMX-BF16 and a measured decode says it is faster);
- GFLOPs per sample, counted by ``torch.utils.flop_counter.FlopCounterMode`` (a multiply-add
  = 2 FLOPs; the fused transformer fast path is switched off while counting, as in
  ``lenscraft.evaluate.speed``), prompt only and encoder + decoder;
- the E.T.-style baseline's batch (``lenscraft.evaluate.speed``, paper config: 10 Heun steps,
  19 network calls on a doubled batch) timed in the same run, and LensCraft's speed ratio at
  the same batch (``--et-batch``, default ``--batch``: the E.T. batch of 128 takes minutes on
  a small CPU);
- training shots/s of every config but ``tiny`` (one optimizer step = forward, the cycle
  re-encode, backward, AdamW), in the precision ``choose`` picks for training, over
  ``--train-steps`` steps or ``--train-seconds`` per config, whichever ends first (at least 3).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import torch

from lenscraft.evaluate.speed import _count_flops, speed_table
from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_key, field_values
from lenscraft.model.config import PRESETS, preset
from lenscraft.model.losses import objective
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.train.precision import choose, cpu_name, has_amx_bf16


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


def _bf16(fn):
    def run():
        with torch.autocast("cpu", dtype=torch.bfloat16):
            return fn()
    return run


def bench_generation(name, b, t, repeats):
    """fp32 and bf16 decode of a batch, the precision chosen for generation, GFLOPs/sample."""
    cfg = preset(name)
    net = LensCraftNet(cfg).eval()
    x = _inputs(cfg, b, t)
    decode = lambda: net.decode(x["cond"], x["subject"], x["vbox"], x["frame_valid"])  # noqa: E731

    def full():
        net.encode(x["camera"], x["subject"], x["vbox"], x["frame_valid"], x["frame_valid"])
        return decode()

    out = {"config": name, "params": net.num_parameters(), "batch": b, "frames": t}
    with torch.inference_mode():
        for label, fn in (("prompt_only_fp32", decode), ("prompt_only_bf16", _bf16(decode)),
                          ("encode_decode_fp32", full)):
            mean, sd = _time(fn, repeats)
            out[label] = {"seconds": round(mean, 4), "sd": round(sd, 4)}
        for label, fn in (("prompt_only", decode), ("encode_decode", full)):
            out[f"gflops_per_sample_{label}"] = round(_count_flops(fn) / b / 1e9, 3)
        diff = (_bf16(decode)().float() - decode()).abs()
        out["bf16_output_diff_normalized_features"] = {"max": round(float(diff.max()), 4),
                                                       "mean": round(float(diff.mean()), 5)}
        chosen = choose("auto", accelerator="cpu", step=decode)
    out["chosen"] = chosen.to_dict()
    out["bf16_faster_here"] = out["prompt_only_bf16"]["seconds"] < out["prompt_only_fp32"]["seconds"]
    key = "prompt_only_bf16" if chosen.precision == "bf16-mixed" else "prompt_only_fp32"
    out["prompt_only_chosen_seconds"] = out[key]["seconds"]
    return out


def bench_et(b, t, repeats):
    """The E.T.-style baseline (paper config) on a batch of ``b``, in this run."""
    row = speed_table(batch=b, frames=t, repeats=repeats, engines=("et",))[0]
    return row.to_dict()


def lenscraft_seconds(name, b, t, repeats, precision):
    """Prompt-only decode of a batch of ``b`` in ``precision`` (for the ratio at the E.T. batch)."""
    cfg = preset(name)
    net = LensCraftNet(cfg).eval()
    x = _inputs(cfg, b, t)
    decode = lambda: net.decode(x["cond"], x["subject"], x["vbox"], x["frame_valid"])  # noqa: E731
    with torch.inference_mode():
        return _time(_bf16(decode) if precision == "bf16-mixed" else decode, repeats)[0]


def bench_training(name, b, t, steps, max_seconds, precision):
    """Training shots/s of one config in ``precision`` ("32-true" or "bf16-mixed")."""
    cfg = preset(name)
    torch.manual_seed(0)
    net = LensCraftNet(cfg).train()
    x = _inputs(cfg, b, t)
    ph = _phrases()
    opt = torch.optim.AdamW(net.parameters(), 1e-4, betas=(0.9, 0.95), weight_decay=0.1)

    def step():
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=precision == "bf16-mixed"):
            out = objective(net, ph, x, teacher=0.8, mask_ratio=0.4, noise=0.5)
        opt.zero_grad()
        out["loss"].backward()
        opt.step()

    step()  # warm-up
    times = []
    start = time.perf_counter()
    while len(times) < steps and (len(times) < 3 or time.perf_counter() - start < max_seconds):
        t0 = time.perf_counter()
        step()
        times.append(time.perf_counter() - t0)
    mean = statistics.mean(times)
    return {"config": name, "params": net.num_parameters(), "precision": precision, "batch": b,
            "steps_timed": len(times), "seconds_per_step": round(mean, 3),
            "shots_per_second": round(b / mean, 1)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default="paper", help="config of the generation rows")
    p.add_argument("--batch", type=int, default=128)
    p.add_argument("--frames", type=int, default=30)
    p.add_argument("--repeats", type=int, default=3, help="timed generation batches (after a warm-up)")
    p.add_argument("--et-repeats", type=int, default=2, help="timed E.T.-style batches")
    p.add_argument("--et-batch", type=int, default=None,
                   help="batch of the E.T.-style rows (default --batch; LensCraft is then timed at it too)")
    p.add_argument("--train-steps", type=int, default=24, help="most timed training steps per config")
    p.add_argument("--train-seconds", type=float, default=300.0, help="most seconds of timed steps per config")
    p.add_argument("--json", default=None, help="also write the results to this file")
    a = p.parse_args()
    machine = {"cpu": cpu_name(), "amx_bf16": has_amx_bf16(), "cpu_count": os.cpu_count(),
               "torch_threads": torch.get_num_threads(), "torch": torch.__version__,
               "cpu_capability": torch.backends.cpu.get_cpu_capability(),
               "load_average_before": [round(v, 2) for v in os.getloadavg()]}
    print(f"CPU: {machine['cpu']} ({machine['cpu_count']} cores visible, {machine['torch_threads']} torch "
          f"threads, {machine['cpu_capability']}, AMX-BF16: {'yes' if machine['amx_bf16'] else 'no'}); "
          f"load average before: {machine['load_average_before']}", flush=True)
    gen = bench_generation(a.config, a.batch, a.frames, a.repeats)
    print(f"generation, {a.config} ({gen['params'] / 1e6:.2f} M params), batch {a.batch}, {a.frames} frames: "
          f"fp32 {gen['prompt_only_fp32']['seconds']:.3f} s, bf16 autocast {gen['prompt_only_bf16']['seconds']:.3f} s"
          f" -> chosen {gen['chosen']['precision']} ({gen['chosen']['reason']}); encoder + decoder fp32 "
          f"{gen['encode_decode_fp32']['seconds']:.3f} s", flush=True)
    print(f"GFLOPs per sample: prompt only {gen['gflops_per_sample_prompt_only']}, "
          f"encoder + decoder {gen['gflops_per_sample_encode_decode']} (paper: 1.64)", flush=True)
    et_batch = a.et_batch or a.batch
    et = bench_et(et_batch, a.frames, a.et_repeats)
    chosen = gen["chosen"]["precision"]
    ours = (gen["prompt_only_chosen_seconds"] if et_batch == a.batch
            else lenscraft_seconds(a.config, et_batch, a.frames, a.repeats, chosen))
    ratio = et["seconds_mean"] / ours
    et["lenscraft_seconds_same_batch"] = round(ours, 4)
    print(f"E.T.-style baseline ({et['config']}, {et['parameters'] / 1e6:.2f} M params, {et['network_calls']} "
          f"network calls), batch {et_batch}: {et['seconds_mean']:.3f} s per batch, "
          f"{et['gflops_per_sample']:.2f} GFLOPs/sample; LensCraft {a.config} ({chosen}) {ours:.3f} s "
          f"-> LensCraft is {ratio:.1f}x faster", flush=True)
    train_precision = choose("auto", accelerator="cpu").precision
    training = []
    for name in (n for n in PRESETS if n != "tiny"):
        row = bench_training(name, a.batch, a.frames, a.train_steps, a.train_seconds, train_precision)
        training.append(row)
        print(f"training, {name} ({row['params'] / 1e6:.2f} M params), {row['precision']}, batch {a.batch}: "
              f"{row['seconds_per_step']:.3f} s/step over {row['steps_timed']} steps = "
              f"{row['shots_per_second']} shots/s", flush=True)
    machine["load_average_after"] = [round(v, 2) for v in os.getloadavg()]
    res = {"machine": machine, "generation": gen, "et": et, "speed_ratio_vs_et": round(ratio, 1),
           "training": training}
    print(f"load average after: {machine['load_average_after']}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(res, fh, indent=1)


if __name__ == "__main__":
    main()
