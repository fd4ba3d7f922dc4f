"""Subjects: sampled motions (every class, every motion), user sizes / ABoxes / tracks."""

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.language.vocabulary import SUBJECT_MOTIONS
from lenscraft.subject import (
    CLASS_NAMES,
    SUBJECT_CLASSES,
    SubjectBatch,
    sample_subjects,
    track_from_spec,
)


@pytest.fixture(scope="module")
def batch():
    rng = np.random.default_rng(7)
    n = 700
    cls = np.arange(n) % len(CLASS_NAMES)
    motion = (np.arange(n) // len(CLASS_NAMES)) % len(SUBJECT_MOTIONS)
    return sample_subjects(cls, motion, 30, 30.0, rng)


def test_shapes_and_ground_contact(batch):
    b = len(batch)
    assert batch.center.shape == (b, 30, 3) and batch.yaw.shape == (b, 30)
    assert batch.size.shape == batch.abox_offset.shape == batch.abox_size.shape == (b, 3)
    np.testing.assert_allclose(batch.center[..., 1], np.broadcast_to(batch.size[:, 1:2] / 2, (b, 30)))  # on y = 0
    prior = np.array([SUBJECT_CLASSES[n].size for n in CLASS_NAMES])[batch.class_index]
    ratio = batch.size / prior
    assert np.all((ratio > 0.84) & (ratio < 1.16)) and np.allclose(ratio, ratio[:, :1])


def test_static_subjects_stay_and_moving_ones_move(batch):
    static = batch.motion_index == 0
    assert not batch.moving[static].any()
    assert batch.moving[~static].all()
    np.testing.assert_allclose(batch.yaw[static], np.broadcast_to(batch.yaw[static][:, :1], batch.yaw[static].shape))


def test_heading_follows_velocity(batch):
    moving = batch.motion_index > 0
    vel = np.gradient(batch.center[moving], axis=1)[..., [0, 2]]
    fwd = np.stack([np.sin(batch.yaw[moving]), np.cos(batch.yaw[moving])], -1)
    cos = np.sum(vel * fwd, -1) / np.linalg.norm(vel, axis=-1)
    # zigzag turns abruptly at its corners: allow a few frames there, none going backwards
    assert np.quantile(cos, 0.97) > 0.999 and cos.min() > 0.0


def test_speed_scales_with_size(batch):
    moving = batch.motion_index > 0
    travel = np.linalg.norm(np.diff(batch.center[moving], axis=1), axis=-1).sum(1)  # metres in ~1 s
    per_size = travel / batch.size[moving].max(1)
    assert np.all((per_size > 0.3) & (per_size < 1.5))
    ant = batch.class_index[moving] == CLASS_NAMES.index("ant")
    car = batch.class_index[moving] == CLASS_NAMES.index("car")
    assert travel[ant].max() < 0.02 < 1.0 < travel[car].min()


def test_track_round_trip(batch):
    tracks = [batch.track(i) for i in range(5)]
    again = SubjectBatch.from_tracks(tracks)
    np.testing.assert_allclose(again.center, batch.center[:5])
    np.testing.assert_allclose(again.abox_size, batch.abox_size[:5])
    assert list(again.class_index) == list(batch.class_index[:5])


def test_user_size_and_attention_box():
    tr = track_from_spec({"class": "robot", "size": [1, 2, 1], "motion": "linear", "speed_mps": 2.0,
                          "attention_box": {"center": [0, 0.8, 0], "size": [0.4, 0.4, 0.4]}}, 31, 30.0)
    assert tr.class_name == "robot" and tr.n_frames == 31
    np.testing.assert_allclose(tr.size[0], [1, 2, 1])
    np.testing.assert_allclose(tr.attention_center, [0, 0.8, 0])
    np.testing.assert_allclose(np.linalg.norm(tr.center[-1] - tr.center[0]), 2.0)  # 1 s at 2 m/s
    scaled = track_from_spec({"class": "human", "size": [1.0, 3.5, 0.6]})
    np.testing.assert_allclose(scaled.attention_size, np.array(SUBJECT_CLASSES["human"].abox_size) * 2)


@pytest.mark.parametrize("bad", [{"class": "dragon"}, {"size": [1, -1, 1]}, {"size": [1, float("nan"), 1]},
                                 {"motion": "teleport"}, {"speed_mps": -1.0}])
def test_bad_subjects_are_input_errors(bad):
    with pytest.raises(InputError):
        track_from_spec(bad)


@pytest.mark.parametrize("frames, fps", [(1, 30.0), (30, 0.0), (30, float("nan"))])
def test_bad_frames_or_fps(frames, fps):
    with pytest.raises(InputError):
        sample_subjects(np.array([0]), np.array([0]), frames, fps, np.random.default_rng(0))
