"""lenscraft.shoot and the `lenscraft shoot` command: inputs, outputs, bad input."""

import json

import numpy as np
import pytest

import lenscraft
from lenscraft.cli import main
from lenscraft.errors import InputError
from lenscraft.language.schema import Shot, Spec
from lenscraft.subject import track_from_spec
from lenscraft.trajectory import Trajectory


def test_default_shot_films_a_standing_human():
    traj = lenscraft.shoot()
    # without frames a shot lasts as long as its move takes: a hold lasts meaning.HOLD_S
    from lenscraft.language.meaning import HOLD_S

    assert traj.n_frames == round(30 * HOLD_S) + 1 and traj.fps == 30.0 and traj.engine == "simulator"
    assert traj.subject.class_name == "human"
    np.testing.assert_allclose(traj.subject.size[0], [0.5, 1.75, 0.3])
    assert traj.extra["instruction"]["initial"]["shot_size"] == "mediumShot"


def test_shot_forms_and_scene_keys(tmp_path):
    d = {"initial": {"shot_size": "CU"}, "movement": {"type": "push in"}}
    a = lenscraft.shoot(d)
    b = lenscraft.shoot(Shot.model_validate(d))
    np.testing.assert_allclose(a.position, b.position)
    spec = tmp_path / "s.yaml"
    spec.write_text("initial: {shot_size: LS}\nmovement: {type: follow}\nsubject: {class: car, motion: linear}\n"
                    "frames: 48\nfps: 24\n")
    c = lenscraft.shoot(spec)
    assert (c.n_frames, c.fps, c.subject.class_name) == (48, 24.0, "car")
    assert c.shot == {"initial": {"shot_size": "longShot"}, "movement": {"type": "follow"}}
    assert np.linalg.norm(c.position[-1] - c.position[0]) > 1.0  # rides with the car
    d2 = lenscraft.shoot(Spec(subject={"class": "ant"}), frames=10, fps=10.0)
    assert d2.n_frames == 10 and d2.subject.class_name == "ant"


def test_subject_track_and_keyframes():
    tr = track_from_spec({"class": "dog", "motion": "circular"}, 40, 20.0)
    traj = lenscraft.shoot({"movement": {"type": "track"}}, subject=tr, fps=20.0)
    assert traj.n_frames == 40 and traj.subject is tr
    keys = [{"frame": 10, "position": [1.0, 1.5, 3.0]}, {"frame": 20, "focal_length_mm": 50.0}]
    k = lenscraft.shoot(keyframes=keys)
    free = lenscraft.shoot()
    np.testing.assert_allclose(k.position[10], [1.0, 1.5, 3.0])
    np.testing.assert_allclose(k.focal_length_mm[20], 50.0)
    np.testing.assert_allclose(k.position[[0, -1]], free.position[[0, -1]])


@pytest.mark.parametrize("kwargs", [
    {"frames": 1}, {"fps": 0.0}, {"fps": float("nan")}, {"subject": "dragon"},
    {"subject": {"class": "human", "size": [1, -2, 1]}}, {"engine": "magic"},
    {"shot": {"initial": {"shot_size": "huge"}}}, {"keyframes": [{"frame": 99, "position": [0, 0, 0]}]},
    {"keyframes": [{"frame": 0, "rotation": [0, 0, 0, 0]}]},
    {"shot": {"movement": {"type": "follow"}}},  # of a static subject
])
def test_bad_input_is_an_input_error(kwargs):
    with pytest.raises(InputError):
        lenscraft.shoot(**kwargs)


def test_cli_with_only_an_output_folder(tmp_path):
    out = tmp_path / "shot"
    assert main(["shoot", "--out", str(out)]) == 0
    traj = Trajectory.load(out / "trajectory.json")
    data = json.loads((out / "trajectory.json").read_text())
    assert data["format"] == "lenscraft.trajectory" and data["engine"] == "simulator"
    assert traj.n_frames == 61 and traj.subject.class_name == "human"  # a 2 s hold
    assert (out / "preview.png").stat().st_size > 1000
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_cli_flags_and_spec(tmp_path):
    out = tmp_path / "a"
    args = ["shoot", "--out", str(out), "--shot", "CU", "--angle", "low", "--view", "threeQuarterFrontLeft",
            "--framing", "left", "--movement", "arcRight", "--speed", "constant", "--subject", "car",
            "--subject-size", "2", "1.6", "4.8", "--subject-motion", "static", "--frames", "20", "--fps", "25"]
    assert main(args) == 0
    traj = Trajectory.load(out / "trajectory.json")
    assert traj.n_frames == 20 and traj.fps == 25.0
    np.testing.assert_allclose(traj.subject.size[0], [2, 1.6, 4.8])
    assert traj.shot["movement"] == {"type": "arcRight", "speed": "constant"}
    spec = tmp_path / "s.json"
    spec.write_text(json.dumps({"initial": {"shot_size": "MS"}, "movement": {"type": "dollyIn"},
                                "subject": {"class": "human", "motion": "linear"}}))
    assert main(["shoot", "--spec", str(spec), "--end-shot", "CU", "--out", str(tmp_path / "b")]) == 0
    traj = Trajectory.load(tmp_path / "b" / "trajectory.json")
    assert traj.shot["final"] == {"shot_size": "closeUp"} and traj.subject.class_name == "human"


@pytest.mark.parametrize("args, words", [
    (["--shot", "banana"], ["shot_size", "closeUp"]),
    (["--movement", "warp"], ["type", "dollyIn"]),
    (["--frames", "1"], ["frames"]),
    (["--fps", "0"], ["fps"]),
    (["--fps", "nan"], ["fps"]),
    (["--subject-size", "1", "-1", "1"], ["subject-size"]),
    (["--subject", "dragon"], ["dragon", "human"]),
    (["--movement", "dollyIn", "--shot", "CU", "--end-shot", "LS"], ["movement.type", "final.shot_size"]),
    (["--subject-motion", "teleport"], ["motion"]),
])
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, words):
    out = tmp_path / "x"
    assert main(["shoot", "--out", str(out)] + args) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err
    assert not out.exists() or not any(out.iterdir())


def test_cli_export_and_keyframes(tmp_path):
    kf = tmp_path / "k.json"
    kf.write_text(json.dumps([{"frame": 5, "position": [0.5, 1.2, 2.5]}]))
    out = tmp_path / "e"
    assert main(["shoot", "--out", str(out), "--keyframes", str(kf), "--export", "gltf"]) == 0
    np.testing.assert_allclose(Trajectory.load(out / "trajectory.json").position[5], [0.5, 1.2, 2.5])
    assert any(p.suffix == ".glb" for p in out.iterdir())
