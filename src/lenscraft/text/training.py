"""Training and evaluation of the translator (``lenscraft translator train``).

1. A paraphrase corpus from the *train* template families (paraphrase.py).
2. Frozen-encoder token features, computed once and cached on disk (``cache_dir()``),
   keyed by encoder id, bf16 flag and a hash of the texts: later runs never re-encode.
3. AdamW on the per-field cross-entropy (label smoothing), length-bucketed batches.
4. Evaluation on prompts from the *test* families: Recall@1..10 of the complete SCD
   (unspecified fields must be predicted "not specified") and per-field accuracy.

Same config and seed -> the same weights (torch and NumPy generators seeded, fixed
thread count; see docs/text.md).
"""

from __future__ import annotations

import hashlib
import os
import time
from dataclasses import asdict, dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.text.encoders import TextEncoder, get_encoder
from lenscraft.text.paraphrase import FIELD_KEYS, FIELD_VALUES, Corpus, generate_corpus
from lenscraft.text.phrases import cache_dir
from lenscraft.text.translator import (
    Translator,
    TranslatorConfig,
    _build_net,
    classes_to_codes,
)


@dataclass(frozen=True)
class TrainConfig:
    seed: int = 0
    n_train: int = 36000
    n_test: int = 1000
    epochs: int = 10
    batch_size: int = 128
    lr: float = 2e-3
    weight_decay: float = 0.01
    label_smoothing: float = 0.1
    threads: int = 1


# --- token features, cached -----------------------------------------------------------------


def _texts_hash(texts: list[str]) -> str:
    h = hashlib.sha256()
    for t in texts:
        h.update(t.encode())
        h.update(b"\x00")
    return h.hexdigest()[:16]


def token_features(texts: list[str], encoder: TextEncoder, *, cache: bool = True,
                   chunk: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Ragged token features of ``texts``: ``tokens`` (total_tokens, D) float16 and
    ``offsets`` (N + 1,) int64 (text i is tokens[offsets[i]:offsets[i+1]]). Cached under
    ``cache_dir()`` by encoder id, bf16 flag and texts hash (memory-mapped on reuse)."""
    prec = {"autocast": "bf16", "fp32": "fp32"}.get(encoder.precision, encoder.precision + "w")
    name = f"tokens-{encoder.id}-{prec}-{_texts_hash(texts)}"
    folder = cache_dir() / "translator" / name
    if cache and (folder / "offsets.npy").exists():
        return np.load(folder / "tokens.npy", mmap_mode="r"), np.load(folder / "offsets.npy")
    parts, lengths = [], []
    for start in range(0, len(texts), chunk):
        feats, mask = encoder.encode_tokens(texts[start:start + chunk])
        for f, m in zip(feats, mask):
            parts.append(f[m].astype(np.float16))
            lengths.append(int(m.sum()))
    tokens = np.concatenate(parts) if parts else np.zeros((0, encoder.token_dim), np.float16)
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    if cache:
        folder.mkdir(parents=True, exist_ok=True)
        for arr, fname in ((tokens, "tokens.npy"), (offsets, "offsets.npy")):
            tmp = folder / f".{fname}.{os.getpid()}.tmp"
            with open(tmp, "wb") as fh:
                np.save(fh, arr)
            os.replace(tmp, folder / fname)
    return tokens, offsets


def _batch(tokens, offsets, idx) -> tuple[np.ndarray, np.ndarray]:
    """Padded (B, L, D) float32 features and (B, L) mask for rows ``idx``."""
    lens = offsets[idx + 1] - offsets[idx]
    L = int(lens.max())
    feats = np.zeros((len(idx), L, tokens.shape[1]), np.float32)
    mask = np.zeros((len(idx), L), bool)
    for j, (i, n) in enumerate(zip(idx, lens)):
        feats[j, :n] = tokens[offsets[i]:offsets[i] + n]
        mask[j, :n] = True
    return feats, mask


def _classes(codes: np.ndarray) -> np.ndarray:
    """codes (N, 10), -1 = not specified -> class indices, not specified = last class."""
    sizes = np.array([len(v) for v in FIELD_VALUES])
    return np.where(codes < 0, sizes, codes)


def _bucketed(n: int, lengths: np.ndarray, batch: int, rng: np.random.Generator):
    """Batches of similar length in random order (less padding, still shuffled)."""
    perm = rng.permutation(n)
    batches = []
    for start in range(0, n, batch * 50):
        block = perm[start:start + batch * 50]
        block = block[np.argsort(lengths[block], kind="stable")]
        batches += [block[i:i + batch] for i in range(0, len(block), batch)]
    return [batches[i] for i in rng.permutation(len(batches))]


# --- training ----------------------------------------------------------------------------------


def train_translator(train: TrainConfig = TrainConfig(), model: TranslatorConfig = TranslatorConfig(),
                     *, corpus: Corpus | None = None, log=None) -> tuple[Translator, dict]:
    """Train a translator. Returns (translator, info dict with timings and losses)."""
    import torch

    if train.n_train < 1 or train.epochs < 1:
        raise InputError(f"n_train and epochs must be positive, got {train.n_train}, {train.epochs}")
    torch.set_num_threads(train.threads)
    torch.manual_seed(train.seed)
    rng = np.random.default_rng(train.seed)
    encoder = get_encoder(model.encoder, bf16=model.bf16)
    model = TranslatorConfig(**{**asdict(model), "encoder_id": encoder.id,
                                "in_dim": encoder.token_dim})
    t0 = time.perf_counter()
    corpus = corpus or generate_corpus(train.n_train, train.seed, "train")
    tokens, offsets = token_features(corpus.texts, encoder)
    t_feat = time.perf_counter() - t0
    targets = torch.from_numpy(_classes(corpus.codes))
    lengths = np.diff(offsets)

    net = _build_net(model)
    opt = torch.optim.AdamW(net.parameters(), lr=train.lr, weight_decay=train.weight_decay)
    batches_per_epoch = -(-len(corpus.texts) // train.batch_size)
    total = batches_per_epoch * train.epochs
    if total >= 8:  # one-cycle, at least 2 warm-up steps
        sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=train.lr, total_steps=total,
                                                    pct_start=max(0.1, 2.0 / total))
    else:  # too few steps for a schedule (smoke runs)
        sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda step: 1.0)
    lossf = torch.nn.CrossEntropyLoss(label_smoothing=train.label_smoothing)
    losses = []
    t1 = time.perf_counter()
    for epoch in range(train.epochs):
        net.train()
        run = 0.0
        for idx in _bucketed(len(corpus.texts), lengths, train.batch_size, rng):
            feats, mask = _batch(tokens, offsets, idx)
            logits = net(torch.from_numpy(feats), torch.from_numpy(mask))
            y = targets[idx]
            loss = sum(lossf(lg, y[:, f]) for f, lg in enumerate(logits))
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            run += float(loss.detach()) * len(idx)
        losses.append(run / len(corpus.texts))
        if log:
            log(f"epoch {epoch + 1}/{train.epochs}: loss {losses[-1]:.4f} "
                f"({time.perf_counter() - t1:.0f} s)")
    info = {"feature_seconds": round(t_feat, 1), "train_seconds": round(time.perf_counter() - t1, 1),
            "losses": [round(x, 5) for x in losses], "train": asdict(train),
            "corpus": {"n": len(corpus.texts), "seed": train.seed, "split": "train"}}
    return Translator(model, net.eval(), {"training": info}), info


# --- evaluation --------------------------------------------------------------------------------


def evaluate_translator(translator: Translator, corpus: Corpus, *, max_k: int = 10,
                        batch: int = 256, cache: bool = True) -> dict:
    """Recall@1..max_k of the complete SCD and per-field accuracy on ``corpus``.

    R@k: the ground-truth SCD (all 10 fields, unspecified ones as "not specified") is
    among the top-k joint candidates. Per-field accuracy: argmax class == truth.
    """
    tokens, offsets = token_features(corpus.texts, translator.encoder, cache=cache)
    n = len(corpus.texts)
    probs = [[] for _ in FIELD_KEYS]
    for start in range(0, n, batch):
        idx = np.arange(start, min(start + batch, n))
        for f, p in enumerate(translator.field_probs(*_batch(tokens, offsets, idx))):
            probs[f].append(p)
    probs = [np.concatenate(p) for p in probs]
    truth = _classes(corpus.codes)
    rank = np.full(n, max_k + 1)
    for i in range(n):
        cands = translator.top_k([p[i] for p in probs], max_k)
        for r, (classes, _) in enumerate(cands):
            if classes == tuple(truth[i]):
                rank[i] = r + 1
                break
    recall = {f"R@{k}": round(100 * float(np.mean(rank <= k)), 2) for k in range(1, max_k + 1)}
    per_field, specified = {}, {}
    for f, key in enumerate(FIELD_KEYS):
        pred = probs[f].argmax(1)
        per_field[key] = round(100 * float(np.mean(pred == truth[:, f])), 2)
        on = corpus.codes[:, f] >= 0
        specified[key] = round(100 * float(np.mean(pred[on] == truth[on, f])), 2) if on.any() else None
    return {"n": n, "recall": recall, "field_accuracy": per_field,
            "field_accuracy_when_specified": specified}


__all__ = [
    "TrainConfig",
    "classes_to_codes",
    "evaluate_translator",
    "token_features",
    "train_translator",
]


# --- the whole translator (grammar + setup net) on v1 prompts -----------------------------------


def v1_codes_of(spec: dict) -> tuple[int, ...] | None:
    """The 10 v1 codes of a one-segment §6 spec (None when it has more than one segment or
    a compound move: no v1 description says that)."""
    segs = spec.get("segments") or [{}]
    if len(segs) > 1:
        return None
    mv = segs[0].get("movement", {})
    if isinstance(mv.get("type"), list):
        return None
    parts = {"initial": spec.get("initial", {}), "movement": mv, "final": segs[0].get("final", {})}
    codes = []
    for key, vals in zip(FIELD_KEYS, FIELD_VALUES):
        section, f = key.split(".")
        v = parts[section].get(f)
        codes.append(vals.index(v) if v is not None else -1)
    return tuple(codes)


def evaluate_v1_whole(translator, corpus: Corpus, *, max_k: int = 10) -> dict:
    """Recall@1..max_k of the complete v1 SCD read by the whole translator (the grammar's
    moves and profile, the net's setups), per-field accuracy of the first candidate."""
    import warnings

    from lenscraft.text.translator import _translate

    n = len(corpus.texts)
    rank = np.full(n, max_k + 1)
    first = np.full((n, len(FIELD_KEYS)), -2)
    for i, text in enumerate(corpus.texts):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cands = _translate(translator, text, max_k)
        truth = tuple(int(x) for x in corpus.codes[i])
        for r, c in enumerate(cands):
            got = v1_codes_of(c.spec)
            if r == 0 and got is not None:
                first[i] = got
            if got == truth:
                rank[i] = r + 1
                break
    recall = {f"R@{k}": round(100 * float(np.mean(rank <= k)), 2) for k in range(1, max_k + 1)}
    per_field = {key: round(100 * float(np.mean(first[:, f] == corpus.codes[:, f])), 2)
                 for f, key in enumerate(FIELD_KEYS)}
    return {"n": n, "recall": recall, "field_accuracy": per_field}


# --- the v2 held-out families -----------------------------------------------------------------


def _moves_of(seg: dict) -> frozenset[str]:
    t = seg.get("movement", {}).get("type")
    if t is None:
        return frozenset()
    return frozenset([t] if isinstance(t, str) else t)


def evaluate_v2(translate_one, corpus) -> dict:
    """What the translator gets right of v2 prompts (``paraphrase.generate_v2_corpus``):
    ``translate_one(text) -> spec dict, unsupported list`` (the first candidate).

    - segment count: the number of segments equals the truth's;
    - movement sets: per truth segment, the segment at the same index has the same set of
      movement names (a wrong count costs the segments it shifts);
    - subject class: equal (an unknown noun must stay open);
    - pace / duration: per truth segment at the same index, equal (None = not said);
      the shot's duration (``duration_s``) too;
    - style: the shot's style (or every segment's) equals the truth's;
    - unsupported: flagged on negative prompts, not flagged on the others.
    Plus the share of first candidates that ``parse_spec`` accepts.
    """
    from lenscraft.language.schema import parse_spec

    hits = {k: [] for k in ("segment_count", "movement_sets", "subject_class", "pace",
                            "duration", "style", "unsupported_flagged",
                            "unsupported_false_alarm", "subject_motion", "cut", "parses")}
    misses = []
    for text, truth in zip(corpus.texts, corpus.truth):
        spec, unsupported = translate_one(text)
        try:
            parse_spec(spec)
            hits["parses"].append(True)
        except Exception:  # noqa: BLE001 - counted, not raised
            hits["parses"].append(False)
        segs = spec.get("segments", [])
        tsegs = truth["segments"]
        hits["segment_count"].append(len(segs) == len(tsegs))
        ok_all = len(segs) == len(tsegs)
        for k, ts in enumerate(tsegs):
            ps = segs[k] if k < len(segs) else {}
            same = _moves_of(ps) == frozenset(ts["moves"])
            hits["movement_sets"].append(same)
            ok_all &= same
            hits["pace"].append(ps.get("movement", {}).get("pace") == ts["pace"] if ps else False)
            hits["duration"].append(ps.get("duration_s") == ts["duration_s"] if ps else False)
            if k > 0:
                hits["cut"].append(bool(ps.get("cut")) == ts["cut"] if ps else False)
        hits["duration"].append(spec.get("duration_s") == truth["duration_s"])
        cls = spec.get("subject", {}).get("class")
        hits["subject_class"].append(cls == truth["subject"]["class"])
        if truth["subject"]["motion"]:
            hits["subject_motion"].append(spec.get("subject", {}).get("motion") == truth["subject"]["motion"])
        styles = {spec.get("style")} if spec.get("style") or not segs else {s.get("style") for s in segs}
        hits["style"].append(styles == {truth["style"]})
        flagged = bool(unsupported)
        if truth["unsupported"]:
            hits["unsupported_flagged"].append(flagged)
        else:
            hits["unsupported_false_alarm"].append(flagged)
        if not ok_all:
            misses.append({"text": text, "truth": [sorted(s["moves"]) for s in tsegs],
                           "got": [sorted(_moves_of(s)) for s in segs]})
    out = {k: round(100 * float(np.mean(v)), 2) if v else None for k, v in hits.items()}
    out["n"] = len(corpus.texts)
    out["counts"] = {k: len(v) for k, v in hits.items()}
    return {"metrics": out, "misses": misses}
