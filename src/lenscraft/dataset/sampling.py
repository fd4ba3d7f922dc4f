"""Balanced sampling of shot descriptions, subjects and subject motions, as integer arrays.

A shot is drawn as integer codes (indices into the vocabulary tuples, ``-1`` = not
specified), never as pydantic objects, so that 100,000 shots cost a few vectorized passes.

The balance (paper appendix "Dataset Generation"; issue 3):

- **movement type** is stratified: in every shard each of the 23 types appears
  ``n // 23`` or ``n // 23 + 1`` times, in a shuffled order.
- **static / moving subject** is 50/50 overall. Some movements can only be filmed with a
  moving subject (``follow``, ``track``: there is nothing to follow otherwise), which the
  compiler reports as ``valid == False``. A fixed probe of the compiler
  (:func:`moving_probability`) finds, for each movement type, whether it can be filmed
  with a static and with a moving subject, and the sampler draws "moving" with a
  per-movement probability solved so that the *overall* rate is 50% while the movement
  marginal stays uniform. (Redrawing a follow-of-a-static-subject would otherwise leave
  ``follow`` at half the count of the other types, or move the overall rate to 54%.)
- **the other high-level fields** are uniform: every initial field and the speed get a
  uniform value for the compiler, and the *asked* description (the caption, the SCD
  columns) hides each at :data:`UNSPECIFIED_RATE`, so that the model learns "not
  specified" = any value. Final fields are mostly left to the compiler, which derives
  the end from the movement (dollyIn one size tighter, ...); a specified one is the
  implied end or a uniform value (see :func:`_draw_description`).
- **rejections**: rows the compiler cannot film are redrawn (every field except the
  movement type and the subject flag, so that both marginals stay as designed) and each
  rejection is counted under its reason (``simulate.REJECT_REASONS``).
- **subjects**: a static shot takes any class of ``SUBJECT_CLASSES`` (uniform; every
  size prior appears), a moving shot a uniform ``dynamic`` class with a uniform moving
  motion of ``SUBJECT_MOTIONS``.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from lenscraft.errors import LensCraftError
from lenscraft.language import vocabulary as V
from lenscraft.subject.classes import SUBJECT_CLASSES

#: The 10 dotted high-level field names in token order, and their vocabularies.
FIELD_KEYS: tuple[str, ...] = V.FIELD_KEYS
FIELD_VALUES: dict[str, tuple[str, ...]] = {
    V.field_key(s, f): V.field_values(s, f) for s, f in V.HIGH_LEVEL_FIELDS
}
MOVEMENT_KEY = "movement.type"

#: Probability that a field is left unspecified (code -1) in the *asked* description.
UNSPECIFIED_RATE: dict[str, float] = {
    "initial.camera_angle": 0.15,
    "initial.shot_size": 0.15,
    "initial.subject_view": 0.15,
    "initial.subject_framing": 0.15,
    "movement.type": 0.0,  # always given: it is the field the dataset balances exactly
    "movement.speed": 0.15,
    "final.camera_angle": 0.7,
    "final.shot_size": 0.7,
    "final.subject_view": 0.7,
    "final.subject_framing": 0.7,
}
assert tuple(UNSPECIFIED_RATE) == FIELD_KEYS

#: Share of specified final fields that state the end the movement implies (the rest are
#: uniform draws, rejected where they contradict the movement).
FINAL_IMPLIED_SHARE = 0.5
#: Overall share of shots with a moving subject.
MOVING_SHARE = 0.5
#: Rounds of redrawing a rejected row; after them its fields other than the movement are
#: left unspecified (counted as ``gave_up_fields``), which the compiler can always film.
MAX_REDRAWS = 16
#: candidates drawn per rejected row in one redraw round
REDRAW_CANDIDATES = 4

CLASS_NAMES: tuple[str, ...] = tuple(SUBJECT_CLASSES)
DYNAMIC_CLASSES: np.ndarray = np.array(
    [i for i, c in enumerate(SUBJECT_CLASSES.values()) if c.dynamic], dtype=np.int64
)
MOTION_STATIC = V.SUBJECT_MOTIONS.index("static")
MOVING_MOTIONS: np.ndarray = np.array(
    [i for i, m in enumerate(V.SUBJECT_MOTIONS) if m != "static"], dtype=np.int64
)

def sampler_config() -> dict[str, Any]:
    """Everything the sampler's output depends on besides the seed (saved in the manifest)."""
    return {
        "unspecified_rate": dict(UNSPECIFIED_RATE),
        "moving_share": MOVING_SHARE,
        "final_implied_share": FINAL_IMPLIED_SHARE,
        "max_redraws": MAX_REDRAWS,
        "vocabulary_hash": V.vocabulary_hash(),
    }


def draw_fields(n: int, rng: np.random.Generator, keys=FIELD_KEYS) -> dict[str, np.ndarray]:
    """Uniform codes for ``keys``, each set to -1 at its unspecified rate.

    Returns ``{key: (n,) int64}``.
    """
    out = {}
    for key in keys:
        codes = rng.integers(0, len(FIELD_VALUES[key]), size=n)
        codes[rng.random(n) < UNSPECIFIED_RATE[key]] = -1
        out[key] = codes.astype(np.int64)
    return out


def stratified(n: int, k: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` codes in ``range(k)``, each appearing ``n // k`` or ``n // k + 1`` times, in a
    random order (the remainder goes to randomly chosen codes). Returns (n,) int64."""
    base = np.arange(n) % k
    # rotate the remainder so that the same codes are not always the ones with +1
    base = (base + rng.integers(k)) % k
    return rng.permutation(base).astype(np.int64)


@functools.lru_cache(maxsize=4)
def moving_probability(compile_codes=None) -> np.ndarray:
    """P(subject moves | movement type) for each of ``MOVEMENT_TYPES``, shape (M,).

    Asks the compiler whether each movement, with every other field left to it, can be
    filmed with a static and with a moving subject. Pairs feasible only with a moving
    (static) subject get 1 (0); the rest share one probability chosen so that the overall
    moving share is ``MOVING_SHARE`` under a uniform movement marginal. Deterministic:
    every worker computes the same table.
    """
    if compile_codes is None:
        from lenscraft.simulate import compile_codes
    n_move = len(V.MOVEMENT_TYPES)
    codes = {k: np.full(2 * n_move, -1, np.int64) for k in FIELD_KEYS}
    codes[MOVEMENT_KEY] = np.repeat(np.arange(n_move), 2)
    moving = np.tile([False, True], n_move)
    valid = np.asarray(compile_codes(codes, moving, None).valid, bool)
    ok = valid.reshape(n_move, 2)  # (M, [static, moving])
    if not ok.any(axis=1).all():
        bad = [V.MOVEMENT_TYPES[i] for i in np.flatnonzero(~ok.any(axis=1))]
        raise LensCraftError(f"the compiler cannot film movement(s) {bad} with any subject")
    only_moving = ok[:, 1] & ~ok[:, 0]
    both = ok[:, 0] & ok[:, 1]
    p = only_moving.astype(float)
    if both.any():
        share = (MOVING_SHARE * n_move - only_moving.sum()) / both.sum()
        p[both] = float(np.clip(share, 0.0, 1.0))
    return p


@dataclass
class Draw:
    """One shard's sampled inputs. Every array has a leading batch dimension B."""

    codes: dict[str, np.ndarray]  # asked high-level codes {key: (B,) int64}, -1 unspecified
    moving: np.ndarray  # (B,) bool
    class_index: np.ndarray  # (B,) int64 into list(SUBJECT_CLASSES)
    motion_index: np.ndarray  # (B,) int64 into SUBJECT_MOTIONS
    compiled: Any  # simulate.CompiledBatch, rows aligned with the above
    rejections: dict[str, int]  # reason name -> count


def draw_subjects(moving: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Subject class and motion for each row: (class_index (B,), motion_index (B,))."""
    n = len(moving)
    cls_any = rng.integers(0, len(CLASS_NAMES), size=n)
    cls_dyn = DYNAMIC_CLASSES[rng.integers(0, len(DYNAMIC_CLASSES), size=n)]
    motion = MOVING_MOTIONS[rng.integers(0, len(MOVING_MOTIONS), size=n)]
    class_index = np.where(moving, cls_dyn, cls_any).astype(np.int64)
    motion_index = np.where(moving, motion, MOTION_STATIC).astype(np.int64)
    return class_index, motion_index


def fill_open_fields(asked: dict[str, np.ndarray], rng: np.random.Generator) -> dict[str, np.ndarray]:
    """What this sampler hands the compiler for an asked description: an unstated (-1)
    initial field or speed gets a uniform value ("not said" = "any value", as
    ``_draw_description`` films it); final fields and the movement stay as asked (an open
    final field is the compiler's to derive from the movement)."""
    out = {}
    for key, codes in asked.items():
        codes = np.asarray(codes, np.int64).copy()
        if key in FIELD_VALUES and not key.startswith("final.") and key != MOVEMENT_KEY:
            open_ = codes < 0
            codes[open_] = rng.integers(0, len(FIELD_VALUES[key]), size=int(open_.sum()))
        out[key] = codes
    return out


def _draw_description(movement, moving, rng, compile_codes) -> tuple[dict, dict]:
    """(asked codes, codes given to the compiler) for rows of a given movement (B,) and
    subject flag (B,).

    Initial fields and speed always get a uniform value for the compiler; the *asked*
    description hides it at ``UNSPECIFIED_RATE`` (the caption leaves it out), so "not
    specified" in the data means "any value", and what the shots really are stays uniform
    instead of piling up on the compiler's defaults. A final field is either left to the
    compiler (it derives the end from the movement) or specified: with probability
    ``FINAL_IMPLIED_SHARE`` as the end the compiler implies (dollyIn: one size tighter),
    else as a uniform value (rejected where it contradicts the movement, then redrawn);
    without the implied share the rejections would leave almost no final field specified.
    """
    b = len(movement)
    full = {k: rng.integers(0, len(FIELD_VALUES[k]), size=b).astype(np.int64) for k in FIELD_KEYS}
    hidden = {k: rng.random(b) < UNSPECIFIED_RATE[k] for k in FIELD_KEYS}
    full[MOVEMENT_KEY] = np.asarray(movement, np.int64)
    given = {k: (np.where(hidden[k], -1, v) if k.startswith("final.") else v) for k, v in full.items()}
    finals = [k for k in FIELD_KEYS if k.startswith("final.")]
    use = {k: (given[k] >= 0) & (rng.random(b) < FINAL_IMPLIED_SHARE) for k in finals}
    rows = np.flatnonzero(np.any([use[k] for k in finals], axis=0))
    if len(rows):  # compile only the rows that state an implied end
        start = {k: (np.full(len(rows), -1, np.int64) if k in use else v[rows]) for k, v in given.items()}
        implied = compile_codes(start, np.asarray(moving)[rows], rng).resolved_codes
        for k in finals:
            value = given[k].copy()
            value[rows] = np.asarray(implied[k], np.int64)
            given[k] = np.where(use[k], value, given[k])
    asked = {k: np.where(hidden[k], -1, v) for k, v in given.items()}
    return asked, given


def sample_shots(n: int, rng: np.random.Generator, compile_codes=None, reasons=None) -> Draw:
    """Draw ``n`` balanced, filmable shots and compile them.

    A rejected row is redrawn (everything but its movement and subject flag); each redraw
    round draws ``REDRAW_CANDIDATES`` candidates per row at once and keeps the first valid
    one, which is the same as redrawing one at a time (only the candidates before it count
    as rejections) in far fewer compiler calls. After ``MAX_REDRAWS`` redraws the row's
    other fields are left to the compiler.

    ``compile_codes`` / ``reasons`` default to ``lenscraft.simulate.compile_codes`` and
    ``REJECT_REASONS``. Returns a :class:`Draw` whose ``compiled`` rows all have
    ``valid == True``.
    """
    if compile_codes is None or reasons is None:
        from lenscraft import simulate

        compile_codes = compile_codes or simulate.compile_codes
        reasons = reasons or simulate.REJECT_REASONS
    p_moving = moving_probability(compile_codes)
    movement = stratified(n, len(V.MOVEMENT_TYPES), rng)
    moving = rng.random(n) < p_moving[movement]
    codes, given = _draw_description(movement, moving, rng, compile_codes)
    rejections: dict[str, int] = {}
    parts: list[tuple[np.ndarray, Any]] = []
    todo, tried = np.arange(n), 0  # rows still to make filmable, redraws each has had
    while len(todo):
        last = tried >= MAX_REDRAWS
        k = 1 if tried == 0 or last else REDRAW_CANDIDATES  # candidates per row
        rows = np.repeat(todo, k)  # candidate c of row todo[i] is at i * k + c
        if tried == 0:
            asked = {key: v[todo] for key, v in codes.items()}
            cand = {key: v[todo] for key, v in given.items()}
        else:
            asked, cand = _draw_description(movement[rows], moving[rows], rng, compile_codes)
        if last:  # last resort: every other field left to the compiler, which
            for key in FIELD_KEYS:  # moving_probability checked can film it
                if key != MOVEMENT_KEY:
                    asked[key][:] = -1
                    cand[key][:] = -1
            rejections["gave_up_fields"] = rejections.get("gave_up_fields", 0) + len(todo)
        compiled = compile_codes(cand, moving[rows], rng)
        valid = np.asarray(compiled.valid, bool).reshape(len(todo), k)
        found = valid.any(axis=1)
        first = np.argmax(valid, axis=1)
        # rejections: the candidates before the first valid one (all of them if none is)
        counted = np.arange(k)[None, :] < np.where(found, first, k)[:, None]
        why = np.asarray(compiled.reason).reshape(len(todo), k)[counted]
        for r, c in zip(*np.unique(why, return_counts=True)):
            name = reasons[int(r)] if 0 <= int(r) < len(reasons) else f"reason{int(r)}"
            rejections[name] = rejections.get(name, 0) + int(c)
        pick = np.flatnonzero(found) * k + first[found]  # the kept candidate of each found row
        if len(pick):
            parts.append((todo[found], take(compiled, pick, len(rows))))
            for key in FIELD_KEYS:
                codes[key][todo[found]] = asked[key][pick]
        if last and not found.all():
            raise LensCraftError(f"{int((~found).sum())} shots could not be made filmable")
        todo = todo[~found]
        tried += 1 if tried == 0 else k
    order = np.concatenate([idx for idx, _ in parts])
    merged = concat([c for _, c in parts], [len(idx) for idx, _ in parts])
    compiled = take(merged, np.argsort(order, kind="stable"), n)
    class_index, motion_index = draw_subjects(moving, rng)
    return Draw(codes, moving, class_index, motion_index, compiled, rejections)


# --- row selection on the simulator's batch types (dataclasses of (B, ...) arrays) ------


def _batched(value: Any, n: int) -> bool:
    return isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n


def take(batch: Any, index: np.ndarray, n: int) -> Any:
    """Rows ``index`` of a batch of ``n`` rows: an array, a dict or a dataclass of (n, ...)
    arrays, recursively. Anything else (per-batch constants such as ``sensor_mm`` (2,)) is
    kept as it is."""
    if isinstance(batch, np.ndarray):
        return batch[index] if _batched(batch, n) else batch
    if isinstance(batch, dict):
        return {k: take(v, index, n) for k, v in batch.items()}
    if dataclasses.is_dataclass(batch) and not isinstance(batch, type):
        changes = {
            f.name: take(getattr(batch, f.name), index, n)
            for f in dataclasses.fields(batch) if f.init
        }
        return dataclasses.replace(batch, **changes)
    return batch


def concat(batches: list[Any], sizes: list[int]) -> Any:
    """Concatenate batches of ``sizes`` rows along the batch dimension (see :func:`take`)."""
    first = batches[0]
    if len(batches) == 1:
        return first
    if isinstance(first, np.ndarray):
        if all(_batched(b, k) for b, k in zip(batches, sizes)):
            return np.concatenate(batches, axis=0)
        return first
    if isinstance(first, dict):
        return {k: concat([b[k] for b in batches], sizes) for k in first}
    if dataclasses.is_dataclass(first) and not isinstance(first, type):
        changes = {
            f.name: concat([getattr(b, f.name) for b in batches], sizes)
            for f in dataclasses.fields(first) if f.init
        }
        return dataclasses.replace(first, **changes)
    return first
