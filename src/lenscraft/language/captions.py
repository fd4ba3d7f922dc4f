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
    if setup is None:
        return ""
    bits = []
    if setup.shot_size:
        bits.append(_SHOT[setup.shot_size])
    if setup.camera_angle:
        bits.append(_ANGLE[setup.camera_angle])
    if setup.subject_view:
        bits.append(_VIEW[setup.subject_view])
    if framing and setup.subject_framing:
        bits.append(_FRAMING[setup.subject_framing])
    return ", ".join(bits)


def caption(shot: Shot, style: int = 0) -> str:
    """One English sentence for an SCD. ``style`` picks a phrasing (0..N_STYLES-1)."""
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
