"""The translator: free text prompt -> the K most probable shot specs (DESIGN.md §6).

Two parts (docs/text.md, "Translator v2"): the v2 grammar (text/grammar.py) reads the
sequence of beats, compound moves, pace, amount, duration, style, cuts, the subject and
what cannot be filmed; the trained *setup net* below reads the setups (shot size, angle,
view, framing at the start and the end), where word order and paraphrase matter. At run
time both nets run in NumPy (text/fastnet.py: no torch import, ~1 s cold start); torch
builds and trains them.

Paper, "User Prompt Processing": a trained translator turns a prompt into the SCD's
fields. Here it reads the frozen MiniLM encoder's *token* features (so word order is
seen: "from a wide shot to a close-up" is not "from a close-up to a wide shot"), runs a
small trained transformer layer over them and lets one learned query per high-level
field attend to the tokens (``TranslatorNet``). Each field gets a distribution over its
values plus "not specified" (the last class). ``translate`` enumerates complete SCDs
best-first under the product of the per-field distributions, so the second candidate
is the second most probable *joint* description, not a per-field runner-up repeated.

The weights ship in ``lenscraft/weights/translator.safetensors`` with
``translator.json`` (encoder id, vocabulary hash, architecture); ``lenscraft translator
train`` rebuilds them (text/training.py).
"""

from __future__ import annotations

import heapq
import json
import re
import threading
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError, LensCraftError
from lenscraft.files import WEIGHTS_DIR
from lenscraft.language import vocabulary as V
from lenscraft.language.schema import Shot, parse_spec
from lenscraft.text.encoders import MAX_TOKENS, get_encoder, minilm_path
from lenscraft.text.paraphrase import FIELD_KEYS, FIELD_VALUES

FORMAT = "lenscraft.translator"
VERSION = 1
#: prompts are cut to this many characters before tokenizing (then to MAX_TOKENS tokens)
MAX_PROMPT_CHARS = 2000
#: most candidates one call lists (``top_k``)
MAX_TOP_K = 50
WEIGHTS_NAME = "translator.safetensors"
CONFIG_NAME = "translator.json"


@dataclass(frozen=True)
class TranslatorConfig:
    """Architecture of ``TranslatorNet`` (saved beside the weights)."""

    encoder: str = "minilm"            # get_encoder name
    encoder_id: str = "minilm-l6-v2"   # TextEncoder.id the features came from
    bf16: bool = True                  # training features: encoder under bf16 autocast
    runtime_precision: str = "bf16"    # encoder precision in translate() (docs/text.md)
    in_dim: int = 384
    d_model: int = 128
    n_heads: int = 4
    n_layers: int = 3
    d_ff: int = 256
    dropout: float = 0.1
    max_len: int = MAX_TOKENS
    #: joint ranking: probability that the net put one setup field (angle, size, view or
    #: framing) in the wrong section, per field pair (``top_k_swap``; 0 = plain product)
    swap_weight: float = 0.05
    field_keys: tuple[str, ...] = FIELD_KEYS
    field_sizes: tuple[int, ...] = tuple(len(v) + 1 for v in FIELD_VALUES)  # + not specified


def _build_net(cfg: TranslatorConfig):
    import torch
    from torch import nn

    class TranslatorNet(nn.Module):
        """Token features (B, L, in_dim) + mask (B, L) -> per-field logits [(B, n_f)]."""

        def __init__(self) -> None:
            super().__init__()
            self.proj = nn.Linear(cfg.in_dim, cfg.d_model)
            self.pos = nn.Embedding(cfg.max_len, cfg.d_model)
            layer = nn.TransformerEncoderLayer(cfg.d_model, cfg.n_heads, cfg.d_ff, cfg.dropout,
                                               batch_first=True, norm_first=True)
            self.encoder = nn.TransformerEncoder(layer, cfg.n_layers, enable_nested_tensor=False)
            self.norm = nn.LayerNorm(cfg.d_model)
            n_fields = len(cfg.field_sizes)
            self.queries = nn.Parameter(torch.randn(n_fields, cfg.d_model) * 0.02)
            self.attn = nn.MultiheadAttention(cfg.d_model, cfg.n_heads, dropout=cfg.dropout,
                                              batch_first=True)
            self.mlp = nn.Sequential(nn.LayerNorm(cfg.d_model), nn.Linear(cfg.d_model, cfg.d_ff),
                                     nn.GELU(), nn.Linear(cfg.d_ff, cfg.d_model))
            self.heads = nn.ModuleList(nn.Linear(cfg.d_model, n) for n in cfg.field_sizes)

        def forward(self, feats, mask):
            L = feats.shape[1]
            x = self.proj(feats) + self.pos.weight[:L]              # (B, L, d)
            x = self.norm(self.encoder(x, src_key_padding_mask=~mask))
            q = self.queries.unsqueeze(0).expand(len(x), -1, -1)    # (B, F, d)
            h, _ = self.attn(q, x, x, key_padding_mask=~mask)       # (B, F, d)
            h = q + h
            h = h + self.mlp(h)
            return [head(h[:, i]) for i, head in enumerate(self.heads)]

    return TranslatorNet()


@dataclass(frozen=True)
class Candidate:
    """One complete reading of a prompt and its probability under the translator.

    ``spec``: the §6 spec (subject, initial, segments, style, duration_s) as a dict that
    ``parse_spec`` accepts; ``shot``: its shot part as a ``Shot``; ``unsupported``: the
    phrases of the prompt it could not map; ``notes``: what it decided where the words
    were short (an unknown subject, a move without a direction)."""

    shot: Shot
    probability: float
    codes: tuple[int, ...] = field(default=(), repr=False)  # (10,) -1 = not specified
    spec: dict = field(default_factory=dict)
    unsupported: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """``{"shot": §6 spec, "probability": p, "unsupported": [...], "notes": [...]}``."""
        return {"shot": self.spec, "probability": self.probability,
                "unsupported": list(self.unsupported), "notes": list(self.notes)}


# --- joint top-k ------------------------------------------------------------------------


def top_k_joint(probs: list[np.ndarray], k: int) -> list[tuple[tuple[int, ...], float]]:
    """The ``k`` most probable joint assignments under independent per-field
    distributions ``probs`` (list of (n_f,) arrays), best first, by best-first search
    over rank tuples (each successor raises one field's rank by one).

    Returns [(class index per field, joint probability)].
    """
    order = [np.argsort(-p, kind="stable") for p in probs]
    logp = [np.log(np.maximum(p[o], 1e-300)) for p, o in zip(probs, order)]
    start = (0,) * len(probs)
    heap = [(-sum(lp[0] for lp in logp), start)]
    seen = {start}
    out = []
    while heap and len(out) < k:
        neg, ranks = heapq.heappop(heap)
        out.append((tuple(int(order[f][r]) for f, r in enumerate(ranks)), float(np.exp(-neg))))
        for f, r in enumerate(ranks):
            if r + 1 < len(logp[f]):
                nxt = ranks[:f] + (r + 1,) + ranks[f + 1:]
                if nxt not in seen:
                    seen.add(nxt)
                    heapq.heappush(heap, (neg + logp[f][r] - logp[f][r + 1], nxt))
    return out


#: (initial, final) field indices of the four setup-field pairs (FIELD_KEYS order)
SETUP_PAIRS: tuple[tuple[int, int], ...] = tuple(
    (FIELD_KEYS.index(f"initial.{f}"), FIELD_KEYS.index(f"final.{f}")) for f in V.SETUP_FIELDS)


def top_k_swap(probs: list[np.ndarray], k: int, w: float,
               pairs: tuple[tuple[int, int], ...] = SETUP_PAIRS) -> list[tuple[tuple[int, ...], float]]:
    """The ``k`` most probable joint assignments under a mixture that allows the net to
    have put setup fields in the wrong section (initial vs final):

        m(c) = sum over subsets S of ``pairs`` of w^|S| (1 - w)^(n - |S|) q(swap_S(c))

    where q is the product of the per-field distributions (``top_k_joint``) and swap_S
    exchanges the initial and final value of each pair in S. m is a distribution (each
    swap_S is a permutation of the assignments), and it puts "this setup is the final
    one, not the initial one" at a rank near the top instead of dozens of ranks down,
    which a product of independent fields cannot do. Searched over the 3k (at least 30)
    best assignments of q and their swaps, so approximate where m and q rank very
    differently; ``w = 0`` is exactly ``top_k_joint``.
    """
    if w <= 0.0:
        return top_k_joint(probs, k)
    base = np.array([c for c, _ in top_k_joint(probs, max(3 * k, 30))], np.int64)
    n = len(pairs)
    subsets = [[pairs[j] for j in range(n) if mask >> j & 1] for mask in range(1 << n)]
    weights = np.array([w ** len(S) * (1 - w) ** (n - len(S)) for S in subsets])

    def swapped(c: np.ndarray, S) -> np.ndarray:
        c = c.copy()
        for a, b in S:
            c[:, [a, b]] = c[:, [b, a]]
        return c

    pool = np.unique(np.concatenate([swapped(base, S) for S in subsets]), axis=0)
    logp = [np.log(np.maximum(p, 1e-300)) for p in probs]

    def q(c: np.ndarray) -> np.ndarray:
        return np.exp(sum(lp[c[:, f]] for f, lp in enumerate(logp)))

    m = sum(wt * q(swapped(pool, S)) for S, wt in zip(subsets, weights))
    order = np.lexsort((np.arange(len(pool)), -m))[:k]  # stable: ties keep pool order
    return [(tuple(int(x) for x in pool[i]), float(m[i])) for i in order]


def classes_to_codes(classes: tuple[int, ...]) -> tuple[int, ...]:
    """Class indices (last class = not specified) -> codes (-1 = not specified)."""
    return tuple(-1 if c == len(v) else c for c, v in zip(classes, FIELD_VALUES))


def codes_to_shot(codes) -> Shot:
    fields = {k: (vals[c] if c >= 0 else None) for k, vals, c in zip(FIELD_KEYS, FIELD_VALUES, codes)}
    return Shot.from_fields(fields)


# --- input checks ------------------------------------------------------------------------

_COMMON_EN = frozenset("""
a an the and or but then to from of in on at by with without for into onto over under as
is are be it its this that these those we you i me my our your he she him her his they
them their while until after before start end begin finish first last make keep let can
could would should please want like shot camera very slowly quickly fast slow some
""".split())
_WORD = re.compile(r"[^\W\d_]+", re.UNICODE)


def english_score(text: str, vocab: set[str] | None = None) -> tuple[float, float]:
    """(share of letters that are ASCII, share of words known to be English) in [0, 1]."""
    letters = [c for c in text if c.isalpha()]
    ascii_share = sum(c.isascii() for c in letters) / max(len(letters), 1)
    words = [w.lower() for w in _WORD.findall(text)]
    known = vocab if vocab is not None and _COMMON_EN <= vocab else _COMMON_EN | (vocab or set())
    known_share = sum(w in known for w in words) / max(len(words), 1)
    return ascii_share, known_share


class Translator:
    """Loaded translator: encoder + TranslatorNet. ``Translator.load()`` reads the shipped
    weights; ``__call__(prompt, top_k)`` returns candidates."""

    def __init__(self, cfg: TranslatorConfig, net, meta: dict | None = None, *,
                 precision: str | None = None) -> None:
        self.cfg = cfg
        self.net = net.eval()
        self.meta = meta or {}
        self.encoder = get_encoder(cfg.encoder, precision=precision or cfg.runtime_precision)
        if self.encoder.id != cfg.encoder_id:
            raise LensCraftError(f"translator weights expect encoder {cfg.encoder_id!r}, "
                                 f"but {cfg.encoder!r} loaded {self.encoder.id!r}")
        vocab = getattr(self.encoder.tokenizer, "vocab", {})
        self._english = {w for w in vocab if w.isalpha()}

    # --- io
    @classmethod
    def load(cls, path: str | Path | None = None) -> Translator:
        """Load from a folder holding translator.safetensors + translator.json (default:
        the weights shipped in the package)."""
        from safetensors.torch import load_file

        folder, cfg, meta = _read_config(path)
        w_path = folder / WEIGHTS_NAME
        net = _build_net(cfg)
        net.load_state_dict(load_file(str(w_path)))
        return cls(cfg, net, meta)

    def save(self, folder: str | Path, extra: dict | None = None) -> Path:
        """Write translator.safetensors + translator.json into ``folder`` (atomically)."""
        from safetensors.torch import save

        from lenscraft.trajectory import write_text_atomic

        folder = Path(folder)
        state = {k: v.detach().contiguous() for k, v in self.net.state_dict().items()}
        write_text_atomic(folder / WEIGHTS_NAME, save(state))
        meta = {"format": FORMAT, "version": VERSION, "vocabulary_hash": V.vocabulary_hash(),
                "fields": {k: list(v) + ["<not specified>"] for k, v in zip(FIELD_KEYS, FIELD_VALUES)},
                "model": asdict(self.cfg), **(extra or {})}
        write_text_atomic(folder / CONFIG_NAME, json.dumps(meta, indent=2) + "\n")
        return folder

    # --- inference
    def top_k(self, probs: list[np.ndarray], k: int) -> list[tuple[tuple[int, ...], float]]:
        """Best ``k`` joint candidates for one prompt's per-field distributions."""
        return top_k_swap(probs, k, self.cfg.swap_weight)

    def field_probs(self, feats: np.ndarray, mask: np.ndarray) -> list[np.ndarray]:
        """Per-field distributions for a batch of token features: [(N, n_f)] float64."""
        import torch

        with torch.inference_mode():
            logits = self.net(torch.from_numpy(feats).float(), torch.from_numpy(mask))
        return [torch.softmax(lg.double(), -1).numpy() for lg in logits]

    def encode(self, texts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        return self.encoder.encode_tokens(texts)

    def n_tokens(self, text: str) -> int:
        return len(self.encoder.tokenizer(text, truncation=False)["input_ids"])

    def prepare(self, prompt: str) -> str:
        return _prepare(prompt, self.n_tokens, self._english)

    def __call__(self, prompt: str, top_k: int = 5) -> list[Candidate]:
        return _translate(self, prompt, top_k)


class FastTranslator:
    """The shipped translator in NumPy (text/fastnet.py): the same weights and answers as
    ``Translator`` to float32 rounding, without importing torch."""

    def __init__(self, cfg: TranslatorConfig, state: dict[str, np.ndarray], meta: dict) -> None:
        from lenscraft.text.fastnet import FieldNet, MiniLM

        self.cfg = cfg
        self.meta = meta
        if cfg.encoder_id != MiniLM.id:
            raise LensCraftError(f"the NumPy translator runs MiniLM only; these weights expect "
                                 f"{cfg.encoder_id!r}")
        self.net = FieldNet(state, cfg.n_heads, cfg.n_layers)
        self.encoder = MiniLM(minilm_path())
        self._english = {w for w in self.encoder.vocab() if w.isalpha()} | _COMMON_EN

    @classmethod
    def load(cls, path: str | Path | None = None) -> "FastTranslator":
        from safetensors.numpy import load_file

        folder, cfg, meta = _read_config(path)
        return cls(cfg, load_file(str(folder / WEIGHTS_NAME)), meta)

    def top_k(self, probs: list[np.ndarray], k: int) -> list[tuple[tuple[int, ...], float]]:
        return top_k_swap(probs, k, self.cfg.swap_weight)

    def field_probs(self, feats: np.ndarray, mask: np.ndarray) -> list[np.ndarray]:
        from lenscraft.text.fastnet import one_blas_thread

        with one_blas_thread():
            return self.net.probs(feats, mask)

    def encode(self, texts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        from lenscraft.text.fastnet import one_blas_thread

        with one_blas_thread():
            return self.encoder.encode_tokens(texts)

    def n_tokens(self, text: str) -> int:
        return self.encoder.n_tokens(text)

    def prepare(self, prompt: str) -> str:
        return _prepare(prompt, self.n_tokens, self._english)

    def __call__(self, prompt: str, top_k: int = 5) -> list[Candidate]:
        return _translate(self, prompt, top_k)


def _read_config(path) -> tuple[Path, TranslatorConfig, dict]:
    folder = Path(path) if path is not None else WEIGHTS_DIR
    cfg_path, w_path = folder / CONFIG_NAME, folder / WEIGHTS_NAME
    if not cfg_path.exists() or not w_path.exists():
        raise LensCraftError(f"no translator weights in {folder} (expected {CONFIG_NAME} and "
                             f"{WEIGHTS_NAME}); build them with `lenscraft translator train`")
    meta = json.loads(cfg_path.read_text())
    if meta.get("format") != FORMAT or meta.get("version") != VERSION:
        raise LensCraftError(f"{cfg_path}: not a {FORMAT} v{VERSION} config")
    if meta["vocabulary_hash"] != V.vocabulary_hash():
        raise LensCraftError(f"{folder}: translator weights were trained for another "
                             "vocabulary; rebuild them with `lenscraft translator train`")
    model = dict(meta["model"])
    model["field_keys"] = tuple(model["field_keys"])
    model["field_sizes"] = tuple(model["field_sizes"])
    cfg = TranslatorConfig(**model)
    if cfg.field_keys != FIELD_KEYS or cfg.field_sizes != TranslatorConfig().field_sizes:
        raise LensCraftError(f"{cfg_path}: fields do not match the vocabulary; retrain")
    return folder, cfg, meta


# --- one prompt -> candidates (both runtimes) ---------------------------------------------------


def _prepare(prompt, n_tokens, english: set[str]) -> str:
    """Check and clean one prompt, warning about truncation and non-English text."""
    if not isinstance(prompt, str):
        raise InputError(f"prompt: expected a string, got {type(prompt).__name__}")
    text = " ".join(prompt.split())
    if not text:
        raise InputError("prompt: empty; describe the shot, e.g. "
                         "\"push in slowly from a wide shot to a close-up\"")
    n_chars = len(text)
    if n_chars > MAX_PROMPT_CHARS:
        text = text[:MAX_PROMPT_CHARS]
    if n_chars > MAX_PROMPT_CHARS or n_tokens(text) > MAX_TOKENS:
        warnings.warn(f"prompt is {n_chars} characters long; only its first "
                      f"{MAX_TOKENS} tokens are read (the rest is ignored)", UserWarning,
                      stacklevel=4)
        text = _first_tokens(text, n_tokens)
    ascii_share, known_share = english_score(text, english)
    n_words = len(_WORD.findall(text))
    if ascii_share < 0.9 or (n_words >= 3 and known_share < 0.5):
        warnings.warn("prompt does not look like English; the translator was trained on "
                      "English and does its best", UserWarning, stacklevel=4)
    return text


def _first_tokens(text: str, n_tokens) -> str:
    """The longest prefix of whole words that fits MAX_TOKENS (so the grammar and the net
    read the same words)."""
    ws = text.split(" ")
    lo, hi = 1, len(ws)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if n_tokens(" ".join(ws[:mid])) <= MAX_TOKENS:
            lo = mid
        else:
            hi = mid - 1
    return " ".join(ws[:lo])


def _check_top_k(top_k) -> int:
    if not isinstance(top_k, (int, np.integer)) or isinstance(top_k, bool) or top_k < 1:
        raise InputError(f"top_k: expected a positive integer, got {top_k!r}")
    if top_k > MAX_TOP_K:
        raise InputError(f"top_k: at most {MAX_TOP_K} candidates, got {top_k}; ask for fewer "
                         f"(e.g. --top-k {MAX_TOP_K})")
    return int(top_k)


#: one segment whose profile the grammar did not read takes the net's (docs/text.md)
NET_PROFILE = True
_MOVE, _SPEED = FIELD_KEYS.index("movement.type"), FIELD_KEYS.index("movement.speed")


def _translate(model, prompt: str, top_k: int) -> list[Candidate]:
    from lenscraft.text import grammar

    k = _check_top_k(top_k)
    text = model.prepare(prompt)
    reading = grammar.read(text, model._english)
    if reading.setup_text.strip():
        feats, mask = model.encode([reading.setup_text])
        probs = [p[0] for p in model.field_probs(feats, mask)]
    else:  # the prompt starts with a cut: no setup before it
        probs = [np.eye(len(v) + 1)[len(v)] for v in FIELD_VALUES]
    segments = grammar.to_segments(reading)
    if segments:
        # the grammar read the moves: the net's ranking is over the setups (and, for one
        # segment the grammar gave no profile, the profile)
        probs[_MOVE] = np.eye(len(probs[_MOVE]))[-1]
        if not NET_PROFILE or len(segments) > 1 or set(segments[0]["movement"]) & {"speed", "pace"}:
            probs[_SPEED] = np.eye(len(probs[_SPEED]))[-1]
    out = []
    for classes, p in model.top_k(probs, max(k, 1)):
        codes = classes_to_codes(classes)
        spec, notes = _spec_of(reading, segments, codes)
        out.append(Candidate(shot=_shot_of(spec), probability=p, codes=codes, spec=spec,
                             unsupported=tuple(reading.unsupported), notes=tuple(notes)))
    first = out[0]
    if not set(first.spec) - {"subject"}:
        warnings.warn("no camera direction found in the prompt; using the defaults (an "
                      "empty shot description: the compiler picks every field, see "
                      "docs/text.md)", UserWarning, stacklevel=3)
    for note in first.notes:
        if note.startswith("unknown subject"):
            warnings.warn(note, UserWarning, stacklevel=3)
    return out


def unsupported_reason(phrase: str) -> str:
    """What an ``unsupported`` phrase asks for ("focus changes", "two subjects", ...)."""
    from lenscraft.text import grammar
    from lenscraft.text import lexicon as L

    key = " ".join(grammar.words(phrase))
    for p, what in L.UNSUPPORTED.items():
        if " ".join(grammar.words(p)) == key:
            return what
    return "two subjects"


def _spec_of(reading, segments: list[dict], codes) -> tuple[dict, list[str]]:
    """The §6 spec of one candidate: the grammar's segments with the net's setups."""
    import copy

    notes = list(reading.notes)
    fields = {key: (vals[c] if c >= 0 else None) for key, vals, c in zip(FIELD_KEYS, FIELD_VALUES, codes)}
    initial = {f: fields[f"initial.{f}"] for f in V.SETUP_FIELDS if fields[f"initial.{f}"]}
    final = {f: fields[f"final.{f}"] for f in V.SETUP_FIELDS if fields[f"final.{f}"]}
    segs = copy.deepcopy(segments)
    if not segs and (fields["movement.type"] or final):
        segs = [{"movement": {}}]
    if segs:
        mv = segs[0]["movement"]
        if fields["movement.type"] and "type" not in mv:
            mv["type"] = fields["movement.type"]
        if fields["movement.speed"] and "speed" not in mv:
            mv["speed"] = fields["movement.speed"]
        if final:
            segs[-1]["final"] = final
        for seg, setup in zip(segs, reading.cut_setups + [{}] * len(segs)):
            if seg.get("cut") and setup:
                seg["initial"] = setup
    spec: dict = {}
    subject = dict(reading.subject)
    rides = any(n in ("follow", "track") for s in segs for n in _names(s))
    if rides and subject.get("motion") in (None, "static"):
        subject["motion"] = "linear"
        notes.append("follow / track ride with a moving subject: its motion is read as linear")
    if subject:
        spec["subject"] = subject
    if initial:
        spec["initial"] = initial
    if segs:
        spec["segments"] = segs
    if reading.style:
        spec["style"] = reading.style
    if reading.duration_s is not None:
        spec["duration_s"] = reading.duration_s
    try:
        parse_spec(spec)
    except InputError as err:  # e.g. durations beyond the limits: drop the numbers
        for seg in spec.get("segments", ()):
            seg.pop("duration_s", None)
            seg["movement"].pop("amount", None)
        spec.pop("duration_s", None)
        notes.append(f"amounts and durations left out: {err}")
        parse_spec(spec)
    return spec, notes


def _names(seg: dict) -> tuple[str, ...]:
    t = seg["movement"].get("type")
    return () if t is None else ((t,) if isinstance(t, str) else tuple(t))


def _shot_of(spec: dict) -> Shot:
    """The spec's shot; a reading v1 can say (one segment, one move, no v2 field) in the
    v1 form (``movement`` / ``final``), so v1 consumers (``shot.get("movement", "type")``,
    the learned engines) read it as before."""
    shot = parse_spec(spec).shot()
    segs = shot.segment_list()
    if len(segs) == 1 and shot.style is None and shot.duration_s is None:
        seg = segs[0]
        mv = seg.movement
        if (not isinstance(mv.type, tuple) and mv.pace is None and mv.amount is None
                and seg.duration_s is None and seg.style is None and not seg.cut):
            return Shot(initial=shot.initial, movement=mv, final=seg.final)
    return shot


_LOADED: dict[str, Translator] = {}
_LOCK = threading.Lock()


def load_translator(path: str | Path | None = None, *, fast: bool = False):
    """The translator from ``path`` (default: shipped weights), loaded once per process:
    the torch ``Translator`` (training, evaluation) or, ``fast=True``, the NumPy
    ``FastTranslator`` that ``translate`` uses."""
    key = f"{path}|{fast}"
    with _LOCK:
        if key not in _LOADED:
            _LOADED[key] = (FastTranslator if fast else Translator).load(path)
        return _LOADED[key]


def translate(prompt: str, top_k: int = 5, *, weights: str | Path | None = None) -> list[Candidate]:
    """The ``top_k`` (1..50) most probable readings of a free-text prompt, best first.

    Each ``Candidate.spec`` is a §6 spec: the subject (class, size, motion) where the words
    name it, the setups, segments with compound moves, pace, amount, duration, cuts and
    style; ``Candidate.unsupported`` the phrases it could not map. Fields nobody named are
    left out. Warnings (``warnings.warn``): no camera content (the first candidate is
    then the empty spec, i.e. the compiler's defaults), unsupported phrases, an unknown
    subject, truncation of long prompts, non-English text. Raises ``InputError`` for an
    empty prompt or a bad ``top_k``.

    >>> translate("from a wide shot to a close-up", top_k=1)[0].shot.to_dict()  # doctest: +SKIP
    {'initial': {'shot_size': 'longShot'}, 'movement': {}, 'final': {'shot_size': 'closeUp'}}
    """
    return load_translator(weights, fast=True)(prompt, top_k)
