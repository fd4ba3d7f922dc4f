"""The cinematography vocabulary: the one place where every word of the language lives.

Values are spelled as in REFERENCE.md §2 (the paper's public code), plus ``zoomIn`` and
``zoomOut``. The vocabulary may grow but never renames (DESIGN.md §2). Everything else
(schema, captions, compiler, inspector, tokenizers of the model, the translator) imports
from here.

Aliases are matched case-insensitively after folding spaces, dashes and underscores, so
``"CU"``, ``"close-up"``, ``"Close Up"`` and ``"close_up"`` all mean ``closeUp``.
"""

from __future__ import annotations

import hashlib
import re
from typing import Final

from lenscraft.errors import InputError

# --- high-level values -----------------------------------------------------------------

CAMERA_ANGLES: Final = ("low", "eye", "high", "overhead", "birdsEye")

SHOT_SIZES: Final = (
    "extremeCloseUp",
    "closeUp",
    "mediumCloseUp",
    "mediumShot",
    "fullShot",
    "longShot",
    "veryLongShot",
    "extremeLongShot",
)

SUBJECT_VIEWS: Final = (
    "front",
    "back",
    "left",
    "right",
    "threeQuarterFrontLeft",
    "threeQuarterFrontRight",
    "threeQuarterBackLeft",
    "threeQuarterBackRight",
)

SUBJECT_FRAMINGS: Final = (
    "left",
    "right",
    "top",
    "bottom",
    "center",
    "topLeft",
    "topRight",
    "bottomLeft",
    "bottomRight",
    "outerLeft",
    "outerRight",
    "outerTop",
    "outerBottom",
)

MOVEMENT_TYPES: Final = (
    "static",
    "follow",
    "track",
    "dollyIn",
    "dollyOut",
    "panLeft",
    "panRight",
    "tiltUp",
    "tiltDown",
    "truckLeft",
    "truckRight",
    "pedestalUp",
    "pedestalDown",
    "arcLeft",
    "arcRight",
    "craneUp",
    "craneDown",
    "dollyOutZoomIn",
    "dollyInZoomOut",
    "dutchLeft",
    "dutchRight",
    "zoomIn",
    "zoomOut",
)

MOVEMENT_SPEEDS: Final = ("slowToFast", "fastToSlow", "constant", "smoothStartStop")
#: movement name -> its code (index into MOVEMENT_TYPES): the one map every module uses
MOVEMENT_INDEX: Final[dict[str, int]] = {m: i for i, m in enumerate(MOVEMENT_TYPES)}

# --- shot language v2 (DESIGN.md §6) ------------------------------------------------------

#: How fast a move goes (its mean speed over the segment), in physical units scaled to the
#: subject (``meaning.PACE``). ``movement.speed`` stays the *profile* over the segment.
PACES: Final = ("slow", "normal", "fast")
#: How far a move goes, per axis (``meaning.AMOUNT``): strictly increasing; ``full`` is a
#: whole turn (arcs, pans).
AMOUNT_WORDS: Final = ("slight", "small", "medium", "large", "full")
#: The numeric amounts a movement may give instead of a word, and the axes each applies to.
AMOUNT_KEYS: Final = ("angle_deg", "distance_m", "distance_ratio", "zoom_ratio")
#: Camera styles: a seeded noise layer over the planned path (``meaning.STYLE``).
STYLES: Final = ("locked", "steadicam", "handheld", "shaky")

#: The axes a movement name drives: one name per axis in a compound move. Signs: forward +
#: towards the subject, lateral + to the camera's own right, vertical + up, azimuth + round
#: the subject to the camera's own right, elevation + up round the subject, yaw + to the
#: camera's left (positive yaw about +Y), pitch + up, roll + up vector leaning left, focal +
#: longer lens. ``ride`` = carried by the moving subject (follow, track).
MOVEMENT_AXES: Final = ("forward", "lateral", "vertical", "azimuth", "elevation", "yaw",
                        "pitch", "roll", "focal", "ride")
#: movement name -> ((axis, sign), ...); static drives nothing and stands alone.
MOVEMENT_AXIS: Final[dict[str, tuple[tuple[str, int], ...]]] = {
    "static": (),
    "follow": (("ride", +1),),
    "track": (("ride", +1),),
    "dollyIn": (("forward", +1),),
    "dollyOut": (("forward", -1),),
    "panLeft": (("yaw", +1),),
    "panRight": (("yaw", -1),),
    "tiltUp": (("pitch", +1),),
    "tiltDown": (("pitch", -1),),
    "truckLeft": (("lateral", -1),),
    "truckRight": (("lateral", +1),),
    "pedestalUp": (("vertical", +1),),
    "pedestalDown": (("vertical", -1),),
    "arcLeft": (("azimuth", -1),),
    "arcRight": (("azimuth", +1),),
    "craneUp": (("elevation", +1),),
    "craneDown": (("elevation", -1),),
    # the focal length keeps the subject's size: it is driven by the forward axis
    "dollyOutZoomIn": (("forward", -1), ("focal", +1)),
    "dollyInZoomOut": (("forward", +1), ("focal", -1)),
    "dutchLeft": (("roll", +1),),
    "dutchRight": (("roll", -1),),
    "zoomIn": (("focal", +1),),
    "zoomOut": (("focal", -1),),
}
#: the kind of quantity each axis moves by, so a numeric amount knows where it applies
AXIS_UNIT: Final[dict[str, str]] = {
    "forward": "distance", "lateral": "distance", "vertical": "distance",
    "azimuth": "angle", "elevation": "angle", "yaw": "angle", "pitch": "angle",
    "roll": "angle", "focal": "zoom", "ride": "none",
}

# --- low-level values ------------------------------------------------------------------

_EASING_FAMILIES: Final = (
    "Sine", "Quad", "Cubic", "Quart", "Quint", "Expo", "Circ", "Back", "Elastic", "Bounce",
)
EASINGS: Final = (
    ("linear",)
    + tuple(f"{kind}{fam}" for fam in _EASING_FAMILIES for kind in ("easeIn", "easeOut", "easeInOut"))
    + ("handHeld", "anticipation", "smooth")
)
MOVEMENT_SCALES: Final = ("small", "medium", "large", "full")
DIRECTIONS: Final = ("left", "right", "up", "down", "forward", "backward")
MOVEMENT_MODES: Final = ("transition", "rotation", "arc")
INTERPOLATIONS: Final = ("linear", "subjectAware")
SETUP_KINDS: Final = ("init", "end")
CONSTRAINTS: Final = (
    "staticLocation",
    "staticDistance",
    "allFramesVisibility",
    "maxAcceleration",
)

# --- fields ----------------------------------------------------------------------------

#: setup field -> allowed values (the four parts of an initial or final setup)
SETUP_FIELDS: Final[dict[str, tuple[str, ...]]] = {
    "camera_angle": CAMERA_ANGLES,
    "shot_size": SHOT_SIZES,
    "subject_view": SUBJECT_VIEWS,
    "subject_framing": SUBJECT_FRAMINGS,
}
MOVEMENT_FIELDS: Final[dict[str, tuple[str, ...]]] = {
    "type": MOVEMENT_TYPES,
    "speed": MOVEMENT_SPEEDS,
}

#: The 10 high-level fields of an SCD in token order: (section, field).
HIGH_LEVEL_FIELDS: Final[tuple[tuple[str, str], ...]] = (
    ("initial", "camera_angle"),
    ("initial", "shot_size"),
    ("initial", "subject_view"),
    ("initial", "subject_framing"),
    ("movement", "type"),
    ("movement", "speed"),
    ("final", "camera_angle"),
    ("final", "shot_size"),
    ("final", "subject_view"),
    ("final", "subject_framing"),
)


#: The 10 dotted high-level field keys in token order ("initial.camera_angle", ...): the one
#: list the compiler, the dataset, the model, the translator and the reports use.
FIELD_KEYS: Final[tuple[str, ...]] = tuple(f"{s}.{f}" for s, f in HIGH_LEVEL_FIELDS)


def field_values(section: str, field: str) -> tuple[str, ...]:
    """Allowed values of one high-level field, e.g. ``field_values("final", "shot_size")``."""
    table = MOVEMENT_FIELDS if section == "movement" else SETUP_FIELDS
    return table[field]


def field_key(section: str, field: str) -> str:
    """Dotted name of a high-level field: ``"initial.shot_size"``."""
    return f"{section}.{field}"


# --- ordinal steps used by the compiler and the inspector ----------------------------

#: Shot sizes from tight to wide: dollyIn steps one index down, dollyOut one up.
SHOT_ORDER: Final = SHOT_SIZES
#: Vertical angles from low to top: craneUp steps one up.
ANGLE_ORDER: Final = CAMERA_ANGLES

# --- aliases ---------------------------------------------------------------------------


def _fold(text: str) -> str:
    return re.sub(r"[\s_\-]+", "", text.strip().lower())


_ALIASES: Final[dict[str, dict[str, str]]] = {
    "camera_angle": {
        "eyelevel": "eye", "eyeheight": "eye", "neutral": "eye", "level": "eye",
        "lowangle": "low", "worms": "low", "wormseye": "low",
        "highangle": "high", "top": "overhead", "topdown": "birdsEye",
        "overheadshot": "overhead", "birdseyeview": "birdsEye", "birdview": "birdsEye",
        "birds": "birdsEye", "aerial": "birdsEye",
    },
    "shot_size": {
        "ecu": "extremeCloseUp", "xcu": "extremeCloseUp", "bcu": "extremeCloseUp",
        "cu": "closeUp", "close": "closeUp", "closeshot": "closeUp",
        "mcu": "mediumCloseUp", "ms": "mediumShot", "medium": "mediumShot", "mid": "mediumShot",
        "midshot": "mediumShot", "waist": "mediumShot",
        "fs": "fullShot", "full": "fullShot", "fullbody": "fullShot",
        "ls": "longShot", "long": "longShot", "wide": "longShot", "wideshot": "longShot",
        "ws": "longShot", "vls": "veryLongShot", "verywide": "veryLongShot",
        "verywideshot": "veryLongShot", "els": "extremeLongShot", "xls": "extremeLongShot",
        "extremewide": "extremeLongShot", "extremewideshot": "extremeLongShot",
        "establishing": "extremeLongShot", "establishingshot": "extremeLongShot",
    },
    "subject_view": {
        "frontal": "front", "rear": "back", "behind": "back", "profileleft": "left",
        "profileright": "right", "34frontleft": "threeQuarterFrontLeft",
        "34frontright": "threeQuarterFrontRight", "34backleft": "threeQuarterBackLeft",
        "34backright": "threeQuarterBackRight", "frontleft": "threeQuarterFrontLeft",
        "frontright": "threeQuarterFrontRight", "backleft": "threeQuarterBackLeft",
        "backright": "threeQuarterBackRight",
    },
    "subject_framing": {
        "centre": "center", "centered": "center", "centred": "center", "middle": "center",
        "upperleft": "topLeft", "upperright": "topRight", "lowerleft": "bottomLeft",
        "lowerright": "bottomRight", "upper": "top", "lower": "bottom",
    },
    "type": {
        "still": "static", "locked": "static", "lockedoff": "static", "none": "static",
        "pushin": "dollyIn", "push": "dollyIn", "dolly": "dollyIn", "dollyforward": "dollyIn",
        "pullout": "dollyOut", "pullback": "dollyOut", "dollyback": "dollyOut",
        "dollybackward": "dollyOut",
        "pan": "panLeft", "tilt": "tiltUp", "truck": "truckLeft",
        "pedestal": "pedestalUp", "boomup": "craneUp", "boomdown": "craneDown",
        "jibup": "craneUp", "jibdown": "craneDown", "orbitleft": "arcLeft",
        "orbitright": "arcRight", "orbit": "arcLeft", "arc": "arcLeft",
        "vertigo": "dollyOutZoomIn", "dollyzoom": "dollyOutZoomIn",
        "reversedollyzoom": "dollyInZoomOut", "dutch": "dutchLeft", "rollleft": "dutchLeft",
        "rollright": "dutchRight", "tracking": "track", "following": "follow",
        "zoom": "zoomIn", "hold": "static", "holds": "static", "stay": "static",
        "remainstatic": "static", "pushout": "dollyOut", "pushforward": "dollyIn",
        "whippan": "panLeft", "whippanleft": "panLeft", "whippanright": "panRight",
        "swishpan": "panLeft", "circle": "arcLeft", "circleleft": "arcLeft",
        "circleright": "arcRight", "orbitaround": "arcLeft",
        "dronerise": "pedestalUp", "droneup": "pedestalUp", "dronedown": "pedestalDown",
        "rise": "pedestalUp", "raise": "pedestalUp", "lower": "pedestalDown",
        "sink": "pedestalDown", "boom": "craneUp", "jib": "craneUp",
        "craneshot": "craneUp", "truckingleft": "truckLeft", "truckingright": "truckRight",
        "crableft": "truckLeft", "crabright": "truckRight", "slideleft": "truckLeft",
        "slideright": "truckRight", "yawleft": "panLeft", "yawright": "panRight",
        "pitchup": "tiltUp", "pitchdown": "tiltDown",
        "dutchangle": "dutchLeft", "canted": "dutchLeft",
        "vertigoeffect": "dollyOutZoomIn", "zolly": "dollyOutZoomIn",
        "trombone": "dollyOutZoomIn", "hitchcockzoom": "dollyOutZoomIn",
        "zoomin": "zoomIn", "zoomout": "zoomOut", "trackingshot": "track",
        "followshot": "follow", "boomupward": "craneUp",
    },
    "pace": {
        "slowly": "slow", "gentle": "slow", "gently": "slow", "gradual": "slow",
        "gradually": "slow", "leisurely": "slow", "medium": "normal", "moderate": "normal",
        "moderately": "normal", "regular": "normal", "quick": "fast", "quickly": "fast",
        "rapid": "fast", "rapidly": "fast", "swift": "fast", "swiftly": "fast",
        "whip": "fast", "brisk": "fast", "briskly": "fast",
    },
    "amount": {
        "tiny": "slight", "slightly": "slight", "subtle": "slight", "little": "small",
        "bit": "small", "abit": "small", "moderate": "medium", "some": "medium",
        "big": "large", "wide": "large", "long": "large", "lot": "large", "alot": "large",
        "complete": "full", "whole": "full", "360": "full", "fullcircle": "full",
    },
    "style": {
        "static": "locked", "lockedoff": "locked", "tripod": "locked", "none": "locked",
        "smooth": "steadicam", "gimbal": "steadicam", "stabilized": "steadicam",
        "stabilised": "steadicam", "floating": "steadicam", "handheldcamera": "handheld",
        "documentary": "handheld", "shoulder": "handheld", "shouldermounted": "handheld",
        "shake": "shaky", "shaking": "shaky", "jittery": "shaky", "unsteady": "shaky",
        "wobbly": "shaky", "foundfootage": "shaky",
    },
    "speed": {
        "accelerate": "slowToFast", "accelerating": "slowToFast", "easein": "slowToFast",
        "decelerate": "fastToSlow", "decelerating": "fastToSlow", "easeout": "fastToSlow",
        "linear": "constant", "steady": "constant", "even": "constant",
        "smooth": "smoothStartStop", "easeinout": "smoothStartStop",
    },
}

#: v2 fields normalized like the v1 ones (``normalize("pace", "slowly") == "slow"``)
V2_FIELDS: Final[dict[str, tuple[str, ...]]] = {
    "pace": PACES, "amount": AMOUNT_WORDS, "style": STYLES,
}
_LOOKUP: Final[dict[str, dict[str, str]]] = {}
for _field, _values in {**SETUP_FIELDS, **MOVEMENT_FIELDS, **V2_FIELDS}.items():
    table = {_fold(v): v for v in _values}
    table.update(_ALIASES.get(_field, {}))
    _LOOKUP[_field] = table


def normalize(field: str, value: str) -> str:
    """Canonical spelling of ``value`` for ``field`` (``camera_angle``, ``shot_size``,
    ``subject_view``, ``subject_framing``, ``type``, ``speed``, ``pace``, ``amount`` or
    ``style``).

    >>> normalize("shot_size", "CU")
    'closeUp'
    >>> normalize("type", "push in")
    'dollyIn'

    Raises ``InputError`` naming the field and the allowed values when unknown.
    """
    if field not in _LOOKUP:
        raise InputError(f"unknown field {field!r}; expected one of {sorted(_LOOKUP)}")
    if not isinstance(value, str):
        raise InputError(f"{field}: expected a string, got {value!r}")
    hit = _LOOKUP[field].get(_fold(value))
    if hit is None:
        allowed = ", ".join({**SETUP_FIELDS, **MOVEMENT_FIELDS, **V2_FIELDS}[field])
        raise InputError(f"{field}: unknown value {value!r}; allowed values: {allowed}")
    return hit


def vocabulary_hash() -> str:
    """A short hash of every field and value: keys caches of embeddings of the vocabulary."""
    parts = [f"{k}={','.join(v)}" for k, v in {**SETUP_FIELDS, **MOVEMENT_FIELDS}.items()]
    parts += [",".join(x) for x in (EASINGS, MOVEMENT_SCALES, DIRECTIONS, MOVEMENT_MODES,
                                    INTERPOLATIONS, CONSTRAINTS)]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]

# --- subjects --------------------------------------------------------------------------

#: How a subject moves during the shot (subject/motion.py implements each; heading follows
#: the velocity for every moving one).
SUBJECT_MOTIONS: Final = (
    "static", "linear", "circular", "zigzag", "spiral", "figureEight", "wave",
)
