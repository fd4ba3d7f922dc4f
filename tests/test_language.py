import json

import pytest
import yaml

from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V
from lenscraft.language.captions import N_STYLES, all_field_phrases, caption
from lenscraft.language.schema import dump_shot, json_schema, parse_shot, parse_spec


@pytest.mark.parametrize("field,values", list({**V.SETUP_FIELDS, **V.MOVEMENT_FIELDS}.items()))
def test_every_canonical_value_normalizes_to_itself_in_any_case(field, values):
    for v in values:
        assert V.normalize(field, v) == v
        assert V.normalize(field, v.upper()) == v
        assert V.normalize(field, f"  {v.lower()} ") == v


@pytest.mark.parametrize(
    "field,alias,value",
    [("shot_size", "CU", "closeUp"), ("shot_size", "close-up", "closeUp"),
     ("shot_size", "Close Up", "closeUp"), ("shot_size", "ECU", "extremeCloseUp"),
     ("shot_size", "medium_close_up", "mediumCloseUp"), ("type", "push in", "dollyIn"),
     ("type", "Pull-Back", "dollyOut"), ("camera_angle", "bird's eye".replace("'", ""), "birdsEye"),
     ("camera_angle", "eye level", "eye"), ("subject_framing", "centre", "center")],
)
def test_aliases(field, alias, value):
    assert V.normalize(field, alias) == value


def test_unknown_value_names_field_and_allowed_values():
    with pytest.raises(InputError) as err:
        parse_shot({"initial": {"shot_size": "gigantic"}})
    msg = str(err.value)
    assert "initial.shot_size" in msg and "gigantic" in msg and "closeUp" in msg


def test_unknown_key_is_rejected():
    with pytest.raises(InputError, match="shotsize"):
        parse_shot({"initial": {"shotsize": "CU"}})


def test_vocabulary_has_zoom_and_all_reference_movements():
    assert {"zoomIn", "zoomOut", "dollyOutZoomIn", "dutchLeft", "follow"} <= set(V.MOVEMENT_TYPES)
    assert len(V.MOVEMENT_TYPES) == 23 and len(V.HIGH_LEVEL_FIELDS) == 10


def test_json_and_yaml_round_trip(rng):
    for _ in range(200):
        data = {}
        for section, field in V.HIGH_LEVEL_FIELDS:
            if rng.random() < 0.6:
                vals = V.field_values(section, field)
                data.setdefault(section, {})[field] = vals[rng.integers(len(vals))]
        shot = parse_shot(data)
        assert parse_shot(json.loads(dump_shot(shot, "json"))) == shot
        assert parse_shot(yaml.safe_load(dump_shot(shot, "yaml"))) == shot


def test_spec_rejects_bad_scene_values():
    for bad, needle in [({"frames": 1}, "frames"), ({"fps": 0}, "fps"),
                        ({"subject": {"size": [1, -2, 1]}}, "subject.size"),
                        ({"subject": {"motion": "teleport"}}, "motion")]:
        with pytest.raises(InputError, match=needle):
            parse_spec(bad)


def test_json_schema_lists_vocabulary():
    text = json.dumps(json_schema("spec"))
    for v in ("extremeLongShot", "dollyInZoomOut", "threeQuarterBackRight", "outerBottom"):
        assert v in text


def test_phrases_cover_every_value_and_are_unique():
    phrases = all_field_phrases()
    assert len(phrases) == sum(len(V.field_values(s, f)) for s, f in V.HIGH_LEVEL_FIELDS)
    assert len(set(phrases.values())) == len(phrases)


def test_captions_mention_the_requested_values():
    shot = parse_shot({"initial": {"shot_size": "longShot", "camera_angle": "high"},
                       "movement": {"type": "arcLeft", "speed": "constant"},
                       "final": {"shot_size": "closeUp"}})
    texts = {caption(shot, s) for s in range(N_STYLES)}
    assert len(texts) == N_STYLES
    for t in texts:
        assert "long shot" in t and "close-up" in t and "arcs left" in t
