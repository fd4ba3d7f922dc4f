"""Text: offline text encoders, the field-phrase embedding table, the paraphrase corpus
and the translator (free prompt -> shot descriptions).

``get_encoder`` and ``phrase_embeddings`` are cheap to import; ``translate`` loads the
NumPy translator (MiniLM + setup net, text/fastnet.py; no torch) on first use.
"""

from __future__ import annotations

from lenscraft.text.encoders import TextEncoder, get_encoder
from lenscraft.text.phrases import cache_dir, phrase_embeddings


def translate(prompt: str, top_k: int = 5, **kwargs):
    """See ``lenscraft.text.translator.translate``."""
    from lenscraft.text.translator import translate as _translate

    return _translate(prompt, top_k, **kwargs)


__all__ = ["TextEncoder", "cache_dir", "get_encoder", "phrase_embeddings", "translate"]
