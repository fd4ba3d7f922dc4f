"""No gimbal swing: a camera on a fixed point looking steeply down at a moving subject
keeps its up vector continuous — it turns about the vertical no faster than the subject's
bearing seen from the camera turns (issue: a bird's-eye row labelled dutchLeft read as
dutchRight because its horizon-levelling swung it round)."""

import numpy as np
import pytest

import lenscraft
from lenscraft.errors import InputError
from lenscraft.geometry.rotations import camera_axes
from lenscraft.inspect import inspect_batch
from lenscraft.language.vocabulary import MOVEMENT_TYPES

FIXED_POINT = ["static", "panLeft", "panRight", "tiltUp", "tiltDown", "zoomIn", "zoomOut",
               "dutchLeft", "dutchRight"]


def _turn_rates(traj):
    _, up, _ = camera_axes(traj.rotation)
    heading = np.unwrap(np.arctan2(up[:, 0], up[:, 2]))  # the up vector's bearing on the ground
    to_subject = traj.subject.center - traj.position
    bearing = np.unwrap(np.arctan2(to_subject[:, 0], to_subject[:, 2]))
    return np.abs(np.diff(heading)), np.abs(np.diff(bearing))


@pytest.mark.parametrize("angle", ["birdsEye", "overhead"])
@pytest.mark.parametrize("motion", ["linear", "circular", "zigzag", "wave"])
def test_fixed_camera_over_a_moving_subject_does_not_swing(angle, motion):
    rng = np.random.default_rng(hash((angle, motion)) % 2**32)
    for name in rng.choice(FIXED_POINT, 4, replace=False):
        for seed in range(2):
            try:
                traj = lenscraft.shoot({"initial": {"camera_angle": angle}, "movement": {"type": name},
                                        "subject": {"class": "human", "motion": motion},
                                        "frames": 30}, seed=seed)
            except InputError:  # e.g. tiltDown from a bird's-eye view: nowhere further down
                continue
            up_rate, bearing_rate = _turn_rates(traj)
            assert up_rate.max() <= bearing_rate.max() + 1e-6, (name, seed)


def _movement(traj) -> str:
    s = traj.subject
    subject = {"center": s.center[None], "size": s.size[None], "yaw": s.yaw[None],
               "abox_offset": s.attention_center[None], "abox_size": s.attention_size[None]}
    out = inspect_batch(traj.position[None], traj.rotation[None], traj.focal_length_mm[None],
                        traj.sensor_mm, traj.fps, subject)
    return MOVEMENT_TYPES[int(out["movement_type"][0])]


@pytest.mark.parametrize("name", ["dutchLeft", "dutchRight"])
def test_a_steep_dutch_over_a_moving_subject_never_reads_the_other_way(name):
    other = {"dutchLeft": "dutchRight", "dutchRight": "dutchLeft"}[name]
    read = []
    for angle in ("birdsEye", "overhead"):
        for motion in ("linear", "zigzag", "circular", "wave"):
            for seed in range(2):
                traj = lenscraft.shoot({"initial": {"camera_angle": angle}, "movement": {"type": name},
                                        "subject": {"class": "human", "motion": motion},
                                        "frames": 30}, seed=seed)
                read.append(_movement(traj))
    assert other not in read
    assert np.mean([r == name for r in read]) >= 0.7, read  # 75% here (50% before the fix)
