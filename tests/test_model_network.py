"""The network's token layout: masks hit exactly the intended tokens, keyframes are used,
padding is ignored, losses are finite and go down on a fixed batch."""

import numpy as np
import torch

from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_key, field_values
from lenscraft.model.config import ModelConfig, preset
from lenscraft.model.losses import LossWeights, objective
from lenscraft.model.network import LensCraftNet, decoder_layout, encoder_layout, padding_mask
from lenscraft.model.phrases import PhraseTable


def _net(**kw):
    torch.manual_seed(0)
    return LensCraftNet(preset("tiny", low_fields=("low_a", "low_b"), **kw)).eval()


def _inputs(cfg, b=3, t=8, seed=0):
    g = torch.Generator().manual_seed(seed)
    return (torch.randn(b, t, cfg.camera_dim, generator=g), torch.randn(b, t, 5, generator=g),
            torch.randn(b, 9, generator=g))


def _phrases(low=(("low_a", ("x", "y")), ("low_b", ("p", "q", "r")))):
    g = np.random.default_rng(0)
    fields = [field_key(s, f) for s, f in HIGH_LEVEL_FIELDS] + [n for n, _ in low]
    values = [field_values(s, f) for s, f in HIGH_LEVEL_FIELDS] + [v for _, v in low]
    embs = [g.normal(size=(len(v), 384)) for v in values]
    embs = [e / np.linalg.norm(e, axis=1, keepdims=True) for e in embs]
    return PhraseTable(fields, values, embs)


def test_padding_mask_hits_exactly_the_padded_frame_tokens():
    f, t = 12, 8
    valid = torch.ones(2, t, dtype=torch.bool)
    valid[0, 5] = False
    valid[1, 6:] = False
    lay = encoder_layout(f, t)
    pad = padding_mask(valid, lay)
    assert pad.shape == (2, f + 2 * t + 1)
    assert set(torch.nonzero(pad[0]).flatten().tolist()) == {f + 5, f + t + 1 + 5}
    assert set(torch.nonzero(pad[1]).flatten().tolist()) == {f + 6, f + 7, f + t + 1 + 6, f + t + 1 + 7}
    dlay = decoder_layout(t)
    dpad = padding_mask(valid, dlay)
    assert set(torch.nonzero(dpad[0]).flatten().tolist()) == {5, t + 1 + 5}


def test_padded_frames_do_not_change_the_valid_outputs():
    net = _net()
    cam, sub, vbox = _inputs(net.cfg)
    valid = torch.ones(3, 8, dtype=torch.bool)
    valid[:, 6:] = False
    vis = valid.clone()
    a = net.encode(cam, sub, vbox, vis, valid)
    cam2, sub2 = cam.clone(), sub.clone()
    cam2[:, 6:] += 100.0
    sub2[:, 6:] -= 50.0
    b = net.encode(cam2, sub2, vbox, vis, valid)
    torch.testing.assert_close(a, b)
    cond = torch.randn(3, 10, 384)
    da, db = net.decode(cond, sub, vbox, valid), net.decode(cond, sub2, vbox, valid)
    torch.testing.assert_close(da[:, :6], db[:, :6])


def test_keyframes_change_the_output_and_masked_frames_do_not():
    net = _net()
    cam, sub, vbox = _inputs(net.cfg)
    valid = torch.ones(3, 8, dtype=torch.bool)
    vis = torch.zeros(3, 8, dtype=torch.bool)
    vis[:, [0, 4]] = True  # two keyframes
    base = net.encode(cam, sub, vbox, vis, valid)
    moved_key = cam.clone()
    moved_key[:, 4, :3] += 1.0
    assert (net.encode(moved_key, sub, vbox, vis, valid) - base).abs().max() > 1e-4
    moved_masked = cam.clone()
    moved_masked[:, 2] += 5.0  # not a keyframe: hidden behind the mask token
    torch.testing.assert_close(net.encode(moved_masked, sub, vbox, vis, valid), base)


def test_config_round_trip_and_presets():
    for name in ("paper", "small", "tiny"):
        cfg = preset(name, low_fields=("a",))
        assert ModelConfig.from_dict(cfg.to_dict()) == cfg
    p = preset("paper")
    assert (p.d_model, p.n_enc_layers, p.n_dec_layers, p.n_heads, p.d_mlp) == (512, 4, 4, 8, 2048)


def test_objective_decreases_on_a_fixed_batch():
    torch.manual_seed(0)
    net = LensCraftNet(preset("tiny", low_fields=("low_a", "low_b")))
    cam, sub, vbox = _inputs(net.cfg, b=8)
    codes = torch.tensor([[1, 2, 3, 4, 5, 1, 0, 2, -1, -1, 1, 2]] * 8)
    batch = dict(camera=cam, subject=sub, vbox=vbox, frame_valid=torch.ones(8, 8, dtype=torch.bool),
                 codes=codes)
    pt = _phrases()
    opt = torch.optim.AdamW(net.parameters(), 3e-3)
    losses = []
    for _ in range(60):
        out = objective(net, pt, batch, teacher=0.8, mask_ratio=0.3, noise=0.0,
                        generator=torch.Generator().manual_seed(1))
        opt.zero_grad()
        out["loss"].backward()
        opt.step()
        losses.append(float(out["loss"].detach()))
    assert all(np.isfinite(losses)) and losses[-1] < 0.7 * losses[0]
    assert set(out) == {"init", "rel", "speed", "clip", "cycle", "feat", "screen", "motion", "size", "loss"}


def test_missing_fields_are_left_out_of_clip_loss():
    pt = _phrases()
    codes = torch.tensor([[0] * 10 + [-1, 1]])
    emb, present = pt.targets(codes)
    assert present.tolist() == [[True] * 10 + [False, True]]
    torch.testing.assert_close(emb[0, 10], pt.mean[10])
    w = LossWeights()
    assert (w.rel, w.speed, w.clip, w.cycle) == (8.0, 20.0, 50.0, 5.0)


def test_readout_reads_each_value_phrase_as_that_value_and_open_fields_as_open():
    net = _net()
    pt = _phrases()
    net.set_value_table(pt.embeddings)
    for f in range(net.cfg.n_high):
        e = torch.from_numpy(pt.embeddings[f])[None]  # every value of field f as a batch of one
        cond = torch.zeros(1, net.cfg.n_high, 384)
        for v in range(e.shape[1]):
            cond[0, f] = e[0, v]
            got = net.readout(cond)[0, f]
            torch.testing.assert_close(got, net.value_emb[f, v], atol=1e-4, rtol=1e-4)
    present = torch.zeros(1, net.cfg.n_high, dtype=torch.bool)
    torch.testing.assert_close(net.readout(cond, present)[0], net.open_emb)


def test_value_table_must_match_the_vocabulary():
    net = _net()
    embs = _phrases().embeddings
    bad = [embs[0][:-1]] + embs[1:]
    try:
        net.set_value_table(bad)
    except ValueError as err:
        assert "field 0" in str(err)
    else:
        raise AssertionError("a short value table was accepted")


def test_time_encoding_is_progress_through_the_shot():
    from lenscraft.model.network import time_encoding

    for t in (2, 5, 30, 64):
        enc = time_encoding(torch.ones(2, t, dtype=torch.bool))
        assert enc.shape == (2, t, 17)
        torch.testing.assert_close(enc[0, :, 0], torch.linspace(0, 1, t))
    # padded frames leave the valid frames' progress as it was
    valid = torch.ones(1, 10, dtype=torch.bool)
    valid[0, 6:] = False
    torch.testing.assert_close(time_encoding(valid)[0, :6], time_encoding(torch.ones(1, 6, dtype=torch.bool))[0])


def test_bad_condition_and_train_settings_are_refused():
    import pytest

    from lenscraft.errors import InputError
    from lenscraft.train.config import TrainConfig

    with pytest.raises(InputError, match="condition"):
        preset("tiny", condition="bag")
    with pytest.raises(InputError, match="lr_schedule"):
        TrainConfig(lr_schedule="step")
    with pytest.raises(InputError, match="field_dropout"):
        TrainConfig(field_dropout=1.0)


def test_screen_positions_match_the_world_projection():
    """L_screen's projection, on normalized canonical features, equals geometry.lens.project
    on the world arrays for simulated shots."""
    from lenscraft.geometry.lens import project
    from lenscraft.model.losses import screen_positions, subject_points
    from lenscraft.train.data import make_features, rows_from_simulator

    rows = rows_from_simulator(40, seed=3)
    fs, norm = make_features(rows, preset("tiny"))
    t = norm.tensors()
    pts = subject_points(fs.subject, fs.vbox, t)
    ndc = screen_positions(fs.camera, pts, t, "6d").numpy()
    from lenscraft.geometry.rotations import yaw_matrix

    centre = rows["subject.center"]
    h = rows["subject.size"][:, None, 1:2]
    axis = centre[:, :, None, :] + np.stack([np.zeros_like(h), h, np.zeros_like(h)], -1) * np.array([-0.5, 0, 0.5])[:, None]
    abox = centre + np.einsum("btij,bj->bti", yaw_matrix(rows["subject.yaw"]), rows["subject.abox_offset"])
    world = np.concatenate([axis, abox[:, :, None]], 2)
    ref, depth = project(world, rows["camera.position"], rows["camera.rotation"], rows["camera.focal_length_mm"])
    ok = (depth > 1e-2) & (np.abs(ref) < 3).all(-1)
    assert ok[..., 3].mean() > 0.9  # the ABox (what the shot frames) is nearly always in view
    np.testing.assert_allclose(ndc[ok], ref[ok], atol=1e-3)


def test_size_loss_occupancy_matches_the_inspector_and_reads_a_zoom_as_its_log():
    """L_size's ROI occupancies, on normalized canonical features, are the inspector's
    (occupancy ratio / scale of every shot size) on the world arrays of simulated shots;
    a prediction that only changes the focal length by a factor s costs |log s|."""
    from lenscraft.evaluate.adherence import read_shots
    from lenscraft.inspect.frames import SHOT_SCALE
    from lenscraft.model.losses import roi_corners, roi_occupancy, size_loss
    from lenscraft.train import report as R
    from lenscraft.train.data import make_features, rows_from_simulator

    rows = rows_from_simulator(40, seed=4)
    fs, norm = make_features(rows, preset("tiny"))
    t = norm.tensors()
    occ, whole = roi_occupancy(fs.camera, roi_corners(fs.subject, fs.vbox, t), t, "6d")
    ref = read_shots(R._shots(R._camera(rows), rows))["occupancy_ratio"] / SHOT_SCALE
    occ, whole = occ.numpy(), whole.numpy()
    assert whole[:, 0].mean() > 0.5  # most sizes' ROIs are seen whole at frame 0
    np.testing.assert_allclose(occ[whole], ref[whole], rtol=2e-3)
    cam, valid = fs.camera, fs.frame_valid
    assert float(size_loss(cam, cam, fs.subject, fs.vbox, valid, t, "6d")) < 1e-6
    for s in (0.8, 0.97, 1.05, 1.3):
        zoomed = cam.clone()
        zoomed[..., -1] += np.log(s) / t["camera_std"][-1]
        got = float(size_loss(zoomed, cam, fs.subject, fs.vbox, valid, t, "6d"))
        if s < 1:  # zooming out keeps every ROI the true camera saw whole inside the clamp
            assert abs(got - abs(np.log(s))) < 1e-4 * abs(np.log(s)) + 1e-6, (s, got)
        else:  # the clamp at +-NDC_CLAMP caps the growth of ROIs that leave the frame
            assert 0.9 * np.log(s) < got <= np.log(s) + 1e-6, (s, got)


def test_motion_loss_reads_turns_in_radians_and_drift_in_camera_distances():
    """L_motion of a prediction that adds a known turn (about a random body axis, growing
    over the shot) or a known drift (a fraction of the frame-0 camera-subject distance) to
    simulated shots is that angle / that fraction, averaged over frames 1..T-1."""
    from scipy.spatial.transform import Rotation

    from lenscraft.model.discrepancy import features_to_pose
    from lenscraft.model.losses import motion_loss
    from lenscraft.train.data import make_features, rows_from_simulator

    rows = rows_from_simulator(24, seed=5)
    fs, norm = make_features(rows, preset("tiny"))
    t = norm.tensors()
    cam, sub, valid = fs.camera, fs.subject, fs.frame_valid
    assert float(motion_loss(cam, cam, sub, valid, t, "6d")) < 1e-5
    g = np.random.default_rng(0)
    b, n = cam.shape[:2]
    u = torch.linspace(0, 1, n)
    for _ in range(5):
        theta = g.uniform(0.02, 0.6)
        axis = Rotation.random(random_state=g).apply([0, 0, 1])
        turn = torch.tensor(Rotation.from_rotvec(np.outer(u.numpy() * theta, axis)).as_matrix(), dtype=torch.float32)
        p, m, f = features_to_pose(cam, "6d")
        m2 = m @ turn  # body-frame turn: R_0^T R_t gains exactly `turn`
        pred = torch.cat([p, m2[..., :, 0], m2[..., :, 1], f[..., None]], -1)
        want = float((2 * torch.sin(theta * u[1:] / 2)).mean())
        assert abs(float(motion_loss(pred, cam, sub, valid, t, "6d")) - want) < 1e-3 * max(1, want / 0.01)
        frac = g.uniform(0.01, 0.3)
        pos = p * t["camera_std"][:3] + t["camera_mean"][:3]
        centre0 = sub[:, 0, :3] * t["subject_std"][:3] + t["subject_mean"][:3]
        d0 = torch.linalg.norm(pos[:, 0] - centre0, dim=-1)
        direction = torch.nn.functional.normalize(torch.tensor(g.normal(size=(b, 3)), dtype=torch.float32), dim=-1)
        drift = (frac * d0[:, None, None] * u[None, :, None] * direction[:, None]) / t["camera_std"][:3]
        pred = torch.cat([p + drift, cam[..., 3:]], -1)
        want = float(frac * u[1:].mean())
        assert abs(float(motion_loss(pred, cam, sub, valid, t, "6d")) - want) < 1e-3


def test_motion_gate_starts_as_the_identity_and_closed_holds_frame_zero():
    """A gated net with the plain net's weights generates the same shot (zero-initialized
    gates are 1); with a gate shut, that part of the pose stays at its frame-0 value in every
    frame while the others still move."""
    plain = _net()
    gated = _net(motion_gate=True)
    missing, unexpected = gated.load_state_dict(plain.state_dict(), strict=False)
    assert not unexpected and sorted(missing) == ["gate.bias", "gate.weight"]
    _, sub, vbox = _inputs(plain.cfg, b=4, t=12)
    cond = torch.nn.functional.normalize(torch.randn(4, 10, 384), dim=-1)
    valid = torch.ones(4, 12, dtype=torch.bool)
    with torch.no_grad():
        torch.testing.assert_close(gated.decode(cond, sub, vbox, valid), plain.decode(cond, sub, vbox, valid))
        gated.gate.bias.copy_(torch.tensor([-40.0, 0.0, -40.0]))  # position and focal shut
        out = gated.decode(cond, sub, vbox, valid)
    still = out[..., [0, 1, 2, 9]]
    torch.testing.assert_close(still, still[:, :1].expand_as(still), atol=1e-6, rtol=0)
    assert (out[:, 1:, 3:9] - out[:, :1, 3:9]).abs().max() > 1e-3  # rotation still moves
