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
    if spec.frames is not None:
        assert traj.n_frames == spec.frames
    assert traj.fps == spec.fps
    if spec.segments is not None:  # v2: the segments asked, as long as their moves take
        resolved = traj.extra["shot_resolved"]["segments"]
        assert len(traj.segments) == len(resolved) == len(spec.segments)
        total = sum(s["duration_s"] for s in resolved)
        assert traj.n_frames == round(spec.fps * total) + 1
        assert [s["cut"] for s in traj.segments] == [seg.cut for seg in spec.segments]
        for seg, got in zip(spec.segments, resolved):
            names = seg.movement.names() or ("static",)
            want = list(names) if len(names) > 1 else names[0]
            assert got["movement"]["type"] == want
        return
    measured = inspect_trajectory(traj).shot
    for field in ("camera_angle", "shot_size", "subject_view"):
        asked = spec.get("initial", field)
        if asked is not None:
            assert measured["initial"][field] == asked, field
    if spec.movement.type is not None:
        assert measured["movement"]["type"] == spec.movement.type
