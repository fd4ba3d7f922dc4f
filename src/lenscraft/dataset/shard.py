"""One shard: its Arrow schema, its Parquet bytes, and reading it back.

A row is one shot. Columns (``T`` = frames):

==============================  =========================================================
``sample_id``                   int64, global index of the shot (shard * shard_size + row)
``seed``                        int64, the generator seed
``split``                       dictionary: train / val / test (:func:`split_of`)
``moving``                      bool, the subject moves
``subject.class``               dictionary over ``SUBJECT_CLASSES``
``subject.motion``              dictionary over ``SUBJECT_MOTIONS``
``initial.camera_angle`` ...    dictionary, the 10 high-level fields as *asked* (null =
                                not specified; the caption says only these)
``resolved.initial....``        dictionary, what the shot really is (compiler's choices)
``instruction.<name>``          the low-level fields (``InstructionBatch.to_columns()``):
                                dictionary for categorical ones, float32 / bool otherwise
``caption``                     str, high-level caption (``language.captions.caption``)
``caption_low``                 str, low-level caption (fixed phrases of the instruction)
``camera.position``             fixed_size_list<fixed_size_list<float32, 3>, T>, metres
``camera.rotation``             fixed_size_list<fixed_size_list<float32, 4>, T>, xyzw
``camera.focal_length_mm``      fixed_size_list<float32, T>
``subject.center``              fixed_size_list<fixed_size_list<float32, 3>, T>
``subject.size``                fixed_size_list<float32, 3>, VBox [w, h, d]
``subject.yaw``                 fixed_size_list<float32, T>
``subject.abox_offset``/``_size``  fixed_size_list<float32, 3>, subject frame
==============================  =========================================================

Bytes are a deterministic function of the table: one row group, fixed compression,
explicit dictionary columns, no statistics or page index, and a schema metadata entry
``lenscraft.dataset`` holding only settings (no times, no host names).
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from lenscraft.dataset.sampling import CLASS_NAMES, FIELD_KEYS, FIELD_VALUES
from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V

FORMAT_NAME = "lenscraft.dataset"
FORMAT_VERSION = 1
META_KEY = b"lenscraft.dataset"
SPLITS = ("train", "val", "test")
#: split shares: a sample goes to train / val / test by a hash of its id
SPLIT_SHARES = (0.9, 0.05, 0.05)

#: categorical columns that are not high-level fields -> their vocabularies
CATEGORICAL = {
    "split": SPLITS,
    "subject.class": CLASS_NAMES,
    "subject.motion": V.SUBJECT_MOTIONS,
}
for _k in FIELD_KEYS:
    CATEGORICAL[_k] = FIELD_VALUES[_k]
    CATEGORICAL[f"resolved.{_k}"] = FIELD_VALUES[_k]

#: array columns -> per-row shape (with "T" for the frame count)
ARRAYS = {
    "camera.position": ("T", 3),
    "camera.rotation": ("T", 4),
    "camera.focal_length_mm": ("T",),
    "subject.center": ("T", 3),
    "subject.size": (3,),
    "subject.yaw": ("T",),
    "subject.abox_offset": (3,),
    "subject.abox_size": (3,),
}

_WRITE_OPTIONS = dict(
    compression="zstd",
    compression_level=1,
    write_statistics=False,
    write_page_index=False,
    store_schema=True,
    version="2.6",
    data_page_version="1.0",
)


def file_name(shard_index: int) -> str:
    return f"shard-{shard_index:05d}.parquet"


def split_of(sample_id) -> np.ndarray:
    """Split code (index into ``SPLITS``) of sample ids (B,) int64 -> (B,) int8.

    A 64-bit mix (splitmix64) of the id alone, so the split of a shot does not depend on
    the seed, the shard size or the number of workers.
    """
    z = np.asarray(sample_id, dtype=np.uint64) + np.uint64(0x9E3779B97F4A7C15)
    with np.errstate(over="ignore"):
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    u = (z >> np.uint64(11)).astype(np.float64) / float(1 << 53)
    edges = np.cumsum(SPLIT_SHARES)[:-1]
    return np.searchsorted(edges, u, side="right").astype(np.int8)


def dictionary(codes, values) -> pa.DictionaryArray:
    """Dictionary column from int codes (B,) into ``values``; -1 -> null."""
    codes = np.asarray(codes)
    idx = pa.array(codes.astype(np.int8 if len(values) < 127 else np.int16), mask=codes < 0)
    return pa.DictionaryArray.from_arrays(idx, pa.array(list(values), pa.string()))


def fixed_list(array) -> pa.FixedSizeListArray:
    """Nested fixed-size list column from a (B, d1[, d2]) array, stored as float32."""
    a = np.ascontiguousarray(array, dtype=np.float32)
    out: pa.Array = pa.array(a.reshape(-1))
    for d in reversed(a.shape[1:]):
        out = pa.FixedSizeListArray.from_arrays(out, d)
    return out


def build_table(columns: dict[str, object], meta: dict) -> pa.Table:
    """Arrow table of one shard from NumPy columns (keys as in the module docstring;
    categorical ones as int codes, arrays as (B, ...) floats, strings as object arrays).
    ``instruction.*`` columns whose name is in ``low_level`` of ``meta`` become
    dictionaries over those values."""
    low = meta.get("low_level_values", {})
    arrays, names = [], []
    for name, col in columns.items():
        if name in CATEGORICAL:
            arr = dictionary(col, CATEGORICAL[name])
        elif name in low:
            arr = dictionary(col, low[name])
        elif name in ARRAYS:
            arr = fixed_list(col)
        else:
            col = np.asarray(col)
            if col.dtype.kind == "f":
                arr = pa.array(col.astype(np.float32))
            elif col.dtype.kind == "O" or col.dtype.kind == "U":
                arr = pa.array(col.tolist(), pa.string())
            else:
                arr = pa.array(col)
        arrays.append(arr)
        names.append(name)
    schema_meta = {META_KEY: json.dumps(meta, sort_keys=True).encode()}
    return pa.Table.from_arrays(arrays, names=names).replace_schema_metadata(schema_meta)


def to_parquet_bytes(table: pa.Table) -> bytes:
    """Serialize deterministically (same table -> same bytes)."""
    dict_cols = [f.name for f in table.schema if pa.types.is_dictionary(f.type)]
    buf = io.BytesIO()
    pq.write_table(
        table, buf, row_group_size=max(len(table), 1), use_dictionary=dict_cols,
        **_WRITE_OPTIONS,
    )
    return buf.getvalue()


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def open_shard(path: Path) -> pq.ParquetFile:
    """Open a shard (memory-mapped) after checking it is one of ours; ``InputError`` naming
    the file otherwise."""
    path = Path(path)
    try:
        pf = pq.ParquetFile(pa.memory_map(str(path), "r"))
    except FileNotFoundError:
        raise InputError(f"{path}: shard file is missing") from None
    except (pa.ArrowException, OSError) as err:
        raise InputError(f"{path}: not a readable Parquet shard ({err})") from None
    meta = (pf.schema_arrow.metadata or {}).get(META_KEY)
    if meta is None:
        raise InputError(f"{path}: a Parquet file but not a {FORMAT_NAME} shard (no {META_KEY.decode()} metadata)")
    try:
        info = json.loads(meta)
    except json.JSONDecodeError:
        raise InputError(f"{path}: damaged {META_KEY.decode()} metadata") from None
    if info.get("format_version") != FORMAT_VERSION:
        raise InputError(
            f"{path}: shard format version {info.get('format_version')!r}, this LensCraft reads {FORMAT_VERSION}"
        )
    return pf


def shard_meta(path: Path) -> dict:
    """The ``lenscraft.dataset`` metadata of a shard."""
    return json.loads(open_shard(path).schema_arrow.metadata[META_KEY])


def read_table(path: Path, columns: list[str] | None = None) -> pa.Table:
    """Read a shard (memory-mapped; whole columns, no per-row Python objects)."""
    pf = open_shard(path)
    try:
        return pf.read(columns=columns)
    except (pa.ArrowException, OSError) as err:
        raise InputError(f"{path}: damaged Parquet shard ({err})") from None
    except KeyError as err:
        raise InputError(f"{path}: shard lacks column {err}") from None


def column_numpy(table: pa.Table, name: str, n_frames: int | None = None) -> np.ndarray:
    """One column as NumPy: fixed-size lists as (B, ...) float32 views of the Arrow buffer,
    dictionaries as int codes into their vocabulary (-1 = null), strings as object arrays."""
    col = table.column(name).combine_chunks() if table.num_rows else table.column(name)
    if isinstance(col, pa.ChunkedArray):  # empty table
        col = pa.concat_arrays(col.chunks) if col.num_chunks else pa.array([], col.type)
    typ = col.type
    if pa.types.is_fixed_size_list(typ):
        shape = []
        flat = col
        while pa.types.is_fixed_size_list(flat.type):
            shape.append(flat.type.list_size)
            flat = flat.flatten()
        return flat.to_numpy(zero_copy_only=True).reshape((len(col), *shape))
    if pa.types.is_dictionary(typ):
        return dictionary_codes(col, name)
    if pa.types.is_string(typ) or pa.types.is_large_string(typ):
        return np.asarray(col.to_numpy(zero_copy_only=False), dtype=object)
    return col.to_numpy(zero_copy_only=False)


def dictionary_codes(col: pa.DictionaryArray, name: str) -> np.ndarray:
    """Int codes of a dictionary column into the column's vocabulary (mapped by value, so
    a writer that reorders dictionaries cannot shift codes). -1 = null."""
    values = CATEGORICAL.get(name)
    dict_values = col.dictionary.to_pylist()
    if values is None:
        values = dict_values
    lookup = {v: i for i, v in enumerate(values)}
    try:
        remap = np.array([lookup[v] for v in dict_values] + [-1], dtype=np.int64)
    except KeyError as err:
        raise InputError(f"column {name}: unknown value {err} (allowed: {', '.join(values)})") from None
    idx = col.indices.fill_null(-1).to_numpy(zero_copy_only=False).astype(np.int64)
    return remap[idx]  # -1 picks the trailing -1
