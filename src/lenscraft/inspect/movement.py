"""Per-shot readings: the movement type and the speed class of a camera path.

The movement is read from the camera alone (position, rotation, focal length) and, when
there is one, the subject's box: nothing the simulator knows and a camera file does not
hold. The words are those of DESIGN.md §1, named from the camera's own point of view.

Channels (each a change from the first to the last frame, in radian-like units so that
they compare: translations are divided by the camera's distance to the subject, or by
``Thresholds.scene_distance`` without a subject):

- rotation at a fixed position: yaw (pan, + = left), pitch (tilt, + = up), roll (dutch,
  + = up leans left), log focal length (zoom, + = in);
- translation relative to the subject point P (the frame-0 measured ROI centre, carried
  with the subject), in the subject's frame: log distance (dolly, - = in), orbit angle
  about the vertical through P (arc or truck: the camera turning with the orbit, by at
  least half its angle, makes it an arc; - = to the camera's left), elevation about P
  (crane or pedestal: pitching against it makes a crane);
- a moving subject that the camera moves with (its pose relative to the subject nearly
  fixed while the subject travels) is ``follow`` when the camera is behind the subject's
  direction of travel and ``track`` otherwise (alongside, or leading it);
- distance and focal length changing together in the same log direction (by at least
  half as much) is a dolly-zoom.

Without a subject the translation is split along the camera's own frame-0 axes (truck
along its X, pedestal along world Y, dolly along its view) and the largest channel wins;
arcs and cranes need a subject to be told from trucks and pedestals.

The speed class comes from the profile of the dominant channel's per-frame speed: its
time centroid (late = ``slowToFast``, early = ``fastToSlow``) and, when centred, the share
of the motion in the middle half of the shot (``smoothStartStop`` above the midpoint
between linear's 0.5 and a sine ease's 0.71, else ``constant``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.geometry.rotations import camera_axes, quat_to_matrix, yaw_pitch_roll
from lenscraft.inspect.frames import SubjectArrays
from lenscraft.language import vocabulary as V

MT = {name: i for i, name in enumerate(V.MOVEMENT_TYPES)}
SPEED = {name: i for i, name in enumerate(V.MOVEMENT_SPEEDS)}

#: speed channel names, in the order of the stacked channel series
CHANNELS = ("none", "zoom", "yaw", "pitch", "roll", "distance", "orbit", "lateral",
            "vertical", "elevation", "forward", "path")


@dataclass(frozen=True)
class Thresholds:
    """Tolerances of the movement reading (radian-like units unless named otherwise).

    fixed_position: camera excursion / distance below which the camera counts as standing
        still (so only rotations and zoom can be its movement).
    static: largest channel below which the shot is ``static`` (0.01 rad = 0.57 deg, or a
        1% zoom).
    subject_moves: subject excursion / distance above which the subject counts as moving.
    moves_with: the camera moves with the subject when its excursion relative to the
        subject is below this fraction of the subject's excursion.
    turn_with: an orbit (or elevation change) is an arc (or crane) when the camera turns with
        it by at least this fraction of its angle.
    dolly_zoom: a dolly-zoom needs |log focal change| >= this fraction of |log distance change|.
    scene_distance: metres a translation is divided by when there is no subject.
    """

    fixed_position: float = 0.02
    static: float = 0.01
    subject_moves: float = 0.05
    moves_with: float = 0.35
    turn_with: float = 0.5
    dolly_zoom: float = 0.5
    scene_distance: float = 1.0


def _ends(x):
    """Change from the first to the last frame of (B, T, ...) arrays."""
    return x[:, -1] - x[:, 0]


def _excursion(x, scale):
    """Largest distance (B,) of points (B, T, 3) from their first frame, over ``scale`` (B,)."""
    return np.linalg.norm(x - x[:, :1], axis=-1).max(-1) / scale


def _pick(sign_positive, if_positive: str, if_negative: str):
    return np.where(sign_positive, MT[if_positive], MT[if_negative])


def camera_channels(position, rotation, focal_mm):
    """Per-frame camera-only series (each (B, T)): yaw, pitch, roll (unwrapped, radians) and
    log focal length; and the camera's frame-0 axes (right, up, forward), each (B, 3)."""
    yaw, pitch, roll = yaw_pitch_roll(rotation)
    series = {
        "yaw": np.unwrap(yaw, axis=1),
        "pitch": pitch,
        "roll": np.unwrap(roll, axis=1),
        "zoom": np.log(focal_mm),
    }
    right0, up0, fwd0 = camera_axes(rotation[:, 0])
    return series, (right0, up0, fwd0)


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
    cam, (right0, up0, fwd0) = camera_channels(position, rotation, focal_mm)
    d_zoom, d_yaw, d_pitch, d_roll = (_ends(cam[k]) for k in ("zoom", "yaw", "pitch", "roll"))
    rot_channels = np.stack([np.abs(d_zoom), np.abs(d_yaw), np.abs(d_pitch), np.abs(d_roll)], -1)
    rot_type = np.stack([
        _pick(d_zoom > 0, "zoomIn", "zoomOut"),
        _pick(d_yaw > 0, "panLeft", "panRight"),
        _pick(d_pitch > 0, "tiltUp", "tiltDown"),
        _pick(d_roll > 0, "dutchLeft", "dutchRight"),
    ], -1)
    rot_best = np.argmax(rot_channels, -1)
    rot_mag = rot_channels.max(-1)
    rot_reading = np.where(rot_mag < thresholds.static, MT["static"],
                           np.take_along_axis(rot_type, rot_best[:, None], -1)[:, 0])
    rot_speed = np.array([1, 2, 3, 4])[rot_best]  # CHANNELS index: zoom, yaw, pitch, roll

    if subject is None:
        series, out = _translation_without_subject(position, right0, fwd0, cam, d_zoom, thresholds)
    else:
        series, out = _translation_with_subject(position, rotation, cam, (right0, up0, fwd0),
                                                d_zoom, d_yaw, d_pitch, subject, roi_offset,
                                                thresholds)
    fixed = out.pop("fixed")
    mtype = np.where(fixed, rot_reading, out.pop("type"))
    channel = np.where(fixed, rot_speed, out.pop("channel"))
    channel = np.where(mtype == MT["static"], 0, channel)

    stacked = np.stack([np.zeros_like(cam["yaw"])] + [series[c] for c in CHANNELS[1:]], 1)
    chosen = np.take_along_axis(stacked, channel[:, None, None], 1)[:, 0]  # (B, T)
    speed = speed_class(chosen)
    speed = np.where(mtype == MT["static"], -1, speed)
    return {
        "movement_type": mtype, "movement_speed": speed, "speed_channel": channel,
        "zoom": d_zoom, "yaw": d_yaw, "pitch": d_pitch, "roll": d_roll, **out,
    }


def _translation_without_subject(position, right0, fwd0, cam, d_zoom, th: Thresholds):
    """Camera translation along its own frame-0 axes (truck X, pedestal world Y, dolly view)."""
    rel = (position - position[:, :1]) / th.scene_distance  # (B, T, 3)
    lateral = np.einsum("btj,bj->bt", rel, right0)
    vertical = rel[..., 1]
    forward = np.einsum("btj,bj->bt", rel, fwd0)
    excursion = _excursion(position, th.scene_distance)
    d_lat, d_vert, d_fwd = _ends(lateral), _ends(vertical), _ends(forward)
    trans = np.stack([np.abs(d_lat), np.abs(d_vert), np.abs(d_fwd)], -1)
    best = np.argmax(trans, -1)
    types = np.stack([
        _pick(d_lat < 0, "truckLeft", "truckRight"),
        _pick(d_vert > 0, "pedestalUp", "pedestalDown"),
        _pick(d_fwd > 0, "dollyIn", "dollyOut"),
    ], -1)
    mtype = np.take_along_axis(types, best[:, None], -1)[:, 0]
    channel = np.array([CHANNELS.index(c) for c in ("lateral", "vertical", "forward")])[best]
    # a zoom against the dolly (in while moving back) is a dolly-zoom; a bigger zoom is a zoom
    dz = (np.abs(d_zoom) >= th.dolly_zoom * np.abs(d_fwd)) & (np.sign(d_zoom) == -np.sign(d_fwd))
    dz &= best == 2
    mtype = np.where(dz, _pick(d_zoom > 0, "dollyOutZoomIn", "dollyInZoomOut"), mtype)
    zoom_wins = (np.abs(d_zoom) > trans.max(-1)) & ~dz
    mtype = np.where(zoom_wins, _pick(d_zoom > 0, "zoomIn", "zoomOut"), mtype)
    channel = np.where(zoom_wins, CHANNELS.index("zoom"), channel)
    series = {**cam, "lateral": lateral, "vertical": vertical, "forward": forward,
              "distance": -forward, "orbit": lateral, "elevation": vertical,
              "path": _path_length(position)}
    fixed = excursion < th.fixed_position
    return series, {"fixed": fixed, "type": mtype, "channel": channel,
                    "camera_excursion": excursion, "lateral": d_lat, "vertical": d_vert,
                    "forward": d_fwd}


def _path_length(position):
    """Cumulative camera path length (B, T)."""
    step = np.linalg.norm(np.diff(position, axis=1), axis=-1)
    return np.concatenate([np.zeros_like(step[:, :1]), np.cumsum(step, 1)], 1)


def _angle_between(u, v):
    """Angle (B,) between vectors (B, 3)."""
    cos = np.sum(u * v, -1) / np.maximum(np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1), 1e-300)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def _translation_with_subject(position, rotation, cam, axes0, d_zoom, d_yaw, d_pitch,
                              subject: SubjectArrays, roi_offset, th: Thresholds):
    """Movement relative to the subject point P (frame-0 ROI centre carried with the subject).

    Everything is taken in the subject's own frame, so a camera keeping its pose relative
    to a moving subject reads like one standing still beside a static one. If the camera
    keeps P where it was in the view (P drifts by less than ``1 - turn_with`` of the angle
    the camera travels round P) the move is read in spherical coordinates about P (dolly =
    distance, arc = orbit, crane = elevation); otherwise along the camera's own frame-0 axes
    (dolly = its view, truck = its X, pedestal = world Y)."""
    b = position.shape[0]
    right0, _, fwd0 = axes0
    offset = np.zeros((b, 3)) if roi_offset is None else np.asarray(roi_offset, float)
    anchor = subject.to_world(np.broadcast_to(offset[:, None], position.shape))  # (B, T, 3)
    rel_world = position - anchor
    rot = subject.world_from_subject()  # (B, T, 3, 3)
    rel = np.einsum("btji,btj->bti", rot, rel_world)  # camera in the subject's frame
    dist = np.linalg.norm(rel, axis=-1)
    d0 = np.maximum(dist[:, 0], 1e-12)
    log_dist = np.log(np.maximum(dist, 1e-12))
    orbit = np.unwrap(np.arctan2(rel[..., 0], rel[..., 2]), axis=1)
    elevation = np.arcsin(np.clip(rel[..., 1] / np.maximum(dist, 1e-12), -1, 1))
    subject_yaw = np.unwrap(subject.yaw, axis=1)
    step = (rel - rel[:, :1]) / d0[:, None, None]  # camera travel relative to the subject
    lateral = np.einsum("btj,bj->bt", step, np.einsum("bji,bj->bi", rot[:, 0], right0))
    forward = np.einsum("btj,bj->bt", step, np.einsum("bji,bj->bi", rot[:, 0], fwd0))
    vertical = step[..., 1]

    d_dist, d_orbit, d_elev = _ends(log_dist), _ends(orbit), _ends(elevation)
    d_lat, d_fwd, d_vert = _ends(lateral), _ends(forward), _ends(vertical)
    d_yaw_rel = d_yaw - _ends(subject_yaw)  # the camera's turn relative to the subject's

    # does the camera keep P where it was in its view while it travels round P?
    world_from_cam = quat_to_matrix(rotation[:, [0, -1]])  # (B, 2, 3, 3)
    sight = np.einsum("btji,btj->bti", world_from_cam, -rel_world[:, [0, -1]])  # P, camera axes
    drift = _angle_between(sight[:, 0], sight[:, 1])
    travel = _angle_between(rel[:, 0], rel[:, -1])
    keeps = drift < (1.0 - th.turn_with) * travel

    ch = {c: CHANNELS.index(c) for c in CHANNELS}
    cos_el = np.cos(0.5 * (elevation[:, 0] + elevation[:, -1]))
    sph = np.stack([np.abs(d_dist), np.abs(d_orbit) * cos_el, np.abs(d_elev)], -1)
    sph_type = np.stack([
        _pick(d_dist < 0, "dollyIn", "dollyOut"),
        _pick(d_orbit < 0, "arcLeft", "arcRight"),
        _pick(d_elev > 0, "craneUp", "craneDown"),
    ], -1)
    sph_channel = np.array([ch["distance"], ch["orbit"], ch["elevation"]])
    axes = np.stack([np.abs(d_fwd), np.abs(d_lat), np.abs(d_vert)], -1)
    axes_type = np.stack([
        _pick(d_fwd > 0, "dollyIn", "dollyOut"),
        _pick(d_lat < 0, "truckLeft", "truckRight"),
        _pick(d_vert > 0, "pedestalUp", "pedestalDown"),
    ], -1)
    axes_channel = np.array([ch["forward"], ch["lateral"], ch["vertical"]])
    best = np.where(keeps, np.argmax(sph, -1), np.argmax(axes, -1))
    mtype = np.where(keeps, np.take_along_axis(sph_type, best[:, None], -1)[:, 0],
                     np.take_along_axis(axes_type, best[:, None], -1)[:, 0])
    channel = np.where(keeps, sph_channel[best], axes_channel[best])
    trans_mag = np.where(keeps, sph.max(-1), axes.max(-1))

    # dolly-zoom: distance and focal length change together (the subject keeps its size)
    dolly = best == 0
    dz = dolly & (np.sign(d_zoom) == np.sign(d_dist)) & (
        np.abs(d_zoom) >= th.dolly_zoom * np.abs(d_dist))
    mtype = np.where(dz, _pick(d_dist > 0, "dollyOutZoomIn", "dollyInZoomOut"), mtype)
    channel = np.where(dz, ch["distance"], channel)
    zoom_wins = (np.abs(d_zoom) > trans_mag) & ~dz
    mtype = np.where(zoom_wins, _pick(d_zoom > 0, "zoomIn", "zoomOut"), mtype)
    channel = np.where(zoom_wins, ch["zoom"], channel)

    # follow / track: the subject travels and the camera travels with it
    camera_exc = _excursion(position, d0)
    subject_exc = _excursion(anchor, d0)
    rel_exc = np.minimum(_excursion(rel, d0), _excursion(rel_world, d0))
    moves_with = (subject_exc > th.subject_moves) & (rel_exc < th.moves_with * subject_exc)
    velocity = np.gradient(anchor, axis=1)[..., [0, 2]]
    offset_h = rel_world[..., [0, 2]]
    cos_behind = np.sum(velocity * offset_h, -1) / np.maximum(
        np.linalg.norm(velocity, axis=-1) * np.linalg.norm(offset_h, axis=-1), 1e-12)
    behind = cos_behind.mean(-1) < -np.cos(np.radians(67.5))
    fixed = camera_exc < th.fixed_position
    follow = moves_with & ~fixed
    mtype = np.where(follow, _pick(behind, "follow", "track"), mtype)
    channel = np.where(follow, ch["path"], channel)

    series = {**cam, "distance": log_dist, "orbit": orbit, "lateral": lateral,
              "vertical": vertical, "elevation": elevation, "forward": forward,
              "path": _path_length(position)}
    return series, {"fixed": fixed, "type": mtype, "channel": channel,
                    "camera_excursion": camera_exc, "subject_excursion": subject_exc,
                    "relative_excursion": rel_exc, "distance": d_dist, "orbit": d_orbit,
                    "elevation": d_elev, "yaw_relative": d_yaw_rel, "lateral": d_lat,
                    "forward": d_fwd, "vertical": d_vert, "view_drift": drift,
                    "travel_angle": travel}


def speed_class(series) -> np.ndarray:
    """Speed class (B,) index into MOVEMENT_SPEEDS of channel series (B, T) from the shape of
    their per-frame speed |d series / dt|; -1 where the series does not move.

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
    out = np.select(
        [centroid > 7 / 12, centroid < 5 / 12, mid_share > 0.6],
        [SPEED["slowToFast"], SPEED["fastToSlow"], SPEED["smoothStartStop"]],
        SPEED["constant"],
    )
    return np.where(total > 1e-9, out, -1)
