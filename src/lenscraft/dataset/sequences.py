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


def _draw_set(rng, moving: bool, previous: tuple) -> tuple[tuple[str, ...], np.ndarray]:
    """One segment's movement names and signs (A,), different from ``previous``."""
    while True:
        if rng.random() < HOLD_RATE and previous != ("static",):
            names = ("static",)
        elif moving and rng.random() < 0.1:
            names = (("follow", "track")[rng.integers(2)],)
        else:
            k = int(np.searchsorted(_SET_CDF, rng.random(), side="right")) + 1
            axes = sorted(rng.permutation(len(_AXES))[:k])
            names = tuple(_NAMES[_AXES[a]][1 if rng.random() < 0.5 else -1] for a in axes)
        if names != previous:
            break
    sign = np.zeros(len(moves.AXES))
    for n in names:
        for axis, s in V.MOVEMENT_AXIS[n]:
            sign[moves.AX[axis]] = s
    return names, sign


def sample_sequences(n: int, rng: np.random.Generator, max_segments: int = 4,
                     segments: int | None = None):
    """``n`` v2 shots: a ``SequenceBatch`` and the subjects' (class_index, motion_index)
    arrays (B,), half of them moving (see the module docstring). ``segments`` fixes every
    shot's segment count."""
    moving = rng.random(n) < 0.5
    n_classes = len(SUBJECT_CLASSES)
    class_index = np.where(moving, rng.choice(_DYNAMIC, n) if _DYNAMIC else 0, rng.integers(0, n_classes, n))
    motion_index = np.where(moving, rng.integers(1, len(V.SUBJECT_MOTIONS), n), 0)
    cols = {k: [] for k in ("shot", "k", "sign", "kind", "value", "final", "duration", "pace",
                            "easing", "cut", "cut_setup", "dolly_zoom", "ride", "seg_style")}
    names_all = []
    paces = list(M.PACE_FACTOR.values())
    speeds = [S.EASE[M.SPEED_EASING[s]] for s in V.MOVEMENT_SPEEDS]
    n_seg = rng.integers(1, max_segments + 1, n) if segments is None else np.full(n, segments)
    for b in range(n):
        previous: tuple = ()
        for k in range(int(n_seg[b])):
            names, sign = _draw_set(rng, bool(moving[b]), previous)
            previous = names
            kind = np.zeros(len(moves.AXES), int)
            value = np.zeros(len(moves.AXES))
            duration = np.nan
            driven = [a for a in moves.AXES if sign[moves.AX[a]] != 0 and a != "ride"]
            u = rng.random()
            if driven and u < TIMED_RATE:
                duration = float(rng.uniform(1.0, 4.0))
            elif driven:
                word = _WORDS[rng.integers(len(_WORDS))]
                for a in driven:
                    kind[moves.AX[a]], value[moves.AX[a]] = S._word_amount(a, word, "sample")
                if u < TIMED_RATE + NUMERIC_RATE:  # numbers: a random factor of the word
                    value = value * rng.uniform(0.7, 1.3)
            elif names[0] in ("follow", "track"):
                duration = float(rng.uniform(2.0, 5.0))
            else:
                duration = float(rng.uniform(0.8, 2.0))
            cut = k > 0 and rng.random() < CUT_RATE
            cut_setup = np.full(4, -1)
            if cut:
                cut_setup[1] = rng.choice(_SHOTS)
                cut_setup[2] = rng.integers(len(V.SUBJECT_VIEWS))
            for key, v in (("shot", b), ("k", k), ("sign", sign), ("kind", kind), ("value", value),
                           ("final", np.full(4, -1)), ("duration", duration),
                           ("pace", paces[rng.integers(3)]), ("easing", speeds[rng.integers(4)]),
                           ("cut", cut), ("cut_setup", cut_setup), ("dolly_zoom", False),
                           ("ride", names[0] in ("follow", "track")), ("seg_style", -1)):
                cols[key].append(v)
            names_all.append(names)
    initial = np.stack([rng.choice(_ANGLES, n), rng.choice(_SHOTS, n),
                        rng.integers(0, len(V.SUBJECT_VIEWS), n), np.full(n, V.SUBJECT_FRAMINGS.index("center"))], 1)
    # follow starts behind, track beside (DESIGN.md §1)
    first_ride = np.zeros(n, int)
    for i, (b, k) in enumerate(zip(cols["shot"], cols["k"])):
        if k == 0 and names_all[i][0] in ("follow", "track"):
            first_ride[b] = 1 if names_all[i][0] == "follow" else 2
    initial[first_ride == 1, 2] = V.SUBJECT_VIEWS.index("back")
    initial[first_ride == 2, 2] = V.SUBJECT_VIEWS.index("left")
    initial[first_ride > 0, 1] = V.SHOT_SIZES.index("fullShot")
    seq = S.SequenceBatch(
        shot=np.array(cols["shot"]), k=np.array(cols["k"]), sign=np.array(cols["sign"]),
        kind=np.array(cols["kind"]), value=np.array(cols["value"]), final=np.array(cols["final"]),
        duration=np.array(cols["duration"], float), pace=np.array(cols["pace"], float),
        easing=np.array(cols["easing"]), cut=np.array(cols["cut"], bool),
        cut_setup=np.array(cols["cut_setup"]), dolly_zoom=np.array(cols["dolly_zoom"], bool),
        ride=np.array(cols["ride"], bool), seg_style=np.array(cols["seg_style"]),
        initial=initial, style=rng.integers(0, len(V.STYLES), n), total_s=np.full(n, np.nan),
        names=names_all)
    return seq, class_index, motion_index
