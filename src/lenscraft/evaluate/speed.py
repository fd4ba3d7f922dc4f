"""Inference speed and FLOPs of every engine at one batch size (paper appendix "Speed
Comparison"), measured in one process on one machine.

What is timed is the network work that turns prepared conditioning into a camera track:
LensCraft one decoder pass (prompt-only generation); the E.T.-style model its 10 Heun steps
(19 network calls, each on a doubled batch for classifier-free guidance); the CCD-style
model its DDPM steps (1000 calls, doubled batch). Text encoding (the same MiniLM for all)
is left out of every row. FLOPs come from ``torch.utils.flop_counter.FlopCounterMode``
(matrix multiplies and attention; elementwise work is not counted), per sample.

The networks' weights do not change the cost, so untrained weights of the named config are
timed when no trained ones exist (the row says which).

When ``ccd_steps`` is below the model's 1000, that many steps are timed and seconds and FLOPs
are scaled by 1000 / ccd_steps: every DDPM step is the same network call on the same shapes,
so the cost is linear in the steps; the row is marked "extrapolated".
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np


@dataclass
class SpeedRow:
    engine: str
    config: str
    parameters: int
    batch: int
    frames: int
    seconds_mean: float
    seconds_std: float
    gflops_per_sample: float
    network_calls: int
    note: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


def _count_flops(fn) -> float:
    """FLOPs of one call of ``fn``. PyTorch's fused transformer fast path (eval-mode
    ``nn.TransformerEncoderLayer`` / ``nn.MultiheadAttention``) hides its matmuls from the
    counter, so it is switched off while counting (the timing keeps it)."""
    import torch
    from torch.utils.flop_counter import FlopCounterMode

    mha = getattr(torch.backends, "mha", None)
    was = mha.get_fastpath_enabled() if mha is not None else None
    if mha is not None:
        mha.set_fastpath_enabled(False)
    try:
        with FlopCounterMode(display=False) as counter:
            fn()
    finally:
        if mha is not None:
            mha.set_fastpath_enabled(was)
    return float(counter.get_total_flops())


def _lenscraft_case(config: str, batch: int, frames: int):
    import torch

    from lenscraft.model.config import preset
    from lenscraft.model.network import LensCraftNet
    from lenscraft.model.representation import SUBJECT_DIM, VBOX_DIM

    cfg = preset(config, max_frames=max(frames, preset(config).max_frames))
    net = LensCraftNet(cfg).eval()
    g = torch.Generator().manual_seed(0)
    cond = torch.nn.functional.normalize(torch.randn(batch, cfg.n_high, cfg.text_dim, generator=g), dim=-1)
    sub = torch.randn(batch, frames, SUBJECT_DIM, generator=g)
    vbox = torch.randn(batch, VBOX_DIM, generator=g)
    valid = torch.ones(batch, frames, dtype=torch.bool)

    def run():
        with torch.inference_mode():
            net.decode(cond, sub, vbox, valid)

    return run, net.num_parameters(), 1, ""


def _et_case(config: str, batch: int, frames: int, text_len: int = 24):
    import torch

    from lenscraft.evaluate.baselines import build_baseline

    model = build_baseline("et", config)
    model.net.eval()
    g = torch.Generator().manual_seed(0)
    cond = {"subj": torch.randn(batch, frames, 3, generator=g),
            "text": torch.randn(batch, text_len, model.cfg.text_dim, generator=g),
            "text_pad": torch.zeros(batch, text_len, dtype=torch.bool)}

    def run():
        model.sample_normalized(cond, frames, seed=0)

    calls = 2 * model.cfg.steps - 1
    return run, sum(p.numel() for p in model.net.parameters()), calls, ""


def _ccd_case(config: str, batch: int, frames: int, steps: int | None):
    import torch

    from lenscraft.evaluate.baselines import build_baseline

    model = build_baseline("ccd", config)
    model.net.eval()
    text = torch.nn.functional.normalize(torch.randn(batch, model.cfg.text_dim), dim=-1)
    n = model.cfg.steps if steps is None else min(int(steps), model.cfg.steps)

    def run():
        model.sample_normalized(text, frames, seed=0, steps=n)

    note = "" if n == model.cfg.steps else f"extrapolated from {n} of {model.cfg.steps} steps"
    return run, sum(p.numel() for p in model.net.parameters()), n, note, model.cfg.steps / n


def _case(name: str, config: str, batch: int, frames: int, ccd_steps: int | None):
    """(run, parameters, network calls, note, cost scale) of one engine at one batch size."""
    if name == "lenscraft":
        return (*_lenscraft_case(config, batch, frames), 1.0)
    if name == "et":
        return (*_et_case(config, batch, frames), 1.0)
    if name == "ccd":
        return _ccd_case(config, batch, frames, ccd_steps)
    raise ValueError(f"unknown engine {name!r}")


def speed_table(batch: int = 128, frames: int = 30, repeats: int = 3, lenscraft_config: str = "paper",
                baseline_config: str = "paper", ccd_steps: int | None = None,
                engines=("lenscraft", "et", "ccd"), flop_batch: int = 8,
                progress: Callable[[str], None] | None = None) -> list[SpeedRow]:
    """Seconds per batch of ``batch`` (mean and std over ``repeats``, after a warm-up call at
    a small batch) and GFLOPs per sample of each engine. FLOPs are counted on a batch of
    ``flop_batch`` (they are linear in the batch: every sample is the same computation)."""
    rows = []
    for name in engines:
        if progress is not None:
            progress(name)
        cfg = lenscraft_config if name == "lenscraft" else baseline_config
        small, params, calls, note, scale = _case(name, cfg, min(flop_batch, batch), frames, ccd_steps)
        flops_per_sample = _count_flops(small) * scale / min(flop_batch, batch)
        small()  # warm-up
        run = _case(name, cfg, batch, frames, ccd_steps)[0]
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            run()
            times.append(time.perf_counter() - t0)
        rows.append(SpeedRow(name, cfg, int(params), batch, frames, float(np.mean(times)) * scale,
                             float(np.std(times)) * scale, flops_per_sample / 1e9, int(round(calls * scale)), note))
    return rows


def speed_markdown(rows: list[SpeedRow], machine: str) -> str:
    """The speed table as Markdown."""
    lines = [f"Batch {rows[0].batch}, {rows[0].frames} frames, {machine}.", "",
             "| engine | config | parameters | network calls | seconds / batch | GFLOPs / sample | note |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.engine} | {r.config} | {r.parameters / 1e6:.2f} M | {r.network_calls} | "
                     f"{r.seconds_mean:.3f} ± {r.seconds_std:.3f} | {r.gflops_per_sample:.3f} | {r.note} |")
    base = {r.engine: r for r in rows}
    if "lenscraft" in base:
        for other in ("et", "ccd"):
            if other in base:
                lines.append("")
                lines.append(f"LensCraft is {base[other].seconds_mean / base['lenscraft'].seconds_mean:.1f}x "
                             f"faster than the {other.upper()}-style model "
                             f"({base[other].gflops_per_sample / base['lenscraft'].gflops_per_sample:.1f}x fewer FLOPs).")
    return "\n".join(lines)
