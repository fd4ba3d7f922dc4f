"""Which numeric precision to train (and time) in: fp32, or bf16 autocast where it is faster.

CPU bf16 autocast pays off only where the CPU multiplies bf16 matrices in hardware: AMX
(``amx_bf16`` in ``/proc/cpuinfo``, Intel Sapphire Rapids and later). Elsewhere it runs
through conversions and is slower than fp32: on an AVX-512 CPU without AMX the paper-size
decoder took 9.0 s against 2.8 s at batch 128 (issue 16), on an AVX2 AMD EPYC 85.8 s
against 13.1 s (docs/performance.md "Model", 2026-12-17). So ``"auto"`` picks:

- CUDA: ``bf16-mixed`` where the GPU supports bf16 (Ampere and later), else ``32-true``;
- CPU without AMX-BF16: ``32-true`` (nothing is measured);
- CPU with AMX-BF16: ``bf16-mixed``, unless a ``step`` is given to measure: then one short
  fp32 step and one bf16-autocast step are timed and the faster wins.

An explicit precision (``32-true``, ``bf16-mixed``, ``16-mixed``) is always kept. The
choice comes back with its reason, which ``lenscraft train`` prints and the checkpoint
keeps (``info["precision"]``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from lenscraft.errors import InputError

#: What ``--precision`` / ``TrainConfig.precision`` accepts ("auto": ``choose`` decides).
PRECISIONS = ("auto", "32-true", "bf16-mixed", "16-mixed")

CPUINFO = Path("/proc/cpuinfo")


@dataclass(frozen=True)
class PrecisionChoice:
    """precision: a Lightning precision string; reason: one line saying why; seconds: the
    measured step times ``{"32-true": s, "bf16-mixed": s}`` when they decided, else empty."""

    precision: str
    reason: str
    seconds: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


def check_precision(precision: str, name: str = "precision") -> str:
    """``precision`` if it is one of ``PRECISIONS``, else ``InputError`` naming ``name``."""
    if precision not in PRECISIONS:
        raise InputError(f"{name}: got {precision!r}; allowed: {', '.join(PRECISIONS)}")
    return precision


def read_cpuinfo() -> str:
    """The text of ``/proc/cpuinfo`` ("" where there is none, e.g. macOS or Windows)."""
    try:
        return CPUINFO.read_text()
    except OSError:
        return ""


def cpu_flags(cpuinfo: str) -> set[str]:
    """The flags of the first processor listed in a ``/proc/cpuinfo`` text."""
    for line in cpuinfo.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in ("flags", "Features"):
            return set(value.split())
    return set()


def cpu_name(cpuinfo: str | None = None) -> str:
    """The CPU's model name from a ``/proc/cpuinfo`` text (default: this machine's)."""
    import platform

    text = read_cpuinfo() if cpuinfo is None else cpuinfo
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "model name":
            return value.strip()
    return platform.processor() or platform.machine() or "unknown CPU"


def has_amx_bf16(cpuinfo: str | None = None) -> bool:
    """True when the CPU has AMX-BF16. ``cpuinfo``: a ``/proc/cpuinfo`` text (default: this
    machine's; where there is none, torch's own AMX check, if this torch has one)."""
    text = read_cpuinfo() if cpuinfo is None else cpuinfo
    if text:
        return "amx_bf16" in cpu_flags(text)
    import torch

    check = getattr(torch.cpu, "_is_amx_tile_supported", None)
    return bool(check()) if check is not None else False


def measure(step: Callable[[], object], repeats: int = 2) -> dict[str, float]:
    """Seconds of one call of ``step`` in fp32 and under CPU bf16 autocast: the best of
    ``repeats`` timed calls after one warm-up call each."""
    import torch

    out = {}
    for name, bf16 in (("32-true", False), ("bf16-mixed", True)):
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            step()
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                step()
                times.append(time.perf_counter() - t0)
        out[name] = min(times)
    return out


def choose(precision: str = "auto", *, accelerator: str = "cpu", cpuinfo: str | None = None,
           step: Callable[[], object] | None = None) -> PrecisionChoice:
    """The precision to run in.

    precision: one of ``PRECISIONS``; anything but "auto" is kept as asked.
    accelerator: "cpu" or "cuda" (what the Trainer runs on; "auto" means cuda when present).
    cpuinfo: a ``/proc/cpuinfo`` text to decide from (default: this machine's).
    step: a callable running one training step (forward + backward) of the real model, timed
        in fp32 and in bf16 autocast on an AMX CPU to confirm that bf16 is faster there.
    """
    check_precision(precision)
    if precision != "auto":
        return PrecisionChoice(precision, "asked for")
    import torch

    if accelerator == "auto":
        accelerator = "cuda" if torch.cuda.is_available() else "cpu"
    if accelerator in ("cuda", "gpu"):
        if not torch.cuda.is_available():
            return PrecisionChoice("32-true", "accelerator cuda asked for, but torch sees no CUDA GPU")
        name = torch.cuda.get_device_name()
        if torch.cuda.is_bf16_supported():
            return PrecisionChoice("bf16-mixed", f"CUDA GPU {name} supports bf16")
        return PrecisionChoice("32-true", f"CUDA GPU {name} has no bf16 support")
    if accelerator != "cpu":
        return PrecisionChoice("32-true", f"accelerator {accelerator}: fp32")
    name = cpu_name(cpuinfo)
    if not has_amx_bf16(cpuinfo):
        return PrecisionChoice("32-true", f"{name} has no AMX-BF16 (amx_bf16 not in /proc/cpuinfo): "
                                          "fp32 (bf16 autocast gains only with AMX)")
    if step is None:
        return PrecisionChoice("bf16-mixed", f"{name} has AMX-BF16 (not measured)")
    seconds = measure(step)
    fast = min(seconds, key=seconds.get)
    times = f"one step {seconds['32-true']:.3f} s fp32, {seconds['bf16-mixed']:.3f} s bf16"
    return PrecisionChoice(fast, f"{name} has AMX-BF16; measured {times}: "
                                 f"{'bf16' if fast == 'bf16-mixed' else 'fp32'} is faster", seconds)
