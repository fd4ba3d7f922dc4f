"""Text targets: the phrase embedding of every field value, as one table.

The encoder's F description tokens are trained towards the embeddings of the phrases of the
field values (``language/captions.py`` for the 10 high-level fields, the low-level phrases of
``language/instruction.py``), made by the text encoder (``lenscraft.text.phrase_embeddings``).
A missing field (code -1) is left out of L_clip; where the decoder needs a value for it, it
gets the field's mean embedding (the public code's choice) or, at inference, the encoder's
own token (pipeline.py).
"""

from __future__ import annotations

import numpy as np
import torch

from lenscraft.errors import InputError
from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_key, field_values


class PhraseTable:
    """Per-field value embeddings. ``fields`` (F,) dotted names; ``values[f]`` the field's
    values in code order; ``embeddings[f]`` (V_f, E) float32, L2-normalized."""

    def __init__(self, fields: list[str], values: list[tuple[str, ...]], embeddings: list[np.ndarray],
                 encoder_id: str = "unknown"):
        self.fields, self.values, self.encoder_id = list(fields), [tuple(v) for v in values], encoder_id
        self.embeddings = [np.asarray(e, np.float32) for e in embeddings]
        sizes = [len(v) for v in self.values]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        self.sizes = np.asarray(sizes, np.int64)
        self.flat = torch.from_numpy(np.concatenate(self.embeddings, 0))  # (sum V_f, E)
        self.mean = torch.nn.functional.normalize(
            torch.stack([torch.from_numpy(e).mean(0) for e in self.embeddings]), dim=-1)  # (F, E)

    @classmethod
    def from_keys(cls, keys, emb: np.ndarray, low_fields: dict[str, tuple] | None = None,
                  encoder_id: str = "unknown") -> "PhraseTable":
        """From ``lenscraft.text.phrase_embeddings`` output: keys [(section, field, value)] and
        (K, E) rows. ``low_fields`` maps a low-level field name to its values in code order."""
        index = {}
        for i, (section, field, value) in enumerate(keys):
            index[(field_key(section, field), value)] = i
            index.setdefault((field, value), i)  # low-level keys may come as (section, name, value)
        fields, values, embs = [], [], []
        wanted = [(field_key(s, f), field_values(s, f)) for s, f in HIGH_LEVEL_FIELDS]
        wanted += list((low_fields or {}).items())
        for name, vals in wanted:
            rows = []
            for v in vals:
                i = index.get((name, v))
                if i is None:
                    raise InputError(f"phrase embeddings: no phrase for {name}={v!r}")
                rows.append(emb[i])
            fields.append(name), values.append(tuple(vals)), embs.append(np.stack(rows))
        return cls(fields, values, embs, encoder_id)

    @property
    def dim(self) -> int:
        return int(self.flat.shape[1])

    def targets(self, codes: torch.Tensor):
        """codes (B, F) long, -1 = missing -> (embeddings (B, F, E), present (B, F) bool).
        Missing fields get the field's mean embedding."""
        codes = codes.long()
        f = codes.shape[1]
        present = codes >= 0
        if torch.any(codes >= torch.from_numpy(self.sizes[:f]).to(codes.device)):
            raise InputError("phrase table: a field code is beyond its vocabulary")
        flat_idx = torch.from_numpy(self.offsets[:f]).to(codes.device) + codes.clamp(min=0)
        emb = self.flat.to(codes.device)[flat_idx]
        emb = torch.where(present[..., None], emb, self.mean.to(codes.device)[: codes.shape[1]])
        return emb, present

    def state(self) -> dict:
        """For a checkpoint: the embeddings and the fields they belong to."""
        return {"fields": self.fields, "values": [list(v) for v in self.values],
                "encoder_id": self.encoder_id}

    def codes_of(self, values_by_field: dict[str, str | None]) -> np.ndarray:
        """{dotted field: value or None} -> (F,) codes, -1 for missing."""
        out = np.full(len(self.fields), -1, np.int64)
        for i, name in enumerate(self.fields):
            v = values_by_field.get(name)
            if v is not None:
                out[i] = self.values[i].index(v)
        return out
