"""Easing curves: progress p(t) for t in [0, 1], vectorized over any array shape.

Every name of ``language.vocabulary.EASINGS`` has a function here (tests/test_geometry.py
checks it; ``geometry/`` imports nothing of LensCraft's, so the check is a test). All satisfy
p(0) = 0 and p(1) = 1. Back, Elastic and ``anticipation`` overshoot [0, 1] on purpose.
``handHeld`` is a smooth progress; the simulator adds the hand-held shake on top.
Formulas are the standard Penner easings (easings.net).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

_C1 = 1.70158
_C3 = _C1 + 1.0


def _in_out(ease_in: Callable) -> Callable:
    def f(t):
        return np.where(t < 0.5, ease_in(2 * t) / 2, 1 - ease_in(2 - 2 * t) / 2)

    return f


def _out(ease_in: Callable) -> Callable:
    return lambda t: 1 - ease_in(1 - t)


def _bounce_out(t):
    n1, d1 = 7.5625, 2.75
    return np.select(
        [t < 1 / d1, t < 2 / d1, t < 2.5 / d1],
        [n1 * t * t, n1 * (t - 1.5 / d1) ** 2 + 0.75, n1 * (t - 2.25 / d1) ** 2 + 0.9375],
        n1 * (t - 2.625 / d1) ** 2 + 0.984375,
    )


def _elastic_in(t):
    c4 = 2 * np.pi / 3
    with np.errstate(invalid="ignore"):
        v = -(2.0 ** (10 * t - 10)) * np.sin((t * 10 - 10.75) * c4)
    return np.where(t <= 0, 0.0, np.where(t >= 1, 1.0, v))


def _expo_in(t):
    return np.where(t <= 0, 0.0, 2.0 ** (10 * t - 10))


_IN: dict[str, Callable] = {
    "Sine": lambda t: 1 - np.cos(t * np.pi / 2),
    "Quad": lambda t: t**2,
    "Cubic": lambda t: t**3,
    "Quart": lambda t: t**4,
    "Quint": lambda t: t**5,
    "Expo": _expo_in,
    "Circ": lambda t: 1 - np.sqrt(np.clip(1 - t**2, 0, None)),
    "Back": lambda t: _C3 * t**3 - _C1 * t**2,
    "Elastic": _elastic_in,
    "Bounce": lambda t: 1 - _bounce_out(1 - t),
}

EASING_FUNCTIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {"linear": lambda t: t}
for _fam, _fn in _IN.items():
    EASING_FUNCTIONS[f"easeIn{_fam}"] = _fn
    EASING_FUNCTIONS[f"easeOut{_fam}"] = _out(_fn)
    EASING_FUNCTIONS[f"easeInOut{_fam}"] = _in_out(_fn)
EASING_FUNCTIONS["easeOutBounce"] = _bounce_out
EASING_FUNCTIONS["smooth"] = lambda t: t * t * t * (t * (6 * t - 15) + 10)  # smootherstep
EASING_FUNCTIONS["handHeld"] = lambda t: t * t * (3 - 2 * t)  # smoothstep; shake added later
EASING_FUNCTIONS["anticipation"] = lambda t: t**2 * ((2.2 + 1) * t - 2.2)  # small wind-up


def ease(name: str, t) -> np.ndarray:
    """Progress of easing ``name`` at times ``t`` (any shape, clipped to [0, 1])."""
    t = np.clip(np.asarray(t, float), 0.0, 1.0)
    out = np.asarray(EASING_FUNCTIONS[name](t), float)
    # pin the ends exactly (Expo/Elastic only reach them asymptotically)
    return np.where(t <= 0, 0.0, np.where(t >= 1, 1.0, out))
