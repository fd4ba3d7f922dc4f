"""The v2 dataset mix (``lenscraft dataset generate --mix v2``) through the installed CLI:
deterministic across worker counts, resumable, checksummed, balanced over segment counts,
1-12 s at 24/25/30 fps, and every row's captions say every segment."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from lenscraft.language.captions import VERB
from lenscraft.language.schema import parse_shot

N = 160


def _generate(out: Path, workers: int) -> dict:
    subprocess.run(["lenscraft", "dataset", "generate", "--mix", "v2", "--samples", str(N),
                    "--shard-size", "80", "--seed", "3", "--workers", str(workers), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    return json.loads((out / "manifest.json").read_text())


@pytest.fixture(scope="module")
def v2_data(tmp_path_factory):
    root = tmp_path_factory.mktemp("v2")
    return root / "one", _generate(root / "one", 1), root


def test_same_bytes_with_two_workers_and_after_a_resume(v2_data):
    one, manifest, root = v2_data
    two = _generate(root / "two", 2)
    sums = lambda m: [m["shards"][k]["sha256"] for k in sorted(m["shards"])]  # noqa: E731
    assert sums(manifest) == sums(two) and len(sums(two)) == 2
    (root / "two" / "shard-00001.parquet").unlink()
    again = _generate(root / "two", 2)
    assert sums(again) == sums(manifest) and again["last_run"]["shards_made"] == 1


def test_rows_last_as_long_as_their_segments_and_say_every_one(v2_data):
    one, manifest, _ = v2_data
    table = pq.read_table(one / "shard-00000.parquet").to_pylist()
    counts = manifest["value_counts"]["n_segments"]
    assert set(counts) == {"1", "2", "3", "4"} and min(counts.values()) > N / 4 * 0.6
    for row in table:
        resolved = json.loads(row["shot_resolved"])
        total = sum(s["duration_s"] for s in resolved["segments"])
        assert row["fps"] in (24.0, 25.0, 30.0)
        assert 1.0 - 1e-4 <= total <= 12.0 + 1e-4  # durations are stored to 6 decimals
        assert row["n_frames"] == round(row["fps"] * total) + 1 == len(row["camera.position"])
        first, last = row["segments.first"], row["segments.last"]
        assert first[0] == 0 and last[-1] == row["n_frames"] - 1
        assert all(b + 1 == a for a, b in zip(first[1:], last[:-1]))
        shot = parse_shot(json.loads(row["shot"]))
        assert len(shot.segments) == row["n_segments"] == len(first)
        at = 0
        for k, seg in enumerate(shot.segments):
            verb = VERB[seg.movement.names()[0]]
            found = row["caption"].find(verb, at)
            assert found >= at, (row["caption"], verb)
            at = found
            assert f"segment {k + 1}" in row["caption_low"]
        assert [s.cut for s in shot.segments] == row["segments.cut"]


def test_a_row_reads_back_as_a_trajectory_with_its_segments(v2_data, tmp_path):
    one, _, _ = v2_data
    out = tmp_path / "row.json"
    subprocess.run(["lenscraft", "dataset", "show", str(one), "--index", "5", "--out", str(out)],
                   check=True, capture_output=True)
    doc = json.loads(out.read_text())
    assert doc["segments"][-1]["last"] == len(doc["camera"]["position"]) - 1
    assert parse_shot(doc["shot"]).segments is not None
    assert np.isfinite(np.asarray(doc["camera"]["position"])).all()
