"""Representation and discrepancy: exact round trips, scale invariance, the discrepancy's zeros."""

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

from lenscraft.model.discrepancy import discrepancy, euler_xyz_to_matrix, rot6d_to_matrix
from lenscraft.model.representation import (
    Normalization,
    camera_features,
    camera_from_features,
    frame_for,
    subject_features,
)


def _tracks(rng, b=16, t=12, scale=None):
    scale = rng.uniform(0.01, 30.0, b) if scale is None else scale
    size = scale[:, None] * rng.uniform(0.3, 1.0, (b, 3))
    center = rng.normal(0, 50, (b, 1, 3)) + np.cumsum(rng.normal(0, 0.1, (b, t, 3)), 1) * scale[:, None, None]
    center[..., 1] = size[:, None, 1] / 2
    yaw = rng.uniform(-np.pi, np.pi, (b, 1)) + np.cumsum(rng.normal(0, 0.1, (b, t)), 1)
    pos = center + rng.normal(0, 3, (b, t, 3)) * scale[:, None, None]
    rot = Rotation.random(b * t, random_state=int(rng.integers(1 << 30))).as_quat().reshape(b, t, 4)
    focal = rng.uniform(12, 200, (b, t))
    return center, yaw, size, pos, rot, focal


@pytest.mark.parametrize("frame", ["canonical", "world"])
@pytest.mark.parametrize("rotation", ["6d", "euler"])
def test_camera_round_trip_exact(rng, frame, rotation):
    center, yaw, size, pos, rot, focal = _tracks(rng)
    fr = frame_for(frame, center, yaw, size)
    feats = camera_features(fr, pos, rot, focal, rotation)
    assert feats.shape == (16, 12, 3 + (6 if rotation == "6d" else 3) + 1)
    p, q, f = camera_from_features(fr, feats, rotation)
    np.testing.assert_allclose(p, pos, atol=1e-9 * 100)
    np.testing.assert_allclose(f, focal, rtol=1e-12)
    angle = Rotation.from_quat(q.reshape(-1, 4)).inv() * Rotation.from_quat(rot.reshape(-1, 4))
    assert np.max(angle.magnitude()) < 1e-7


def test_canonical_frame_is_scale_and_placement_invariant(rng):
    """An ant and a building filmed the same way give the same features."""
    center, yaw, size, pos, rot, focal = _tracks(rng, b=2, scale=np.array([0.01, 30.0]))
    # make sample 1 a scaled, moved, turned copy of sample 0
    k, shift, turn = 3000.0, np.array([5.0, 0.0, -7.0]), 1.1
    r = Rotation.from_euler("y", turn)
    center[1] = r.apply(center[0] * k) + shift
    pos[1] = r.apply(pos[0] * k) + shift
    size[1] = size[0] * k
    yaw[1] = yaw[0] + turn
    rot[1] = (r * Rotation.from_quat(rot[0])).as_quat()
    focal[1] = focal[0]
    fr = frame_for("canonical", center, yaw, size)
    cam = camera_features(fr, pos, rot, focal, "6d")
    sub, vbox = subject_features(fr, center, yaw, size, size * 0.1, size * 0.5)
    np.testing.assert_allclose(cam[0], cam[1], atol=1e-8)
    np.testing.assert_allclose(sub[0], sub[1], atol=1e-8)
    np.testing.assert_allclose(vbox[0], vbox[1], atol=1e-8)
    # canonical origin: subject's first ground point, facing +Z
    np.testing.assert_allclose(sub[:, 0, [0, 2]], 0.0, atol=1e-9)
    np.testing.assert_allclose(sub[:, 0, 3:], [[0.0, 1.0]] * 2, atol=1e-12)


def test_normalization_round_trip(rng):
    c, s, v = rng.normal(size=(4, 5, 10)), rng.normal(size=(4, 5, 5)), rng.normal(size=(4, 9))
    norm = Normalization.fit(c, s, v)
    back = Normalization.from_dict(norm.to_dict())
    np.testing.assert_allclose(back.camera_std, norm.camera_std)
    assert np.all(norm.camera_mean[3:9] == 0) and np.all(norm.camera_std[3:9] == 1)


def test_torch_rotations_match_scipy(rng):
    r = Rotation.random(50, random_state=1)
    m = torch.from_numpy(r.as_matrix())
    six = torch.cat([m[..., :, 0], m[..., :, 1]], -1)
    torch.testing.assert_close(rot6d_to_matrix(six), m)
    e = torch.from_numpy(r.as_euler("XYZ"))
    torch.testing.assert_close(euler_xyz_to_matrix(e), m)


def test_discrepancy_zero_at_equality_and_grows_with_angle():
    m = torch.eye(3).expand(7, 3, 3)
    p = torch.zeros(7, 3)
    f = torch.zeros(7)
    assert torch.allclose(discrepancy(p, m, f, p, m, f), torch.zeros(7), atol=1e-4)
    angles = torch.linspace(0.0, np.pi, 7, dtype=torch.float64)
    rz = torch.from_numpy(Rotation.from_euler("z", angles.numpy()[:, None]).as_matrix())
    d = discrepancy(p.double(), m.double(), f.double(), p.double(), rz, f.double())
    assert torch.all(d[1:] > d[:-1]) and torch.isfinite(d).all()
    # position part is the Euclidean distance
    q = torch.tensor([[3.0, 4.0, 0.0]]).expand(7, 3)
    assert torch.allclose(discrepancy(p, m, f, q, m, f), torch.full((7,), 5.0), atol=1e-4)
