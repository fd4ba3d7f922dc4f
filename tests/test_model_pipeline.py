"""Generation (engine "model"): world-metre output, keyframes met, sources read, and bad
input refused before compute. Uses a tiny model trained here for a few steps."""

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation
from test_train import random_phrases

from lenscraft.errors import InputError
from lenscraft.language.schema import parse_shot
from lenscraft.model.config import preset
from lenscraft.model.pipeline import generate
from lenscraft.train.config import TrainConfig
from lenscraft.train.data import synthetic_rows
from lenscraft.train.fit import fit
from lenscraft.trajectory import SubjectTrack, Trajectory


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    torch.set_num_threads(1)
    out = tmp_path_factory.mktemp("pipe")
    return fit(synthetic_rows(64, 10, 0), synthetic_rows(16, 10, 1), preset("tiny"),
               TrainConfig(max_steps=3, batch_size=16, val_every=3), random_phrases(), out,
               accelerator="cpu", progress=False).weights


def _subject(t=10, scale=1.0):
    c = np.zeros((t, 3))
    c[:, 0] = np.linspace(0, 2, t) * scale
    c[:, 1] = 0.875 * scale
    return SubjectTrack(c, np.array([0.5, 1.75, 0.3]) * scale, np.full(t, 0.3), "human")


SHOT = parse_shot({"initial": {"shot_size": "closeUp", "camera_angle": "low"}, "movement": {"type": "dollyIn"}})


def test_prompt_only_gives_a_world_trajectory(weights):
    tr = generate(SHOT, _subject(), 10, 30.0, weights=weights)
    assert isinstance(tr, Trajectory) and tr.engine == "model" and tr.n_frames == 10
    assert tr.shot["movement"]["type"] == "dollyIn"
    assert np.all(np.isfinite(tr.position)) and np.all(tr.focal_length_mm > 0)
    # scale: the same shot of a 100x bigger subject is 100x further away (canonical frame)
    big = generate(SHOT, _subject(scale=100.0), 10, 30.0, weights=weights)
    d_small = np.linalg.norm(tr.position - tr.subject.center, axis=1)
    d_big = np.linalg.norm(big.position - big.subject.center, axis=1)
    np.testing.assert_allclose(d_big, 100 * d_small, rtol=1e-3)


def test_keyframes_are_met_and_change_the_output(weights):
    rng = np.random.default_rng(0)
    base = generate(SHOT, _subject(), 10, 30.0, weights=weights)
    for trial in range(5):
        frames = sorted(rng.choice(10, size=rng.integers(1, 5), replace=False).tolist())
        kfs = [{"frame": f, "position": (base.position[f] + rng.normal(0, 0.5, 3)).tolist(),
                "rotation": Rotation.random(random_state=trial).as_quat().tolist(),
                "focal_length_mm": 50.0} for f in frames]
        tr = generate(SHOT, _subject(), 10, 30.0, keyframes=kfs, weights=weights)
        for k in kfs:
            np.testing.assert_allclose(tr.position[k["frame"]], k["position"], atol=1e-6)
            assert Rotation.from_quat(tr.rotation[k["frame"]]).inv() * Rotation.from_quat(k["rotation"])
            ang = (Rotation.from_quat(tr.rotation[k["frame"]]).inv() * Rotation.from_quat(k["rotation"])).magnitude()
            assert ang < 1e-6
            assert abs(tr.focal_length_mm[k["frame"]] - 50.0) < 1e-6
        assert not np.allclose(tr.position, base.position)
    # a position-only keyframe leaves rotation to the network
    tr = generate(SHOT, _subject(), 10, 30.0, keyframes=[{"frame": 9, "position": [1.0, 1.0, 4.0]}], weights=weights)
    np.testing.assert_allclose(tr.position[9], [1.0, 1.0, 4.0], atol=1e-6)


def test_source_with_and_without_prompt(weights):
    src = generate(SHOT, _subject(), 10, 30.0, weights=weights)
    a = generate(None, _subject(), 10, 30.0, source=src, weights=weights)
    b = generate(SHOT, _subject(), 10, 30.0, source=src.resample(n_frames=7), weights=weights)
    assert a.n_frames == b.n_frames == 10 and a.shot is None


@pytest.mark.parametrize("bad, match", [
    (dict(keyframes=[{"frame": 10, "position": [0, 0, 0]}]), "out of range"),
    (dict(keyframes=[{"frame": -1, "position": [0, 0, 0]}]), "out of range"),
    (dict(keyframes=[{"frame": 2, "position": [0, float("nan"), 0]}]), "NaN"),
    (dict(keyframes=[{"frame": 2, "rotation": [0, 0, 0, 0]}]), "zero quaternion"),
    (dict(keyframes=[{"frame": 2}]), "gives no"),
    (dict(keyframes=[{"frame": 2, "pos": [0, 0, 0]}]), "unknown keys"),
    (dict(keyframes=[{"frame": 2, "focal_length_mm": -5}]), "positive"),
    (dict(keyframes=[{"frame": 2, "position": [0, 0, 0]}, {"frame": 2, "position": [1, 0, 0]}]), "twice"),
])
def test_bad_keyframes_are_refused(weights, bad, match):
    with pytest.raises(InputError, match=match):
        generate(SHOT, _subject(), 10, 30.0, weights=weights, **bad)


def test_bad_subject_source_and_sizes_are_refused(weights):
    s = _subject()
    s.center[3, 1] = np.nan
    with pytest.raises(InputError, match="subject.center"):
        generate(SHOT, s, 10, 30.0, weights=weights)
    with pytest.raises(InputError, match="frames"):
        generate(SHOT, _subject(12), 10, 30.0, weights=weights)
    # longer than the network's window: generated at its length and upsampled, not refused
    assert generate(SHOT, _subject(100), 100, 30.0, weights=weights).n_frames == 100
    src = generate(SHOT, _subject(), 10, 30.0, weights=weights)
    src.position[2, 0] = np.inf
    with pytest.raises(InputError, match="source"):
        generate(SHOT, _subject(), 10, 30.0, source=src, weights=weights)
    with pytest.raises(InputError, match="fps"):
        generate(SHOT, _subject(), 10, float("nan"), weights=weights)


def test_report_adherence_reads_an_independent_draw_and_refuses_the_training_seeds(weights, capsys):
    """`python -m lenscraft.train.report adherence --seed S` reads S's draw (the simulator's
    own share is a property of the draw, in [0, 1] per field); seeds 0 and 1, which drew the
    training shots, are a usage error (exit 2) naming the default."""
    from lenscraft.train import report as R

    res = R.adherence(weights, 12, seed=5)
    assert res["n"] == 12 and set(res["fields"]) == set(R.REPORT_FIELDS)
    for v in res["fields"].values():
        assert 0.0 <= v["simulator"] <= 1.0 and 0.0 <= v["model"] <= 1.0
    for seed in ("0", "1"):
        with pytest.raises(SystemExit) as e:
            R.main(["adherence", "--weights", str(weights), "--n", "4", "--seed", seed])
        assert e.value.code == 2
        assert "training shots" in capsys.readouterr().err
    with pytest.raises(ValueError, match="training shots"):
        R.adherence(weights, 4, seed=0)
