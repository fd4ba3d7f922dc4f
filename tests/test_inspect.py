"""The inspector against cameras built by hand from the definitions (DESIGN.md §1), without
the simulator: a camera placed at a known azimuth, elevation and shot-size distance, then
moved by a known pan, dolly, arc, ... with a known easing, must read back what it is."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.geometry.easing import ease
from lenscraft.geometry.lens import DEFAULT_FOCAL_MM, box_corners, occupancy, project
from lenscraft.geometry.rotations import (
    look_at_quat,
    matrix_to_quat,
    quat_to_matrix,
    rotate_about_axis,
    yaw_matrix,
)
from lenscraft.inspect import inspect_batch, inspect_trajectory
from lenscraft.inspect.movement import speed_class
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.language.schema import parse_shot
from lenscraft.subject.classes import SUBJECT_CLASSES
from lenscraft.trajectory import SubjectTrack, Trajectory

SENSOR = (36.0, 20.25)
T = 30
SPEED_OF = {"slowToFast": "easeInQuad", "fastToSlow": "easeOutQuad",
            "smoothStartStop": "easeInOutSine", "constant": "linear"}


# --- building shots by hand ----------------------------------------------------------


def subject_of(name: str, yaw: float = 0.0):
    c = SUBJECT_CLASSES[name]
    size = np.array(c.size)
    return {"center": np.array([0.0, size[1] / 2, 0.0]), "size": size, "yaw": yaw,
            "abox_offset": np.array(c.abox_offset), "abox_size": np.array(c.abox_size)}


def roi_of(subj, shot: str):
    f, scale = M.SHOT_ROI[shot]
    rot = yaw_matrix(subj["yaw"])
    offset = (1 - f) * subj["abox_offset"]
    size = (1 - f) * subj["abox_size"] + f * subj["size"]
    return subj["center"] + rot @ offset, size, scale


def place_many(centre, size, yaw, scale, direction, focal=DEFAULT_FOCAL_MM):
    """Cameras (N, 3), (N, 4) at unit ``direction`` (N, 3) from ROI centres (N, 3) of ROI
    sizes (N, 3) and headings (N,), looking at the centre, at the distance where the ROI
    occupancy is 1/scale (N,): bisection in log distance, too close = a corner behind."""
    corners = box_corners(centre, size, yaw)  # (N, 8, 3)
    lo = np.log(1e-4 * size.max(-1))
    hi = np.log(1e4 * size.max(-1))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        pos = centre + np.exp(mid)[:, None] * direction
        ndc, depth = project(corners, pos, look_at_quat(pos, centre), focal, SENSOR)
        too_close = np.any(depth <= 0, -1) | (occupancy(ndc) * scale > 1.0)
        lo, hi = np.where(too_close, mid, lo), np.where(too_close, hi, mid)
    pos = centre + np.exp(hi)[:, None] * direction
    return pos, look_at_quat(pos, centre)


def place(subj, shot: str, azimuth: float, elevation: float, focal=DEFAULT_FOCAL_MM):
    """One camera at ``azimuth`` (subject frame) and ``elevation`` (radians) round the ROI
    of ``shot`` -> (position, rotation, ROI centre)."""
    centre, size, scale = roi_of(subj, shot)
    direction = yaw_matrix(subj["yaw"]) @ np.array(
        [np.sin(azimuth) * np.cos(elevation), np.sin(elevation), np.cos(azimuth) * np.cos(elevation)])
    pos, q = place_many(centre[None], size[None], np.array([subj["yaw"]]), np.array([scale]),
                        direction[None], focal)
    return pos[0], q[0], centre


def batch(shots):
    """Stack (position (T,3), rotation (T,4), focal (T,), subject dict or None) tuples."""
    pos = np.stack([s[0] for s in shots])
    rot = np.stack([s[1] for s in shots])
    focal = np.stack([s[2] for s in shots])
    subj = None
    if shots[0][3] is not None:
        subj = {k: np.stack([np.broadcast_to(s[3][k], shape) for s in shots])
                for k, shape in (("center", (T, 3)), ("size", (3,)), ("yaw", (T,)),
                                 ("abox_offset", (3,)), ("abox_size", (3,)))}
    return pos, rot, focal, subj


def move(kind: str, p0, q0, centre, focal0, progress, amount):
    """Camera path (T,3), (T,4), (T,) of a movement ``kind`` applied to a start pose, by
    ``amount`` (radians, log factor or fraction of the distance), following ``progress`` (T,)."""
    p = np.repeat(p0[None], T, 0).astype(float)
    q = np.repeat(q0[None], T, 0).astype(float)
    f = np.full(T, focal0)
    d0 = np.linalg.norm(p0 - centre)
    right = quat_to_matrix(q0)[:, 0]
    a = amount * progress
    sign = 1.0 if kind.endswith(("Left", "Up", "In")) and not kind.startswith("dollyOut") else -1.0
    if kind.startswith("dollyOutZoomIn"):
        sign = 1.0
    if kind == "static":
        pass
    elif kind.startswith("pan"):
        world = matrix_to_quat(yaw_matrix(sign * a) @ quat_to_matrix(q0))
        q = world
    elif kind.startswith("tilt"):
        q = rotate_about_axis(q, np.array([1.0, 0, 0]), sign * a)
    elif kind.startswith("dutch"):
        q = rotate_about_axis(q, np.array([0, 0, 1.0]), sign * a)
    elif kind.startswith("zoom"):
        f = focal0 * np.exp(sign * a)
    elif kind in ("dollyIn", "dollyOut"):
        p = centre + (p0 - centre) * np.exp(-sign * a)[:, None]
    elif kind.startswith("truck"):
        p = p0 - sign * right * (a * d0)[:, None]
    elif kind.startswith("pedestal"):
        p = p0 + sign * np.array([0, 1.0, 0]) * (a * d0)[:, None]
    elif kind.startswith("arc"):
        # arcLeft carries the camera to its own left: orbit angle about +Y decreases
        p = centre + np.einsum("tij,j->ti", yaw_matrix(-sign * a), p0 - centre)
        q = look_at_quat(p, centre)
    elif kind.startswith("crane"):
        rel = p0 - centre
        horiz = np.hypot(rel[0], rel[2])
        el = np.arctan2(rel[1], horiz) + sign * a
        az = np.arctan2(rel[0], rel[2])
        p = centre + d0 * np.stack([np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)], -1)
        q = look_at_quat(p, centre)
    elif kind in ("dollyOutZoomIn", "dollyInZoomOut"):
        s = 1.0 if kind == "dollyOutZoomIn" else -1.0
        p = centre + (p0 - centre) * np.exp(s * a)[:, None]
        f = focal0 * np.exp(s * a)
    else:
        raise ValueError(kind)
    return p, q, f


AMOUNT = {  # (low, high) of each movement's size
    "pan": (0.4, 1.2), "tilt": (0.15, 0.35), "dutch": (0.2, 0.6), "zoom": (0.3, 0.9),
    "dolly": (0.3, 0.9), "truck": (0.3, 0.8), "pedestal": (0.3, 0.6), "arc": (0.5, 1.5),
    "crane": (0.25, 0.45), "dollyOutZoomIn": (0.3, 0.7), "dollyInZoomOut": (0.3, 0.7),
    "static": (0.0, 0.0),
}
STATIC_SUBJECT_MOVES = [m for m in V.MOVEMENT_TYPES if m not in ("follow", "track")]


def amount_of(kind, rng):
    key = next(k for k in AMOUNT if kind.startswith(k))
    return rng.uniform(*AMOUNT[key])


# --- setups ----------------------------------------------------------------------------


def test_setups_read_back_across_subjects_sizes_angles_views(rng):
    """Every shot size x angle (low where the ground allows, eye, high, overhead) x view,
    for every subject class at a random heading, reads back exactly (or as a size whose
    ROI looks identical from there: ``shot_size_match``)."""
    angles = {"low": -25.0, "eye": 0.0, "high": 35.0, "overhead": 65.0}
    rows = []  # (class, yaw, shot, angle, view)
    for name in SUBJECT_CLASSES:
        yaw = rng.uniform(-np.pi, np.pi)
        for shot in V.SHOT_SIZES:
            for angle in angles:
                for view in V.SUBJECT_VIEWS:
                    rows.append((name, yaw, shot, angle, view))
    subjects = [subject_of(r[0], r[1]) for r in rows]
    rois = [roi_of(s, r[2]) for s, r in zip(subjects, rows)]
    el = np.radians([angles[r[3]] for r in rows])
    az = np.array([M.VIEW_AZIMUTH[r[4]] for r in rows])
    yaw = np.array([r[1] for r in rows])
    local = np.stack([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)], -1)
    direction = np.einsum("nij,nj->ni", yaw_matrix(yaw), local)
    pos, q = place_many(np.stack([r[0] for r in rois]), np.stack([r[1] for r in rois]), yaw,
                        np.array([r[2] for r in rois]), direction)
    above = pos[:, 1] > M.ground_clearance(np.array([s["size"][1] for s in subjects]))
    keep = np.flatnonzero(above)  # below the ground is not a shot anyone can take
    assert len(keep) > 1500
    subj = {k: np.stack([subjects[i][k] for i in keep]) for k in ("size", "abox_offset", "abox_size")}
    subj["center"] = np.stack([subjects[i]["center"] for i in keep])[:, None].repeat(2, 1)
    subj["yaw"] = yaw[keep, None].repeat(2, 1)
    args = (pos[keep, None].repeat(2, 1), q[keep, None].repeat(2, 1),
            np.full((len(keep), 2), DEFAULT_FOCAL_MM), SENSOR, 30.0, subj)
    blind = inspect_batch(*args)
    asked = np.array([V.SHOT_SIZES.index(rows[i][2]) for i in keep])
    out = inspect_batch(*args, prefer_shot_size=asked)
    # the preference only picks among sizes that fit equally well
    assert np.array_equal(out["shot_size_match"], blind["shot_size_match"])
    changed = out["shot_size"] != blind["shot_size"]
    assert np.all(np.take_along_axis(blind["shot_size_match"], blind["shot_size"][..., None], -1)[changed])
    for j, i in enumerate(keep):
        _, _, shot, angle, view = rows[i]
        k = V.SHOT_SIZES.index(shot)
        assert abs(out["occupancy_ratio"][j, 0, k] - 1.0) < 1e-6
        assert out["shot_size_match"][j, 0, k], (rows[i], out["occupancy_ratio"][j, 0])
        assert V.CAMERA_ANGLES[out["camera_angle"][j, 0]] == angle, rows[i]
        assert V.SUBJECT_VIEWS[out["subject_view"][j, 0]] == view, rows[i]
        assert V.SUBJECT_FRAMINGS[out["subject_framing"][j, 0]] == "center", rows[i]
        if k >= V.SHOT_SIZES.index("fullShot"):  # the whole VBox is in the frame
            assert out["visible_fraction"][j, 0] == 1.0, rows[i]
    assert np.array_equal(out["shot_size"][:, 0], asked)
    strict = np.mean(blind["shot_size"][:, 0] == asked)
    assert strict > 0.9  # the rest are genuinely identical ROIs (a book: ABox = VBox)


def test_framing_cells_read_back(rng):
    """Turning the camera so the ROI centre lands on each cell's target reads that cell."""
    subj = subject_of("human")
    p, q, centre = place(subj, "mediumShot", 0.3, 0.1)
    vfov = 2 * np.arctan(SENSOR[1] / 2 / DEFAULT_FOCAL_MM)
    hfov = 2 * np.arctan(SENSOR[0] / 2 / DEFAULT_FOCAL_MM)
    for framing in V.SUBJECT_FRAMINGS:
        x, y = M.framing_target_ndc(framing, (0.3, 0.3))
        # turn the camera so that the ROI centre projects at (x, y): yaw right by the
        # horizontal angle, then pitch by the vertical one (camera-local rotations)
        q1 = rotate_about_axis(q, np.array([0, 1.0, 0]), np.arctan(x * np.tan(hfov / 2)))
        ang_y = np.arctan(y * np.tan(vfov / 2) * np.cos(np.arctan(x * np.tan(hfov / 2))))
        q1 = rotate_about_axis(q1, np.array([1.0, 0, 0]), -ang_y)
        out = inspect_batch(np.repeat(p[None, None], T, 1), np.repeat(q1[None, None], T, 1),
                            np.full((1, T), DEFAULT_FOCAL_MM), SENSOR, 30.0,
                            {**subj, "center": subj["center"][None, None].repeat(T, 1),
                             "size": subj["size"][None], "yaw": np.zeros((1, T)),
                             "abox_offset": subj["abox_offset"][None],
                             "abox_size": subj["abox_size"][None]})
        ndc = out["framing_ndc"][0, 0]
        assert np.allclose(ndc, (x, y), atol=0.05), (framing, ndc, (x, y))
        assert V.SUBJECT_FRAMINGS[out["subject_framing"][0, 0]] == framing


def test_visible_fraction_is_volume_in_frustum():
    subj = subject_of("car")
    p, q, centre = place(subj, "fullShot", 0.0, 0.0)
    # looking at it: all of it; looking away: none; half turned: about half
    qs = [q, rotate_about_axis(q, np.array([0, 1.0, 0]), np.pi)]
    hfov = 2 * np.arctan(SENSOR[0] / 2 / DEFAULT_FOCAL_MM)
    qs.append(rotate_about_axis(q, np.array([0, 1.0, 0]), hfov / 2))  # ROI centre on the edge
    pos = np.repeat(p[None, None], 3, 0).repeat(2, 1)
    rot = np.stack([np.stack([r, r]) for r in qs])
    s = {"center": np.broadcast_to(subj["center"], (3, 2, 3)), "size": np.tile(subj["size"], (3, 1)),
         "yaw": np.zeros((3, 2)), "abox_offset": np.tile(subj["abox_offset"], (3, 1)),
         "abox_size": np.tile(subj["abox_size"], (3, 1))}
    out = inspect_batch(pos, rot, np.full((3, 2), DEFAULT_FOCAL_MM), SENSOR, 30.0, s)
    vis = out["visible_fraction"][:, 0]
    assert vis[0] == 1.0 and vis[1] == 0.0
    assert 0.3 < vis[2] < 0.7
    assert out["subject_framing"][1, 0] == -1  # behind the camera: no framing
    # clearance: the camera's distance to the box, negative inside it
    d = np.linalg.norm(p - subj["center"])
    assert np.all(out["box_clearance"] > 0) and np.all(out["box_clearance"] < d)
    inside = inspect_batch(np.broadcast_to(subj["center"], (1, 2, 3)), rot[:1], np.full((1, 2), 37.52),
                           SENSOR, 30.0, {k: v[:1] for k, v in s.items()})
    assert np.allclose(inside["box_clearance"], -subj["size"].min() / 2)


# --- movements -------------------------------------------------------------------------


def _movement_batch(rng, kinds, n_each, classes=None):
    shots, expect = [], []
    names = list(SUBJECT_CLASSES) if classes is None else classes
    for kind in kinds:
        for _ in range(n_each):
            name = names[rng.integers(len(names))]
            yaw = rng.uniform(-np.pi, np.pi)
            subj = subject_of(name, yaw)
            shot = V.SHOT_SIZES[rng.integers(1, 7)]
            el = np.radians(rng.choice([0.0, 20.0, 35.0]))
            p0, q0, centre = place(subj, shot, rng.uniform(-np.pi, np.pi), el)
            speed = V.MOVEMENT_SPEEDS[rng.integers(4)]
            prog = ease(SPEED_OF[speed], np.linspace(0, 1, T))
            p, q, f = move(kind, p0, q0, centre, DEFAULT_FOCAL_MM, prog, amount_of(kind, rng))
            shots.append((p, q, f, {**subj, "yaw": np.full(T, yaw)}))
            expect.append((kind, speed))
    return shots, expect


def test_every_movement_of_a_static_subject_reads_back(rng):
    """21 movement types (all but follow/track, which need a moving subject) x random
    subjects, sizes, views, angles, amounts and speeds: type and speed class read back."""
    shots, expect = _movement_batch(rng, STATIC_SUBJECT_MOVES, 12)
    pos, rot, focal, subj = batch(shots)
    out = inspect_batch(pos, rot, focal, SENSOR, 30.0, subj)
    got = [V.MOVEMENT_TYPES[c] for c in out["movement_type"]]
    bad = [(e[0], g) for e, g in zip(expect, got) if e[0] != g]
    assert not bad, bad
    for (kind, speed), s in zip(expect, out["movement_speed"]):
        if kind == "static":
            assert s == -1
        else:
            assert V.MOVEMENT_SPEEDS[s] == speed, (kind, speed, V.MOVEMENT_SPEEDS[s])


def _moving_subject(kind_side: str, rng, motion: str):
    """A human walking (straight or on a circle) with the camera held at a fixed offset in
    the subject's frame: behind (follow) or beside (track)."""
    subj = subject_of("human")
    speed_mps = 1.4
    t = np.arange(T) / 30.0
    if motion == "linear":
        heading = np.full(T, rng.uniform(-np.pi, np.pi))
        ground = np.stack([np.sin(heading) * speed_mps * t, np.zeros(T), np.cos(heading) * speed_mps * t], -1)
    else:  # a circle of radius 4 m, heading along the velocity
        radius, omega = 4.0, speed_mps / 4.0
        ang = omega * t
        ground = np.stack([radius * np.sin(ang), np.zeros(T), radius * (1 - np.cos(ang))], -1)
        heading = ang  # velocity direction (cos ang, 0, sin ang)... d/dt of ground
        vel = np.gradient(ground, axis=0)
        heading = np.arctan2(vel[:, 0], vel[:, 2])
    centre = ground + np.array([0, subj["size"][1] / 2, 0])
    az = np.pi + rng.uniform(-0.3, 0.3) if kind_side == "follow" else rng.choice([-1, 1]) * np.pi / 2
    s0 = {**subj, "center": centre[0], "yaw": heading[0]}
    p0, _, roi0 = place(s0, "fullShot", az, np.radians(5.0))
    offset_local = yaw_matrix(heading[0]).T @ (p0 - centre[0])
    p = centre + np.einsum("tij,j->ti", yaw_matrix(heading), offset_local)
    q = look_at_quat(p, centre)
    return p, q, np.full(T, DEFAULT_FOCAL_MM), {**subj, "center": centre, "yaw": heading}


@pytest.mark.parametrize("motion", ["linear", "circular"])
def test_follow_and_track_of_a_moving_subject(rng, motion):
    shots = [_moving_subject(k, rng, motion) for k in ("follow", "track") for _ in range(5)]
    pos, rot, focal, subj = batch(shots)
    out = inspect_batch(pos, rot, focal, SENSOR, 30.0, subj)
    got = [V.MOVEMENT_TYPES[c] for c in out["movement_type"]]
    assert got == ["follow"] * 5 + ["track"] * 5


def test_a_fixed_camera_watching_a_walker_is_static_or_a_pan(rng):
    p, q, f, subj = _moving_subject("track", rng, "linear")
    fixed = (np.repeat(p[:1], T, 0), np.repeat(q[:1], T, 0), f, subj)
    turning = (np.repeat(p[:1], T, 0), look_at_quat(np.repeat(p[:1], T, 0), subj["center"]), f, subj)
    pos, rot, focal, s = batch([fixed, turning])
    out = inspect_batch(pos, rot, focal, SENSOR, 30.0, s)
    assert V.MOVEMENT_TYPES[out["movement_type"][0]] == "static"
    assert V.MOVEMENT_TYPES[out["movement_type"][1]] in ("panLeft", "panRight")


NO_SUBJECT_MOVES = ["static", "panLeft", "panRight", "tiltUp", "tiltDown", "dutchLeft",
                    "dutchRight", "zoomIn", "zoomOut", "truckLeft", "truckRight", "pedestalUp",
                    "pedestalDown", "dollyIn", "dollyOut"]


def test_camera_alone_reads_movement_and_speed(rng):
    """Without a subject (an imported camera path) the camera's own moves read back."""
    shots, expect = [], []
    for kind in NO_SUBJECT_MOVES:
        for _ in range(6):
            p0 = rng.normal(size=3) * 3
            q0 = look_at_quat(p0, p0 + np.array([rng.normal(), rng.normal() * 0.2, rng.normal()]))
            speed = V.MOVEMENT_SPEEDS[rng.integers(4)]
            prog = ease(SPEED_OF[speed], np.linspace(0, 1, T))
            centre = p0 - 2.0 * quat_to_matrix(q0)[:, 2] * 1.0  # a point 2 m ahead, for dollies
            k = "dollyIn" if kind == "dollyIn" else kind
            p, q, f = move(k, p0, q0, centre, 30.0, prog, amount_of(kind, rng))
            shots.append((p, q, f, None))
            expect.append((kind, speed))
    pos, rot, focal, _ = batch(shots)
    out = inspect_batch(pos, rot, focal, SENSOR, 24.0, None)
    got = [V.MOVEMENT_TYPES[c] for c in out["movement_type"]]
    assert got == [e[0] for e in expect]
    for (kind, speed), s in zip(expect, out["movement_speed"]):
        assert (s == -1) if kind == "static" else V.MOVEMENT_SPEEDS[s] == speed
    assert np.all(out["shot_size"] == -1) and np.all(np.isnan(out["visible_fraction"]))


@pytest.mark.parametrize("easing,speed", [
    ("easeInQuad", "slowToFast"), ("easeInCubic", "slowToFast"), ("easeOutQuad", "fastToSlow"),
    ("easeOutCubic", "fastToSlow"), ("easeInOutSine", "smoothStartStop"),
    ("easeInOutQuad", "smoothStartStop"), ("easeInOutCubic", "smoothStartStop"),
    ("linear", "constant")])
@pytest.mark.parametrize("frames", [5, 30, 120])
def test_speed_class_of_easings(easing, speed, frames):
    series = 0.7 * ease(easing, np.linspace(0, 1, frames))[None] - 0.2
    assert V.MOVEMENT_SPEEDS[speed_class(series)[0]] == speed


def test_speed_class_is_unreadable_without_motion():
    assert speed_class(np.zeros((1, 30)))[0] == -1


# --- the trajectory reading and its JSON -----------------------------------------------


def _trajectory(with_subject: bool) -> Trajectory:
    subj = subject_of("human", 0.4)
    p0, q0, centre = place(subj, "closeUp", np.pi / 4, 0.0)
    p, q, f = move("dollyIn", p0, q0, centre, DEFAULT_FOCAL_MM,
                   ease("easeInOutSine", np.linspace(0, 1, T)), 0.6)
    track = SubjectTrack(center=np.repeat(subj["center"][None], T, 0), size=subj["size"],
                         yaw=np.full(T, 0.4), class_name="human",
                         attention_center=subj["abox_offset"], attention_size=subj["abox_size"])
    return Trajectory(p, q, f, fps=30.0, subject=track if with_subject else None,
                      shot={"initial": {"shot_size": "closeUp"}})


def test_reading_json_shape_with_subject():
    reading = inspect_trajectory(_trajectory(True))
    data = json.loads(reading.to_json())
    assert set(data) >= {"shot", "frames"}
    shot = data["shot"]
    # v1's reading, plus v2's pace and measured amount (DESIGN.md §6)
    assert {k: shot["movement"][k] for k in ("type", "speed")} == {"type": "dollyIn", "speed": "smoothStartStop"}
    assert shot["movement"]["pace"] in ("slow", "normal", "fast")
    assert shot["movement"]["amount"]["distance_m"] > 0
    assert shot["style"] == "locked" and shot["duration_s"] == pytest.approx((T - 1) / 30.0, abs=1e-4)
    assert shot["initial"] == {"camera_angle": "eye", "shot_size": "closeUp",
                               "subject_view": "threeQuarterFrontLeft", "subject_framing": "center"}
    assert shot["final"]["shot_size"] in ("extremeCloseUp", "closeUp")
    parse_shot(shot)  # the measured description is a valid SCD
    for key in ("shot_size", "camera_angle", "subject_view", "subject_framing",
                "visible_fraction", "focal_length_mm", "yaw_deg"):
        assert len(data["frames"][key]) == T, key


def test_reading_without_subject_has_only_movement():
    reading = inspect_trajectory(_trajectory(False))
    data = json.loads(reading.to_json())
    # without a subject: the camera's own movement, its length and steadiness
    assert set(data["shot"]) == {"movement", "duration_s", "style"}
    assert data["shot"]["movement"]["type"] == "dollyIn"
    parse_shot(data["shot"])
    assert "shot_size" not in data["frames"] and len(data["frames"]["pitch_deg"]) == T


def test_bad_inputs_raise_input_errors():
    p = np.zeros((1, 5, 3))
    q = np.tile([0, 0, 0, 1.0], (1, 5, 1))
    with pytest.raises(InputError, match="position"):
        inspect_batch(np.zeros((5, 3)), q, 30.0, SENSOR, 30.0)
    with pytest.raises(InputError, match="rotation"):
        inspect_batch(p, q[:, :4], 30.0, SENSOR, 30.0)
    with pytest.raises(InputError, match="focal"):
        inspect_batch(p, q, -1.0, SENSOR, 30.0)
    with pytest.raises(InputError, match="NaN"):
        inspect_batch(p * np.nan, q, 30.0, SENSOR, 30.0)
    with pytest.raises(InputError, match="subject"):
        inspect_batch(p, q, 30.0, SENSOR, 30.0, {"center": np.zeros((1, 5, 3))})


def test_chunked_reading_equals_one_pass(rng):
    shots, _ = _movement_batch(rng, ["arcLeft", "dollyIn", "panRight"], 3)
    pos, rot, focal, subj = batch(shots)
    whole = inspect_batch(pos, rot, focal, SENSOR, 30.0, subj, chunk=len(pos))
    parts = inspect_batch(pos, rot, focal, SENSOR, 30.0, subj, chunk=2)
    assert set(whole) == set(parts)
    for key in whole:
        assert np.array_equal(whole[key], parts[key], equal_nan=True), key
