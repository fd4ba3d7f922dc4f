"""Hostile and careless input through the installed ``lenscraft`` command, as a user runs it
(a subprocess): every case exits 2 with one ``error:`` line on stderr, no traceback, and
leaves the working folder exactly as it was (no file written, changed or half-made)."""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from lenscraft.formats import export
from lenscraft.geometry.rotations import look_at_quat
from lenscraft.trajectory import SubjectTrack, Trajectory

pytestmark = pytest.mark.slow

LENSCRAFT = shutil.which("lenscraft") or pytest.fail("the lenscraft command is not installed")


def _good() -> Trajectory:
    t = 10
    eye = np.column_stack([np.linspace(-1, 1, t), np.full(t, 1.6), np.full(t, 4.0)])
    subject = SubjectTrack(np.tile([0.0, 0.875, 0.0], (t, 1)), [0.5, 1.75, 0.3], 0.0, "human")
    return Trajectory(eye, look_at_quat(eye, subject.center), np.full(t, 35.0), 30.0,
                      subject=subject)


def _variant(doc: dict, change) -> dict:
    d = copy.deepcopy(doc)
    change(d)
    return d


def _zero_frames(d):
    for k in ("position", "rotation", "focal_length_mm"):
        d["camera"][k] = []
    del d["subject"]


def _one_frame(d):
    for k in ("position", "rotation", "focal_length_mm"):
        d["camera"][k] = d["camera"][k][:1]
    del d["subject"]


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> Path:
    """One folder of inputs, good and bad; each case runs in a fresh copy of it."""
    root = tmp_path_factory.mktemp("inputs")
    good = _good()
    good.save(root / "good.json")
    doc = good.to_dict()
    bad = {
        "fps_thirty.json": lambda d: d.update(fps="thirty"),
        "short_subject.json": lambda d: d["subject"].update(center=d["subject"]["center"][:3]),
        "zero_frames.json": _zero_frames,
        "one_frame.json": _one_frame,
        "far.json": lambda d: d["camera"]["position"].__setitem__(0, [1e308, 0.0, 0.0]),
        "tiny_subject.json": lambda d: d["subject"].update(size=[1e-300] * 3),
        "long_quat.json": lambda d: d["camera"]["rotation"].__setitem__(2, [0.0, 0.0, 0.0, 2.0]),
        "nan.json": lambda d: d["camera"]["focal_length_mm"].__setitem__(1, float("nan")),
        "huge_focal.json": lambda d: d["camera"].update(focal_length_mm=[1e300] * 10),
        "sensor_text.json": lambda d: d["camera"].update(sensor_mm="full frame"),
        "ragged.json": lambda d: d["camera"]["position"].__setitem__(4, [1.0, 2.0]),
    }
    for name, change in bad.items():
        (root / name).write_text(json.dumps(_variant(doc, change)))
    (root / "bin.png").write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe\x00\x01binary")
    (root / "folder").mkdir()
    (root / "folder" / "keep.txt").write_text("an existing folder's file\n")
    export(good, "re10k", root / "good_re10k.txt")
    export(good, "usd", root / "good.usda")
    usd = (root / "good.usda").read_bytes()
    (root / "empty.usda").write_bytes(b"")
    (root / "truncated.usda").write_bytes(usd[: len(usd) // 3])
    lines = (root / "good_re10k.txt").read_text().splitlines()
    rows = lines[1:]
    rows[3], rows[4] = rows[4], rows[3]  # timestamps go back once
    (root / "backwards_re10k.txt").write_text("\n".join([lines[0], *rows]) + "\n")
    eye = np.eye(4).ravel().tolist()
    (root / "ns_wide.json").write_text(json.dumps({
        "camera_path": [{"camera_to_world": eye, "fov": "wide", "aspect": 1.78}] * 3, "fps": 30}))
    (root / "tiny_spec.json").write_text(json.dumps({"subject": {"class": "human",
                                                                 "size": [1e-300] * 3}}))
    (root / "spec_list.yaml").write_text("- just\n- a list\n")
    return root


def _snapshot(root: Path) -> dict[str, tuple[int, str]]:
    """Every file and folder under ``root``: relative path -> (mode, content hash)."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        if p.is_dir():
            out[rel] = (p.stat().st_mode, "dir")
        else:
            out[rel] = (p.stat().st_mode, hashlib.sha256(p.read_bytes()).hexdigest())
    return out


def lenscraft(args: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1"}
    return subprocess.run([LENSCRAFT, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


CASES = {
    # usage errors: one line and a hint
    "missing --out": ["shoot", "--shot", "CU"],
    "unknown option": ["shoot", "--out", "o", "--bogus"],
    "unknown command": ["nosuch"],
    "--frames abc": ["shoot", "--frames", "abc", "--out", "o"],
    "missing --format": ["export", "good.json", "--out", "x.glb"],
    "--seed -1": ["shoot", "--seed", "-1", "--out", "o"],
    # files: binary, missing, a folder, /proc, unwritable
    "binary spec": ["shoot", "--spec", "bin.png", "--out", "o"],
    "binary trajectory": ["inspect", "bin.png"],
    "missing spec": ["shoot", "--spec", "missing.json", "--out", "o"],
    "folder as spec": ["shoot", "--spec", "folder", "--out", "o"],
    "folder as trajectory": ["inspect", "folder"],
    "spec not a mapping": ["shoot", "--spec", "spec_list.yaml", "--out", "o"],
    "unreadable /proc file": ["inspect", "/proc/self/mem"],
    "shoot --out under /proc": ["shoot", "--shot", "CU", "--out", "/proc/lenscraft-test/o"],
    "export --out under /proc": ["export", "good.json", "-f", "csv", "--out", "/proc/x.csv"],
    "import --out under /proc": ["import", "good_re10k.txt", "--out", "/proc/x.json"],
    "view --out under /proc": ["view", "good.json", "--no-open", "--out", "/proc/x.html"],
    "schema --out under /proc": ["schema", "--out", "/proc/x.json"],
    "export --out a folder": ["export", "good.json", "-f", "gltf", "--out", "folder"],
    "import --out a folder": ["import", "good_re10k.txt", "--out", "folder"],
    "view --out a folder": ["view", "good.json", "--no-open", "--out", "folder"],
    # trajectory documents: one validator
    "fps thirty": ["inspect", "fps_thirty.json"],
    "subject track shorter": ["inspect", "short_subject.json"],
    "0 frames": ["inspect", "zero_frames.json"],
    "1 frame": ["export", "one_frame.json", "-f", "csv", "--out", "e.csv"],
    "non-unit quaternion": ["inspect", "long_quat.json"],
    "NaN focal length": ["inspect", "nan.json"],
    "focal length 1e300": ["inspect", "huge_focal.json"],
    "sensor as text": ["inspect", "sensor_text.json"],
    "ragged positions": ["inspect", "ragged.json"],
    "view of 1e308": ["view", "far.json", "--no-open", "--out", "v.html"],
    "gltf of 1e308": ["export", "far.json", "-f", "gltf", "--out", "far.glb"],
    "inspect of 1e308": ["inspect", "far.json"],
    "subject of 1e-300 m (file)": ["inspect", "tiny_subject.json"],
    "subject of 1e-300 m (flag)": ["shoot", "--subject-size", "1e-300", "1", "1", "--out", "o"],
    "subject of 1e-300 m (spec)": ["shoot", "--spec", "tiny_spec.json", "--out", "o"],
    # other tools' files
    "nerfstudio fov wide": ["import", "ns_wide.json", "--out", "i.json"],
    "empty USD": ["import", "empty.usda", "--out", "i.json"],
    "truncated USD": ["import", "truncated.usda", "--out", "i.json"],
    "re10k timestamps backwards": ["import", "backwards_re10k.txt", "-f", "re10k", "--out", "i.json"],
    # limits, refused before any work
    "export --frames 1e7": ["export", "good.json", "-f", "csv", "--out", "e.csv", "--frames", "10000000"],
    "export --fps 1e9": ["export", "good.json", "-f", "csv", "--out", "e.csv", "--fps", "1e9"],
    "dataset --frames 1e8": ["dataset", "generate", "--samples", "10", "--frames", "100000000",
                             "--out", "ds"],
    "dataset samples x frames": ["dataset", "generate", "--samples", "100000000", "--out", "ds"],
    "dataset shard too big": ["dataset", "generate", "--samples", "2000", "--frames", "30000",
                              "--out", "ds"],
    "shoot --export pdf": ["shoot", "--shot", "CU", "--export", "pdf", "--out", "NEW"],
    "translate --top-k 100000": ["translate", "a close up", "--top-k", "100000"],
    # the other command groups
    "dataset stats of a file": ["dataset", "stats", "bin.png"],
    "dataset generate --fps nan": ["dataset", "generate", "--samples", "5", "--fps", "nan", "--out", "ds"],
    "evaluate report, no dataset": ["evaluate", "report", "--data", "nodata", "--out", "rep"],
    "evaluate baseline, unknown kind": ["evaluate", "baseline", "train", "--kind", "xx", "--data", "nodata"],
    "evaluate metrics, binary file": ["evaluate", "metrics", "--real", "bin.png", "--fake", "bin.png"],
    "train, unknown config": ["train", "--data", "simulate", "--config", "huge", "--out", "runs"],
}


@pytest.mark.parametrize("name", list(CASES))
def test_hostile_input_exits_2_with_one_line_and_changes_nothing(name, files, tmp_path):
    work = tmp_path / "work"
    shutil.copytree(files, work)
    before = _snapshot(work)
    res = lenscraft(CASES[name], work)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2, (name, res.returncode, res.stderr[-2000:])
    assert "Traceback" not in res.stderr, res.stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert "internal error" not in lines[0]
    assert _snapshot(work) == before, f"{name}: the folder changed"


def test_usage_errors_name_the_problem_and_the_help(files, tmp_path):
    res = lenscraft(["shoot", "--frames", "abc", "--out", "o"], tmp_path)
    assert "--frames" in res.stderr and "lenscraft shoot --help" in res.stderr
    res = lenscraft(["shoot", "--seed", "-1", "--out", "o"], tmp_path)
    assert "--seed" in res.stderr


def test_file_errors_name_the_path(files, tmp_path):
    work = tmp_path / "work"
    shutil.copytree(files, work)
    for args, path in ((["shoot", "--spec", "bin.png", "--out", "o"], "bin.png"),
                       (["inspect", "folder"], "folder"),
                       (["export", "good.json", "-f", "csv", "--out", "/proc/x.csv"], "/proc"),
                       (["import", "empty.usda", "--out", "i.json"], "empty.usda"),
                       (["inspect", "fps_thirty.json"], "fps")):
        res = lenscraft(args, work)
        assert path in res.stderr, (args, res.stderr)


def test_bare_command_prints_help_and_exits_2(tmp_path):
    for args in ([], ["dataset"]):
        res = lenscraft(args, tmp_path)
        assert res.returncode == 2
        assert "Usage" in res.stdout and "Traceback" not in res.stderr
        assert list(tmp_path.iterdir()) == []


def test_verbose_keeps_the_traceback(files, tmp_path):
    res = lenscraft(["--verbose", "inspect", str(files / "fps_thirty.json")], tmp_path)
    assert res.returncode != 0
    assert "Traceback" in res.stderr and "InputError" in res.stderr


def test_good_input_still_works(files, tmp_path):
    """The same folder's good files pass, so the cases above fail for their own reason."""
    work = tmp_path / "work"
    shutil.copytree(files, work)
    for args in (["inspect", "good.json", "--json"],
                 ["export", "good.json", "-f", "gltf", "--out", "out/good.glb"],
                 ["import", "good_re10k.txt", "-f", "re10k", "--out", "out/back.json"],
                 ["import", "good.usda", "--out", "out/usd.json"]):
        res = lenscraft(args, work)
        assert res.returncode == 0, (args, res.stderr)
