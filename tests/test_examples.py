"""Every spec in examples/ (the README points at them) films and reads back as asked."""

from pathlib import Path

import pytest

import lenscraft
from lenscraft.inspect import inspect_trajectory
from lenscraft.language.schema import load_spec

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.*"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_spec_films_what_it_asks(path):
    spec = load_spec(path)
    traj = lenscraft.shoot(path)
    assert traj.n_frames == spec.frames and traj.fps == spec.fps
    measured = inspect_trajectory(traj).shot
    for field in ("camera_angle", "shot_size", "subject_view"):
        asked = spec.get("initial", field)
        if asked is not None:
            assert measured["initial"][field] == asked, field
    if spec.movement.type is not None:
        assert measured["movement"]["type"] == spec.movement.type
