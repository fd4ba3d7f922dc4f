"""Random documents, valid and not, raise only LensCraft's own errors.

* Spec documents (v1 and v2 fields, mostly well-formed, with hostile values mixed in)
  through ``lenscraft.shoot``: a ``Trajectory`` or a ``LensCraftError``, nothing else.
* Trajectory documents (a valid file, then a few random mutations) through
  ``Trajectory.from_dict`` and, when accepted, ``inspect_trajectory`` and an export to a
  random format: again only ``LensCraftError``; an accepted trajectory is finite and
  within the validator's limits.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import lenscraft
from lenscraft.errors import LensCraftError
from lenscraft.formats import EXPORT_FORMATS, export
from lenscraft.inspect import inspect_trajectory
from lenscraft.language import vocabulary as V
from lenscraft.language.schema import json_schema
from lenscraft.subject.classes import SUBJECT_CLASSES
from lenscraft.trajectory import (
    FOCAL_RANGE_MM,
    MAX_DISTANCE_M,
    MAX_FRAMES,
    SUBJECT_SIZE_RANGE_M,
    Trajectory,
)

# every movement name the schema takes (v2 adds compound and zoom moves to V.MOVEMENT_TYPES)
_MOVES = json_schema("spec")["$defs"]["Movement"]["properties"]["type"]["anyOf"][0]["enum"]

junk = st.one_of(
    st.none(), st.booleans(), st.text(max_size=8), st.integers(-10**12, 10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.lists(st.integers(-3, 3), max_size=4),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)
number = st.one_of(
    st.floats(-1e3, 1e3), st.sampled_from([0.0, -1.0, 1e-300, 1e300, math.inf, -math.inf, math.nan]),
    st.integers(-10, 10),
)


def spec_documents(hostile: bool):
    """Spec documents; ``hostile`` mixes junk of any type into any field (1 in 6) and
    draws edge numbers (0, -1, 1e-300, 1e300, inf, NaN), else the values are in range."""
    num = number if hostile else st.floats(0.05, 50.0)

    def maybe(strategy):
        return st.one_of(*([strategy] * 5), junk) if hostile else strategy

    setup = st.fixed_dictionaries({}, optional={
        "camera_angle": maybe(st.sampled_from(V.CAMERA_ANGLES)),
        "shot_size": maybe(st.sampled_from(V.SHOT_SIZES)),
        "subject_view": maybe(st.sampled_from(V.SUBJECT_VIEWS)),
        "subject_framing": maybe(st.sampled_from(V.SUBJECT_FRAMINGS)),
    })
    amount = st.one_of(
        st.sampled_from(V.AMOUNT_WORDS),
        st.fixed_dictionaries({}, optional={k: num for k in V.AMOUNT_KEYS}),
    )
    movement = st.fixed_dictionaries({}, optional={
        "type": maybe(st.one_of(st.sampled_from(_MOVES),
                                st.lists(st.sampled_from(_MOVES), min_size=1, max_size=3))),
        "speed": maybe(st.sampled_from(V.MOVEMENT_SPEEDS)),
        "pace": maybe(st.sampled_from(V.PACES)),
        "amount": maybe(amount),
    })
    duration = maybe(st.one_of(st.floats(0.2, 4.0), num) if hostile else st.floats(0.2, 4.0))
    segment = st.fixed_dictionaries({"movement": maybe(movement)}, optional={
        "duration_s": duration,
        "final": maybe(setup),
        "initial": maybe(setup),
        "cut": maybe(st.booleans()),
        "style": maybe(st.sampled_from(V.STYLES)),
    })
    subject = st.fixed_dictionaries({}, optional={
        "class": maybe(st.sampled_from(sorted(SUBJECT_CLASSES))),
        "size": maybe(st.lists(st.one_of(st.floats(0.01, 5.0), num), min_size=3, max_size=3)),
        "motion": maybe(st.sampled_from(V.SUBJECT_MOTIONS)),
        "position": maybe(st.lists(st.floats(-20, 20) if not hostile else num, min_size=3, max_size=3)),
        "yaw": maybe(st.floats(-7, 7) if not hostile else num),
        "speed_mps": maybe(st.floats(0, 3) if not hostile else num),
    })
    # frames stay small or just past the limit: the fuzz test must not allocate gigabytes
    frames = st.one_of(st.none(), st.integers(2, 90))
    if hostile:
        frames = maybe(st.one_of(st.integers(-3, 90), st.just(MAX_FRAMES + 1)))
    common = {
        "initial": maybe(setup),
        "style": maybe(st.sampled_from(V.STYLES)),
        "duration_s": duration,
        "subject": maybe(subject),
        "frames": frames,
        "fps": maybe(st.one_of(st.floats(1.0, 120.0), num) if hostile else st.floats(10.0, 60.0)),
    }
    v1 = {"movement": maybe(movement), "final": maybe(setup)}
    v2 = {"segments": maybe(st.lists(segment, min_size=1 if not hostile else 0, max_size=3))}
    if hostile:  # any mix of v1 and v2 keys, and keys the schema does not know
        return st.fixed_dictionaries({}, optional={**common, **v1, **v2, "extra_key": junk})
    return st.one_of(st.fixed_dictionaries({}, optional={**common, **v1}),
                     st.fixed_dictionaries({}, optional={**common, **v2}))


specs = st.one_of(spec_documents(False), spec_documents(False), spec_documents(True))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(doc=specs, seed=st.integers(0, 2**16))
def test_random_specs_through_shoot_raise_only_lenscraft_errors(doc, seed):
    try:
        traj = lenscraft.shoot(copy.deepcopy(doc), seed=seed)
    except LensCraftError as err:
        event(f"refused: {type(err).__name__}")
        return
    event("filmed")
    assert isinstance(traj, Trajectory)
    assert 2 <= traj.n_frames <= MAX_FRAMES
    assert np.all(np.isfinite(traj.position)) and np.abs(traj.position).max() <= MAX_DISTANCE_M


def _valid_doc(draw) -> dict:
    t = draw(st.integers(2, 40))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    q = rng.normal(size=(t, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    doc = {
        "format": "lenscraft.trajectory", "version": 1, "fps": draw(st.sampled_from([24.0, 30.0, 60.0])),
        "camera": {
            "position": (rng.normal(size=(t, 3)) * 5 + [0, 1.6, 5]).tolist(),
            "rotation": q.tolist(),
            "focal_length_mm": rng.uniform(12, 200, t).tolist(),
            "sensor_mm": [36.0, 20.25],
        },
        "engine": "fuzz",
    }
    if draw(st.booleans()):
        doc["subject"] = {
            "class": draw(st.sampled_from(sorted(SUBJECT_CLASSES))),
            "center": (rng.normal(size=(t, 3)) * 0.5).tolist(),
            "size": rng.uniform(0.1, 3.0, 3).tolist(),
            "yaw": rng.uniform(-3, 3, t).tolist(),
            "attention_box": {"center": [0.0, 0.5, 0.0], "size": [0.3, 0.3, 0.3]},
        }
    return doc


_PATHS = [("fps",), ("camera",), ("camera", "position"), ("camera", "rotation"),
          ("camera", "focal_length_mm"), ("camera", "sensor_mm"), ("subject",),
          ("subject", "center"), ("subject", "size"), ("subject", "yaw"), ("subject", "class"),
          ("subject", "attention_box"), ("shot",), ("engine",), ("segments",), ("version",)]


@st.composite
def trajectory_docs(draw):
    doc = _valid_doc(draw)
    for _ in range(draw(st.integers(0, 3))):
        path = draw(st.sampled_from(_PATHS))
        parent = doc
        for key in path[:-1]:
            parent = parent.get(key) if isinstance(parent, dict) else None
        if not isinstance(parent, dict):
            continue
        key = path[-1]
        how = draw(st.sampled_from(["junk", "drop", "truncate", "entry", "scale"]))
        value = parent.get(key)
        if how == "junk":
            parent[key] = draw(junk)
        elif how == "drop":
            parent.pop(key, None)
        elif how == "truncate" and isinstance(value, list):
            parent[key] = value[: draw(st.integers(0, max(0, len(value) - 1)))]
        elif how == "entry" and isinstance(value, list) and value:
            i = draw(st.integers(0, len(value) - 1))
            value[i] = draw(st.one_of(junk, st.lists(number, min_size=1, max_size=5), number))
        elif how == "scale" and isinstance(value, list):
            factor = draw(st.sampled_from([0.0, -1.0, 1e-300, 1e300, 1e6, math.nan]))
            parent[key] = (np.asarray(value, float) * factor).tolist() if _numeric(value) else value
    return doc


def _numeric(value) -> bool:
    try:
        np.asarray(value, float)
        return True
    except (TypeError, ValueError):
        return False


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz_exports")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(doc=trajectory_docs(), fmt=st.sampled_from(EXPORT_FORMATS))
def test_random_trajectory_documents_raise_only_lenscraft_errors(doc, fmt, out_dir):
    try:
        traj = Trajectory.from_dict(doc)
    except LensCraftError:
        event("refused")
        return
    event("accepted")
    assert 2 <= traj.n_frames <= MAX_FRAMES
    assert np.abs(traj.position).max() <= MAX_DISTANCE_M
    assert FOCAL_RANGE_MM[0] <= traj.focal_length_mm.min() <= traj.focal_length_mm.max() <= FOCAL_RANGE_MM[1]
    np.testing.assert_allclose(np.linalg.norm(traj.rotation, axis=1), 1.0, atol=1e-9)
    if traj.subject is not None:
        assert traj.subject.n_frames == traj.n_frames
        assert SUBJECT_SIZE_RANGE_M[0] <= traj.subject.size.min()
    try:
        reading = inspect_trajectory(traj)
        assert reading is not None
        export(traj, fmt, out_dir / f"fuzz_{fmt}{'' if fmt == 'colmap' else '.out'}")
    except LensCraftError:
        pass
