"""``lenscraft inspect FILE [--json]`` through the CLI's single error boundary."""

from __future__ import annotations

import json

from test_inspect import T, _trajectory

from lenscraft.cli import main
from lenscraft.language.schema import parse_shot


def test_inspect_json_prints_shot_and_frames(tmp_path, capsys):
    path = _trajectory(True).save(tmp_path / "trajectory.json")
    assert main(["inspect", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"shot", "frames"} <= set(data)
    assert data["shot"]["movement"]["type"] == "dollyIn"
    assert data["shot"]["initial"]["shot_size"] == "closeUp"
    parse_shot(data["shot"])
    assert all(len(v) == T for v in data["frames"].values())


def test_inspect_without_subject_fills_only_movement(tmp_path, capsys):
    path = _trajectory(False).save(tmp_path / "camera.json")
    assert main(["inspect", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["shot"]) == ["movement", "duration_s", "style"]  # what the camera alone shows


def test_inspect_table(tmp_path, capsys):
    path = _trajectory(True).save(tmp_path / "trajectory.json")
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "movement.type" in out and "dollyIn" in out and "closeUp" in out


def test_inspect_bad_files_exit_2(tmp_path, capsys):
    assert main(["inspect", str(tmp_path / "missing.json")]) == 2
    assert "cannot read" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "lenscraft.trajectory", "version": 1, "camera": {"position": [[0, 0, 0]]}}')
    assert main(["inspect", str(bad)]) == 2
    assert "camera.rotation" in capsys.readouterr().err
    bad.write_text("not json")
    assert main(["inspect", str(bad)]) == 2
    assert "not JSON" in capsys.readouterr().err
