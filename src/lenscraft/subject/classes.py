"""Subject classes and their size priors: the one table of what things measure.

Each class has a mean VBox size ``[w, h, d]`` in metres (x, y, z extents in the subject's
own frame, front = +Z) and an ABox (the part a close-up frames: a face, a flower's head,
a car's cabin) given in the subject frame as an offset of its centre from the VBox centre
and a size. Sizes span more than three orders of magnitude (an ant, 1 cm, to a building,
30 m), so that "close-up of an ant" and "close-up of a building" mean different distances.
``dynamic`` marks the classes the dataset sampler lets move.

Sources: REFERENCE.md §3 for the web simulator's objects (its car is listed as 0.75 x 1 x
1.5, which we correct to a real car's 1.8 x 1.5 x 4.5); human proportions so that the shot
table gives textbook sizes (CU = head and shoulders, MS = waist up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError


@dataclass(frozen=True)
class SubjectClass:
    name: str
    size: tuple[float, float, float]  # VBox [w, h, d], metres
    abox_offset: tuple[float, float, float]  # ABox centre minus VBox centre, subject frame
    abox_size: tuple[float, float, float]
    dynamic: bool


def _top(size, frac_h, frac_w=1.0, frac_d=1.0, forward=0.0):
    """ABox covering the top ``frac_h`` of a box (a head, a canopy)."""
    w, h, d = size
    ah = h * frac_h
    return (0.0, h / 2 - ah / 2, forward * d), (w * frac_w, ah, d * frac_d)


_TABLE: list[tuple[str, tuple[float, float, float], tuple, bool]] = [
    # name, VBox size, (abox offset, abox size), dynamic
    ("ant", (0.004, 0.003, 0.01), ((0.0, 0.0, 0.003), (0.003, 0.003, 0.003)), True),
    ("flower", (0.08, 0.3, 0.08), _top((0.08, 0.3, 0.08), 0.25), False),
    ("book", (0.2, 0.15, 0.03), ((0.0, 0.0, 0.0), (0.2, 0.15, 0.03)), False),
    ("laptop", (0.35, 0.25, 0.25), _top((0.35, 0.25, 0.25), 0.8, 1.0, 0.2, -0.4), False),
    ("cat", (0.25, 0.3, 0.5), ((0.0, 0.08, 0.18), (0.12, 0.12, 0.12)), True),
    ("dog", (0.35, 0.6, 0.9), ((0.0, 0.2, 0.35), (0.22, 0.22, 0.25)), True),
    ("chair", (0.5, 1.0, 0.5), ((0.0, 0.0, 0.0), (0.5, 0.5, 0.5)), False),
    ("child", (0.35, 1.1, 0.25), _top((0.35, 1.1, 0.25), 0.25), True),
    ("human", (0.5, 1.75, 0.3), _top((0.5, 1.75, 0.3), 0.2, 0.9, 1.0), True),
    ("table", (1.5, 1.0, 0.75), ((0.0, 0.45, 0.0), (1.5, 0.1, 0.75)), False),
    ("bicycle", (0.5, 1.0, 1.8), ((0.0, 0.3, 0.3), (0.5, 0.4, 0.6)), True),
    ("horse", (0.6, 1.7, 2.4), ((0.0, 0.55, 0.95), (0.35, 0.5, 0.5)), True),
    ("tree", (3.0, 6.0, 3.0), _top((3.0, 6.0, 3.0), 0.6), False),
    ("car", (1.8, 1.5, 4.5), ((0.0, 0.35, 0.2), (1.6, 0.6, 1.6)), True),
    ("truck", (2.5, 3.5, 10.0), ((0.0, 0.5, 3.5), (2.4, 1.8, 2.2)), True),
    ("house", (10.0, 8.0, 10.0), ((0.0, -1.5, 5.0), (3.0, 3.0, 0.5)), False),
    ("building", (20.0, 30.0, 20.0), _top((20.0, 30.0, 20.0), 0.3), False),
]

SUBJECT_CLASSES: dict[str, SubjectClass] = {
    name: SubjectClass(name, size, abox[0], abox[1], dynamic) for name, size, abox, dynamic in _TABLE
}
DEFAULT_SUBJECT_CLASS = "human"


def subject_class(name: str) -> SubjectClass:
    """Look up a class by name (case-insensitive); ``InputError`` lists the known classes."""
    hit = SUBJECT_CLASSES.get(name.strip().lower()) if isinstance(name, str) else None
    if hit is None:
        raise InputError(
            f"subject.class: unknown class {name!r}; known classes: {', '.join(SUBJECT_CLASSES)}"
            " (or give subject.size [w, h, d] in metres with any class name)"
        )
    return hit


def scaled_attention_box(cls: SubjectClass, size) -> tuple[np.ndarray, np.ndarray]:
    """The class's ABox rescaled to a user-given VBox ``size`` (3,) -> (offset (3,), size (3,))."""
    ratio = np.asarray(size, float) / np.asarray(cls.size, float)
    return np.asarray(cls.abox_offset) * ratio, np.asarray(cls.abox_size) * ratio
