"""Reading a dataset folder: NumPy columns (:func:`read_rows`), one row as a
``Trajectory`` (:func:`row_trajectory`), and a PyTorch ``Dataset``
(:class:`TrajectoryDataset`, in ``dataset/torch.py``).

Shards are opened through ``pyarrow.memory_map``; fixed-size-list columns become NumPy
views of the Arrow buffers ((B, T, 3) float32 and so on) without any per-row Python
objects; dictionary columns become int codes into the vocabulary (-1 = not specified).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lenscraft.dataset import shard as S
from lenscraft.dataset.generate import MANIFEST, load_manifest
from lenscraft.dataset.sampling import CLASS_NAMES, FIELD_KEYS, FIELD_VALUES
from lenscraft.errors import InputError

#: columns every reader returns unless asked otherwise (captions are strings: opt in)
NUMERIC_COLUMNS = (
    "sample_id", "split", "moving", "subject.class", "subject.motion",
    *FIELD_KEYS, *(f"resolved.{k}" for k in FIELD_KEYS),
    *S.ARRAYS,
)


@dataclass
class DatasetInfo:
    """A dataset folder: its manifest and shard paths, in shard order."""

    root: Path
    manifest: dict[str, Any]
    shards: list[Path]
    rows: list[int]

    @property
    def frames(self) -> int:
        return int(self.manifest["settings"]["frames"])

    @property
    def fps(self) -> float:
        return float(self.manifest["settings"]["fps"])

    @property
    def sensor_mm(self) -> np.ndarray:
        return np.asarray(self.manifest.get("sensor_mm", (36.0, 20.25)), float)

    @property
    def n_rows(self) -> int:
        return int(sum(self.rows))

    def verify(self, shards: list[int] | None = None) -> None:
        """Check shards (default: every one) against the SHA-256 and size in the manifest;
        ``InputError`` naming the first damaged shard and the command that remakes it."""
        entries = [self.manifest["shards"][k] for k in sorted(self.manifest["shards"], key=int)]
        for s in range(len(self.shards)) if shards is None else shards:
            path, entry = self.shards[s], entries[s]
            want = entry.get("sha256")
            try:
                size = path.stat().st_size
                got = S.sha256_file(path)
            except OSError as err:
                raise InputError(f"cannot read shard {path}: {err.strerror}") from None
            if "bytes" in entry and size != int(entry["bytes"]):
                why = f"{size:,} bytes, {MANIFEST} says {int(entry['bytes']):,} (truncated or changed)"
            elif got != want:
                why = f"SHA-256 {got[:12]}..., {MANIFEST} says {str(want)[:12]}... (damaged or changed)"
            else:
                continue
            raise InputError(f"{path}: shard {s} does not match the manifest: {why}; remake it with "
                             f"`{regenerate_command(self.root, self.manifest)}` (a rerun keeps the "
                             "intact shards and remakes the others)")


def regenerate_command(root: Path, manifest: dict[str, Any]) -> str:
    """The ``lenscraft dataset generate`` line that remakes a dataset's damaged shards."""
    st = manifest.get("settings", {})
    return (f"lenscraft dataset generate --out {root} --samples {st.get('samples')} "
            f"--seed {st.get('seed')} --frames {st.get('frames')} --fps {st.get('fps'):g} "
            f"--shard-size {st.get('shard_size')}"
            + (f" --mix {st['mix']}" if st.get("mix", "paper") != "paper" else ""))


def _schema_names(path: Path) -> list[str]:
    return list(S.open_shard(path).schema_arrow.names)


def open_dataset(root: str | Path, verify: bool = True) -> DatasetInfo:
    """Check a dataset folder (manifest present and complete, shards present and, with
    ``verify``, matching the SHA-256s of the manifest) and list it."""
    root = Path(root)
    if not root.is_dir():
        raise InputError(f"{root}: no such dataset directory")
    manifest = load_manifest(root)
    if manifest is None:
        raise InputError(f"{root}: no {MANIFEST}; not a dataset made by `lenscraft dataset generate`")
    if not manifest.get("complete"):
        raise InputError(f"{root}: the dataset is incomplete (a run was interrupted); rerun "
                         "`lenscraft dataset generate` with the same settings to finish it")
    entries = [manifest["shards"][k] for k in sorted(manifest["shards"], key=int)]
    shards = [root / e["file"] for e in entries]
    for p in shards:
        if not p.is_file():
            raise InputError(f"{p}: shard listed in {MANIFEST} is missing; remake it with "
                             f"`{regenerate_command(root, manifest)}`")
    info = DatasetInfo(root, manifest, shards, [int(e["rows"]) for e in entries])
    if verify:
        info.verify()
    return info


def _split_code(split: str | None) -> int | None:
    if split is None or split == "all":
        return None
    if split not in S.SPLITS:
        raise InputError(f"split: unknown split {split!r}; expected one of {', '.join(S.SPLITS)} or 'all'")
    return S.SPLITS.index(split)


def read_rows(root: str | Path, split: str | None = "train", columns=None,
              captions: bool = False) -> dict[str, np.ndarray]:
    """Columns of every row of ``split`` ("train", "val", "test"; None or "all" = every
    row), concatenated over shards in sample-id order.

    Returns ``{name: array}``: arrays (N, T, 3) / (N, T, 4) / (N, T) / (N, 3) float32,
    categorical columns (N,) int64 codes (-1 = not specified), ``sample_id`` (N,) int64,
    ``moving`` (N,) bool, captions (N,) object arrays when ``captions=True``.
    ``columns`` picks others (default :data:`NUMERIC_COLUMNS` plus every
    ``instruction.*`` column). Each ``instruction.<name>`` array is also returned under the
    bare low-level field name ``<name>`` (the same array, not a copy), as the training
    code (``train/data.py``) and ``InstructionBatch.to_columns()`` name them.
    """
    info = open_dataset(root)
    code = _split_code(split)
    if columns is None:
        names = _schema_names(info.shards[0])
        columns = [*NUMERIC_COLUMNS, *(n for n in names if n.startswith("instruction."))]
        if captions:
            columns += ["caption", "caption_low"]
    columns = list(columns)
    want = columns if "split" in columns else [*columns, "split"]
    parts: dict[str, list[np.ndarray]] = {c: [] for c in columns}
    for path in info.shards:
        table = S.read_table(path, columns=want)
        split_codes = S.column_numpy(table, "split")
        keep = None if code is None else np.flatnonzero(split_codes == code)
        for c in columns:
            a = S.column_numpy(table, c)
            parts[c].append(a if keep is None else a[keep])
    out = {c: np.concatenate(v) if v else np.empty(0) for c, v in parts.items()}
    for c in list(out):  # low-level fields also under their bare LOW_LEVEL_FIELDS names
        if c.startswith("instruction."):
            out.setdefault(c.split(".", 1)[1], out[c])
    return out


def locate(info: DatasetInfo, index: int) -> tuple[int, int]:
    """(shard number, row in shard) of global row ``index`` (0 <= index < rows)."""
    if not isinstance(index, (int, np.integer)) or not 0 <= index < info.n_rows:
        raise InputError(f"--index: expected a row number in 0..{info.n_rows - 1}, got {index!r}")
    ends = np.cumsum(info.rows)
    s = int(np.searchsorted(ends, index, side="right"))
    return s, int(index - (ends[s] - info.rows[s]))


def _codes_to_shot(codes: dict[str, int]) -> dict[str, dict[str, str]]:
    out: dict[str, dict[str, str]] = {}
    for key in FIELD_KEYS:
        c = int(codes[key])
        if c >= 0:
            section, field = key.split(".")
            out.setdefault(section, {})[field] = FIELD_VALUES[key][c]
    return out


def row_trajectory(root: str | Path, index: int):
    """Global row ``index`` of a dataset as a ``lenscraft.trajectory`` ``Trajectory``:
    camera, subject, the asked shot in ``shot``, and the rest of the row (sample id, split,
    seed, captions, resolved shot, instruction) under the extra top-level key ``dataset``."""
    from lenscraft.trajectory import SubjectTrack, Trajectory

    info = open_dataset(root, verify=False)
    s, r = locate(info, index)
    info.verify([s])  # only the shard read
    table = S.read_table(info.shards[s]).slice(r, 1)
    if "n_frames" in table.schema.names:  # a v2 row (variable length: generate_v2)
        from lenscraft.dataset.generate_v2 import row_trajectory_v2

        return row_trajectory_v2(table, index)
    row = {name: S.column_numpy(table, name)[0] for name in table.schema.names}
    subject = SubjectTrack(
        center=row["subject.center"], size=row["subject.size"], yaw=row["subject.yaw"],
        class_name=CLASS_NAMES[int(row["subject.class"])],
        attention_center=row["subject.abox_offset"], attention_size=row["subject.abox_size"],
    )
    resolved = {k: row[f"resolved.{k}"] for k in FIELD_KEYS}
    meta = json.loads(table.schema.metadata[S.META_KEY])
    instruction = {}
    for name in table.schema.names:
        if name.startswith("instruction."):
            v = row[name]
            vocab = meta.get("low_level_values", {}).get(name)
            if vocab is not None:
                v = None if int(v) < 0 else vocab[int(v)]
            elif isinstance(v, np.generic):
                v = v.item()
            instruction[name.split(".", 1)[1]] = v
    extra = {"dataset": {
        "sample_id": int(row["sample_id"]), "split": S.SPLITS[int(row["split"])],
        "seed": int(row["seed"]), "row": int(index), "moving": bool(row["moving"]),
        "subject_motion": S.CATEGORICAL["subject.motion"][int(row["subject.motion"])],
        "caption": str(row["caption"]), "caption_low": str(row["caption_low"]),
        "resolved_shot": _codes_to_shot(resolved), "instruction": instruction,
    }}
    return Trajectory(
        position=row["camera.position"], rotation=row["camera.rotation"],
        focal_length_mm=row["camera.focal_length_mm"], fps=info.fps, sensor_mm=info.sensor_mm,
        subject=subject, shot=_codes_to_shot({k: row[k] for k in FIELD_KEYS}),
        engine="simulator", extra=extra,
    )
