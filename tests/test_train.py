"""Training machinery on a tiny model: fit writes logs, checkpoints and loadable weights;
resume continues; DDP with 2 CPU processes (gloo) runs; a checkpoint for other settings is
refused; the CLI checks its arguments."""

import json

import numpy as np
import pytest
import torch
from safetensors.torch import load_file, save_file

from lenscraft.cli import main
from lenscraft.errors import InputError
from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_key, field_values
from lenscraft.model import checkpoint
from lenscraft.model.config import preset
from lenscraft.model.phrases import PhraseTable
from lenscraft.train.config import TrainConfig
from lenscraft.train.data import make_features, synthetic_rows
from lenscraft.train.fit import fit


def random_phrases(seed=0):
    g = np.random.default_rng(seed)
    fields = [field_key(s, f) for s, f in HIGH_LEVEL_FIELDS]
    values = [field_values(s, f) for s, f in HIGH_LEVEL_FIELDS]
    embs = [g.normal(size=(len(v), 384)) for v in values]
    return PhraseTable(fields, values, [e / np.linalg.norm(e, axis=1, keepdims=True) for e in embs], "random")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    torch.set_num_threads(1)
    out = tmp_path_factory.mktemp("fit")
    res = fit(synthetic_rows(96, 8, 0), synthetic_rows(32, 8, 1), preset("tiny"),
              TrainConfig(max_steps=6, batch_size=16, val_every=3), random_phrases(), out,
              accelerator="cpu", progress=False)
    return out, res


def test_fit_writes_logs_checkpoints_and_weights(trained):
    out, res = trained
    assert res.steps == 6 and res.shots_per_second > 0
    assert (out / "checkpoints" / "last.ckpt").exists()
    metrics = next(out.glob("logs/version_*/metrics.csv")).read_text()
    assert "val_loss" in metrics and "train/clip" in metrics
    model = checkpoint.load(res.weights)
    assert model.config == preset("tiny")
    assert model.info["steps"] == 6 and model.phrases.encoder_id == "random"
    np.testing.assert_allclose(model.phrases.flat.numpy(), random_phrases().flat.numpy(), atol=1e-6)
    assert json.loads((out / "summary.json").read_text())["steps"] == 6


def test_resume_continues_from_last_checkpoint(trained):
    out, _ = trained
    res = fit(synthetic_rows(96, 8, 0), synthetic_rows(32, 8, 1), preset("tiny"),
              TrainConfig(max_steps=9, batch_size=16, val_every=3), random_phrases(), out,
              accelerator="cpu", progress=False)
    assert res.steps == 9


def test_ddp_two_cpu_processes(tmp_path):
    res = fit(synthetic_rows(64, 8, 0), synthetic_rows(16, 8, 1), preset("tiny"),
              TrainConfig(max_steps=4, batch_size=8, val_every=2), random_phrases(), tmp_path,
              devices=2, accelerator="cpu", progress=False)
    assert res.steps == 4
    assert checkpoint.load(res.weights).config == preset("tiny")


def test_checkpoint_for_other_settings_is_refused(trained, tmp_path):
    _, res = trained
    tensors = load_file(str(res.weights))
    from safetensors import safe_open
    with safe_open(str(res.weights), "pt") as fh:
        meta = dict(fh.metadata())
    bad = dict(meta, vocabulary_hash="0000")
    save_file(tensors, str(tmp_path / "vocab.safetensors"), metadata=bad)
    with pytest.raises(InputError, match="vocabulary_hash"):
        checkpoint.load(tmp_path / "vocab.safetensors")
    cfg = json.loads(meta["config"])
    cfg["d_model"] = 64
    save_file(tensors, str(tmp_path / "shape.safetensors"), metadata=dict(meta, config=json.dumps(cfg)))
    with pytest.raises(InputError, match="does not fit"):
        checkpoint.load(tmp_path / "shape.safetensors")
    (tmp_path / "junk.safetensors").write_bytes(b"not a model")
    with pytest.raises(InputError):
        checkpoint.load(tmp_path / "junk.safetensors")
    with pytest.raises(InputError, match="does not exist"):
        checkpoint.load(tmp_path / "missing.safetensors")


def test_fine_tune_starts_from_the_given_weights_and_their_normalization(trained, tmp_path):
    """--init-weights: with lr 0 the exported network is the one it started from, its
    normalization is the checkpoint's (not refitted on the new data), and a checkpoint for
    another config is refused before training."""
    _, res = trained
    start = checkpoint.load(res.weights)
    out = fit(synthetic_rows(48, 8, 7), synthetic_rows(16, 8, 8), preset("tiny"),
              TrainConfig(max_steps=2, batch_size=16, val_every=2, lr=0.0), random_phrases(), tmp_path / "ft",
              accelerator="cpu", progress=False, init_weights=res.weights)
    tuned = checkpoint.load(out.weights)
    for k, v in start.net.state_dict().items():
        torch.testing.assert_close(tuned.net.state_dict()[k], v)
    np.testing.assert_allclose(tuned.normalization.camera_std, start.normalization.camera_std)
    assert tuned.info["init_weights"] == str(res.weights) and tuned.info["steps"] == 2
    with pytest.raises(InputError, match="other model settings"):
        fit(synthetic_rows(48, 8, 7), synthetic_rows(16, 8, 8), preset("tiny", d_model=64),
            TrainConfig(max_steps=2, batch_size=16), random_phrases(), tmp_path / "bad",
            accelerator="cpu", progress=False, init_weights=res.weights)
    assert not (tmp_path / "bad").exists()
    # adding the motion gate is the one config change a fine-tune may make
    gated = fit(synthetic_rows(48, 8, 7), synthetic_rows(16, 8, 8), preset("tiny", motion_gate=True),
                TrainConfig(max_steps=2, batch_size=16, val_every=2, lr=0.0), random_phrases(), tmp_path / "gate",
                accelerator="cpu", progress=False, init_weights=res.weights)
    assert checkpoint.load(gated.weights).config.motion_gate


def test_features_are_normalized_and_keep_codes():
    rows = synthetic_rows(50, 6, 3)
    fs, norm = make_features(rows, preset("tiny"))
    assert fs.camera.shape == (50, 6, 10) and fs.codes.shape == (50, 10) and fs.asked.shape == (50, 10)
    assert abs(float(fs.camera[..., :3].mean())) < 1e-4
    assert torch.equal(fs.codes[:, 0], torch.from_numpy(rows["resolved.initial.camera_angle"]))


def test_cli_train_rejects_bad_arguments(tmp_path, capsys):
    assert main(["train", "--data", str(tmp_path / "nope"), "--config", "small"]) == 2
    assert main(["train", "--data", "simulate", "--config", "huge"]) == 2
    assert main(["train", "--data", "simulate", "--weights", "1,2"]) == 2
    assert main(["train", "--data", "simulate", "--motion-weight", "-1"]) == 2
    assert main(["train", "--data", "simulate", "--init-weights", str(tmp_path / "none.safetensors")]) == 2
