"""v2 conditioning of the learned engine: a tiny model trained on a small v2 dataset through
the installed ``lenscraft`` commands films v2 shots (segments timed as the simulator times
them, keyframes exact), v1-only weights refuse v2 shots with exit 2, and a v1 description
and its one-segment v2 form are the same condition."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import lenscraft
from lenscraft.language.schema import parse_shot
from lenscraft.model.condition import SEG_DIM, block, condition_of

THREE = {"subject": {"class": "human"}, "fps": 24,
         "initial": {"shot_size": "longShot", "camera_angle": "low"},
         "segments": [
             {"movement": {"type": ["truckRight", "dollyIn"], "pace": "slow", "amount": "small"}},
             {"movement": {"type": "static"}, "duration_s": 1.0},
             {"cut": True, "initial": {"shot_size": "closeUp", "subject_view": "back"},
              "movement": {"type": "craneUp", "amount": {"angle_deg": 20}}}],
         "style": "handheld"}


def _run(args, env=None, check=True):
    done = subprocess.run(["lenscraft", *args], capture_output=True, text=True,
                          env={**os.environ, "OMP_NUM_THREADS": "1", **(env or {})})
    if check:
        assert done.returncode == 0, done.stderr[-2000:]
    return done


@pytest.fixture(scope="module")
def v2_weights(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("v2model")
    _run(["dataset", "generate", "--mix", "v2", "--samples", "160", "--shard-size", "160",
          "--seed", "11", "--workers", "1", "--out", str(root / "data")])
    _run(["train", "--data", str(root / "data"), "--data-mix", "v2", "--config", "tiny",
          "--max-steps", "12", "--batch-size", "32", "--val-every", "6", "--lr", "1e-3",
          "--out", str(root / "run")])
    return root / "run" / "model.safetensors"


def test_v2_weights_film_a_three_segment_shot_with_its_segment_table(v2_weights, tmp_path):
    spec = tmp_path / "three.json"
    spec.write_text(json.dumps(THREE))
    env = {"LENSCRAFT_MODEL_WEIGHTS": str(v2_weights)}
    _run(["shoot", "--spec", str(spec), "--engine", "model", "--out", str(tmp_path / "m")], env)
    _run(["shoot", "--spec", str(spec), "--out", str(tmp_path / "s")])
    model = json.loads((tmp_path / "m" / "trajectory.json").read_text())
    sim = json.loads((tmp_path / "s" / "trajectory.json").read_text())
    assert model["engine"] == "model"
    n, n_sim = len(model["camera"]["position"]), len(sim["camera"]["position"])
    # as long as its moves take at their pace, segment for segment as the simulator times it
    assert n == n_sim > 64  # past the network's window: generated at 64 frames and upsampled
    assert model["segments"] == sim["segments"]
    assert [s["cut"] for s in model["segments"]] == [False, False, True]
    assert model["segments"][-1]["last"] == n - 1
    traj = lenscraft.Trajectory.load(tmp_path / "m" / "trajectory.json")
    assert np.all(np.isfinite(traj.position)) and np.allclose(np.linalg.norm(traj.rotation, axis=1), 1.0)


@pytest.mark.parametrize("frames", [40, 150])
def test_keyframes_stay_exact_on_a_v2_shot(v2_weights, monkeypatch, frames):
    monkeypatch.setenv("LENSCRAFT_MODEL_WEIGHTS", str(v2_weights))
    kfs = [{"frame": 3, "position": [0.5, 1.2, 6.0]},
           {"frame": frames - 10, "position": [-1.0, 1.8, 2.5], "focal_length_mm": 50.0}]
    traj = lenscraft.shoot(THREE, engine="model", frames=frames, keyframes=kfs)
    assert traj.n_frames == frames and traj.extra["segments"][-1]["last"] == frames - 1
    assert np.allclose(traj.position[3], [0.5, 1.2, 6.0], atol=1e-9)
    assert np.allclose(traj.position[frames - 10], [-1.0, 1.8, 2.5], atol=1e-9)
    assert traj.focal_length_mm[frames - 10] == pytest.approx(50.0)


def test_v1_weights_refuse_v2_shots_with_exit_2(tmp_path):
    spec = tmp_path / "three.json"
    spec.write_text(json.dumps(THREE))
    done = _run(["shoot", "--spec", str(spec), "--engine", "model", "--out", str(tmp_path / "o")],
                check=False)
    assert done.returncode == 2
    assert "v1 descriptions only" in done.stderr and "--data-mix v2" in done.stderr
    assert not (tmp_path / "o" / "trajectory.json").exists()


def test_a_v1_description_and_its_one_segment_v2_form_are_one_condition(v2_weights, monkeypatch):
    v1 = {"initial": {"shot_size": "longShot", "camera_angle": "high"},
          "movement": {"type": "dollyIn", "speed": "constant"}, "final": {"shot_size": "closeUp"}}
    v2 = {"initial": v1["initial"], "segments": [{"movement": v1["movement"], "final": v1["final"]}]}
    a = condition_of(parse_shot(v1), [0], 30, 30.0, 1.75)
    b = condition_of(parse_shot(v2), [0], 30, 30.0, 1.75)
    assert np.array_equal(a.asked, b.asked) and np.array_equal(a.segments, b.segments)
    assert a.segments.shape == (1, SEG_DIM) and tuple(a.segments[0, block("span")]) == (0.0, 1.0, 1.0)
    assert (a.asked >= 0).sum() == 5  # two initial fields, type, speed, final shot size
    # and through the network: the same trajectory
    monkeypatch.setenv("LENSCRAFT_MODEL_WEIGHTS", str(v2_weights))
    ta = lenscraft.shoot(v1, engine="model", frames=30)
    tb = lenscraft.shoot(v2, engine="model", frames=30)
    assert np.array_equal(ta.position, tb.position) and np.array_equal(ta.rotation, tb.rotation)
    # a different move is a different condition, and the network tells them apart
    other = lenscraft.shoot({**v1, "movement": {"type": "arcLeft"}}, engine="model", frames=30)
    assert not np.allclose(other.position, ta.position)


def test_condition_rows_say_each_segment(tmp_path):
    shot = parse_shot({k: v for k, v in THREE.items() if k not in ("subject", "fps")})
    c = condition_of(shot, [0, 50, 75], 151, 24.0, 1.75)
    seg = c.segments
    assert seg.shape == (3, SEG_DIM)
    assert np.allclose(seg[:, 0], [0, 50 / 150, 75 / 150]) and np.allclose(seg[:, 1], [50 / 150, 75 / 150, 1])
    move = seg[:, block("movement")]
    assert move[0].sum() == 2 and move[1, 1] == 1 and move[2].sum() == 1  # compound, hold, crane
    assert seg[:, block("cut")].ravel().tolist() == [0, 0, 1]
    assert np.all(seg[:, block("style")].argmax(1) == 2)  # handheld, from the shot
    assert (c.asked[4:] < 0).all()  # several segments: movement and final live in the rows


def test_paper_mix_training_refuses_a_v2_dataset(v2_weights, tmp_path):
    data = v2_weights.parent.parent / "data"
    done = _run(["train", "--data", str(data), "--config", "tiny", "--max-steps", "1",
                 "--out", str(tmp_path / "r")], check=False)
    assert done.returncode == 2 and "--data-mix v2" in done.stderr
    assert not (tmp_path / "r" / "model.safetensors").exists()
    done = _run(["train", "--data", str(data), "--data-mix", "v3", "--config", "tiny", "--max-steps", "1",
                 "--out", str(tmp_path / "r")], check=False)
    assert done.returncode == 2 and "--data-mix" in done.stderr and "v3" in done.stderr


def test_upsampling_across_a_cut_keeps_the_jump():
    from lenscraft.model.pipeline import upsample, upsample_cuts

    w, n, cut = 64, 253, 127  # the cut's first frame lies between native frames 31 and 32
    t = np.linspace(0, 1, w)
    pos = np.where(t[:, None] < cut / (n - 1), 0.0, 10.0) + np.stack([t, 0 * t, 0 * t], 1)
    rot = np.tile([0.0, 0.0, 0.0, 1.0], (w, 1))
    focal = np.where(t < cut / (n - 1), 35.0, 70.0)
    p, _, f = upsample_cuts(pos, rot, focal, n, [cut])
    before, after = p[:cut, 0] - np.linspace(0, 1, n)[:cut], p[cut:, 0] - np.linspace(0, 1, n)[cut:]
    # each side is its own smooth piece: no ringing from the jump (a spline across it rings)
    assert np.abs(before).max() < 0.02 and np.abs(after - 10.0).max() < 0.02
    assert np.allclose(f[:cut], 35.0) and np.allclose(f[cut:], 70.0)
    ringing = upsample(pos, rot, focal, n)[0][:cut, 0] - np.linspace(0, 1, n)[:cut]
    assert np.abs(ringing).max() > 0.5
