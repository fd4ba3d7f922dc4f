"""Datasets are checked on read, and a killed ``generate`` leaves no process behind.

* A shard with one flipped byte, or cut short, is refused by ``dataset stats``, ``dataset
  show``, ``read_rows`` and the torch dataset: the error names the shard and the command
  that remakes it, and that command does.
* SIGKILL the parent of ``lenscraft dataset generate --workers 2``: no worker outlives it,
  and a rerun with the same settings finishes the dataset with the same bytes.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from lenscraft.dataset import TrajectoryDataset, generate, read_rows
from lenscraft.errors import InputError

LENSCRAFT = shutil.which("lenscraft") or pytest.fail("the lenscraft command is not installed")


def _cli(*args: str, cwd: Path | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([LENSCRAFT, *args], capture_output=True, text=True, timeout=timeout, cwd=cwd)


def _shard_bytes(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(root.glob("shard-*.parquet"))}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("ds") / "d"
    generate(root, 60, seed=3, shard_size=20)
    return root


def _flip(path: Path, at: float) -> None:
    data = bytearray(path.read_bytes())
    data[int(len(data) * at)] ^= 0x01
    path.write_bytes(bytes(data))


def _truncate(path: Path, at: float) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * at)])


@pytest.mark.parametrize("damage", [lambda p: _flip(p, 0.5), lambda p: _flip(p, 0.97),
                                    lambda p: _flip(p, 0.05), lambda p: _truncate(p, 0.9),
                                    lambda p: _truncate(p, 0.0)],
                         ids=["flip-middle", "flip-footer", "flip-header", "truncate", "empty"])
def test_damaged_shard_is_refused_everywhere_and_remade(dataset, tmp_path, damage):
    root = tmp_path / "d"
    shutil.copytree(dataset, root)
    good = _shard_bytes(root)
    bad = root / "shard-00001.parquet"
    damage(bad)
    for call in (lambda: read_rows(root, split=None),
                 lambda: TrajectoryDataset(root, split=None)):
        with pytest.raises(InputError, match="shard-00001.parquet.*does not match the manifest") as err:
            call()
        assert "lenscraft dataset generate" in str(err.value)
    for args in (["stats", str(root), "--json"], ["show", str(root), "--index", "25"]):
        res = _cli("dataset", *args)
        assert res.returncode == 2, res.stderr
        assert "shard-00001.parquet" in res.stderr and "Traceback" not in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1
    # a row of an intact shard still reads
    assert _cli("dataset", "show", str(root), "--index", "3").returncode == 0
    # the command the error gives remakes the shard, byte for byte
    message = _cli("dataset", "stats", str(root)).stderr
    command = message.split("`")[1].split()
    assert command[:3] == ["lenscraft", "dataset", "generate"]
    res = _cli(*command[1:])
    assert res.returncode == 0, res.stderr
    assert "1 made, 2 kept" in res.stdout
    assert _shard_bytes(root) == good
    rows = read_rows(root, split=None)
    assert np.all(np.abs(np.linalg.norm(rows["camera.rotation"], axis=-1) - 1) < 1e-4)


def test_missing_shard_is_named(dataset, tmp_path):
    root = tmp_path / "d"
    shutil.copytree(dataset, root)
    (root / "shard-00002.parquet").unlink()
    res = _cli("dataset", "stats", str(root))
    assert res.returncode == 2 and "shard-00002.parquet" in res.stderr and "is missing" in res.stderr


def _children(pid: int) -> set[int]:
    """Live (not zombie) processes whose parent is ``pid``."""
    out = set()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != "Z":
            out.add(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
def test_killed_parent_leaves_no_worker_and_a_rerun_resumes(tmp_path):
    root = tmp_path / "d"
    settings = ["--samples", "600", "--shard-size", "10", "--frames", "30", "--seed", "5"]
    parent = subprocess.Popen([LENSCRAFT, "dataset", "generate", *settings, "--workers", "2",
                               "--out", str(root)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    workers: set[int] = set()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and parent.poll() is None:
        workers = _children(parent.pid)
        if len(workers) >= 2 and list(root.glob("shard-*.parquet")):
            break
        time.sleep(0.05)
    assert parent.poll() is None, "generate finished before it could be killed; make it bigger"
    assert len(workers) >= 2, workers
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.05)
    survivors = [w for w in workers if _alive(w)]
    for w in survivors:  # do not leave them running whatever the outcome
        os.kill(w, signal.SIGKILL)
    assert not survivors, f"workers {survivors} outlived their killed parent"

    manifest = json.loads((root / "manifest.json").read_text())
    assert manifest["complete"] is False
    kept = len(manifest["shards"])
    res = _cli("dataset", "generate", *settings, "--out", str(root))
    assert res.returncode == 0, res.stderr
    assert f"{kept} kept" in res.stdout
    assert not list(root.glob(".*.tmp"))
    fresh = tmp_path / "fresh"
    generate(fresh, 600, seed=5, shard_size=10, frames=30)
    assert _shard_bytes(root) == _shard_bytes(fresh)
