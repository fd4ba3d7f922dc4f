"""The inspector round trip over a dataset folder: every row read back from the shards is
inspected (``lenscraft.inspect.inspect_batch``, seeing only the stored camera and subject
arrays) and compared with what the row says the shot is (the ``resolved.*`` columns).

As in the core round trip (``inspect/roundtrip.py``), where several shot sizes fit a frame
equally well (a book's ABox is its VBox) the reading may prefer the row's own size.

    python -m lenscraft.dataset.check DIR      # rates, and per movement type static / moving
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from lenscraft.language import vocabulary as V

SETUP = tuple(V.SETUP_FIELDS)


def round_trip(root: str | Path, split: str | None = None) -> dict:
    """Read-back rates of a dataset: ``{"rates": {field: rate}, "movement": {type:
    (static rate, static n, moving rate, moving n)}, "rows": N}``; fields are the four
    initial setup fields and ``movement.type``."""
    from lenscraft.dataset.readers import open_dataset, read_rows
    from lenscraft.inspect import inspect_batch

    info = open_dataset(root, verify=False)  # read_rows verifies every shard
    rows = read_rows(root, split=split)
    subject = {k: rows[f"subject.{k}"].astype(float) for k in ("center", "size", "yaw", "abox_offset", "abox_size")}
    prefer = np.full(rows["camera.position"].shape[:2], -1)
    prefer[:, 0] = rows["resolved.initial.shot_size"]
    prefer[:, -1] = rows["resolved.final.shot_size"]
    reading = inspect_batch(
        rows["camera.position"].astype(float), rows["camera.rotation"].astype(float),
        rows["camera.focal_length_mm"].astype(float), info.sensor_mm, info.fps, subject,
        prefer_shot_size=prefer,
    )
    rates = {f"initial.{f}": float(np.mean(reading[f][:, 0] == rows[f"resolved.initial.{f}"])) for f in SETUP}
    want = rows["resolved.movement.type"]
    ok = reading["movement_type"] == want
    rates["movement.type"] = float(np.mean(ok))
    movement = {}
    for i, name in enumerate(V.MOVEMENT_TYPES):
        s, d = (want == i) & ~rows["moving"], (want == i) & rows["moving"]
        movement[name] = (float(ok[s].mean()) if s.any() else float("nan"), int(s.sum()),
                          float(ok[d].mean()) if d.any() else float("nan"), int(d.sum()))
    return {"rates": rates, "movement": movement, "rows": int(len(want))}


def main(argv: list[str] | None = None) -> int:
    import argparse

    from lenscraft.errors import InputError

    p = argparse.ArgumentParser(prog="python -m lenscraft.dataset.check",
                                description="The inspector's read-back rates over a dataset folder.")
    p.add_argument("dir", help="a dataset folder (lenscraft dataset generate)")
    p.add_argument("--split", default=None, help="train, val or test (default: every row)")
    a = p.parse_args(argv)
    try:
        out = round_trip(a.dir, split=a.split)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"{out['rows']} rows")
    for k, v in out["rates"].items():
        print(f"{k}: {100 * v:.2f}%")
    print("| movement | static subject | moving subject |\n|---|---|---|")
    for name, (rs, ns, rd, nd) in out["movement"].items():
        cell = lambda r, n: "—" if n == 0 else f"{100 * r:.0f}% ({n})"  # noqa: E731
        print(f"| {name} | {cell(rs, ns)} | {cell(rd, nd)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
