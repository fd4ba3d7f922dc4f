"""Sharded, resumable dataset generation on one machine (processes) or a Ray cluster.

Each shard is a deterministic function of ``(settings, shard index)``: its random streams
come from ``SeedSequence([seed, shard_index])``, so the bytes do not depend on the number
of workers, the engine or the order in which shards finish. The parent process owns
``manifest.json``: it is rewritten (atomically) as shards finish (at most once a second),
so a killed run leaves a manifest listing only shards that are complete on disk; shards are
written under a temporary name and renamed, so none is ever truncated. A rerun into the
same folder with the same settings keeps every shard whose SHA-256 matches the manifest and
makes the others.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lenscraft.dataset import normalization as N
from lenscraft.dataset import shard as S
from lenscraft.dataset.captions import high_level_captions, low_level_captions
from lenscraft.dataset.sampling import FIELD_KEYS, sample_shots, sampler_config
from lenscraft.errors import InputError, LensCraftError, MissingDependencyError
from lenscraft.files import write_text_atomic
from lenscraft.language import vocabulary as V
from lenscraft.trajectory import FPS_RANGE, MAX_FRAMES

MANIFEST = "manifest.json"
#: most frame-rows (shots x frames) of one shard: making a shard peaks at about 1 kB of
#: memory a frame-row (measured: 100 shots x 3,000 frames, 224 MB), so about 2 GB a worker
MAX_SHARD_FRAMES = 2_000_000
#: most frame-rows of a whole dataset: shards store about 22 bytes a frame-row, ~22 GB
MAX_DATASET_FRAMES = 1_000_000_000
#: least seconds between two rewrites of the manifest while shards finish
MANIFEST_EVERY_S = 1.0
ENGINES = ("local", "ray")
ProgressFn = Callable[[int, int], None]


def package_version() -> str:
    import lenscraft

    return lenscraft.__version__


@dataclass(frozen=True)
class GenerateSettings:
    """What the data depends on (the number of workers and the engine do not)."""

    samples: int
    seed: int = 0
    frames: int = 30
    fps: float = 30.0
    shard_size: int = 2000
    #: "paper" (the paper's one-movement 30-frame shots, the default) or "v2" (sequences,
    #: compound moves, pace, amount, style, cuts; 1-12 s at 24/25/30 fps: generate_v2.py)
    mix: str = "paper"

    def validate(self) -> GenerateSettings:
        def need(ok: bool, msg: str) -> None:
            if not ok:
                raise InputError(msg)

        need(self.mix in MIXES, f"--mix: unknown mix {self.mix!r}; expected one of {', '.join(MIXES)}")
        for name in ("samples", "seed", "frames", "shard_size"):
            value = getattr(self, name)
            need(isinstance(value, (int, np.integer)) and not isinstance(value, bool),
                 f"--{name.replace('_', '-')}: expected an integer, got {value!r}")
        need(self.samples > 0, f"--samples: must be a positive number of shots, got {self.samples}")
        need(self.seed >= 0, f"--seed: must be >= 0, got {self.seed}")
        need(self.frames >= 2, f"--frames: need at least 2 frames, got {self.frames}")
        need(self.frames <= MAX_FRAMES,
             f"--frames: {self.frames:,} frames is more than the limit of {MAX_FRAMES:,}")
        need(isinstance(self.fps, (int, float, np.number)) and not isinstance(self.fps, bool)
             and FPS_RANGE[0] <= self.fps <= FPS_RANGE[1],
             f"--fps: must be a number from {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g}, got {self.fps!r}")
        need(self.shard_size > 0, f"--shard-size: must be positive, got {self.shard_size}")
        total = self.samples * self.frames
        need(total <= MAX_DATASET_FRAMES,
             f"--samples x --frames: {self.samples:,} x {self.frames:,} = {total:,} frames is more "
             f"than the limit of {MAX_DATASET_FRAMES:,} (about 22 GB of shards)")
        rows = min(self.shard_size, self.samples)
        need(rows * self.frames <= MAX_SHARD_FRAMES,
             f"--shard-size x --frames: {rows:,} x {self.frames:,} = {rows * self.frames:,} frames "
             f"a shard is more than the limit of {MAX_SHARD_FRAMES:,} (about 2 GB of memory a "
             f"worker); give --shard-size {max(1, MAX_SHARD_FRAMES // self.frames)} or less")
        return self

    @property
    def n_shards(self) -> int:
        return -(-self.samples // self.shard_size)

    def shard_rows(self, index: int) -> int:
        return min(self.shard_size, self.samples - index * self.shard_size)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["fps"] = float(self.fps)
        d["format_version"] = S.FORMAT_VERSION
        d["package_version"] = package_version()
        d["sampler"] = sampler_config()
        d["splits"] = dict(zip(S.SPLITS, S.SPLIT_SHARES))
        return d


# --- one shard ------------------------------------------------------------------------


def _value_counts(columns: dict[str, Any], low_values: dict[str, tuple]) -> dict[str, dict[str, int]]:
    out = {}
    vocab = {**S.CATEGORICAL, **{k: v for k, v in low_values.items()}}
    for name, values in vocab.items():
        if name not in columns:
            continue
        codes = np.asarray(columns[name], dtype=np.int64)
        counts = np.bincount(codes + 1, minlength=len(values) + 1)
        d = {v: int(c) for v, c in zip(values, counts[1:])}
        if counts[0]:
            d["unspecified"] = int(counts[0])
        out[name] = d
    out["moving"] = {"static": int((~columns["moving"]).sum()), "moving": int(columns["moving"].sum())}
    return out


def _low_level_vocab() -> dict[str, tuple]:
    from lenscraft.language import instruction as I

    return {f"instruction.{k}": tuple(v) for k, v in I.LOW_LEVEL_FIELDS.items()
            if isinstance(v, (tuple, list)) and v and all(isinstance(x, str) for x in v)}


def _shot_columns(draw, instr: dict[str, np.ndarray], ids: np.ndarray, seed: int,
                  r_text: np.random.Generator) -> dict[str, Any]:
    """Per-shot columns: ids, split, subject, asked and resolved high-level codes, the
    low-level instruction and the two captions (module ``shard`` lists them)."""
    n = len(ids)
    cols: dict[str, Any] = {
        "sample_id": ids,
        "seed": np.full(n, seed, dtype=np.int64),
        "split": S.split_of(ids),
        "moving": np.asarray(draw.moving, bool),
        "subject.class": draw.class_index,
        "subject.motion": draw.motion_index,
    }
    resolved = draw.compiled.resolved_codes
    for key in FIELD_KEYS:
        cols[key] = draw.codes[key]
    for key in FIELD_KEYS:
        cols[f"resolved.{key}"] = np.asarray(resolved[key], np.int64)
    for name, col in instr.items():  # the resolved high-level codes are already above
        if name not in resolved:
            cols[f"instruction.{name}"] = np.asarray(col)
    cols["caption"] = high_level_captions(draw.codes, r_text)
    cols["caption_low"] = low_level_captions(instr)
    return cols


def _array_columns(camera, subjects, index: int) -> dict[str, np.ndarray]:
    """Camera and subject arrays (B, T, ...) as stored (checked finite)."""
    arrays = {
        "camera.position": camera.position,
        "camera.rotation": camera.rotation,
        "camera.focal_length_mm": camera.focal_length_mm,
        "subject.center": subjects.center,
        "subject.size": subjects.size,
        "subject.yaw": subjects.yaw,
        "subject.abox_offset": subjects.abox_offset,
        "subject.abox_size": subjects.abox_size,
    }
    for name, a in arrays.items():
        if not np.all(np.isfinite(a)):
            raise LensCraftError(f"shard {index}: the simulator returned non-finite {name}")
    return {k: np.asarray(v) for k, v in arrays.items()}


def _label_filmed_speed(draw, camera) -> None:
    """The speed labels say the profile filmed: an acceleration limit that the drawn
    profile cannot meet flattens it (``simulate.CameraBatch.speed_filmed``), and the row is
    then labelled (resolved and, where asked, asked) with the class it has."""
    filmed = np.asarray(camera.speed_filmed, dtype=np.int64)
    resolved = draw.compiled.resolved_codes
    changed = filmed != resolved["movement.speed"]
    resolved["movement.speed"] = filmed
    asked = np.asarray(draw.codes["movement.speed"])
    draw.codes["movement.speed"] = np.where(changed & (asked >= 0), filmed, asked)


def make_shard(settings: GenerateSettings, index: int) -> tuple[dict[str, Any], bytes]:
    """Generate shard ``index``: returns (summary, Parquet bytes). The summary holds the row
    count, SHA-256, value counts, rejection counts and normalization sums."""
    from lenscraft.simulate import simulate
    from lenscraft.subject import sample_subjects

    if settings.mix == "v2":
        from lenscraft.dataset.generate_v2 import make_shard_v2

        return make_shard_v2(settings, index)
    n = settings.shard_rows(index)
    if n <= 0:
        raise LensCraftError(f"shard {index} is past the end of {settings.samples} samples")
    # four independent streams, so that e.g. caption styles never shift the trajectories
    seeds = np.random.SeedSequence([int(settings.seed), int(index)]).spawn(4)
    r_shot, r_subject, r_sim, r_text = (np.random.default_rng(s) for s in seeds)
    draw = sample_shots(n, r_shot)
    subjects = sample_subjects(draw.class_index, draw.motion_index, settings.frames, settings.fps, r_subject)
    camera = simulate(draw.compiled.instruction, subjects, settings.frames, settings.fps, rng=r_sim)
    _label_filmed_speed(draw, camera)
    ids = index * settings.shard_size + np.arange(n, dtype=np.int64)
    instr = draw.compiled.instruction.to_columns()
    low_values = _low_level_vocab()
    cols = _shot_columns(draw, instr, ids, settings.seed, r_text)
    arrays = _array_columns(camera, subjects, index)
    cols.update(arrays)
    sensor = [float(x) for x in np.asarray(camera.sensor_mm).reshape(2)]
    meta = {
        "format": S.FORMAT_NAME, "format_version": S.FORMAT_VERSION, "shard": int(index),
        "seed": int(settings.seed), "frames": int(settings.frames), "fps": float(settings.fps),
        "shard_size": int(settings.shard_size), "sensor_mm": sensor,
        "low_level_values": {k: list(v) for k, v in low_values.items() if k in cols},
    }
    data = S.to_parquet_bytes(S.build_table(cols, meta))
    # statistics from the stored float32 values, so they describe exactly what readers get
    f32 = {k: v.astype(np.float32) for k, v in arrays.items()}
    canonical = N.to_canonical(f32["camera.position"], f32["camera.rotation"],
                               f32["camera.focal_length_mm"], f32["subject.center"],
                               f32["subject.size"], f32["subject.yaw"])
    summary = {
        "index": int(index), "file": S.file_name(index), "rows": int(n),
        "sha256": S.sha256_bytes(data), "bytes": len(data), "sensor_mm": sensor,
        "value_counts": _value_counts(cols, low_values),
        "rejections": dict(sorted(draw.rejections.items())),
        "sums": N.partial_sums(canonical),
    }
    return summary, data


_SETTING_KEYS = ("samples", "seed", "frames", "fps", "shard_size", "mix")
#: the dataset mixes (``GenerateSettings.mix``)
MIXES = ("paper", "v2")


def _write_shard(settings_dict: dict, index: int, out_dir: str) -> dict[str, Any]:
    """Process-pool task: make shard ``index`` and write it atomically into ``out_dir``."""
    settings = GenerateSettings(**{k: settings_dict[k] for k in _SETTING_KEYS})
    summary, data = make_shard(settings, index)
    write_text_atomic(Path(out_dir) / summary["file"], data)
    return summary


def _shard_bytes(settings_dict: dict, index: int) -> tuple[dict[str, Any], bytes]:
    """Ray task: the shard's summary and bytes (the driver writes them, so a cluster needs no
    shared file system)."""
    settings = GenerateSettings(**{k: settings_dict[k] for k in _SETTING_KEYS})
    return make_shard(settings, index)


# --- the folder -----------------------------------------------------------------------


def _check_dir(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise InputError(f"--out: cannot write to {out} ({err.strerror or err})") from None


def load_manifest(out: Path) -> dict[str, Any] | None:
    path = Path(out) / MANIFEST
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: not a readable dataset manifest ({err})") from None
    if not isinstance(data, dict) or data.get("format") != S.FORMAT_NAME:
        raise InputError(f"{path}: not a {S.FORMAT_NAME} manifest")
    return data


def _settings_diff(old: dict, new: dict) -> list[str]:
    keys = sorted(set(old) | set(new))
    return [f"{k}: {old.get(k)!r} there, {new.get(k)!r} asked" for k in keys if old.get(k) != new.get(k)]


def _plan(out: Path, settings: GenerateSettings) -> tuple[dict[str, Any], list[int]]:
    """Check the folder and return (manifest to continue, shard indices to make)."""
    _check_dir(out)
    wanted = settings.to_dict()
    manifest = load_manifest(out)
    if manifest is None:
        stray = sorted(p.name for p in out.glob("*.parquet"))
        if stray:
            raise InputError(
                f"--out: {out} holds Parquet files ({stray[0]}, ...) but no {MANIFEST}; "
                "give an empty or new directory"
            )
        manifest = {"format": S.FORMAT_NAME, "version": S.FORMAT_VERSION, "settings": wanted, "shards": {}}
    else:
        diff = _settings_diff(manifest.get("settings", {}), wanted)
        if diff:
            raise InputError(
                f"--out: {out} holds a dataset made with other settings ({'; '.join(diff[:4])}); "
                "use another directory or delete this one"
            )
    for tmp in out.glob(".shard-*.tmp"):  # leftovers of a killed run: never valid shards
        tmp.unlink(missing_ok=True)
    entries = {int(k): v for k, v in manifest.get("shards", {}).items()}
    keep = {}
    for i, entry in entries.items():
        path = out / S.file_name(i)
        if i < settings.n_shards and path.exists() and S.sha256_file(path) == entry.get("sha256"):
            keep[i] = entry
    manifest["shards"] = keep
    todo = [i for i in range(settings.n_shards) if i not in keep]
    return manifest, todo


def _write_manifest(out: Path, manifest: dict[str, Any]) -> None:
    shards = manifest["shards"]
    manifest["shards"] = {str(k): shards[k] for k in sorted(shards)}
    write_text_atomic(out / MANIFEST, json.dumps(manifest, indent=1, sort_keys=False) + "\n")
    manifest["shards"] = shards


def _finish(out: Path, manifest: dict[str, Any], settings: GenerateSettings) -> dict[str, Any]:
    entries = [manifest["shards"][i] for i in range(settings.n_shards)]
    counts: dict[str, dict[str, int]] = {}
    rejections: dict[str, int] = {}
    for e in entries:
        for col, d in e["value_counts"].items():
            acc = counts.setdefault(col, {})
            for v, c in d.items():
                acc[v] = acc.get(v, 0) + c
        for r, c in e["rejections"].items():
            rejections[r] = rejections.get(r, 0) + c
    norm = N.Normalization.from_sums(N.merge_sums([e["sums"] for e in entries]))
    norm.save(out / N.FILE_NAME)
    manifest.update(
        complete=True, rows=sum(e["rows"] for e in entries), n_shards=settings.n_shards,
        frames=settings.frames, fps=float(settings.fps), sensor_mm=entries[0]["sensor_mm"],
        value_counts=counts, rejections=dict(sorted(rejections.items())),
        normalization=N.FILE_NAME,
    )
    _write_manifest(out, manifest)
    return manifest


# --- engines --------------------------------------------------------------------------


@contextmanager
def _single_threaded_children():
    """Children of a process pool use one BLAS/OpenMP thread each (K workers = K cores)."""
    keys = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    old = {k: os.environ.get(k) for k in keys}
    for k in keys:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def end_with_parent(parent_pid: int) -> None:
    """Make this (worker) process end when ``parent_pid`` does, however the parent dies
    (SIGKILL included): on Linux the kernel sends SIGKILL on the parent's death
    (``prctl(PR_SET_PDEATHSIG)``); elsewhere a daemon thread polls the parent's pid."""
    import signal
    import sys
    import threading

    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
                if os.getppid() != parent_pid:  # the parent died before prctl took hold
                    os._exit(1)
                return
        except (OSError, AttributeError):
            pass  # no prctl: fall back to the watchdog

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)
            time.sleep(0.5)

    threading.Thread(target=watch, name="lenscraft-parent-watchdog", daemon=True).start()


def _worker_start(parent_pid: int) -> None:
    """Worker start: end with the parent (a killed run leaves no process writing shards),
    and one BLAS thread (a forked worker keeps the parent's thread pool size, which the
    environment variables of ``_single_threaded_children`` cannot change)."""
    end_with_parent(parent_pid)
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # optional: without it, spawned workers still read the variables
        return
    threadpool_limits(1)


def _mp_context():
    """``fork`` on Linux (workers inherit the imported simulator: no second start-up of
    about a second each) unless torch is loaded (its thread pools do not survive a fork);
    ``spawn`` otherwise. The bytes are the same either way."""
    import multiprocessing as mp
    import sys

    if sys.platform == "linux" and "torch" not in sys.modules:
        return mp.get_context("fork")
    return mp.get_context("spawn")


def _run_local(settings: GenerateSettings, todo: list[int], out: Path, workers: int, done) -> None:
    sd = settings.to_dict()
    if workers == 1 or len(todo) == 1:
        for i in todo:
            done(_write_shard(sd, i, str(out)))
        return
    with _single_threaded_children(), ProcessPoolExecutor(
        max_workers=min(workers, len(todo)), mp_context=_mp_context(), initializer=_worker_start,
        initargs=(os.getpid(),),
    ) as pool:
        pending = {pool.submit(_write_shard, sd, i, str(out)) for i in todo}
        try:
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    done(fut.result())
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise


def _import_ray():
    try:
        import ray
    except ImportError:
        raise MissingDependencyError(
            "--engine ray needs Ray, which is not installed: pip install 'lenscraft[ray]' "
            "(or pip install 'ray[default]')"
        ) from None
    return ray


def _run_ray(settings: GenerateSettings, todo: list[int], out: Path, workers: int,
             address: str | None, done) -> None:
    import logging

    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = dict(logging_level=logging.ERROR, log_to_driver=False)
        if address:
            ray.init(address=address, **kwargs)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, **kwargs)
        started = True
    try:
        task = ray.remote(num_cpus=1, max_retries=2)(_shard_bytes)
        sd = settings.to_dict()
        queue = list(todo)
        in_flight: dict[Any, int] = {}
        limit = max(2 * workers, 2)  # bound the object store: a few shards in flight
        while queue or in_flight:
            while queue and len(in_flight) < limit:
                i = queue.pop(0)
                in_flight[task.remote(sd, i)] = i
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            ref = ready[0]
            in_flight.pop(ref)
            summary, data = ray.get(ref)
            if S.sha256_bytes(data) != summary["sha256"]:
                raise LensCraftError(f"shard {summary['index']}: bytes damaged in transfer from Ray")
            write_text_atomic(out / summary["file"], data)
            done(summary)
    finally:
        if started:
            ray.shutdown()


def generate(out_dir: str | Path, samples: int, seed: int = 0, frames: int = 30,
             workers: int | None = None, engine: str = "local", shard_size: int = 2000,
             fps: float = 30.0, ray_address: str | None = None,
             progress: ProgressFn | None = None, mix: str = "paper") -> dict[str, Any]:
    """Generate (or complete) a dataset of ``samples`` shots in ``out_dir``.

    Parameters
    ----------
    out_dir : folder for ``shard-NNNNN.parquet``, ``manifest.json``, ``normalization.json``.
    samples : number of shots (> 0). seed : generator seed (>= 0).
    frames, fps : frames per shot (>= 2) and their rate.
    workers : processes (local; default 1) or CPUs of the local Ray that ``ray`` starts
        without ``ray_address`` (default 2); never changes the bytes.
    engine : ``"local"`` (processes on this machine) or ``"ray"``.
    shard_size : rows per shard. ray_address : an existing Ray cluster (``ray`` engine).
    mix : ``"paper"`` (default: the paper's shots, ``frames`` x ``fps``) or ``"v2"``
        (sequences of 1-4 segments, 1-12 s at 24/25/30 fps; ``frames`` and ``fps`` unused).
    progress : called as ``progress(rows_done, rows_total)`` after each shard.

    Returns the manifest (dict). Raises ``InputError`` before any work on bad settings, an
    unwritable folder or a folder holding a dataset made with other settings.
    """
    settings = GenerateSettings(samples, seed, frames, fps, shard_size, mix).validate()
    if engine not in ENGINES:
        raise InputError(f"--engine: unknown engine {engine!r}; expected one of {', '.join(ENGINES)}")
    if workers is None:
        workers = 2 if engine == "ray" else 1
    if not isinstance(workers, (int, np.integer)) or isinstance(workers, bool) or workers < 1:
        raise InputError(f"--workers: must be a positive integer, got {workers!r}")
    if engine == "ray":
        _import_ray()  # fail before touching the folder
    elif ray_address:
        raise InputError("--ray-address: only meaningful with --engine ray")
    out = Path(out_dir)
    manifest, todo = _plan(out, settings)
    kept = settings.n_shards - len(todo)
    rows_done = sum(manifest["shards"][i]["rows"] for i in manifest["shards"])
    t0 = time.perf_counter()
    manifest["complete"] = False
    _write_manifest(out, manifest)
    if progress:
        progress(rows_done, settings.samples)

    last_write = time.monotonic()

    def done(summary: dict[str, Any]) -> None:
        nonlocal rows_done, last_write
        manifest["shards"][summary["index"]] = summary
        # at most once a second (a big dataset's manifest is not small); a killed run then
        # only has to remake the shards of its last second
        if time.monotonic() - last_write >= MANIFEST_EVERY_S:
            _write_manifest(out, manifest)
            last_write = time.monotonic()
        rows_done += summary["rows"]
        if progress:
            progress(rows_done, settings.samples)

    if todo:
        if engine == "ray":
            _run_ray(settings, todo, out, workers, ray_address, done)
        else:
            _run_local(settings, todo, out, workers, done)
    manifest["last_run"] = {
        "engine": engine, "workers": int(workers), "shards_kept": kept,
        "shards_made": len(todo), "seconds": round(time.perf_counter() - t0, 3),
    }
    return _finish(out, manifest, settings)


def movement_counts(manifest: dict[str, Any], resolved: bool = True) -> dict[str, int]:
    """Shots per movement type (resolved: what the shots really are)."""
    key = ("resolved." if resolved else "") + "movement.type"
    counts = manifest["value_counts"].get(key, {})
    return {m: counts.get(m, 0) for m in V.MOVEMENT_TYPES}
