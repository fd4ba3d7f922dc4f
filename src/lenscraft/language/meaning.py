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
    col, row = FRAMING_CELL[framing]
    half = np.asarray(roi_half_extent_ndc, float)
    out = np.zeros(2)
    for axis, cell in ((0, col), (1, row)):
        if abs(cell) == 1:
            out[axis] = cell * THIRDS_CENTER_NDC
        elif abs(cell) == 2:
            out[axis] = np.sign(cell) * (1.0 + OUTER_OVERSHOOT * half[axis])
    return out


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
