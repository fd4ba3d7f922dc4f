"""``lenscraft evaluate report``: every available engine on the same test split, judged by
the independent judge, written as ``report.md`` (+ ``report.json`` and figures).

Tables (paper §4 and appendix): main comparison on the static and dynamic subsets (FD,
P, R, D, C against the test split's own trajectories, alignment, geometric adherence,
jerk against the reference); multimodal inputs of the LensCraft model; ablation (one
checkpoint per variant in ``--ablation DIR``); speed at batch 128. Figures: t-SNE of
prompt vs generated-trajectory embeddings per conditioning; a grid of top-down plans of the
engines on the same prompts; the engines on real E.T. and DataDoP shots.

An engine that cannot run (not built, no weights) is listed as missing with the reason;
nothing is filled in for it.
"""

from __future__ import annotations

import json
import textwrap
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError, LensCraftError
from lenscraft.evaluate.features import ShotArrays
from lenscraft.evaluate.judge import ShotPairs, dataset_pairs, load_judge
from lenscraft.evaluate.metrics import alignment_score, distribution_metrics
from lenscraft.language import vocabulary as V

ENGINES = ("simulator", "model", "et", "ccd")
MODES = ("prompt", "keyframes", "source", "prompt+keyframes", "prompt+source")
FIELD_KEYS = V.FIELD_KEYS


class EngineMissing(LensCraftError):
    """An engine that cannot run here; the message says why."""


# --------------------------------------------------------------------------- runners


def _save_png(fig, path) -> None:
    """A figure as PNG through a temporary name (a killed report leaves no half image)."""
    import io

    from lenscraft.files import write_text_atomic

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    write_text_atomic(path, buf.getvalue())


def _with_camera(pairs: ShotPairs, position, rotation, focal) -> ShotArrays:
    s = pairs.shots
    return ShotArrays(position, rotation, focal, s.subject_center, s.subject_size, s.subject_yaw,
                      s.abox_offset, s.abox_size, s.fps, s.sensor_mm)


def run_simulator(pairs: ShotPairs, seed: int) -> ShotArrays:
    """Re-film the asked descriptions with the simulator and a fresh seed: what an ideal
    generator that samples the open fields anew would score. Unstated initial fields and
    speed get a uniform value, as the dataset sampler films them
    (``dataset.sampling.fill_open_fields``); compiling them as -1 would pin them to the
    compiler's defaults instead."""
    try:
        from lenscraft.dataset.sampling import fill_open_fields
        from lenscraft.simulate import compile_codes, simulate
        from lenscraft.subject import SubjectBatch
    except ImportError as err:
        raise EngineMissing(f"simulator not importable ({err})") from None
    s = pairs.shots
    rng = np.random.default_rng(seed + 1)
    moving = np.asarray(pairs.moving if pairs.moving is not None else np.zeros(len(pairs), bool))
    compiled = compile_codes(fill_open_fields(pairs.codes, rng), moving, rng)
    subj = SubjectBatch(s.subject_center, s.subject_size, s.subject_yaw, s.abox_offset, s.abox_size,
                        pairs.extra.get("class_index", np.zeros(len(pairs), int)),
                        pairs.extra.get("motion_index", np.zeros(len(pairs), int)))
    cam = simulate(compiled.instruction, subj, s.n_frames, s.fps, rng)
    ok = np.asarray(compiled.valid, bool)
    pos, rot, foc = (np.array(cam.position), np.array(cam.rotation), np.array(cam.focal_length_mm))
    # rows the compiler rejects with this seed keep the reference camera (counted in the notes)
    pos[~ok], rot[~ok], foc[~ok] = s.position[~ok], s.rotation[~ok], s.focal_length_mm[~ok]
    return _with_camera(pairs, pos, rot, foc)


def _model_asked(model, codes: dict, n: int) -> np.ndarray:
    """(B, 10) asked codes in the checkpoint's own value order."""
    asked = np.full((n, len(FIELD_KEYS)), -1, np.int64)
    for i, ((section, fld), key) in enumerate(zip(V.HIGH_LEVEL_FIELDS, FIELD_KEYS)):
        values = V.field_values(section, fld)
        mine = list(model.phrases.values[i])
        c = np.asarray(codes.get(key, np.full(n, -1)), int)
        asked[:, i] = [mine.index(values[x]) if x >= 0 and values[x] in mine else -1 for x in c]
    return asked


def keyframe_plan(n: int, t: int, seed: int) -> np.ndarray:
    """(B, T) bool: 1 to 10 random keyframes per shot (the paper's keyframe protocol)."""
    rng = np.random.default_rng(seed + 17)
    vis = np.zeros((n, t), bool)
    for b in range(n):
        vis[b, rng.choice(t, int(rng.integers(1, min(10, t) + 1)), replace=False)] = True
    return vis


def run_model(pairs: ShotPairs, seed: int, mode: str = "prompt", weights=None) -> ShotArrays:
    try:
        from lenscraft.model.pipeline import load_model, sample
    except ImportError as err:
        raise EngineMissing(f"LensCraft model pipeline not importable ({err})") from None
    try:
        model = load_model(weights)
    except (LensCraftError, OSError) as err:
        raise EngineMissing(f"LensCraft weights not loadable: {err}") from None
    s, n = pairs.shots, len(pairs)
    asked = _model_asked(model, pairs.codes or {}, n)
    if "prompt" not in mode:
        asked[:] = -1
    camera = visible = None
    if "keyframes" in mode or "source" in mode:
        camera = {"position": s.position, "rotation": s.rotation, "focal_length_mm": s.focal_length_mm}
        visible = np.ones((n, s.n_frames), bool) if "source" in mode else keyframe_plan(n, s.n_frames, seed)
    subject = {"center": s.subject_center, "yaw": s.subject_yaw, "size": s.subject_size,
               "abox_offset": s.abox_offset, "abox_size": s.abox_size}
    out = sample(model, asked, subject, camera, visible)
    pos, rot, foc = out["position"], out["rotation"], out["focal_length_mm"]
    if "keyframes" in mode:  # as the engine does: bend each track through its keyframes
        from lenscraft.model.keyframes import parse_keyframes, project

        for b in range(n):
            kfs = parse_keyframes([{"frame": int(f), "position": s.position[b, f].tolist(),
                                    "rotation": s.rotation[b, f].tolist()} for f in np.flatnonzero(visible[b])],
                                  s.n_frames)
            pos[b], rot[b], foc[b] = project(pos[b], rot[b], foc[b], kfs)
    return _with_camera(pairs, pos, rot, foc)


def run_baseline(kind: str, pairs: ShotPairs, seed: int, texts: Sequence[str] | None = None,
                 batch: int = 128, steps: int | None = None) -> ShotArrays:
    from lenscraft.evaluate.baselines import load_baseline

    try:
        model = load_baseline(kind)
    except InputError as err:
        raise EngineMissing(str(err)) from None
    texts = list(pairs.captions if texts is None else texts)
    kw = {} if steps is None else {"steps": int(steps)}
    outs = [model.generate(pairs.shots[i:i + batch], texts[i:i + batch], seed=seed + i, **kw)
            for i in range(0, len(pairs), batch)]
    return _with_camera(pairs, *(np.concatenate([o[k] for o in outs]) for k in range(3)))


def parse_model_variants(specs: Sequence[str] | dict | None) -> dict[str, Path]:
    """``["LABEL=PATH", ...]`` (or a {label: path} dict) -> {label: Path}: extra LensCraft
    checkpoints reported beside the main one as engines ``model@LABEL``."""
    if not specs:
        return {}
    items = specs.items() if isinstance(specs, dict) else []
    if not isinstance(specs, dict):
        for spec in specs:
            label, sep, path = str(spec).partition("=")
            if not sep or not label.strip() or not path.strip():
                raise InputError(f"--model-variant: expected LABEL=PATH, got {spec!r}")
            items.append((label.strip(), path.strip()))
    out: dict[str, Path] = {}
    for label, path in items:
        if "," in label or "@" in label or label in out:
            raise InputError(f"--model-variant: label {label!r} is repeated or has ',' or '@'")
        out[label] = Path(path)
    return out


def run_engine(name: str, pairs: ShotPairs, seed: int, mode: str = "prompt", model_weights=None,
               ccd_sample_steps: int | None = None, model_variants: dict | None = None) -> ShotArrays:
    if name == "simulator":
        return run_simulator(pairs, seed)
    if name == "model":
        return run_model(pairs, seed, mode, model_weights)
    if name.startswith("model@") and name[6:] in (model_variants or {}):
        return run_model(pairs, seed, mode, model_variants[name[6:]])
    if name in ("et", "ccd"):
        return run_baseline(name, pairs, seed, steps=ccd_sample_steps if name == "ccd" else None)
    raise InputError(f"--engines: unknown engine {name!r}; allowed: {', '.join(ENGINES)}")


# --------------------------------------------------------------------------- scoring


@dataclass
class Scored:
    engine: str
    subset: str
    n: int
    metrics: dict = field(default_factory=dict)
    adherence: dict = field(default_factory=dict)
    seconds: float = 0.0
    embeddings: np.ndarray | None = None
    shots: ShotArrays | None = None


def score(judge, real_emb, text_emb, fake: ShotArrays, pairs: ShotPairs, k: int = 3) -> tuple[dict, dict, np.ndarray]:
    from lenscraft.evaluate.adherence import adherence

    emb = judge.embed_shots(fake)
    m = distribution_metrics(real_emb, emb, k)
    m["alignment"] = alignment_score(emb, text_emb)
    try:
        adh = adherence(fake, pairs.codes or {}, reference=pairs.shots)
    except ImportError as err:
        adh = {"missing": f"inspector not importable ({err})"}
    return m, adh, emb


# --------------------------------------------------------------------------- markdown


def _fmt(x, digits=3):
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{digits}f}"


def _main_table(rows: list[Scored], missing: dict[str, str], subset: str) -> str:
    head = ("| engine | n | FD ↓ | P ↑ | R ↑ | D ↑ | C ↑ | alignment ↑ | adherence ↑ | jerk / ref | speed / ref |"
            " keyframe error (sizes, deg) |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rows:
        if r.subset != subset:
            continue
        m, a = r.metrics, r.adherence
        ratio = a.get("motion_ratio", {})
        lines.append(f"| {r.engine} | {r.n} | {_fmt(m.get('fd'), 2)} | {_fmt(m.get('precision'))} | "
                     f"{_fmt(m.get('recall'))} | {_fmt(m.get('density'))} | {_fmt(m.get('coverage'))} | "
                     f"{_fmt(m.get('alignment'), 2)} | {_fmt(a.get('mean'))} | {_fmt(ratio.get('jerk'), 2)} | "
                     f"{_fmt(ratio.get('speed'), 2)} | {_kf(a)} |")
    for name, why in missing.items():
        lines.append(f"| {name} | missing: {why} | | | | | | | | | | |")
    return "\n".join(lines)


def _kf(adh: dict) -> str:
    kf = adh.get("keyframes")
    return "" if not kf else f"{_fmt(kf['position'], 3)}, {_fmt(kf['rotation_deg'], 1)}"


def _field_table(rows: list[Scored], subset: str) -> str:
    keys = [k for k in FIELD_KEYS]
    lines = ["| engine | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
    for r in rows:
        if r.subset == subset and "fields" in r.adherence:
            lines.append(f"| {r.engine} | " + " | ".join(_fmt(r.adherence["fields"].get(k), 2) for k in keys) + " |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- figures


def plot_plans(path: Path, panels: list[tuple[str, list[tuple[str, ShotArrays]]]], max_chars: int = 60) -> Path:
    """Top-down (x, z) plans: one row per prompt, one column per engine. ``panels`` is
    [(prompt, [(engine, one-shot ShotArrays), ...]), ...]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lenscraft.geometry.rotations import camera_axes

    n_rows = len(panels)
    n_cols = max(len(p[1]) for p in panels)
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(2.6 * n_cols, 2.6 * n_rows + 0.4), squeeze=False)
    for i, (prompt, cols) in enumerate(panels):
        # one frame per row, holding every column's cameras and the subject (a camera far off
        # is shown far off, not cut from the panel)
        ref = cols[0][1]
        pts = np.concatenate([ref.subject_center[0][:, [0, 2]]] + [c[1].position[0][:, [0, 2]] for c in cols])
        pts = pts[np.isfinite(pts).all(1)]
        half = 0.65 * max(np.ptp(pts, axis=0).max(), 2.0 * float(ref.subject_size[0].max()))
        mid = 0.5 * (pts.min(0) + pts.max(0))
        for j in range(n_cols):
            ax = axes[i, j]
            ax.set_xticks([])
            ax.set_yticks([])
            if j >= len(cols):
                ax.axis("off")
                continue
            name, s = cols[j]
            _draw_plan(ax, s, camera_axes)
            ax.set_xlim(mid[0] - half, mid[0] + half)
            ax.set_ylim(mid[1] + half, mid[1] - half)  # +Z down the page: the plan seen from above
            ax.set_aspect("equal")
            if i == 0:
                ax.set_title(name, fontsize=9)
        axes[i, 0].set_ylabel("\n".join(textwrap.wrap(prompt, 28)[:4]), fontsize=6)
    fig.suptitle("Top-down plans (x right, z down the page); subject grey, camera dots early→late, arrows = view",
                 fontsize=8)
    fig.tight_layout()
    _save_png(fig, path)
    plt.close(fig)
    return path


def _draw_plan(ax, s: ShotArrays, camera_axes) -> None:
    """One top-down panel: subject box at frame 0 (front edge marked), its path, camera path
    coloured by time, and view arrows at the start, middle and end."""
    c = s.subject_center[0]
    w, _, d = s.subject_size[0]
    yaw = s.subject_yaw[0, 0]
    right = np.array([np.cos(yaw), -np.sin(yaw)])  # subject +X in world (x, z)
    front = np.array([np.sin(yaw), np.cos(yaw)])  # subject +Z (its front) in world (x, z)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * 0.5
    box = c[0, [0, 2]] + corners[:, :1] * w * right + corners[:, 1:] * d * front
    ax.fill(box[:, 0], box[:, 1], color="0.8")
    ax.plot(box[2:4, 0], box[2:4, 1], color="0.3", lw=1.5)  # front edge
    ax.plot(c[:, 0], c[:, 2], color="0.5", lw=2)
    p = s.position[0]
    ax.scatter(p[:, 0], p[:, 2], c=np.linspace(0, 1, len(p)), cmap="viridis", s=6, zorder=3)
    _, _, fwd = camera_axes(s.rotation[0])
    span = max(np.ptp(np.r_[p[:, [0, 2]], c[:, [0, 2]]], axis=0).max(), float(s.subject_size[0].max()))
    for f in (0, len(p) // 2, len(p) - 1):
        ax.annotate("", xy=(p[f, 0] + 0.15 * span * fwd[f, 0], p[f, 2] + 0.15 * span * fwd[f, 2]),
                    xytext=(p[f, 0], p[f, 2]), arrowprops=dict(arrowstyle="->", color="C3", lw=1))


def plot_tsne(path: Path, groups: list[tuple[str, np.ndarray, np.ndarray]], seed: int = 0) -> Path:
    """One panel per conditioning: t-SNE of the judge's prompt embeddings and generated
    trajectory embeddings together. ``groups``: [(label, text_emb (N, E), traj_emb (N, E))]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from sklearn.manifold import TSNE

    fig, axes = plt.subplots(1, len(groups), figsize=(3.2 * len(groups), 3.2), squeeze=False)
    for ax, (label, te, tr) in zip(axes[0], groups):
        x = np.concatenate([te, tr])
        y = TSNE(n_components=2, perplexity=min(30.0, max(5.0, len(x) / 10)), init="pca",
                 random_state=seed).fit_transform(x)
        n = len(te)
        ax.scatter(y[:n, 0], y[:n, 1], s=5, label="prompt", alpha=0.7)
        ax.scatter(y[n:, 0], y[n:, 1], s=5, label="trajectory", alpha=0.7)
        ax.set_title(label, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    _save_png(fig, path)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- real data


def real_shots(thirdparty: Path, n_frames: int = 30) -> list[tuple[str, str, ShotArrays]]:
    """(name, caption, one-shot ShotArrays resampled to ``n_frames``) of the E.T. samples
    (character = a 1.7 m box, by the importer) and DataDoP samples (no subject in the data:
    a 1.7 m box is stood where the cameras' view rays pass closest)."""
    from lenscraft.formats import import_file
    from lenscraft.trajectory import SubjectTrack

    out = []
    et = thirdparty / "et"
    for traj in sorted((et / "traj").glob("*.txt")):
        cap = (et / "caption" / traj.name).read_text().strip()
        t = import_file(traj, char=str(et / "char" / (traj.stem + ".npy")))
        out.append((f"E.T. {traj.stem}", cap, ShotArrays.from_trajectories([t], n_frames)))
    dd = thirdparty / "datadop"
    for cam in sorted(dd.glob("*_transforms_cleaning.json")):
        cap_file = dd / cam.name.replace("_transforms_cleaning.json", "_caption.json")
        caps = json.loads(cap_file.read_text()) if cap_file.exists() else {}
        cap = caps.get("Movement") or caps.get("Concise Interaction") or next(iter(caps.values()), "")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t = import_file(cam)
        target = _closest_point_of_rays(t.position, t.rotation)
        h = 1.7
        center = np.array([target[0], h / 2, target[2]])
        t.subject = SubjectTrack(center=np.repeat(center[None], t.n_frames, 0), size=[0.5, h, 0.3],
                                 yaw=np.zeros(t.n_frames), class_name="human")
        out.append((f"DataDoP {cam.name.split('_transforms')[0]}", str(cap), ShotArrays.from_trajectories([t], n_frames)))
    return out


def _closest_point_of_rays(position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Least-squares point nearest every camera's view ray (position (T, 3), rotation (T, 4))."""
    from lenscraft.geometry.rotations import camera_axes

    _, _, fwd = camera_axes(rotation)
    a = np.zeros((3, 3))
    b = np.zeros(3)
    for p, d in zip(position, fwd):
        m = np.eye(3) - np.outer(d, d)
        a += m
        b += m @ p
    x = np.linalg.lstsq(a + 1e-6 * np.eye(3), b, rcond=None)[0]
    return x


def run_real(engines: Sequence[str], thirdparty: Path, seed: int, model_weights=None,
             ccd_sample_steps: int | None = None, model_variants: dict | None = None):
    """Each engine on each real shot: (panels for plot_plans, notes)."""
    panels, notes = [], []
    for name, cap, shots in real_shots(thirdparty):
        pairs = ShotPairs(shots, [cap], [cap])
        cols = [("real", shots)]
        for eng in engines:
            if eng == "simulator":
                continue
            try:
                if eng == "model" or eng.startswith("model@"):
                    from lenscraft.text.translator import translate

                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        shot = translate(cap, top_k=1)[0].shot
                    codes = {k: np.array([V.field_values(*k.split(".")).index(shot.get(*k.split(".")))
                                          if shot.get(*k.split(".")) else -1]) for k in FIELD_KEYS}
                    weights = model_weights if eng == "model" else (model_variants or {})[eng[6:]]
                    cols.append((eng, run_model(ShotPairs(shots, [cap], [cap], codes), seed, "prompt", weights)))
                else:
                    cols.append((eng, run_baseline(eng, pairs, seed,
                                                   steps=ccd_sample_steps if eng == "ccd" else None)))
            except (EngineMissing, ImportError, LensCraftError) as err:
                notes.append(f"{name}: {eng} missing ({str(err).splitlines()[0][:120]})")
        panels.append((f"{name}: {cap}", cols))
    return panels, notes


# --------------------------------------------------------------------------- the report


def build_report(data_dir, out_dir, samples: int = 512, engines: Sequence[str] = ENGINES, seed: int = 0,
                 progress: bool = False, judge_path=None, model_weights=None, ablation_dir=None,
                 speed: bool = True, speed_batch: int = 128, ccd_steps: int | None = None,
                 thirdparty=None, k: int = 3, speed_json=None, ccd_sample_steps: int | None = None,
                 model_variants=None) -> Path:
    """Write ``out_dir/report.md`` (+ report.json, plans.png, tsne.png, real.png); returns
    the report path. ``model_variants`` ({label: checkpoint} or ["LABEL=PATH"]) adds one
    engine ``model@LABEL`` per extra LensCraft checkpoint (prompt rows, plans, real data)."""
    from tqdm import tqdm

    from lenscraft.trajectory import write_text_atomic

    variants = parse_model_variants(model_variants)
    engines = list(engines) + [f"model@{label}" for label in variants if f"model@{label}" not in engines]
    for e in engines:
        if e not in ENGINES and not (e.startswith("model@") and e[6:] in variants):
            raise InputError(f"--engines: unknown engine {e!r}; allowed: {', '.join(ENGINES)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    bar = tqdm(total=6, desc="report", disable=not progress)
    judge = load_judge(judge_path)
    test = dataset_pairs(data_dir, "test")
    if test.codes is None:
        raise InputError(f"--data: {data_dir} has no high-level code columns")
    moving = test.moving if test.moving is not None else np.zeros(len(test), bool)
    rng = np.random.default_rng(seed)
    subsets = {}
    for name, mask in (("static", ~moving), ("dynamic", moving)):
        idx = np.flatnonzero(mask)
        if len(idx) > samples:
            idx = np.sort(rng.choice(idx, samples, replace=False))
        if len(idx) > k:
            subsets[name] = test.subset(idx)
    bar.update(1)

    rows: list[Scored] = []
    missing: dict[str, str] = {}
    real_emb, text_emb = {}, {}
    for sub, pairs in subsets.items():
        real_emb[sub] = judge.embed_shots(pairs.shots)
        text_emb[sub] = judge.embed_texts(pairs.captions)
        ref = Scored("reference (test split)", sub, len(pairs), embeddings=real_emb[sub], shots=pairs.shots)
        ref.metrics = {"alignment": alignment_score(real_emb[sub], text_emb[sub])}
        rows.append(ref)
        for eng in tqdm(engines, desc=f"engines ({sub})", disable=not progress, leave=False):
            if eng in missing:
                continue
            t0 = time.perf_counter()
            try:
                fake = run_engine(eng, pairs, seed, "prompt", model_weights, ccd_sample_steps, variants)
            except EngineMissing as err:
                missing[eng] = str(err).splitlines()[0]
                continue
            m, adh, emb = score(judge, real_emb[sub], text_emb[sub], fake, pairs, k)
            rows.append(Scored(eng, sub, len(pairs), m, adh, time.perf_counter() - t0, emb, fake))
    bar.update(1)

    # multimodal inputs (LensCraft model only)
    multimodal: list[Scored] = []
    if "model" in engines and "model" not in missing:
        for sub, pairs in subsets.items():
            for mode in tqdm(MODES, desc=f"multimodal ({sub})", disable=not progress, leave=False):
                fake = run_model(pairs, seed, mode, model_weights)
                m, adh, emb = score(judge, real_emb[sub], text_emb[sub], fake, pairs, k)
                if "keyframes" in mode:  # error at the keyframes the model was given
                    from lenscraft.evaluate.adherence import keyframe_error

                    vis = keyframe_plan(len(pairs), pairs.shots.n_frames, seed)
                    kfs = [[{"frame": int(f), "position": pairs.shots.position[b, f],
                             "rotation": pairs.shots.rotation[b, f]} for f in np.flatnonzero(vis[b])]
                           for b in range(len(pairs))]
                    adh["keyframes"] = keyframe_error(fake, kfs)
                multimodal.append(Scored(mode, sub, len(pairs), m, adh, 0.0, emb, fake))
    bar.update(1)

    # ablation: one checkpoint per variant
    ablation: list[Scored] = []
    ablation_note = "no --ablation directory given"
    if ablation_dir is not None:
        files = sorted(Path(ablation_dir).glob("*.safetensors"))
        ablation_note = f"{len(files)} checkpoint(s) in {ablation_dir}"
        for f in tqdm(files, desc="ablation", disable=not progress, leave=False):
            for sub, pairs in subsets.items():
                try:
                    fake = run_model(pairs, seed, "prompt", f)
                except EngineMissing as err:
                    ablation_note += f"; {f.stem}: {err}"
                    break
                m, adh, emb = score(judge, real_emb[sub], text_emb[sub], fake, pairs, k)
                ablation.append(Scored(f.stem, sub, len(pairs), m, adh))
    bar.update(1)

    # figures
    figures = {}
    first = next(iter(subsets.values()), None)
    if first is not None:
        picks = []
        for sub, pairs in subsets.items():
            picks += [(sub, i) for i in range(min(2, len(pairs)))]
        panels = []
        for sub, i in picks:
            pairs = subsets[sub]
            cols = [("reference", pairs.shots[[i]])]
            cols += [(r.engine, r.shots[[i]]) for r in rows if r.subset == sub and r.shots is not None
                     and not r.engine.startswith("reference")]
            panels.append((f"[{sub}] {pairs.captions[i]}", cols))
        figures["plans"] = plot_plans(out / "plans.png", panels).name
        groups = []
        source = multimodal if multimodal else [r for r in rows if not r.engine.startswith("reference")]
        for r in source:
            if r.subset == "static" and r.embeddings is not None:
                n = min(300, len(r.embeddings))
                groups.append((r.engine, text_emb["static"][:n], r.embeddings[:n]))
        if groups:
            try:
                figures["tsne"] = plot_tsne(out / "tsne.png", groups, seed).name
            except ImportError as err:
                figures["tsne_missing"] = f"scikit-learn not importable ({err})"
    real_notes = []
    if thirdparty is not None and Path(thirdparty).exists():
        panels, real_notes = run_real(engines, Path(thirdparty), seed, model_weights, ccd_sample_steps, variants)
        if panels:
            figures["real"] = plot_plans(out / "real.png", panels).name
    bar.update(1)

    speed_rows, speed_machine = [], None
    if speed_json is not None:  # a table measured earlier in one run (benchmarks/bench_engines.py --json)
        from lenscraft.evaluate.speed import SpeedRow

        saved = json.loads(Path(speed_json).read_text())
        speed_rows = [SpeedRow(**r) for r in saved["rows"]]
        speed_machine = saved.get("machine")
    elif speed:
        from lenscraft.evaluate.speed import speed_table

        speed_rows = speed_table(batch=speed_batch, ccd_steps=ccd_steps)
    bar.update(1)
    bar.close()

    if ccd_sample_steps is not None:
        real_notes = [f"ccd sampled with {ccd_sample_steps} strided DDPM steps of its 1000 (CPU budget)"] + real_notes
    md = _markdown(rows, missing, multimodal, ablation, ablation_note, speed_rows, figures, real_notes,
                   judge, data_dir, samples, seed, time.perf_counter() - t_start, speed_machine)
    path = write_text_atomic(out / "report.md", md)
    record = {"main": [_record(r) for r in rows], "missing": missing,
              "multimodal": [_record(r) for r in multimodal], "ablation": [_record(r) for r in ablation],
              "speed": [r.to_dict() for r in speed_rows], "figures": figures}
    write_text_atomic(out / "report.json", json.dumps(record, indent=1, default=float))
    return path


def _record(r: Scored) -> dict:
    return {"engine": r.engine, "subset": r.subset, "n": r.n, "metrics": r.metrics,
            "adherence": r.adherence, "seconds": r.seconds}


def _markdown(rows, missing, multimodal, ablation, ablation_note, speed_rows, figures, real_notes,
              judge, data_dir, samples, seed, seconds, speed_machine=None) -> str:
    import platform

    from lenscraft.evaluate.speed import speed_markdown

    subsets = sorted({r.subset for r in rows}, key=["static", "dynamic"].index)
    retr = judge.meta.get("retrieval", {})
    md = [
        "# LensCraft evaluation report", "",
        f"Data: `{data_dir}` (test split, up to {samples} shots per subset, seed {seed}). "
        f"Judge: the independent trajectory–text model (seed {judge.meta.get('seed', '?')}, "
        f"{judge.meta.get('train', '?')} training pairs; held-out retrieval {json.dumps(retr)}). "
        f"FD and P/R/D/C (k=3, real set first) compare each engine's shots with the test split's "
        f"own trajectories in the judge's embedding space; alignment = 100 × cosine of the shot "
        f"and its caption; adherence = share of asked fields the inspector reads back; "
        f"jerk / ref and speed / ref = the engine's mean camera jerk and speed over the test split's.",
        f"Machine: {platform.machine()}, {platform.system()}; report built in {seconds:.0f} s.", "",
    ]
    for sub in subsets:
        md += [f"## Main comparison — {sub}", "", _main_table(rows, missing, sub), "",
               f"Per-field adherence ({sub}):", "", _field_table(rows, sub), ""]
    md += ["## Multimodal inputs (LensCraft model)", ""]
    if multimodal:
        for sub in subsets:
            md += [f"### {sub}", "", _main_table(multimodal, {}, sub), ""]
    else:
        md += [f"Not run: {missing.get('model', 'model engine not requested')}.", ""]
    md += ["## Ablation", "", ablation_note + ".", ""]
    for sub in subsets:
        if any(r.subset == sub for r in ablation):
            md += [f"### {sub}", "", _main_table(ablation, {}, sub), ""]
    md += ["## Speed", ""]
    md += ([speed_markdown(speed_rows, speed_machine or f"{platform.machine()} CPU"), ""] if speed_rows
           else ["Not measured (--no-speed).", ""])
    md += ["## Figures", ""]
    for key, name in figures.items():
        md += [f"![{key}]({name})" if not key.endswith("_missing") else f"{key}: {name}", ""]
    if real_notes:
        md += ["Notes:", ""] + [f"- {n}" for n in real_notes] + [""]
    if missing:
        md += ["## Missing engines", ""] + [f"- **{k}**: {v}" for k, v in missing.items()] + [""]
    return "\n".join(md)
