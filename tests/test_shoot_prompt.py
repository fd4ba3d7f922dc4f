"""Prompt -> translator -> compiler -> simulator, as `lenscraft shoot "PROMPT"` runs it."""

import json
import warnings

import pytest

import lenscraft
from lenscraft.cli import main
from lenscraft.language.schema import parse_shot
from lenscraft.simulate import compile_shot


def test_a_contradiction_names_both_fields():
    with pytest.raises(lenscraft.InputError, match="final.camera_angle") as err:
        compile_shot(parse_shot({"initial": {"camera_angle": "eye"}, "movement": {"type": "dollyIn"},
                                 "final": {"camera_angle": "low"}}))
    assert "movement.type" in str(err.value)


def test_prompt_shot_records_the_reading_used(tmp_path):
    prompt = "start wide, then slowly push in to a low-angle close-up"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = lenscraft.shoot(prompt=prompt)
    tr = traj.extra["translation"]
    assert traj.extra["prompt"] == prompt
    assert tr["rank"] >= 1 and 0 < tr["probability"] <= 1
    assert traj.shot == tr["shot"]
    compile_shot(parse_shot(traj.shot))  # what was filmed is a valid description


def test_explicit_flags_win_over_the_prompt(tmp_path):
    out = tmp_path / "o"
    code = main(["shoot", "a slow push in on the hero", "--shot", "fullShot", "--out", str(out)])
    assert code == 0
    data = json.loads((out / "trajectory.json").read_text())
    assert data["shot"]["initial"]["shot_size"] == "fullShot"
    assert data["prompt"] == "a slow push in on the hero"


def test_empty_prompt_is_a_usage_error(tmp_path):
    out = tmp_path / "o"
    assert main(["shoot", "   ", "--out", str(out)]) == 2
    assert not out.exists() or not any(out.iterdir())
