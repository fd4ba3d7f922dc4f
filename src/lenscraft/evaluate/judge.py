"""The independent judge: a trajectory-text contrastive model in the manner of E.T.'s CLaTr.

The paper scored every engine with LensCraft's own encoder (REFERENCE.md §2), so a model
was graded by itself. This judge shares nothing with the generators: its own small
transformer over canonical, subject-relative camera features (``features.py``), its own
text head over a frozen MiniLM sentence embedding of the caption, its own weights, and
its own training data, simulated with ``JUDGE_SEED`` (the generators' datasets use other
seeds; docs/evaluation.md) and never any generated output.

- trajectory encoder: (B, T=30, 27) features -> z-score -> Linear(width) + learned frame
  positions, a [CLS] token, ``layers`` pre-norm transformer blocks -> LayerNorm(CLS) ->
  Linear(embed_dim), L2-normalized.
- text head: MiniLM (384) -> Linear -> GELU -> Linear(embed_dim), L2-normalized.
- loss: symmetric InfoNCE with a learned temperature; in-batch negatives whose captions
  describe the same shot are masked out (TMR's filtering of false negatives).

Its embeddings feed FD and P/R/D/C; its cosine x 100 of trajectory and caption is the
alignment score.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError, MissingDependencyError
from lenscraft.evaluate.features import N_FEATURES, ShotArrays, canonical_features, resample_frames
from lenscraft.files import WEIGHTS_DIR

#: Seed of the judge's own training data. The generators' training sets are made with the
#: dataset command's default seed (0) and its derived streams; 7919 (the 1000th prime) is
#: used nowhere else.
JUDGE_SEED = 7919
DEFAULT_WEIGHTS = WEIGHTS_DIR / "judge_v2.safetensors"


@dataclass(frozen=True)
class JudgeConfig:
    """Architecture of the judge (saved in the weights file's metadata)."""

    n_features: int = N_FEATURES
    frames: int = 15  # shots are resampled to this many frames (camera paths are smooth)
    width: int = 96
    layers: int = 2
    heads: int = 4
    mlp: int = 192
    dropout: float = 0.1
    embed_dim: int = 128
    text_dim: int = 384
    text_encoder: str = "minilm"

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> JudgeConfig:
        return cls(**json.loads(text))


def _torch():
    import torch

    return torch


# --------------------------------------------------------------------------- text


class _MiniLM:
    """The caption side's frozen sentence encoder (evaluate/text_features.py)."""

    @staticmethod
    def encode(texts: Sequence[str]) -> np.ndarray:
        from lenscraft.evaluate.text_features import sentence_embeddings

        return sentence_embeddings(texts)


_MINILM = _MiniLM()


# --------------------------------------------------------------------------- network


def _build_net(cfg: JudgeConfig):
    torch = _torch()
    nn = torch.nn

    class TrajectoryEncoder(nn.Module):
        def __init__(self):
            super().__init__()
            self.register_buffer("feat_mean", torch.zeros(cfg.n_features))
            self.register_buffer("feat_std", torch.ones(cfg.n_features))
            self.inp = nn.Linear(cfg.n_features, cfg.width)
            self.pos = nn.Parameter(torch.randn(cfg.frames + 1, cfg.width) * 0.02)
            self.cls = nn.Parameter(torch.zeros(1, 1, cfg.width))
            layer = nn.TransformerEncoderLayer(
                cfg.width, cfg.heads, cfg.mlp, cfg.dropout, activation="gelu",
                batch_first=True, norm_first=True,
            )
            self.blocks = nn.TransformerEncoder(layer, cfg.layers, enable_nested_tensor=False)
            self.norm = nn.LayerNorm(cfg.width)
            self.out = nn.Linear(cfg.width, cfg.embed_dim)

        def forward(self, x):  # x (B, T, F) raw features
            x = (x - self.feat_mean) / self.feat_std
            h = self.inp(x)  # (B, T, W)
            h = torch.cat([self.cls.expand(len(h), -1, -1), h], dim=1) + self.pos
            h = self.blocks(h)
            return nn.functional.normalize(self.out(self.norm(h[:, 0])), dim=-1)

    class TextHead(nn.Module):
        def __init__(self):
            super().__init__()
            self.net = nn.Sequential(
                nn.Linear(cfg.text_dim, 2 * cfg.width), nn.GELU(), nn.Dropout(cfg.dropout),
                nn.Linear(2 * cfg.width, cfg.embed_dim),
            )

        def forward(self, e):  # e (B, text_dim)
            return nn.functional.normalize(self.net(e), dim=-1)

    class JudgeNet(nn.Module):
        def __init__(self):
            super().__init__()
            self.trajectory = TrajectoryEncoder()
            self.text = TextHead()
            self.logit_scale = nn.Parameter(torch.tensor(math.log(1 / 0.07)))

    return JudgeNet()


def info_nce(z_traj, z_text, logit_scale, same_shot=None):
    """Symmetric InfoNCE on L2-normalized (B, E) embeddings; ``same_shot`` (B, B) bool marks
    off-diagonal pairs that describe the same shot (masked out as false negatives)."""
    torch = _torch()
    logits = logit_scale.exp().clamp(max=100) * z_traj @ z_text.T  # (B, B)
    if same_shot is not None:
        eye = torch.eye(len(logits), dtype=torch.bool, device=logits.device)
        logits = logits.masked_fill(same_shot & ~eye, float("-inf"))
    target = torch.arange(len(logits), device=logits.device)
    f = torch.nn.functional.cross_entropy
    return 0.5 * (f(logits, target) + f(logits.T, target))


# --------------------------------------------------------------------------- the judge


class Judge:
    """A trained judge. ``embed_shots`` / ``embed_texts`` give (N, embed_dim) unit vectors."""

    def __init__(self, net, cfg: JudgeConfig, meta: dict | None = None):
        self.net = net.eval()
        self.cfg = cfg
        self.meta = dict(meta or {})

    @property
    def embed_dim(self) -> int:
        return self.cfg.embed_dim

    def features(self, shots: ShotArrays) -> np.ndarray:
        """(B, frames, F) canonical features resampled to the judge's frame count."""
        return resample_frames(canonical_features(shots), self.cfg.frames).astype(np.float32)

    def embed_features(self, feats: np.ndarray, batch_size: int = 512) -> np.ndarray:
        torch = _torch()
        feats = np.asarray(feats, np.float32)
        if feats.ndim != 3 or feats.shape[-1] != self.cfg.n_features:
            raise InputError(f"features: expected (B, T, {self.cfg.n_features}), got {feats.shape}")
        feats = resample_frames(feats, self.cfg.frames).astype(np.float32)
        out = []
        with torch.no_grad():
            for i in range(0, len(feats), batch_size):
                out.append(self.net.trajectory(torch.from_numpy(feats[i:i + batch_size])).numpy())
        return np.concatenate(out) if out else np.zeros((0, self.embed_dim), np.float32)

    def embed_shots(self, shots: ShotArrays) -> np.ndarray:
        """(B, E) trajectory embeddings of a batch of shots."""
        return self.embed_features(self.features(shots))

    def embed_trajectories(self, trajectories: Sequence) -> np.ndarray:
        """(N, E) embeddings of ``Trajectory`` objects (each with a subject)."""
        return self.embed_shots(ShotArrays.from_trajectories(trajectories, self.cfg.frames))

    def embed_texts(self, texts: Sequence[str]) -> np.ndarray:
        """(N, E) text embeddings of captions or prompts."""
        torch = _torch()
        e = _MINILM.encode(texts)
        with torch.no_grad():
            return self.net.text(torch.from_numpy(e)).numpy()

    def save(self, path: str | Path) -> Path:
        """Write weights + config (safetensors metadata), atomically."""

        from safetensors.torch import save

        from lenscraft.trajectory import write_text_atomic

        state = {k: v.detach().contiguous().cpu() for k, v in self.net.state_dict().items()}
        meta = {"config": self.cfg.to_json(), "meta": json.dumps(self.meta, sort_keys=True)}
        return write_text_atomic(path, save(state, metadata=meta))

    @classmethod
    def load(cls, path: str | Path = DEFAULT_WEIGHTS) -> Judge:
        from safetensors import safe_open
        from safetensors.torch import load_file

        path = Path(path)
        if not path.is_file():
            raise InputError(
                f"judge weights: no file {str(path)!r}; run `lenscraft evaluate judge train` to make them"
            )
        with safe_open(str(path), framework="pt") as f:
            md = f.metadata() or {}
        cfg = JudgeConfig.from_json(md["config"])
        net = _build_net(cfg)
        net.load_state_dict(load_file(str(path)))
        return cls(net, cfg, json.loads(md.get("meta", "{}")))


def load_judge(path: str | Path | None = None) -> Judge:
    """The shipped judge (or the one at ``path``)."""
    return Judge.load(DEFAULT_WEIGHTS if path is None else path)


# --------------------------------------------------------------------------- data


@dataclass
class JudgeData:
    """Training pairs: features (N, T, F) float32, captions, shot_keys (one string per
    distinct shot: pairs with equal keys are not negatives of each other)."""

    features: np.ndarray
    captions: list[str]
    shot_keys: list[str]

    def __len__(self) -> int:
        return len(self.captions)

    def subset(self, idx) -> JudgeData:
        idx = np.asarray(idx)
        return JudgeData(self.features[idx], [self.captions[i] for i in idx], [self.shot_keys[i] for i in idx])


def shots_from_codes(codes: dict[str, np.ndarray]) -> list:
    """Per-sample ``Shot`` objects from (B,) vocabulary-index arrays keyed by dotted field
    name (-1 = unspecified), the simulator's and dataset's code layout."""
    from lenscraft.language import vocabulary as V
    from lenscraft.language.schema import Shot

    keys = list(V.FIELD_KEYS)
    n = len(np.asarray(codes[keys[0]]))
    shots = []
    for i in range(n):
        values = {}
        for (section, fld), key in zip(V.HIGH_LEVEL_FIELDS, keys):
            c = int(np.asarray(codes[key])[i]) if key in codes else -1
            values[key] = V.field_values(section, fld)[c] if c >= 0 else None
        shots.append(Shot.from_fields(values))
    return shots


@dataclass
class ShotPairs:
    """Shots with their captions: ``shots`` (B samples), ``captions`` (B,), ``shot_keys``
    (B,) one string per distinct asked shot."""

    shots: ShotArrays
    captions: list[str]
    shot_keys: list[str]
    codes: dict | None = None  # asked high-level codes, dotted field -> (B,) int, -1 unset
    moving: np.ndarray | None = None  # (B,) bool
    extra: dict = field(default_factory=dict)  # other (B, ...) columns: class_index, motion_index

    def __len__(self) -> int:
        return len(self.captions)

    def subset(self, idx) -> ShotPairs:
        idx = np.atleast_1d(np.arange(len(self))[idx])
        return ShotPairs(self.shots[idx], [self.captions[i] for i in idx], [self.shot_keys[i] for i in idx],
                         None if self.codes is None else {k: np.asarray(v)[idx] for k, v in self.codes.items()},
                         None if self.moving is None else np.asarray(self.moving)[idx],
                         {k: np.asarray(v)[idx] for k, v in self.extra.items()})


def simulate_pairs(samples: int, seed: int, frames: int = 30, fps: float = 30.0, batch: int = 2048,
                   progress: Callable[[int], None] | None = None) -> ShotPairs:
    """Shots made directly through the simulator (interface S), their descriptions drawn by
    the dataset's own sampler (``dataset.sampling.sample_shots``) with the judge's seed: the
    same distribution as the data the judge will score, never the same draws. The caption
    names the fields that were asked for, with the values the simulator really filmed
    (``resolved_codes``), so it reads like a partial prompt and is true.

    The sampler films an unstated initial field or speed with a uniform value ("not said" =
    "any value"). The first judge (2026-12-14) drew its own descriptions here and compiled unstated fields to
    the compiler's defaults, so the judge learnt "not said = default": re-simulations that
    fill defaults then outscored the test split's own trajectories by 6 points of alignment,
    18 when the shot size was left out (docs/evaluation.md "Judge data")."""
    try:
        from lenscraft.dataset.sampling import sample_shots
        from lenscraft.simulate import simulate
        from lenscraft.subject import sample_subjects
    except ImportError as err:
        raise MissingDependencyError(
            "training data needs the dataset sampler and the simulator (lenscraft.dataset, "
            "lenscraft.simulate, lenscraft.subject.sample_subjects)"
        ) from err
    from lenscraft.language.captions import captions_for

    rng = np.random.default_rng(seed)
    parts, caps, keys, asked, movers, extras = [], [], [], [], [], []
    while len(caps) < samples:
        draw = sample_shots(batch, rng)
        compiled, codes = draw.compiled, draw.codes
        subjects = sample_subjects(draw.class_index, draw.motion_index, frames, fps, rng)
        cam = simulate(compiled.instruction, subjects, frames, fps, rng)
        shots = ShotArrays(cam.position, cam.rotation, cam.focal_length_mm, subjects.center,
                           subjects.size, subjects.yaw, subjects.abox_offset, subjects.abox_size,
                           fps, cam.sensor_mm, check=False)
        ok = np.asarray(compiled.valid, bool)
        ok &= np.isfinite(shots.position).all(axis=(1, 2)) & np.isfinite(shots.rotation).all(axis=(1, 2))
        idx = np.flatnonzero(ok)
        if not len(idx):
            continue
        shots = shots[idx]
        resolved = {k: np.where(np.asarray(codes[k])[idx] >= 0, np.asarray(v)[idx], -1)
                    for k, v in compiled.resolved_codes.items() if k in codes}
        parts.append(shots)
        asked.append({k: np.asarray(codes[k])[idx] for k in codes})
        extras.append({"class_index": np.asarray(draw.class_index)[idx],
                       "motion_index": np.asarray(draw.motion_index)[idx]})
        movers.append(np.asarray(draw.moving, bool)[idx])
        for shot in shots_from_codes(resolved):
            caps.append(captions_for(shot, rng))
            keys.append(json.dumps(shot.to_dict(), sort_keys=True))
        if progress is not None:
            progress(min(len(caps), samples))
    codes_all = {k: np.concatenate([a[k] for a in asked])[:samples] for k in asked[0]}
    return ShotPairs(ShotArrays.concat(parts)[:samples], caps[:samples], keys[:samples], codes_all,
                     np.concatenate(movers)[:samples],
                     {k: np.concatenate([e[k] for e in extras])[:samples] for k in extras[0]})


def simulate_judge_data(samples: int, seed: int = JUDGE_SEED, frames: int = 30, fps: float = 30.0,
                        batch: int = 2048, progress: Callable[[int], None] | None = None) -> JudgeData:
    """The judge's training pairs, simulated with its own seed (:func:`simulate_pairs`)."""
    pairs = simulate_pairs(samples, seed, frames, fps, batch, progress)
    return JudgeData(canonical_features(pairs.shots), pairs.captions, pairs.shot_keys)


def dataset_pairs(data_dir: str | Path, split: str = "train", limit: int | None = None) -> ShotPairs:
    """Shots, captions, asked codes and the moving flag of a dataset split (interface D)."""
    from lenscraft.dataset import open_dataset, read_rows  # interface (D)
    from lenscraft.language import vocabulary as V

    info = open_dataset(Path(data_dir))
    rows = read_rows(Path(data_dir), split, captions=True)
    n = len(rows["caption"])
    if n == 0:
        raise InputError(f"--data: split {split!r} of {str(data_dir)!r} has no rows")
    pick = slice(None) if limit is None else slice(0, int(limit))
    shots = shot_arrays_from_rows(rows, fps=info.fps, sensor_mm=getattr(info, "sensor_mm", None))[pick]
    n = shots.batch_size
    names = [V.field_key(sec, f) for sec, f in V.HIGH_LEVEL_FIELDS]
    codes = {k: np.asarray(rows[k])[:n].astype(int) for k in names if k in rows}
    caps = [str(c) for c in np.asarray(rows["caption"])[:n]]
    keys = asked_shot_keys(rows, n) or caps
    moving = np.asarray(rows["moving"], bool)[:n] if "moving" in rows else None
    extra = {name: np.asarray(rows[col])[:n].astype(int)
             for name, col in (("class_index", "subject.class"), ("motion_index", "subject.motion")) if col in rows}
    return ShotPairs(shots, caps, keys, codes or None, moving, extra)


def dataset_judge_data(data_dir: str | Path, split: str = "train", limit: int | None = None) -> JudgeData:
    """Judge pairs from a dataset directory that was generated with a seed of its own for
    the judge (never the generators' training set)."""
    pairs = dataset_pairs(data_dir, split, limit)
    return JudgeData(canonical_features(pairs.shots), pairs.captions, pairs.shot_keys)


def asked_shot_keys(rows: dict, n: int) -> list[str] | None:
    """One string per row naming the asked high-level fields (the dataset's
    ``initial.camera_angle`` ... columns), or None when the rows lack them."""
    from lenscraft.language import vocabulary as V

    names = list(V.FIELD_KEYS)
    if not all(k in rows for k in names):
        return None
    cols = [np.asarray(rows[k], dtype=object)[:n] for k in names]
    return ["|".join("" if v is None else str(v) for v in vals) for vals in zip(*cols)]


def shot_arrays_from_rows(rows: dict, fps: float = 30.0, sensor_mm=None) -> ShotArrays:
    """``ShotArrays`` from ``lenscraft.dataset.read_rows`` columns. Column names are the
    dataset's; both ``camera.position`` and ``position`` spellings are accepted."""

    def col(*names):
        for n in names:
            if n in rows:
                return np.asarray(rows[n])
        raise InputError(f"dataset rows: none of the columns {names} present (have {sorted(rows)[:20]})")

    return ShotArrays(
        col("camera.position", "camera_position", "position"),
        col("camera.rotation", "camera_rotation", "rotation"),
        col("camera.focal_length_mm", "focal_length_mm", "focal_mm"),
        col("subject.center", "subject_center"),
        col("subject.size", "subject_size"),
        col("subject.yaw", "subject_yaw"),
        col("subject.abox_offset", "abox_offset"),
        col("subject.abox_size", "abox_size"),
        float(fps),
        None if sensor_mm is None else np.asarray(sensor_mm, float),
    )


# --------------------------------------------------------------------------- training


@dataclass
class JudgeTrainResult:
    path: Path | None
    steps: int
    train_samples: int
    heldout_samples: int
    final_loss: float
    retrieval: dict = field(default_factory=dict)
    seconds: float = 0.0

    def summary(self) -> dict:
        d = asdict(self)
        d["path"] = None if self.path is None else str(self.path)
        return d


def fit_judge(data: JudgeData, cfg: JudgeConfig = JudgeConfig(), steps: int = 3000, batch: int = 256,
              lr: float = 3e-4, seed: int = 0, progress: Callable[[int, float], None] | None = None):
    """Train a judge on ``data``; returns (Judge, final_loss)."""
    torch = _torch()
    if len(data) < 2:
        raise InputError(f"judge training: need at least 2 samples, got {len(data)}")
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    net = _build_net(cfg)
    feats = resample_frames(data.features, cfg.frames).astype(np.float32)
    flat = feats.reshape(-1, feats.shape[-1])
    net.trajectory.feat_mean.copy_(torch.from_numpy(flat.mean(0)))
    net.trajectory.feat_std.copy_(torch.from_numpy(np.maximum(flat.std(0), 1e-3)))
    text = _MINILM.encode(data.captions)
    _, key_id = np.unique(np.asarray(data.shot_keys), return_inverse=True)
    x_all, e_all, k_all = torch.from_numpy(feats), torch.from_numpy(text), torch.from_numpy(key_id)
    opt = torch.optim.AdamW(net.parameters(), lr=lr, weight_decay=0.01)
    warm = max(1, steps // 20)
    sched = torch.optim.lr_scheduler.LambdaLR(  # linear warm-up, then cosine decay to 0
        opt, lambda i: min(1.0, (i + 1) / warm) * 0.5 * (1 + math.cos(math.pi * min(i, steps) / max(steps, 1))))
    net.train()
    loss_ema = float("nan")
    batch = min(batch, len(data))
    for step in range(steps):
        idx = torch.from_numpy(rng.choice(len(data), batch, replace=False))
        k = k_all[idx]
        loss = info_nce(net.trajectory(x_all[idx]), net.text(e_all[idx]), net.logit_scale,
                        k[:, None] == k[None, :])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
        opt.step()
        sched.step()
        loss_ema = loss.item() if math.isnan(loss_ema) else 0.95 * loss_ema + 0.05 * loss.item()
        if progress is not None:
            progress(step + 1, loss_ema)
    return Judge(net, cfg), loss_ema


def judge_retrieval(judge: Judge, data: JudgeData, pool: int = 32, n_pools: int = 50, seed: int = 0) -> dict:
    """Held-out retrieval of the judge (TMR-style protocol): pools of ``pool`` samples with
    distinct shots; R@1 / R@5 for trajectory->text and text->trajectory, averaged over pools;
    and R@1/R@5/R@10 of trajectory->text over every distinct held-out shot."""
    from lenscraft.evaluate.metrics import recall_at_k

    rng = np.random.default_rng(seed)
    z_traj = judge.embed_features(data.features)
    z_text = judge.embed_texts(data.captions)
    keys = np.asarray(data.shot_keys)
    _, first = np.unique(keys, return_index=True)
    out: dict = {}
    if len(first) >= pool:
        r = {"t2m_R@1": [], "t2m_R@5": [], "m2t_R@1": [], "m2t_R@5": []}
        for _ in range(n_pools):
            sel = rng.choice(first, pool, replace=False)
            s = z_traj[sel] @ z_text[sel].T  # (pool, pool): rows trajectories
            m2t, t2m = recall_at_k(s, (1, 5)), recall_at_k(s.T, (1, 5))
            for kk in (1, 5):
                r[f"m2t_R@{kk}"].append(m2t[kk])
                r[f"t2m_R@{kk}"].append(t2m[kk])
        out[f"pool{pool}"] = {k: float(np.mean(v)) for k, v in r.items()}
    # all distinct shots: each held-out trajectory against one caption per distinct shot
    uniq, inv = np.unique(keys, return_inverse=True)
    s_all = z_traj @ z_text[first].T  # (N, U); column order = uniq order
    true = s_all[np.arange(len(keys)), inv]
    rank = (s_all > true[:, None]).sum(axis=1)
    out[f"all{len(uniq)}"] = {f"m2t_R@{kk}": float(np.mean(rank < kk)) for kk in (1, 5, 10)}
    return out


def _check_judge_seed(data_dir) -> None:
    """Warn when a judge is about to train on a dataset made with the generators' default
    seed (0): the judge must not share the generators' training data."""
    import warnings

    from lenscraft.dataset import open_dataset

    seed = open_dataset(Path(data_dir), verify=False).manifest.get("settings", {}).get("seed")
    if seed == 0:
        warnings.warn(f"--data {data_dir}: made with seed 0, the generators' default; train the judge on a "
                      f"dataset of its own (e.g. `lenscraft dataset generate --seed {JUDGE_SEED}`)",
                      stacklevel=2)


def train_judge(out: str | Path | None = DEFAULT_WEIGHTS, data_dir: str | Path | None = None,
                samples: int = 20000, steps: int = 1500, seed: int = JUDGE_SEED, heldout: float = 0.1,
                cfg: JudgeConfig = JudgeConfig(), batch: int = 128, lr: float = 1e-3,
                progress: bool = False) -> JudgeTrainResult:
    """Build the judge's data (a dataset dir, or the simulator with ``seed``), train, report
    held-out retrieval, and write the weights to ``out`` (None: don't write)."""
    import time

    from tqdm import tqdm

    t0 = time.perf_counter()
    if data_dir is not None:
        _check_judge_seed(data_dir)
        data = dataset_judge_data(data_dir, "train", limit=samples)
    else:
        bar = tqdm(total=samples, desc="simulate judge data", disable=not progress)
        last = [0]

        def tick(n):
            bar.update(n - last[0])
            last[0] = n

        data = simulate_judge_data(samples, seed, 30, progress=tick)
        bar.close()
    # held-out split by shot, so that no held-out shot was seen in training
    keys = np.asarray(data.shot_keys)
    uniq = np.unique(keys)
    rng = np.random.default_rng(seed + 1)
    held = set(rng.choice(uniq, max(1, int(len(uniq) * heldout)), replace=False).tolist())
    is_held = np.array([k in held for k in keys])
    train, test = data.subset(np.flatnonzero(~is_held)), data.subset(np.flatnonzero(is_held))
    bar = tqdm(total=steps, desc="train judge", disable=not progress)

    def step_tick(step, loss):
        bar.update(1)
        bar.set_postfix(loss=f"{loss:.3f}")

    judge, loss = fit_judge(train, cfg, steps=steps, batch=batch, lr=lr, seed=seed, progress=step_tick)
    bar.close()
    retrieval = judge_retrieval(judge, test) if len(test) > 1 else {}
    judge.meta = {"seed": seed, "samples": len(data), "train": len(train), "heldout": len(test),
                  "steps": steps, "batch": batch, "lr": lr, "final_loss": float(loss), "retrieval": retrieval,
                  "data": "simulator" if data_dir is None else str(data_dir)}
    path = judge.save(out) if out is not None else None
    return JudgeTrainResult(path, steps, len(train), len(test), float(loss), retrieval,
                            time.perf_counter() - t0)
