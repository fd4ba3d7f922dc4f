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


#: The beats of ``demo_sequence``: the resolved movement of each and its length in seconds.
SEQUENCE_BEATS = (
    ({"type": ["truckRight", "dollyIn"], "pace": "slow", "amount": "small"}, 1.5, False),
    ({"type": "static"}, 1.0, False),
    ({"type": "craneUp", "amount": {"angle_deg": 30}}, 1.5, True),
)


def demo_sequence(fps: float = 30.0, *, subject: bool = True) -> Trajectory:
    """A hand-built three-beat sequence with a cut, for pictures and tests of segments: the
    camera trucks right while pushing in on a standing person (1.5 s), holds (1 s), then
    cuts to a close-up from behind and cranes up 30° round their head (1.5 s). It carries
    the segment table and a ``shot_resolved`` as a v2 trajectory file does (DESIGN.md §6);
    the geometry is written out by hand (look-at along a path), not an engine's."""
    durations = np.array([b[1] for b in SEQUENCE_BEATS])
    starts = np.concatenate([[0.0], np.cumsum(durations)])  # (S + 1,) seconds
    n_frames = int(round(fps * starts[-1])) + 1
    t = np.arange(n_frames) / fps
    first = np.ceil(starts[:-1] * fps - 1e-9).astype(int)
    seg = np.searchsorted(first, np.arange(n_frames), side="right") - 1  # (T,) segment a frame
    u = np.clip((t - starts[seg]) / durations[seg], 0.0, 1.0)  # progress within the segment
    ease = 0.5 - 0.5 * np.cos(np.pi * u)
    human = subject_class("human")
    size = np.array(human.size)
    center = np.tile([0.0, size[1] / 2, 0.0], (n_frames, 1))
    head = center + np.array(human.abox_offset)
    # beat 1: from front-left at 6 m to 0.5 m right at 4 m; beat 2 holds where beat 1 ends
    a, b = np.array([-1.2, 1.5, 6.0]), np.array([0.5, 1.5, 4.0])
    k1 = np.where(seg == 0, ease, 1.0)[:, None]
    eye = a + (b - a) * k1
    # beat 3 (a cut): 1.6 m behind the head, rising from 5° to 35° of elevation
    elev = np.deg2rad(5.0 + 30.0 * ease)
    behind = head + 1.6 * np.stack([np.zeros_like(elev), np.sin(elev), -np.cos(elev)], -1)
    eye = np.where((seg == 2)[:, None], behind, eye)
    focal = np.where(seg == 2, 50.0, 32.0)
    track = None
    if subject:
        track = SubjectTrack(center, size, np.zeros(n_frames), "human", np.array(human.abox_offset),
                             np.array(human.abox_size))
    table = [{"first": int(a), "last": int(b), "cut": cut}
             for a, b, cut in zip(first, np.r_[first[1:] - 1, n_frames - 1], [b[2] for b in SEQUENCE_BEATS])]
    resolved = {"initial": {"shot_size": "longShot", "camera_angle": "eye", "subject_view": "front"},
                "segments": [{"movement": dict(m), "duration_s": d, "cut": c} for m, d, c in SEQUENCE_BEATS]}
    resolved["segments"][2]["initial"] = {"shot_size": "closeUp", "subject_view": "back"}
    shot = {"initial": {"shot_size": "longShot"},
            "segments": [{"movement": {"type": ["truckRight", "dollyIn"], "pace": "slow",
                                       "amount": "small"}},
                         {"movement": {"type": "static"}, "duration_s": 1.0},
                         {"cut": True, "initial": {"shot_size": "closeUp", "subject_view": "back"},
                          "movement": {"type": "craneUp", "amount": {"angle_deg": 30}}}]}
    return Trajectory(eye, look_at_quat(eye, head), focal, fps, subject=track,
                      shot=shot if subject else None, engine="demo",
                      extra={"segments": table, "shot_resolved": resolved})
