"""A hand-built trajectory for pictures and tests of the preview and the viewer: a person
walks along +X while the camera arcs round them from their right side to their front,
closing in and zooming from 30 to 50 mm. It is geometry written out by hand (look-at along a path), not
an engine; ``lenscraft.shoot`` makes real shots."""

from __future__ import annotations

import numpy as np

from lenscraft.geometry.rotations import look_at_quat
from lenscraft.subject.classes import subject_class
from lenscraft.trajectory import SubjectTrack, Trajectory


def demo_trajectory(n_frames: int = 48, fps: float = 24.0, *, subject: bool = True) -> Trajectory:
    """The demo shot with ``n_frames`` frames; ``subject=False`` drops the subject (the
    camera path alone, as an imported path would be)."""
    t = np.linspace(0.0, 1.0, n_frames)  # (T,) normalized time
    ease = 0.5 - 0.5 * np.cos(np.pi * t)  # smooth start and stop
    human = subject_class("human")
    size = np.array(human.size)
    center = np.stack([-1.0 + 2.0 * t, np.full_like(t, size[1] / 2), np.zeros_like(t)], -1)
    yaw = np.full_like(t, np.pi / 2)  # heading +X, the way they walk
    head = center + np.array(human.abox_offset)  # yaw only turns x/z; offset is (0, y, 0)
    azimuth = np.deg2rad(20.0 + 70.0 * ease)  # world +Z (their right) round to +X (front)
    dist = 4.5 - 2.0 * ease
    eye = head + np.stack(
        [dist * np.sin(azimuth), 0.15 + 0.35 * ease, dist * np.cos(azimuth)], -1
    )
    rotation = look_at_quat(eye, head)
    focal = 30.0 + 20.0 * ease
    track = None
    if subject:
        track = SubjectTrack(center, size, yaw, "human", np.array(human.abox_offset),
                             np.array(human.abox_size))
    shot = {
        "initial": {"camera_angle": "eye", "shot_size": "fullShot",
                    "subject_view": "right", "subject_framing": "center"},
        "movement": {"type": "arcRight", "speed": "smoothStartStop"},
        "final": {"shot_size": "mediumShot", "subject_view": "front"},
    }
    return Trajectory(eye, rotation, focal, fps, subject=track, shot=shot if subject else None,
                      engine="demo")
