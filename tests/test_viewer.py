"""The viewer page without a browser: one self-contained file, data embedded safely and
faithfully, the CLI command."""

import json
import re

import numpy as np
import pytest

from lenscraft.cli import main
from lenscraft.geometry.rotations import look_at_quat
from lenscraft.preview.demo import demo_trajectory
from lenscraft.trajectory import SubjectTrack, Trajectory
from lenscraft.viewer import build_page, write_page
from lenscraft.viewer.page import script_json, three_manifest

NASTY = '</script><script>window.pwned=1</script><!-- & \u2028 \u2029 "quote" \\ @@APP@@'


def _data(page: str) -> dict:
    m = re.search(r'<script type="application/json" id="lenscraft-data">(.*?)</script>', page, re.DOTALL)
    assert m, "no data element"
    return json.loads(m.group(1))


def _random_trajectory(rng, subject=True, name="human"):
    t = int(rng.integers(2, 40))
    eye = rng.normal(0, 3, (t, 3)) + [0, 3, 0]
    sub = None
    if subject:
        sub = SubjectTrack(rng.normal(0, 1, (t, 3)), rng.uniform(0.1, 3, 3), rng.normal(0, 2, t),
                           name, rng.normal(0, 0.2, 3), rng.uniform(0.05, 0.5, 3))
    target = sub.center if sub is not None else np.zeros((t, 3))
    return Trajectory(eye, look_at_quat(eye, target + [0, 0.01, 0]), rng.uniform(12, 200, t),
                      float(rng.uniform(1, 120)), rng.uniform(5, 40, 2), sub)


def test_page_is_self_contained():
    page = build_page(demo_trajectory(8))
    assert not re.search(r"<script[^>]+\bsrc=", page)
    assert "<link" not in page
    imports = json.loads(re.search(r'<script type="importmap">(.*?)</script>', page, re.DOTALL)
                         .group(1))["imports"]
    assert set(imports) == {"three", "three/core", "three/addons/controls/OrbitControls.js"}
    assert all(u.startswith("data:text/javascript;base64,") for u in imports.values())
    # every import of the app and of the inlined modules is one the map resolves
    import base64

    sources = [base64.b64decode(u.split(",", 1)[1]).decode() for u in imports.values()]
    app = page[page.rindex('<script type="module">'):]
    for src in sources + [app]:
        for spec in re.findall(r"^\s*(?:import|export)\b[^;]*?from\s+'([^']+)'", src, re.MULTILINE):
            assert spec in imports, spec
    assert three_manifest()["version"] == "0.187.0"


def test_data_round_trips_for_many_trajectories(rng):
    for k in range(30):
        traj = _random_trajectory(rng, subject=k % 3 != 0)
        d = _data(build_page(traj))
        assert d["n_frames"] == traj.n_frames and d["fps"] == traj.fps
        np.testing.assert_array_equal(d["position"], traj.position)
        np.testing.assert_array_equal(d["rotation"], traj.rotation)
        np.testing.assert_array_equal(d["focal_length_mm"], traj.focal_length_mm)
        np.testing.assert_array_equal(d["sensor_mm"], traj.sensor_mm)
        assert len(d["time_colors"]) == traj.n_frames
        assert len(d["frustum_depth"]) == traj.n_frames and min(d["frustum_depth"]) > 0
        if traj.subject is None:
            assert d["subject"] is None
        else:
            np.testing.assert_array_equal(d["subject"]["center"], traj.subject.center)
            np.testing.assert_array_equal(d["subject"]["yaw"], traj.subject.yaw)
            np.testing.assert_array_equal(d["subject"]["abox_size"], traj.subject.attention_size)


def test_hostile_text_is_escaped(rng):
    traj = _random_trajectory(rng, name=NASTY)
    traj.shot = {"initial": {"shot_size": NASTY}, "note": NASTY}
    page = build_page(traj)
    raw = page.split('id="lenscraft-data">', 1)[1].split("</script>", 1)[0]
    assert not set("<>&") & set(raw)  # the data element cannot be closed from inside
    assert page.count("<script") == build_page(demo_trajectory(4)).count("<script")
    d = _data(page)
    assert d["subject"]["class"] == NASTY and d["shot"]["note"] == NASTY  # intact
    assert d["title"] == "Camera trajectory"  # a shot that does not parse gets no caption
    title = re.search(r"<title>(.*?)</title>", page, re.DOTALL).group(1)
    assert "<" not in title


def test_script_json_escapes():
    s = script_json({"a": "</script>&\u2028\u2029"})
    assert not set("<>&\u2028\u2029") & set(s)
    assert json.loads(s) == {"a": "</script>&\u2028\u2029"}


def test_caption_and_shot_reach_the_page():
    d = _data(build_page(demo_trajectory(6)))
    assert d["title"].startswith("The shot opens in a full shot")
    assert "arcRight" in d["scd_line"]


def test_cli_view_writes_the_page(tmp_path):
    traj_path = demo_trajectory(10).save(tmp_path / "trajectory.json")
    assert main(["view", str(traj_path), "--no-open"]) == 0
    page = (tmp_path / "trajectory.html").read_text()
    assert _data(page)["n_frames"] == 10
    assert main(["view", str(traj_path), "--no-open", "--out", str(tmp_path / "x" / "p.html")]) == 0
    assert (tmp_path / "x" / "p.html").exists()


def test_cli_view_bad_input(tmp_path, capsys):
    assert main(["view", str(tmp_path / "missing.json"), "--no-open"]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something else"}')
    assert main(["view", str(bad), "--no-open"]) == 2
    assert "lenscraft.trajectory" in capsys.readouterr().err
    assert not (tmp_path / "bad.html").exists()


def test_write_page_atomic(tmp_path):
    from lenscraft.errors import InputError

    (tmp_path / "f").write_text("")
    with pytest.raises(InputError):
        write_page(demo_trajectory(4), tmp_path / "f" / "page.html")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f"]


def test_bundled_three_matches_its_manifest_and_npm(tmp_path):
    """The committed three.js is what build_assets makes from the pinned npm package."""
    import hashlib
    from pathlib import Path

    from lenscraft.viewer.build_assets import build
    from lenscraft.viewer.page import asset

    manifest = three_manifest()
    for name, info in manifest["files"].items():
        assert hashlib.sha256(asset(name).encode()).hexdigest() == info["sha256"], name
    repo = Path(__file__).resolve().parents[1]
    pinned = json.loads((repo / "package.json").read_text())["devDependencies"]["three"]
    assert manifest["version"] == pinned
    if not (repo / "node_modules" / "three").exists():
        pytest.skip("node_modules absent (npm ci): cannot rebuild the assets to compare")
    fresh = build(repo / "node_modules", tmp_path)
    assert fresh == manifest
    for name in manifest["files"]:
        assert (tmp_path / name).read_text() == asset(name)


def test_segments_reach_the_page():
    """The timeline's data: one entry a segment with its frames, times, cut flag, movement
    label and colour; a one-segment shot carries its single segment (drawn as no band)."""
    from lenscraft.preview.demo import demo_sequence

    traj = demo_sequence(25.0)
    d = _data(build_page(traj))
    segs = d["segments"]
    assert [(s["first"], s["last"], s["cut"]) for s in segs] == [
        (t["first"], t["last"], t["cut"]) for t in traj.segments]
    assert [s["label"] for s in segs] == ["truckRight + dollyIn (slow, small)", "static", "craneUp (30°)"]
    assert segs[1]["start_s"] == pytest.approx(segs[1]["first"] / 25.0)
    assert len({s["color"] for s in segs}) == 3
    one = _data(build_page(demo_trajectory(8)))["segments"]
    assert len(one) == 1 and one[0]["label"] == "arcRight" and not one[0]["cut"]
