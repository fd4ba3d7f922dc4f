"""The storyboard PNG: written whole, the right size, not blank, with or without a
subject, never a partial file."""

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from lenscraft.errors import InputError
from lenscraft.geometry.lens import project
from lenscraft.geometry.rotations import look_at_quat
from lenscraft.preview import geometry as G
from lenscraft.preview import render_storyboard, sample_frames
from lenscraft.preview.demo import demo_trajectory
from lenscraft.trajectory import SubjectTrack, Trajectory


def _pixels(path):
    img = Image.open(path)
    assert img.format == "PNG"
    return img.size, np.asarray(img.convert("RGB"), float)


@pytest.mark.parametrize("subject", [True, False])
def test_storyboard_written_sized_and_not_blank(tmp_path, subject):
    out = render_storyboard(demo_trajectory(subject=subject), tmp_path / "preview.png")
    assert out == tmp_path / "preview.png"
    size, px = _pixels(out)
    assert size == (1600, 900)
    assert px.std() > 20  # drawn on, not a flat page
    assert _n_colors(px) > 200  # many colours: views, ramp
    assert [p.name for p in tmp_path.iterdir()] == ["preview.png"]  # no temp left


def test_subject_drawn_in_the_views(tmp_path):
    """The subject's colour appears only when there is a subject."""
    with_s = _pixels(render_storyboard(demo_trajectory(), tmp_path / "a.png"))[1]
    without = _pixels(render_storyboard(demo_trajectory(subject=False), tmp_path / "b.png"))[1]
    vbox = np.array([0x1D, 0x6F, 0xA3], float)

    def near_vbox(px):
        return int((np.abs(px - vbox).sum(-1) < 30).sum())

    assert near_vbox(with_s) > 2000
    assert near_vbox(without) < near_vbox(with_s) / 10


@pytest.mark.parametrize("n_views", [1, 2, 4, 5, 6, 8])
def test_view_counts(tmp_path, n_views):
    size, px = _pixels(render_storyboard(demo_trajectory(12), tmp_path / "p.png",
                                         n_views=n_views))
    assert size == (1600, 900) and px.std() > 20


def test_short_and_still_trajectories(tmp_path):
    """Two frames, more views than frames; a camera that never moves; one frame."""
    traj = demo_trajectory(2)
    render_storyboard(traj, tmp_path / "two.png", n_views=6)
    still = Trajectory(np.tile([0.0, 1.6, 5.0], (10, 1)),
                       np.tile(look_at_quat([0, 1.6, 5.0], [0, 1.0, 0]), (10, 1)), 35.0)
    render_storyboard(still, tmp_path / "still.png")
    with pytest.raises(InputError, match="at least 2"):  # one frame is not a trajectory
        Trajectory([[0, 1, 3]], [[0, 0, 0, 1]], [50.0])
    for name in ("two", "still"):
        assert _pixels(tmp_path / f"{name}.png")[1].std() > 10


def test_extreme_scales_and_views(tmp_path):
    """An ant filmed from 2 cm, a bird's-eye view, a subject behind the camera."""
    t = 6
    ant = SubjectTrack(np.tile([0, 0.0015, 0], (t, 1)), [0.004, 0.003, 0.01], 0.0, "ant")
    eye = np.tile([0.0, 0.003, 0.02], (t, 1))
    render_storyboard(Trajectory(eye, look_at_quat(eye, ant.center), 50.0, subject=ant),
                      tmp_path / "ant.png")
    top = np.tile([0.0, 20.0, 0.001], (t, 1))
    human = SubjectTrack(np.tile([0, 0.875, 0], (t, 1)), [0.5, 1.75, 0.3], 0.0)
    render_storyboard(Trajectory(top, look_at_quat(top, human.center), 35.0, subject=human),
                      tmp_path / "top.png")
    away = np.tile([0.0, 1.6, 3.0], (t, 1))
    render_storyboard(Trajectory(away, look_at_quat(away, [0, 1.6, 10]), 35.0, subject=human),
                      tmp_path / "away.png")
    for name in ("ant", "top", "away"):
        assert _pixels(tmp_path / f"{name}.png")[1].std() > 10


def test_bad_path_leaves_no_file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(InputError):
        render_storyboard(demo_trajectory(6), blocker / "preview.png")
    assert [p.name for p in tmp_path.iterdir()] == ["file"]
    # unwritable for any user, root included: /proc takes no new files, a name of 300 bytes
    # is too long for every file system
    for target in (Path("/proc/lenscraft-test/preview.png"), tmp_path / ("x" * 300 + ".png")):
        with pytest.raises(InputError):
            render_storyboard(demo_trajectory(6), target)
    assert [p.name for p in tmp_path.iterdir()] == ["file"]


def _obey_file_modes() -> None:
    """Drop CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH from this process's effective
    capabilities (Linux ``capset``), so that even root obeys a folder's mode bits."""
    import ctypes

    class Header(ctypes.Structure):
        _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]

    class Data(ctypes.Structure):
        _fields_ = [("effective", ctypes.c_uint32), ("permitted", ctypes.c_uint32),
                    ("inheritable", ctypes.c_uint32)]

    libc = ctypes.CDLL(None, use_errno=True)
    header, data = Header(0x20080522, 0), (Data * 2)()  # _LINUX_CAPABILITY_VERSION_3
    if libc.capget(ctypes.byref(header), data) != 0:
        raise OSError(ctypes.get_errno(), "capget")
    data[0].effective &= ~((1 << 1) | (1 << 2))
    if libc.capset(ctypes.byref(header), data) != 0:
        raise OSError(ctypes.get_errno(), "capset")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="capset is Linux's")
def test_read_only_folder_leaves_no_file(tmp_path):
    """A folder the user cannot write: ``InputError`` and nothing left in it. The call runs
    in a child process that obeys mode bits even as root (who otherwise writes anywhere)."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        pid = os.fork()
        if pid == 0:  # child: no override of file modes, then try to write
            code = 4
            try:
                _obey_file_modes()
                render_storyboard(demo_trajectory(6), ro / "preview.png")
                code = 0
            except InputError:
                code = 3
            except BaseException:
                code = 5
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 3, "no InputError for a read-only folder"
        assert list(ro.iterdir()) == [], "a file was left in the read-only folder"
    finally:
        ro.chmod(0o755)


def test_bad_arguments(tmp_path):
    with pytest.raises(InputError, match="n_views"):
        render_storyboard(demo_trajectory(6), tmp_path / "p.png", n_views=0)
    with pytest.raises(InputError, match="Trajectory"):
        render_storyboard({"camera": []}, tmp_path / "p.png")
    assert not (tmp_path / "p.png").exists()


def test_sample_frames_even_and_distinct():
    for n in range(1, 40):
        for v in range(1, 9):
            f = sample_frames(n, v)
            assert f[0] == 0 and len(f) == min(n, v)
            assert v == 1 or f[-1] == n - 1
            assert np.all(np.diff(f) > 0)


def test_near_clipping_keeps_the_part_in_front(rng):
    """A clipped segment's endpoints lie on the original line, in front of the camera,
    and a segment wholly in front is unchanged."""
    pos, rot = np.zeros(3), np.array([0.0, 0, 0, 1])  # looking down -Z
    segs = rng.uniform(-5, 5, (300, 2, 3))
    ndc = G.clip_segments(segs, pos, rot, 35.0, (36, 20.25), near=0.1)
    _, d = project(segs.reshape(-1, 3), pos, rot, 35.0)
    d = d.reshape(-1, 2)
    kept = segs[np.any(d >= 0.1, 1)]
    assert len(ndc) == len(kept)
    front = np.all(d[np.any(d >= 0.1, 1)] >= 0.1, 1)
    full, _ = project(kept[front].reshape(-1, 3), pos, rot, 35.0)
    np.testing.assert_allclose(ndc[front], full.reshape(-1, 2, 2), atol=1e-9)
    # the clipped end of a crossing segment sits exactly at depth = near
    a, b = np.array([0, 0, -1.0]), np.array([0, 0.5, 2.0])
    _, dep = project(np.array([a, b]), pos, rot, 35.0)
    out = G.clip_segments(np.array([[a, b]]), pos, rot, 35.0, (36, 20.25), near=0.1)
    t = (0.1 - dep[0]) / (dep[1] - dep[0])
    expect, _ = project((a + t * (b - a))[None], pos, rot, 35.0)
    np.testing.assert_allclose(out[0, 1], expect[0], atol=1e-9)


@pytest.mark.parametrize("shot", [["not", "a", "dict"], {"initial": {"shot_size": "bogus"}},
                                  {"movement": "dollyIn"}, {}])
def test_odd_shots_still_draw(tmp_path, shot):
    """Imported files may carry a shot that is not an SCD: the storyboard still draws."""
    traj = demo_trajectory(6)
    traj.shot = shot
    assert _pixels(render_storyboard(traj, tmp_path / "p.png"))[1].std() > 20


def test_caption_and_facts():
    from lenscraft.preview.describe import facts_line, shot_caption, shot_line

    traj = demo_trajectory(6)
    assert shot_caption(traj.shot).startswith("The shot opens in a full shot, at eye level")
    assert shot_line(traj.shot) == ("initial: eye, fullShot, right, center | arcRight, "
                                    "smoothStartStop | final: mediumShot, front")
    assert "6 frames @ 24 fps" in facts_line(traj) and "human 50 cm x 1.75 m x 30 cm" in facts_line(traj)
    assert "no subject" in facts_line(demo_trajectory(6, subject=False))


def _n_colors(px):
    """Number of distinct RGB colours of an image (H, W, 3)."""
    rgb = px.astype(np.int64).reshape(-1, 3)
    return len(np.unique(rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2]))


# --- segments (DESIGN.md §6) ----------------------------------------------------------------


def _table(rng, n_frames, n_segments):
    firsts = np.r_[0, np.sort(rng.choice(np.arange(1, n_frames), n_segments - 1, replace=False))]
    return [{"first": int(a), "last": int(b), "cut": bool(k and rng.random() < 0.4)}
            for k, (a, b) in enumerate(zip(firsts, np.r_[firsts[1:] - 1, n_frames - 1]))]


def test_storyboard_frames_show_every_segment(rng):
    """Over many tables: every segment shows at least one view (its first frame) up to 8
    segments; more show 8, the first and last among them; n_views is the count asked for
    when it is larger; frames distinct, sorted, in range; one segment = evenly spaced."""
    from lenscraft.preview.segments import MAX_VIEWS, segment_of_frame, storyboard_frames

    for _ in range(600):
        n = int(rng.integers(2, 400))
        s = int(rng.integers(1, min(14, n) + 1))
        v = int(rng.integers(1, 9))
        rows = _table(rng, n, s)
        f = storyboard_frames(rows, n, v)
        assert np.all(np.diff(f) > 0) and f[0] >= 0 and f[-1] < n and len(f) <= MAX_VIEWS
        if s == 1:
            np.testing.assert_array_equal(f, sample_frames(n, v))
            continue
        shown = set(segment_of_frame(rows, f).tolist())
        if s <= MAX_VIEWS:
            assert shown == set(range(s)) and {r["first"] for r in rows} <= set(f.tolist())
            assert len(f) >= min(v, n) or len(f) == s
        else:
            assert len(shown) == MAX_VIEWS and {0, s - 1} <= shown


def _texts(traj):
    from matplotlib.text import Text

    from lenscraft.preview.segments import segment_rows, storyboard_frames
    from lenscraft.preview.storyboard import _figure

    rows = segment_rows(traj)
    fig = _figure(traj, storyboard_frames(rows, traj.n_frames, 5), 50, rows)
    return [t.get_text() for t in fig.findobj(Text)]


def test_views_are_labelled_with_their_segment():
    from lenscraft.preview.demo import demo_sequence

    texts = _texts(demo_sequence())
    assert "1/3  truckRight + dollyIn (slow, small)" in texts
    assert "2/3  static" in texts
    assert "cut → 3/3  craneUp (30°)" in texts and "3/3  craneUp (30°)" in texts
    assert "→ 2" in texts and "cut → 3" in texts  # the boundaries on the plan
    assert not [t for t in _texts(demo_trajectory(12)) if "/1 " in t or "→" in t]


def test_cuts_are_drawn_in_their_colour(tmp_path):
    """The cut's red is on the plan, the time scale and the view label when the sequence
    cuts, and (nearly) absent when the same path is continuous."""
    from lenscraft.preview.demo import demo_sequence
    from lenscraft.preview.storyboard import COLORS

    red = np.array([int(COLORS["cut"][k:k + 2], 16) for k in (1, 3, 5)], float)
    cut = demo_sequence()
    smooth = demo_sequence()
    smooth.extra["segments"] = [dict(s, cut=False) for s in smooth.extra["segments"]]

    def reds(traj, name):
        px = _pixels(render_storyboard(traj, tmp_path / name))[1]
        return int((np.abs(px - red).sum(-1) < 24).sum())

    assert reds(cut, "cut.png") > 300
    assert reds(smooth, "smooth.png") < reds(cut, "cut.png") / 10


def test_v2_shot_line():
    from lenscraft.preview.demo import demo_sequence
    from lenscraft.preview.describe import shot_line

    assert shot_line(demo_sequence().shot) == (
        "initial: longShot | truckRight + dollyIn (slow, small) ; static, 1 s ; "
        "cut → craneUp (30°), initial: closeUp, back")


def test_storyboard_frames_skip_copies_of_a_hold(rng):
    """Measured by how much the picture changes (segments.view_change): over many tables
    with random holds, every segment still shows, a hold shows once (its one picture), and
    a moving segment gets the views the holds leave over."""
    from lenscraft.preview.segments import MAX_VIEWS, segment_of_frame, storyboard_frames

    for _ in range(600):
        n = int(rng.integers(3, 400))
        s = int(rng.integers(2, min(MAX_VIEWS, n) + 1))
        rows = _table(rng, n, s)
        still = rng.random(s) < 0.5
        step = rng.uniform(0.5, 1.5, n - 1) * ~still[segment_of_frame(rows, np.arange(1, n))]
        step[[r["first"] - 1 for r in rows if r["cut"]]] = 0.0
        change = np.r_[0.0, np.cumsum(step)]
        f = storyboard_frames(rows, n, int(rng.integers(1, 9)), change)
        seg = segment_of_frame(rows, f)
        assert set(seg.tolist()) == set(range(s)) and np.all(np.diff(f) > 0)
        for k in np.flatnonzero(still):
            inside = f[seg == k]
            assert len(np.unique(change[inside])) == 1  # every view of a hold the same picture ...
            assert len(inside) == 1 or change[-1] == 0  # ... so it is shown once


def test_resolved_shot_of_v1_and_v2_trajectories():
    """The storyboard's title describes what was filmed: a v2 shot's shot_resolved (with
    its segments), a v1 shot's fuller instruction."""
    import lenscraft
    from lenscraft.preview.describe import resolved_shot

    v2 = lenscraft.shoot({"movement": {"type": ["truckRight", "dollyIn"], "pace": "slow"}})
    got = resolved_shot(v2)
    assert got == v2.extra["shot_resolved"] and got["segments"][0]["movement"]["pace"] == "slow"
    v1 = lenscraft.shoot({"initial": {"shot_size": "longShot"}, "movement": {"type": "arcLeft"}, "frames": 30})
    got = resolved_shot(v1)
    assert got["movement"]["speed"] == "smoothStartStop" and "subject_view" in got["final"]
