"""The learned engine at any length: shots longer than the network's window are generated
at its native length over the same duration and upsampled through C2 splines, with the
keyframes exact at the full length."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lenscraft
from lenscraft.model.pipeline import load_model, upsample


def _speed_and_turn(traj):
    v = np.linalg.norm(np.diff(traj.position, axis=0), axis=1) * traj.fps
    w = (Rotation.from_quat(traj.rotation[1:]).inv() * Rotation.from_quat(traj.rotation[:-1])).magnitude() * traj.fps
    return v, w


@pytest.mark.parametrize("name", ["arcLeft", "dollyIn", "panRight"])
def test_long_shots_are_continuous_in_speed_and_turn_rate(name):
    native = load_model().config.max_frames
    long = lenscraft.shoot({"movement": {"type": name}, "frames": 240, "fps": 24}, engine="model")
    short = lenscraft.shoot({"movement": {"type": name}, "frames": native, "fps": 24 * (native - 1) / 239},
                            engine="model")
    assert long.n_frames == 240 and long.fps == 24 and long.subject.n_frames == 240
    (v_l, w_l), (v_s, w_s) = _speed_and_turn(long), _speed_and_turn(short)
    # speed and turn rate change smoothly: per-frame changes shrink with the frame interval
    # (a linear or slerp upsampling would keep the native frames' full jumps at its knots)
    ratio = (native - 1) / 239
    for long_rate, short_rate in ((v_l, v_s), (w_l, w_s)):
        if short_rate.max() < 0.05:  # this channel barely moves (a pan's position)
            continue
        assert np.abs(np.diff(long_rate)).max() <= 2.0 * ratio * np.abs(np.diff(short_rate)).max()
    # the same path: the long shot passes through the short one's poses
    idx = np.round(np.linspace(0, 239, native)).astype(int)
    assert np.allclose(long.position[idx], short.position, atol=0.02 * np.ptp(short.position, 0).max() + 1e-6)


def test_keyframes_stay_exact_at_any_length():
    kf = [{"frame": 0, "position": [0.0, 1.6, 4.0]}, {"frame": 170, "position": [2.0, 1.5, 3.0],
                                                       "focal_length_mm": 50.0}]
    traj = lenscraft.shoot({"movement": {"type": "arcLeft"}, "frames": 240}, engine="model", keyframes=kf)
    assert np.allclose(traj.position[0], [0.0, 1.6, 4.0]) and np.allclose(traj.position[170], [2.0, 1.5, 3.0])
    assert traj.focal_length_mm[170] == pytest.approx(50.0)


def test_upsample_passes_through_its_knots():
    rng = np.random.default_rng(0)
    pos = np.cumsum(rng.normal(size=(12, 3)), 0)
    rot = Rotation.from_rotvec(np.cumsum(rng.normal(scale=0.1, size=(12, 3)), 0)).as_quat()
    focal = np.exp(np.cumsum(rng.normal(scale=0.05, size=12)) + 3.5)
    p, r, f = upsample(pos, rot, focal, 12 + 11 * 4)  # knots land on frames 0, 5, 10, ...
    assert np.allclose(p[::5], pos) and np.allclose(f[::5], focal)
    assert np.allclose((Rotation.from_quat(r[::5]).inv() * Rotation.from_quat(rot)).magnitude(), 0, atol=1e-9)


@pytest.mark.parametrize("frames", [30, 90])
def test_keyframe_report_passes_through_the_keyframes_at_any_length(frames):
    from lenscraft.train.report import keyframes

    res = keyframes(n=6, frames=frames)
    assert res["frames"] == frames
    assert res["projected_at_keyframes"]["position_rel"] < 1e-6
    assert res["projected_at_keyframes"]["rotation_deg"] < 1e-4
    assert np.isfinite(res["projected_other_frames"]["position_rel"])
