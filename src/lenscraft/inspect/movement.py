"""Per-shot readings: the movement type and the speed class of a camera path.

The movement is read from the camera alone (position, rotation, focal length) and, when
there is one, the subject's box: nothing the simulator knows and a camera file does not
hold. The words are those of DESIGN.md §1, named from the camera's own point of view.
Every channel is a change from the first to the last frame in radian-like units, so that
channels compare: angles in radians, focal length and distance as log ratios, travel as a
fraction of the camera's distance to the subject (or of ``Thresholds.scene_distance``
without a subject).

1. **Standing still** (the camera's excursion is below ``fixed_position``): the largest of
   zoom (log focal length), pan and tilt — turns about the camera's own frame-0 Y and X
   axes (accumulated frame to frame, so well defined looking straight down) — and roll,
   the turn about its view axis as far as the horizon tilts with it (views within 1 degree
   of vertical have no horizon: the turn about the view axis); positive = left, up,
   up-vector leaning left. With a subject, a turning camera's pan and tilt are read
   from how the subject point moves across its view (so a turn that merely follows a
   moving subject is not a pan and does not hide a zoom); for a static subject that is the
   turn itself. Nothing above ``static``: ``static`` (or a pan/tilt following the subject).
2. **Travelling with a subject** — relative to the point P (the frame-0 measured ROI
   centre, carried with the subject), in the subject's own frame (so an orbit is a change
   of view, as DESIGN.md defines views), or in the world when the camera travels less than
   a quarter as far there (a camera sliding past a moving subject); for a static subject
   the two are one:
   - *without turning* (in that frame; a turn below ``turn_with`` of the angle travelled
     round P, or below ``turn_on_line`` of it on a path bowing less than
     ``straight_path``): a straight move. Along the sight line to P within ``dolly_cone``
     is a dolly; otherwise the largest of its travel towards P, along its own frame-0 X
     (truck) and along world Y (pedestal);
   - *turning*: a move round P — the largest of log distance (dolly), orbit angle about
     the vertical through P (arc; counted only as far as the camera turns with it, so a
     path passing over P does not read as an orbit) and elevation seen from P (crane);
   - distance and focal length changing in the same log direction, the zoom at least
     ``dolly_zoom`` of the distance change, is a dolly-zoom (other focal changes of a
     travelling camera are lens adjustments: a zoom is made from a fixed point);
   - a moving subject that the camera travels with (relative pose nearly fixed while the
     subject travels, with or without the subject's turns, neither that excursion nor a
     relative channel above ``relative_move``) is ``follow`` when the camera is behind the
     subject's direction of travel (on average more than ``meaning.BEHIND_MIN_DEG`` from
     it, the boundary between ``meaning.FOLLOW_VIEWS`` and ``TRACK_VIEWS``) and ``track``
     otherwise.
3. **Travelling without a subject**: the largest of its travel along its own view (dolly),
   frame-0 X (truck) and world Y (pedestal); dolly and zoom against each other make a
   dolly-zoom. Arcs and cranes need a subject to be told from trucks and pedestals.

The speed class comes from the profile of the chosen channel's per-frame speed: its time
centroid (late = ``slowToFast``, early = ``fastToSlow``) and, when centred, the share of
the motion in the middle half of the shot (``smoothStartStop`` above the midpoint between
linear's 0.5 and a sine ease's 0.71, else ``constant``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from lenscraft.geometry.rotations import camera_axes, quat_to_matrix, yaw_pitch_roll
from lenscraft.inspect.frames import SubjectArrays
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V

MT = V.MOVEMENT_INDEX
SPEED = {name: i for i, name in enumerate(V.MOVEMENT_SPEEDS)}

#: channel series a speed class can be read from (``speed_channel`` indexes this)
CHANNELS = ("none", "zoom", "pan", "tilt", "roll", "travel", "orbit", "elevation", "path",
            "pan_view", "tilt_view")
_CH = {c: i for i, c in enumerate(CHANNELS)}
#: a shot whose view comes within 1 degree of straight up or down has no horizon: its
#: roll is read as the turn about the view axis
VERTICAL_VIEW = np.radians(89.0)


@dataclass(frozen=True)
class Thresholds:
    """Tolerances of the movement reading (radian-like units unless named otherwise).

    fixed_position: camera excursion / distance below which the camera stands still.
    static: largest channel below which nothing moved (0.01 rad = 0.57 deg, or 1% zoom).
    subject_moves: subject excursion / distance above which the subject travels.
    moves_with: the camera travels with the subject when its excursion relative to the
        subject is below this fraction of the subject's excursion ...
    relative_move: ... and neither that excursion (over the distance) nor any relative
        channel (distance, orbit, elevation) exceeds this.
    turn_with: a travelling camera turns (moves round the subject rather than trucking,
        pedestalling or dollying straight) when it turns by more than this fraction of the
        angle it travels round the subject, and by more than ``still_rotation``.
    still_rotation: turns below this (radians, 1.7 deg) count as none (hand-held shake).
    straight_path: a path bowing less than this fraction of its chord is straight (a 45 deg
        arc bows 10%, a 20 deg one 4.4%) ...
    turn_on_line: ... and on a straight path the move is straight (reframing on the way)
        unless the camera turns by this fraction of the angle travelled round P (a small
        crane or arc turns with its orbit, by about all of it).
    dolly_cone: a straight move within this angle (radians, 15 deg) of the sight line to
        the subject is a dolly.
    dolly_zoom: a dolly-zoom needs |log focal change| >= this fraction of |log distance change|.
    world_frame: a travelling camera is read in the world (not carried by a moving subject)
        when it travels less than this fraction as far in the world as relative to P.
    scene_distance: metres a translation is divided by when there is no subject.
    """

    fixed_position: float = 0.02
    static: float = 0.01
    subject_moves: float = 0.05
    moves_with: float = 0.35
    relative_move: float = 0.1
    turn_with: float = 0.25
    still_rotation: float = 0.03
    straight_path: float = 0.03
    turn_on_line: float = 0.75
    dolly_cone: float = np.radians(15.0)
    dolly_zoom: float = 0.5
    world_frame: float = 0.25
    scene_distance: float = 1.0


def _ends(x):
    """Change from the first to the last frame of (B, T, ...) arrays."""
    return x[:, -1] - x[:, 0]


def _excursion(x, scale):
    """Largest distance (B,) of points (B, T, 3) from their first frame, over ``scale`` (B,)."""
    return np.linalg.norm(x - x[:, :1], axis=-1).max(-1) / scale


def _pick(sign_positive, if_positive: str, if_negative: str):
    return np.where(sign_positive, MT[if_positive], MT[if_negative])


def _argmax_pick(values, types, channels):
    """Per row the type (B,) and channel (B,) of the largest of ``values`` (B, C)."""
    best = np.argmax(values, -1)
    return (np.take_along_axis(types, best[:, None], -1)[:, 0],
            np.take_along_axis(channels, best[:, None], -1)[:, 0], best)


def accumulated_rotation(matrices, frame: str = "local") -> np.ndarray:
    """Rotation accumulated frame to frame (B, T, 3) as rotation-vector components.

    ``matrices`` (B, T, 3, 3). ``frame="local"``: about the frame-0 body axes (each step
    R_k^T R_k+1 taken in the body frame, mapped to frame 0); ``"fixed"``: about the fixed
    axes of the space the matrices map into (steps R_k+1 R_k^T). Summing small steps keeps
    turns beyond 180 degrees and stays well defined looking straight down."""
    b, t = matrices.shape[:2]
    if frame == "local":
        steps = np.einsum("btji,btjk->btik", matrices[:, :-1], matrices[:, 1:])
    else:
        steps = np.einsum("btij,btkj->btik", matrices[:, 1:], matrices[:, :-1])
    rv = Rotation.from_matrix(steps.reshape(-1, 3, 3)).as_rotvec().reshape(b, t - 1, 3)
    if frame == "local":  # body-frame steps -> frame-0 axes
        to0 = np.einsum("bji,btjk->btik", matrices[:, 0], matrices[:, :-1])
        rv = np.einsum("btij,btj->bti", to0, rv)
    return np.concatenate([np.zeros((b, 1, 3)), np.cumsum(rv, 1)], 1)


def read_movement(position, rotation, focal_mm, subject: SubjectArrays | None,
                  roi_offset=None, thresholds: Thresholds = Thresholds()) -> dict:
    """Movement type and speed class of B shots.

    Parameters: ``position`` (B, T, 3), ``rotation`` (B, T, 4) world_from_camera xyzw,
    ``focal_mm`` (B, T), ``subject`` (SubjectArrays or None), ``roi_offset`` (B, 3) the
    subject-frame offset of the point the movement is measured about (default the VBox
    centre).

    Returns a dict: ``movement_type`` (B,) and ``movement_speed`` (B,) int codes into
    MOVEMENT_TYPES / MOVEMENT_SPEEDS (speed -1 for a static shot), ``speed_channel`` (B,)
    index into CHANNELS, and the channel values (each (B,)) the decision used.
    """
    th = thresholds
    world_from_cam = quat_to_matrix(rotation)  # (B, T, 3, 3)
    turn = accumulated_rotation(world_from_cam, "local")  # (B, T, 3): tilt, pan, roll
    # roll is the horizon's tilt (a pan about world +Y of a pitched camera has a local-Z
    # part but keeps the horizon level); looking nearly straight down there is no horizon,
    # and the turn about the view axis is the roll
    _, pitch, horizon_roll = yaw_pitch_roll(rotation)
    vertical_view = np.abs(pitch).max(-1, keepdims=True) > VERTICAL_VIEW
    horizon = np.unwrap(horizon_roll, axis=1) - horizon_roll[:, :1]
    # a roll is a turn about the view axis that also tilts the horizon: a camera panned
    # about its own Y axis while pitched tilts the horizon without turning about its view,
    # one panned about world +Y turns about its view without tilting the horizon
    agree = np.sign(horizon[:, -1:]) == np.sign(turn[:, -1:, 2])
    smaller = np.where(np.abs(horizon[:, -1:]) < np.abs(turn[:, -1:, 2]), horizon, turn[..., 2])
    roll = np.where(vertical_view, turn[..., 2], np.where(agree, smaller, 0.0 * horizon))
    series = {"zoom": np.log(focal_mm), "tilt": turn[..., 0], "pan": turn[..., 1],
              "roll": roll, "path": _path_length(position)}
    axes0 = camera_axes(rotation[:, 0])
    out = {"zoom": _ends(series["zoom"]), "pan": _ends(series["pan"]),
           "tilt": _ends(series["tilt"]), "roll": _ends(series["roll"])}

    anchor = None
    if subject is not None:
        offset = np.zeros((len(position), 3)) if roi_offset is None else np.asarray(roi_offset, float)
        anchor = subject.to_world(np.broadcast_to(offset[:, None], position.shape))  # (B, T, 3)
    still_type, still_channel = _standing_still(position, world_from_cam, anchor, series, out, th)
    if subject is None:
        moving = _travel_without_subject(position, axes0, series, out, th)
    else:
        moving = _travel_with_subject(position, world_from_cam, axes0, anchor, subject,
                                      series, out, th)
    fixed = out["camera_excursion"] < th.fixed_position
    mtype = np.where(fixed, still_type, moving[0])
    channel = np.where(fixed, still_channel, moving[1])
    channel = np.where(mtype == MT["static"], 0, channel)

    stacked = np.stack([np.zeros_like(series["zoom"])] + [series[c] for c in CHANNELS[1:]], 1)
    chosen = np.take_along_axis(stacked, channel[:, None, None], 1)[:, 0]  # (B, T)
    speed = np.where(mtype == MT["static"], -1, speed_class(chosen))
    return {"movement_type": mtype, "movement_speed": speed, "speed_channel": channel, **out}


def _standing_still(position, world_from_cam, anchor, series, out, th: Thresholds):
    """Type and channel (B,) for a camera that does not travel: zoom, pan, tilt, roll."""
    pan, tilt = out["pan"], out["tilt"]
    series["pan_view"], series["tilt_view"] = series["pan"], series["tilt"]
    turns = np.zeros(len(pan), bool)
    if anchor is not None:
        # where the subject point P is seen in the current view: a turn that keeps it in
        # place follows the subject; what a turning camera does besides moves P across the
        # view (a pan left moves it right, a tilt up moves it down). For a static subject
        # this is the turn itself; a camera that does not turn is not credited with the
        # subject walking across its view
        sight = np.einsum("btji,btj->bti", world_from_cam, anchor - position)
        across = np.unwrap(np.arctan2(sight[..., 0], -sight[..., 2]), axis=1)
        rise = np.arctan2(sight[..., 1], np.hypot(sight[..., 0], sight[..., 2]))
        pan_rel, tilt_rel = _ends(across), -_ends(rise)
        turns = np.hypot(pan, tilt) >= th.still_rotation
        pan = np.where(turns, pan_rel, pan)
        tilt = np.where(turns, tilt_rel, tilt)
        series["pan_view"], series["tilt_view"] = across, -rise
    values = np.abs(np.stack([out["zoom"], pan, tilt, out["roll"]], -1))
    types = np.stack([
        _pick(out["zoom"] > 0, "zoomIn", "zoomOut"),
        _pick(pan > 0, "panLeft", "panRight"),
        _pick(tilt > 0, "tiltUp", "tiltDown"),
        _pick(out["roll"] > 0, "dutchLeft", "dutchRight"),
    ], -1)
    channels = np.broadcast_to(np.array([_CH["zoom"], _CH["pan"], _CH["tilt"], _CH["roll"]]),
                               types.shape)
    mtype, channel, _ = _argmax_pick(values, types, channels)
    view = {_CH["pan"]: _CH["pan_view"], _CH["tilt"]: _CH["tilt_view"]}
    for absolute, relative in view.items():
        channel = np.where(turns & (channel == absolute), relative, channel)
    # nothing beyond following the subject: a pan or tilt that follows it, or static
    follow_pan = np.abs(out["pan"]) >= np.abs(out["tilt"])
    follow_type = np.where(follow_pan, _pick(out["pan"] > 0, "panLeft", "panRight"),
                           _pick(out["tilt"] > 0, "tiltUp", "tiltDown"))
    follow_turn = np.maximum(np.abs(out["pan"]), np.abs(out["tilt"]))
    quiet = values.max(-1) < th.static
    mtype = np.where(quiet, np.where(follow_turn >= th.static, follow_type, MT["static"]), mtype)
    channel = np.where(quiet, np.where(follow_pan, _CH["pan"], _CH["tilt"]), channel)
    out["pan_effective"], out["tilt_effective"] = pan, tilt
    return mtype, channel


def _path_length(position):
    """Cumulative camera path length (B, T)."""
    step = np.linalg.norm(np.diff(position, axis=1), axis=-1)
    return np.concatenate([np.zeros_like(step[:, :1]), np.cumsum(step, 1)], 1)


def _dolly_zoom(mtype, is_dolly, d_dist, out, th: Thresholds):
    """A dolly whose focal length changes with its log distance (in the same direction, by
    at least ``dolly_zoom`` of it) is a dolly-zoom. Other focal changes of a travelling
    camera are lens adjustments: a zoom is made from a fixed point."""
    d_zoom = out["zoom"]
    is_dolly = is_dolly & np.isin(mtype, [MT["dollyIn"], MT["dollyOut"]])
    dz = is_dolly & (np.sign(d_zoom) == np.sign(d_dist)) & (np.abs(d_zoom) >= th.static) & (
        np.abs(d_zoom) >= th.dolly_zoom * np.abs(d_dist))
    return np.where(dz, _pick(d_dist > 0, "dollyOutZoomIn", "dollyInZoomOut"), mtype)


def _travel_without_subject(position, axes0, series, out, th: Thresholds):
    """Camera translation along its own frame-0 axes (truck X, pedestal world Y, dolly view)."""
    right0, _, fwd0 = axes0
    rel = (position - position[:, :1]) / th.scene_distance  # (B, T, 3)
    series["lateral"] = np.einsum("btj,bj->bt", rel, right0)
    series["vertical"] = rel[..., 1]
    series["forward"] = np.einsum("btj,bj->bt", rel, fwd0)
    series["travel"], series["orbit"], series["elevation"] = (
        series["path"], series["lateral"], series["vertical"])
    d_lat, d_vert, d_fwd = (_ends(series[k]) for k in ("lateral", "vertical", "forward"))
    values = np.abs(np.stack([d_fwd, d_lat, d_vert], -1))
    types = np.stack([
        _pick(d_fwd > 0, "dollyIn", "dollyOut"),
        _pick(d_lat < 0, "truckLeft", "truckRight"),
        _pick(d_vert > 0, "pedestalUp", "pedestalDown"),
    ], -1)
    channels = np.full(types.shape, _CH["travel"])
    mtype, channel, best = _argmax_pick(values, types, channels)
    # distance to the scene grows when moving back: log distance ~ -forward travel
    mtype = _dolly_zoom(mtype, best == 0, -d_fwd, out, th)
    out.update(camera_excursion=_excursion(position, th.scene_distance), lateral=d_lat,
               vertical=d_vert, forward=d_fwd)
    return mtype, channel


def _travel_with_subject(position, world_from_cam, axes0, anchor, subject: SubjectArrays,
                         series, out, th: Thresholds):
    """Movement of a travelling camera relative to the subject point P (``anchor`` (B, T, 3)).

    Movements are read relative to the subject's pose (P and the subject's own axes, so
    that an orbit changes the view, which DESIGN.md defines in the subject's frame), unless
    the camera travels less than ``world_frame`` as much in the world (a camera sliding
    past a moving subject, or standing while it walks by). For a static subject the frames
    are one."""
    rot = subject.world_from_subject()  # (B, T, 3, 3)
    rot0 = np.broadcast_to(rot[:, :1], rot.shape)
    frames = {
        "subject": (anchor, rot, rot),
        "world": (np.broadcast_to(anchor[:, :1], anchor.shape), rot0, rot0),
    }
    readings = [_relative_travel(position, world_from_cam, axes0, a, r, ride, th)
                for a, r, ride in frames.values()]
    carried, world = (r[2]["relative_excursion_frame"] for r in readings)
    pick = (world < th.world_frame * carried).astype(int)  # 0 with the subject, 1 world

    def choose(values):
        stacked = np.stack(values, -1)
        return np.take_along_axis(stacked, pick.reshape(pick.shape + (1,) * (stacked.ndim - 1)), -1)[..., 0]

    mtype = choose([r[0] for r in readings])
    channel = choose([r[1] for r in readings])
    for key in readings[0][2]:
        out[key] = choose([r[2][key] for r in readings])
    for key in readings[0][3]:
        series[key] = choose([r[3][key] for r in readings])
    out["frame"] = pick
    out["camera_excursion"] = _excursion(position, out["d0"])
    out["subject_travel"] = _excursion(anchor, out["d0"])
    mtype = _dolly_zoom(mtype, out["is_dolly"] > 0, out["distance"], out, th)
    return mtype, channel


def _relative_travel(position, world_from_cam, axes0, anchor, rot, ride, th: Thresholds):
    """Read a travelling camera relative to the point ``anchor`` (B, T, 3) with the axes
    ``rot`` (B, T, 3, 3) -> (type (B,), channel (B,), values, series). ``ride`` (B, T, 3, 3)
    is the subject's own turning frame, where a camera riding with it stands still."""
    rel_world = position - anchor
    rel = np.einsum("btji,btj->bti", rot, rel_world)  # camera in that frame
    dist = np.linalg.norm(rel, axis=-1)
    d0 = np.maximum(dist[:, 0], 1e-12)
    series = {
        "distance": np.log(np.maximum(dist, 1e-12)),
        "orbit": np.unwrap(np.arctan2(rel[..., 0], rel[..., 2]), axis=1),
        "elevation": np.arcsin(np.clip(rel[..., 1] / np.maximum(dist, 1e-12), -1, 1)),
    }
    step = (rel - rel[:, :1]) / d0[:, None, None]  # travel in that frame
    right0 = np.einsum("bji,bj->bi", rot[:, 0], axes0[0])  # camera right, that frame
    series["lateral"] = np.einsum("btj,bj->bt", step, right0)
    series["forward"] = np.einsum("btj,bj->bt", step, -rel[:, 0] / d0[:, None])  # towards P
    series["vertical"] = step[..., 1]
    series["travel"] = _path_length(rel)  # the camera's path relative to P, in that frame
    d_dist, d_orbit, d_elev = (_ends(series[k]) for k in ("distance", "orbit", "elevation"))
    d_lat, d_tow, d_vert = (_ends(series[k]) for k in ("lateral", "forward", "vertical"))

    # how far the camera turns in that frame while travelling
    cam_in_frame = np.einsum("btji,btjk->btik", rot, world_from_cam)
    turn_vec = accumulated_rotation(cam_in_frame, "fixed")  # about that frame's axes
    turn = np.linalg.norm(turn_vec, axis=-1).max(-1)
    cos_travel = np.sum(rel * rel[:, :1], -1) / np.maximum(dist * dist[:, :1], 1e-300)
    travel = np.arccos(np.clip(cos_travel, -1.0, 1.0)).max(-1)
    # a straight path is a straight move even if the camera turns on the way (reframing)
    chord_v = rel[:, -1] - rel[:, 0]
    chord_len = np.linalg.norm(chord_v, axis=-1)
    unit = chord_v / np.maximum(chord_len, 1e-300)[:, None]
    offset = rel - rel[:, :1]
    across = offset - np.einsum("btj,bj->bt", offset, unit)[..., None] * unit[:, None]
    bow = np.linalg.norm(across, axis=-1).max(-1) / np.maximum(chord_len, 1e-300)
    straight = (turn < np.maximum(th.still_rotation, th.turn_with * travel)) | (
        (bow < th.straight_path) & (turn < th.turn_on_line * travel))

    # straight: a dolly inside the cone round the sight line, else the largest axis
    axes_v = np.abs(np.stack([d_tow, d_lat, d_vert], -1))
    axes_t = np.stack([
        _pick(d_tow > 0, "dollyIn", "dollyOut"),
        _pick(d_lat < 0, "truckLeft", "truckRight"),
        _pick(d_vert > 0, "pedestalUp", "pedestalDown"),
    ], -1)
    axes_c = np.full(axes_t.shape, _CH["travel"])
    chord = np.linalg.norm(step[:, -1], axis=-1)
    in_cone = np.abs(d_tow) >= np.cos(th.dolly_cone) * chord
    s_type, s_channel, s_best = _argmax_pick(
        np.where(in_cone[:, None], np.array([1.0, 0.0, 0.0]), axes_v), axes_t, axes_c)

    # turning: round P; the orbit counts only as far as the camera turns about the vertical
    turn_y = _ends(turn_vec[..., 1])
    orbit = np.where(np.sign(turn_y) == np.sign(d_orbit),
                     np.sign(d_orbit) * np.minimum(np.abs(d_orbit), np.abs(turn_y)), 0.0)
    sph_v = np.abs(np.stack([d_dist, orbit, d_elev], -1))
    sph_t = np.stack([
        _pick(d_dist < 0, "dollyIn", "dollyOut"),
        _pick(d_orbit < 0, "arcLeft", "arcRight"),
        _pick(d_elev > 0, "craneUp", "craneDown"),
    ], -1)
    sph_c = np.broadcast_to(np.array([_CH["travel"], _CH["orbit"], _CH["elevation"]]), sph_t.shape)
    r_type, r_channel, r_best = _argmax_pick(sph_v, sph_t, sph_c)

    mtype = np.where(straight, s_type, r_type)
    channel = np.where(straight, s_channel, r_channel)
    is_dolly = np.where(straight, s_best == 0, r_best == 0)

    # follow / track: P travels and the camera travels with it
    subject_exc = _excursion(anchor, d0)
    rel_exc = _excursion(rel, d0)
    riding = np.einsum("btji,btj->bti", ride, rel_world)
    ride_exc = np.minimum(rel_exc, _excursion(riding, d0))
    ride_orbit = np.abs(_ends(np.unwrap(np.arctan2(riding[..., 0], riding[..., 2]), axis=1)))
    relative = np.minimum(sph_v.max(-1), np.maximum(ride_orbit, sph_v[:, [0, 2]].max(-1)))
    moves_with = ((subject_exc > th.subject_moves) & (ride_exc < th.moves_with * subject_exc)
                  & (relative < th.relative_move) & (ride_exc < th.relative_move))
    velocity = np.gradient(anchor, axis=1)[..., [0, 2]]
    offset_h = rel_world[..., [0, 2]]
    cos_behind = np.sum(velocity * offset_h, -1) / np.maximum(
        np.linalg.norm(velocity, axis=-1) * np.linalg.norm(offset_h, axis=-1), 1e-12)
    behind = cos_behind.mean(-1) < np.cos(np.radians(M.BEHIND_MIN_DEG))
    mtype = np.where(moves_with, _pick(behind, "follow", "track"), mtype)
    channel = np.where(moves_with, _CH["path"], channel)

    values = dict(d0=d0, relative_excursion_frame=rel_exc, subject_excursion=subject_exc,
                  distance=d_dist, orbit=d_orbit, orbit_turned=orbit, elevation=d_elev,
                  lateral=d_lat, towards=d_tow, vertical=d_vert, turn=turn, travel_angle=travel,
                  is_dolly=is_dolly.astype(float), bow=bow)
    return mtype, channel, values, series


#: the speed words' one definition lives with the other meanings
speed_class = M.speed_class
