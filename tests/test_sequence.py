"""Shot language v2 through ``lenscraft.shoot``: independent geometric checks of the
sequence simulator (no inspector): each axis moves its own channel in its own sense,
alone and in pairs; boundaries are continuous and cuts jump; frame counts; paces,
amount words and explicit amounts; physical limits filming a person; style jitter."""

from __future__ import annotations

import itertools
import subprocess

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lenscraft
from lenscraft.errors import InputError
from lenscraft.geometry.rotations import yaw_pitch_roll
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V

#: one name per axis (the sense checked is the vocabulary's sign)
AXIS_NAME = {"forward": "dollyIn", "lateral": "truckRight", "vertical": "pedestalUp",
             "azimuth": "arcRight", "elevation": "craneUp", "yaw": "panLeft",
             "pitch": "tiltUp", "roll": "dutchLeft", "focal": "zoomIn"}
TRANSLATIONS = ("forward", "lateral", "vertical")
ORBITS = ("azimuth", "elevation")
TURNS = ("yaw", "pitch", "roll")


def film(types, amount=None, subject=None, **extra):
    mv = {"type": list(types) if len(types) > 1 else types[0]}
    if amount is not None:
        mv["amount"] = amount
    spec = {"segments": [{"movement": mv, **extra}]}
    if subject is not None:
        spec["subject"] = subject
    return lenscraft.shoot(spec)


def pivot(traj):
    """The ROI centre filmed at frame 0 (medium shot of the default subject)."""
    s = traj.subject
    fac = M.SHOT_ROI["mediumShot"][0]
    return s.center[0] + (1 - fac) * np.asarray(s.attention_center)


def channels(traj):
    """The nine channels from frame 0 to the last: displacement along the start's line of
    sight to the pivot, its horizontal right and world up (m); azimuth and elevation of the
    camera round the pivot (rad); the relative turn's components about world Y, the camera's
    own X and Z (rad); log focal ratio."""
    p, q, f = traj.position, traj.rotation, traj.focal_length_mm
    c = pivot(traj)
    r0 = Rotation.from_quat(q[0]).as_matrix()
    fwd = (c - p[0]) / np.linalg.norm(c - p[0])
    right = r0[:, 0].copy()
    right[1] = 0
    right /= np.linalg.norm(right)
    d = p[-1] - p[0]
    rel0, rel1 = p[0] - c, p[-1] - c
    az = np.arctan2(rel1[0], rel1[2]) - np.arctan2(rel0[0], rel0[2])
    el = np.arcsin(rel1[1] / np.linalg.norm(rel1)) - np.arcsin(rel0[1] / np.linalg.norm(rel0))
    turn = Rotation.from_quat(q[-1]) * Rotation.from_quat(q[0]).inv()
    (y0, y1), (p0, p1), (r0_, r1_) = (np.asarray(v)[[0, -1]] for v in yaw_pitch_roll(q))
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    az, el = wrap(az), el
    # pan and tilt relative to the orbit: an arc turns the view with it, a crane pitches it
    return {"forward": d @ fwd, "lateral": d @ right, "vertical": d[1], "azimuth": az,
            "elevation": el, "yaw_raw": wrap(y1 - y0), "pitch_raw": p1 - p0,
            "yaw": wrap(y1 - y0 - az), "pitch": p1 - p0 + el, "roll": wrap(r1_ - r0_),
            "focal": np.log(f[-1] / f[0]),
            "distance": np.linalg.norm(rel1) - np.linalg.norm(rel0), "travel": np.linalg.norm(d),
            "turn": turn.magnitude()}


@pytest.mark.parametrize("axis", list(AXIS_NAME))
def test_each_axis_alone_moves_its_own_channel_in_its_own_sense(axis):
    ch = channels(film([AXIS_NAME[axis]]))
    assert ch[axis] > 0.02, (axis, ch)
    if axis in TRANSLATIONS:
        assert ch["turn"] < 1e-6 and abs(ch["focal"]) < 1e-9
        others = [a for a in TRANSLATIONS if a != axis]
        assert all(abs(ch[a]) < 1e-6 + 0.02 * ch["travel"] for a in others), ch
    elif axis in ORBITS:
        assert abs(ch["distance"]) < 1e-6 and abs(ch["focal"]) < 1e-9
        other = "elevation" if axis == "azimuth" else "azimuth"
        assert abs(ch[other]) < 1e-6 and abs(ch["roll"]) < 1e-6
    elif axis in TURNS:
        assert ch["travel"] < 1e-9 and abs(ch["focal"]) < 1e-9
        assert all(abs(ch[a]) < 1e-6 for a in TURNS if a != axis), ch
    else:  # zoom
        assert ch["travel"] < 1e-9 and ch["turn"] < 1e-9


PAIRS = [(a, b) for a, b in itertools.combinations(AXIS_NAME, 2)
         if not (a in TRANSLATIONS + ORBITS and b in TRANSLATIONS + ORBITS)]


@pytest.mark.parametrize("a,b", PAIRS)
def test_pairs_each_move_as_they_do_alone(a, b):
    """A translation or orbit with a turn or zoom: the position is the move's alone, the
    turn or the lens the other's alone (their durations are equalized by giving both)."""
    both = channels(film([AXIS_NAME[a], AXIS_NAME[b]], duration_s=2.0))
    one = channels(film([AXIS_NAME[a]], duration_s=2.0))
    two = channels(film([AXIS_NAME[b]], duration_s=2.0))
    for ch, alone in ((a, one), (b, two)):
        if a in TRANSLATIONS and ch in ("yaw", "pitch"):
            ch = ch + "_raw"  # a translation does not turn the camera: the turn is the pan's
        assert both[ch] == pytest.approx(alone[ch], rel=0.02, abs=1e-6), (a, b, ch)
    if a in TRANSLATIONS + ORBITS:
        assert both["travel"] == pytest.approx(one["travel"], rel=1e-6, abs=1e-9)


def test_translations_together_add_up():
    both = film(["truckRight", "dollyIn"], duration_s=2.0)
    d = both.position[-1] - both.position[0]
    singles = [film([n], duration_s=2.0) for n in ("truckRight", "dollyIn")]
    total = sum(t.position[-1] - t.position[0] for t in singles)
    assert np.allclose(d, total, atol=1e-9)


SEQUENCES = [
    {"segments": [{"movement": {"type": "dollyIn"}}, {"movement": {"type": "panLeft"}},
                  {"movement": {"type": "static"}, "duration_s": 1.0}]},
    {"subject": {"class": "car", "motion": "linear"},
     "segments": [{"movement": {"type": ["truckRight", "tiltUp"]}},
                  {"movement": {"type": "arcLeft", "pace": "fast"}}]},
    {"subject": {"class": "dog", "motion": "circular"},
     "segments": [{"movement": {"type": "craneUp"}}, {"movement": {"type": "zoomOut"}},
                  {"movement": {"type": ["dollyOut", "dutchRight"]}}]},
]


def _steps(traj):
    pos = np.linalg.norm(np.diff(traj.position, axis=0), axis=-1)
    ang = Rotation.from_quat(traj.rotation[1:]).inv() * Rotation.from_quat(traj.rotation[:-1])
    lens = np.abs(np.diff(np.log(traj.focal_length_mm)))
    return pos, ang.magnitude(), lens


@pytest.mark.parametrize("spec", SEQUENCES)
def test_no_jump_at_a_continuous_boundary(spec):
    traj = lenscraft.shoot(spec)
    pos, ang, lens = _steps(traj)
    for seg in traj.segments[1:]:
        i = seg["first"] - 1  # the step across the boundary
        near = slice(max(i - 3, 0), i + 4)
        # no larger than the largest step around it (the path is continuous there)
        assert pos[i] <= 1.5 * np.delete(pos[near], 3 if i >= 3 else i).max() + 1e-9
        assert ang[i] <= 1.5 * np.delete(ang[near], 3 if i >= 3 else i).max() + 1e-9
        assert lens[i] <= 1.5 * np.delete(lens[near], 3 if i >= 3 else i).max() + 1e-9


def test_a_cut_jumps_and_starts_its_own_setup():
    traj = lenscraft.shoot({"segments": [
        {"movement": {"type": "dollyIn"}},
        {"cut": True, "initial": {"shot_size": "closeUp", "subject_view": "back"},
         "movement": {"type": "static"}, "duration_s": 1.0}]})
    segs = traj.segments
    assert [s["cut"] for s in segs] == [False, True]
    pos, ang, _ = _steps(traj)
    i = segs[1]["first"] - 1
    assert pos[i] > 20 * np.median(pos[:i]) and ang[i] > np.radians(90)
    # the new setup: behind the subject (camera on its -Z side)
    assert traj.position[segs[1]["first"], 2] < traj.subject.center[0, 2]


@pytest.mark.parametrize("fps", [24.0, 25.0, 30.0])
@pytest.mark.parametrize("durations", [(1.0,), (0.7, 2.3), (1.5, 1.0, 3.25)])
def test_frames_are_fps_times_total_duration_plus_one(fps, durations):
    names = ["panLeft", "tiltUp", "zoomIn"]
    spec = {"fps": fps, "segments": [{"movement": {"type": n}, "duration_s": d}
                                     for n, d in zip(names, durations)]}
    traj = lenscraft.shoot(spec)
    assert traj.n_frames == round(fps * sum(durations)) + 1
    assert traj.segments[0]["first"] == 0 and traj.segments[-1]["last"] == traj.n_frames - 1
    assert sum(s["last"] - s["first"] + 1 for s in traj.segments) == traj.n_frames


def test_a_top_level_frame_count_scales_every_segment():
    spec = {"frames": 91, "segments": [{"movement": {"type": "panLeft"}, "duration_s": 1.0},
                                       {"movement": {"type": "tiltUp"}, "duration_s": 2.0}]}
    traj = lenscraft.shoot(spec)
    lengths = [s["last"] - s["first"] + 1 for s in traj.segments]
    assert traj.n_frames == 91 and lengths == [30, 61]


def _peak_speed(traj, kind):
    if kind == "translation":
        return (np.linalg.norm(np.diff(traj.position, axis=0), axis=-1) * traj.fps).max()
    return (_steps(traj)[1] * traj.fps).max()


@pytest.mark.parametrize("name,kind", [("dollyIn", "translation"), ("truckLeft", "translation"),
                                       ("panRight", "rotation"), ("arcLeft", "rotation"),
                                       ("craneUp", "rotation"), ("dutchLeft", "rotation")])
def test_peak_speed_orders_slow_normal_fast(name, kind):
    peaks = [_peak_speed(lenscraft.shoot({"segments": [{"movement": {"type": name, "pace": p,
                                                                      "amount": "small"}}]}), kind)
             for p in V.PACES]
    assert peaks[0] < peaks[1] < peaks[2]
    assert peaks[2] / peaks[0] == pytest.approx(M.PACE_FACTOR["fast"] / M.PACE_FACTOR["slow"], rel=0.05)


@pytest.mark.parametrize("axis", list(AXIS_NAME))
def test_amount_words_strictly_increase(axis):
    words = [w for w in V.AMOUNT_WORDS if w in M.AMOUNT[M.AXIS_AMOUNT[axis]] and w != "full"]
    moved = [abs(channels(film([AXIS_NAME[axis]], amount=w))[axis]) for w in words]
    assert all(a < b for a, b in zip(moved, moved[1:])), (axis, moved)


@pytest.mark.parametrize("name,amount,channel,expect", [
    ("panLeft", {"angle_deg": 25}, "yaw", np.radians(25)),
    ("tiltDown", {"angle_deg": 12}, "pitch", -np.radians(12)),
    ("dutchRight", {"angle_deg": 15}, "roll", -np.radians(15)),
    ("arcLeft", {"angle_deg": 70}, "azimuth", -np.radians(70)),
    ("craneUp", {"angle_deg": 20}, "elevation", np.radians(20)),
    ("dollyIn", {"distance_m": 0.8}, "forward", 0.8),
    ("truckLeft", {"distance_m": 1.2}, "lateral", -1.2),
    ("pedestalUp", {"distance_m": 0.4}, "vertical", 0.4),
    ("zoomIn", {"zoom_ratio": 1.8}, "focal", np.log(1.8)),
    ("zoomOut", {"zoom_ratio": 2.0}, "focal", -np.log(2.0)),
])
def test_explicit_amounts_land_within_5_percent(name, amount, channel, expect):
    assert channels(film([name], amount=amount))[channel] == pytest.approx(expect, rel=0.05)


def test_distance_ratio_is_of_the_camera_subject_distance():
    traj = film(["dollyIn"], amount={"distance_ratio": 0.5})
    c = pivot(traj)
    d0, d1 = (np.linalg.norm(traj.position[i] - c) for i in (0, -1))
    assert d1 / d0 == pytest.approx(0.5, rel=0.05)


def test_a_person_at_normal_pace_is_filmed_at_physical_speeds():
    """A dolly peaks at about 1.5 m/s or less, a pan at about 60 deg/s or less (the sources
    of the pace table are in language/meaning.py)."""
    for speed in V.MOVEMENT_SPEEDS:
        dolly = lenscraft.shoot({"initial": {"shot_size": "longShot"},
                                 "movement": {"type": "dollyIn", "speed": speed},
                                 "final": {"shot_size": "closeUp"}})
        assert _peak_speed(dolly, "translation") <= 1.5
        pan = lenscraft.shoot({"segments": [{"movement": {"type": "panLeft", "speed": speed,
                                                          "amount": "large"}}]})
        assert np.degrees(_peak_speed(pan, "rotation")) <= 60.0


def test_a_slow_dolly_past_an_ant_is_millimetres_a_second_and_past_a_building_metres():
    ant = film(["dollyIn"], subject={"class": "ant"}, **{})
    building = film(["dollyIn"], subject={"class": "building"})
    v_ant = _peak_speed(ant, "translation")
    v_building = _peak_speed(building, "translation")
    assert v_ant < 0.02 and v_building > 2.0


def _jitter(spec):
    """RMS angle (over the vertical FOV) between the styled shot and the same shot locked."""
    styled = lenscraft.shoot(spec)
    locked = lenscraft.shoot({**spec, "style": "locked"})
    ang = (Rotation.from_quat(styled.rotation).inv() * Rotation.from_quat(locked.rotation)).magnitude()
    fov = 2 * np.arctan(styled.sensor_mm[1] / (2 * styled.focal_length_mm))
    return float(np.sqrt(np.mean((ang / fov) ** 2)))


@pytest.mark.parametrize("name", ["static", "dollyIn", "arcLeft"])
def test_jitter_orders_locked_steadicam_handheld_shaky(name):
    jit = [_jitter({"style": s, "segments": [{"movement": {"type": name}, "duration_s": 3.0}]})
           for s in V.STYLES]
    assert jit[0] == 0.0 and jit[0] < jit[1] < jit[2] < jit[3], jit


def test_style_shakes_as_much_on_screen_in_a_close_up_as_in_a_wide_shot():
    def screen_jitter(size):
        return _jitter({"style": "handheld", "initial": {"shot_size": size},
                        "segments": [{"movement": {"type": "static"}, "duration_s": 3.0}]})

    assert screen_jitter("closeUp") == pytest.approx(screen_jitter("longShot"), rel=0.1)


def test_a_segment_style_overrides_the_shot_style():
    traj = lenscraft.shoot({"style": "locked", "segments": [
        {"movement": {"type": "static"}, "duration_s": 1.0},
        {"movement": {"type": "static"}, "duration_s": 1.0, "style": "shaky"}]})
    _, ang, _ = _steps(traj)
    first = traj.segments[1]["first"]
    assert np.all(ang[:first - 1] < 1e-12) and ang[first:].max() > 1e-4


@pytest.mark.parametrize("doc,field", [
    ({"movement": {"type": ["panLeft", "panRight"]}}, "movement.type"),
    ({"movement": {"type": ["static", "zoomIn"]}}, "movement.type"),
    ({"segments": [{}], "movement": {"type": "panLeft"}}, "segments and movement"),
    ({"segments": [{"duration_s": 0}]}, "segments.0.duration_s"),
    ({"segments": [{"duration_s": -2}]}, "segments.0.duration_s"),
    ({"movement": {"type": "panLeft", "amount": {"angle_deg": 721}}}, "angle_deg"),
    ({"movement": {"type": "zoomIn", "amount": {"zoom_ratio": 0}}}, "zoom_ratio"),
    ({"movement": {"type": "zoomIn", "amount": {"zoom_ratio": -1}}}, "zoom_ratio"),
    ({"segments": [{"movement": {"type": "panLeft"}}] * 65}, "64 segments"),
    ({"segments": [{"duration_s": 400}, {"duration_s": 300}]}, "600 s"),
    ({"segments": [{"movement": {"type": "panLeft", "amount": {"distance_m": 2}}}]}, "distance_m"),
    ({"segments": [{"movement": {"type": "follow"}}]}, "moving subject"),
])
def test_bad_v2_input_names_the_field(doc, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        lenscraft.shoot(doc)


def test_learned_engines_refuse_v2_shots_and_film_v1_at_their_length():
    v2 = {"segments": [{"movement": {"type": "panLeft"}}, {"movement": {"type": "static"}}]}
    with pytest.raises(InputError, match="v2"):
        lenscraft.shoot(v2, engine="et")
    assert lenscraft.shoot({"movement": {"type": "panLeft"}}, engine="et").n_frames == 30


def test_a_v1_move_without_frames_lasts_as_long_as_it_takes_at_normal_pace():
    spec = {"initial": {"shot_size": "longShot"}, "movement": {"type": "dollyIn"},
            "final": {"shot_size": "closeUp"}}
    normal = lenscraft.shoot(spec)
    travel = np.linalg.norm(normal.position[-1] - normal.position[0])
    expect = travel / M.pace_speed("forward", "normal", normal.subject.size)
    assert normal.duration == pytest.approx(expect, abs=1.5 / normal.fps)
    slow = lenscraft.shoot({**spec, "movement": {"type": "dollyIn", "pace": "slow"}})
    assert slow.duration == pytest.approx(2 * normal.duration, rel=0.02)
    assert lenscraft.shoot({**spec, "frames": 30}).n_frames == 30


def test_the_resolved_description_is_a_valid_shot_with_every_amount():
    from lenscraft.language.schema import parse_shot

    traj = lenscraft.shoot({"segments": [{"movement": {"type": ["arcLeft", "zoomIn"], "amount": "small"}},
                                         {"movement": {"type": "static"}}]})
    resolved = traj.extra["shot_resolved"]
    shot = parse_shot(resolved)
    seg = resolved["segments"][0]
    assert seg["movement"]["amount"]["angle_deg"] == pytest.approx(M.AMOUNT["orbit_deg"]["small"])
    assert seg["movement"]["amount"]["zoom_ratio"] == pytest.approx(M.AMOUNT["zoom_ratio"]["small"])
    assert len(shot.segments) == 2 and resolved["segments"][1]["duration_s"] == M.HOLD_S


def test_captions_say_every_segment_in_order():
    from lenscraft.language.captions import VERB, caption
    from lenscraft.language.schema import parse_shot

    shot = parse_shot({"segments": [
        {"movement": {"type": ["dollyIn", "panLeft"], "pace": "slow"}},
        {"movement": {"type": "static"}, "duration_s": 1.0},
        {"cut": True, "initial": {"shot_size": "closeUp", "subject_view": "back"},
         "movement": {"type": "craneUp"}}], "style": "handheld"})
    for style in range(3):
        text = caption(shot, style)
        at = [text.index(p) for p in ("slowly pushes in", "while panning left", "holds for a second",
                                      "cut to a close-up", VERB["craneUp"])]
        assert at == sorted(at) and text.startswith("Handheld"), text


@pytest.mark.parametrize("fps,frames", [(24.0, None), (60.0, None), (None, 12), (None, 400)])
def test_resampling_carries_the_segments_by_time(fps, frames):
    traj = lenscraft.shoot({"segments": [
        {"movement": {"type": "panLeft"}, "duration_s": 1.0},
        {"cut": True, "movement": {"type": "static"}, "duration_s": 1.3},
        {"movement": {"type": "tiltUp"}, "duration_s": 0.7}]})
    out = traj.resample(fps=fps) if fps else traj.resample(n_frames=frames)
    segs = out.segments  # validated: a partition of the new frames
    assert [s["cut"] for s in segs] == [False, True, False]
    for old, new in zip(traj.segments, segs):
        assert out.times[new["first"]] >= traj.times[old["first"]] - 1e-9
        assert new["first"] == 0 or out.times[new["first"] - 1] < traj.times[old["first"]]


def test_a_spec_file_given_where_the_prompt_goes_is_read_as_the_spec(tmp_path):
    import json
    import subprocess
    from pathlib import Path

    spec = Path(__file__).resolve().parents[1] / "examples" / "three_beats.json"
    subprocess.run(["lenscraft", "shoot", str(spec), "--out", str(tmp_path / "d")], check=True,
                   capture_output=True)
    doc = json.loads((tmp_path / "d" / "trajectory.json").read_text())
    assert len(doc["segments"]) == 3 and "translation" not in doc


def _film_sampled_locked(n: int, seeds: tuple[int, int, int], fps: float = 30.0):
    """``n`` sampled v2 shots (``dataset.sequences``, every class, half moving) filmed
    locked by the sequence simulator, their subjects' tracks long enough for the longest
    -> (SequenceBatch, SubjectBatch, Filmed). ``seeds``: descriptions, subjects, film."""
    from lenscraft.dataset.sequences import sample_sequences
    from lenscraft.simulate import sequence as S
    from lenscraft.subject import sample_subjects

    seq, cls, mot = sample_sequences(n, np.random.default_rng(seeds[0]))
    seq.style[:] = 0
    probe = sample_subjects(cls, mot, 2, fps, np.random.default_rng(seeds[1]))
    _, duration, _ = S.resolve(seq, probe, fps)
    frames = int(np.round(np.bincount(seq.shot, duration, minlength=n).max() * fps)) + 2
    subjects = sample_subjects(cls, mot, frames, fps, np.random.default_rng(seeds[1]))
    return seq, subjects, S.film(seq, subjects, fps, np.random.default_rng(seeds[2]))


def test_sampled_v2_shots_have_no_jump_but_at_their_cuts():
    """Sampled v2 shots (every subject class, half of them moving, weaving ones included;
    dollies into long subjects; rides after other moves), filmed locked: no step in position
    or aim is a jump except at a cut, i.e. larger than four times the largest step within
    three frames either side (plus a hair of the subject distance), other than where a
    moving subject walks into the camera's place (the camera is pushed out of its box). Dollies crossing into a long
    subject's box used to flip between its front and back faces, and rides started with a
    turn by the heading's smoothing."""
    seq, subjects, out = _film_sampled_locked(300, seeds=(11, 3, 4))
    moving = np.linalg.norm(np.ptp(subjects.center, axis=1), axis=-1) > 1e-6
    jumps = []
    for b in np.flatnonzero(out.valid):
        t = out.n_frames[b]
        pos = np.linalg.norm(np.diff(out.position[b, :t], axis=0), axis=-1)
        rot = Rotation.from_quat(out.rotation[b, :t])
        ang = (rot[1:] * rot[:-1].inv()).magnitude()
        dist = np.linalg.norm(out.position[b, :t] - subjects.center[b, :t], axis=-1)
        cuts = {int(out.first[r]) - 1 for r in np.flatnonzero((seq.shot == b) & seq.cut)}
        for i in range(len(pos)):
            if i in cuts:
                continue
            near = [j for j in range(max(i - 3, 0), min(i + 4, len(pos))) if j != i and j not in cuts]
            if pos[i] > 4 * pos[near].max() + 1e-3 * dist[i] or ang[i] > 4 * ang[near].max() + 1e-4:
                if not (moving[b] and dist[max(i - 3, 0):i + 4].min() < subjects.size[b].max()):
                    jumps.append((int(b), i, float(pos[i]), float(ang[i])))
    assert not jumps, f"{len(jumps)} jumps, first {jumps[:5]}"


def test_a_subject_that_runs_into_a_fixed_camera_is_reported(tmp_path):
    """A hold in front of a subject walking at it: the subject reaches the camera and its
    box would shove it along (no hold any more). `lenscraft shoot` films it all the same
    and warns, naming the frame; the sequence simulator marks the shot as not filmable as
    asked (the round trip and the v2 dataset leave such shots out). Filmed from behind,
    the subject walks away: no warning."""
    warned = []
    for view in ("front", "back"):
        spec = tmp_path / f"{view}.yaml"
        spec.write_text(f"initial: {{subject_view: {view}, shot_size: MS}}\n"
                        "segments: [{movement: {type: static}, duration_s: 8}]\n"
                        "subject: {class: human, motion: linear}\n")
        res = subprocess.run(["lenscraft", "shoot", str(spec), "--out", str(tmp_path / view)],
                             capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        assert (tmp_path / view / "trajectory.json").exists()
        warned.append("runs into the camera at frame" in res.stderr)
    assert warned == [True, False]
    # the sequence simulator: the same hold, filmed in a batch, is refused with the reason
    from lenscraft.language.schema import parse_shot
    from lenscraft.simulate import sequence as S
    from lenscraft.subject import SubjectBatch, track_from_spec

    shot = parse_shot({"initial": {"subject_view": "front", "shot_size": "MS"},
                       "segments": [{"movement": {"type": "static"}, "duration_s": 8}]})
    subjects = SubjectBatch.from_tracks([track_from_spec({"class": "human", "motion": "linear"}, 241, 30.0)])
    seq = S.from_shots([shot], np.array([True]), 30.0)
    out = S.film(seq, subjects, 30.0, np.random.default_rng(0))
    assert not out.valid[0] and "runs into the camera" in out.reason[0] and out.shoved[0] > 0


def test_sampled_v2_views_never_turn_over_the_vertical():
    """A crane pitches the view by the angle it climbs and a tilt adds its own: together they
    stop short of straight up or down (``sequence.MAX_ELEVATION``), over 400 sampled v2
    shots filmed locked. A crane up with a tilt down used to carry the view past straight
    down, where it turns over (the inspector read the crane's end as a crane down)."""
    from lenscraft.simulate import sequence as S

    _, _, out = _film_sampled_locked(400, seeds=(17, 5, 6))
    view = Rotation.from_quat(out.rotation.reshape(-1, 4)).apply([0.0, 0.0, -1.0]).reshape(out.rotation.shape[:2] + (3,))
    pitch = np.degrees(np.arcsin(np.clip(view[..., 1], -1, 1)))
    inside = np.arange(out.rotation.shape[1])[None] < out.n_frames[:, None]
    worst = np.abs(np.where(inside, pitch, 0.0)).max()
    assert worst <= np.degrees(S.MAX_ELEVATION) + 0.5, worst
