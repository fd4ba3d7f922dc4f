"""Translator benchmark: cold CLI time (fresh processes) and warm latency per prompt.

    python benchmarks/bench_translator.py [--prompts 200] [--cold-runs 5] [--torch] [--json]

- cold: wall time of ``lenscraft translate PROMPT --json`` in a fresh process (import,
  load, translate, print), median and max of ``--cold-runs`` runs;
- load: ``load_translator(fast=True)`` in this process (the NumPy MiniLM + setup net);
- warm: wall time of ``translate(prompt, top_k=5)`` per prompt after 5 warm-up calls,
  over held-out v1 prompts and held-out v2 prompts (p50, p95, mean);
- ``--torch``: the same warm latency for the torch runtime (``Translator``), for
  comparison;
- ``--e2e N``: translate -> ``lenscraft.shoot`` -> ``inspect_trajectory`` on N held-out v2
  prompts (seed 5, no noise): the share of the translation's segments whose movement set
  the inspector reads back at the same index.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import time
import warnings

from lenscraft.train.precision import cpu_name

PROMPT = "push in on the dog while panning left, for four seconds, then crane up slowly"


def _warm(call, prompts, k):
    for p in prompts[:5]:
        call(p, k)
    ms = []
    for p in prompts:
        s = time.perf_counter()
        call(p, k)
        ms.append(1000 * (time.perf_counter() - s))
    ms.sort()
    return {"p50_ms": round(ms[len(ms) // 2], 2), "p95_ms": round(ms[int(0.95 * (len(ms) - 1))], 2),
            "mean_ms": round(statistics.fmean(ms), 2), "n": len(ms)}


def _e2e(n: int, list_misses: bool = False) -> dict:
    import lenscraft
    from lenscraft.inspect import inspect_trajectory
    from lenscraft.inspect.roundtrip_v2 import axis_set, filmed_sets, trade
    from lenscraft.text.paraphrase import generate_v2_corpus

    agree = total = failed = traded = 0
    for text in generate_v2_corpus(n, 5, "test", noise=False).texts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                traj = lenscraft.shoot(prompt=text)
            except Exception:  # noqa: BLE001 - counted
                failed += 1
                continue
        # as film shows them: a hold then a hold is one hold (the round trip's rule)
        want = filmed_sets(traj.extra["translation"]["shot"])
        got = filmed_sets(inspect_trajectory(traj).shot)
        total += len(want)
        agree += sum(k < len(got) and got[k] == w for k, w in enumerate(want))
        if list_misses and got != want:
            print(f"{text!r}\n    translated {[sorted(w) for w in want]}\n    read       {[sorted(g) for g in got]}")
        # a truck with a pan read as the arc it makes (and the like): the same path
        traded += sum(k < len(got) and got[k] != w and trade(axis_set(w), axis_set(got[k]))
                      for k, w in enumerate(want))
    return {"prompts": n, "segments": total, "agree": agree,
            "agree_pct": round(100 * agree / max(total, 1), 1),
            "agree_or_trade_pct": round(100 * (agree + traded) / max(total, 1), 1), "failed": failed}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--prompts", type=int, default=200)
    ap.add_argument("--cold-runs", type=int, default=5)
    ap.add_argument("--top-k", type=int, default=5)
    ap.add_argument("--torch", action="store_true", help="also time the torch runtime")
    ap.add_argument("--e2e", type=int, default=0, help="also run N prompts end to end")
    ap.add_argument("--list-misses", action="store_true", help="with --e2e: print each prompt that differs")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    cold = []
    for _ in range(args.cold_runs):
        s = time.perf_counter()
        subprocess.run(["lenscraft", "translate", PROMPT, "--json"], check=True,
                       capture_output=True)
        cold.append(time.perf_counter() - s)

    from lenscraft.text.paraphrase import generate_corpus, generate_v2_corpus
    from lenscraft.text.translator import _translate, load_translator

    t0 = time.perf_counter()
    fast = load_translator(fast=True)
    t_load = time.perf_counter() - t0
    v1 = generate_corpus(args.prompts, 2024, "test").texts
    v2 = generate_v2_corpus(args.prompts, 2024, "test").texts
    warnings.simplefilter("ignore")

    def run(model):
        return lambda p, k: _translate(model, p, k)

    out = {
        "cpu": cpu_name(), "prompt": PROMPT, "top_k": args.top_k,
        "cold_cli_s_median": round(statistics.median(cold), 2), "cold_cli_s_max": round(max(cold), 2),
        "cold_runs": args.cold_runs, "load_s": round(t_load, 2),
        "warm_v1": _warm(run(fast), v1, args.top_k), "warm_v2": _warm(run(fast), v2, args.top_k),
    }
    if args.torch:
        import torch

        torch.set_num_threads(1)
        slow = load_translator()
        out["torch_warm_v1"] = _warm(run(slow), v1, args.top_k)
        out["torch_warm_v2"] = _warm(run(slow), v2, args.top_k)
    if args.e2e:
        out["e2e"] = _e2e(args.e2e, args.list_misses)
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:20s} {v}")


if __name__ == "__main__":
    main()
