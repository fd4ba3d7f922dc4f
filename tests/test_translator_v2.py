"""Translator v2 (issue 14): sequences, compound moves, pace / amount / duration / style,
cuts, the subject from the words, the unsupported list, bad input, the CLI and shoot."""

import json
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V
from lenscraft.language.schema import parse_spec
from lenscraft.subject.classes import SUBJECT_CLASSES
from lenscraft.text import lexicon as L
from lenscraft.text.paraphrase import _conjugate, generate_v2_corpus
from lenscraft.text.translator import MAX_TOP_K, translate

THIRDPARTY = Path(__file__).resolve().parents[2] / "shared" / "thirdparty"


def _first(prompt, k=1):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return translate(prompt, top_k=k)[0]


def _sets(spec):
    out = []
    segs = spec.get("segments") or ([{"movement": spec["movement"]}] if spec.get("movement") else [])
    for seg in segs:
        t = seg["movement"].get("type")
        out.append(frozenset([t] if isinstance(t, str) else (t or ())))
    return out


#: one unambiguous imperative phrase per movement name (from the lexicon the corpus uses)
_VP = {n: [f for f in L.MOVE_VP_V2[n] if "{o}" not in f] or [L.MOVE_VP_V2[n][0].replace(" {o}", "")]
       for n in V.MOVEMENT_TYPES if n in L.MOVE_VP_V2}
_SINGLE = [n for n in _VP if n not in ("dollyOutZoomIn", "dollyInZoomOut")]


def test_beats_keep_their_order(rng):
    """Sampled chains of 2-4 moves joined by sequence markers read back as segments in the
    same order, one per beat."""
    seqs = [", then ", ". After that, ", ", and finally ", "; next, ", ". Then "]
    for _ in range(150):
        names = [str(rng.choice(_SINGLE)) for _ in range(int(rng.integers(2, 5)))]
        text = str(rng.choice(_VP[names[0]]))
        for n in names[1:]:
            text += str(rng.choice(seqs)) + str(rng.choice(_VP[n]))
        spec = _first(text).spec
        assert _sets(spec) == [frozenset([n]) for n in names], (text, spec)


def test_followed_by_and_before_take_gerunds(rng):
    for _ in range(60):
        a, b = (str(x) for x in rng.choice(_SINGLE, 2))
        for marker in (", followed by ", " before "):
            text = f"The camera {_conjugate(str(rng.choice(_VP[a])), 'third')}{marker}" \
                   f"{_conjugate(str(rng.choice(_VP[b])), 'gerund')}."
            assert _sets(_first(text).spec) == [frozenset([a]), frozenset([b])], text


def _axes(n):
    return {a for a, _ in V.MOVEMENT_AXIS[n]}


def test_concurrent_moves_make_one_compound_segment(rng):
    """"A while B-ing", "A and B", "A as you B", "A, B-ing at the same time": one segment
    whose movement.type is the list of both names."""
    frames = ("{A} while {Bing}", "{A} and {B}", "{A} as you {B}", "{A}, {Bing} at the same time",
              "{A} and simultaneously {B}")
    pool = [n for n in _SINGLE if n not in ("static", "follow", "track")]
    for _ in range(150):
        a = str(rng.choice(pool))
        b = str(rng.choice([n for n in pool if not _axes(n) & _axes(a)
                            and {a, n} not in ({"dollyOut", "zoomIn"}, {"dollyIn", "zoomOut"})]))
        va, vb = str(rng.choice(_VP[a])), str(rng.choice(_VP[b]))
        text = str(rng.choice(frames)).format(A=va, B=vb, Bing=_conjugate(vb, "gerund"))
        spec = _first(text).spec
        assert _sets(spec) == [frozenset([a, b])], (text, spec)
        assert isinstance(spec["segments"][0]["movement"]["type"], list)


def test_dolly_out_while_zooming_in_is_a_dolly_zoom():
    for text in ("dolly out while zooming in", "pull back and zoom in at the same time"):
        assert _sets(_first(text).spec) == [frozenset(["dollyOutZoomIn"])]


def test_v1_readings_keep_the_v1_form():
    """A prompt v1 can say gives a v1 ``Shot`` (movement / final), so v1 consumers work."""
    c = _first("push in from a wide shot to a close-up")
    assert not c.shot.is_v2 and c.shot.get("movement", "type") == "dollyIn"
    assert c.shot.get("final", "shot_size") == "closeUp"
    assert c.spec["segments"][0]["movement"]["type"] == "dollyIn"  # the §6 spec: segments
    assert _first("push in slowly, then pan left").shot.is_v2


def test_issue_prompts():
    c = _first("slowly orbit around the car at a low angle")
    seg = c.spec["segments"][0]["movement"]
    assert c.spec["subject"]["class"] == "car" and seg["type"] == "arcLeft"
    assert seg["pace"] == "slow" and "speed" not in seg  # "slowly" is a pace, not fastToSlow
    assert c.spec["initial"] == {"camera_angle": "low"}
    c = _first("push in on the dog while panning left, for four seconds")
    assert c.spec["subject"]["class"] == "dog"
    assert _sets(c.spec) == [frozenset(["dollyIn", "panLeft"])]
    assert c.spec["segments"][0]["duration_s"] == 4.0
    c = _first("over the shoulder shot")
    assert c.unsupported == ("over the shoulder",)


@pytest.mark.parametrize("text,key,value", [
    ("pan left 30 degrees", "amount", {"angle_deg": 30.0}),
    ("zoom in 2x", "amount", {"zoom_ratio": 2.0}),
    ("push in three feet", "amount", {"distance_m": pytest.approx(0.9144)}),
    ("orbit a quarter turn to the right", "amount", {"angle_deg": 90.0}),
    ("tilt up slightly", "amount", "slight"),
    ("crane up a lot", "amount", "large"),
    ("orbit all the way around the statue", "amount", "full"),
    ("pan right quickly", "pace", "fast"),
    ("push in gently", "pace", "slow"),
    ("truck left at a moderate pace", "pace", "normal"),
    ("whip pan right", "pace", "fast"),
])
def test_amount_and_pace_phrasings(text, key, value):
    mv = _first(text).spec["segments"][0]["movement"]
    assert mv[key] == value, (text, mv)


@pytest.mark.parametrize("text,seg_durations,total", [
    ("push in for two and a half seconds", [2.5], None),
    ("pan left over 3 s, then hold for a second", [3.0, 1.0], None),
    ("a 10 second shot: tilt up", [None], 10.0),
    ("dolly out, then pan right. The whole shot lasts 8 seconds.", [None, None], 8.0),
])
def test_durations(text, seg_durations, total):
    spec = _first(text).spec
    assert [s.get("duration_s") for s in spec["segments"]] == seg_durations, spec
    assert spec.get("duration_s") == total


@pytest.mark.parametrize("style,words", [(s, w) for s, ws in L.STYLE_PHRASES.items() for w in ws])
def test_style_words(style, words):
    spec = _first(f"pan left, {words}").spec
    assert spec.get("style") == style, spec


def test_cut_starts_a_new_shot_from_its_own_setup():
    spec = _first("Push in on the woman, then cut to a close-up from behind and pan left.").spec
    assert _sets(spec) == [frozenset(["dollyIn"]), frozenset(["panLeft"])]
    second = spec["segments"][1]
    assert second["cut"] is True
    assert second["initial"] == {"shot_size": "closeUp", "subject_view": "back"}
    # a cut first in the prompt still has a first segment to cut from
    spec = _first("Start on a wide shot, then smash cut to an extreme close-up").spec
    assert len(spec["segments"]) == 2 and spec["segments"][1]["cut"] is True
    assert "cut" not in spec["segments"][0]
    parse_spec(spec)


@pytest.mark.parametrize("cls", list(L.SUBJECT_WORDS))
def test_subject_synonyms(cls):
    """Every word of the synonym table names its class, whatever the camera does."""
    for word in L.SUBJECT_WORDS[cls]:
        c = _first(f"slowly push in on the {word}")
        assert c.spec.get("subject", {}).get("class") == cls, (word, c.spec)
        assert _sets(c.spec) == [frozenset(["dollyIn"])]


def test_issue_synonyms_and_classes():
    expect = {"actor": "human", "woman": "human", "man": "human", "person": "human",
              "puppy": "dog", "skyscraper": "building", "SUV": "car", "sedan": "car"}
    for word, cls in expect.items():
        assert _first(f"orbit around the {word}").spec["subject"]["class"] == cls
    assert set(L.SUBJECT_WORDS) == set(SUBJECT_CLASSES)


@pytest.mark.parametrize("word", list(L.SUBJECT_SIZE_WORDS))
def test_size_words_scale_the_class_prior(word):
    spec = _first(f"track alongside the {word} horse").spec
    prior = np.array(SUBJECT_CLASSES["horse"].size)
    np.testing.assert_allclose(spec["subject"]["size"], prior * L.SUBJECT_SIZE_WORDS[word], rtol=1e-3)


@pytest.mark.parametrize("text,motion", [
    ("the man walks as the camera pans left", "linear"),
    ("a dog running through a field, track alongside it", "linear"),
    ("the car drives down the road while we follow it", "linear"),
    ("the car circles as the camera cranes up", "circular"),
    ("the puppy runs in circles; crane up", "circular"),
    ("the cyclist zigzags, pan right", "zigzag"),
    ("the woman stands still while the camera orbits her", "static"),
])
def test_subject_motion_words(text, motion):
    spec = _first(text).spec
    assert spec["subject"]["motion"] == motion, spec
    # the subject's verbs are not camera moves
    assert all(n in V.MOVEMENT_TYPES for s in _sets(spec) for n in s) and _sets(spec), spec


def test_subject_verbs_are_not_camera_moves():
    spec = _first("As the character moves right, the camera trucks left").spec
    assert _sets(spec) == [frozenset(["truckLeft"])]
    assert spec["subject"] == {"class": "human", "motion": "linear"}


def test_follow_implies_a_moving_subject():
    c = _first("follow the dog")
    assert c.spec["subject"] == {"class": "dog", "motion": "linear"}
    assert any("linear" in n for n in c.notes)


def test_unknown_noun_stays_open_with_a_note():
    with pytest.warns(UserWarning, match="unknown subject 'robot'"):
        c = translate("orbit slowly around the robot", top_k=1)[0]
    assert "class" not in c.spec.get("subject", {})
    assert any("robot" in n for n in c.notes)
    parse_spec(c.spec)


@pytest.mark.parametrize("phrase", list(L.NEGATIVE_PHRASES) + [
    "over-the-shoulder", "rack focus to her face", "a two shot of the couple",
    "the man walks his dog"])
def test_unsupported_phrases_are_listed(phrase):
    c = _first(f"Push in slowly, {phrase}.")
    assert c.unsupported, (phrase, c)
    assert all(p in " ".join(phrase.lower().replace("-", " ").split()) or " and " in p
               for p in c.unsupported), c.unsupported
    assert _sets(c.spec) == [frozenset(["dollyIn"])]  # the rest is still read


def test_prompts_without_unsupported_parts_list_none():
    corpus = generate_v2_corpus(200, 3, "test")
    clean = [t for t, tr in zip(corpus.texts, corpus.truth) if not tr["unsupported"]]
    flagged = [t for t in clean if _first(t).unsupported]
    assert len(flagged) <= 0.02 * len(clean), flagged


def test_held_out_v2_families_meet_the_targets():
    """Issue 14's targets on prompts of the held-out v2 template families."""
    from lenscraft.text.training import evaluate_v2

    corpus = generate_v2_corpus(200, 1, "test")

    def one(text):
        c = _first(text)
        return c.spec, list(c.unsupported)

    m = evaluate_v2(one, corpus)["metrics"]
    assert m["segment_count"] >= 90 and m["movement_sets"] >= 85 and m["subject_class"] >= 95
    assert m["pace"] >= 90 and m["duration"] >= 90 and m["style"] >= 90
    assert m["unsupported_flagged"] >= 90 and m["parses"] == 100


def test_every_candidate_is_a_valid_spec(rng):
    corpus = generate_v2_corpus(60, 4, "train")
    for text in corpus.texts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cands = translate(text, top_k=5)
        assert len(cands) == 5
        for c in cands:
            shot = parse_spec(c.spec).shot()
            assert shot.segment_list() == c.shot.segment_list() and shot.initial == c.shot.initial
            assert c.shot.is_v2 == shot.is_v2 or len(shot.segment_list()) == 1


_REAL = {  # file -> the movement sets each caption says, in order
    "et/caption/2011_F_EuMeT2wBo_00014_00001.txt": [["truckRight", "dollyIn"]],
    "et/caption/2011_KAeAqaA0Llg_00005_00001.txt": [["truckLeft"]],
    "et/caption/2011_MCkKihQrNA4_00014_00000.txt": [["truckRight"], ["static"]],
    "datadop/text_rgbd_case1_caption.json": [["truckRight", "panLeft"], ["truckRight", "dollyIn"], ["static"]],
    "datadop/text_rgbd_case2_caption.json": [["static"], ["truckLeft", "dollyIn"], ["static"]],
    "datadop/text_rgbd_case3_caption.json": [["dollyIn"]],
}
_REAL_LINES = {
    "datadop/text_directorial_cases.txt": [
        [["static"], ["pedestalDown"], ["tiltUp"], ["static"]],
        [["static"], ["truckLeft", "dollyIn"], ["static"]],
        [["dutchRight"], ["dollyIn"]]],
    "datadop/text_motion_cases.txt": [
        [["static"], ["truckRight"], ["dollyIn", "panRight"], ["truckLeft", "dollyIn", "panRight"]],
        [["static"], ["truckLeft", "dollyOut"], ["truckLeft"], ["static"]],
        [["truckLeft", "dollyOut", "panLeft"], ["truckLeft"], ["static"]],
        [["static"], ["dollyOut", "panRight"], ["dollyOut"]],
        [["static"], ["pedestalDown"], ["tiltUp"], ["static"]]],
}


def _real_cases():
    for rel, want in _REAL.items():
        yield rel, rel, want
    for rel, wants in _REAL_LINES.items():
        for i, want in enumerate(wants):
            yield f"{rel}:{i + 1}", rel, want


@pytest.mark.parametrize("name,rel,want", list(_real_cases()), ids=[c[0] for c in _real_cases()])
def test_real_captions_translate_to_what_they_say(name, rel, want):
    path = THIRDPARTY / rel
    if not path.exists():
        pytest.skip(f"{path} not here")
    if path.suffix == ".json":
        text = json.loads(path.read_text())["Movement"]
    elif ":" in name:
        text = path.read_text().splitlines()[int(name.rsplit(":", 1)[1]) - 1]
    else:
        text = path.read_text()
    assert _sets(_first(text).spec) == [frozenset(w) for w in want], text


_HAND = [  # (prompt, movement sets in order, subject class): written by hand, not by the corpus grammar
 ("Open wide on the lighthouse, then slowly push in until we're close on the door.", [["dollyIn"]], "building"),
 ("Track the runner from the side as she sprints down the beach.", [["track"]], "human"),
 ("Handheld, following the detective through the market, then whip pan to the left.", [["follow"], ["panLeft"]], "human"),
 ("Crane up over the house to reveal the valley, taking about 6 seconds.", [["craneUp"]], "house"),
 ("Slow dolly in on the actress's face while the camera tilts down slightly.", [["dollyIn", "tiltDown"]], "human"),
 ("Quick zoom out, hold for two seconds, then pan right across the skyline.", [["zoomOut"], ["static"], ["panRight"]], None),
 ("Orbit the statue 360 degrees in 10 seconds.", [["arcLeft"]], None),
 ("A drone shot rising above the skyscraper, then tilting down to look at the street.", [["pedestalUp"], ["tiltDown"]], "building"),
 ("Start on a close-up of the cat, pull back to reveal the room, and finish with a slow pan left.", [["dollyOut"], ["panLeft"]], "cat"),
 ("The camera circles the dancer while she spins.", [["arcLeft"]], "human"),
 ("Push in fast on the car as it speeds away, then cut to a wide shot from above.", [["dollyIn"], ["static"]], "car"),
 ("Dolly left along the bookshelf, then rack focus to the book.", [["truckLeft"]], "book"),
 ("Low angle shot: the camera rises slowly while panning right.", [["pedestalUp", "panRight"]], None),
 ("Move the camera towards the horse, then arc around it to the right.", [["dollyIn"], ["arcRight"]], "horse"),
 ("Pull out slowly from the flower for 5 seconds; then stay still.", [["dollyOut"], ["static"]], "flower"),
 ("Steadicam shot following the child down the hallway.", [["follow"]], "child"),
 ("The camera trucks right past the parked truck, then booms up.", [["truckRight"], ["craneUp"]], "truck"),
 ("Tilt up from the man's shoes to his face.", [["tiltUp"]], "human"),
 ("Pan left to right across the table.", [["panRight"]], "table"),
 ("Zoom in on the laptop screen while dollying out.", [["dollyOutZoomIn"]], "laptop"),
 ("Roll the camera 20 degrees to the right and hold.", [["dutchRight"], ["static"]], None),
 ("Fast tracking shot alongside the galloping horse.", [["track"]], "horse"),
 ("Descend slowly toward the ant on the leaf.", [["pedestalDown"]], "ant"),
 ("Push in, pan right, tilt up, then zoom out.", [["dollyIn"], ["panRight"], ["tiltUp"], ["zoomOut"]], None),
 ("The camera pedestals down as the woman sits.", [["pedestalDown"]], "human"),
]


@pytest.mark.parametrize("text,want,cls", _HAND, ids=[c[0][:40] for c in _HAND])
def test_hand_written_prompts(text, want, cls):
    spec = _first(text).spec
    assert _sets(spec) == [frozenset(w) for w in want], (text, spec)
    assert spec.get("subject", {}).get("class") == cls


def test_numpy_runtime_matches_torch():
    """The NumPy nets give the torch nets' field probabilities (float32 rounding)."""
    from lenscraft.text.translator import load_translator

    fast, slow = load_translator(fast=True), load_translator()
    from lenscraft.text.encoders import get_encoder

    enc = get_encoder("minilm", precision="fp32")
    texts = ["from a wide shot to a close-up", "push in slowly on the knight, low angle",
             "end on an overhead view after starting at eye level with her on the left third"]
    f_feats, f_mask = fast.encode(texts)
    t_feats, t_mask = enc.encode_tokens(texts)
    assert np.array_equal(f_mask, t_mask)
    np.testing.assert_allclose(f_feats, t_feats, atol=1e-4)
    for a, b in zip(fast.field_probs(t_feats, t_mask), slow.field_probs(t_feats, t_mask)):
        np.testing.assert_allclose(a, b, atol=1e-5)


def _cli(*args):
    return subprocess.run(["lenscraft", *args], capture_output=True, text=True, timeout=120)


def test_cli_translate_json_is_a_v2_spec():
    r = _cli("translate", "over the shoulder shot of the woman: push in slowly, then tilt up "
             "for 2 s, handheld", "--json", "--top-k", "3")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert len(out["candidates"]) == 3
    first = out["candidates"][0]
    assert first["unsupported"] == ["over the shoulder"]
    shot = first["shot"]
    assert shot["subject"]["class"] == "human" and shot["style"] == "handheld"
    assert [s["movement"]["type"] for s in shot["segments"]] == ["dollyIn", "tiltUp"]
    assert shot["segments"][0]["movement"]["pace"] == "slow" and shot["segments"][1]["duration_s"] == 2
    parse_spec(shot)
    assert "cannot be filmed" in r.stderr and "over the shoulder" in r.stderr


@pytest.mark.parametrize("k", ["0", str(MAX_TOP_K + 1), "1000"])
def test_cli_top_k_capped(k):
    r = _cli("translate", "push in", "--top-k", k, "--json")
    assert r.returncode == 2 and r.stdout == ""
    assert "top_k" in r.stderr and (k == "0" or f"at most {MAX_TOP_K}" in r.stderr)


def test_cli_bad_prompts():
    r = _cli("translate", "   ", "--json")
    assert r.returncode == 2 and "prompt" in r.stderr and r.stdout == ""
    r = _cli("translate", "a knight sits on a bench in a misty forest", "--json")
    assert r.returncode == 0 and "no camera direction" in r.stderr
    assert "segments" not in json.loads(r.stdout)["candidates"][0]["shot"]
    long = "push in slowly on the knight, then pan left. " + "the forest is misty and quiet. " * 330
    assert len(long) >= 10000
    r = _cli("translate", long, "--json")
    assert r.returncode == 0 and "only its first" in r.stderr
    assert _sets(json.loads(r.stdout)["candidates"][0]["shot"]) == [{"dollyIn"}, {"panLeft"}]
    r = _cli("translate", "la cámara se acerca lentamente al caballero", "--json")
    assert r.returncode == 0 and "English" in r.stderr


def test_shoot_films_the_prompts_subject_and_keeps_the_unsupported_list():
    import lenscraft

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = lenscraft.shoot(prompt="slowly orbit around the car, then push in for 2 seconds")
    np.testing.assert_allclose(traj.subject.size[0], SUBJECT_CLASSES["car"].size)
    tr = traj.extra["translation"]
    assert [s["movement"]["type"] for s in tr["shot"]["segments"]] == ["arcLeft", "dollyIn"]
    assert tr["unsupported"] == [] and tr["subject"]["class"] == "car"
    assert len(traj.segments) == 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = lenscraft.shoot(prompt="a close-up of the woman with a rack focus, pan left")
    assert traj.extra["translation"]["unsupported"] == ["rack focus"]
    # an explicit subject wins over the prompt's
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = lenscraft.shoot({"subject": {"class": "ant"}}, prompt="orbit around the car")
    np.testing.assert_allclose(traj.subject.size[0], SUBJECT_CLASSES["ant"].size)


def test_cli_shoot_prints_the_reading_and_warns(tmp_path):
    r = _cli("shoot", "over the shoulder shot of the woman, push in then pan left", "--out",
             str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert "filmed reading" in r.stderr and "over the shoulder" in r.stderr
    doc = json.loads((tmp_path / "o" / "trajectory.json").read_text())
    assert doc["translation"]["unsupported"] == ["over the shoulder"]


def test_end_to_end_translate_shoot_inspect_agree():
    """Issue 14's end to end on 30 held-out prompts: translate -> shoot -> inspect reads
    back the translation's movement set at each segment for >= 90% of segments (57 of 61
    at b238542; 373 of 412 on 200 prompts, docs/results.md)."""
    import lenscraft
    from lenscraft.inspect import inspect_trajectory
    from lenscraft.inspect.roundtrip_v2 import filmed_sets

    corpus = generate_v2_corpus(30, 5, "test", noise=False)
    agree = total = 0
    for text in corpus.texts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            traj = lenscraft.shoot(prompt=text)
        # as film shows them: a hold then a hold is one hold (the round trip's rule)
        want = filmed_sets(traj.extra["translation"]["shot"])
        got = filmed_sets(inspect_trajectory(traj).shot)
        total += len(want)
        agree += sum(k < len(got) and got[k] == w for k, w in enumerate(want))
    assert agree >= 0.9 * total, (agree, total)


def test_translate_rejects_bad_top_k_in_python():
    for bad in (0, MAX_TOP_K + 1):
        with pytest.raises(InputError, match="top_k"):
            translate("push in", top_k=bad)
