"""The independent judge: invariances of its canonical features, a tiny training run that
learns to tell shots apart, and a weights round trip. (Full training uses the simulator:
`lenscraft evaluate judge train`.)"""

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from lenscraft.errors import InputError
from lenscraft.evaluate.features import N_FEATURES, ShotArrays, canonical_features, resample_frames
from lenscraft.geometry.rotations import look_at_quat, matrix_to_quat, quat_to_matrix, yaw_matrix
from lenscraft.language.captions import caption
from lenscraft.language.schema import Shot


def _scenes(rng, b, t=30, kinds=None):
    """A batch of simple shots: a subject box, a camera on a sphere round it looking at it,
    optionally dollying. ``kinds`` (B,) in 0..3 picks (close|far) x (eye|high)."""
    kinds = rng.integers(0, 4, b) if kinds is None else np.asarray(kinds)
    size = rng.uniform(0.3, 3.0, (b, 1)) * np.array([[0.5, 1.0, 0.4]])
    yaw0 = rng.uniform(-np.pi, np.pi, b)
    centre0 = np.c_[rng.uniform(-20, 20, b), size[:, 1] / 2, rng.uniform(-20, 20, b)]
    centre = np.repeat(centre0[:, None], t, 1)
    yaw = np.repeat(yaw0[:, None], t, 1)
    dist = np.where(kinds % 2 == 0, 1.5, 8.0) * size[:, 1]
    elev = np.where(kinds // 2 == 0, 0.0, np.deg2rad(40))
    az = yaw0 + rng.uniform(-0.3, 0.3, b)
    offset = np.c_[np.cos(elev) * np.sin(az), np.sin(elev), np.cos(elev) * np.cos(az)] * dist[:, None]
    grow = np.linspace(1.0, 0.8, t)[None, :, None]
    position = centre + offset[:, None] * grow
    rotation = look_at_quat(position, centre)
    shots = ShotArrays(position, rotation, np.full((b, t), 37.52), centre, size, yaw,
                       np.zeros((b, 3)), size.copy())
    names = [("closeUp", "eye"), ("longShot", "eye"), ("closeUp", "high"), ("longShot", "high")]
    caps = [caption(Shot(initial={"shot_size": names[k][0], "camera_angle": names[k][1]}), int(k) % 3)
            for k in kinds]
    return shots, caps, kinds


def _transform(shots, shift, turn, scale):
    """The same scene moved, turned about +Y and scaled: features must not change."""
    r = yaw_matrix(np.array(turn))
    def pt(p):
        return scale * np.einsum("ij,...j->...i", r, p) + shift
    rot = matrix_to_quat(np.einsum("ij,...jk->...ik", r, quat_to_matrix(shots.rotation)))
    return ShotArrays(pt(shots.position), rot, shots.focal_length_mm, pt(shots.subject_center),
                      scale * shots.subject_size, shots.subject_yaw + turn, scale * shots.abox_offset,
                      scale * shots.abox_size)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), turn=st.floats(-3.0, 3.0), scale=st.floats(0.01, 30.0),
       sx=st.floats(-50, 50), sz=st.floats(-50, 50))
def test_features_invariant_to_placement_heading_and_size(seed, turn, scale, sx, sz):
    shots, _, _ = _scenes(np.random.default_rng(seed), 4, t=8)
    a = canonical_features(shots)
    b = canonical_features(_transform(shots, np.array([sx, 0.0, sz]), turn, scale))
    assert a.shape == (4, 8, N_FEATURES)
    np.testing.assert_allclose(a, b, atol=2e-4)


def test_features_tell_close_from_far_and_eye_from_high(rng):
    shots, _, kinds = _scenes(rng, 64, t=4)
    f = canonical_features(shots)
    log_dist, height = f[:, 0, 3], f[:, 0, 1]
    assert log_dist[kinds % 2 == 0].max() < log_dist[kinds % 2 == 1].min()
    assert np.all(np.abs(height[kinds // 2 == 0]) < 1e-6) and np.all(height[kinds // 2 == 1] > 0)
    assert np.allclose(f[:, :, 14:16], 0, atol=1e-6)  # the subject is framed in the centre
    assert np.all(f[:, :, 18] == 1)  # and in front of the camera


def test_shot_arrays_errors():
    with pytest.raises(InputError, match="position"):
        ShotArrays(np.zeros((2, 3)), None, None, None, None, None, None, None)
    with pytest.raises(InputError, match="subject_size"):
        ShotArrays(np.zeros((1, 3, 3)), np.tile([0, 0, 0, 1.0], (1, 3, 1)), 35.0, np.ones((1, 3, 3)),
                   np.array([[1.0, 0.0, 1.0]]), 0.0, np.zeros(3), np.ones(3))


def test_resample_frames_keeps_ends_and_linear_ramps():
    x = np.linspace(0, 1, 10)[None, :, None] * np.ones((2, 1, 3))
    y = resample_frames(x, 30)
    assert y.shape == (2, 30, 3)
    np.testing.assert_allclose(y[:, :, 0], np.linspace(0, 1, 30)[None].repeat(2, 0), atol=1e-12)


def test_tiny_judge_learns_and_round_trips(tmp_path):
    from lenscraft.evaluate.judge import Judge, JudgeConfig, JudgeData, fit_judge, judge_retrieval

    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    shots, caps, kinds = _scenes(rng, 256, t=30)
    data = JudgeData(canonical_features(shots), caps, [str(k) for k in kinds])
    cfg = JudgeConfig(width=32, layers=1, heads=2, mlp=64, embed_dim=32, dropout=0.0)
    judge, loss = fit_judge(data, cfg, steps=60, batch=64, lr=3e-3, seed=0)
    assert np.isfinite(loss)
    test_shots, test_caps, test_kinds = _scenes(np.random.default_rng(1), 64, t=30)
    z_traj = judge.embed_shots(test_shots)
    z_text = judge.embed_texts(test_caps)
    assert z_traj.shape == (64, 32) and np.allclose(np.linalg.norm(z_traj, axis=1), 1, atol=1e-5)
    # each trajectory is closer to a caption of its own kind than to the others' on average
    s = z_traj @ z_text.T
    same = test_kinds[:, None] == test_kinds[None, :]
    assert s[same].mean() > s[~same].mean() + 0.2
    out = judge_retrieval(judge, JudgeData(canonical_features(test_shots), test_caps,
                                           [str(k) for k in test_kinds]), pool=4, n_pools=10)
    assert out["all4"]["m2t_R@1"] > 0.5
    path = judge.save(tmp_path / "j.safetensors")
    again = Judge.load(path)
    assert again.cfg == cfg
    np.testing.assert_allclose(again.embed_shots(test_shots), z_traj, atol=1e-6)


def test_missing_weights_is_an_input_error(tmp_path):
    from lenscraft.evaluate.judge import load_judge

    with pytest.raises(InputError, match="judge train"):
        load_judge(tmp_path / "none.safetensors")


def test_judge_pairs_film_unstated_fields_with_any_value():
    """The judge learns the data's convention: a shot size the caption leaves out was
    filmed with any size (the dataset sampler's rule), not always the compiler's default."""
    from lenscraft.evaluate.adherence import read_shots
    from lenscraft.evaluate.judge import simulate_pairs
    from lenscraft.language import vocabulary as V

    pairs = simulate_pairs(600, 11, batch=300)
    open_ = pairs.codes["initial.shot_size"] < 0
    assert open_.sum() >= 30
    sizes = np.asarray(read_shots(pairs.shots[np.flatnonzero(open_)])["shot_size"])[:, 0]
    share = np.bincount(sizes[sizes >= 0], minlength=len(V.SHOT_SIZES)) / max(1, (sizes >= 0).sum())
    assert share.max() < 0.5 and (share > 0).sum() >= 5
