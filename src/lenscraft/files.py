"""Reading and writing the user's files, with one kind of error: ``InputError`` naming the
path (missing, a folder, not text, unreadable, unwritable). Every write goes through a
temporary name in the target folder and a rename, so readers never see half a file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from lenscraft.errors import InputError

#: the shipped weights (package data: model, judge, baselines, translator), the one home of
#: this folder's location
WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"

#: the largest file LensCraft reads as a document (spec, trajectory, keyframes, camera
#: file): 36,000 frames of a trajectory file are about 15 MB of JSON
MAX_READ_BYTES = 256 * 1024 * 1024

_UMASK = os.umask(0)
os.umask(_UMASK)


def _reason(err: OSError) -> str:
    return err.strerror or type(err).__name__


def read_bytes(path: str | Path, limit: int = MAX_READ_BYTES) -> bytes:
    """The bytes of a regular file; ``InputError`` naming ``path`` otherwise."""
    path = Path(path)
    try:
        if path.is_dir():
            raise InputError(f"cannot read {path}: it is a folder, not a file")
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except InputError:
        raise
    except OSError as err:
        raise InputError(f"cannot read {path}: {_reason(err)}") from None
    if len(data) > limit:
        raise InputError(f"cannot read {path}: larger than the {limit // (1024 * 1024)} MiB "
                         "limit for one document")
    return data


def read_text(path: str | Path, limit: int = MAX_READ_BYTES) -> str:
    """A UTF-8 text file as ``str``; a binary file (an image, a Parquet shard) is an
    ``InputError`` naming ``path``."""
    data = read_bytes(path, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{path}: not a UTF-8 text file (byte {err.start} is "
                         f"0x{data[err.start]:02x}); expected JSON or YAML text") from None


def write_text_atomic(path: str | Path, text: str | bytes) -> Path:
    """Write a file so that readers never see half of it: temporary file in the same
    folder, fsync, then ``os.replace``. ``InputError`` naming the path when the folder
    cannot be made or written, or when ``path`` is an existing folder."""
    path = Path(path)
    try:
        if path.is_dir():
            raise InputError(f"cannot write {path}: it is a folder; give a file name")
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise InputError(f"cannot write to {path.parent}: {_reason(err)}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(text.encode() if isinstance(text, str) else text)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file normal permissions
        os.replace(tmp, path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"cannot write {path}: {_reason(err)}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
