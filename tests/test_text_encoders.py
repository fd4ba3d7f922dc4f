"""Text encoders (offline MiniLM, optional CLIP) and the cached phrase-embedding table."""

import numpy as np
import pytest

from lenscraft.errors import InputError, MissingDependencyError
from lenscraft.language import captions
from lenscraft.text import get_encoder, phrase_embeddings, phrases


@pytest.fixture(scope="module")
def enc():
    return get_encoder("minilm")


def test_minilm_matches_sentence_transformers(enc):
    from sentence_transformers import SentenceTransformer

    from lenscraft.text.encoders import minilm_path

    texts = ["push in slowly on the knight", "from a wide shot to a close-up", "x"]
    ours = enc.encode(texts)
    ref = SentenceTransformer(str(minilm_path()), device="cpu").encode(texts, normalize_embeddings=True)
    assert ours.shape == (3, enc.dim) == (3, 384) and ours.dtype == np.float32
    np.testing.assert_allclose(ours, ref, atol=1e-5)


def test_encode_normalized_and_batched(enc):
    texts = [f"shot number {i} " * (i % 7 + 1) for i in range(150)]  # crosses batch size 64
    emb = enc.encode(texts)
    assert emb.shape == (150, 384)
    np.testing.assert_allclose(np.linalg.norm(emb, axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(emb[70], enc.encode([texts[70]])[0], atol=1e-5)
    assert enc.encode([]).shape == (0, 384)


def test_encode_tokens_masks_and_order(enc):
    feats, mask = enc.encode_tokens(["a close-up", "from a wide shot to a close-up"])
    assert feats.shape[:2] == mask.shape and feats.shape[2] == enc.token_dim
    assert mask[1].all() and mask[0].sum() < mask[1].sum()
    assert np.all(feats[~mask] == 0)
    # token features see order: the same words in another order give other features
    a, _ = enc.encode_tokens(["from wide to close"])
    b, _ = enc.encode_tokens(["from close to wide"])
    assert not np.allclose(a, b, atol=1e-3)


def test_bf16_close_to_fp32(enc):
    bf = get_encoder("minilm", bf16=True)
    bw = get_encoder("minilm", precision="bf16")
    assert bf.precision == "autocast" and bw.precision == "bf16"
    texts = ["the camera cranes up over the castle", "hold still on her face, eye level"]
    for other in (bf, bw):
        cos = (enc.encode(texts) * other.encode(texts)).sum(1)
        assert np.all(cos > 0.999)
    with pytest.raises(InputError, match="precision"):
        get_encoder("minilm", precision="fp8")


def test_bad_inputs(enc):
    with pytest.raises(InputError, match="encoder"):
        get_encoder("roberta")
    with pytest.raises(InputError, match=r"texts\[1\]"):
        enc.encode(["ok", 3])


def test_clip_absent_says_how_to_provide_it(tmp_path, monkeypatch):
    monkeypatch.delenv("LENSCRAFT_CLIP_PATH", raising=False)
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf"))
    monkeypatch.setenv("HF_HUB_CACHE", str(tmp_path / "hf" / "hub"))
    import huggingface_hub.constants as hc

    monkeypatch.setattr(hc, "HF_HUB_CACHE", str(tmp_path / "hf" / "hub"))
    with pytest.raises(MissingDependencyError) as err:
        get_encoder("clip")
    msg = str(err.value)
    assert "LENSCRAFT_CLIP_PATH" in msg and "clip:/path" in msg and "openai/clip-vit-base-patch32" in msg
    with pytest.raises(MissingDependencyError, match="no config.json"):
        get_encoder(f"clip:{tmp_path}")


def test_phrase_table_cached_and_complete(enc, tmp_path, monkeypatch):
    monkeypatch.setenv("LENSCRAFT_CACHE", str(tmp_path))
    keys, emb = phrase_embeddings(enc)
    table = phrases.all_phrases()
    assert keys == list(table)
    assert set(captions.all_field_phrases()) <= set(keys)
    assert emb.shape == (len(keys), enc.dim)
    files = list(tmp_path.glob(f"phrases-{enc.id}-{phrases.phrases_hash()}.npz"))
    assert len(files) == 1
    # second call reads the file: poison the encoder to prove nothing is re-encoded
    monkeypatch.setattr(enc, "encode", lambda texts: (_ for _ in ()).throw(AssertionError("re-encoded")))
    keys2, emb2 = phrase_embeddings(enc)
    assert keys2 == keys and np.array_equal(emb, emb2)
    i = keys.index(("final", "shot_size", "closeUp"))
    monkeypatch.undo()
    np.testing.assert_allclose(emb[i], enc.encode(["ending in a close-up"])[0], atol=1e-5)
