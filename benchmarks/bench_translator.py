"""Translator benchmark: load time (fresh process) and latency per prompt after load.

    python benchmarks/bench_translator.py [--prompts 200] [--threads 1] [--json]

Load = importing lenscraft.text.translator + reading the MiniLM encoder and the shipped
translator weights; latency = wall time of translate(prompt, top_k=5) per prompt
(tokenize, encode, heads, joint top-5), over held-out prompts, after 5 warm-up calls.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
import warnings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--prompts", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--top-k", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    t0 = time.perf_counter()
    import torch

    torch.set_num_threads(args.threads)
    from lenscraft.text.paraphrase import generate_corpus
    from lenscraft.text.translator import load_translator

    t_import = time.perf_counter() - t0
    t1 = time.perf_counter()
    tr = load_translator()
    t_load = time.perf_counter() - t1
    prompts = generate_corpus(args.prompts, 2024, "test").texts
    warnings.simplefilter("ignore")
    for p in prompts[:5]:
        tr(p, args.top_k)
    times = []
    for p in prompts:
        s = time.perf_counter()
        tr(p, args.top_k)
        times.append(time.perf_counter() - s)
    times.sort()
    ms = [1000 * t for t in times]
    out = {
        "machine": f"{platform.processor() or platform.machine()}, torch threads {args.threads}",
        "import_s": round(t_import, 2), "load_s": round(t_load, 2),
        "latency_ms_mean": round(sum(ms) / len(ms), 2), "latency_ms_p50": round(ms[len(ms) // 2], 2),
        "latency_ms_p95": round(ms[int(0.95 * (len(ms) - 1))], 2), "prompts": len(ms),
        "top_k": args.top_k,
    }
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:18s} {v}")


if __name__ == "__main__":
    main()
