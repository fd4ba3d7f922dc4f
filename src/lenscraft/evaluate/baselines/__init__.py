"""E.T.-style and CCD-style baselines behind the engine interface (E).

``generate_et`` / ``generate_ccd`` have the engine signature and are what
``lenscraft shoot --engine et|ccd`` calls; :func:`load_baseline` finds trained weights at
``$LENSCRAFT_ET_WEIGHTS`` / ``$LENSCRAFT_CCD_WEIGHTS`` or ``lenscraft/weights/baseline_<kind>.safetensors``;
:func:`train_baseline` trains one on shots + captions with a given step and batch budget
(``lenscraft evaluate baseline train``). Reimplemented from the papers' descriptions; no
code of theirs is used. See docs/evaluation.md.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError
from lenscraft.files import WEIGHTS_DIR

KINDS = ("et", "ccd")
_LOADED: dict[str, object] = {}


def _classes(kind: str):
    if kind == "et":
        from lenscraft.evaluate.baselines.et import ET_PRESETS, ETStyle

        return ETStyle, ET_PRESETS
    if kind == "ccd":
        from lenscraft.evaluate.baselines.ccd import CCD_PRESETS, CCDStyle

        return CCDStyle, CCD_PRESETS
    raise InputError(f"baseline: unknown kind {kind!r}; allowed: {', '.join(KINDS)}")


def build_baseline(kind: str, preset: str = "small"):
    """An untrained baseline of ``kind`` ("et" or "ccd") with a config preset
    ("paper", "small", "tiny")."""
    cls, presets = _classes(kind)
    if preset not in presets:
        raise InputError(f"baseline {kind}: unknown preset {preset!r}; allowed: {', '.join(presets)}")
    return cls(presets[preset])


def default_weights_path(kind: str) -> Path:
    _classes(kind)
    env = os.environ.get(f"LENSCRAFT_{kind.upper()}_WEIGHTS")
    return Path(env) if env else WEIGHTS_DIR / f"baseline_{kind}.safetensors"


def save_baseline(model, path: str | Path, record: dict | None = None) -> Path:
    from lenscraft.evaluate.baselines.common import save_weights

    meta = {"kind": model.kind, "config": model.config_dict(), "record": record or {}}
    meta["stats"] = ({"x": model.stats_x.to_dict(), "s": model.stats_s.to_dict()} if model.kind == "et"
                     else {"x": model.stats_x.to_dict()})
    return save_weights(path, model.net, meta)


def load_baseline(kind: str, path: str | Path | None = None):
    """A trained baseline from its weights file (cached per path)."""
    from lenscraft.evaluate.baselines.common import ChannelStats, read_weights

    cls, _ = _classes(kind)
    p = Path(path) if path is not None else default_weights_path(kind)
    key = f"{kind}:{p}"
    if key in _LOADED:
        return _LOADED[key]
    if not p.is_file():
        raise InputError(
            f"engine {kind!r}: no trained weights at {str(p)!r}; train them with "
            f"`lenscraft evaluate baseline train --kind {kind} --data DIR` "
            f"(or set LENSCRAFT_{kind.upper()}_WEIGHTS)"
        )
    state, meta = read_weights(p)
    if meta.get("kind") != kind:
        raise InputError(f"{str(p)!r}: holds a {meta.get('kind')!r} baseline, not {kind!r}")
    model = cls.from_config_dict(meta["config"])
    model.net.load_state_dict(state)
    model.net.eval()
    model.stats_x = ChannelStats.from_dict(meta["stats"]["x"])
    if kind == "et":
        model.stats_s = ChannelStats.from_dict(meta["stats"]["s"])
    model.record = meta.get("record", {})
    _LOADED[key] = model
    return model


@dataclass
class BaselineTrainResult:
    kind: str
    preset: str
    steps: int
    batch: int
    samples: int
    final_loss: float
    seconds: float
    parameters: int
    path: str | None = None
    losses: list = field(default_factory=list)

    def summary(self) -> dict:
        d = asdict(self)
        d["losses"] = [round(x, 5) for x in self.losses[:: max(1, len(self.losses) // 20)]]
        return d


def train_baseline(kind: str, shots, captions, *, preset: str = "small", steps: int = 10_000,
                   batch: int = 128, lr: float = 1e-4, seed: int = 0, out: str | Path | None = None,
                   progress: Callable[[int, float], None] | None = None):
    """Train a baseline on ``shots`` (ShotArrays, B samples) with ``captions`` (B,) for
    ``steps`` AdamW steps of ``batch`` samples (betas 0.9, 0.95, weight decay 0.1, as our
    model's training, so that the budgets match). Returns (model, BaselineTrainResult)."""
    import torch

    if len(captions) != shots.batch_size:
        raise InputError(f"captions: {len(captions)} given for {shots.batch_size} shots")
    t0 = time.perf_counter()
    torch.manual_seed(seed)
    model = build_baseline(kind, preset)
    model.fit_stats(shots)
    data = model.prepare(shots, list(captions))
    n = shots.batch_size
    batch = min(batch, n)
    opt = torch.optim.AdamW(model.net.parameters(), lr=lr, betas=(0.9, 0.95), weight_decay=0.1)
    gen = torch.Generator().manual_seed(seed)
    rng = np.random.default_rng(seed)
    model.net.train()
    losses = []
    for step in range(steps):
        idx = torch.from_numpy(rng.choice(n, batch, replace=False))
        loss = model.loss({k: v[idx] for k, v in data.items()}, generator=gen)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.net.parameters(), 1.0)
        opt.step()
        losses.append(float(loss.item()))
        if progress is not None:
            progress(step + 1, losses[-1])
    model.net.eval()
    params = sum(p.numel() for p in model.net.parameters())
    tail = losses[-max(1, min(50, len(losses))):]
    result = BaselineTrainResult(kind, preset, steps, batch, n, float(np.mean(tail)),
                                 time.perf_counter() - t0, int(params), None, losses)
    if out is not None:
        result.path = str(save_baseline(model, out, {k: v for k, v in result.summary().items() if k != "losses"}))
    return model, result


# --------------------------------------------------------------------------- engines


def _subject_shots(subject, n_frames: int, fps: float):
    """ShotArrays of one request: the subject track resampled to ``n_frames`` (the camera
    arrays are placeholders the baselines never read)."""
    from lenscraft.evaluate.features import ShotArrays
    from lenscraft.trajectory import SubjectTrack

    if not isinstance(subject, SubjectTrack):
        raise InputError(f"subject: expected a SubjectTrack, got {type(subject).__name__}")
    center, yaw = subject.center, subject.yaw
    if len(center) != n_frames:
        src = np.linspace(0, 1, len(center))
        dst = np.linspace(0, 1, n_frames)
        center = np.stack([np.interp(dst, src, center[:, k]) for k in range(3)], -1)
        yaw = np.interp(dst, src, np.unwrap(yaw))
    cam = center + np.array([0.0, 0.0, 1.0])
    rot = np.tile([0.0, 0.0, 0.0, 1.0], (n_frames, 1))
    return ShotArrays(cam[None], rot[None], np.full((1, n_frames), 37.52), center[None],
                      subject.size[0][None], yaw[None], subject.attention_center[None],
                      subject.attention_size[None], fps)


def _generate(kind: str, shot, subject, n_frames, fps, keyframes, source, seed):
    from lenscraft.evaluate.baselines.common import check_request
    from lenscraft.language.captions import caption
    from lenscraft.language.schema import Shot, parse_shot
    from lenscraft.trajectory import Trajectory

    check_request(kind, keyframes, source)
    if n_frames < 2:
        raise InputError(f"frames: a shot needs at least 2 frames, got {n_frames}")
    shot = Shot() if shot is None else (shot if isinstance(shot, Shot) else parse_shot(shot))
    model = load_baseline(kind)
    shots = _subject_shots(subject, int(n_frames), float(fps))
    position, rotation, focal = model.generate(shots, [caption(shot, 0)], seed=seed)
    return Trajectory(position[0], rotation[0], focal[0], fps=float(fps), subject=subject,
                      shot=shot.to_dict(), engine=kind)


def generate_et(shot, subject, n_frames: int, fps: float, *, keyframes=None, source=None, seed: int = 0):
    """Engine "et": the E.T.-style baseline (text caption + subject centre track -> camera)."""
    return _generate("et", shot, subject, n_frames, fps, keyframes, source, seed)


def generate_ccd(shot, subject, n_frames: int, fps: float, *, keyframes=None, source=None, seed: int = 0):
    """Engine "ccd": the CCD-style baseline (text caption -> subject-relative camera)."""
    return _generate("ccd", shot, subject, n_frames, fps, keyframes, source, seed)


__all__ = [
    "KINDS",
    "build_baseline",
    "default_weights_path",
    "generate_ccd",
    "generate_et",
    "load_baseline",
    "save_baseline",
    "train_baseline",
]
