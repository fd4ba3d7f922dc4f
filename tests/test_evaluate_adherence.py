"""Geometric adherence read through the inspector; motion statistics on known paths."""

import numpy as np
import pytest
from test_evaluate_judge import _scenes

from lenscraft.evaluate.adherence import (
    adherence,
    field_adherence,
    keyframe_error,
    motion_statistics,
)
from lenscraft.evaluate.features import ShotArrays
from lenscraft.geometry.rotations import look_at_quat
from lenscraft.language import vocabulary as V


def test_asked_what_the_inspector_reads_scores_one_and_the_rest_zero(rng):
    from lenscraft.evaluate.adherence import read_shots

    shots, _, _ = _scenes(rng, 16, t=10)
    r = read_shots(shots)
    codes = {V.field_key("initial", f): np.asarray(r[f])[:, 0] for f in ("shot_size", "camera_angle")}
    codes["movement.type"] = np.asarray(r["movement_type"])
    got = field_adherence(r, codes)
    assert all(v == 1.0 for v in got.values())
    wrong = {k: np.where(v >= 0, (v + 1) % len(V.field_values(*k.split("."))), 0) for k, v in codes.items()}
    assert all(v == 0.0 for v in field_adherence(r, wrong).values())
    unasked = {k: np.full_like(v, -1) for k, v in codes.items()}
    assert all(np.isnan(v) for v in field_adherence(r, unasked).values())
    out = adherence(shots, codes, reference=shots)
    assert out["mean"] == 1.0 and all(v == pytest.approx(1.0) for v in out["motion_ratio"].values()
                                      if np.isfinite(v))


def _line(b=3, t=20, speed=2.0, fps=30.0):
    pos = np.zeros((b, t, 3))
    pos[..., 0] = speed * np.arange(t) / fps
    pos[..., 1] = 1.0
    pos[..., 2] = 5.0
    centre = np.zeros((b, t, 3)) + [0, 0.5, 0]
    rot = look_at_quat(pos, pos + np.array([0.0, 0.0, -1.0]))
    return ShotArrays(pos, rot, 37.52, centre, [[0.5, 1.0, 0.5]] * b, 0.0, np.zeros((b, 3)),
                      [[0.5, 1.0, 0.5]] * b, fps)


def test_motion_statistics_of_a_constant_velocity_path():
    m = motion_statistics(_line(speed=2.0))
    assert m["speed"] == pytest.approx(2.0)  # subject size is 1 m
    assert m["acceleration"] == pytest.approx(0.0, abs=1e-9)
    assert m["jerk"] == pytest.approx(0.0, abs=1e-6)
    assert m["angular_speed_deg"] == pytest.approx(0.0, abs=1e-6)


def test_keyframe_error():
    shots = _line(b=2)
    kf = [[{"frame": 0, "position": shots.position[0, 0] + [0, 0.5, 0]}],
          [{"frame": 3, "position": shots.position[1, 3].tolist(), "rotation": shots.rotation[1, 3].tolist()}]]
    e = keyframe_error(shots, kf)
    assert e["position"] == pytest.approx(0.25) and e["rotation_deg"] == pytest.approx(0.0, abs=1e-6)
