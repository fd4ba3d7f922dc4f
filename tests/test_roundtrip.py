"""Round trip (issue 2, "What must be shown"): 2,000 shot descriptions sampled across the
whole vocabulary (unspecified fields included), static and moving subjects, compiled,
simulated and inspected. The inspector must read back the asked initial shot size, angle,
view and framing in >= 98% of fields and the movement type in >= 95% of shots.

Every miss, grouped by cause: ``python -m lenscraft.inspect.roundtrip`` (docs/inspector.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from lenscraft.inspect import roundtrip  # noqa: E402
from lenscraft.language import vocabulary as V  # noqa: E402

SHOTS = 2000


@pytest.fixture(scope="module")
def trip():
    return roundtrip.run(SHOTS, seed=0)


def test_sample_spans_the_vocabulary(trip):
    assert len(trip.moving) == SHOTS
    assert 0.4 < trip.moving.mean() < 0.6
    for section, field in V.HIGH_LEVEL_FIELDS:
        key = V.field_key(section, field)
        values = V.field_values(section, field)
        seen = set(np.unique(trip.asked[key]))
        needs_motion = {V.MOVEMENT_TYPES.index(m) for m in ("follow", "track")}
        assert seen >= set(range(len(values))) - (needs_motion if key == "movement.type" else set()), key
    assert {"follow", "track"} & {V.MOVEMENT_TYPES[m] for m in trip.asked["movement.type"][trip.moving]}


@pytest.mark.parametrize("field", list(V.SETUP_FIELDS))
def test_initial_setup_reads_back(trip, field):
    key = f"initial.{field}"
    rate = trip.rates()[key]
    assert rate >= 0.98, f"{key}: {100 * rate:.2f}% read back\n{roundtrip.report(trip)}"


def test_initial_setup_pooled(trip):
    rates = trip.rates()
    pooled = np.mean([rates[f"initial.{f}"] for f in V.SETUP_FIELDS])
    assert pooled >= 0.98


def test_movement_type_reads_back(trip):
    rate = trip.rates()["movement.type"]
    assert rate >= 0.95, f"movement.type: {100 * rate:.2f}% read back\n{roundtrip.report(trip)}"


def test_the_preference_only_breaks_ties(trip):
    """Reading the asked shot size among equally fitting ones never changes a size that
    fits worse: where the two readings differ, the blind one had a tie."""
    a, b = trip.reading["shot_size"], trip.blind["shot_size"]
    differ = a != b
    match = trip.blind["shot_size_match"]
    assert np.all(np.take_along_axis(match, a[..., None].clip(0), -1)[..., 0][differ])


def test_deterministic(trip):
    again = roundtrip.run(200, seed=0)
    first = roundtrip.run(200, seed=0)
    assert np.array_equal(again.camera.position, first.camera.position)
    assert np.array_equal(again.reading["movement_type"], first.reading["movement_type"])


@pytest.fixture(scope="module")
def uniform():
    return roundtrip.run_uniform(SHOTS, seed=0)


def test_uniform_movements_read_back(uniform):
    """The dataset's sample (movement types uniform over all 23, 50/50 static / moving
    subjects) is held to the same rates: it has few trivially read static shots."""
    rates = uniform.rates()
    counts = np.bincount(uniform.asked["movement.type"], minlength=len(V.MOVEMENT_TYPES))
    assert counts.min() >= SHOTS // len(V.MOVEMENT_TYPES) - 1
    for f in V.SETUP_FIELDS:
        assert rates[f"initial.{f}"] >= 0.98, f
    assert rates["movement.type"] >= 0.95, (
        f"movement.type: {100 * rates['movement.type']:.2f}%\n{roundtrip.per_movement(uniform)}")


def test_uniform_speed_profiles_read_back(uniform):
    """The speed class reads back on >= 97% of the moving shots of the uniform sample, held
    to the class filmed (an acceleration limit can flatten the drawn profile; the dataset
    labels what was filmed), follow and track left out (they move at their subject's speed)."""
    rate = uniform.rates()["movement.speed"]
    assert uniform.scored("movement.speed").sum() > 0.8 * SHOTS
    assert rate >= 0.97, f"movement.speed: {100 * rate:.2f}%\n{roundtrip.report(uniform)}"


def test_filmed_speed_is_the_asked_one_without_an_acceleration_limit(uniform):
    free = ~np.isfinite(uniform.instruction.max_acceleration)
    drawn = np.asarray(uniform.instruction.codes["movement.speed"])
    assert np.array_equal(uniform.camera.speed_filmed[free], drawn[free])
