"""Dataset generation: balance, determinism across workers and engines, resumption,
readers, normalization, bad input, and the inspector round trip over a generated dataset."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from lenscraft.cli import main
from lenscraft.dataset import (
    Normalization,
    TrajectoryDataset,
    generate,
    load_manifest,
    read_rows,
    row_trajectory,
    to_canonical,
)
from lenscraft.dataset import shard as S
from lenscraft.dataset.sampling import FIELD_KEYS, UNSPECIFIED_RATE, sample_shots
from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V
from lenscraft.subject.classes import SUBJECT_CLASSES
from lenscraft.trajectory import Trajectory


def shard_bytes(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(root.glob("shard-*.parquet"))}


@pytest.fixture(scope="module")
def data2k(tmp_path_factory) -> Path:
    """A 2,000-row dataset (the inspector round trip and the readers use it)."""
    root = tmp_path_factory.mktemp("ds2k")
    generate(root, 2000, seed=7, shard_size=500, workers=1)
    return root


# --- balance ---------------------------------------------------------------------------


def test_balance_at_20000_samples():
    """Movement types within 10% of uniform, 50/50 subjects, every class, documented
    unspecified rates, rejections counted by reason (sampling + compiling only)."""
    rng = np.random.default_rng(0)
    n = 20_000
    draw = sample_shots(n, rng)
    assert np.asarray(draw.compiled.valid).all()
    for name in ("movement.type",):
        resolved = np.asarray(draw.compiled.resolved_codes[name])
        counts = np.bincount(resolved, minlength=len(V.MOVEMENT_TYPES))
        expected = n / len(V.MOVEMENT_TYPES)
        assert np.all(np.abs(counts - expected) <= 0.1 * expected), dict(zip(V.MOVEMENT_TYPES, counts))
    assert abs(draw.moving.mean() - 0.5) < 0.02
    assert set(np.unique(draw.class_index)) == set(range(len(SUBJECT_CLASSES)))
    for key in FIELD_KEYS:
        unspecified = (draw.codes[key] < 0).mean()
        specified = draw.codes[key] >= 0  # what the caption says is what the shot is
        assert np.array_equal(draw.codes[key][specified],
                              np.asarray(draw.compiled.resolved_codes[key])[specified]), key
        if key.startswith("final."):  # rejected finals are redrawn: a few more end unspecified
            assert UNSPECIFIED_RATE[key] - 0.03 < unspecified < UNSPECIFIED_RATE[key] + 0.15, key
        else:
            assert abs(unspecified - UNSPECIFIED_RATE[key]) < 0.03, key
            counts = np.bincount(np.asarray(draw.compiled.resolved_codes[key]))
            assert counts.min() > 0.7 * counts.mean(), (key, counts)
    assert all(isinstance(k, str) and v > 0 for k, v in draw.rejections.items())


def test_captions_say_exactly_the_asked_fields(rng):
    """The fast caption path equals ``caption(parse_shot(asked SCD))`` for sampled shots
    (unspecified fields left out), in every style."""
    from lenscraft.dataset.captions import high_level_captions, shot_dicts
    from lenscraft.language.captions import N_STYLES, caption
    from lenscraft.language.schema import parse_shot

    draw = sample_shots(600, rng)
    caps = high_level_captions(draw.codes, np.random.default_rng(5))
    styles = np.random.default_rng(5).integers(0, N_STYLES, size=600)
    assert set(styles) == set(range(N_STYLES))
    for d, style, text in zip(shot_dicts(draw.codes), styles, caps):
        assert text == caption(parse_shot(d), int(style))


def test_split_is_a_function_of_sample_id():
    ids = np.arange(100_000)
    split = S.split_of(ids)
    assert np.array_equal(split, S.split_of(ids.copy()))
    assert np.array_equal(split[5000:6000], S.split_of(ids[5000:6000]))
    shares = np.bincount(split, minlength=3) / len(ids)
    assert np.allclose(shares, S.SPLIT_SHARES, atol=0.01)


# --- determinism, resumption, engines -------------------------------------------------


def test_same_bytes_with_one_and_two_workers(tmp_path):
    a, b = tmp_path / "w1", tmp_path / "w2"
    ma = generate(a, 900, seed=3, shard_size=300, workers=1)
    mb = generate(b, 900, seed=3, shard_size=300, workers=2)
    assert shard_bytes(a) == shard_bytes(b) and len(shard_bytes(a)) == 3
    assert ma["value_counts"] == mb["value_counts"]
    assert (a / "normalization.json").read_bytes() == (b / "normalization.json").read_bytes()
    assert {k: v["sha256"] for k, v in ma["shards"].items()} == {
        k: v["sha256"] for k, v in mb["shards"].items()}


def test_other_seed_other_bytes(tmp_path):
    generate(tmp_path / "a", 200, seed=1, shard_size=200)
    generate(tmp_path / "b", 200, seed=2, shard_size=200)
    assert shard_bytes(tmp_path / "a") != shard_bytes(tmp_path / "b")


def test_resume_after_a_killed_run(tmp_path):
    """Kill a generating subprocess once a shard is done: no truncated shard, the dataset
    reads as incomplete, and a rerun keeps the shards the manifest lists and ends
    byte-identical to an uninterrupted run."""
    root = tmp_path / "killed"
    cmd = [sys.executable, "-m", "lenscraft", "dataset", "generate", "--samples", "3000",
           "--shard-size", "100", "--seed", "5", "--out", str(root)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    try:  # kill as soon as the first shard is on disk (the run is then far from done)
        while time.time() < deadline and proc.poll() is None:
            if any(root.glob("shard-*.parquet")):
                break
            time.sleep(0.01)
    finally:
        proc.kill()
        proc.wait()
    manifest = load_manifest(root)
    assert not manifest.get("complete"), "the run finished before it could be killed"
    for entry in manifest["shards"].values():  # every listed shard is whole
        assert S.sha256_file(root / entry["file"]) == entry["sha256"]
    for path in root.glob("shard-*.parquet"):  # and every file under a final name opens
        pq.ParquetFile(path)
    with pytest.raises(InputError, match="incomplete"):
        read_rows(root)
    done = len(manifest["shards"])
    m2 = generate(root, 3000, seed=5, shard_size=100)
    assert m2["last_run"]["shards_kept"] >= done
    assert m2["last_run"]["shards_made"] == 30 - m2["last_run"]["shards_kept"]
    fresh = tmp_path / "fresh"
    generate(fresh, 3000, seed=5, shard_size=100)
    assert shard_bytes(root) == shard_bytes(fresh)
    assert not list(root.glob(".*.tmp"))


def test_rerun_replaces_damaged_shards_and_temp_files(tmp_path):
    root = tmp_path / "d"
    generate(root, 400, seed=0, shard_size=100)
    good = shard_bytes(root)
    (root / "shard-00001.parquet").write_bytes(good["shard-00001.parquet"][:1000])  # truncated
    (root / "shard-00002.parquet").unlink()
    (root / ".shard-00003.parquet.abc.tmp").write_bytes(b"half a shard")  # a crash's leftover
    m = generate(root, 400, seed=0, shard_size=100)
    assert m["last_run"] == {**m["last_run"], "shards_kept": 2, "shards_made": 2}
    assert shard_bytes(root) == good
    assert not list(root.glob(".*.tmp"))


def test_ray_engine_gives_the_same_bytes(tmp_path):
    pytest.importorskip("ray", reason="Ray is not installed (pip install 'lenscraft[ray]')")
    local, ray_dir = tmp_path / "local", tmp_path / "ray"
    generate(local, 400, seed=11, shard_size=100, workers=1)
    generate(ray_dir, 400, seed=11, shard_size=100, engine="ray")  # a local Ray, 2 CPUs
    assert shard_bytes(local) == shard_bytes(ray_dir)


# --- readers ---------------------------------------------------------------------------


def test_read_rows_and_manifest(data2k):
    m = load_manifest(data2k)
    assert m["complete"] and m["rows"] == 2000 and len(m["shards"]) == 4
    assert m["settings"]["seed"] == 7 and m["settings"]["package_version"]
    for entry in m["shards"].values():
        assert S.sha256_file(data2k / entry["file"]) == entry["sha256"]
    every = read_rows(data2k, split=None, captions=True)
    assert np.array_equal(every["sample_id"], np.arange(2000))
    assert every["camera.position"].shape == (2000, 30, 3)
    assert every["camera.rotation"].dtype == np.float32
    assert np.allclose(np.linalg.norm(every["camera.rotation"], axis=-1), 1, atol=1e-5)
    assert every["subject.size"].shape == (2000, 3)
    assert all(isinstance(c, str) and c.endswith(".") for c in every["caption"][:50])
    from lenscraft.language.instruction import LOW_LEVEL_FIELDS, low_level_phrase

    for name in LOW_LEVEL_FIELDS:  # also under the bare names train/data.py reads
        assert every[name] is every[f"instruction.{name}"]
    for i in range(50):  # the low-level caption holds the phrase of every categorical field
        for name, values in LOW_LEVEL_FIELDS.items():
            code = every[f"instruction.{name}"][i]
            assert low_level_phrase(name, values[code]) in every["caption_low"][i]
    counts = np.bincount(every["resolved.movement.type"], minlength=len(V.MOVEMENT_TYPES))
    assert counts.tolist() == [m["value_counts"]["resolved.movement.type"][t] for t in V.MOVEMENT_TYPES]
    parts = [read_rows(data2k, split=s)["sample_id"] for s in S.SPLITS]
    assert sorted(np.concatenate(parts).tolist()) == list(range(2000))
    assert all(len(p) > 0 for p in parts)


def test_torch_dataset(data2k):
    import torch

    ds = TrajectoryDataset(data2k, split="train", canonical=True)
    rows = read_rows(data2k, split="train")
    assert len(ds) == len(rows["sample_id"])
    item = ds[3]
    assert item["camera_position"].shape == (30, 3) and item["camera_position"].dtype == torch.float32
    assert torch.equal(item["camera_position"], torch.from_numpy(rows["camera.position"][3]))
    assert item["high_level"].shape == (10,) and item["high_level"].dtype == torch.int64
    assert int(item["high_level"][4]) == int(rows["movement.type"][3])
    assert item["canonical_camera_position"].shape == (30, 3)
    loader = torch.utils.data.DataLoader(ds, batch_size=16, shuffle=True, num_workers=0)
    batch = next(iter(loader))
    assert batch["camera_rotation"].shape == (16, 30, 4) and len(batch["caption"]) == 16


def test_other_frame_counts_and_rates(tmp_path):
    root = tmp_path / "d"
    generate(root, 60, seed=2, frames=12, fps=24.0, shard_size=25)
    rows = read_rows(root, split=None)
    assert rows["camera.position"].shape == (60, 12, 3) and rows["subject.yaw"].shape == (60, 12)
    traj = row_trajectory(root, 59)
    assert traj.fps == 24.0 and traj.n_frames == 12
    assert len(TrajectoryDataset(root, split=None, max_cached_shards=1)) == 60


def test_show_writes_a_trajectory_file(data2k, tmp_path, capsys):
    out = tmp_path / "row.json"
    assert main(["dataset", "show", str(data2k), "--index", "17", "--out", str(out)]) == 0
    traj = Trajectory.load(out)
    rows = read_rows(data2k, split=None)
    assert np.allclose(traj.position, rows["camera.position"][17], atol=1e-6)
    assert traj.subject is not None and traj.subject.n_frames == 30
    assert traj.shot["movement"]["type"] == V.MOVEMENT_TYPES[rows["movement.type"][17]]
    assert json.loads(out.read_text())["dataset"]["sample_id"] == 17
    capsys.readouterr()
    assert main(["dataset", "show", str(data2k), "--index", "0"]) == 0
    Trajectory.from_dict(json.loads(capsys.readouterr().out))
    assert main(["dataset", "show", str(data2k), "--index", "2000"]) == 2


def test_stats_prints_counts_and_writes_histograms(data2k, tmp_path, capsys):
    assert main(["dataset", "stats", str(data2k), "--plots", str(tmp_path / "plots")]) == 0
    out = capsys.readouterr().out
    assert "dollyIn" in out and "2,000 shots" in out
    pngs = sorted(p.name for p in (tmp_path / "plots").glob("*.png"))
    assert "high_level_resolved.png" in pngs
    assert all((tmp_path / "plots" / p).read_bytes()[:4] == b"\x89PNG" for p in pngs)


# --- normalization ---------------------------------------------------------------------


def test_canonical_frame_ignores_where_and_how_big_the_subject_is(rng):
    """Moving along the ground, turning about +Y and scaling a whole scene (camera +
    subject, about the ground) leaves the canonical features unchanged, for many random
    scenes; the ground stays at y = 0 (a camera's height above it is part of the shot)."""
    from scipy.spatial.transform import Rotation

    b, t = 64, 12
    pos = rng.normal(size=(b, t, 3)) * 3
    rot = Rotation.random(b * t, random_state=1).as_quat().reshape(b, t, 4)
    focal = rng.uniform(20, 80, (b, t))
    center = rng.normal(size=(b, t, 3))
    size = rng.uniform(0.1, 5, (b, 3))
    yaw = rng.uniform(-np.pi, np.pi, (b, t))
    ref = to_canonical(pos, rot, focal, center, size, yaw)
    k = rng.uniform(0.01, 100, (b, 1, 1))
    turn = rng.uniform(-np.pi, np.pi, b)
    shift = rng.normal(size=(b, 1, 3)) * 50 * [1.0, 0.0, 1.0]
    world = Rotation.from_rotvec(np.outer(np.repeat(turn, t), [0, 1, 0]))
    pos2 = world.apply((pos * k).reshape(-1, 3)).reshape(b, t, 3) + shift
    center2 = world.apply((center * k).reshape(-1, 3)).reshape(b, t, 3) + shift
    rot2 = (world * Rotation.from_quat(rot.reshape(-1, 4))).as_quat().reshape(b, t, 4)
    moved = to_canonical(pos2, rot2, focal, center2, size * k[:, 0], yaw + turn[:, None])
    for name in ("camera_position", "camera_rotation", "subject_center", "subject_yaw", "log_size"):
        assert np.allclose(ref[name], moved[name], atol=1e-6), name


def test_normalization_file_matches_the_data(data2k):
    norm = Normalization.load(data2k)
    rows = read_rows(data2k, split=None)
    can = to_canonical(rows["camera.position"], rows["camera.rotation"],
                       rows["camera.focal_length_mm"], rows["subject.center"],
                       rows["subject.size"], rows["subject.yaw"])
    x = can["camera_position"].reshape(-1, 3)
    assert np.allclose(norm.mean["camera_position"], x.mean(0), rtol=1e-4, atol=1e-6)
    assert np.allclose(norm.std["camera_position"], x.std(0), rtol=1e-3)
    z = norm.normalize("camera_position", x)
    assert np.allclose(norm.denormalize("camera_position", z), x, atol=1e-5)
    assert Normalization.from_dict(norm.to_dict()) == norm


# --- bad input -------------------------------------------------------------------------


@pytest.mark.parametrize("args, needle", [
    (["--samples", "0"], "--samples"),
    (["--samples", "-5"], "--samples"),
    (["--samples", "10", "--frames", "1"], "--frames"),
    (["--samples", "10", "--fps", "0"], "--fps"),
    (["--samples", "10", "--shard-size", "0"], "--shard-size"),
    (["--samples", "10", "--engine", "spark"], "--engine"),
    (["--samples", "10", "--workers", "0"], "--workers"),
])
def test_bad_settings_exit_2_before_any_work(tmp_path, capsys, args, needle):
    out = tmp_path / "never"
    assert main(["dataset", "generate", "--out", str(out), *args]) == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


def test_unwritable_or_foreign_directory(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    assert main(["dataset", "generate", "--samples", "5", "--out", str(blocker / "sub")]) == 2
    assert "cannot write" in capsys.readouterr().err
    assert main(["dataset", "generate", "--samples", "5", "--out", str(blocker)]) == 2
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    pq.write_table(pa.table({"x": [1, 2]}), foreign / "other.parquet")
    assert main(["dataset", "generate", "--samples", "5", "--out", str(foreign)]) == 2
    assert "no manifest.json" in capsys.readouterr().err


def test_other_settings_refused_and_nothing_touched(tmp_path, capsys):
    root = tmp_path / "d"
    generate(root, 100, seed=1, shard_size=50)
    before = {p.name: p.stat().st_mtime_ns for p in root.iterdir()}
    for args in (["--seed", "2"], ["--frames", "20"], ["--shard-size", "25"]):
        code = main(["dataset", "generate", "--samples", "100", "--shard-size", "50", "--seed", "1",
                     "--out", str(root), *args])
        assert code == 2
        assert "other settings" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in root.iterdir()} == before


def test_corrupt_or_foreign_shard_is_named(tmp_path):
    root = tmp_path / "d"
    generate(root, 100, seed=1, shard_size=50)
    bad = root / "shard-00001.parquet"
    bad.write_bytes(b"PAR1 this is not parquet at all PAR1")
    with pytest.raises(InputError, match="shard-00001.parquet"):
        read_rows(root)
    pq.write_table(pa.table({"x": list(range(50))}), bad)
    with pytest.raises(InputError, match="shard-00001.parquet.*does not match the manifest"):
        read_rows(root)
    with pytest.raises(InputError, match="shard-00001.parquet"):
        TrajectoryDataset(root, split=None)[99]
    bad.unlink()
    with pytest.raises(InputError, match="shard-00001.parquet"):
        read_rows(root)


def test_ray_missing_gives_install_hint(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_ray(name, *a, **k):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    monkeypatch.delitem(sys.modules, "ray", raising=False)
    from lenscraft.errors import MissingDependencyError

    with pytest.raises(MissingDependencyError, match=r"lenscraft\[ray\]"):
        generate(tmp_path / "r", 10, engine="ray")
    assert not (tmp_path / "r").exists()


# --- the inspector round trip ----------------------------------------------------------


def test_inspector_round_trip_on_every_row(data2k):
    """Every row of a 2,000-row dataset, read back from the shards and inspected: each
    initial field at >= 98%, the movement type at >= 95% (the core issue's rates)."""
    from lenscraft.dataset.check import round_trip

    out = round_trip(data2k)
    assert out["rows"] == 2000
    rates = out["rates"]
    low = {k: v for k, v in rates.items() if v < (0.95 if k == "movement.type" else 0.98)}
    assert not low, f"read back below the core issue's rates: {low} (all: {rates})"


def test_fill_open_fields_fills_only_unstated_initial_fields_and_speed():
    """The sampler's convention for an asked description: stated fields are kept, an
    unstated initial field or speed gets a uniform value, finals and the movement stay."""
    from lenscraft.dataset.sampling import FIELD_KEYS, FIELD_VALUES, fill_open_fields

    rng = np.random.default_rng(0)
    n = 4000
    asked = {k: np.where(rng.random(n) < 0.5, -1, rng.integers(0, len(FIELD_VALUES[k]), n)) for k in FIELD_KEYS}
    filled = fill_open_fields(asked, np.random.default_rng(1))
    for k in FIELD_KEYS:
        stated = asked[k] >= 0
        np.testing.assert_array_equal(filled[k][stated], asked[k][stated])
        if k.startswith("final.") or k == "movement.type":
            np.testing.assert_array_equal(filled[k], asked[k])
        else:
            got = np.bincount(filled[k][~stated], minlength=len(FIELD_VALUES[k])) / (~stated).sum()
            assert (filled[k] >= 0).all() and np.abs(got - 1 / len(FIELD_VALUES[k])).max() < 0.04, k
