"""Words for shots: a fixed short phrase per field value (what gets embedded as the model's
text targets) and SCD -> English sentences in several phrasings (dataset captions).

The phrases are fixed: changing one changes every cached embedding (their cache is keyed by
``phrase_table_hash()``).
"""

from __future__ import annotations

import hashlib
import re

import numpy as np

from lenscraft.language import vocabulary as V
from lenscraft.language.schema import Shot


def _words(camel: str) -> str:
    """``threeQuarterFrontLeft`` -> ``three quarter front left``."""
    return re.sub(r"(?<=[a-z])(?=[A-Z])", " ", camel).lower()


_ANGLE = {
    "low": "from a low angle", "eye": "at eye level", "high": "from a high angle",
    "overhead": "from overhead", "birdsEye": "from a bird's-eye view",
}
_SHOT = {
    "extremeCloseUp": "in an extreme close-up", "closeUp": "in a close-up",
    "mediumCloseUp": "in a medium close-up", "mediumShot": "in a medium shot",
    "fullShot": "in a full shot", "longShot": "in a long shot",
    "veryLongShot": "in a very long shot", "extremeLongShot": "in an extreme long shot",
}
_VIEW = {
    "front": "seen from the front", "back": "seen from behind",
    "left": "seen from its left side", "right": "seen from its right side",
    "threeQuarterFrontLeft": "seen from the front left three-quarter",
    "threeQuarterFrontRight": "seen from the front right three-quarter",
    "threeQuarterBackLeft": "seen from the back left three-quarter",
    "threeQuarterBackRight": "seen from the back right three-quarter",
}
_FRAMING = {
    "center": "framed in the center", "left": "framed on the left third",
    "right": "framed on the right third", "top": "framed in the upper third",
    "bottom": "framed in the lower third", "topLeft": "framed in the top left",
    "topRight": "framed in the top right", "bottomLeft": "framed in the bottom left",
    "bottomRight": "framed in the bottom right",
    "outerLeft": "mostly out of frame on the left", "outerRight": "mostly out of frame on the right",
    "outerTop": "mostly out of frame at the top", "outerBottom": "mostly out of frame at the bottom",
}
_MOVE = {
    "static": "the camera holds still", "follow": "the camera follows the subject from behind",
    "track": "the camera tracks alongside the subject", "dollyIn": "the camera dollies in",
    "dollyOut": "the camera dollies out", "panLeft": "the camera pans left",
    "panRight": "the camera pans right", "tiltUp": "the camera tilts up",
    "tiltDown": "the camera tilts down", "truckLeft": "the camera trucks left",
    "truckRight": "the camera trucks right", "pedestalUp": "the camera pedestals up",
    "pedestalDown": "the camera pedestals down", "arcLeft": "the camera arcs left around the subject",
    "arcRight": "the camera arcs right around the subject", "craneUp": "the camera cranes up",
    "craneDown": "the camera cranes down",
    "dollyOutZoomIn": "the camera dollies out while zooming in",
    "dollyInZoomOut": "the camera dollies in while zooming out",
    "dutchLeft": "the camera rolls into a dutch angle to the left",
    "dutchRight": "the camera rolls into a dutch angle to the right",
    "zoomIn": "the camera zooms in", "zoomOut": "the camera zooms out",
}
_SPEED = {
    "slowToFast": "starting slow and speeding up", "fastToSlow": "starting fast and slowing down",
    "constant": "at a constant speed", "smoothStartStop": "with a smooth start and stop",
}

#: field name -> value -> fixed phrase
FIELD_PHRASES: dict[str, dict[str, str]] = {
    "camera_angle": _ANGLE, "shot_size": _SHOT, "subject_view": _VIEW,
    "subject_framing": _FRAMING, "type": _MOVE, "speed": _SPEED,
}


def field_phrase(section: str, field: str, value: str) -> str:
    """The fixed phrase of one high-level field value. Final-setup phrases say "ending"
    so that initial and final embeddings differ: ``"ending in a close-up"``."""
    phrase = FIELD_PHRASES[field][value]
    return f"ending {phrase}" if section == "final" else phrase


def all_field_phrases() -> dict[tuple[str, str, str], str]:
    """Every (section, field, value) -> phrase of the 10 high-level fields."""
    out = {}
    for section, field in V.HIGH_LEVEL_FIELDS:
        for value in V.field_values(section, field):
            out[(section, field, value)] = field_phrase(section, field, value)
    return out


def phrase_table_hash() -> str:
    text = "\n".join(f"{k}={v}" for k, v in sorted(all_field_phrases().items()))
    return hashlib.sha256((V.vocabulary_hash() + text).encode()).hexdigest()[:16]


def _setup_clause(setup, *, framing=True) -> str:
    """``_setup_words`` of a ``Setup`` (None -> "")."""
    if setup is None:
        return ""
    fields = setup.model_dump(exclude_none=True)
    if not framing:
        fields.pop("subject_framing", None)
    return _setup_words(fields)


def caption(shot: Shot, style: int = 0) -> str:
    """One English sentence for an SCD. ``style`` picks a phrasing (0..N_STYLES-1). A v2
    shot (segments, compound moves, pace, amount, duration, style) is said by
    ``caption_v2``."""
    if shot.is_v2:
        return caption_v2(shot, style)
    start = _setup_clause(shot.initial)
    end = _setup_clause(shot.final)
    move = _MOVE[shot.movement.type] if shot.movement.type else ""
    speed = _SPEED[shot.movement.speed] if shot.movement.speed else ""
    style %= N_STYLES
    if not (start or end or move or speed):
        return "A shot with every field left to its default."
    if style == 0:
        parts = [f"The shot opens {start}" if start else "The shot opens"]
        if move:
            parts.append(f"then {move}" + (f" {speed}" if speed else ""))
        if end:
            parts.append(f"ending {end}")
        text = ", ".join(parts)
    elif style == 1:
        head = (move[0].upper() + move[1:]) if move else "The camera moves"
        text = head + (f" {speed}" if speed else "")
        if start:
            text += f", starting {start}"
        if end:
            text += f" and finishing {end}"
    else:
        text = f"Start {start}" if start else "Start on the subject"
        if move:
            text += f"; {move.replace('the camera ', '')}" + (f" {speed}" if speed else "")
        if end:
            text += f"; end {end}"
    return text.strip() + "."


N_STYLES = 3


def captions_for(shot: Shot, rng: np.random.Generator | None = None) -> str:
    """A caption in a randomly chosen style (for dataset rows)."""
    style = 0 if rng is None else int(rng.integers(N_STYLES))
    return caption(shot, style)


# --- shot language v2 (DESIGN.md §6) ------------------------------------------------------

#: movement -> third-person verb phrase ("the camera pushes in")
VERB: dict[str, str] = {
    "static": "holds", "follow": "follows the subject", "track": "tracks alongside the subject",
    "dollyIn": "pushes in", "dollyOut": "pulls out", "panLeft": "pans left",
    "panRight": "pans right", "tiltUp": "tilts up", "tiltDown": "tilts down",
    "truckLeft": "trucks left", "truckRight": "trucks right", "pedestalUp": "rises",
    "pedestalDown": "lowers", "arcLeft": "arcs left around the subject",
    "arcRight": "arcs right around the subject", "craneUp": "cranes up",
    "craneDown": "cranes down", "dollyOutZoomIn": "dollies out while zooming in",
    "dollyInZoomOut": "dollies in while zooming out", "dutchLeft": "rolls to the left",
    "dutchRight": "rolls to the right", "zoomIn": "zooms in", "zoomOut": "zooms out",
}
assert set(VERB) == set(V.MOVEMENT_TYPES)
#: verb phrase in the -ing form, for "while ..."
_ING = {
    "holds": "holding", "pushes in": "pushing in", "pulls out": "pulling out", "rises": "rising",
    "lowers": "lowering", "rolls to the left": "rolling to the left",
    "rolls to the right": "rolling to the right", "pans left": "panning left",
    "pans right": "panning right",
}
_PACE_WORD = {"slow": "slowly", "normal": "", "fast": "quickly"}
_AMOUNT_WORD = {"slight": "slightly", "small": "a little", "medium": "", "large": "a long way",
                "full": "all the way around"}
_STYLE_WORD = {"locked": "", "steadicam": "On a steadicam", "handheld": "Handheld",
               "shaky": "With a shaky camera"}


def _ing(phrase: str) -> str:
    if phrase in _ING:
        return _ING[phrase]
    verb, _, rest = phrase.partition(" ")
    stem = verb[:-2] if verb.endswith("es") and verb[-3] in "sxz" or verb.endswith("shes") else verb[:-1]
    return (stem + "ing" + (" " + rest if rest else "")).strip()


def _seconds(d: float) -> str:
    if abs(d - 1.0) < 1e-9:
        return "for a second"
    return f"for {d:.3g} seconds"


def _amount_phrase(amount) -> str:
    if amount is None:
        return ""
    if isinstance(amount, str):
        return _AMOUNT_WORD[amount]
    if not isinstance(amount, dict):
        amount = amount.model_dump(exclude_none=True)
    bits = []
    if amount.get("angle_deg") is not None:
        bits.append(f"by {amount['angle_deg']:.3g} degrees")
    if amount.get("distance_m") is not None:
        bits.append(f"by {amount['distance_m']:.3g} m")
    if amount.get("distance_ratio") is not None:
        bits.append(f"by {amount['distance_ratio']:.0%} of the distance")
    if amount.get("zoom_ratio") is not None:
        bits.append(f"by {amount['zoom_ratio']:.3g}x")
    return " and ".join(bits)


def _setup_words(setup: dict | None) -> str:
    """The setup's phrases, comma-separated: shot size, angle, view, framing (a plain dict)."""
    if not setup:
        return ""
    bits = []
    for key, table in (("shot_size", _SHOT), ("camera_angle", _ANGLE), ("subject_view", _VIEW),
                       ("subject_framing", _FRAMING)):
        if setup.get(key):
            bits.append(table[setup[key]])
    return ", ".join(bits)


def segment_phrase(seg: dict) -> str:
    """One beat of a description dict: "slowly pushes in while panning left a little for
    3 seconds"."""
    mv = seg.get("movement") or {}
    names = mv.get("type") or "static"
    names = [names] if isinstance(names, str) else list(names)
    verbs = [VERB[n] for n in names]
    text = verbs[0]
    if len(verbs) == 2:
        text += f" while {_ing(verbs[1])}"
    elif len(verbs) > 2:
        text += ", " + ", ".join(_ing(v) for v in verbs[1:-1]) + f" and {_ing(verbs[-1])}"
    still = names == ["static"]
    pace = _PACE_WORD[mv["pace"]] if mv.get("pace") else ""
    if pace and not still:
        text = f"{pace} {text}"
    amount = _amount_phrase(mv.get("amount"))
    if amount:
        text += f" {amount}"
    if mv.get("speed") and not still:
        text += f" {_SPEED[mv['speed']]}"
    if seg.get("duration_s") is not None:
        text += f" {_seconds(seg['duration_s'])}"
    end = _setup_words(seg.get("final"))
    if end:
        text += f", ending {end}"
    return text


def caption_doc(doc: dict, style: int = 0) -> str:
    """English for a v2 description given as a plain dict (``Shot.to_dict()``, or a
    dataset row's asked JSON): every segment in order, "Handheld, the camera starts in a
    long shot and slowly pushes in while panning left, then holds for a second; cut to a
    close-up, seen from behind: the camera cranes up by 30 degrees." ``style`` varies the
    sequence markers."""
    segs = doc.get("segments") or [{"movement": doc.get("movement") or {}, "final": doc.get("final")}]
    start = _setup_words(doc.get("initial"))
    head = "the camera"
    if start:
        head += f" starts {start} and"
    parts: list[str] = []
    beat = 0
    for k, seg in enumerate(segs):
        phrase = segment_phrase(seg)
        if seg.get("cut"):
            setup = _setup_words(seg.get("initial")) .removeprefix("in ") or "a new angle"
            parts.append(f"; cut to {setup}: the camera {phrase}")
            beat = 0
            continue
        if k == 0:
            parts.append(f"{head} {phrase}")
        else:
            last = k == len(segs) - 1 or segs[k + 1].get("cut")
            marker = ("then", "and finally", "then")[style % 3] if last and beat > 1 else \
                ("then", "after that", "next")[(beat - 1 + style) % 3]
            parts.append(f", {marker} {phrase}")
        beat += 1
    text = "".join(parts)
    lead = _STYLE_WORD.get(doc.get("style") or "locked", "")
    if lead:
        text = f"{lead}, {text}"
    if doc.get("duration_s") is not None:
        text += f", {_seconds(doc['duration_s'])} in all"
    return text[0].upper() + text[1:] + "."


def caption_v2(shot: Shot, style: int = 0) -> str:
    """``caption_doc`` of a ``Shot``."""
    return caption_doc(shot.to_dict(), style)
