"""The GPU run script (`python -m lenscraft.train.gpu`) at a tiny budget on this CPU: it
trains, leaves only shards no larger than the limit and its report under --out, and the
shards join into weights that the model engine loads and films with; the shards' fp16 form
and their checks."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from safetensors import safe_open

from lenscraft.errors import InputError
from lenscraft.model import checkpoint
from lenscraft.model.pipeline import generate
from lenscraft.train.shards import assemble, write_shards
from lenscraft.trajectory import SubjectTrack

SHARD_BYTES = int(0.5 * 1024 * 1024)


def _run(*args, timeout=600):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "lenscraft.train.gpu", *args], capture_output=True,
                          text=True, timeout=timeout, env=env)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("gpu")
    out, work = root / "out", root / "work"
    proc = _run("train", "--out", str(out), "--work", str(work), "--budget-s", "400", "--reserve-s", "5",
                "--config", "tiny", "--n-train", "384", "--n-val", "64", "--batch-size", "32",
                "--probe-steps", "3", "--max-steps", "8", "--adherence-n", "20", "--shard-mib", "0.5",
                "--workers", "2", "--phrases", "shipped")
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, work, proc


def test_only_shards_and_report_under_out(run):
    out, _, proc = run
    names = sorted(p.name for p in out.iterdir())
    shards = [n for n in names if n.startswith("model-")]
    assert names == sorted(shards + ["report.json", "report.md"]) and len(names) <= 8
    assert len(shards) > 1  # 0.5 MiB shards split the tiny model's 0.8 MB
    assert all((out / n).stat().st_size <= SHARD_BYTES for n in shards)
    report = json.loads((out / "report.json").read_text())
    assert report["steps"] == 8 and report["shots_per_s"] > 0
    assert report["precision"] in ("32-true", "bf16-mixed") and report["precision_reason"]
    assert report["losses"]["val_loss"] and report["losses"]["train_loss"]
    assert set(report["adherence"]["fields"]) >= {"initial.shot_size", "movement.type"}
    assert report["shard_dtype"] == "float32"
    assert "# GPU run: tiny config" in (out / "report.md").read_text()
    assert '"steps": 8' in proc.stdout


def test_shards_join_into_weights_the_model_engine_films_with(run, tmp_path):
    out, work, _ = run
    proc = _run("assemble", str(out), "--out", str(tmp_path / "model.safetensors"), timeout=120)
    assert proc.returncode == 0, proc.stderr
    joined = checkpoint.load(tmp_path / "model.safetensors")
    trained = checkpoint.load(work / "run" / "model.safetensors")
    for (k, a), (_, b) in zip(sorted(joined.net.state_dict().items()), sorted(trained.net.state_dict().items())):
        assert np.array_equal(a.numpy(), b.numpy()), k
    assert joined.info["steps"] == 8 and joined.info["script"] == "lenscraft.train.gpu"
    subject = SubjectTrack(np.tile([0.0, 0.9, 0.0], (30, 1)), [0.5, 1.8, 0.3], 0.0)
    traj = generate({"initial": {"shot_size": "mediumShot"}, "movement": {"type": "dollyIn"}}, subject,
                    30, 30.0, weights=tmp_path / "model.safetensors")
    assert traj.position.shape == (30, 3) and np.isfinite(traj.position).all()
    assert traj.engine == "model"


def test_fp16_shards_when_fp32_needs_too_many(run, tmp_path):
    _, work, _ = run
    weights = work / "run" / "model.safetensors"
    paths = write_shards(weights, tmp_path / "s", max_bytes=SHARD_BYTES, max_shards=1)
    assert len(paths) == 1 and paths[0].stat().st_size <= SHARD_BYTES
    with safe_open(str(paths[0]), "pt") as fh:
        assert fh.metadata()["shard_dtype"] == "float16"
    joined = checkpoint.load(assemble(tmp_path / "s", tmp_path / "joined.safetensors"))
    trained = checkpoint.load(weights)
    for (k, a), (_, b) in zip(sorted(joined.net.state_dict().items()), sorted(trained.net.state_dict().items())):
        assert str(a.dtype) == str(b.dtype), k
        np.testing.assert_allclose(a.numpy(), b.numpy(), rtol=1e-3, atol=1e-4, err_msg=k)


def test_shard_checks(run, tmp_path):
    out, work, _ = run
    weights = work / "run" / "model.safetensors"
    with pytest.raises(InputError, match="at most 1 allowed"):
        write_shards(weights, tmp_path / "a", max_bytes=SHARD_BYTES, max_shards=1, dtype="float32")
    paths = write_shards(weights, tmp_path / "b", max_bytes=SHARD_BYTES)
    paths[-1].unlink()
    with pytest.raises(InputError, match="missing"):
        assemble(tmp_path / "b", tmp_path / "j.safetensors")
    proc = _run("train", "--out", str(out), "--config", "tiny", timeout=120)
    assert proc.returncode == 2 and "already holds" in proc.stderr


def test_phrase_table_file_for_a_machine_without_minilm(tmp_path):
    from safetensors.torch import load_file, save_file

    from lenscraft.train.fit import phrase_table
    from lenscraft.train.gpu import load_phrases, phrase_table_for
    from lenscraft.train.run import low_level_fields

    low = low_level_fields()
    proc = _run("phrases", "--out", str(tmp_path / "phrases.safetensors"), timeout=300)
    assert proc.returncode == 0, proc.stderr
    table, source = phrase_table_for(low, str(tmp_path / "phrases.safetensors"))
    want = phrase_table(low)
    assert table.fields == want.fields and table.values == want.values
    np.testing.assert_array_equal(table.flat.numpy(), want.flat.numpy())
    assert "phrases.safetensors" in source
    with safe_open(str(tmp_path / "phrases.safetensors"), "pt") as fh:
        meta = dict(fh.metadata())
    save_file(load_file(str(tmp_path / "phrases.safetensors")), str(tmp_path / "old.safetensors"),
              metadata=dict(meta, phrase_table_hash="0000"))
    with pytest.raises(InputError, match="another phrase_table_hash"):
        load_phrases(tmp_path / "old.safetensors")
