"""A PyTorch ``Dataset`` over the shards of a dataset folder.

Shards are opened through ``pyarrow.memory_map`` and decoded lazily, once per process (so
each ``DataLoader`` worker reads only the shards it touches); the columns are kept as
NumPy views of the Arrow buffers, and an item is sliced out of them, so no Python object
is built per row besides the item itself. Parquet pages are compressed, so "memory-mapped"
means the file is mapped and decoded into Arrow memory, not paged in lazily row by row.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from lenscraft.dataset import shard as S
from lenscraft.dataset.normalization import FILE_NAME, Normalization, to_canonical
from lenscraft.dataset.readers import _schema_names, _split_code, open_dataset
from lenscraft.dataset.sampling import FIELD_KEYS

_ARRAY_ITEMS = {  # item key -> column
    "camera_position": "camera.position",
    "camera_rotation": "camera.rotation",
    "focal_length_mm": "camera.focal_length_mm",
    "subject_center": "subject.center",
    "subject_size": "subject.size",
    "subject_yaw": "subject.yaw",
    "abox_offset": "subject.abox_offset",
    "abox_size": "subject.abox_size",
}


class TrajectoryDataset(torch.utils.data.Dataset):
    """Rows of one split of a dataset folder as dicts of tensors.

    Item keys (T frames): ``camera_position`` (T, 3), ``camera_rotation`` (T, 4) xyzw,
    ``focal_length_mm`` (T,), ``subject_center`` (T, 3), ``subject_size`` (3,),
    ``subject_yaw`` (T,), ``abox_offset`` / ``abox_size`` (3,) — float32;
    ``high_level`` (10,) int64 asked codes in ``HIGH_LEVEL_FIELDS`` order (-1 = not
    specified), ``high_level_resolved`` (10,) what the shot really is; ``low_level`` (L,)
    int64 codes of the categorical instruction fields (``low_level_names``),
    ``low_level_values`` (F,) float32 of the numeric ones (``low_level_value_names``);
    ``subject_class``, ``subject_motion``, ``sample_id`` int64 and ``moving`` bool scalars;
    ``caption`` and ``caption_low`` str. With ``canonical=True`` also the features of
    ``normalization.to_canonical`` under ``canonical_<feature>``, z-scored with
    ``DIR/normalization.json`` (rotations stay unit quaternions). ``max_cached_shards``
    bounds how many decoded shards a process keeps (default: all; about 4 MB each at 2,000
    rows of 30 frames).
    """

    def __init__(self, root: str | Path, split: str | None = "train", *, captions: bool = True,
                 canonical: bool = False, max_cached_shards: int | None = None):
        self.info = open_dataset(root)
        self.split = split
        self.captions = captions
        self.normalization = Normalization.load(self.info.root / FILE_NAME) if canonical else None
        code = _split_code(split)
        shard_of, row_of = [], []
        for s, path in enumerate(self.info.shards):
            splits = S.column_numpy(S.read_table(path, columns=["split"]), "split")
            rows = np.arange(len(splits)) if code is None else np.flatnonzero(splits == code)
            shard_of.append(np.full(len(rows), s, np.int64))
            row_of.append(rows.astype(np.int64))
        self._shard_of = np.concatenate(shard_of)
        self._row_of = np.concatenate(row_of)
        names = _schema_names(self.info.shards[0])
        meta = S.shard_meta(self.info.shards[0])
        vocab = meta.get("low_level_values", {})
        self.low_level_names = [n for n in names if n.startswith("instruction.") and n in vocab]
        self.low_level_value_names = [n for n in names if n.startswith("instruction.") and n not in vocab]
        self._columns = [*_ARRAY_ITEMS.values(), *FIELD_KEYS, *(f"resolved.{k}" for k in FIELD_KEYS),
                         "subject.class", "subject.motion", "sample_id", "moving",
                         *self.low_level_names, *self.low_level_value_names]
        if captions:
            self._columns += ["caption", "caption_low"]
        self.max_cached_shards = max_cached_shards
        self._cache: dict[int, dict[str, np.ndarray]] = {}

    def __len__(self) -> int:
        return len(self._row_of)

    def __getstate__(self):  # DataLoader workers decode their own shards
        state = dict(self.__dict__)
        state["_cache"] = {}
        return state

    def _shard(self, s: int) -> dict[str, np.ndarray]:
        cols = self._cache.get(s)
        if cols is None:
            table = S.read_table(self.info.shards[s], columns=self._columns)
            cols = {c: S.column_numpy(table, c) for c in self._columns}
            cols["_high"] = np.stack([cols[k] for k in FIELD_KEYS], axis=1)
            cols["_resolved"] = np.stack([cols[f"resolved.{k}"] for k in FIELD_KEYS], axis=1)
            cols["_low"] = (np.stack([cols[k] for k in self.low_level_names], axis=1)
                            if self.low_level_names else np.zeros((table.num_rows, 0), np.int64))
            cols["_lowf"] = (np.stack([np.asarray(cols[k], np.float32) for k in self.low_level_value_names], axis=1)
                             if self.low_level_value_names else np.zeros((table.num_rows, 0), np.float32))
            if self.max_cached_shards is not None and len(self._cache) >= self.max_cached_shards:
                self._cache.pop(next(iter(self._cache)))  # drop the oldest decoded shard
            self._cache[s] = cols
        return cols

    def __getitem__(self, i: int) -> dict[str, Any]:
        if not -len(self) <= i < len(self):
            raise IndexError(f"index {i} out of range for {len(self)} rows")
        s, r = int(self._shard_of[i]), int(self._row_of[i])
        cols = self._shard(s)
        item: dict[str, Any] = {k: torch.from_numpy(np.array(cols[c][r])) for k, c in _ARRAY_ITEMS.items()}
        item["high_level"] = torch.from_numpy(cols["_high"][r].copy())
        item["high_level_resolved"] = torch.from_numpy(cols["_resolved"][r].copy())
        item["low_level"] = torch.from_numpy(cols["_low"][r].copy())
        item["low_level_values"] = torch.from_numpy(cols["_lowf"][r].copy())
        item["subject_class"] = torch.tensor(int(cols["subject.class"][r]))
        item["subject_motion"] = torch.tensor(int(cols["subject.motion"][r]))
        item["sample_id"] = torch.tensor(int(cols["sample_id"][r]))
        item["moving"] = torch.tensor(bool(cols["moving"][r]))
        if self.captions:
            item["caption"] = str(cols["caption"][r])
            item["caption_low"] = str(cols["caption_low"][r])
        if self.normalization is not None:
            can = to_canonical(*(cols[c][r][None] for c in (
                "camera.position", "camera.rotation", "camera.focal_length_mm", "subject.center",
                "subject.size", "subject.yaw")))
            for name, x in can.items():  # rotations stay unit quaternions, the rest z-scored
                z = x[0] if name == "camera_rotation" else self.normalization.normalize(name, x[0])
                item[f"canonical_{name}"] = torch.from_numpy(np.asarray(z, np.float32))
        return item
