"""E.T.-style and CCD-style baselines: exact representations, the samplers' schedules, a
tiny smoke training, weights round trip, and the engine interface."""

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from test_evaluate_judge import _scenes

from lenscraft.errors import InputError
from lenscraft.evaluate.features import ShotArrays
from lenscraft.geometry.lens import project
from lenscraft.geometry.rotations import rotate_about_axis


def _offset_shots(seed, b=6, t=5):
    """Look-at cameras turned a little (subject off-centre), no roll."""
    rng = np.random.default_rng(seed)
    shots, caps, _ = _scenes(rng, b, t=t)
    q = rotate_about_axis(shots.rotation, np.array([0.0, 1.0, 0.0]), rng.uniform(-0.3, 0.3, (b, t)))
    q = rotate_about_axis(q, np.array([1.0, 0.0, 0.0]), rng.uniform(-0.2, 0.2, (b, t)))
    return ShotArrays(shots.position, q, shots.focal_length_mm, shots.subject_center, shots.subject_size,
                      shots.subject_yaw, shots.abox_offset, shots.abox_size), caps


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_ccd_five_numbers_rebuild_the_camera(seed):
    from lenscraft.evaluate.baselines.ccd import CCDStyle

    shots, _ = _offset_shots(seed)
    x = CCDStyle.represent(shots)
    pos, rot, focal = CCDStyle.rebuild(x, shots.subject_center, shots.subject_yaw)
    np.testing.assert_allclose(pos, shots.position, atol=1e-9)
    ndc, depth = project(shots.subject_center[:, :, None], pos, rot, focal)
    assert np.all(depth > 0)
    np.testing.assert_allclose(ndc[:, :, 0], x[..., 3:], atol=1e-7)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_et_scene_representation_round_trips(seed):
    from lenscraft.evaluate.baselines.common import from_scene, quat_from_rot6d, scene_frame
    from lenscraft.geometry.rotations import rotation_angle_between

    shots, _ = _offset_shots(seed)
    from lenscraft.evaluate.baselines.et import ETStyle

    x, subj = ETStyle.represent(shots)
    origin, rot = scene_frame(shots.subject_center, shots.subject_yaw)
    np.testing.assert_allclose(from_scene(x[..., :3], origin, rot), shots.position, atol=1e-9)
    q = quat_from_rot6d(x[..., 3:], rot)
    assert np.max(rotation_angle_between(q, shots.rotation)) < 1e-6
    np.testing.assert_allclose(subj[:, 0, [0, 2]], 0, atol=1e-9)  # origin under the subject


def test_edm_noise_levels():
    from lenscraft.evaluate.baselines import build_baseline

    et = build_baseline("et", "tiny")
    s = et.sigmas(10).numpy()
    assert len(s) == 11 and s[-1] == 0
    assert s[0] == pytest.approx(80.0) and s[-2] == pytest.approx(0.002, rel=1e-4)
    assert np.all(np.diff(s) < 0)


def test_ddpm_schedule_and_a_perfect_denoiser():
    from lenscraft.evaluate.baselines import build_baseline

    ccd = build_baseline("ccd", "tiny")
    ab = ccd.alpha_bar.numpy()
    assert ab[0] > 0.99 and ab[-1] < 1e-3 and np.all(np.diff(ab) < 0)

    class Oracle(torch.nn.Module):  # predicts the clean sample exactly: sampling must return it
        def forward(self, x, t, text, drop):
            return torch.full_like(x, 0.25)

    ccd.net = Oracle()
    out = ccd.sample_normalized(torch.zeros(3, 384), 7, seed=0, steps=20)
    np.testing.assert_allclose(out.numpy(), 0.25, atol=1e-5)


@pytest.mark.parametrize("kind", ["et", "ccd"])
def test_tiny_training_generate_and_weights_round_trip(kind, tmp_path, monkeypatch):
    from lenscraft.evaluate.baselines import (
        generate_ccd,
        generate_et,
        load_baseline,
        train_baseline,
    )
    from lenscraft.trajectory import SubjectTrack

    torch.set_num_threads(1)
    shots, caps, _ = _scenes(np.random.default_rng(0), 64, t=12)
    path = tmp_path / f"{kind}.safetensors"
    model, result = train_baseline(kind, shots, caps, preset="tiny", steps=30, batch=32, lr=1e-3, out=path)
    assert result.steps == 30 and np.isfinite(result.final_loss) and result.parameters > 0
    assert np.mean(result.losses[-5:]) < np.mean(result.losses[:5])
    kw = {"steps": 4} if kind == "et" else {"steps": 10}
    pos, rot, focal = model.generate(shots[:4], caps[:4], seed=3, **kw)
    assert pos.shape == (4, 12, 3) and rot.shape == (4, 12, 4) and np.isfinite(pos).all()
    np.testing.assert_allclose(np.linalg.norm(rot, axis=-1), 1.0, atol=1e-9)
    again = load_baseline(kind, path)
    pos2, _, _ = again.generate(shots[:4], caps[:4], seed=3, **kw)
    np.testing.assert_allclose(pos2, pos, atol=1e-5)

    monkeypatch.setenv(f"LENSCRAFT_{kind.upper()}_WEIGHTS", str(path))
    track = SubjectTrack(center=shots.subject_center[0], size=shots.subject_size[0], yaw=shots.subject_yaw[0])
    gen = generate_et if kind == "et" else generate_ccd
    if kind == "et":  # 10 Heun steps of a tiny net: quick enough for the engine path
        traj = gen({"movement": {"type": "dollyIn"}}, track, 12, 30.0, seed=1)
        assert traj.engine == "et" and traj.n_frames == 12 and traj.shot["movement"] == {"type": "dollyIn"}
    with pytest.raises(InputError, match="keyframes"):
        gen(None, track, 12, 30.0, keyframes=[{"frame": 0, "position": [0, 1, 2]}])


def test_missing_weights_message(tmp_path, monkeypatch):
    from lenscraft.evaluate.baselines import generate_ccd
    from lenscraft.trajectory import SubjectTrack

    monkeypatch.setenv("LENSCRAFT_CCD_WEIGHTS", str(tmp_path / "none.safetensors"))
    track = SubjectTrack(center=np.zeros((5, 3)), size=[0.5, 1.7, 0.3], yaw=np.zeros(5))
    with pytest.raises(InputError, match="evaluate baseline train"):
        generate_ccd(None, track, 5, 30.0)


def test_speed_table_counts_every_network_call():
    from lenscraft.evaluate.speed import speed_markdown, speed_table

    torch.set_num_threads(1)
    rows = speed_table(batch=4, frames=8, repeats=1, lenscraft_config="tiny", baseline_config="tiny",
                       ccd_steps=5, flop_batch=2)
    by = {r.engine: r for r in rows}
    assert by["et"].network_calls == 19 and by["ccd"].network_calls == 50 and by["lenscraft"].network_calls == 1
    assert "extrapolated" in by["ccd"].note
    assert all(r.gflops_per_sample > 0 and r.seconds_mean > 0 for r in rows)
    # FLOPs are per sample: counting on another batch size gives the same number
    again = speed_table(batch=4, frames=8, repeats=1, lenscraft_config="tiny", baseline_config="tiny",
                        ccd_steps=5, flop_batch=4, engines=("et",))
    assert again[0].gflops_per_sample == pytest.approx(by["et"].gflops_per_sample, rel=1e-6)
    assert "faster than the ET-style" in speed_markdown(rows, "test machine")
