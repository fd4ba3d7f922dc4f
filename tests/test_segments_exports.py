"""Segment markers in the exports (DESIGN.md §6, docs/formats.md): Blender timeline markers,
USD customData, glTF extras and the CSV segment/cut columns, read back with the formats'
own readers (bpy, pxr, pygltflib, csv) and through ``lenscraft import``; resampled exports
carry each boundary to the first frame at or after its time; one-segment shots mark
nothing (the CSV says segment 1 throughout)."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from test_formats_tools import _bpy_python, fake_bpy, random_shot, validate_gltf

from lenscraft.cli import main
from lenscraft.formats import export, import_file
from lenscraft.preview.demo import demo_sequence, demo_trajectory
from lenscraft.preview.segments import remap_segments, segment_rows


def random_table(rng, n_frames: int, max_segments: int = 5) -> list[dict]:
    """A valid segment table over ``n_frames``: 2..max_segments segments, random cuts."""
    k = int(rng.integers(2, min(max_segments, n_frames) + 1))
    firsts = np.sort(rng.choice(np.arange(1, n_frames), k - 1, replace=False))
    firsts = np.r_[0, firsts]
    lasts = np.r_[firsts[1:] - 1, n_frames - 1]
    return [{"first": int(a), "last": int(b), "cut": bool(i > 0 and rng.random() < 0.4)}
            for i, (a, b) in enumerate(zip(firsts, lasts))]


def segmented(seed: int, subject: bool = True):
    """A random camera path (tests/test_formats_tools.random_shot) with a random table and a
    resolved movement for each segment."""
    rng = np.random.default_rng(1000 + seed)
    traj = random_shot(seed, subject)
    while traj.n_frames < 3:
        seed += 100
        traj = random_shot(seed, subject)
    table = random_table(rng, traj.n_frames)
    names = ["dollyIn", ["truckLeft", "panRight"], "static", "craneUp", ["arcLeft", "zoomIn", "pedestalUp"]]
    traj.extra["segments"] = table
    traj.extra["shot_resolved"] = {"segments": [
        {"movement": {"type": names[k % 5], "pace": ["slow", "normal", "fast"][k % 3],
                      **({"amount": {"angle_deg": 10.0 * (k + 1)}} if k % 2 else {"amount": "small"})},
         "cut": seg["cut"]} for k, seg in enumerate(table)]}
    return traj


CASES = [("sequence", demo_sequence)] + [(f"random{s}", lambda s=s: segmented(s, s % 3 != 2)) for s in range(8)]


def _csv_rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# --- CSV --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name,make", CASES)
def test_csv_segment_and_cut_columns_round_trip(tmp_path, name, make):
    traj = make()
    (path,) = export(traj, "csv", tmp_path / "a.csv")
    rows = _csv_rows(path)
    assert list(rows[0])[-2:] == ["segment", "cut"]
    seg = np.array([int(r["segment"]) for r in rows])
    cut = np.array([int(r["cut"]) for r in rows])
    for k, s in enumerate(traj.segments):
        assert (seg[s["first"]:s["last"] + 1] == k + 1).all()
        assert cut[s["first"]] == int(s["cut"]) and not cut[s["first"] + 1:s["last"] + 1].any()
    back = import_file(path)
    assert back.segments == traj.segments
    # relative poses and centimetres change no frame's segment
    (rel,) = export(traj, "csv", tmp_path / "r.csv", relative=True, unit_scale=100.0)
    assert import_file(rel).segments == traj.segments


def test_csv_of_a_one_segment_shot(tmp_path):
    (path,) = export(demo_trajectory(20), "csv", tmp_path / "a.csv")
    rows = _csv_rows(path)
    assert {r["segment"] for r in rows} == {"1"} and {r["cut"] for r in rows} == {"0"}
    back = import_file(path)
    assert "segments" not in back.extra and len(back.segments) == 1


def test_csv_without_segment_columns_is_one_segment(tmp_path):
    (tmp_path / "a.csv").write_text("x,y,z,qx,qy,qz,qw,time\n0,0,0,0,0,0,1,0\n1,0,0,0,0,0,1,0.5\n")
    assert import_file(tmp_path / "a.csv").segments == [{"first": 0, "last": 1, "cut": False}]


@pytest.mark.parametrize("segment,cut,line,word", [
    ([1, 1, 3], [0, 0, 0], 4, "segment 3 after 1"),
    ([2, 2, 2], [0, 0, 0], 2, "segment 2 after nothing"),
    ([1, 2, 1], [0, 0, 0], 4, "segment 1 after 2"),
    ([1, 1.5, 2], [0, 0, 0], 3, "segment 1.5"),
    ([1, 1, 2], [0, 1, 0], 3, "cut 1"),
    ([1, 1, 2], [1, 0, 0], 2, "cut 1"),
    ([1, 1, 2], [0, 0, 2], 4, "cut 2"),
])
def test_csv_bad_segment_columns_exit_2(tmp_path, capsys, segment, cut, line, word):
    rows = [f"{i},{i / 30},0,0,{i},0,0,0,1,35,{s},{c}" for i, (s, c) in enumerate(zip(segment, cut))]
    (tmp_path / "a.csv").write_text("frame,time,x,y,z,qx,qy,qz,qw,focal_mm,segment,cut\n" + "\n".join(rows) + "\n")
    out = tmp_path / "t.json"
    assert main(["import", str(tmp_path / "a.csv"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"line {line}" in err and word in err and "segment" in err
    assert not out.exists()


# --- resampled exports --------------------------------------------------------------------------


def test_remap_keeps_each_boundary_at_its_time():
    """Over many tables and frame counts: every carried boundary is the first new frame at or
    after its old time, segments stay in order and cover every frame, and a segment that
    keeps no frame is dropped with its cut passed on."""
    rng = np.random.default_rng(7)
    for _ in range(400):
        n_src = int(rng.integers(3, 200))
        table = random_table(rng, n_src, 8)
        n_dst = int(rng.integers(2, 300))
        out = remap_segments(table, n_src, n_dst)
        assert out[0]["first"] == 0 and out[-1]["last"] == n_dst - 1
        for a, b in zip(out, out[1:]):
            assert b["first"] == a["last"] + 1 and a["last"] >= a["first"]
        for s in out:
            t_old = table[s["source"]]["first"] / (n_src - 1)
            if s["first"] > 0:
                assert s["first"] / (n_dst - 1) >= t_old - 1e-12 > (s["first"] - 1) / (n_dst - 1)
        kept = {s["source"] for s in out}
        for k, seg in enumerate(table):  # a kept cut stays a cut
            if seg["cut"] and k in kept:
                assert next(s for s in out if s["source"] == k)["cut"]
        if n_dst >= n_src:  # upsampling keeps every segment
            assert [s["source"] for s in out] == list(range(len(table)))


@pytest.mark.parametrize("frames,fps", [(40, None), (None, 24.0), (300, 60.0)])
def test_resampled_export_moves_markers_with_time(tmp_path, frames, fps):
    traj = demo_sequence(30.0)
    (path,) = export(traj, "csv", tmp_path / "a.csv", frames=frames, fps=fps)
    back = import_file(path)
    n = back.n_frames
    expect = remap_segments(traj.segments, traj.n_frames, n)
    assert [(s["first"], s["cut"]) for s in back.segments] == [(s["first"], s["cut"]) for s in expect]
    (glb,) = export(traj, "gltf", tmp_path / "a.glb", frames=frames, fps=fps)
    assert import_file(glb).segments == back.segments


# --- glTF -------------------------------------------------------------------------------------


def _gltf_segments(path):
    import pygltflib

    g = pygltflib.GLTF2().load(str(path))
    cam = next(n for n in g.nodes if n.camera is not None)
    return cam.extras


@pytest.mark.parametrize("name,make", CASES[:5])
def test_gltf_extras_list_segments_in_seconds(tmp_path, name, make):
    traj = make()
    (path,) = export(traj, "gltf", tmp_path / "a.glb")
    extras = _gltf_segments(path)
    marks = extras["lenscraft_segments"]
    rows = segment_rows(traj)
    assert [(m["first"], m["last"], m["cut"]) for m in marks] == [(s["first"], s["last"], s["cut"]) for s in traj.segments]
    for m, r in zip(marks, rows):
        assert m["start_s"] == pytest.approx(m["first"] / traj.fps)
        assert m["label"] == r["label"] and m["number"] == r["number"]
    assert [m["end_s"] for m in marks[:-1]] == pytest.approx([m["start_s"] for m in marks[1:]])
    assert marks[-1]["end_s"] == pytest.approx(traj.duration)
    assert extras["lenscraft"]["fps"] == traj.fps  # the existing metadata stays
    assert import_file(path).segments == traj.segments
    report = validate_gltf(path)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0


def test_gltf_of_one_segment_has_no_segment_extras(tmp_path):
    traj = demo_trajectory(12)
    traj.extra["segments"] = [{"first": 0, "last": 11, "cut": False}]
    (path,) = export(traj, "gltf", tmp_path / "a.glb")
    assert "lenscraft_segments" not in _gltf_segments(path)
    assert "segments" not in import_file(path).extra


def test_gltf_bad_segment_extras(tmp_path):
    import pygltflib

    (path,) = export(demo_sequence(), "gltf", tmp_path / "a.glb")
    g = pygltflib.GLTF2().load(str(path))
    g.nodes[0].extras["lenscraft_segments"][1]["first"] = 3  # overlaps segment 1
    g.save(str(tmp_path / "b.glb"))
    assert main(["import", str(tmp_path / "b.glb"), "-o", str(tmp_path / "t.json")]) == 2
    assert not (tmp_path / "t.json").exists()


# --- USD --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name,make", CASES[:5])
def test_usd_camera_custom_data(tmp_path, name, make):
    from pxr import Usd, UsdGeom

    traj = make()
    (path,) = export(traj, "usd", tmp_path / "a.usda")
    stage = Usd.Stage.Open(str(path))
    cam = stage.GetPrimAtPath("/World/Camera")
    assert cam.IsA(UsdGeom.Camera)
    d = cam.GetCustomDataByKey("lenscraft:segments")
    segs = traj.segments
    assert list(d["first"]) == [s["first"] for s in segs] and list(d["last"]) == [s["last"] for s in segs]
    assert list(d["cut"]) == [s["cut"] for s in segs]
    assert list(d["label"]) == [r["label"] for r in segment_rows(traj)]
    # time codes are frames: a boundary's time code is its frame, the stage's clock the fps
    assert list(d["startTimeCode"]) == pytest.approx([s["first"] for s in segs])
    assert list(d["endTimeCode"]) == pytest.approx([s["first"] for s in segs[1:]] + [traj.n_frames - 1])
    assert stage.GetTimeCodesPerSecond() == pytest.approx(traj.fps)
    assert import_file(path).segments == segs


def test_usd_of_one_segment_has_no_segment_data(tmp_path):
    from pxr import Usd

    (path,) = export(demo_trajectory(12), "usd", tmp_path / "a.usda")
    assert Usd.Stage.Open(str(path)).GetPrimAtPath("/World/Camera").GetCustomDataByKey("lenscraft:segments") is None


# --- Blender ----------------------------------------------------------------------------------


def _markers_in_recorder(path, monkeypatch):
    bpy, scene, objects, made = fake_bpy()
    marks = []
    scene.timeline_markers = type("Markers", (), {"new": staticmethod(lambda name, frame: marks.append((name, frame)))})()
    monkeypatch.setitem(sys.modules, "bpy", bpy)
    exec(compile(path.read_text(), str(path), "exec"), {"__name__": "__main__"})
    return marks


@pytest.mark.parametrize("name,make", CASES)
def test_blender_markers_in_recorder(tmp_path, monkeypatch, name, make):
    traj = make()
    (path,) = export(traj, "blender", tmp_path / "shot.py")
    marks = _markers_in_recorder(path, monkeypatch)
    rows = segment_rows(traj)
    assert [f for _, f in marks] == [r["first"] + 1 for r in rows]  # Blender frame = frame + 1
    for (label, _), r in zip(marks, rows):
        assert len(label.encode()) <= 63
        assert label.startswith(f"{'cut ' if r['cut'] else ''}{r['number']} ")
        assert r["label"].startswith(label.split(" ", 2 if r["cut"] else 1)[-1].rstrip("…"))


def test_blender_one_segment_has_no_markers(tmp_path, monkeypatch):
    (path,) = export(demo_trajectory(12), "blender", tmp_path / "shot.py")
    assert "timeline_markers.new" in path.read_text()  # the script knows how ...
    assert _markers_in_recorder(path, monkeypatch) == []  # ... and makes none


_PROBE = """
import json, sys
import bpy
exec(compile(open(SCRIPT).read(), SCRIPT, "exec"), {"__name__": "__main__"})
scene = bpy.context.scene
print("RESULT" + json.dumps(sorted([m.frame, m.name] for m in scene.timeline_markers)))
"""


def test_blender_markers_in_real_bpy(tmp_path):
    exe = _bpy_python()
    traj = demo_sequence(24.0)
    traj.extra["shot_resolved"]["segments"][0]["movement"]["type"] = ["truckRight", "dollyIn", "panLeft", "tiltUp"]
    (path,) = export(traj, "blender", tmp_path / "shot.py")
    done = subprocess.run([exe, "-c", f"SCRIPT = {str(path)!r}\n" + _PROBE], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    marks = json.loads(done.stdout.split("RESULT", 1)[1])
    rows = segment_rows(traj)
    assert [f for f, _ in marks] == [r["first"] + 1 for r in rows]
    assert marks[1][1] == "2 static" and marks[2][1] == "cut 3 craneUp (30°)"
    assert marks[0][1].startswith("1 truckRight + dollyIn + panLeft")


# --- through the installed command, on a v2 shot the simulator films ------------------------


def test_shoot_a_sequence_then_export_its_markers(tmp_path):
    """`lenscraft shoot` a three-beat v2 spec with a cut, then `lenscraft export` it to CSV,
    glTF, USD and Blender: every file marks the simulator's own segment table."""
    spec = {"subject": {"class": "human"}, "fps": 24,
            "initial": {"shot_size": "longShot"},
            "segments": [{"movement": {"type": ["truckRight", "dollyIn"], "pace": "slow"}, "duration_s": 1.0},
                         {"movement": {"type": "static"}, "duration_s": 0.5},
                         {"cut": True, "initial": {"shot_size": "closeUp", "subject_view": "back"},
                          "movement": {"type": "craneUp", "amount": {"angle_deg": 20}}, "duration_s": 1.0}]}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    run = subprocess.run(["lenscraft", "shoot", "--spec", str(tmp_path / "spec.json"), "--out", str(tmp_path / "s")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    from lenscraft.trajectory import Trajectory

    traj = Trajectory.load(tmp_path / "s" / "trajectory.json")
    segs = traj.segments
    assert len(segs) == 3 and [s["cut"] for s in segs] == [False, False, True]
    assert (tmp_path / "s" / "preview.png").stat().st_size > 10_000
    for fmt, name in (("csv", "a.csv"), ("gltf", "a.glb"), ("usd", "a.usda")):
        out = tmp_path / name
        done = subprocess.run(["lenscraft", "export", str(tmp_path / "s" / "trajectory.json"), "-f", fmt, "-o", str(out)],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        assert import_file(out).segments == segs, fmt
    done = subprocess.run(["lenscraft", "export", str(tmp_path / "s" / "trajectory.json"), "-f", "blender",
                           "-o", str(tmp_path / "shot.py")], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "shot.py").read_text()
    data = json.loads(text[text.index("DATA = ") + 7:text.index("\n", text.index("DATA = "))])
    assert [m["frame"] for m in data["markers"]] == [s["first"] + 1 for s in segs]
    assert data["markers"][2]["name"].startswith("cut 3 craneUp")
