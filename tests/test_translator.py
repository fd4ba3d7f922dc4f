"""The translator: shipped weights, order, joint top-k, bad input, CLI, training smoke."""

import itertools
import json
import warnings

import numpy as np
import pytest

from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V
from lenscraft.language.schema import Shot
from lenscraft.text.translator import load_translator, top_k_joint, translate


@pytest.fixture(scope="module")
def tr():
    return load_translator()


def _top(prompt, k=1):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return translate(prompt, top_k=k)


def _get(cand, key):
    """A v1 field of a candidate's §6 spec: initial.* from the spec, movement.* from its
    first segment, final.* from its last."""
    section, f = key.split(".")
    spec = cand.spec
    segs = spec.get("segments") or [{}]
    part = {"initial": spec.get("initial", {}), "movement": segs[0].get("movement", {}),
            "final": segs[-1].get("final", {})}[section]
    return part.get(f)


def test_shipped_weights_small_and_described():
    from importlib import resources

    folder = resources.files("lenscraft") / "weights"
    meta = json.loads((folder / "translator.json").read_text())
    assert meta["vocabulary_hash"] == V.vocabulary_hash()
    assert meta["model"]["encoder_id"] == "minilm-l6-v2"
    assert (folder / "translator.safetensors").stat().st_size <= 50 * 2**20


@pytest.mark.parametrize("a,b", [("longShot", "closeUp"), ("closeUp", "longShot")])
def test_order_from_to(tr, a, b):
    words = {"longShot": "a wide shot", "closeUp": "a close-up"}
    cand = _top(f"from {words[a]} to {words[b]}")[0]
    assert _get(cand, "initial.shot_size") == a and _get(cand, "final.shot_size") == b


@pytest.mark.parametrize("prompt,expect", [
    ("push in slowly on the knight in a misty forest", {"movement.type": "dollyIn"}),
    ("pull back to reveal the city", {"movement.type": "dollyOut"}),
    ("swoop down toward the car", {"movement.type": "craneDown"}),
    ("whip around her to the left", {"movement.type": "arcLeft"}),
    ("end on a close-up after starting wide", {"initial.shot_size": "longShot",
                                               "final.shot_size": "closeUp"}),
    ("pan left, low angle, subject on the right third",
     {"movement.type": "panLeft", "initial.camera_angle": "low", "initial.subject_framing": "right"}),
])
def test_informal_prompts(tr, prompt, expect):
    cand = _top(prompt)[0]
    for key, value in expect.items():
        assert _get(cand, key) == value, (prompt, cand.spec)


def test_candidates_joint_best_first(tr):
    cands = _top("dolly in from a medium shot to a close-up, smoothly", 10)
    assert len(cands) == 10
    p = [c.probability for c in cands]
    assert all(a >= b for a, b in zip(p, p[1:])) and sum(p) <= 1 + 1e-9
    assert len({json.dumps(c.spec, sort_keys=True) for c in cands}) == 10
    assert all(isinstance(c.shot, Shot) for c in cands)


def test_top_k_joint_matches_brute_force(rng):
    for _ in range(30):
        probs = [rng.dirichlet(np.ones(n) * 0.5) for n in rng.integers(2, 5, rng.integers(1, 5))]
        joint = sorted(((np.prod([p[i] for p, i in zip(probs, combo)]), combo)
                        for combo in itertools.product(*[range(len(p)) for p in probs])), reverse=True)
        k = min(7, len(joint))
        got = top_k_joint(probs, k)
        np.testing.assert_allclose([g[1] for g in got], [j[0] for j in joint[:k]], rtol=1e-9)
        assert len({g[0] for g in got}) == k


def test_empty_prompt_is_input_error(tr):
    for bad in ("", "   \n "):
        with pytest.raises(InputError, match="prompt"):
            translate(bad)
    for bad in (0, -1, 51, 10**6, True, 2.5):
        with pytest.raises(InputError, match="top_k"):
            translate("push in", top_k=bad)


def test_no_camera_content_gives_defaults_with_warning(tr):
    with pytest.warns(UserWarning, match="no camera direction"):
        cands = translate("a knight sits on a bench in a misty forest", top_k=3)
    assert cands[0].shot.to_dict() == Shot().to_dict()


def test_long_prompt_truncated_with_warning(tr):
    prompt = "push in slowly on the knight. " + "the forest is misty and quiet. " * 330
    assert len(prompt) >= 10000
    with pytest.warns(UserWarning, match="only its first"):
        cands = translate(prompt, top_k=2)
    assert _get(cands[0], "movement.type") == "dollyIn"


def test_non_english_warns(tr):
    with pytest.warns(UserWarning, match="English"):
        translate("la cámara se acerca lentamente al caballero", top_k=1)
    with pytest.warns(UserWarning, match="English"):
        translate("镜头慢慢推近骑士", top_k=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        translate("slowly push in on the knight from a low angle", top_k=1)


def test_cli_translate_json(tr, capsys):
    from lenscraft.cli import main

    assert main(["translate", "from a wide shot to a close-up", "--top-k", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["candidates"]) == 3
    first = out["candidates"][0]
    assert first["shot"]["initial"]["shot_size"] == "longShot"
    assert 0 < first["probability"] <= 1
    assert main(["translate", "", "--json"]) == 2
    assert main(["translate", "tilt up", "--top-k", "2"]) == 0
    assert "tilt" in capsys.readouterr().out.lower()


def test_training_smoke_reproducible(tmp_path, monkeypatch):
    """A tiny training run learns something and the same seed gives the same weights."""
    import torch

    from lenscraft.text.paraphrase import generate_corpus
    from lenscraft.text.training import TrainConfig, evaluate_translator, train_translator
    from lenscraft.text.translator import Translator

    monkeypatch.setenv("LENSCRAFT_CACHE", str(tmp_path / "cache"))
    cfg = TrainConfig(seed=3, n_train=300, epochs=2, batch_size=64)
    a, info = train_translator(cfg)
    b, _ = train_translator(cfg)
    for (ka, va), (kb, vb) in zip(a.net.state_dict().items(), b.net.state_dict().items()):
        assert ka == kb and torch.equal(va, vb), ka
    assert info["losses"][-1] < info["losses"][0]
    a.save(tmp_path / "w")
    c = Translator.load(tmp_path / "w")
    metrics = evaluate_translator(c, generate_corpus(40, 9, "test"), cache=False)
    assert set(metrics["recall"]) == {f"R@{k}" for k in range(1, 11)}
    r = list(metrics["recall"].values())
    assert all(x <= y for x, y in zip(r, r[1:]))


def test_cli_translator_train_tiny(tmp_path, monkeypatch, capsys):
    from lenscraft.cli import main
    from lenscraft.text.translator import Translator

    monkeypatch.setenv("LENSCRAFT_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "w"
    assert main(["translator", "train", "--n-train", "120", "--epochs", "1", "--n-test", "20",
                 "--out", str(out), "--quiet"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["n"] == 20 and "R@10" in report["recall"]
    meta = json.loads((out / "translator.json").read_text())
    assert meta["training"]["train"]["n_train"] == 120 and "test" in meta["metrics"]
    Translator.load(out)


def test_top_k_swap_is_the_swap_mixture(rng):
    """top_k_swap ranks by m(c) = sum_S w^|S| (1-w)^(n-|S|) q(swap_S c); brute force on
    small spaces (4 fields = 2 initial/final pairs), and w = 0 is top_k_joint."""
    from lenscraft.text.translator import top_k_swap

    pairs = ((0, 2), (1, 3))
    for _ in range(20):
        sizes = rng.integers(2, 5, 2)
        probs = [rng.dirichlet(np.ones(n) * 0.5) for n in (*sizes, *sizes)]
        assert top_k_swap(probs, 5, 0.0, pairs) == top_k_joint(probs, 5)
        w = 0.1

        def q(c, probs=probs):
            return np.prod([p[i] for p, i in zip(probs, c)])

        def m(c, w=w):
            total = 0.0
            for mask in range(4):
                d = list(c)
                for j, (a, b) in enumerate(pairs):
                    if mask >> j & 1:
                        d[a], d[b] = d[b], d[a]
                total += w ** bin(mask).count("1") * (1 - w) ** (2 - bin(mask).count("1")) * q(d)
            return total

        space = list(itertools.product(*[range(len(p)) for p in probs]))
        best = sorted((m(c) for c in space), reverse=True)
        got = top_k_swap(probs, 5, w, pairs)
        np.testing.assert_allclose([g[1] for g in got], best[:5], rtol=1e-9)
        np.testing.assert_allclose(sum(m(c) for c in space), 1.0)


def test_top_k_swap_offers_the_other_section():
    """A shot size the net puts in the initial setup also shows up in the final one at
    rank 2 (weight w (1-w)^3 ~ 4% of the best), where the product of independent fields
    puts it far down (it needs two unlikely fields at once)."""
    from lenscraft.text.paraphrase import FIELD_VALUES
    from lenscraft.text.translator import top_k_swap

    probs = []
    for f, vals in enumerate(FIELD_VALUES):
        p = np.full(len(vals) + 1, 0.001)
        p[0 if f == 1 else len(vals)] = 1.0  # initial shot size set, rest "not specified"
        probs.append(p / p.sum())
    plain = [c for c, _ in top_k_joint(probs, 10)]
    swap = [c for c, _ in top_k_swap(probs, 10, 0.05)]
    assert swap[0] == plain[0]
    moved = list(plain[0])
    moved[1], moved[7] = moved[7], moved[1]
    assert swap[1] == tuple(moved) and tuple(moved) not in plain
