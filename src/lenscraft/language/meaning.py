"""What the words mean, geometrically (DESIGN.md §1 "What the words mean"): the one table
that the compiler, the simulator, the inspector and the tests all read.

Angles are in radians unless a name says ``_deg``. "Azimuth" is measured in the subject's
own frame: the camera stands in direction ``(sin az, 0, cos az)`` from the ROI centre, so
az = 0 is in front of the subject (its +Z side) and az = +pi/2 is on the subject's own left
(+X). "Elevation" is the angle of the camera above the horizontal plane through the ROI
centre, seen from that centre.
"""

from __future__ import annotations

import numpy as np

from lenscraft.language import vocabulary as V

# --- shot size: ROI = lerp(ABox, VBox, factor); the frame shows `scale` x the ROI --------
#: shot size -> (interpolation factor ABox->VBox, scale). Paper table "Shot Type Scaling".
SHOT_ROI: dict[str, tuple[float, float]] = {
    "extremeCloseUp": (0.0, 0.5),
    "closeUp": (0.0, 1.0),
    "mediumCloseUp": (0.25, 1.0),
    "mediumShot": (0.5, 1.0),
    "fullShot": (1.0, 1.0),
    "longShot": (1.0, 1.5),
    "veryLongShot": (1.0, 2.0),
    "extremeLongShot": (1.0, 3.0),
}
assert tuple(SHOT_ROI) == V.SHOT_SIZES


def target_occupancy(shot_size: str) -> float:
    """ROI occupancy of a shot size: 1 / scale (DESIGN.md §1)."""
    return 1.0 / SHOT_ROI[shot_size][1]


# --- vertical angle --------------------------------------------------------------------
#: angle -> elevation the compiler aims for (degrees). Low is "as low as the ground allows"
#: down to this value.
ANGLE_ELEVATION_DEG: dict[str, float] = {
    "low": -30.0, "eye": 0.0, "high": 35.0, "overhead": 65.0, "birdsEye": 85.0,
}
#: Elevation bins the inspector reads (degrees): eye within +-10, high 10..50,
#: overhead 50..80, birdsEye >= 80, low below -10 (or on the ground looking up, see
#: ``reads_as_low``).
EYE_BAND_DEG = 10.0
HIGH_MAX_DEG = 50.0
OVERHEAD_MAX_DEG = 80.0
assert tuple(ANGLE_ELEVATION_DEG) == V.CAMERA_ANGLES


def ground_clearance(subject_height) -> np.ndarray:
    """Lowest camera height (metres) for a subject of VBox height ``subject_height``: it
    scales with the subject, so an ant can be filmed at its own eye level (the reference's
    fixed 0.1 m floor is a known fault, REFERENCE.md §3)."""
    return 0.05 * np.asarray(subject_height, float)


def angle_from_elevation(elevation_deg, camera_height, subject_height) -> np.ndarray:
    """Vertical-angle index into ``CAMERA_ANGLES`` for elevations (...,) in degrees.

    A camera within 2 ground clearances of the ground and below the ROI centre by more
    than 2 degrees reads as ``low`` even when the elevation is shallower than -10: that is
    "as low as the ground allows" for wide shots of standing subjects."""
    e = np.asarray(elevation_deg, float)
    near_ground = np.asarray(camera_height) <= 2.0 * ground_clearance(subject_height) + 1e-9
    low = (e < -EYE_BAND_DEG) | ((e < -2.0) & near_ground)
    idx = np.select(
        [low, e <= EYE_BAND_DEG, e <= HIGH_MAX_DEG, e < OVERHEAD_MAX_DEG],
        [0, 1, 2, 3],
        4,
    )
    return idx


# --- subject view ----------------------------------------------------------------------
#: view -> azimuth of the camera in the subject's frame (radians).
VIEW_AZIMUTH: dict[str, float] = {
    "front": 0.0,
    "back": np.pi,
    "left": np.pi / 2,  # the subject's own left = its +X side
    "right": -np.pi / 2,
    "threeQuarterFrontLeft": np.pi / 4,
    "threeQuarterFrontRight": -np.pi / 4,
    "threeQuarterBackLeft": 3 * np.pi / 4,
    "threeQuarterBackRight": -3 * np.pi / 4,
}
assert tuple(VIEW_AZIMUTH) == V.SUBJECT_VIEWS


def view_from_azimuth(azimuth) -> np.ndarray:
    """Index into ``SUBJECT_VIEWS`` of the nearest view (45-degree sectors) for azimuths (...,)."""
    az = np.asarray(azimuth, float)
    table = np.array(list(VIEW_AZIMUTH.values()))
    diff = np.angle(np.exp(1j * (az[..., None] - table)))
    return np.argmin(np.abs(diff), axis=-1)


#: follow keeps behind a moving subject, track alongside it (DESIGN.md §1): the views each
#: may start from (the camera's place in the subject's frame), and the boundary between
#: them, as the angle between the subject's direction of travel and the direction from
#: the subject to the camera (0 = straight ahead of it, 180 = straight behind).
FOLLOW_VIEWS = ("back", "threeQuarterBackLeft", "threeQuarterBackRight")
TRACK_VIEWS = ("left", "right", "threeQuarterFrontLeft", "threeQuarterFrontRight")
BEHIND_MIN_DEG = 112.5


# --- framing ---------------------------------------------------------------------------
#: framing -> (column, row) with column -1 left / 0 centre / +1 right, row +1 top / -1 bottom;
#: outer* use +-2: the ROI centre beyond that edge of the frame.
FRAMING_CELL: dict[str, tuple[int, int]] = {
    "left": (-1, 0), "right": (1, 0), "top": (0, 1), "bottom": (0, -1), "center": (0, 0),
    "topLeft": (-1, 1), "topRight": (1, 1), "bottomLeft": (-1, -1), "bottomRight": (1, -1),
    "outerLeft": (-2, 0), "outerRight": (2, 0), "outerTop": (0, 2), "outerBottom": (0, -2),
}
assert tuple(FRAMING_CELL) == V.SUBJECT_FRAMINGS
#: NDC of the centres of the rule-of-thirds cells (the web simulator's +-2/3).
THIRDS_CENTER_NDC = 2.0 / 3.0
#: An outer framing puts the ROI centre this many ROI half-extents beyond the frame edge
#: (so about a quarter of the ROI stays visible).
OUTER_OVERSHOOT = 0.5


def framing_target_ndc(framing: str, roi_half_extent_ndc=(0.0, 0.0)) -> np.ndarray:
    """Target NDC (2,) of the ROI centre for a framing. Outer framings need the ROI's
    projected half extents (x, y) in NDC to place it mostly outside."""
    code = np.array(V.SUBJECT_FRAMINGS.index(framing))
    return framing_target_ndc_codes(code, np.asarray(roi_half_extent_ndc, float))


#: (column, row) of each framing code, in ``SUBJECT_FRAMINGS`` order
FRAMING_COL = np.array([FRAMING_CELL[f][0] for f in V.SUBJECT_FRAMINGS])
FRAMING_ROW = np.array([FRAMING_CELL[f][1] for f in V.SUBJECT_FRAMINGS])


def framing_target_ndc_codes(framing, half_extent) -> np.ndarray:
    """``framing_target_ndc`` batched: NDC targets (..., 2) of framing codes (...,) into
    ``SUBJECT_FRAMINGS`` given the ROI's projected half extents (..., 2)."""
    out = []
    for axis, cells in ((0, FRAMING_COL), (1, FRAMING_ROW)):
        c = cells[framing]
        v = np.where(np.abs(c) == 1, c * THIRDS_CENTER_NDC, 0.0)
        v = np.where(np.abs(c) == 2, np.sign(c) * (1.0 + OUTER_OVERSHOOT * half_extent[..., axis]), v)
        out.append(v)
    return np.stack(out, -1)


def framing_from_ndc(ndc) -> np.ndarray:
    """Index into ``SUBJECT_FRAMINGS`` of the cell holding an ROI centre at ``ndc`` (..., 2).
    Thirds at +-1/3; beyond +-1 on one axis (and inside on the other) reads as outer."""
    ndc = np.asarray(ndc, float)
    x, y = ndc[..., 0], ndc[..., 1]
    col = np.where(x < -1 / 3, -1, np.where(x > 1 / 3, 1, 0))
    row = np.where(y < -1 / 3, -1, np.where(y > 1 / 3, 1, 0))
    col = np.where(np.abs(x) > 1.0, 2 * np.sign(x), col).astype(int)
    row = np.where(np.abs(y) > 1.0, 2 * np.sign(y), row).astype(int)
    # outer on both axes: keep the axis that is further out
    both = (np.abs(col) == 2) & (np.abs(row) == 2)
    xfar = np.abs(x) >= np.abs(y)
    row = np.where(both & xfar, 0, row)
    col = np.where(both & ~xfar, 0, col)
    # outer on one axis: the other axis is ignored (outerLeft has no top/bottom variant)
    row = np.where(np.abs(col) == 2, 0, row)
    col = np.where(np.abs(row) == 2, 0, col)
    return _CELL_INDEX[col + 2, row + 2]


_CELL_INDEX = np.full((5, 5), -1, int)
for _i, (_c, _r) in enumerate(FRAMING_CELL.values()):
    _CELL_INDEX[_c + 2, _r + 2] = _i


# --- speed -----------------------------------------------------------------------------
#: speed class -> the easing the compiler uses by default (REFERENCE.md §3).
SPEED_EASING: dict[str, str] = {
    "slowToFast": "easeInQuad",
    "fastToSlow": "easeOutQuad",
    "smoothStartStop": "easeInOutSine",
    "constant": "linear",
}
assert set(SPEED_EASING) == set(V.MOVEMENT_SPEEDS)


def speed_class(series) -> np.ndarray:
    """Speed class (B,) index into MOVEMENT_SPEEDS of progress-like series (B, T) from the
    shape of their per-frame speed |d series / dt|; -1 where the series does not move.
    The one definition of the speed words: the inspector reads a measured channel with it,
    the simulator a planned progress.

    Centroid of the speed over normalized time t in [0, 1]: > 7/12 slowToFast (easeInQuad
    gives 2/3), < 5/12 fastToSlow; otherwise the share of the motion in t in [1/4, 3/4]:
    > 0.6 smoothStartStop (a sine ease gives 0.71, linear 0.5), else constant."""
    series = np.asarray(series, float)
    t = series.shape[1]
    speed = np.abs(np.diff(series, axis=1))  # (B, T-1)
    total = speed.sum(-1)
    w = speed / np.maximum(total, 1e-300)[:, None]
    lo = np.arange(t - 1) / (t - 1)
    hi = lo + 1.0 / (t - 1)
    centroid = np.sum(w * 0.5 * (lo + hi), -1)
    middle = np.clip(np.minimum(hi, 0.75) - np.maximum(lo, 0.25), 0, None) * (t - 1)
    mid_share = np.sum(w * middle, -1)
    code = {s: i for i, s in enumerate(V.MOVEMENT_SPEEDS)}
    out = np.select(
        [centroid > 7 / 12, centroid < 5 / 12, mid_share > 0.6],
        [code["slowToFast"], code["fastToSlow"], code["smoothStartStop"]],
        code["constant"],
    )
    return np.where(total > 1e-9, out, -1)


# --- shot language v2: pace, amount, duration, style (DESIGN.md §6) ----------------------
#
# Pace is the *mean* speed of a move over its segment (so amount / pace = duration, and
# ``movement.speed`` only shapes the profile around that mean). Translations scale with
# the subject: a pace is so many subject lengths a second, the length being the VBox's
# largest extent (``subject_length``), so a slow dolly past an ant moves millimetres a
# second and past a building metres. Turns of the camera (pan, tilt, roll) do not scale:
# what judders is the image's angular speed. Orbits are angles round the subject, so they
# do not scale either.
#
# Where the normal paces come from:
# - dolly / truck / pedestal, 0.34 subject lengths/s = 0.6 m/s filming a 1.75 m person:
#   a dolly grip pushes at a slow walk (a brisk walk is ~1.4 m/s); camera-operator
#   guides put a "normal" push-in on a person at 0.3-1 m/s. With the default
#   smoothStartStop profile (peak = pi/2 x mean) the peak is 0.94 m/s; fast (x2) peaks at
#   1.9 m/s, the speed of a dolly chasing a walking actor.
# - pan / tilt, 15 deg/s: the 24 fps judder tables (RED's and ARRI's "pan speed" guides)
#   put the strobing limit for a ~35 mm lens at an object crossing the frame in about 5-7
#   s, i.e. 7-20 deg/s of horizontal view; 15 deg/s is mid-range. Peak at normal <= 30
#   deg/s (slowToFast, the steepest default profile, peaks at 2 x mean).
# - arc 10 deg/s: a circular track round a person at 3 m driven at the dolly's 0.5 m/s.
# - crane 8 deg/s: a jib arm of ~3 m rising at ~0.4 m/s at its tip.
# - roll 8 deg/s: dutch moves are slow reveals in practice.
# - zoom: the focal length doubles in 3 s (log rate ln 2 / 3 per s), a servo zoom's
#   normal rocker speed on broadcast lenses (a full 10x range in ~10 s).
#: pace -> multiplier of the normal pace
PACE_FACTOR: dict[str, float] = {"slow": 0.5, "normal": 1.0, "fast": 2.0}
assert tuple(PACE_FACTOR) == V.PACES
#: factor -> pace word (the inverse of PACE_FACTOR)
PACE_OF_FACTOR: dict[float, str] = {v: k for k, v in PACE_FACTOR.items()}


def nearest_pace(factor) -> np.ndarray:
    """Index (...,) into ``PACES`` of the pace whose factor is nearest, in log, to
    ``factor`` (...,) times the normal pace: slow below sqrt(0.5), fast above sqrt(2)."""
    logs = np.log([PACE_FACTOR[p] for p in V.PACES])
    f = np.log(np.maximum(np.asarray(factor, float), 1e-9))
    return np.argmin(np.abs(f[..., None] - logs), -1)
#: axis -> normal pace: subject lengths/s (translations), deg/s (turns and orbits), or
#: natural-log focal ratio per second (focal)
NORMAL_PACE: dict[str, float] = {
    "forward": 0.34, "lateral": 0.34, "vertical": 0.34,
    "azimuth": 10.0, "elevation": 8.0, "yaw": 15.0, "pitch": 15.0, "roll": 8.0,
    "focal": float(np.log(2.0) / 3.0),
}
#: the length translations scale with, for a subject of that VBox size (w, h, d) (..., 3)
REFERENCE_LENGTH_M = 1.75  # a standing person: the scale the pace sources quote


def subject_length(size) -> np.ndarray:
    """The length (metres) translation paces scale with: the VBox's largest extent."""
    return np.asarray(size, float).max(-1)


def pace_speed(axis: str, pace: str, size=(0.5, REFERENCE_LENGTH_M, 0.3)) -> np.ndarray:
    """Mean speed of a move on ``axis`` at ``pace`` around a subject of VBox ``size``:
    m/s for translations, deg/s for turns and orbits, log focal ratio per second for zoom."""
    v = NORMAL_PACE[axis] * PACE_FACTOR[pace]
    if V.AXIS_UNIT[axis] == "distance":
        return v * subject_length(size)
    return np.asarray(v, float)


#: Amount words per axis kind, strictly increasing. Translations are a fraction of the
#: camera-to-subject distance at the segment's start (a "small push in" closes a quarter
#: of the gap; "large" 80% of it); turns are degrees (pan/tilt: a slight reframe is 10
#: deg, a large pan 60; "full" a whole turn); orbits degrees round the subject (the v1
#: compiler's arc step is 45 = medium); roll degrees (v1's dutch scales 10..45); zoom the
#: focal ratio (v1's dolly-zoom ratios 1.3..2.2).
AMOUNT: dict[str, dict[str, float]] = {
    "distance_ratio": {"slight": 0.1, "small": 0.25, "medium": 0.5, "large": 0.8},
    "angle_deg": {"slight": 10.0, "small": 20.0, "medium": 35.0, "large": 60.0, "full": 360.0},
    "orbit_deg": {"slight": 15.0, "small": 30.0, "medium": 45.0, "large": 90.0, "full": 360.0},
    "elevation_deg": {"slight": 8.0, "small": 15.0, "medium": 25.0, "large": 40.0},
    "roll_deg": {"slight": 5.0, "small": 10.0, "medium": 20.0, "large": 30.0},
    "zoom_ratio": {"slight": 1.15, "small": 1.3, "medium": 1.6, "large": 2.2},
}
for _table in AMOUNT.values():
    assert list(_table.values()) == sorted(_table.values()) and set(_table) <= set(V.AMOUNT_WORDS)
#: axis -> the row of ``AMOUNT`` its words read from
AXIS_AMOUNT: dict[str, str] = {
    "forward": "distance_ratio", "lateral": "distance_ratio", "vertical": "distance_ratio",
    "azimuth": "orbit_deg", "elevation": "elevation_deg", "yaw": "angle_deg",
    "pitch": "angle_deg", "roll": "roll_deg", "focal": "zoom_ratio",
}
#: what a segment moves when neither an amount, a duration nor a final setup says
DEFAULT_AMOUNT = "medium"
#: a hold (static) or a ride (follow / track) has no amount: its duration when none is given
HOLD_S = 2.0
RIDE_S = 4.0
#: limits of a description (bad input beyond them, DESIGN.md §6)
MAX_SEGMENTS = 64
MAX_TOTAL_S = 600.0
MAX_ANGLE_DEG = 720.0

#: Camera styles: a seeded noise layer over the planned path. ``rot`` is the RMS angular
#: amplitude as a fraction of the vertical field of view (so a close-up shakes as much on
#: screen as a wide shot), ``pos`` the RMS position amplitude as a fraction of the
#: camera-to-subject distance, ``band_hz`` the frequency band of the noise.
#: Steadicam: a slow float (an operator's body sway through the arm, ~0.3-1 Hz);
#: hand-held: breathing and steps (1-4 Hz, Cinemachine's "Handheld_normal" profiles sit
#: at ~1-3 Hz); shaky: a running operator or found footage (3-10 Hz, 4x the hand-held
#: amplitude).
STYLE: dict[str, dict] = {
    "locked": {"rot": 0.0, "pos": 0.0, "band_hz": (0.0, 0.0)},
    "steadicam": {"rot": 0.004, "pos": 0.002, "band_hz": (0.3, 1.0)},
    "handheld": {"rot": 0.012, "pos": 0.004, "band_hz": (1.0, 4.0)},
    "shaky": {"rot": 0.04, "pos": 0.01, "band_hz": (3.0, 10.0)},
}
assert tuple(STYLE) == V.STYLES
