"""The compiler and the simulator, measured with geometry only (not through the inspector):
thousands of sampled shots across the whole vocabulary, static and moving subjects."""

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.geometry.lens import box_corners, occupancy, project
from lenscraft.geometry.rotations import camera_axes, yaw_matrix, yaw_pitch_roll
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.language.instruction import LOW_LEVEL_FIELDS, LOW_LEVEL_PHRASES, Instruction
from lenscraft.language.schema import parse_shot
from lenscraft.simulate import (
    REJECT_REASONS,
    InstructionBatch,
    compile_codes,
    compile_shot,
    simulate,
)
from lenscraft.simulate.framing import FOCAL_RANGE_MM
from lenscraft.subject import (
    CLASS_NAMES,
    SUBJECT_CLASSES,
    SubjectBatch,
    sample_subjects,
    track_from_spec,
)

MT = {m: i for i, m in enumerate(V.MOVEMENT_TYPES)}
N_SHOTS = 3000


def _codes(n, rng, unspecified=0.25):
    out = {}
    for section, f in V.HIGH_LEVEL_FIELDS:
        c = rng.integers(0, len(V.field_values(section, f)), n)
        out[V.field_key(section, f)] = np.where(rng.random(n) < unspecified, -1, c)
    return out


@pytest.fixture(scope="module")
def shots():
    """N_SHOTS valid sampled shots, half around moving subjects of dynamic classes."""
    rng = np.random.default_rng(11)
    rows, moving = [], []
    while sum(len(r) for r in rows) < N_SHOTS:
        mv = rng.random(20000) < 0.5
        comp = compile_codes(_codes(20000, rng), mv, rng)
        keep = np.flatnonzero(comp.valid)
        rows.append([comp.instruction.instruction(i) for i in keep[: N_SHOTS - sum(len(r) for r in rows)]])
        moving.append(mv[keep][: len(rows[-1])])
    ins = InstructionBatch.from_instructions([x for r in rows for x in r])
    moving = np.concatenate(moving)
    dynamic = np.array([i for i, n in enumerate(CLASS_NAMES) if SUBJECT_CLASSES[n].dynamic])
    cls = np.where(moving, rng.choice(dynamic, N_SHOTS), rng.integers(0, len(CLASS_NAMES), N_SHOTS))
    motion = np.where(moving, rng.integers(1, len(V.SUBJECT_MOTIONS), N_SHOTS), 0)
    subj = sample_subjects(cls, motion, 30, 30.0, rng)
    cam = simulate(ins, subj, 30, 30.0, np.random.default_rng(5))
    return ins, subj, cam


def _roi(ins, subj, key, frame):
    """World ROI centre (B, 3), size (B, 3) and yaw (B,) of each row's shot size at ``frame``."""
    shot = ins.codes[key]
    fac = np.array([M.SHOT_ROI[s][0] for s in V.SHOT_SIZES])[shot][:, None]
    off = (1 - fac) * subj.abox_offset
    size = (1 - fac) * subj.abox_size + fac * subj.size
    yaw = subj.yaw[:, frame]
    return subj.center[:, frame] + np.einsum("bij,bj->bi", yaw_matrix(yaw), off), size, yaw


def _frame0(cam):
    return cam.position[:, 0], cam.rotation[:, 0], cam.focal_length_mm[:, 0]


def test_roi_occupancy_matches_the_shot_table(shots):
    ins, subj, cam = shots
    centre, size, yaw = _roi(ins, subj, "initial.shot_size", 0)
    ndc, depth = project(box_corners(centre, size, yaw), *_frame0(cam))
    target = np.array([M.target_occupancy(s) for s in V.SHOT_SIZES])[ins.codes["initial.shot_size"]]
    ratio = occupancy(ndc) / target
    # where the lens limit is reached (an ABox that can only be seen from inside the subject,
    # e.g. a house's door from behind) the size cannot be held; everywhere else it is
    at_limit = np.isclose(cam.focal_length_mm[:, 0], FOCAL_RANGE_MM[0]) | np.isclose(cam.focal_length_mm[:, 0], FOCAL_RANGE_MM[1])
    assert at_limit.mean() < 0.005
    assert np.all(np.abs(ratio[~at_limit] - 1) <= 0.10)
    assert np.median(np.abs(ratio - 1)) < 0.01
    assert np.all(depth[~at_limit] > 0)


def test_framing_puts_the_roi_centre_in_the_requested_cell(shots):
    ins, subj, cam = shots
    centre, _, _ = _roi(ins, subj, "initial.shot_size", 0)
    ndc, _ = project(centre[:, None], *_frame0(cam))
    np.testing.assert_array_equal(M.framing_from_ndc(ndc[:, 0]), ins.codes["initial.subject_framing"])
    # pans and tilts of static subjects end on the final framing
    rows = np.isin(ins.movement_type, [MT[m] for m in ("panLeft", "panRight", "tiltUp", "tiltDown")]) & ~subj.moving
    c1, _, _ = _roi(ins, subj, "final.shot_size", -1)
    ndc1, _ = project(c1[rows, None], cam.position[rows, -1], cam.rotation[rows, -1], cam.focal_length_mm[rows, -1])
    np.testing.assert_array_equal(M.framing_from_ndc(ndc1[:, 0]), ins.codes["final.subject_framing"][rows])


def test_camera_angle_and_subject_view_at_the_start(shots):
    ins, subj, cam = shots
    centre, _, yaw = _roi(ins, subj, "initial.shot_size", 0)
    rel = cam.position[:, 0] - centre
    elevation = np.degrees(np.arcsin(rel[:, 1] / np.linalg.norm(rel, axis=-1)))
    angle = M.angle_from_elevation(elevation, cam.position[:, 0, 1], subj.size[:, 1])
    np.testing.assert_array_equal(angle, ins.codes["initial.camera_angle"])
    local = np.einsum("bji,bj->bi", yaw_matrix(yaw), rel)
    view = M.view_from_azimuth(np.arctan2(local[:, 0], local[:, 2]))
    assert np.mean(view == ins.codes["initial.subject_view"]) > 0.998  # bird's-eye azimuths wobble


def test_never_below_the_ground_nor_inside_the_subject(shots):
    ins, subj, cam = shots
    assert np.all(cam.position[..., 1] >= M.ground_clearance(subj.size[:, 1])[:, None] - 1e-9)
    local = np.einsum("btji,btj->bti", yaw_matrix(subj.yaw), cam.position - subj.center)
    assert not np.any(np.all(np.abs(local) < subj.size[:, None] / 2, axis=-1))
    for a in (cam.position, cam.rotation, cam.focal_length_mm):
        assert np.all(np.isfinite(a))
    np.testing.assert_allclose(np.linalg.norm(cam.rotation, axis=-1), 1.0, atol=1e-9)


def _static_rows(shots, movement):
    ins, subj, cam = shots
    return ins, subj, cam, (ins.movement_type == MT[movement]) & ~subj.moving


def test_pan_left_keeps_its_place_and_turns_left(shots):
    ins, subj, cam, rows = _static_rows(shots, "panLeft")
    assert rows.sum() > 20
    np.testing.assert_allclose(cam.position[rows], np.broadcast_to(cam.position[rows, :1], cam.position[rows].shape))
    yaw, pitch, roll = yaw_pitch_roll(cam.rotation[rows])
    yaw = np.unwrap(yaw, axis=1)
    # yaw (and a level horizon) is moot looking straight down
    level = np.all(np.abs(pitch) < np.radians(80), axis=1) & (
        ins.codes["initial.camera_angle"][rows] != V.CAMERA_ANGLES.index("birdsEye"))
    assert level.mean() > 0.7
    steady = level & (ins.easing[rows] != V.EASINGS.index("handHeld"))  # hand-held shakes
    assert np.abs(roll[steady]).max() < 1e-6  # a pan-tilt head: the horizon stays level
    assert np.all(yaw[level, -1] - yaw[level, 0] > 0.05)
    assert np.all(np.diff(yaw[steady], axis=1) > -1e-4)


def test_dolly_in_shortens_the_distance_and_dolly_out_lengthens_it(shots):
    for movement, sign in (("dollyIn", -1), ("dollyOut", 1)):
        ins, subj, cam, rows = _static_rows(shots, movement)
        c0, _, _ = _roi(ins, subj, "initial.shot_size", 0)
        c1, _, _ = _roi(ins, subj, "final.shot_size", -1)  # each end about the ROI it frames
        d = np.stack([np.linalg.norm(cam.position[rows, 0] - c0[rows], axis=-1),
                      np.linalg.norm(cam.position[rows, -1] - c1[rows], axis=-1)], -1)
        assert rows.sum() > 20 and np.all(sign * (d[:, -1] - d[:, 0]) > 0)
        # by a visible amount, unless the subject's box or the ground is in the way
        assert np.mean(sign * (d[:, -1] - d[:, 0]) > 0.1 * d[:, 0]) > 0.97
        f = cam.focal_length_mm[rows]
        np.testing.assert_allclose(f, np.broadcast_to(f[:, :1], f.shape))


def test_truck_left_moves_along_the_cameras_minus_x(shots):
    ins, subj, cam, rows = _static_rows(shots, "truckLeft")
    right0, _, _ = camera_axes(cam.rotation[rows, 0])
    step = cam.position[rows, -1] - cam.position[rows, 0]
    along = np.sum(step * right0, -1)
    assert rows.sum() > 5 and np.all(along < 0)
    np.testing.assert_allclose(np.abs(along), np.linalg.norm(step, axis=-1), rtol=1e-6)
    np.testing.assert_allclose(cam.rotation[rows], np.broadcast_to(cam.rotation[rows, :1], cam.rotation[rows].shape))


def test_zoom_in_raises_the_focal_length_from_a_fixed_point(shots):
    ins, subj, cam, rows = _static_rows(shots, "zoomIn")
    f = cam.focal_length_mm[rows]
    np.testing.assert_allclose(cam.position[rows], np.broadcast_to(cam.position[rows, :1], cam.position[rows].shape))
    assert rows.sum() > 20 and np.all(f[:, -1] > 1.15 * f[:, 0]) and np.all(np.diff(f, axis=1) >= -1e-9)


def test_dolly_zooms_keep_the_subjects_size(shots):
    ins, subj, cam = shots
    rows = np.isin(ins.movement_type, [MT["dollyOutZoomIn"], MT["dollyInZoomOut"]])
    shot = ins.codes["initial.shot_size"][rows]
    fac = np.array([M.SHOT_ROI[s][0] for s in V.SHOT_SIZES])[shot][:, None, None]
    off = (1 - fac) * subj.abox_offset[rows, None]
    size = (1 - fac) * subj.abox_size[rows, None] + fac * subj.size[rows, None]
    centre = subj.center[rows] + np.einsum("btij,btj->bti", yaw_matrix(subj.yaw[rows]), off)
    ndc, _ = project(box_corners(centre, size, subj.yaw[rows]), cam.position[rows], cam.rotation[rows],
                     cam.focal_length_mm[rows])
    change = occupancy(ndc) / occupancy(ndc[:, :1])
    d = np.linalg.norm(cam.position[rows] - centre, axis=-1)
    assert np.all(np.abs(np.log(d[:, -1] / d[:, 0])) > 0.1)  # the distance does change
    kept = np.all(np.abs(change - 1) <= 0.10, axis=1)
    cell = np.array([M.FRAMING_CELL[f] for f in V.SUBJECT_FRAMINGS])[ins.codes["initial.subject_framing"][rows]]
    centred = np.all(cell == 0, axis=1) & ~subj.moving[rows]
    assert kept[centred].all()  # the textbook vertigo shot: exact
    assert kept.mean() > 0.9  # off-axis framings at wide angles: nearly always


def test_a_hundred_times_larger_subject_gives_the_same_framing_at_a_hundred_times_the_distance():
    rng = np.random.default_rng(2)
    n = 400
    comp = compile_codes(_codes(n * 8, rng, 0.4), np.zeros(n * 8, bool), rng)
    keep = np.flatnonzero(comp.valid)[:n]
    ins = comp.instruction.subset(keep)
    subj = sample_subjects(rng.integers(0, len(CLASS_NAMES), len(keep)), np.zeros(len(keep), int), 30, 30.0, rng)
    big = SubjectBatch(subj.center * 100, subj.size * 100, subj.yaw, subj.abox_offset * 100, subj.abox_size * 100,
                       subj.class_index, subj.motion_index)
    a = simulate(ins, subj, 30, 30.0, np.random.default_rng(0))
    b = simulate(ins, big, 30, 30.0, np.random.default_rng(0))
    np.testing.assert_allclose(b.position, 100 * a.position, rtol=1e-6, atol=1e-6 * np.abs(b.position).max())
    np.testing.assert_allclose(np.abs(np.sum(a.rotation * b.rotation, -1)), 1.0, atol=1e-9)
    np.testing.assert_allclose(b.focal_length_mm, a.focal_length_mm, rtol=1e-6)


def test_an_ant_is_filmed_at_its_own_eye_level():
    ins = compile_shot(parse_shot({"initial": {"camera_angle": "eye", "shot_size": "CU"}}))
    tr = track_from_spec("ant")
    cam = simulate(ins, SubjectBatch.from_tracks([tr]), 30, 30.0)
    head = tr.center[0] + tr.attention_center
    assert abs(cam.position[0, 0, 1] - head[1]) < 1e-4 and np.linalg.norm(cam.position[0, 0] - head) < 0.05
    low = simulate(compile_shot(parse_shot({"initial": {"camera_angle": "low", "shot_size": "ELS"}})),
                   SubjectBatch.from_tracks([tr]), 30, 30.0)
    assert M.ground_clearance(0.003) - 1e-12 <= low.position[0, 0, 1] < 0.003 / 2  # as low as the ground allows


def test_follow_rides_behind_a_moving_subject():
    tr = track_from_spec({"class": "human", "motion": "circular"})
    ins = compile_shot(parse_shot({"movement": {"type": "follow"}}), moving=True)
    cam = simulate(ins, SubjectBatch.from_tracks([tr]), 30, 30.0)
    rel = np.einsum("tji,tj->ti", yaw_matrix(tr.yaw), cam.position[0] - tr.center)
    travel = np.linalg.norm(tr.center[-1] - tr.center[0])
    assert np.linalg.norm(cam.position[0, -1] - cam.position[0, 0]) > 0.8 * travel
    assert np.all(rel[:, 2] < 0)  # behind: on the subject's -Z side all the time
    assert np.ptp(rel, axis=0).max() < 0.1 * np.linalg.norm(rel[0])


def test_constraints_static_location_distance_visibility_and_acceleration(shots):
    ins, subj, cam = shots
    still = ins.static_location
    np.testing.assert_allclose(cam.position[still & ~subj.moving], np.broadcast_to(
        cam.position[still & ~subj.moving][:, :1], cam.position[still & ~subj.moving].shape), atol=1e-9)
    orbit = ins.static_distance & np.isin(ins.movement_type, [MT[m] for m in ("arcLeft", "arcRight", "craneUp", "craneDown")])
    centre, _, _ = _roi(ins, subj, "initial.shot_size", 0)
    d = np.linalg.norm(cam.position[orbit & ~subj.moving] - centre[orbit & ~subj.moving, None], axis=-1)
    # except where the orbit would cut the ground or the subject's box (it then goes round)
    rows = orbit & ~subj.moving
    d = d[ins.easing[rows] != V.EASINGS.index("handHeld")]
    rows &= ins.easing != V.EASINGS.index("handHeld")  # hand-held shakes
    local = np.einsum("btji,btj->bti", yaw_matrix(subj.yaw[rows]), cam.position[rows] - subj.center[rows])
    near = np.all(np.abs(local) < 0.55 * subj.size[rows, None] + 0.03 * subj.size[rows].max(-1)[:, None, None], axis=-1)
    grounded = cam.position[rows, :, 1] <= M.ground_clearance(subj.size[rows, 1])[:, None] + 1e-9
    clear = ~np.any(near | grounded, axis=1)
    assert clear.mean() > 0.8
    np.testing.assert_allclose(d[clear], np.broadcast_to(d[clear, :1], d[clear].shape), rtol=1e-6)
    # a truck of a moving subject keeps it in the frame
    rows = ins.all_frames_visibility & np.isin(ins.movement_type, [MT[m] for m in ("truckLeft", "truckRight", "pedestalUp", "pedestalDown")])
    c_t = subj.center[rows] + np.einsum("btij,bj->bti", yaw_matrix(subj.yaw[rows]),
                                        (1 - np.array([M.SHOT_ROI[s][0] for s in V.SHOT_SIZES])[ins.codes["initial.shot_size"][rows]])[:, None] * subj.abox_offset[rows])
    ndc, _ = project(c_t[..., None, :], cam.position[rows], cam.rotation[rows], cam.focal_length_mm[rows])
    assert np.abs(ndc).max() <= 1.0


def test_max_acceleration_is_respected_for_straight_moves():
    rng = np.random.default_rng(4)
    tr = track_from_spec("human")
    sb = SubjectBatch.from_tracks([tr])
    base = compile_shot(parse_shot({"initial": {"shot_size": "LS"}, "movement": {"type": "dollyIn", "speed": "slowToFast"}}))
    free = simulate(base, sb, 30, 30.0, rng)
    acc = lambda p: np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=-1).max() * 30.0**2
    peak = acc(free.position[0])
    limit = 0.3 * peak / tr.size[0, 1]  # subject heights / s^2
    capped = simulate(base.model_copy(update={"max_acceleration": limit}), sb, 30, 30.0, rng)
    assert acc(capped.position[0]) <= 1.001 * limit * tr.size[0, 1] < peak
    np.testing.assert_allclose(capped.position[0, -1], free.position[0, -1])  # same end


@pytest.mark.parametrize("speed, late", [("slowToFast", True), ("fastToSlow", False)])
def test_speed_classes_shape_the_motion(speed, late):
    tr = track_from_spec("human")
    ins = compile_shot(parse_shot({"movement": {"type": "arcLeft", "speed": speed}}))
    cam = simulate(ins, SubjectBatch.from_tracks([tr]), 30, 30.0)
    step = np.linalg.norm(np.diff(cam.position[0], axis=0), axis=-1)
    assert (step[15:].sum() > step[:14].sum()) == late


def test_every_movement_and_easing_ends_where_the_movement_does():
    """Every easing of every movement: finite, the same first and last pose as every other
    easing (an easing reshapes time, not the move; hand-held shakes and is left out of the
    comparison), and a different middle for a slow-start and a slow-end easing of a move."""
    tr = SubjectBatch.from_tracks([track_from_spec({"class": "dog", "motion": "wave"}, 12, 24.0)] * len(V.EASINGS))
    steady = np.array([e != "handHeld" for e in V.EASINGS])
    i_in, i_out = V.EASINGS.index("easeInCubic"), V.EASINGS.index("easeOutCubic")
    for m in V.MOVEMENT_TYPES:
        base = compile_shot(parse_shot({"movement": {"type": m}}), moving=True)
        batch = InstructionBatch.from_instructions([base.model_copy(update={"easing": e}) for e in V.EASINGS])
        cam = simulate(batch, tr, 12, 24.0, np.random.default_rng(0))
        assert np.all(np.isfinite(cam.position)) and cam.position.shape == (len(V.EASINGS), 12, 3)
        for k in (0, -1):
            np.testing.assert_allclose(cam.position[steady, k], cam.position[steady][:1, k].repeat(steady.sum(), 0),
                                       atol=1e-6, err_msg=f"{m}: frame {k}")
            np.testing.assert_allclose(cam.focal_length_mm[steady, k], cam.focal_length_mm[0, k], rtol=1e-6)
        moved = np.linalg.norm(cam.position[0, -1] - cam.position[0, 0]) + np.abs(np.log(
            cam.focal_length_mm[0, -1] / cam.focal_length_mm[0, 0]))
        if m not in ("static", "follow", "track") and moved > 1e-3:
            mid = 6
            differs = (np.linalg.norm(cam.position[i_in, mid] - cam.position[i_out, mid])
                       + abs(np.log(cam.focal_length_mm[i_in, mid] / cam.focal_length_mm[i_out, mid])))
            assert differs > 1e-4, m


def test_subject_aware_interpolation_bows_away_from_the_subject():
    tr = track_from_spec("human", 31)
    sb = SubjectBatch.from_tracks([tr])
    base = compile_shot(parse_shot({"initial": {"shot_size": "MS"}, "movement": {"type": "dollyOut", "speed": "constant"}}))
    straight = simulate(base, sb, 31, 30.0).position[0]
    curved = simulate(base.model_copy(update={"interpolation": "subjectAware", "alpha": 0.5}), sb, 31, 30.0).position[0]
    np.testing.assert_allclose(curved[[0, -1]], straight[[0, -1]])
    head = tr.center[0] + tr.attention_center
    assert np.linalg.norm(curved[15] - head) > np.linalg.norm(straight[15] - head)


def test_dutch_rolls_and_zoom_out():
    tr = SubjectBatch.from_tracks([track_from_spec("human")])
    for m, sign in (("dutchLeft", 1), ("dutchRight", -1)):
        cam = simulate(compile_shot(parse_shot({"movement": {"type": m}})), tr, 30, 30.0)
        roll = yaw_pitch_roll(cam.rotation[0])[2]
        assert sign * roll[-1] > np.radians(5) and abs(roll[0]) < 1e-9
    cam = simulate(compile_shot(parse_shot({"movement": {"type": "zoomOut"}})), tr, 30, 30.0)
    assert cam.focal_length_mm[0, -1] < 0.85 * cam.focal_length_mm[0, 0]


def test_deterministic_for_a_seed(shots):
    ins, subj, _ = shots
    a = simulate(ins.subset(np.arange(200)), subj.subset(np.arange(200)), 30, 30.0, np.random.default_rng(1))
    b = simulate(ins.subset(np.arange(200)), subj.subset(np.arange(200)), 30, 30.0, np.random.default_rng(1))
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.rotation, b.rotation)


# --- the compiler ---------------------------------------------------------------------


def test_defaults_and_implied_ends():
    ins = compile_shot(parse_shot({}))
    assert (ins.initial.camera_angle, ins.initial.shot_size, ins.initial.subject_view,
            ins.initial.subject_framing, ins.movement_type) == ("eye", "mediumShot", "front", "center", "static")
    cases = {
        "dollyIn": ("shot_size", "mediumCloseUp"), "dollyOut": ("shot_size", "fullShot"),
        "zoomIn": ("shot_size", "mediumCloseUp"), "arcLeft": ("subject_view", "threeQuarterFrontRight"),
        "arcRight": ("subject_view", "threeQuarterFrontLeft"), "craneUp": ("camera_angle", "high"),
        "craneDown": ("camera_angle", "low"), "panLeft": ("subject_framing", "right"),
        "tiltUp": ("subject_framing", "bottom"), "truckRight": ("subject_framing", "left"),
    }
    for move, (field, want) in cases.items():
        assert getattr(compile_shot(parse_shot({"movement": {"type": move}})).final, field) == want, move
    follow = compile_shot(parse_shot({"movement": {"type": "follow"}}), moving=True)
    assert (follow.initial.subject_view, follow.initial.camera_angle) == ("back", "eye")
    track = compile_shot(parse_shot({"movement": {"type": "track"}}), moving=True)
    assert track.initial.subject_view in ("left", "right")
    assert compile_shot(parse_shot({"final": {"shot_size": "CU"}})).movement_type == "dollyIn"  # inferred


@pytest.mark.parametrize("shot, fields", [
    ({"initial": {"shot_size": "CU"}, "movement": {"type": "dollyIn"}, "final": {"shot_size": "LS"}},
     ("movement.type", "final.shot_size")),
    ({"movement": {"type": "panLeft"}, "final": {"shot_size": "LS"}}, ("movement.type", "final.shot_size")),
    ({"movement": {"type": "craneUp"}, "final": {"camera_angle": "low"}}, ("movement.type", "final.camera_angle")),
    ({"initial": {"subject_view": "front"}, "movement": {"type": "follow"}}, ("movement.type", "initial.subject_view")),
    ({"initial": {"shot_size": "ECU"}, "movement": {"type": "dollyIn"}}, ("movement.type", "initial.shot_size")),
])
def test_contradictions_name_both_fields(shot, fields):
    with pytest.raises(InputError) as err:
        compile_shot(parse_shot(shot), moving=True)
    for f in fields:
        assert f in str(err.value)


def test_follow_of_a_static_subject_is_rejected_with_a_reason():
    codes = {k: np.full(3, -1) for k in (V.field_key(s, f) for s, f in V.HIGH_LEVEL_FIELDS)}
    codes["movement.type"] = np.array([MT["follow"], MT["track"], MT["follow"]])
    res = compile_codes(codes, np.array([False, False, True]), np.random.default_rng(0))
    assert list(res.valid) == [False, False, True]
    assert REJECT_REASONS[res.reason[0]] == "needs_moving_subject"
    with pytest.raises(InputError, match="moving subject"):
        compile_shot(parse_shot({"movement": {"type": "follow"}}), moving=False)


def test_compiled_rows_are_consistent(shots):
    ins, _, _ = shots
    cols = ins.to_columns()
    for name, values in LOW_LEVEL_FIELDS.items():
        assert cols[name].min() >= 0 and cols[name].max() < len(values)
        assert set(LOW_LEVEL_PHRASES[name]) == set(values)
    for key in ("alpha", "max_acceleration_hps2", "dutch_angle_deg", "dolly_zoom_ratio"):
        assert cols[key].dtype == np.float64 and np.all(np.isfinite(cols[key]))
    again = InstructionBatch.from_instructions([ins.instruction(i) for i in range(50)])
    for k, v in again.to_columns().items():
        np.testing.assert_array_equal(v, cols[k][:50])
    assert isinstance(ins.instruction(0), Instruction)
    # what a move's mode promises
    rot = ins.mode == V.MOVEMENT_MODES.index("rotation")
    assert np.all(ins.static_location == rot)


def test_bad_codes_and_mismatched_batches():
    codes = {k: np.full(2, -1) for k in (V.field_key(s, f) for s, f in V.HIGH_LEVEL_FIELDS)}
    codes["initial.shot_size"] = np.array([0, 99])
    with pytest.raises(InputError, match="initial.shot_size"):
        compile_codes(codes, np.zeros(2, bool))
    ins = compile_shot(parse_shot({}))
    sb = SubjectBatch.from_tracks([track_from_spec("human")])
    with pytest.raises(InputError):
        simulate(ins, sb, 20, 30.0)  # the track has 30 frames
    with pytest.raises(InputError):
        simulate(ins, sb, 30, 0.0)


def test_batch_compile_agrees_with_one_shot_compile():
    from lenscraft.language.schema import Shot
    from lenscraft.simulate import shot_codes

    rng = np.random.default_rng(9)
    codes = _codes(300, rng, 0.5)
    moving = rng.random(300) < 0.5
    batch = compile_codes(codes, moving)  # no rng: the documented defaults
    for i in range(300):
        shot = Shot.from_fields({k: (None if v[i] < 0 else V.field_values(*k.split("."))[v[i]]) for k, v in codes.items()})
        assert all(shot_codes(shot)[k][0] == codes[k][i] for k in codes)
        if batch.valid[i]:
            assert compile_shot(shot, bool(moving[i])) == batch.instruction.instruction(i)
        else:
            with pytest.raises(InputError):
                compile_shot(shot, bool(moving[i]))


def test_follow_starts_behind_and_track_beside():
    """follow keeps behind, track alongside (DESIGN.md §1; meaning.FOLLOW_VIEWS /
    TRACK_VIEWS): each is accepted exactly from its own views."""
    n = len(V.SUBJECT_VIEWS)
    codes = {k: np.full(2 * n, -1) for k in (V.field_key(s, f) for s, f in V.HIGH_LEVEL_FIELDS)}
    codes["movement.type"] = np.repeat([MT["follow"], MT["track"]], n)
    codes["initial.subject_view"] = np.tile(np.arange(n), 2)
    res = compile_codes(codes, np.ones(2 * n, bool), np.random.default_rng(0))
    for i, view in enumerate(V.SUBJECT_VIEWS):
        assert res.valid[i] == (view in M.FOLLOW_VIEWS), view
        assert res.valid[n + i] == (view in M.TRACK_VIEWS), view
        if not res.valid[n + i]:
            assert REJECT_REASONS[res.reason[n + i]] == "initial_view_contradiction"
    assert not set(M.FOLLOW_VIEWS) & set(M.TRACK_VIEWS)
    with pytest.raises(InputError, match="follow"):
        compile_shot(parse_shot({"initial": {"subject_view": "threeQuarterBackLeft"},
                                 "movement": {"type": "track"}}), moving=True)


@pytest.mark.parametrize("move, start, end", [
    ("tiltDown", "topLeft", "outerTop"), ("tiltUp", "bottomRight", "outerBottom"),
    ("panLeft", "topRight", "outerRight"), ("panRight", "bottomLeft", "outerLeft"),
    ("pedestalUp", "bottomRight", "outerBottom"),
])
def test_moves_to_an_outer_cell_keep_the_other_axis(move, start, end):
    """A tilt to outerTop keeps the subject's column (any column beyond the top edge is
    outerTop), so the camera does not also pan; likewise pans keep the row."""
    shot = parse_shot({"initial": {"subject_framing": start, "camera_angle": "high"},
                       "movement": {"type": move}})
    ins = compile_shot(shot, moving=False)
    assert ins.final.subject_framing == end
    cam = simulate(ins, SubjectBatch.from_tracks([track_from_spec("human")]), 30, 30.0)
    tr = track_from_spec("human")
    roi = _roi(InstructionBatch.from_instructions([ins]), SubjectBatch.from_tracks([tr]),
               "initial.shot_size", 0)[0]
    ndc, _ = project(roi[:, None], cam.position[0], cam.rotation[0], cam.focal_length_mm[0])
    ndc = ndc[:, 0]  # (T, 2)
    kept = 0 if move.startswith(("tilt", "pedestal")) else 1
    # a turn keeps it exactly; a pedestal's perspective shifts it a little, in its third
    assert abs(ndc[-1, kept] - ndc[0, kept]) < (0.15 if move.startswith("pedestal") else 0.05)
    assert abs(ndc[-1, kept]) > 1 / 3
    assert M.framing_from_ndc(ndc[-1]) == V.SUBJECT_FRAMINGS.index(end)


def test_fixed_cameras_never_spin_about_their_view_axis(shots):
    """Pans and tilts from a fixed point never roll: the horizon and the turn about the
    view axis do not change together by as much as the move itself, at any angle (a
    level pan of a pitched camera turns about its view axis but keeps the horizon; a
    camera that cannot be level, looking steeply down at an off-centre subject, keeps its
    start orientation and swings, which leans the horizon without a view-axis turn)."""
    from lenscraft.geometry.rotations import quat_to_matrix
    from lenscraft.inspect.movement import accumulated_rotation

    ins, subj, cam = shots
    mt = ins.codes["movement.type"]
    rows = np.flatnonzero(np.isin(mt, [MT[m] for m in ("panLeft", "panRight", "tiltUp", "tiltDown")])
                          & (subj.motion_index == 0) & (ins.easing != V.EASINGS.index("handHeld")))
    q = cam.rotation[rows]
    turn = accumulated_rotation(quat_to_matrix(q), "local")[:, -1]  # (b, 3) tilt, pan, view
    _, pitch, roll = yaw_pitch_roll(q)
    horizon = (np.unwrap(roll, axis=1) - roll[:, :1])[:, -1]
    both = np.where(np.sign(horizon) == np.sign(turn[:, 2]), np.minimum(np.abs(horizon), np.abs(turn[:, 2])), 0.0)
    swing = np.hypot(turn[:, 0], turn[:, 1])
    steep = np.abs(pitch).max(-1) > np.radians(89.0)  # no horizon at all
    assert len(rows) > 100
    assert np.all((both < np.maximum(0.5 * swing, 0.02)) | steep)
