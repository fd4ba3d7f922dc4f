"""The compiler: high-level SCD codes -> low-level instructions (paper, "Instruction
Alignment"; REFERENCE.md §3 compiler rules), vectorized over a batch.

Every rule is a row of ``MOVE_RULES``: which setup field the movement steps and which way
(dollyIn one shot size tighter, arcLeft one 45-degree view step, craneUp one angle step,
panLeft moves the subject one framing cell to the right, ...), which fields it must keep,
and its low-level mode and direction. Unspecified fields get the defaults of
``DEFAULTS`` (documented in docs/simulator.md); an unspecified end setup is the initial
one stepped by the movement; an unspecified initial field with a given final field is the
final one stepped back. A request no movement can honour (dollyIn to a wider final shot,
panLeft to a different shot size, follow of a static subject) is rejected:
``compile_codes`` marks it ``valid=False`` with a reason of ``REJECT_REASONS`` (so the
dataset can re-draw and count reasons), ``compile_shot`` raises an ``InputError`` naming
both fields.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.language.instruction import DIRECTION_VALUES, Instruction
from lenscraft.language.schema import Shot
from lenscraft.simulate.instruction_batch import HIGH_KEYS, InstructionBatch

REJECT_REASONS: tuple[str, ...] = (
    "ok",
    "needs_moving_subject",  # follow / track of a static subject
    "beyond_range",  # no shot tighter than extremeCloseUp, no angle above birdsEye, ...
    "shot_size_contradiction",  # final.shot_size vs the movement
    "camera_angle_contradiction",
    "subject_view_contradiction",
    "subject_framing_contradiction",
    "initial_view_contradiction",  # follow from the front or side, track from the front or (3/4) back
    "ambiguous_movement",  # no movement given and the final setup changes several fields
)
_R = {name: i for i, name in enumerate(REJECT_REASONS)}

#: Defaults for unspecified fields (docs/simulator.md).
DEFAULTS = {
    "camera_angle": "eye", "shot_size": "mediumShot", "subject_view": "front",
    "subject_framing": "center", "type": "static", "speed": "smoothStartStop",
}
#: follow and track default to a full shot (REFERENCE.md §3: they widen tight shots)
FOLLOW_TRACK_SHOT = "fullShot"

SETUP = tuple(V.SETUP_FIELDS)  # camera_angle, shot_size, subject_view, subject_framing
_COL, _ROW = M.FRAMING_COL, M.FRAMING_ROW
_CELL = {cell: i for i, cell in enumerate(M.FRAMING_CELL.values())}
#: view -> position on the 45-degree ring of azimuths (0 = front, +1 = +45 deg, ...)
_RING = np.array([int(round(M.VIEW_AZIMUTH[v] / (np.pi / 4))) % 8 for v in V.SUBJECT_VIEWS])
_RING_TO_VIEW = np.argsort(_RING)
_BACKISH = np.array([v in M.FOLLOW_VIEWS for v in V.SUBJECT_VIEWS])
_FRONTBACK = np.array([v not in M.TRACK_VIEWS for v in V.SUBJECT_VIEWS])  # track cannot start here


@dataclass(frozen=True)
class MoveRule:
    step: str | None  # "shot", "angle", "view", "col", "row" or None
    sign: int  # +1 / -1 along the stepped field (shot: + = wider; angle: + = higher;
    # view: + = azimuth grows; col: + = subject further right in frame; row: + = up)
    keep: tuple[str, ...]  # setup fields that must stay
    mode: str
    direction: str


_ALL = SETUP
MOVE_RULES: dict[str, MoveRule] = {
    "static": MoveRule(None, 0, _ALL, "rotation", "none"),
    "follow": MoveRule(None, 0, _ALL, "transition", "forward"),
    "track": MoveRule(None, 0, _ALL, "transition", "left"),  # side decided per sample
    "dollyIn": MoveRule("shot", -1, ("camera_angle", "subject_view"), "transition", "forward"),
    "dollyOut": MoveRule("shot", +1, ("camera_angle", "subject_view"), "transition", "backward"),
    "panLeft": MoveRule("col", +1, ("camera_angle", "shot_size", "subject_view"), "rotation", "left"),
    "panRight": MoveRule("col", -1, ("camera_angle", "shot_size", "subject_view"), "rotation", "right"),
    "tiltUp": MoveRule("row", -1, ("camera_angle", "shot_size", "subject_view"), "rotation", "up"),
    "tiltDown": MoveRule("row", +1, ("camera_angle", "shot_size", "subject_view"), "rotation", "down"),
    "truckLeft": MoveRule("col", +1, ("camera_angle", "shot_size", "subject_view"), "transition", "left"),
    "truckRight": MoveRule("col", -1, ("camera_angle", "shot_size", "subject_view"), "transition", "right"),
    "pedestalUp": MoveRule("row", -1, ("camera_angle", "shot_size", "subject_view"), "transition", "up"),
    "pedestalDown": MoveRule("row", +1, ("camera_angle", "shot_size", "subject_view"), "transition", "down"),
    # arcLeft carries the camera to its own left: its azimuth in the subject frame shrinks
    "arcLeft": MoveRule("view", -1, ("camera_angle", "shot_size", "subject_framing"), "arc", "left"),
    "arcRight": MoveRule("view", +1, ("camera_angle", "shot_size", "subject_framing"), "arc", "right"),
    "craneUp": MoveRule("angle", +1, ("shot_size", "subject_view", "subject_framing"), "arc", "up"),
    "craneDown": MoveRule("angle", -1, ("shot_size", "subject_view", "subject_framing"), "arc", "down"),
    "dollyOutZoomIn": MoveRule(None, 0, _ALL, "transition", "backward"),
    "dollyInZoomOut": MoveRule(None, 0, _ALL, "transition", "forward"),
    "dutchLeft": MoveRule(None, 0, _ALL, "rotation", "left"),
    "dutchRight": MoveRule(None, 0, _ALL, "rotation", "right"),
    "zoomIn": MoveRule("shot", -1, ("camera_angle", "subject_view", "subject_framing"), "rotation", "forward"),
    "zoomOut": MoveRule("shot", +1, ("camera_angle", "subject_view", "subject_framing"), "rotation", "backward"),
}
assert tuple(MOVE_RULES) == V.MOVEMENT_TYPES

#: movements whose end is the start shifted by the scale of the move (dutch roll, dolly-zoom)
DUTCH_DEG_BY_SCALE = (10.0, 20.0, 30.0, 45.0)
DOLLY_ZOOM_RATIO_BY_SCALE = (1.3, 1.6, 1.9, 2.2)
#: easing families the compiler may draw for a speed class (with an rng); the first is the
#: default of ``meaning.SPEED_EASING``
SPEED_EASING_CHOICES = {
    "slowToFast": ("easeInQuad", "easeInSine", "easeInCubic", "easeInQuart", "easeInCirc", "easeInExpo"),
    "fastToSlow": ("easeOutQuad", "easeOutSine", "easeOutCubic", "easeOutQuart", "easeOutCirc", "easeOutExpo"),
    "smoothStartStop": ("easeInOutSine", "easeInOutQuad", "easeInOutCubic", "smooth", "handHeld"),
    "constant": ("linear",),
}
assert all(SPEED_EASING_CHOICES[k][0] == v for k, v in M.SPEED_EASING.items())
#: probability that a compiled shot gets an acceleration limit, and its range (heights/s^2)
MAX_ACCEL_PROB = 0.2
MAX_ACCEL_RANGE = (2.0, 8.0)

_MT = V.MOVEMENT_INDEX
_FIELD_OF_STEP = {"shot": "shot_size", "angle": "camera_angle", "view": "subject_view",
                  "col": "subject_framing", "row": "subject_framing"}
_CONTRA = {"shot_size": "shot_size_contradiction", "camera_angle": "camera_angle_contradiction",
           "subject_view": "subject_view_contradiction", "subject_framing": "subject_framing_contradiction"}


@dataclass
class CompiledBatch:
    instruction: InstructionBatch
    valid: np.ndarray  # (B,) bool
    reason: np.ndarray  # (B,) int into REJECT_REASONS
    resolved_codes: dict[str, np.ndarray]  # 10 dotted keys, (B,) int, every field filled

    def reason_counts(self) -> dict[str, int]:
        return {r: int(np.sum(self.reason == i)) for i, r in enumerate(REJECT_REASONS) if np.any(self.reason == i)}


def _idx(field: str, value: str) -> int:
    return V.SETUP_FIELDS[field].index(value) if field in V.SETUP_FIELDS else V.MOVEMENT_FIELDS[field].index(value)


def _step_framing(fr, axis, k):
    """Framing codes ``fr`` shifted by ``k`` cells along ``axis`` ('col'/'row'); -1 where the
    result is no cell. Reaching an outer column (row) drops the other axis (outer framings
    have no top/bottom variant)."""
    col, row = _COL[fr].copy(), _ROW[fr].copy()
    if axis == "col":
        col = col + k
        row = np.where(np.abs(col) == 2, 0, row)
    else:
        row = row + k
        col = np.where(np.abs(row) == 2, 0, col)
    lut = np.full((7, 7), -1)
    for (c, r), i in _CELL.items():
        lut[c + 3, r + 3] = i
    ok = (np.abs(col) <= 3) & (np.abs(row) <= 3)
    out = np.where(ok, lut[np.clip(col + 3, 0, 6), np.clip(row + 3, 0, 6)], -1)
    return out


def _step(field_step, values, k):
    """Step codes ``values`` by ``k`` along a stepped field; -1 where out of range."""
    if field_step in ("shot", "angle"):
        n = len(V.SHOT_SIZES) if field_step == "shot" else len(V.CAMERA_ANGLES)
        out = values + k
        return np.where((out >= 0) & (out < n), out, -1)
    if field_step == "view":
        return _RING_TO_VIEW[(_RING[values] + k) % 8]
    return _step_framing(values, field_step, k)


def _progress(field_step, a, b, sign):
    """Signed number of steps from codes ``a`` to ``b`` in the movement's direction (>0 =
    consistent); for framing also whether the other axis is kept."""
    if field_step in ("shot", "angle"):
        return (b - a) * sign, np.ones(len(a), bool)
    if field_step == "view":
        k = ((_RING[b] - _RING[a]) * sign) % 8
        return np.where(k <= 4, k, -1), np.ones(len(a), bool)
    main, other = (_COL, _ROW) if field_step == "col" else (_ROW, _COL)
    steps = (main[b] - main[a]) * sign
    # an outer end drops the other axis, unless the start is outer on it (outerLeft ->
    # outerBottom is a pan and a tilt, not one step of either)
    keep_other = (other[b] == other[a]) | ((np.abs(main[b]) == 2) & (np.abs(other[a]) < 2))
    return steps, keep_other


def compile_codes(codes: dict[str, np.ndarray], moving, rng: np.random.Generator | None = None) -> CompiledBatch:
    """Compile B high-level descriptions at once.

    ``codes``: the 10 dotted high-level keys (``HIGH_LEVEL_FIELDS`` order) -> (B,) int
    indices into each field's vocabulary, -1 = unspecified (missing keys = unspecified).
    ``moving``: (B,) bool, the subject moves. ``rng``: draws the free low-level choices
    (easing within the speed class, track side, dutch / dolly-zoom amount, acceleration
    limit); ``None`` gives the documented defaults.

    Returns a ``CompiledBatch``; rejected rows still hold a filled instruction (not to be
    simulated)."""
    b = len(np.asarray(moving).reshape(-1))
    moving = np.broadcast_to(np.asarray(moving, bool), (b,))
    c = {k: np.asarray(codes.get(k, np.full(b, -1)), int).reshape(-1).copy() for k in HIGH_KEYS}
    for k, arr in c.items():
        section, f = k.split(".")
        n = len(V.field_values(section, f))
        if len(arr) != b or np.any((arr < -1) | (arr >= n)):
            raise InputError(f"compile_codes: {k} must be (B,) = ({b},) codes in -1..{n - 1}")
    reason = np.zeros(b, int)

    def reject(mask, name):
        nonlocal reason
        reason = np.where((reason == 0) & mask, _R[name], reason)

    ini = {f: c[f"initial.{f}"] for f in SETUP}
    fin = {f: c[f"final.{f}"] for f in SETUP}
    mt, sp = c["movement.type"], c["movement.speed"]
    generic = {f: np.where(ini[f] >= 0, ini[f], _idx(f, DEFAULTS[f])) for f in SETUP}

    # 1. infer a movement from the final setup where none is given
    unspec = mt < 0
    d_shot = (fin["shot_size"] >= 0) & (fin["shot_size"] != generic["shot_size"])
    d_view = (fin["subject_view"] >= 0) & (fin["subject_view"] != generic["subject_view"])
    d_angle = (fin["camera_angle"] >= 0) & (fin["camera_angle"] != generic["camera_angle"])
    d_fr = (fin["subject_framing"] >= 0) & (fin["subject_framing"] != generic["subject_framing"])
    n_diff = d_shot.astype(int) + d_view + d_angle
    reject(unspec & (n_diff > 1), "ambiguous_movement")
    ring_k = (_RING[np.maximum(fin["subject_view"], 0)] - _RING[generic["subject_view"]]) % 8
    dcol = _COL[np.maximum(fin["subject_framing"], 0)] - _COL[generic["subject_framing"]]
    drow = _ROW[np.maximum(fin["subject_framing"], 0)] - _ROW[generic["subject_framing"]]
    inferred = np.select(
        [d_shot & (fin["shot_size"] < generic["shot_size"]), d_shot,
         d_view & (ring_k >= 4), d_view,
         d_angle & (fin["camera_angle"] > generic["camera_angle"]), d_angle,
         d_fr & (dcol > 0), d_fr & (dcol < 0), d_fr & (drow < 0), d_fr & (drow > 0)],
        [_MT["dollyIn"], _MT["dollyOut"], _MT["arcLeft"], _MT["arcRight"], _MT["craneUp"],
         _MT["craneDown"], _MT["panLeft"], _MT["panRight"], _MT["tiltUp"], _MT["tiltDown"]],
        _MT["static"],
    )
    mt = np.where(unspec, inferred, mt)
    sp = np.where(sp < 0, _idx("speed", DEFAULTS["speed"]), sp)

    # 2. movement-specific initial defaults, then the generic ones
    is_follow, is_track = mt == _MT["follow"], mt == _MT["track"]
    reject((is_follow | is_track) & ~moving, "needs_moving_subject")
    track_left = np.ones(b, bool) if rng is None else rng.random(b) < 0.5
    side_view = np.where(track_left, _idx("subject_view", "left"), _idx("subject_view", "right"))
    for f, follow_v, track_v in (
        ("subject_view", _idx("subject_view", "back"), side_view),
        ("camera_angle", _idx("camera_angle", "eye"), _idx("camera_angle", "eye")),
        ("shot_size", _idx("shot_size", FOLLOW_TRACK_SHOT), _idx("shot_size", FOLLOW_TRACK_SHOT)),
    ):
        ini[f] = np.where((ini[f] < 0) & is_follow, follow_v, ini[f])
        ini[f] = np.where((ini[f] < 0) & is_track, track_v, ini[f])
    reject(is_follow & ~_BACKISH[np.maximum(ini["subject_view"], 0)] & (ini["subject_view"] >= 0), "initial_view_contradiction")
    reject(is_track & _FRONTBACK[np.maximum(ini["subject_view"], 0)] & (ini["subject_view"] >= 0), "initial_view_contradiction")
    # a given final field of the stepped kind with no initial: step it back
    for name, rule in MOVE_RULES.items():
        if rule.step is None:
            continue
        f = _FIELD_OF_STEP[rule.step]
        sel = (mt == _MT[name]) & (ini[f] < 0) & (fin[f] >= 0)
        if np.any(sel):
            back = _step(rule.step, np.maximum(fin[f], 0), -rule.sign)
            ini[f] = np.where(sel & (back >= 0), back, ini[f])
    for f in SETUP:
        ini[f] = np.where(ini[f] < 0, _idx(f, DEFAULTS[f]), ini[f])

    # 3. the end setup and its checks
    out_fin = {f: ini[f].copy() for f in SETUP}
    steps = np.zeros(b, int)
    for name, rule in MOVE_RULES.items():
        sel = mt == _MT[name]
        if not np.any(sel):
            continue
        for f in rule.keep:
            if rule.step in ("col", "row") and f == "subject_framing":
                continue
            bad = sel & (fin[f] >= 0) & (fin[f] != ini[f])
            reject(bad, _CONTRA[f])
        if rule.step is None:
            # fields neither kept nor stepped (none here) would be free
            continue
        f = _FIELD_OF_STEP[rule.step]
        given = sel & (fin[f] >= 0)
        k, keep_other = _progress(rule.step, ini[f], np.maximum(fin[f], 0), rule.sign)
        reject(given & ((k <= 0) | ~keep_other), _CONTRA[f])
        nxt = _step(rule.step, ini[f], rule.sign)
        reject(sel & ~given & (nxt < 0), "beyond_range")
        stepped = np.where(given, np.maximum(fin[f], 0), np.where(nxt >= 0, nxt, ini[f]))
        out_fin[f] = np.where(sel, stepped, out_fin[f])
        steps = np.where(sel, np.where(given, np.maximum(k, 1), 1), steps)
        # free framing for shot / view / angle steps: a given final framing is kept
        if rule.step in ("shot", "view", "angle") and "subject_framing" not in rule.keep:
            fr_given = sel & (fin["subject_framing"] >= 0)
            out_fin["subject_framing"] = np.where(fr_given, fin["subject_framing"], out_fin["subject_framing"])
    # tilting down from a bird's-eye view would turn the camera past straight down
    reject((mt == _MT["tiltDown"]) & (ini["camera_angle"] == _idx("camera_angle", "birdsEye")), "beyond_range")
    # from a bird's-eye view a pedestal moves along the line of sight (a dolly)
    reject(np.isin(mt, [_MT["pedestalUp"], _MT["pedestalDown"]]) & (ini["camera_angle"] == _idx("camera_angle", "birdsEye")), "beyond_range")
    # pedestalDown from a low angle would go below the ground
    reject((mt == _MT["pedestalDown"]) & (ini["camera_angle"] == _idx("camera_angle", "low")), "beyond_range")

    # 4. low-level fields
    modes = np.array([V.MOVEMENT_MODES.index(MOVE_RULES[m].mode) for m in V.MOVEMENT_TYPES])[mt]
    dirs = np.array([DIRECTION_VALUES.index(MOVE_RULES[m].direction) for m in V.MOVEMENT_TYPES])[mt]
    # track: the camera on the subject's left (+X) sees it walk to the frame's left
    on_left = np.isin(_RING[ini["subject_view"]], (1, 2, 3))
    dirs = np.where(is_track, np.where(on_left, DIRECTION_VALUES.index("left"), DIRECTION_VALUES.index("right")), dirs)
    scale_free = np.isin(mt, [_MT[m] for m in ("dutchLeft", "dutchRight", "dollyOutZoomIn", "dollyInZoomOut")])
    drawn_scale = np.full(b, 1) if rng is None else rng.integers(0, 4, b)
    scale = np.where(scale_free, drawn_scale, np.clip(steps - 1, 0, 3))
    # a dolly-zoom with the subject mostly out of frame stays small (wide lenses stretch
    # off-axis subjects, so their size cannot be held over a large change)
    dz_outer = np.isin(mt, [_MT["dollyOutZoomIn"], _MT["dollyInZoomOut"]]) & (
        (np.abs(_COL[ini["subject_framing"]]) == 2) | (np.abs(_ROW[ini["subject_framing"]]) == 2))
    scale = np.where(dz_outer, 0, scale)
    speed_names = np.array(V.MOVEMENT_SPEEDS)
    easing = np.zeros(b, int)
    for s_i, s_name in enumerate(V.MOVEMENT_SPEEDS):
        sel = sp == s_i
        choices = np.array([V.EASINGS.index(e) for e in SPEED_EASING_CHOICES[s_name]])
        pick = np.zeros(b, int) if rng is None else rng.integers(0, len(choices), b)
        easing = np.where(sel, choices[pick], easing)
    del speed_names
    is_arc = modes == V.MOVEMENT_MODES.index("arc")
    interpolation = np.where(is_arc, V.INTERPOLATIONS.index("subjectAware"), V.INTERPOLATIONS.index("linear"))
    # alpha that makes the paper's bulge follow a circle of the arc's angle (docs/simulator.md)
    arc_angle = np.where(mt == _MT["arcLeft"], steps * np.pi / 4, 0.0)
    arc_angle = np.where(mt == _MT["arcRight"], steps * np.pi / 4, arc_angle)
    el = np.array(list(M.ANGLE_ELEVATION_DEG.values()))
    crane = np.isin(mt, [_MT["craneUp"], _MT["craneDown"]])
    arc_angle = np.where(crane, np.radians(np.abs(el[out_fin["camera_angle"]] - el[ini["camera_angle"]])), arc_angle)
    alpha = np.where(is_arc, 2.0 * (1.0 / np.cos(np.minimum(arc_angle, 0.95 * np.pi) / 2) - 1.0), 0.0)
    static_location = modes == V.MOVEMENT_MODES.index("rotation")
    static_distance = is_arc | is_follow | is_track
    outer = (np.abs(_COL[ini["subject_framing"]]) == 2) | (np.abs(_ROW[ini["subject_framing"]]) == 2)
    outer |= (np.abs(_COL[out_fin["subject_framing"]]) == 2) | (np.abs(_ROW[out_fin["subject_framing"]]) == 2)
    visibility = (mt != _MT["static"]) & ~outer
    if rng is None:
        max_acc = np.full(b, np.inf)
    else:
        lim = rng.random(b) < MAX_ACCEL_PROB
        max_acc = np.where(lim, rng.uniform(*MAX_ACCEL_RANGE, b), np.inf)
    dutch = np.where(mt == _MT["dutchLeft"], np.array(DUTCH_DEG_BY_SCALE)[scale], 0.0)
    dutch = np.where(mt == _MT["dutchRight"], -np.array(DUTCH_DEG_BY_SCALE)[scale], dutch)
    zoom = np.where(np.isin(mt, [_MT["zoomIn"], _MT["dollyOutZoomIn"]]), 1, 0)
    zoom = np.where(np.isin(mt, [_MT["zoomOut"], _MT["dollyInZoomOut"]]), 2, zoom)
    ratio = np.ones(b)
    ratio = np.where(mt == _MT["dollyOutZoomIn"], np.array(DOLLY_ZOOM_RATIO_BY_SCALE)[scale], ratio)
    ratio = np.where(mt == _MT["dollyInZoomOut"], 1.0 / np.array(DOLLY_ZOOM_RATIO_BY_SCALE)[scale], ratio)

    resolved = {f"initial.{f}": ini[f] for f in SETUP}
    resolved.update({"movement.type": mt, "movement.speed": sp})
    resolved.update({f"final.{f}": out_fin[f] for f in SETUP})
    resolved = {k: resolved[k].astype(np.int64) for k in HIGH_KEYS}
    batch = InstructionBatch(
        codes=resolved, mode=modes, direction=dirs, scale=scale, easing=easing,
        interpolation=interpolation, alpha=alpha, static_location=static_location,
        static_distance=static_distance, all_frames_visibility=visibility,
        max_acceleration=max_acc, dutch_angle_deg=dutch, zoom=zoom, dolly_zoom_ratio=ratio,
    )
    return CompiledBatch(batch, reason == 0, reason, {k: v.copy() for k, v in resolved.items()})


# --- one shot ----------------------------------------------------------------------------

_RULE_TEXT = {
    ("shot", -1): "ends on a tighter shot than it starts", ("shot", 1): "ends on a wider shot than it starts",
    ("angle", 1): "ends on a higher angle than it starts", ("angle", -1): "ends on a lower angle than it starts",
    ("view", -1): "carries the camera to its left round the subject (at most half a turn)",
    ("view", 1): "carries the camera to its right round the subject (at most half a turn)",
    ("col", 1): "moves the subject towards the right of the frame, on the same row",
    ("col", -1): "moves the subject towards the left of the frame, on the same row",
    ("row", -1): "moves the subject down the frame, in the same column",
    ("row", 1): "moves the subject up the frame, in the same column",
}


def shot_codes(shot: Shot) -> dict[str, np.ndarray]:
    """The 10 high-level codes (1,) of one SCD (-1 = unspecified)."""
    out = {}
    for section, f in V.HIGH_LEVEL_FIELDS:
        v = shot.get(section, f)
        out[V.field_key(section, f)] = np.array([-1 if v is None else V.field_values(section, f).index(v)])
    return out


def _explain(reason: str, shot: Shot, resolved: dict[str, np.ndarray]) -> str:
    mt = V.MOVEMENT_TYPES[int(resolved["movement.type"][0])]
    given = shot.movement.type is not None
    what = f"movement.type {mt!r}" if given else f"the inferred movement {mt!r} (movement.type not given)"
    rule = MOVE_RULES[mt]
    ini = lambda f: V.SETUP_FIELDS[f][int(resolved[f"initial.{f}"][0])]
    if reason == "needs_moving_subject":
        return (f"{what} needs a moving subject, but subject.motion is static; give a subject motion "
                f"(one of {', '.join(V.SUBJECT_MOTIONS[1:])}) or another movement")
    if reason == "initial_view_contradiction":
        need = ("a back or three-quarter back view" if mt == "follow"
                else "a side or three-quarter front view (from behind it is a follow)")
        return f"{what} contradicts initial.subject_view {ini('subject_view')!r}: {mt} films the subject from {need}"
    if reason == "ambiguous_movement":
        return ("final changes more than one of shot_size, subject_view and camera_angle and movement.type "
                "is not given: name a movement (e.g. dollyIn, arcLeft, craneUp)")
    if reason == "beyond_range":
        f = _FIELD_OF_STEP.get(rule.step, "camera_angle")
        if mt == "tiltDown":
            return f"{what} contradicts initial.camera_angle 'birdsEye': the camera already looks nearly straight down"
        if mt.startswith("pedestal") and ini("camera_angle") == "birdsEye":
            return f"{what} contradicts initial.camera_angle 'birdsEye': looking straight down, a pedestal would be a dolly"
        if mt == "pedestalDown":
            return f"{what} contradicts initial.camera_angle 'low': the camera is already as low as the ground allows"
        return f"{what} cannot start from initial.{f} {ini(f)!r}: {rule.step and _RULE_TEXT[(rule.step, rule.sign)]}, and there is nothing beyond {ini(f)!r}"
    f = reason.removesuffix("_contradiction")
    fv = shot.get("final", f)
    if rule.step is not None and _FIELD_OF_STEP[rule.step] == f:
        why = f"{mt} {_RULE_TEXT[(rule.step, rule.sign)]}"
    else:
        why = f"{mt} keeps the {f.replace('_', ' ')}"
    return f"{what} contradicts final.{f} {fv!r} (initial.{f} is {ini(f)!r}): {why}"


def compile_shot(shot: Shot, moving: bool = False, rng: np.random.Generator | None = None) -> Instruction:
    """Compile one SCD. Raises ``InputError`` naming both fields of a contradiction (e.g.
    ``movement.type 'dollyIn' contradicts final.shot_size 'longShot'``)."""
    res = compile_codes(shot_codes(shot), np.array([bool(moving)]), rng)
    if not res.valid[0]:
        raise InputError(_explain(REJECT_REASONS[int(res.reason[0])], shot, res.resolved_codes))
    return res.instruction.instruction(0)
