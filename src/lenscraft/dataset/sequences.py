"""Balanced sampling of v2 shots (DESIGN.md §6) as a ``simulate.sequence.SequenceBatch``,
straight as arrays (no pydantic object per shot).

The mix, per shot:

- **segment count** uniform over 1..``max_segments`` (1 = a single move or a compound
  one, 2-4 = sequences);
- **each segment** a hold (``static``, at ``HOLD_RATE``, never two in a row) or a set of
  1-3 names on distinct axes (``SET_SIZE_P``), the axes drawn uniformly so every axis is
  as common as every other; follow / track only around moving subjects; adjacent
  segments never share the same movement set (so each boundary is a change);
- a **cut** before a segment at ``CUT_RATE`` (not the first), with new setup fields;
- **pace** uniform, **profile** uniform, **amount** a word uniform over the words every
  axis of the set knows, or numbers at ``NUMERIC_RATE``, or open with an explicit
  duration at ``TIMED_RATE``;
- **style** uniform over the four styles (per shot);
- **subjects** half static (any class), half moving (a dynamic class, a moving motion).
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate import moves
from lenscraft.simulate import sequence as S
from lenscraft.subject.classes import SUBJECT_CLASSES

HOLD_RATE = 0.15
CUT_RATE = 0.2
NUMERIC_RATE = 0.2
TIMED_RATE = 0.2
SET_SIZE_P = (0.5, 0.3, 0.2)
_SET_CDF = np.cumsum(SET_SIZE_P)[:-1]
#: the axes a sampled movement set draws from (ride only with a moving subject)
_AXES = tuple(a for a in moves.AXES if a != "ride")
#: axis -> its two names (sign +1, sign -1)
_NAMES = {a: {s: n for n, ax in V.MOVEMENT_AXIS.items() for aa, s in ax if aa == a and len(ax) == 1}
          for a in moves.AXES}
#: words every axis knows (``full`` only where all of a set's axes are pans or arcs)
_WORDS = ("slight", "small", "medium", "large")
#: initial setups drawn: shot sizes a move has room in, angles short of straight down
_SHOTS = tuple(V.SHOT_SIZES.index(s) for s in ("closeUp", "mediumCloseUp", "mediumShot", "fullShot", "longShot"))
_ANGLES = tuple(V.CAMERA_ANGLES.index(a) for a in ("low", "eye", "high"))
_DYNAMIC = [i for i, c in enumerate(SUBJECT_CLASSES.values()) if getattr(c, "dynamic", False)]


def _draw_names(rng, moving: bool, previous: tuple) -> tuple[str, ...]:
    """One segment's movement names, different from ``previous`` (redrawn until they are): a
    hold at ``HOLD_RATE`` (never two in a row), follow or track at 10 % around a moving
    subject, else 1-3 names on distinct axes (``SET_SIZE_P``), each way at even odds."""
    random = rng.random
    while True:
        if random() < HOLD_RATE and previous != ("static",):
            names: tuple[str, ...] = ("static",)
        elif moving and random() < 0.1:
            names = (_RIDES[rng.integers(2)],)
        else:
            k = bisect_right(_SET_CDF_LIST, random()) + 1
            axes = sorted(rng.permutation(_N_AXES)[:k].tolist())
            names = tuple(_NAMES[_AXES[a]][1 if random() < 0.5 else -1] for a in axes)
        if names != previous:
            return names


def _draw_set(rng, moving: bool, previous: tuple) -> tuple[tuple[str, ...], np.ndarray]:
    """One segment's movement names and signs (A,), different from ``previous``."""
    names = _draw_names(rng, moving, previous)
    return names, _set_of(names).sign


class _Set:
    """What a movement set fixes in its rows, computed once per set: signs (A,), the driven
    axes (ride excluded), the open duration range of an undriven one, and each amount
    word's (kind, value) rows (A,) (row ``len(_WORDS)``: no word, all zeros)."""

    __slots__ = ("id", "names", "sign", "driven", "hold_range", "ride")

    def __init__(self, names: tuple[str, ...], index: int):
        self.id, self.names = index, names
        sign = np.zeros(len(moves.AXES))
        for n in names:
            for axis, s in V.MOVEMENT_AXIS[n]:
                sign[moves.AX[axis]] = s
        self.sign = sign
        self.driven = [a for a in moves.AXES if sign[moves.AX[a]] != 0 and a != "ride"]
        self.ride = names[0] in _RIDES
        self.hold_range = (2.0, 5.0) if self.ride else (0.8, 2.0)
        kind = np.zeros((len(_WORDS) + 1, len(moves.AXES)), int)
        value = np.zeros((len(_WORDS) + 1, len(moves.AXES)))
        for w, word in enumerate(_WORDS):
            for a in self.driven:
                kind[w, moves.AX[a]], value[w, moves.AX[a]] = S._word_amount(a, word, "sample")
        _KIND.append(kind)
        _VALUE.append(value)
        _SIGN.append(sign)
        _RIDE_OF.append(1 if names[0] == "follow" else 2 if names[0] == "track" else 0)


_RIDES = ("follow", "track")
_SET_CDF_LIST = _SET_CDF.tolist()
_N_AXES = len(_AXES)
#: movement names -> its ``_Set``, and per set id its tables (filled as sets are met)
_SETS: dict[tuple[str, ...], _Set] = {}
_KIND: list[np.ndarray] = []
_VALUE: list[np.ndarray] = []
_SIGN: list[np.ndarray] = []
_RIDE_OF: list[int] = []
_NO_WORD = len(_WORDS)


def _set_of(names: tuple[str, ...]) -> _Set:
    info = _SETS.get(names)
    if info is None:
        info = _SETS[names] = _Set(names, len(_SETS))
    return info


def sample_sequences(n: int, rng: np.random.Generator, max_segments: int = 4,
                     segments: int | None = None):
    """``n`` v2 shots: a ``SequenceBatch`` and the subjects' (class_index, motion_index)
    arrays (B,), half of them moving (see the module docstring). ``segments`` fixes every
    shot's segment count.

    The draws are made one segment after another (shot by shot, in the order of the
    module docstring); only the bookkeeping is batched, so the same ``rng`` gives the same
    shots."""
    moving = rng.random(n) < 0.5
    n_classes = len(SUBJECT_CLASSES)
    class_index = np.where(moving, rng.choice(_DYNAMIC, n) if _DYNAMIC else 0, rng.integers(0, n_classes, n))
    motion_index = np.where(moving, rng.integers(1, len(V.SUBJECT_MOTIONS), n), 0)
    paces = list(M.PACE_FACTOR.values())
    speeds = [S.EASE[M.SPEED_EASING[s]] for s in V.MOVEMENT_SPEEDS]
    n_seg = rng.integers(1, max_segments + 1, n) if segments is None else np.full(n, segments)
    random, integers, uniform = rng.random, rng.integers, rng.uniform
    n_words, n_shots, n_views = len(_WORDS), len(_SHOTS), len(V.SUBJECT_VIEWS)
    numeric = TIMED_RATE + NUMERIC_RATE
    set_id, word, factor, duration = [], [], [], []
    cut_row, cut_shot, cut_view, pace, easing = [], [], [], [], []
    names_all = []
    i = 0
    for b in range(n):
        previous: tuple = ()
        mv = bool(moving[b])
        for k in range(int(n_seg[b])):
            names = _draw_names(rng, mv, previous)
            previous = names
            info = _SETS.get(names) or _set_of(names)
            set_id.append(info.id)
            names_all.append(names)
            u = random()
            if info.driven and u < TIMED_RATE:
                duration.append(float(uniform(1.0, 4.0)))
                word.append(_NO_WORD)
                factor.append(1.0)
            elif info.driven:
                word.append(int(integers(n_words)))
                duration.append(np.nan)
                # numbers: a random factor of the word
                factor.append(uniform(0.7, 1.3) if u < numeric else 1.0)
            else:
                duration.append(float(uniform(*info.hold_range)))
                word.append(_NO_WORD)
                factor.append(1.0)
            if k > 0 and random() < CUT_RATE:
                cut_row.append(i)
                cut_shot.append(_SHOTS[integers(n_shots)])
                cut_view.append(integers(n_views))
            pace.append(paces[integers(3)])
            easing.append(speeds[integers(4)])
            i += 1
    sid = np.array(set_id, np.intp)
    wid = np.array(word, np.intp)
    kinds, values = np.array(_KIND), np.array(_VALUE)
    cut = np.zeros(i, bool)
    cut[cut_row] = True
    cut_setup = np.full((i, 4), -1)
    cut_setup[cut_row, 1] = cut_shot
    cut_setup[cut_row, 2] = cut_view
    shot = np.repeat(np.arange(n), n_seg)
    k_of = np.arange(i) - np.repeat(np.cumsum(n_seg) - n_seg, n_seg)
    ride_of = np.array(_RIDE_OF)[sid]
    initial = np.stack([rng.choice(_ANGLES, n), rng.choice(_SHOTS, n),
                        rng.integers(0, len(V.SUBJECT_VIEWS), n), np.full(n, V.SUBJECT_FRAMINGS.index("center"))], 1)
    # follow starts behind, track beside (DESIGN.md §1)
    first_ride = np.zeros(n, int)
    first = k_of == 0
    first_ride[shot[first]] = ride_of[first]
    initial[first_ride == 1, 2] = V.SUBJECT_VIEWS.index("back")
    initial[first_ride == 2, 2] = V.SUBJECT_VIEWS.index("left")
    initial[first_ride > 0, 1] = V.SHOT_SIZES.index("fullShot")
    seq = S.SequenceBatch(
        shot=shot, k=k_of, sign=np.array(_SIGN)[sid], kind=kinds[sid, wid],
        value=values[sid, wid] * np.array(factor)[:, None], final=np.full((i, 4), -1),
        duration=np.array(duration, float), pace=np.array(pace, float),
        easing=np.array(easing), cut=cut, cut_setup=cut_setup, dolly_zoom=np.zeros(i, bool),
        ride=ride_of > 0, seg_style=np.full(i, -1),
        initial=initial, style=rng.integers(0, len(V.STYLES), n), total_s=np.full(n, np.nan),
        names=names_all)
    return seq, class_index, motion_index
