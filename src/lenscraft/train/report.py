"""Measurements of a trained model for docs/results.md, each a function and a subcommand:

    python -m lenscraft.train.report adherence [--weights W] [--n 1000] [--seed 2]
    python -m lenscraft.train.report keyframes [--weights W] [--n 500] [--frames 30]
    python -m lenscraft.train.report source    [--weights W] [--n 500]
    python -m lenscraft.train.report ablation  [--steps 300] [--n-train 10000]
    python -m lenscraft.train.report confusion [--weights W] [--n 1000]

Test shots are drawn by the dataset sampler and the simulator with seed 2 (training used
seeds 0 and 1: independent draws). Adherence is read by the inspector (interface (I),
``lenscraft.evaluate.adherence``) against the fields the description asked for, for the
model and for the simulator itself on the same requests.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from lenscraft.model.config import HIGH_FIELD_KEYS
from lenscraft.model.keyframes import project
from lenscraft.model.pipeline import load_model, sample
from lenscraft.train.data import asked_codes, rows_from_simulator

TEST_SEED = 2
TRAIN_SEEDS = (0, 1)  # `--data simulate`: training and validation draws
REPORT_FIELDS = ("initial.shot_size", "initial.camera_angle", "initial.subject_view",
                 "initial.subject_framing", "movement.type", "movement.speed")


def _subject(rows: dict) -> dict:
    return {"center": rows["subject.center"], "yaw": rows["subject.yaw"], "size": rows["subject.size"],
            "abox_offset": rows["subject.abox_offset"], "abox_size": rows["subject.abox_size"]}


def _camera(rows: dict) -> dict:
    return {"position": rows["camera.position"], "rotation": rows["camera.rotation"],
            "focal_length_mm": rows["camera.focal_length_mm"]}


def _shots(camera: dict, rows: dict):
    from lenscraft.evaluate.features import ShotArrays

    return ShotArrays(camera["position"], camera["rotation"], camera["focal_length_mm"], rows["subject.center"],
                      rows["subject.size"], rows["subject.yaw"], rows["subject.abox_offset"],
                      rows["subject.abox_size"], check=False)


def _read(camera: dict, rows: dict, codes: dict) -> dict:
    from lenscraft.evaluate.adherence import field_adherence, read_shots

    return field_adherence(read_shots(_shots(camera, rows)), codes)


def adherence(weights=None, n: int = 1000, seed: int = TEST_SEED) -> dict:
    """Per-field share of asked fields the inspector reads back, model vs simulator, on
    ``n`` shots drawn with ``seed`` (another seed than the report's: an independent draw)."""
    if seed in TRAIN_SEEDS:
        raise ValueError(f"seed {seed} drew the training shots; use another (the report's: {TEST_SEED})")
    model = load_model(weights)
    rows = rows_from_simulator(n, seed)
    asked = asked_codes(rows)
    t0 = time.perf_counter()
    out = sample(model, asked, _subject(rows))
    seconds = time.perf_counter() - t0
    codes = {k: asked[:, i] for i, k in enumerate(HIGH_FIELD_KEYS)}
    m, s = _read(out, rows, codes), _read(_camera(rows), rows, codes)
    return {"n": n, "generate_seconds": round(seconds, 2),
            "fields": {k: {"model": round(m[k], 3), "simulator": round(s[k], 3)} for k in REPORT_FIELDS}}


def _field_column(readings: dict, section: str, reading: str) -> np.ndarray:
    """One field of the inspector's readings: per shot for the movement, frame 0 for the
    initial setup, the last frame for the final one."""
    a = readings[reading]
    return a if section == "movement" else (a[:, 0] if section == "initial" else a[:, -1])


def confusion(weights=None, n: int = 1000,
              fields=("movement.type", "initial.subject_framing", "initial.shot_size")) -> dict:
    """Per asked value of ``fields``: how often the inspector reads it back from the model's
    prompt-only shot and from the simulator's, and the model's three most common readings."""
    import collections

    from lenscraft.evaluate.adherence import read_shots

    model = load_model(weights)
    rows = rows_from_simulator(n, TEST_SEED)
    asked = asked_codes(rows)
    got_m = read_shots(_shots(sample(model, asked, _subject(rows)), rows))
    got_s = read_shots(_shots(_camera(rows), rows))
    out = {}
    for key in fields:
        i = HIGH_FIELD_KEYS.index(key)
        section, name = key.split(".")
        reading = {"type": "movement_type", "speed": "movement_speed"}.get(name, name)
        m_read, s_read = (np.asarray(_field_column(g, section, reading)) for g in (got_m, got_s))
        values = model.phrases.values[i]
        table = {}
        for v, value in enumerate(values):
            sel = asked[:, i] == v
            if not sel.any():
                continue
            common = collections.Counter(values[g] if g >= 0 else "unreadable" for g in m_read[sel])
            table[value] = {"n": int(sel.sum()), "model": round(float(np.mean(m_read[sel] == v)), 3),
                            "simulator": round(float(np.mean(s_read[sel] == v)), 3),
                            "model_reads": common.most_common(3)}
            if section == "movement":  # how far the camera travels (the "standing still" test: < 2%)
                table[value]["travel_over_distance_median"] = {
                    "model": round(float(np.median(got_m["camera_excursion"][sel])), 4),
                    "simulator": round(float(np.median(got_s["camera_excursion"][sel])), 4)}
        out[key] = table
    return out


def _pose_errors(pred: dict, gt: dict, rows: dict, mask: np.ndarray) -> dict:
    """Mean position error / camera-subject distance and rotation error (deg) where mask (B, T)."""
    from lenscraft.geometry.rotations import rotation_angle_between

    dist = np.linalg.norm(gt["position"] - rows["subject.center"], axis=-1)
    dpos = np.linalg.norm(pred["position"] - gt["position"], axis=-1) / np.maximum(dist, 1e-9)
    ang = np.degrees(rotation_angle_between(pred["rotation"], gt["rotation"]))
    return {"position_rel": float(dpos[mask].mean()), "rotation_deg": float(ang[mask].mean())}


def keyframes(weights=None, n: int = 500, seed: int = 0, frames: int = 30) -> dict:
    """1-10 random full-pose keyframes from the simulator's shot of ``frames`` frames, with
    the asked prompt: error at the keyframes of the network alone and after the keyframe
    projection. Longer than the network's window, the network films the shot at its native
    length over the same duration (the subject resampled to it, no keyframes), the result is
    upsampled with the splines of ``pipeline.upsample`` and projected through the keyframes
    at the full length: what ``lenscraft shoot --engine model --frames N`` does."""
    from lenscraft.model.pipeline import upsample

    model = load_model(weights)
    rows = rows_from_simulator(n, TEST_SEED, n_frames=frames)
    gt = _camera(rows)
    b, t = gt["position"].shape[:2]
    g = np.random.default_rng(seed)
    vis = np.zeros((b, t), bool)
    for i in range(b):
        vis[i, g.choice(t, size=g.integers(1, 11), replace=False)] = True
    asked = asked_codes(rows)
    native = model.config.max_frames
    if t <= native:
        raw = sample(model, asked, _subject(rows), gt, vis)
    else:
        short = sample(model, asked, _resampled_subject(rows, native))
        raw = {"position": np.empty((b, t, 3)), "rotation": np.empty((b, t, 4)),
               "focal_length_mm": np.empty((b, t))}
        for i in range(b):
            raw["position"][i], raw["rotation"][i], raw["focal_length_mm"][i] = upsample(
                short["position"][i], short["rotation"][i], short["focal_length_mm"][i], t)
    proj = {k: v.copy() for k, v in raw.items()}
    for i in range(b):
        kfs = [{"frame": int(f), "position": gt["position"][i, f], "rotation": gt["rotation"][i, f],
                "focal_length_mm": float(gt["focal_length_mm"][i, f])} for f in np.flatnonzero(vis[i])]
        proj["position"][i], proj["rotation"][i], proj["focal_length_mm"][i] = project(
            raw["position"][i], raw["rotation"][i], raw["focal_length_mm"][i], kfs)
    return {"n": n, "frames": t, "network_at_keyframes": _pose_errors(raw, gt, rows, vis),
            "projected_at_keyframes": _pose_errors(proj, gt, rows, vis),
            "projected_other_frames": _pose_errors(proj, gt, rows, ~vis)}


def _resampled_subject(rows: dict, n_frames: int) -> dict:
    """The rows' subjects at ``n_frames`` frames over the same span (centre linear, heading
    unwrapped then linear), as the model engine resamples a long shot's subject."""
    center, yaw = rows["subject.center"], np.unwrap(rows["subject.yaw"], axis=1)
    t_old = np.linspace(0.0, 1.0, center.shape[1])
    t_new = np.linspace(0.0, 1.0, n_frames)
    sub = _subject(rows)
    sub["center"] = np.stack([np.stack([np.interp(t_new, t_old, c[:, k]) for k in range(3)], -1) for c in center])
    sub["yaw"] = np.stack([np.interp(t_new, t_old, y) for y in yaw])
    return sub


def source(weights=None, n: int = 500) -> dict:
    """Source trajectory: reconstruction without a prompt, and which attributes follow which
    input when the prompt of shot B is given with the source of shot A."""
    model = load_model(weights)
    rows = rows_from_simulator(n, TEST_SEED)
    gt, sub = _camera(rows), _subject(rows)
    vis = np.ones(gt["position"].shape[:2], bool)
    none = np.full((n, len(HIGH_FIELD_KEYS)), -1)
    rec = sample(model, none, sub, gt, vis)
    asked = asked_codes(rows)
    perm = np.roll(np.arange(n), 1)  # prompt of shot B = the previous shot's request
    mixed = sample(model, asked[perm], sub, gt, vis)
    resolved = np.stack([rows[f"resolved.{k}"] for k in HIGH_FIELD_KEYS], 1)
    follow_prompt = _read(mixed, rows, {k: asked[perm][:, i] for i, k in enumerate(HIGH_FIELD_KEYS)})
    follow_source = _read(mixed, rows, {k: resolved[:, i] for i, k in enumerate(HIGH_FIELD_KEYS)})
    return {"n": n, "reconstruction": _pose_errors(rec, gt, rows, vis),
            "reconstruction_fields": {k: round(v, 3) for k, v in _read(
                rec, rows, {k: resolved[:, i] for i, k in enumerate(HIGH_FIELD_KEYS)}).items() if k in REPORT_FIELDS},
            "prompt_plus_source": {k: {"follows_prompt": round(follow_prompt[k], 3),
                                       "follows_source": round(follow_source[k], 3)} for k in REPORT_FIELDS}}


#: The shipped small run's training settings (docs/training.md), the base of every ablation.
SHIPPED_RECIPE = {"lr": 1e-3, "lr_schedule": "cosine", "field_dropout": 0.1, "w_screen": 5.0}

ABLATIONS = {
    "full": {},
    "no_screen": {"w_screen": 0.0},
    "linear_condition": {"condition": "linear"},
    "no_clip": {"gamma": 0.0},
    "no_init": {"w_init": 0.0},
    "no_rel": {"alpha": 0.0},
    "no_speed": {"beta": 0.0},
    "no_cycle": {"lam": 0.0},
    "no_teacher": {"teacher_forcing": False},
    "world_frame": {"frame": "world"},
    "euler": {"rotation": "euler"},
}


def ablation(steps: int = 300, n_train: int = 10_000, n_test: int = 300, out: str = "runs/ablation",
             only: list[str] | None = None, batch_size: int = 64) -> dict:
    """Train the ``small`` config once per variant (same data, seed, steps, the shipped
    recipe ``SHIPPED_RECIPE`` with the variant's change) and read prompt-only adherence on
    test shots."""
    from pathlib import Path

    from lenscraft.model.config import preset
    from lenscraft.train.config import TrainConfig
    from lenscraft.train.fit import fit, phrase_table
    from lenscraft.train.run import low_level_fields

    low = low_level_fields()
    phrases = phrase_table(low)
    train_rows, val_rows = rows_from_simulator(n_train, 0), rows_from_simulator(1000, 1)
    results = {}
    for name, change in ABLATIONS.items():
        if only and name not in only:
            continue
        change = dict(change)
        rep = {k: change.pop(k) for k in ("frame", "rotation", "condition") if k in change}
        mcfg = preset("small", low_fields=tuple(low), **rep)
        tcfg = TrainConfig(max_steps=steps, val_every=max(steps // 2, 1), batch_size=batch_size,
                           schedule_steps=min(400, steps), **{**SHIPPED_RECIPE, **change})
        res = fit(train_rows, val_rows, mcfg, tcfg, phrases, Path(out) / name, accelerator="cpu",
                  progress=False, resume=False, info={"ablation": name})
        a = adherence(res.weights, n_test)["fields"]
        results[name] = {"val_loss": res.best_val_loss, **{k: v["model"] for k, v in a.items()}}
        from lenscraft.files import write_text_atomic

        write_text_atomic(Path(out) / "ablation.json", json.dumps(results, indent=1))
    return results


def curves(run_dir: str, png: str) -> dict:
    """Plot the CSV log of a run (training loss per step, validation losses) to ``png``."""
    import csv
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lenscraft.trajectory import write_text_atomic

    logs = sorted(Path(run_dir).glob("logs/version_*/metrics.csv"), key=lambda p: int(p.parent.name.split("_")[1]))
    rows = []
    for log in logs:  # a resumed run continues in a new version: it replaces later steps
        new = list(csv.DictReader(open(log)))
        if new:
            first = min(int(r["step"]) for r in new)
            rows = [r for r in rows if int(r["step"]) < first] + new
    def series(key):
        pts = [(int(r["step"]), float(r[key])) for r in rows if r.get(key) not in (None, "")]
        return np.array(pts).reshape(-1, 2)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    tr = series("train/loss")
    if len(tr):
        k = max(1, len(tr) // 50)
        smooth = np.convolve(tr[:, 1], np.ones(k) / k, mode="valid")
        axes[0].plot(tr[:, 0], tr[:, 1], alpha=0.3, label="train loss")
        axes[0].plot(tr[k - 1:, 0], smooth, label=f"train loss (mean of {k})")
    va = series("val_loss")
    axes[0].plot(va[:, 0], va[:, 1], "o-", label="val loss (prompt only)")
    axes[0].set_yscale("log"), axes[0].set_xlabel("optimizer step"), axes[0].legend()
    for key in ("init", "rel", "speed", "clip", "cycle", "screen", "motion", "size"):
        v = series(f"val/{key}")
        if len(v):
            axes[1].plot(v[:, 0], v[:, 1], "o-", label=f"val L_{key}")
    axes[1].set_yscale("log"), axes[1].set_xlabel("optimizer step"), axes[1].legend(fontsize="small", ncol=2)
    fig.suptitle(f"LensCraft training: {run_dir}")
    fig.tight_layout()
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    write_text_atomic(png, buf.getvalue())
    return {"png": png, "last_val_loss": float(va[-1, 1]) if len(va) else None,
            "steps": int(tr[-1, 0]) if len(tr) else 0}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m lenscraft.train.report")
    p.add_argument("what", choices=["adherence", "keyframes", "source", "ablation", "curves", "confusion"])
    p.add_argument("--run", default="runs/small")
    p.add_argument("--png", default="docs/img/training_small.png")
    p.add_argument("--weights", default=None)
    p.add_argument("--n", type=int, default=None)
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--n-train", type=int, default=10_000)
    p.add_argument("--only", nargs="*", default=None)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--out", default="runs/ablation", help="ablation: where the variants' runs go")
    p.add_argument("--frames", type=int, default=30, help="keyframes: frames a shot (default 30)")
    p.add_argument("--seed", type=int, default=TEST_SEED,
                   help=f"adherence: seed of the test draw (default {TEST_SEED}; not 0 or 1, the training draws)")
    a = p.parse_args(argv)
    if a.seed in TRAIN_SEEDS:
        p.error(f"--seed {a.seed} drew the training shots; use another (default {TEST_SEED})")
    if a.frames < 2:
        p.error(f"--frames: expected at least 2, got {a.frames}")
    if a.frames != 30 and a.what != "keyframes":
        p.error("--frames applies to keyframes only")
    if a.seed != TEST_SEED and a.what != "adherence":
        p.error("--seed applies to adherence only")
    if a.what == "curves":
        res = curves(a.run, a.png)
    elif a.what == "ablation":
        res = ablation(a.steps, a.n_train, a.n or 300, out=a.out, only=a.only, batch_size=a.batch_size)
    else:
        fn = {"adherence": adherence, "keyframes": keyframes, "source": source, "confusion": confusion}[a.what]
        kw = {"seed": a.seed} if a.what == "adherence" else {"frames": a.frames} if a.what == "keyframes" else {}
        res = fn(a.weights, a.n or (1000 if a.what in ("adherence", "confusion") else 500), **kw)
    json.dump(res, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
