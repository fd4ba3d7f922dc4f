import numpy as np
import pytest

from lenscraft.geometry.easing import EASING_FUNCTIONS, ease
from lenscraft.geometry.lens import box_corners, occupancy, project, vertical_fov_rad
from lenscraft.geometry.rotations import (
    camera_axes,
    look_at_quat,
    matrix_to_quat,
    quat_to_matrix,
    rotate_about_axis,
    yaw_pitch_roll,
)
from lenscraft.language.vocabulary import EASINGS


@pytest.mark.parametrize("shape", [(), (5,), (3, 4)])
def test_look_at_points_the_camera_minus_z_at_the_target(shape, rng):
    eye = rng.normal(size=shape + (3,)) * 5
    target = rng.normal(size=shape + (3,))
    q = look_at_quat(eye, target)
    assert q.shape == shape + (4,)
    right, up, fwd = camera_axes(q)
    want = (target - eye) / np.linalg.norm(target - eye, axis=-1, keepdims=True)
    np.testing.assert_allclose(fwd, want, atol=1e-9)
    np.testing.assert_allclose(right[..., 1], 0, atol=1e-9)  # no roll
    assert np.all(up[..., 1] >= -1e-9)


def test_look_at_straight_down_is_finite():
    q = look_at_quat(np.array([0, 10.0, 0]), np.zeros(3))
    assert np.all(np.isfinite(q))
    _, _, fwd = camera_axes(q)
    np.testing.assert_allclose(fwd, [0, -1, 0], atol=1e-9)


def test_quat_matrix_round_trip(rng):
    q = rng.normal(size=(100, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    q2 = matrix_to_quat(quat_to_matrix(q))
    np.testing.assert_allclose(np.abs(np.sum(q * q2, -1)), 1, atol=1e-9)


def test_yaw_sign_positive_is_left_and_roll_positive_is_dutch_left():
    q0 = look_at_quat(np.zeros(3), np.array([0, 0, -1.0]))
    q_left = rotate_about_axis(q0, [0, 1, 0], 0.3)  # pan left = positive yaw about +Y
    yaw, pitch, roll = yaw_pitch_roll(q_left)
    assert yaw == pytest.approx(0.3) and abs(pitch) < 1e-9
    _, _, fwd = camera_axes(q_left)
    assert fwd[0] < 0  # looking toward -X: the camera's left when facing -Z
    q_roll = rotate_about_axis(q0, [0, 0, 1], 0.2)
    right, up, _ = camera_axes(q_roll)
    assert up[0] < 0  # up leans to the camera's left (-X)
    assert yaw_pitch_roll(q_roll)[2] == pytest.approx(0.2)


def test_projection_of_a_box_filling_the_frame_height():
    f = 37.52
    fov = vertical_fov_rad(f)
    h = 2.0
    dist = (h / 2) / np.tan(fov / 2)
    corners = box_corners(np.zeros(3), np.array([0.01, h, 0.0]), 0.0)
    ndc, depth = project(corners, np.array([0, 0, dist]), look_at_quat(np.array([0, 0, dist]), np.zeros(3)), f)
    assert np.all(depth > 0)
    assert occupancy(ndc) == pytest.approx(1.0, rel=1e-9)
    assert ndc[:, 1].max() == pytest.approx(1.0)


@pytest.mark.parametrize("name", EASINGS)
def test_easings_start_at_0_end_at_1(name):
    t = np.linspace(0, 1, 101)
    p = ease(name, t)
    assert p[0] == 0 and p[-1] == 1 and np.all(np.isfinite(p))
    assert name in EASING_FUNCTIONS


@pytest.mark.parametrize("name", [e for e in EASINGS if not any(k in e for k in ("Back", "Elastic", "Bounce", "anticip"))])
def test_plain_easings_are_monotonic(name):
    p = ease(name, np.linspace(0, 1, 201))
    assert np.all(np.diff(p) >= -1e-12)


def test_push_out_radial_leaves_the_box_and_never_goes_down():
    """Points inside a box come out on its surface (or beyond), never lower than they were
    below the centre (the ground is there), and points outside stay put."""
    from lenscraft.geometry.transforms import inside_box, push_out_radial

    rng = np.random.default_rng(5)
    centre = np.array([0.3, 0.9, -0.2])
    half = np.array([0.28, 0.94, 0.17])
    cs = (np.array(np.cos(0.4)), np.array(np.sin(0.4)))
    pts = centre + rng.uniform(-1.2, 1.2, size=(5000, 3)) * half
    out = push_out_radial(pts, centre, half * 1.0001, cs)  # the simulator's margin over float error
    was_in = inside_box(pts, centre, half * 1.0001, cs)
    assert not inside_box(out, centre, half, cs).any()
    assert np.allclose(out[~was_in], pts[~was_in])
    below = was_in & (pts[:, 1] < centre[1])
    assert np.all(out[below, 1] >= pts[below, 1] - 1e-12)
