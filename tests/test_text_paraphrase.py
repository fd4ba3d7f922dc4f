"""The paraphrase corpus generator: determinism, coverage, family split, no leaks."""

import re

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V
from lenscraft.text import lexicon as L
from lenscraft.text import paraphrase as P


def test_deterministic_by_seed():
    a = P.generate_corpus(300, 7, "train")
    b = P.generate_corpus(300, 7, "train")
    c = P.generate_corpus(300, 8, "train")
    assert a.texts == b.texts and np.array_equal(a.codes, b.codes)
    assert a.texts != c.texts


def test_families_split_train_test():
    assert set(P.TRAIN_FAMILIES).isdisjoint(P.TEST_FAMILIES)
    assert set(P.TRAIN_FAMILIES) | set(P.TEST_FAMILIES) == set(P.FAMILIES)
    assert set(P.generate_corpus(500, 0, "train").family) <= set(P.TRAIN_FAMILIES)
    assert set(P.generate_corpus(500, 0, "test").family) == set(P.TEST_FAMILIES)
    with pytest.raises(InputError, match="split"):
        P.generate_corpus(3, 0, "valid")


@pytest.mark.parametrize("table,fields", [
    (L.SHOT_NP, V.SHOT_SIZES), (L.SHOT_BARE, V.SHOT_SIZES), (L.ANGLE_ADV, V.CAMERA_ANGLES),
    (L.ANGLE_MOD, V.CAMERA_ANGLES), (L.ANGLE_NP, V.CAMERA_ANGLES), (L.VIEW_ADV, V.SUBJECT_VIEWS),
    (L.FRAMING_ADV, V.SUBJECT_FRAMINGS), (L.MOVE_VP, V.MOVEMENT_TYPES),
    (L.SPEED_ADV, V.MOVEMENT_SPEEDS),
])
def test_at_least_five_phrasings_per_value(table, fields):
    assert set(table) == set(fields)
    for value, forms in table.items():
        assert len(set(forms)) >= 5, value


def test_codes_valid_and_partial():
    codes = P.sample_codes(5000, np.random.default_rng(0))
    sizes = np.array([len(v) for v in P.FIELD_VALUES])
    assert np.all((codes >= -1) & (codes < sizes))
    assert 0.01 < np.mean((codes < 0).all(1)) < 0.08   # some prompts have no camera content
    assert np.all(codes[:, 5][codes[:, 4] < 0] < 0)     # a speed comes with a movement
    assert np.mean(codes >= 0) < 0.5                    # partial descriptions dominate


def _forms(table, value, o="", p=""):
    return [f.replace("{o}", o).replace("{p}", p).lower() for f in table[value]]


def test_every_mentioned_movement_is_in_the_text():
    """Without noise, each specified movement value shows up in one of its conjugations."""
    for split in ("train", "test"):
        corpus = P.generate_corpus(600, 3, split, noise=False)
        for text, codes in zip(corpus.texts, corpus.codes):
            if codes[4] < 0:
                continue
            value = V.MOVEMENT_TYPES[codes[4]]
            heads = {P._conjugate(vp.split(" {")[0], form).split(" ")[0].lower()
                     for vp in L.MOVE_VP[value] for form in ("base", "third", "gerund")}
            assert any(re.search(rf"\b{h}\b", text.lower()) for h in heads), (text, value)


def test_order_families_put_both_setups_in_text():
    corpus = P.generate_corpus(800, 4, "test", noise=False)
    for text, codes in zip(corpus.texts, corpus.codes):
        for section_cols in (range(4), range(6, 10)):
            if any(codes[c] >= 0 for c in section_cols) and codes[1] >= 0:
                shot = V.SHOT_SIZES[codes[1]]
                forms = _forms(L.SHOT_NP, shot) + _forms(L.SHOT_BARE, shot)
                nouns = [f.split(" ", 1)[-1] for f in forms]
                assert any(n in text.lower() for n in nouns + forms), (text, shot)


CAMERA_WORDS = {"left", "right", "front", "back", "behind", "close", "wide", "low", "high", "up",
                "down", "top", "bottom", "center", "pan", "tilt", "zoom", "track", "follow", "shot",
                "angle", "camera", "frame", "still", "slowly", "fast", "around", "turn", "above",
                "below", "overhead", "push", "pull", "orbit", "circle", "roll", "side", "full",
                "medium", "long", "tight", "level", "eye"}


def test_distractor_text_has_no_camera_words():
    texts = [o for o, _ in L.SUBJECTS] + L.SETTINGS + L.ACTIONS + L.MOODS
    for t in texts:
        words = set(re.findall(r"[a-z]+", t.lower()))
        assert not words & CAMERA_WORDS, (t, words & CAMERA_WORDS)


def test_empty_shots_are_scene_text_only():
    corpus = P.generate_corpus(2000, 5, "train")
    empty = [t for t, c in zip(corpus.texts, corpus.codes) if (c < 0).all()]
    assert empty
    for t in empty:
        assert not set(re.findall(r"[a-z]+", t.lower())) & CAMERA_WORDS, t


def test_misspell_changes_few_letters(rng):
    text = "push in slowly toward the knight standing in the misty forest"
    out = P.misspell(text, rng, rate=1.0, most=2)
    diff = [a != b for a, b in zip(text.split(), out.split())]
    assert len(out.split()) == len(text.split()) and 1 <= sum(diff) <= 2


def test_conjugation():
    assert P._conjugate("push in", "third") == "pushes in"
    assert P._conjugate("dolly out", "third") == "dollies out"
    assert P._conjugate("pan left", "gerund") == "panning left"
    assert P._conjugate("move in on it", "gerund") == "moving in on it"
    assert P._conjugate("do a dolly zoom", "third") == "does a dolly zoom"


def test_caption_corpus_matches_captions():
    from lenscraft.language import captions
    from lenscraft.language.schema import Shot

    a, b = P.caption_corpus(60, 0), P.caption_corpus(60, 0)
    assert a.texts == b.texts and len(a.texts) == 60
    assert np.all((a.codes >= 0).any(1))
    for i, (t, c) in enumerate(zip(a.texts, a.codes)):
        assert t == captions.caption(Shot.from_fields(P.codes_to_fields(c)), i % captions.N_STYLES)


def test_held_out_test_set_is_pinned():
    """Train-grammar changes must leave the held-out test prompts exactly as they were
    (the 1,000 prompts, seed 1, that `lenscraft translator evaluate` scores)."""
    from lenscraft.text.training import _texts_hash

    corpus = P.generate_corpus(1000, 1, "test")
    assert _texts_hash(corpus.texts) == "ab382dad79236b9a"
    assert int(corpus.codes.sum()) == 9137


# connectives of the test families, which no train pattern may use
TEST_CONNECTIVES = ("at the start", "by the end", "wrap", "let the camera", "please",
                    "transition", "should begin", "end as", "after starting", "after opening",
                    "last,", "to get there", "over to", "then {move}[ {speed}]. ")


def test_train_patterns_avoid_test_connectives():
    for fam in P.TRAIN_FAMILIES:
        assert P.FAMILIES[fam], fam
        for pat in P.FAMILIES[fam]:
            low = pat.lower()
            assert not [c for c in TEST_CONNECTIVES if c in low], (fam, pat)
    for marker in P._START_POST + P._END_POST + P._START_VERB + P._END_VERB + P._START_LEAD + P._END_LEAD:
        assert not [c for c in TEST_CONNECTIVES if c in marker.lower()], marker


def test_marker_patterns_are_fixed():
    """The marker families (mixed_markers draws its pairs from a fixed generator) are the
    same at every import: the corpus, hence the weights, stay reproducible."""
    again = P._marker_patterns()
    for fam, pats in again.items():
        assert pats == P.FAMILIES[fam]


# --- v2 corpus -------------------------------------------------------------------------------


def test_v2_corpus_deterministic_and_split():
    a = P.generate_v2_corpus(200, 7, "test")
    b = P.generate_v2_corpus(200, 7, "test")
    assert a.texts == b.texts and a.truth == b.truth
    assert a.texts != P.generate_v2_corpus(200, 8, "test").texts
    assert set(P.V2_TRAIN_FAMILIES).isdisjoint(P.V2_TEST_FAMILIES)
    assert set(a.family) == set(P.V2_TEST_FAMILIES)
    assert set(P.generate_v2_corpus(300, 0, "train").family) == set(P.V2_TRAIN_FAMILIES)
    with pytest.raises(InputError, match="split"):
        P.generate_v2_corpus(3, 0, "valid")
    with pytest.raises(InputError, match="family"):
        P.render_v2(a.truth[0], "nope", np.random.default_rng(0))


def test_v2_truths_are_valid_shots():
    """Every sampled truth is a §6 shot the schema accepts: one name per axis, static
    alone, the first segment no cut; the subject noun is in the text."""
    from lenscraft.language.schema import parse_spec

    corpus = P.generate_v2_corpus(400, 2, "train", noise=False)
    for text, t in zip(corpus.texts, corpus.truth):
        segs = []
        for s in t["segments"]:
            mv = {"type": s["moves"] if len(s["moves"]) > 1 else s["moves"][0]}
            if s["pace"]:
                mv["pace"] = s["pace"]
            if s["amount"]:
                mv["amount"] = s["amount"]
            seg = {"movement": mv, "cut": s["cut"]}
            if s["duration_s"]:
                seg["duration_s"] = s["duration_s"]
            segs.append(seg)
        assert not segs[0]["cut"]
        parse_spec({"segments": segs, "style": t["style"], "duration_s": t["duration_s"]})
        if t["subject"]["noun"]:
            assert t["subject"]["noun"].lower() in text.lower(), text


def test_v2_test_connectives_not_in_train_families():
    """The held-out families' sequence markers and concurrency frames are not any train
    family's."""
    train = {m for f in P.V2_TRAIN_FAMILIES for m in P.V2_FAMILIES[f]["seq"] + P.V2_FAMILIES[f]["conc"]}
    for f in P.V2_TEST_FAMILIES:
        for m in P.V2_FAMILIES[f]["seq"] + P.V2_FAMILIES[f]["conc"]:
            assert m not in train, (f, m)
