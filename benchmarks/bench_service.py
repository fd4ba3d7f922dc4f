"""Throughput and latency of `lenscraft serve`: 30-frame simulator shots at 1, 8 and 32
concurrent clients, prompt shots (translator + simulator), and the simulator shots again
with several server processes (`lenscraft serve --workers N`).

    python benchmarks/bench_service.py [--requests 400] [--prompt-requests 40] [--workers 2]

The server is a real `lenscraft serve` child process on a free loopback port; each client
is a thread with its own keep-alive HTTP connection. Clients and server share the machine's
cores, as they would on a workstation. Latency is the client's (request sent -> answer
parsed); shots/s is answers / wall time; server CPU is the server processes' user + system
time per answer (from /proc), which moves less with the machine's load than wall time. Targets (issue 15): p50 <= 20 ms at one client,
>= 100 shots/s at 8 clients.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np

from lenscraft.service.process import served
from lenscraft.train.precision import cpu_name

SPECS = [{"frames": 30, "initial": {"shot_size": s}, "movement": {"type": m}}
         for s, m in (("closeUp", "dollyOut"), ("longShot", "dollyIn"), ("mediumShot", "arcLeft"),
                      ("fullShot", "panRight"))]
PROMPTS = ["a slow dolly in to a close-up", "start wide and crane up over her",
           "pan left across the street from a low angle", "orbit around him to the right",
           "a medium shot that pushes in fast", "track alongside the runner from the side"]


def tree_cpu_s(pid: int) -> float:
    """CPU seconds (user + system) used so far by process ``pid`` and its live children."""
    total, todo, tick = 0.0, [pid], os.sysconf("SC_CLK_TCK")
    while todo:
        p = todo.pop()
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / tick
            for task in os.listdir(f"/proc/{p}/task"):
                todo += [int(c) for c in Path(f"/proc/{p}/task/{task}/children").read_text().split()]
        except (OSError, ValueError):
            continue
    return total


def run(url, bodies: list[dict], clients: int) -> dict:
    """Send ``bodies`` from ``clients`` threads; shots/s and latency percentiles (ms)."""
    chunks = [bodies[k::clients] for k in range(clients)]

    def client(part: list[dict]) -> list[float]:
        out = []
        with httpx.Client(base_url=url, timeout=300) as c:
            for body in part:
                t0 = time.perf_counter()
                res = c.post("/shoot", json=body)
                res.json()
                out.append(time.perf_counter() - t0)
                if res.status_code != 200:
                    raise RuntimeError(f"{res.status_code}: {res.text[:200]}")
        return out

    cpu0, t0 = tree_cpu_s(url.pid), time.perf_counter()
    with ThreadPoolExecutor(clients) as pool:
        lat = np.array([x for part in pool.map(client, chunks) for x in part]) * 1e3
    wall, cpu = time.perf_counter() - t0, tree_cpu_s(url.pid) - cpu0
    return {"clients": clients, "requests": len(bodies), "shots_per_s": len(bodies) / wall,
            "p50_ms": float(np.percentile(lat, 50)), "p95_ms": float(np.percentile(lat, 95)),
            "server_cpu_ms": cpu / len(bodies) * 1e3}


def asgi_cpu_ms(n: int) -> float:
    """CPU ms per /shoot through the app itself, in this process, without sockets or uvicorn:
    what FastAPI, the body parsing and the thread-pool hop add to the library."""
    import asyncio

    from lenscraft.service import build_app

    with warnings.catch_warnings():  # build_app shows every warning: the server's choice, not ours
        app = build_app()

    async def go(k: int) -> None:
        async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://app") as c:
            for j in range(k):
                res = await c.post("/shoot", json={"spec": SPECS[j % len(SPECS)]})
                if res.status_code != 200:
                    raise RuntimeError(res.text[:200])

    asyncio.run(go(20))
    c0 = time.process_time()
    asyncio.run(go(n))
    return (time.process_time() - c0) / n * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=400, help="simulator shots per concurrency level")
    ap.add_argument("--prompt-requests", type=int, default=40, help="prompt shots (one client)")
    ap.add_argument("--workers", type=int, default=2, help="server processes of the last rows")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = ap.parse_args()
    print(f"CPU: {cpu_name()} ({os.cpu_count()} cores); load average before: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    import lenscraft
    from lenscraft.language.schema import parse_spec

    for spec in SPECS:
        lenscraft.shoot(parse_spec(spec))
    n, w0, c0 = 200, time.perf_counter(), time.process_time()
    for k in range(n):  # the floor: the library alone, in this process, no HTTP
        lenscraft.shoot(parse_spec(SPECS[k % len(SPECS)])).to_dict()
    print(f"lenscraft.shoot in-process, 30 frames: {(time.perf_counter() - w0) / n * 1e3:.1f} ms wall, "
          f"{(time.process_time() - c0) / n * 1e3:.1f} ms CPU per shot")
    print(f"the app in-process (httpx.ASGITransport, no sockets): {asgi_cpu_ms(200):.1f} ms CPU per shot")
    rows = []
    sim = [{"spec": SPECS[k % len(SPECS)]} for k in range(args.requests)]
    prompts = [{"spec": {"frames": 30}, "prompt": PROMPTS[k % len(PROMPTS)]} for k in range(args.prompt_requests)]
    with served() as url:
        run(url, sim[:40], 4)  # warm: imports, first compiles
        for clients in (1, 8, 32):
            rows.append({"shot": "simulator, 30 frames", "workers": 1, **run(url, sim, clients)})
        run(url, prompts[:2], 1)  # the translator loads once, on the first prompt
        for clients in (1, 8):
            rows.append({"shot": "prompt + simulator, 30 frames", "workers": 1, **run(url, prompts, clients)})
    with served(workers=args.workers) as url:  # one process per core: past the GIL
        run(url, sim[:80], 8)
        for clients in (8, 32):
            rows.append({"shot": "simulator, 30 frames", "workers": args.workers, **run(url, sim, clients)})
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.json:
        print(json.dumps(rows, indent=1))
    print(f"{'shot':32s} {'workers':>7s} {'clients':>7s} {'requests':>8s} {'shots/s':>8s} {'p50 ms':>7s} {'p95 ms':>7s} {'server CPU ms/shot':>18s}")
    for r in rows:
        print(f"{r['shot']:32s} {r['workers']:7d} {r['clients']:7d} {r['requests']:8d} {r['shots_per_s']:8.1f} "
              f"{r['p50_ms']:7.1f} {r['p95_ms']:7.1f} {r['server_cpu_ms']:18.1f}")


if __name__ == "__main__":
    main()
