"""Inspector v2 (DESIGN.md §6): segments, movement sets, pace, style, cuts, the pivot of a
camera path without a subject, and E.T.'s own translation tags (REFERENCE.md §4)."""

from __future__ import annotations

import json
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lenscraft.formats import import_file
from lenscraft.geometry.rotations import look_at_quat, matrix_to_quat, quat_to_matrix
from lenscraft.inspect import inspect_trajectory, read_segments
from lenscraft.inspect.et_tags import PATTERN_NAMES, et_tags
from lenscraft.inspect.frames import SubjectArrays
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.language.schema import parse_shot
from lenscraft.trajectory import SubjectTrack, Trajectory

THIRD = Path(__file__).resolve().parents[1] / ".." / "shared" / "thirdparty"
SIZE = (0.5, 1.75, 0.3)
PIVOT = np.array([0.0, SIZE[1] / 2, 0.0])
EASE = {"linear": lambda u: u, "easeInQuad": lambda u: u * u,
        "easeOutQuad": lambda u: 1 - (1 - u) ** 2,
        "easeInOutSine": lambda u: 0.5 - 0.5 * np.cos(np.pi * u)}


def _film(segments, fps=30.0, style="locked", seed=0):
    """A camera path made by hand after the simulator's conventions: each segment's axes
    planned against its start (forward towards the pivot, lateral along the start's
    horizontal right, arcs about the vertical through the pivot, cranes about the start's
    right, pan about world +Y, tilt/roll about the camera's X/Z), every axis at the progress
    of the segment's easing, the slowest-finishing axis at the pace, band-limited rotation
    noise of the style (RMS STYLE.rot x vertical FOV). segments: [(names, pace, word, speed,
    cut)]. Returns position, rotation, focal, first frames."""
    p = np.array([0.0, 1.6, 4.0])
    r = quat_to_matrix(look_at_quat(p, PIVOT))
    f = 35.0
    pos, rot, foc, firsts = [p], [r], [f], []
    for names, pace, word, speed, cut in segments:
        if cut:  # a new setup: the camera elsewhere round the subject
            p = PIVOT + Rotation.from_euler("y", 70, degrees=True).apply(p - PIVOT) * 0.7
            r = quat_to_matrix(look_at_quat(p, PIVOT))
        axes = [a for n in names for a in V.MOVEMENT_AXIS[n]]
        dist = np.linalg.norm(p - PIVOT)
        amount, secs = {}, []
        for ax, sign in axes:
            a = M.AMOUNT[M.AXIS_AMOUNT[ax]][word]
            amount[ax] = sign * (np.log(a) if ax == "focal" else a)
            size = a * dist if V.AXIS_UNIT[ax] == "distance" else abs(amount[ax])
            secs.append(size / float(M.pace_speed(ax, pace, SIZE)))
        n = int(round((max(secs) if secs else M.HOLD_S) * fps))
        firsts.append(len(pos) - 1)  # a cut moves it to the new setup's frame below
        right = r[:, 0] * [1, 0, 1]
        right /= np.linalg.norm(right)
        towards = (PIVOT - p) / dist
        start = (p, r, f)
        if cut:
            pos.append(p)
            rot.append(r)
            foc.append(f)
            firsts[-1] = len(pos) - 1
        for i in range(1, n + 1):
            e = EASE[M.SPEED_EASING[speed]](i / n)
            q, rq, fq = start[0].copy(), start[1].copy(), start[2]
            for ax, _ in axes:
                a = amount[ax] * e
                if ax == "forward":
                    q = q + towards * a * dist
                elif ax == "lateral":
                    q = q + right * a * dist
                elif ax == "vertical":
                    q = q + np.array([0, 1, 0]) * a * dist
                elif ax in ("azimuth", "elevation"):
                    axis = np.array([0, 1, 0]) if ax == "azimuth" else -right
                    m = Rotation.from_rotvec(np.radians(a) * axis).as_matrix()
                    q, rq = PIVOT + m @ (q - PIVOT), m @ rq
                elif ax == "yaw":
                    rq = Rotation.from_rotvec(np.radians(a) * np.array([0, 1, 0])).as_matrix() @ rq
                elif ax in ("pitch", "roll"):
                    local = [1, 0, 0] if ax == "pitch" else [0, 0, 1]
                    rq = rq @ Rotation.from_rotvec(np.radians(a) * np.array(local)).as_matrix()
                elif ax == "focal":
                    fq = start[2] * np.exp(a)
            pos.append(q)
            rot.append(rq)
            foc.append(fq)
        p, r, f = pos[-1], rot[-1], foc[-1]
    pos, rot, foc = np.array(pos), np.array(rot), np.array(foc)
    if style != "locked":
        rng = np.random.default_rng(seed)
        lo, hi = M.STYLE[style]["band_hz"]
        secs = np.arange(len(pos)) / fps
        freq = lo * (hi / lo) ** rng.uniform(size=(3, 6))
        phase = rng.uniform(0, 2 * np.pi, (3, 6))
        noise = np.sin(2 * np.pi * freq[None] * secs[:, None, None] + phase[None]).sum(-1) * np.sqrt(2 / 6)
        vfov = 2 * np.arctan(20.25 / (2 * foc))
        noise = noise * (M.STYLE[style]["rot"] * vfov)[:, None] * [1, 1, 0.5]
        rot = rot @ Rotation.from_rotvec(noise).as_matrix()
    return pos, matrix_to_quat(rot), foc, firsts


def _read(pos, quat, focal, fps=30.0):
    t = len(pos)
    subject = SubjectArrays.from_any(dict(center=np.broadcast_to(PIVOT, (1, t, 3)),
                                          size=np.array([SIZE]), yaw=np.zeros((1, t))), 1, t)
    return read_segments(pos[None], quat[None], focal[None], (36.0, 20.25), fps, subject)[0]


SINGLE = [n for n, spec in V.MOVEMENT_AXIS.items()
          if spec and spec[0][0] != "ride"]
PAIRS = [("truckRight", "dollyIn"), ("dollyOut", "panLeft"), ("pedestalUp", "zoomIn"),
         ("arcLeft", "tiltUp"), ("craneUp", "dutchLeft"), ("truckLeft", "tiltDown"),
         ("dollyIn", "panRight", "tiltUp"), ("arcRight", "zoomOut")]


def _axes(names):
    return {a for n in names for a in V.MOVEMENT_AXIS[n]}


@pytest.mark.parametrize("style", ["locked", "steadicam", "handheld"])
def test_single_and_compound_moves_read_back_with_pace(style):
    rng = np.random.default_rng(len(style))
    sets = [(n,) for n in SINGLE] + PAIRS
    hits = paces = 0
    for k, names in enumerate(sets):
        pace = V.PACES[k % 3]
        word = ("small", "medium", "large")[k % 3]
        pos, quat, focal, _ = _film([(names, pace, word, "smoothStartStop", False)], style=style,
                                    seed=int(rng.integers(1 << 30)))
        r = _read(pos, quat, focal)
        segs = r["segments"]
        hits += len(segs) == 1 and _axes(segs[0]["names"]) == _axes(names)
        paces += len(segs) == 1 and segs[0].get("pace") == pace
    assert hits >= 0.9 * len(sets), (hits, len(sets))
    assert paces >= 0.85 * len(sets), (paces, len(sets))


def test_sequences_split_into_their_segments_and_cuts():
    rng = np.random.default_rng(7)
    choices = [(n,) for n in SINGLE] + PAIRS + [("static",)]
    count = sets = total = 0
    for _ in range(24):
        k = int(rng.integers(2, 5))
        plan, prev = [], None
        for j in range(k):
            names = choices[int(rng.integers(len(choices)))]
            while prev is not None and _axes(names) == _axes(prev):
                names = choices[int(rng.integers(len(choices)))]
            plan.append((names, V.PACES[int(rng.integers(3))], "medium",
                         V.MOVEMENT_SPEEDS[int(rng.integers(4))], bool(j and rng.random() < 0.25)))
            prev = names
        pos, quat, focal, firsts = _film(plan)
        segs = _read(pos, quat, focal)["segments"]
        count += len(segs) == k
        if len(segs) == k:
            for seg, want in zip(segs, plan):
                sets += _axes(seg["names"]) == _axes(want[0])
                assert seg["cut"] == want[4]
            total += k
    # a regression floor at the measured 16/24: the target (95% of shots) is not
    # met yet (docs/inspector.md, "Inspector v2")
    assert count >= 16, count
    assert sets >= 0.85 * total, (sets, total)


def test_style_orders_and_reads_back():
    jitter = {}
    for style in V.STYLES:
        values, right = [], 0
        for seed in range(6):
            pos, quat, focal, _ = _film([(("panLeft",), "normal", "medium", "smoothStartStop", False)],
                                        style=style, seed=seed)
            r = _read(pos, quat, focal)
            values.append(r["jitter"])
            right += r["style"] == style
        jitter[style] = np.median(values)
        assert right >= 5, (style, right)
    levels = [jitter[s] for s in V.STYLES]
    assert levels == sorted(levels) and len(set(levels)) == 4


def test_multi_segment_reading_is_a_valid_scd():
    plan = [(("dollyIn",), "normal", "medium", "smoothStartStop", False),
            (("static",), "normal", "medium", "smoothStartStop", False),
            (("craneUp",), "slow", "small", "constant", True)]
    pos, quat, focal, _ = _film(plan)
    t = len(pos)
    traj = Trajectory(position=pos, rotation=quat, focal_length_mm=focal, fps=30.0,
                      subject=SubjectTrack(center=np.broadcast_to(PIVOT, (t, 3)).copy(),
                                           size=np.array(SIZE), yaw=np.zeros(t)))
    shot = inspect_trajectory(traj).shot
    parsed = parse_shot(shot)
    assert [s.movement.type for s in parsed.segments] == ["dollyIn", "static", "craneUp"]
    assert [s.cut for s in parsed.segments] == [False, False, True]
    assert shot["segments"][2]["initial"] and shot["style"] == "locked"
    assert sum(s["duration_s"] for s in shot["segments"]) == pytest.approx((t - 1) / 30.0, abs=1e-3)


@pytest.mark.parametrize("name", ["Round-RI", "Round-RI_90", "Round-RI-120"])
def test_motionctrl_orbits_read_as_arcs(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = import_file(THIRD / "motionctrl" / "basic" / f"test_camera_{name}.json")
    reading = inspect_trajectory(traj)
    assert reading.v2["pivot"] == "convergence"
    assert reading.shot["movement"]["type"] in ("arcLeft", "arcRight")


ET = sorted((THIRD / "et" / "traj").glob("*.txt"))


@pytest.mark.parametrize("path", ET, ids=[p.stem for p in ET])
def test_et_tags_agree_with_et_own(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = import_file(path, "kitti", focal_mm=30.0)
    ours = et_tags(traj.position[None], traj.rotation[None], traj.fps)[0]
    theirs = np.load(THIRD / "et" / "cam_segments" / f"{path.stem}.npy")
    assert ours.shape == theirs.shape
    assert np.mean(ours == theirs) >= 0.9


def test_cli_tags_et_json_and_summary(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        path = import_file(ET[-1], "kitti", focal_mm=30.0).save(tmp_path / "et.json")
    out = subprocess.run(["lenscraft", "inspect", str(path), "--json", "--tags", "et"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    theirs = np.load(THIRD / "et" / "cam_segments" / f"{ET[-1].stem}.npy")
    assert len(data["et_tags"]) == len(theirs)
    assert np.mean([a == PATTERN_NAMES[b] for a, b in zip(data["et_tags"], theirs)]) >= 0.9
    parse_shot(data["shot"])
    text = subprocess.run(["lenscraft", "inspect", str(path), "--tags", "et"],
                          capture_output=True, text=True)
    assert text.returncode == 0 and "et: pairs 0-" in text.stdout and "trucking_right" in text.stdout
    bad = subprocess.run(["lenscraft", "inspect", str(path), "--tags", "cam"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--tags" in bad.stderr


def _real(path, **opts):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return inspect_trajectory(import_file(path, **opts)).v2["segments"]


def _names(seg):
    return set(seg["names"])


RIGHTWARD = {"truckRight", "arcRight"}  # the camera goes to its own right
LEFTWARD = {"truckLeft", "arcLeft"}


# the E.T. samples read as camera paths (E.T. captions the camera's own translation)
def test_et_truck_right_and_push_in():
    """'The camera trucks right and pushes in': one segment, forward and to the right."""
    name = "2011_F_EuMeT2wBo_00014_00001"
    segs = _real(THIRD / "et" / "traj" / f"{name}.txt", fmt="kitti",
                 intrinsics=THIRD / "et" / "intrinsics" / f"{name}.npy")
    assert len(segs) == 1
    assert "dollyIn" in _names(segs[0]) and _names(segs[0]) & RIGHTWARD


def test_et_truck_left():
    """'The camera trucks left': one segment to the camera's left (with the pan the other
    way it makes, an arc)."""
    name = "2011_KAeAqaA0Llg_00005_00001"
    segs = _real(THIRD / "et" / "traj" / f"{name}.txt", fmt="kitti",
                 intrinsics=THIRD / "et" / "intrinsics" / f"{name}.npy")
    assert len(segs) == 1 and _names(segs[0]) & LEFTWARD


def test_et_truck_right_then_static():
    """'The camera trucks right ... once the character stops, the camera remains static':
    a move to the right, then one hold to the end (E.T.'s own tags: static from pair 92).
    The hold turns 6 deg after frame 110, slower and smaller than a slight, slow pan: its
    drift, not a move of its own."""
    name = "2011_MCkKihQrNA4_00014_00000"
    segs = _real(THIRD / "et" / "traj" / f"{name}.txt", fmt="kitti",
                 intrinsics=THIRD / "et" / "intrinsics" / f"{name}.npy")
    assert len(segs) == 2 and _names(segs[0]) & RIGHTWARD
    assert segs[-1]["names"] == ("static",) and 75 < segs[-1]["first"] < 100
    assert 3.0 < segs[-1]["drift_deg"] < 10.0


DATADOP = THIRD / "datadop"


def test_datadop_files_carry_monst3rs_scene_depth():
    """DataDoP's transforms are MonST3R's scene units: the import records the depth those
    fix (0.5), and it follows the unit scale."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        path = DATADOP / "text_rgbd_case2_transforms_cleaning.json"
        assert import_file(path).extra["scene_depth_m"] == pytest.approx(0.5)
        assert import_file(path, unit_scale=0.1).extra["scene_depth_m"] == pytest.approx(5.0)
        other = import_file(THIRD / "motionctrl" / "basic" / "test_camera_Round-RI.json")
    assert "scene_depth_m" not in other.extra


def test_the_scene_depth_survives_a_nerfstudio_export(tmp_path):
    """A DataDoP path exported to a nerfstudio camera_path.json (at any unit scale) and
    imported again keeps its scene depth, and reads the same segments."""
    from lenscraft.formats import export

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = import_file(DATADOP / "text_rgbd_case2_transforms_cleaning.json")
        want = [(s["names"], s["first"], s["last"]) for s in inspect_trajectory(traj).v2["segments"]]
        for scale in (1.0, 100.0):
            out = export(traj, "nerfstudio", tmp_path / f"path_{scale:g}.json", unit_scale=scale)[0]
            back = import_file(out)
            assert back.extra["scene_depth_m"] == pytest.approx(0.5)
            got = [(s["names"], s["first"], s["last"]) for s in inspect_trajectory(back).v2["segments"]]
            assert got == want, scale


def test_datadop_case1_arcs_right_then_shifts_right_and_forward_then_holds():
    """'Moves right while yawing left, then shifts right and forward, and finally remains
    static': the move right with the yaw left (the arc right it makes about the point the
    views converge on), then the move right without it (a truck) and forward, then the
    hold. The first two beats blend (the yaw fades as the camera goes on); the change of
    course between them is a beat of its own (segments._split_courses)."""
    segs = _real(DATADOP / "text_rgbd_case1_transforms_cleaning.json")
    assert len(segs) == 3
    assert "arcRight" in _names(segs[0]) and segs[0]["last"] < 60
    assert {"truckRight", "dollyIn"} <= _names(segs[1]) and "arcRight" not in _names(segs[1])
    assert segs[2]["names"] == ("static",) and segs[2]["first"] > 90


def test_datadop_case2_holds_moves_left_and_forward_then_holds():
    """'Remains static, then moves left and forward, and finally holds a static position
    again': the opening hold, the move left (with the pan right it makes, an arc left) and
    forward, and the last hold, which turns 5 deg: its drift."""
    segs = _real(DATADOP / "text_rgbd_case2_transforms_cleaning.json")
    assert len(segs) == 3
    assert segs[0]["names"] == ("static",) and segs[0]["last"] < 40
    assert _names(segs[1]) & LEFTWARD and "dollyIn" in _names(segs[1])
    assert segs[2]["names"] == ("static",) and segs[2]["drift_deg"] < 7.5


def test_datadop_case3_forward_throughout():
    """'The camera steadily moves forward throughout the entire sequence'."""
    segs = _real(DATADOP / "text_rgbd_case3_transforms_cleaning.json")
    assert [s["names"] for s in segs] == [("dollyIn",)]


#: what a name does to the view in the camera's own terms, where that is two motions: an
#: arc travels across the view and turns back to its centre (arcRight: right, with a pan
#: left), a crane rises and tilts down to it. A caption's truck with a pan the other way
#: is then what our arc reads
_VISIBLE = {"azimuth": (("lateral", 1), ("yaw", 1)), "elevation": (("vertical", 1), ("pitch", -1))}


def _visible(names):
    out = set()
    for name in names:
        for axis, sign in V.MOVEMENT_AXIS[name]:
            out |= {(a, sign * s) for a, s in _VISIBLE.get(axis, ((axis, 1),))}
    return out


_ET_SAMPLES = ("2011_F_EuMeT2wBo_00014_00001", "2011_KAeAqaA0Llg_00005_00001", "2011_MCkKihQrNA4_00014_00000")
CAPTIONED = [(THIRD / "et" / "caption" / f"{n}.txt", THIRD / "et" / "traj" / f"{n}.txt",
              {"fmt": "kitti", "intrinsics": THIRD / "et" / "intrinsics" / f"{n}.npy"}) for n in _ET_SAMPLES] + [
    (DATADOP / f"text_rgbd_case{c}_caption.json", DATADOP / f"text_rgbd_case{c}_transforms_cleaning.json", {})
    for c in (1, 2, 3)]


@pytest.mark.parametrize("caption,path,opts", CAPTIONED, ids=[p.stem[:24] for _, p, _ in CAPTIONED])
def test_real_paths_read_what_their_captions_say(caption, path, opts):
    """The six captioned real paths, read by the inspector, and their captions, read by
    the translator: the same beats, holds where the caption holds, and every motion the
    caption names in its beat (the reading may name more: a tilt or roll the captioners'
    thresholds leave out, a dolly under the caption's dominant direction)."""
    from lenscraft.text.translator import translate

    text = caption.read_text() if caption.suffix == ".txt" else json.loads(caption.read_text())["Movement"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec = translate(text, top_k=1)[0].spec
    said = [seg["movement"].get("type") for seg in spec.get("segments") or [{"movement": spec["movement"]}]]
    said = [(t,) if isinstance(t, str) else tuple(t) for t in said]
    read = [s["names"] for s in _real(path, **opts)]
    assert len(read) == len(said), (text, said, read)
    for want, got in zip(said, read):
        if want == ("static",):
            assert got == ("static",), (text, said, read)
        else:
            assert _visible(want) <= _visible(got), (text, said, read)


@pytest.fixture(scope="module")
def roundtrip():
    from lenscraft.inspect import roundtrip_v2 as RT

    out, seq, subjects, pace = RT.film_sample(2000, seed=0)
    readings = RT.read_filmed(out, subjects)
    return RT.compare(out, seq, pace, readings), readings, out


def test_roundtrip_v2_against_the_sequence_simulator(roundtrip):
    """Issue 13's round trip: 2,000 sampled v2 shots (1-4 segments, compound sets of up to
    3 names, every pace, amount and style, static and moving subjects of every class), of
    which the simulator films 1,948 (52 whose subject runs into the camera are refused).
    The issue's targets, asserted as they stand: segment count 95%, movement set 90%, pace
    85%, style 90% (measured: 95.2%, 90.3% / 97.6% with trades, 98.7%, 95.9%;
    docs/inspector.md, "Inspector v2"). The count holds by 4 shots (1,855 of 1,948) and the
    set by 11 segments (4,111 of 4,555): a change to the reader or the simulator that costs
    more fails here. Pace and style, far above their targets, keep the floors under their
    measured figures."""
    res, _, _ = roundtrip
    assert res["shots"] >= 1900
    assert res["count"] >= 0.95
    assert res["sets"] >= 0.90
    assert res["pace"] >= 0.97
    assert res["style"] >= 0.95
    assert res["sets_or_trade"] >= 0.965


def test_roundtrip_readings_are_valid_sequences(roundtrip):
    """Every reading tiles its shot's frames in order; neighbours differ in movement set
    or are split by a cut; every shot has a style."""
    _, readings, out = roundtrip
    for r, t in zip(readings, out.n_frames):
        segs = r["segments"]
        assert segs[0]["first"] == 0 and segs[-1]["last"] == t - 1
        for a, b in zip(segs, segs[1:]):
            assert b["first"] == a["last"] + 1
            assert b["cut"] or a["names"] != b["names"]
        assert r["style"] in V.STYLES


def test_change_points_keep_every_cut_on_short_paths_and_close_cuts():
    """Every cut starts a segment, however short the path or close the cuts (sampled paths
    of 2-40 pairs at 24-60 fps with 1-4 cuts anywhere)."""
    from lenscraft.inspect.segments import change_points

    rng = np.random.default_rng(3)
    for _ in range(200):
        fps = float(rng.choice([24.0, 25.0, 30.0, 60.0]))
        n = int(rng.integers(2, 41))
        cut = np.zeros((1, n), bool)
        cut[0, rng.choice(n, size=min(n, int(rng.integers(1, 5))), replace=False)] = True
        starts = change_points([(rng.normal(size=(1, n, 7)), np.array([True]))], cut, fps)[0]
        want = {int(i) + 1 for i in np.flatnonzero(cut[0]) if int(i) + 1 < n}
        assert want <= set(starts), (fps, n, np.flatnonzero(cut[0]), starts)


def test_a_still_subjects_style_does_not_depend_on_the_batch():
    """A shot reads the same jitter alone as beside shots whose subject moves."""
    from lenscraft.inspect import roundtrip_v2 as RT
    from lenscraft.inspect.frames import SubjectArrays, measure_frames

    out, seq, subjects, _ = RT.film_sample(40, seed=4)
    t = int(out.n_frames.min())
    moving = np.ptp(subjects.center[:, :t], axis=1).max(-1) > 1e-6
    assert moving.any() and (~moving).any()

    def read(idx):
        subj = SubjectArrays(subjects.center[idx, :t], np.broadcast_to(subjects.size[idx, None], (len(idx), t, 3)),
                             subjects.yaw[idx, :t], subjects.abox_offset[idx], subjects.abox_size[idx])
        pos, rot, foc = out.position[idx, :t], out.rotation[idx, :t], out.focal_length_mm[idx, :t]
        roi = measure_frames(pos, rot, foc, np.array([36.0, 20.25]), subj)["roi_offset"]
        return read_segments(pos, rot, foc, (36.0, 20.25), 30.0, subj, roi)

    batch = read(np.arange(40))
    for i in np.flatnonzero(~moving)[:5]:
        alone = read(np.array([i]))[0]
        assert alone["jitter"] == pytest.approx(batch[i]["jitter"], rel=1e-9, abs=1e-12)
        assert [s["names"] for s in alone["segments"]] == [s["names"] for s in batch[i]["segments"]]


@pytest.mark.parametrize("argv", [
    ["-m", "lenscraft.inspect.roundtrip_v2", "--shots", "0"],
    ["-m", "lenscraft.train.roundtrip_v2", "--weights", "/nonexistent/w.safetensors", "--shots", "5"],
])
def test_round_trip_commands_refuse_bad_input_with_exit_2(argv):
    import sys

    r = subprocess.run([sys.executable, *argv], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert ("--shots" in r.stderr) or ("--weights" in r.stderr)


def test_a_path_too_short_for_two_segments_reads_as_one():
    """Under two minimum segments (0.8 s) the reader has no resolution for a boundary: a
    path that dollies in and then trucks right within 0.3-0.75 s reads as one segment
    (with one segment of 0.4 s at least the reader would otherwise split it anywhere)."""
    rng = np.random.default_rng(7)
    fps = 30.0
    for _ in range(40):
        t = int(rng.integers(10, 24))  # frames: n = t - 1 pairs < 2 x 12
        half = t // 2
        step = np.zeros((t - 1, 3))
        step[:half, 2] = -rng.uniform(0.02, 0.05)  # towards the subject (-Z)
        step[half:, 0] = rng.uniform(0.02, 0.05)  # then to the right
        pos = np.concatenate([[[0.0, 1.6, 4.0]], [0.0, 1.6, 4.0] + np.cumsum(step, 0)])
        quat = matrix_to_quat(quat_to_matrix(look_at_quat(pos, np.broadcast_to(PIVOT, pos.shape))))
        subject = SubjectArrays(np.zeros((1, t, 3)) + [0.0, SIZE[1] / 2, 0.0], np.broadcast_to(SIZE, (1, t, 3)),
                                np.zeros((1, t)), np.zeros((1, 3)), np.ones((1, 3)))
        segs = read_segments(pos[None], quat[None], np.full((1, t), 35.0), (36.0, 20.25), fps, subject)[0]["segments"]
        assert len(segs) == 1, (t, [s["names"] for s in segs])


def _pan_in_a_hold(angle_deg, pan_s, axis="y", fps=30.0, before_s=1.0, total_s=4.5):
    """A still camera (no subject) that holds, turns ``angle_deg`` about its own ``axis``
    over ``pan_s`` with a smoothstep ease, and holds again."""
    t = np.arange(int(round(total_s * fps)) + 1) / fps
    u = np.clip((t - before_s) / pan_s, 0.0, 1.0)
    angle = np.radians(angle_deg) * u * u * (3.0 - 2.0 * u)
    quat = Rotation.from_euler(axis, angle[:, None]).as_quat()
    return Trajectory(position=np.zeros((len(t), 3)), rotation=quat, focal_length_mm=np.full(len(t), 35.0), fps=fps)


@pytest.mark.parametrize("axis", ["y", "x", "z"], ids=["pan", "tilt", "roll"])
def test_a_reframe_under_the_smallest_words_is_the_holds_drift(axis):
    """A turn smaller than 0.6 x a "slight" amount and slower than 0.6 x the "slow" pace in a
    hold reads as one hold that drifts that much (segments.DRIFT); one at least slight and
    slow reads as the move it is, between two holds."""
    rng = np.random.default_rng({"y": 1, "x": 2, "z": 3}[axis])
    slight = M.AMOUNT["roll_deg" if axis == "z" else "angle_deg"]["slight"]
    slow = M.NORMAL_PACE["roll" if axis == "z" else "yaw"] * M.PACE_FACTOR["slow"]
    for _ in range(6):
        angle = rng.uniform(0.2, 0.6) * slight * rng.choice([-1, 1])
        rate = rng.uniform(0.2, 0.6) * slow
        segs = inspect_trajectory(_pan_in_a_hold(angle, max(abs(angle) / rate, 0.5), axis)).v2["segments"]
        assert [s["names"] for s in segs] == [("static",)], (angle, rate)
        assert segs[0]["drift_deg"] == pytest.approx(abs(angle), rel=0.05)
    for _ in range(6):
        angle = rng.uniform(1.0, 3.0) * slight * rng.choice([-1, 1])
        rate = rng.uniform(1.0, 3.0) * slow
        segs = inspect_trajectory(_pan_in_a_hold(angle, abs(angle) / rate, axis)).v2["segments"]
        assert len(segs) == 3 and segs[0]["names"] == segs[2]["names"] == ("static",), (angle, rate)
        assert segs[1]["amount"]["angle_deg"] == pytest.approx(abs(angle), rel=0.05)


def test_the_drift_rule_leaves_paths_with_a_subject_alone(monkeypatch):
    """The drift rule is for camera paths alone: framing a still subject, a small slow pan
    reads the same with it and without it (segments.DRIFT = 0 turns it off)."""
    from lenscraft.inspect import segments

    for angle in (3.0, 5.0, 6.5):
        cam = _pan_in_a_hold(angle, 2.0)
        subject = SubjectTrack(center=np.tile([0.0, SIZE[1] / 2, -4.0], (cam.n_frames, 1)),
                               size=np.tile(SIZE, (cam.n_frames, 1)),
                               yaw=np.zeros(cam.n_frames), class_name="human")
        traj = Trajectory(position=cam.position + [0.0, 0.9, 0.0], rotation=cam.rotation,
                          focal_length_mm=cam.focal_length_mm, fps=cam.fps, subject=subject)
        with_rule = inspect_trajectory(traj)
        monkeypatch.setattr(segments, "DRIFT", 0.0)
        without = inspect_trajectory(traj)
        monkeypatch.undo()
        assert with_rule.shot == without.shot
        assert [s["names"] for s in with_rule.v2["segments"]] == [s["names"] for s in without.v2["segments"]]
        # and without the subject the rule reads one hold
        alone = inspect_trajectory(cam).v2["segments"]
        assert [s["names"] for s in alone] == [("static",)]


def _blended(v_first, v_then, first_s, then_s, blend_s, turn_deg=(0.0, 0.0, 0.0), fps=30.0):
    """A camera path without a subject, as tracked footage moves (DataDoP's case 1): one
    move that eases in and out over 0.4 s and slows to 30% of its first speed as it goes,
    its camera-frame velocity (right, up, back; m/s) blending from ``v_first`` to
    ``v_then`` over ``blend_s`` around ``first_s``, while it turns ``turn_deg`` (about its
    Y, X, Z) over the first beat alone, fading in the same blend."""
    total = first_s + then_s
    t = np.arange(int(round(total * fps)) + 1) / fps

    def ease(x):
        x = np.clip(x, 0.0, 1.0)
        return x * x * (3.0 - 2.0 * x)

    u = ease((t - first_s + blend_s / 2) / blend_s)
    speed = ease(t / 0.4) * ease((total - t) / 0.4) * (1.0 - 0.7 * t / total)
    v = ((1.0 - u)[:, None] * np.asarray(v_first) + u[:, None] * np.asarray(v_then)) * speed[:, None]
    w = (1.0 - u) * speed
    angle = np.cumsum(w) / max(np.sum(w[:-1]), 1e-12)  # 0 -> 1 over the first beat
    rot = Rotation.from_euler("YXZ", np.radians(np.asarray(turn_deg))[None] * angle[:, None])
    step = rot[:-1].apply(v[:-1] / fps)
    pos = np.concatenate([[[0.0, 1.6, 0.0]], [0.0, 1.6, 0.0] + np.cumsum(step, 0)])
    return Trajectory(position=pos, rotation=rot.as_quat(), focal_length_mm=np.full(len(t), 35.0), fps=fps)


def _read_with_and_without_courses(traj, monkeypatch):
    from lenscraft.inspect import segments

    with_rule = [(s["names"], s["first"]) for s in inspect_trajectory(traj).v2["segments"]]
    monkeypatch.setattr(segments, "_split_courses", lambda starts, *args: (starts, set()))
    without = [(s["names"], s["first"]) for s in inspect_trajectory(traj).v2["segments"]]
    monkeypatch.undo()
    return with_rule, without


def _two_beats(reading, want, change):
    """Whether a reading's moves (holds aside) are ``want``, the second from within 12
    frames of ``change``."""
    moves = [(n, f) for n, f in reading if n != ("static",)]
    return [n for n, _ in moves] == want and abs(moves[1][1] - change) <= 12


def test_a_change_of_course_inside_one_eased_move_is_a_beat(monkeypatch):
    """Without a subject, a move that pushes in while trucking and then only pushes in (or
    the other way round), the truck fading over 0.2-0.6 s as the move slows, reads as the
    two beats, split within 0.4 s of the change: right in 15 of 16 sampled paths, never
    wrong where the reading without the course rule was right, and right more often than
    that reading (9 of 16: the related-merge joins the beats, or the costs never part
    them)."""
    rng = np.random.default_rng(7)
    ref = M.NORMAL_PACE["forward"] * M.REFERENCE_LENGTH_M
    right = alone = 0
    for _ in range(16):
        forward = rng.uniform(0.3, 0.6) * ref
        side = forward * rng.uniform(0.7, 1.4) * rng.choice([-1.0, 1.0])
        first_s = rng.uniform(1.5, 2.5)
        beats = [np.array([side, 0.0, -forward]), np.array([0.0, 0.0, -forward])]
        if rng.random() < 0.5:
            beats.reverse()
        traj = _blended(beats[0], beats[1], first_s, first_s * rng.uniform(0.8, 1.25), rng.uniform(0.2, 0.6))
        truck = ("dollyIn", "truckRight" if side > 0 else "truckLeft")
        want = [truck, ("dollyIn",)] if beats[0][0] else [("dollyIn",), truck]

        with_rule, without = _read_with_and_without_courses(traj, monkeypatch)
        ok = [_two_beats(r, want, first_s * 30.0) for r in (with_rule, without)]
        assert ok[0] or not ok[1], (with_rule, without)
        right += ok[0]
        alone += ok[1]
    assert right >= 15 and right > alone


def test_a_turn_that_fades_on_one_course_is_no_beat_of_its_own(monkeypatch):
    """The course rule parts beats on a change of travel only: a dolly whose pan, tilt or
    roll fades half way, or a truck whose roll does, while it goes on, reads the same with
    the rule and without it. (A pan that fades on a truck turns an arc into a truck: a
    change of course, as in DataDoP's case 1.)"""
    rng = np.random.default_rng(8)
    ref = M.NORMAL_PACE["forward"] * M.REFERENCE_LENGTH_M
    for k in range(24):
        along, about = [(2, 0), (2, 1), (2, 2), (0, 2)][k % 4]  # (velocity axis, turn axis)
        v = np.zeros(3)
        v[along] = rng.uniform(0.3, 0.7) * ref * rng.choice([-1.0, 1.0])
        turn = np.zeros(3)
        turn[about] = rng.uniform(5.0, 25.0) * rng.choice([-1.0, 1.0])
        first_s = rng.uniform(1.5, 2.5)
        traj = _blended(v, v, first_s, first_s * rng.uniform(0.8, 1.25), rng.uniform(0.2, 0.6), tuple(turn))
        with_rule, without = _read_with_and_without_courses(traj, monkeypatch)
        assert with_rule == without, (turn, with_rule, without)


def test_datadop_case1_reads_its_beats_however_its_ends_are_trimmed():
    """The windows the course rule reads over start at the move's first frame; case 1 reads
    its arc, then its truck, with up to 5 still frames before it or its first 5 frames cut,
    and with its last 1-12 frames cut (the change near frame 37 of the file)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = import_file(DATADOP / "text_rgbd_case1_transforms_cleaning.json")
    pos, rot, foc = traj.position, traj.rotation, traj.focal_length_mm
    still = [np.concatenate([np.repeat(x[:1], k, 0), x]) for k in range(6) for x in (pos, rot, foc)]
    cases = [(*still[3 * k:3 * k + 3], 37 + k) for k in range(6)]
    cases += [(pos[k:], rot[k:], foc[k:], 37 - k) for k in range(1, 6)]
    cases += [(pos[:-k], rot[:-k], foc[:-k], 37) for k in range(1, 13)]
    for p, r, f, change in cases:
        segs = read_segments(p[None], r[None], f[None], traj.sensor_mm, traj.fps,
                             scene_depth=traj.extra["scene_depth_m"])[0]["segments"]
        moves = [s for s in segs if s["names"] != ("static",)]
        assert len(moves) == 2, (len(p), change, [s["names"] for s in segs])
        assert "arcRight" in moves[0]["names"] and "truckRight" in moves[1]["names"], [s["names"] for s in segs]
        assert abs(moves[1]["first"] - change) <= 12, (change, moves[1]["first"])


def test_the_course_rule_leaves_lenscrafts_own_shots_read_without_their_subject_alone(monkeypatch):
    """LensCraft's planned shots (the v2 round trip's sample, still subjects) read without
    their subject, as a camera path exported alone: the course rule reads at most 5% of them
    otherwise than the reading without it, and loses the segment count of at most 2%
    (docs/scripts/without_subject.py; 400 filmed shots: 8 of 217 read otherwise, 2 lost)."""
    from lenscraft.inspect import roundtrip_v2 as RT
    from lenscraft.inspect import segments

    out, seq, subjects, _ = RT.film_sample(400, seed=0)
    still = np.linalg.norm(subjects.center - subjects.center[:, :1], axis=-1).max(-1) < 1e-6

    def read():
        got = {}
        for t in np.unique(out.n_frames):
            idx = np.flatnonzero((out.n_frames == t) & out.valid & still)
            if not len(idx):
                continue
            for i, r in zip(idx, read_segments(out.position[idx, :t], out.rotation[idx, :t],
                                               out.focal_length_mm[idx, :t], (36.0, 20.25), 30.0)):
                got[int(i)] = [s["names"] for s in r["segments"]]
        return got

    with_rule = read()
    monkeypatch.setattr(segments, "_split_courses", lambda starts, *args: (starts, set()))
    without = read()
    truth = {b: int(np.sum(seq.shot == b)) for b in with_rule}
    differ = sum(with_rule[b] != without[b] for b in with_rule)
    lost = sum(len(without[b]) == truth[b] for b in truth) - sum(len(with_rule[b]) == truth[b] for b in truth)
    assert len(with_rule) > 150
    assert differ <= 0.05 * len(with_rule) and lost <= 0.02 * len(with_rule), (differ, lost, len(with_rule))


SUBJECTLESS = [(DATADOP / f"text_rgbd_case{c}_transforms_cleaning.json", {}) for c in (1, 2, 3)] + [
    (THIRD / "et" / "traj" / f"{n}.txt", {"fmt": "kitti", "intrinsics": THIRD / "et" / "intrinsics" / f"{n}.npy"})
    for n in ("2011_F_EuMeT2wBo_00014_00001", "2011_MCkKihQrNA4_00014_00000")] + [
    (p, {"fmt": "re10k"}) for p in sorted((THIRD / "realestate10k").glob("*.txt"))[:4]]


@pytest.mark.parametrize("path,opts", SUBJECTLESS, ids=[p.stem[:24] for p, _ in SUBJECTLESS])
def test_a_path_without_a_subject_reads_the_same_at_any_scale_given_its_depth(path, opts):
    """Scene units are arbitrary: a subject-less path scaled by k, read with its scene depth
    scaled by k, reads the same segments (a path is read against what it films)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = import_file(path, **opts)
    depth = traj.extra.get("scene_depth_m", 3.0)

    def read(k):
        scaled = Trajectory(position=traj.position * k, rotation=traj.rotation,
                            focal_length_mm=traj.focal_length_mm, fps=traj.fps, sensor_mm=traj.sensor_mm)
        segs = inspect_trajectory(scaled, scene_depth=depth * k).v2["segments"]
        return [(s["names"], s["first"], s["last"]) for s in segs]

    base = read(1.0)
    for k in (0.01, 0.37, 12.0, 250.0):
        assert read(k) == base, k


def test_cli_inspects_a_datadop_import_against_its_scene_depth(tmp_path):
    """`lenscraft import` of a DataDoP file keeps its scene depth; `lenscraft inspect` reads
    the three beats of its caption with it, `--scene-depth` overrides it, and a depth that is
    no positive number exits 2 naming the option."""
    src = DATADOP / "text_rgbd_case2_transforms_cleaning.json"
    out = tmp_path / "case2.json"
    r = subprocess.run(["lenscraft", "import", str(src), "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["scene_depth_m"] == pytest.approx(0.5)
    r = subprocess.run(["lenscraft", "inspect", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    segs = json.loads(r.stdout)["shot"]["segments"]
    assert len(segs) == 3 and segs[0]["movement"]["type"] == segs[2]["movement"]["type"] == "static"
    # read as metres (3 m away), the move left and forward is too small to be one
    r = subprocess.run(["lenscraft", "inspect", str(out), "--json", "--scene-depth", "3"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert len(json.loads(r.stdout)["shot"]["segments"]) == 2
    text = subprocess.run(["lenscraft", "inspect", str(out)], capture_output=True, text=True)
    assert text.returncode == 0 and "drifts" in text.stdout
    for bad in ("0", "-2", "nan", "inf", "1e308", "1e-300"):
        r = subprocess.run(["lenscraft", "inspect", str(out), "--scene-depth", bad], capture_output=True, text=True)
        assert r.returncode == 2 and "--scene-depth" in r.stderr and "Traceback" not in r.stderr, (bad, r.stderr)
    doc = json.loads(out.read_text())
    for bad in ("far", True, -0.5, 1e308, [0.5]):
        doc["scene_depth_m"] = bad
        (tmp_path / "bad.json").write_text(json.dumps(doc))
        r = subprocess.run(["lenscraft", "inspect", str(tmp_path / "bad.json")], capture_output=True, text=True)
        assert r.returncode == 2 and "scene_depth_m" in r.stderr and "Traceback" not in r.stderr, (bad, r.stderr)
