"""Captions of dataset rows, from integer codes.

The high-level caption is ``language.captions.caption`` of the asked description (the one
home of the sentence templates); the shots are built with pydantic's ``model_construct``
(no validation: the codes are valid by construction), a few microseconds a row.
The low-level caption joins the fixed phrases of the instruction's fields
(``language.instruction``), in the order of ``LOW_LEVEL_FIELDS``.
"""

from __future__ import annotations

import numpy as np

from lenscraft.dataset.sampling import FIELD_KEYS, FIELD_VALUES
from lenscraft.language.captions import N_STYLES, caption
from lenscraft.language.schema import Movement, Setup, Shot


def shot_dicts(codes: dict[str, np.ndarray]) -> list[dict[str, dict[str, str]]]:
    """The SCD dict (DESIGN.md §2, unset fields left out) of every row; codes (B,) int."""
    n = len(codes[FIELD_KEYS[0]])
    out: list[dict[str, dict[str, str]]] = [{} for _ in range(n)]
    for key in FIELD_KEYS:
        section, field = key.split(".")
        values = FIELD_VALUES[key]
        col = codes[key]
        for i in np.flatnonzero(col >= 0):
            out[i].setdefault(section, {})[field] = values[col[i]]
    return out


_SETUP_FIELDS = ("camera_angle", "shot_size", "subject_view", "subject_framing")


def high_level_captions(codes: dict[str, np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """One English sentence per row in a random style. Returns (B,) object array of str.

    Shots are built with ``model_construct`` (no validation: every code indexes its
    vocabulary by construction), which is what makes 100,000 captions cheap.
    """
    n = len(codes[FIELD_KEYS[0]])
    styles = rng.integers(0, N_STYLES, size=n)
    names = {k: np.asarray((None,) + FIELD_VALUES[k], dtype=object)[np.asarray(codes[k]) + 1]
             for k in FIELD_KEYS}  # -1 -> None
    has_final = np.zeros(n, bool)
    for f in _SETUP_FIELDS:
        has_final |= np.asarray(codes[f"final.{f}"]) >= 0
    setup, movement = Setup.model_construct, Movement.model_construct
    ini = [names[f"initial.{f}"] for f in _SETUP_FIELDS]
    fin = [names[f"final.{f}"] for f in _SETUP_FIELDS]
    mt, sp = names["movement.type"], names["movement.speed"]
    out = np.empty(n, dtype=object)
    for i in range(n):
        final = (setup(camera_angle=fin[0][i], shot_size=fin[1][i], subject_view=fin[2][i],
                       subject_framing=fin[3][i]) if has_final[i] else None)
        shot = Shot.model_construct(
            initial=setup(camera_angle=ini[0][i], shot_size=ini[1][i], subject_view=ini[2][i],
                          subject_framing=ini[3][i]),
            movement=movement(type=mt[i], speed=sp[i]), final=final)
        out[i] = caption(shot, int(styles[i]))
    return out


def low_level_captions(columns: dict[str, np.ndarray]) -> np.ndarray:
    """Join the fixed phrase of each categorical low-level field present in ``columns``
    (``InstructionBatch.to_columns()``): (B,) object array of str."""
    from lenscraft.language import instruction as I

    phrases = _phrase_tables(I)
    n = len(next(iter(columns.values())))
    out = np.full(n, "", dtype=object)
    for name in I.LOW_LEVEL_FIELDS:
        if name not in columns or name not in phrases:
            continue
        col = np.asarray(columns[name])
        if col.dtype.kind not in "iub":
            continue
        table = np.asarray(phrases[name] + [""], dtype=object)  # -1 -> ""
        words = table[np.where(col >= 0, col, len(table) - 1).astype(np.int64)]
        sep = np.where((out != "") & (words != ""), "; ", "")
        out = out + sep + words
    return out


def _phrase_tables(instruction_module) -> dict[str, list[str]]:
    """name -> phrase of each allowed value (index order), for the categorical fields."""
    out = {}
    for name, values in instruction_module.LOW_LEVEL_FIELDS.items():
        if isinstance(values, (tuple, list)) and values:
            out[name] = [instruction_module.low_level_phrase(name, v) for v in values]
    return out
