"""The Blender add-on in real bpy (the bpy venv CI makes, $LENSCRAFT_BPY_PYTHON): the zip
that `lenscraft addon blender` writes installs through Preferences (addon_install), enables,
imports trajectories whose camera F-curves equal the file at every frame, puts a marker on
each segment, and films a shot with a `lenscraft serve` started here."""

import json
import os
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lenscraft
from lenscraft.formats import conventions as cv
from lenscraft.trajectory import Trajectory


def _bpy_python() -> str:
    """$LENSCRAFT_BPY_PYTHON, else the venv .ci/run makes, where it exists."""
    default = Path(os.environ.get("LENSCRAFT_BPY_VENV", Path.home() / ".cache/lenscraft/bpy-venv")) / "bin/python"
    for exe in (os.environ.get("LENSCRAFT_BPY_PYTHON"), str(default)):
        if exe and Path(exe).exists():
            return exe
    pytest.skip("no Python with bpy: the bpy wheel (Python 3.11, numpy<2) lives in its own venv; "
                "`.ci/run` makes it ($HOME/.cache/lenscraft/bpy-venv) and sets LENSCRAFT_BPY_PYTHON")


@pytest.fixture(scope="module")
def addon_zip(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("addon") / "lenscraft_blender.zip"
    done = subprocess.run(["lenscraft", "addon", "blender", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(out) and out.stat().st_size > 0
    return out


# Runs inside Blender's Python: install and enable the zip, then the steps of STEPS, and
# print what the scene holds, read back through the F-curves themselves.
_HARNESS = r'''
import json, sys, bpy
ZIP, STEPS = sys.argv[-2], json.loads(sys.argv[-1])
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
bpy.ops.preferences.addon_enable(module="lenscraft_blender")
import addon_utils
mods = [m.__name__ for m in addon_utils.modules() if addon_utils.check(m.__name__)[1]]

def fcurves(idblock):
    ad = idblock.animation_data
    if ad is None or ad.action is None:
        return []
    if not getattr(ad.action, "is_action_layered", False) and hasattr(ad.action, "fcurves"):
        return list(ad.action.fcurves)
    from bpy_extras import anim_utils
    bag = anim_utils.action_get_channelbag_for_slot(ad.action, ad.action_slot)
    return list(bag.fcurves) if bag else []

def curves(idblock, path, n):
    fc = {(f.data_path, f.array_index): f for f in fcurves(idblock)}
    out = []
    for k in range(n):
        f = fc[(path, k)] if n > 1 else fc[(path, 0)]
        out.append({"keys": len(f.keyframe_points),
                    "interp": sorted({p.interpolation for p in f.keyframe_points}),
                    "held": [round(p.co[0]) for p in f.keyframe_points if p.interpolation == "CONSTANT"],
                    "values": [f.evaluate(t) for t in range(scene.frame_start, scene.frame_end + 1)]})
    return out

results = []
for step in STEPS:
    if step["op"] == "import":
        r = bpy.ops.lenscraft.import_trajectory(filepath=step["path"])
    else:
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=step["cube_location"])
        cube = bpy.context.active_object
        cube.scale = step["cube_scale"]
        cube.select_set(True)
        s = bpy.context.scene.lenscraft
        s.frames, s.fps, s.initial_shot_size = step["frames"], step["fps"], step["shot_size"]
        r = bpy.ops.lenscraft.shoot(prompt=step["prompt"], url=step["url"])
        import lenscraft_blender
        vocab = lenscraft_blender._vocabulary(step["url"], "movement", "type")
        try:  # no service there: the operator refuses and keys nothing
            down = bpy.ops.lenscraft.shoot(prompt="pan left", url=step["down_url"])
        except RuntimeError as err:  # bpy.ops raises the operator's ERROR report
            down = {"ERROR: " + str(err)}
    scene = bpy.context.scene
    cam = bpy.data.objects["LensCraftCamera"]
    box = bpy.data.objects.get("LensCraftSubject")
    out = {"result": sorted(r), "fps": scene.render.fps / scene.render.fps_base,
           "range": [scene.frame_start, scene.frame_end], "scene_camera": scene.camera == cam,
           "sensor": [cam.data.sensor_width, cam.data.sensor_height], "fit": cam.data.sensor_fit,
           "cameras": sorted(o.name for o in bpy.data.objects if o.type == "CAMERA"),
           "markers": sorted([m.name, m.frame] for m in scene.timeline_markers),
           "location": curves(cam, "location", 3), "rotation": curves(cam, "rotation_euler", 3),
           "lens": curves(cam.data, "lens", 1), "modules": mods}
    if step["op"] == "shoot":
        out["vocab"], out["down"] = vocab, sorted(down)
    if box is not None:
        out["box_location"] = curves(box, "location", 3)
        out["box_scale"] = curves(box, "scale", 3)
    results.append(out)
print("RESULT" + json.dumps(results))
'''


def _run_blender(exe: str, addon_zip: Path, steps: list[dict], home: Path) -> list[dict]:
    # Blender's user folder (where addon_install copies the add-on) goes to a temporary one
    env = {**os.environ, "BLENDER_USER_RESOURCES": str(home)}
    done = subprocess.run([exe, "-c", _HARNESS, str(addon_zip), json.dumps(steps)],
                          capture_output=True, text=True, timeout=600, env=env)
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    assert "RESULT" in done.stdout, (done.stdout + done.stderr)[-3000:]
    return json.loads(done.stdout.split("RESULT", 1)[1])


def _values(channels) -> np.ndarray:
    return np.stack([np.asarray(c["values"], float) for c in channels], -1)


def _assert_keys_equal(out: dict, traj: Trajectory) -> None:
    """The camera's F-curves, evaluated at every frame, are the trajectory (1e-5)."""
    t = traj.n_frames
    assert out["result"] == ["FINISHED"] and out["scene_camera"]
    assert out["range"] == [1, t]
    assert out["fps"] == pytest.approx(traj.fps, rel=1e-6)
    assert out["fit"] == "VERTICAL" and out["sensor"] == pytest.approx(traj.sensor_mm.tolist(), rel=1e-6)
    # LINEAR keys, held (CONSTANT) on the last frame before each cut: no slide through a cut
    held = [seg["first"] for seg in traj.segments if seg["cut"]]  # Blender frame = frame + 1
    for channels in (out["location"], out["rotation"], out["lens"]):
        assert all(c["keys"] == t and c["held"] == held for c in channels)
        assert all(set(c["interp"]) == ({"LINEAR", "CONSTANT"} if held else {"LINEAR"}) for c in channels)
    np.testing.assert_allclose(_values(out["location"]), cv.blender_from_world_points(traj.position), atol=1e-5)
    want = cv.blender_from_world_rotation(Rotation.from_quat(traj.rotation).as_matrix())
    got = cv.rotation_from_blender_euler(_values(out["rotation"]))
    np.testing.assert_allclose(got, want, atol=1e-5)
    np.testing.assert_allclose(_values(out["lens"])[:, 0], traj.focal_length_mm, atol=1e-5)
    # Euler angles keyed without jumps: linear interpolation never spins the long way
    assert np.abs(np.diff(_values(out["rotation"]), axis=0)).max() < np.pi


def _tumbling(seed: int, n: int) -> Trajectory:
    """A hard camera path: large random turns each frame (through gimbal lock and past
    +-180 degrees), wandering position and focal length, an odd frame rate."""
    rng = np.random.default_rng(seed)
    steps = Rotation.from_rotvec(rng.normal(0, 0.5, (n, 3)))
    rot = [Rotation.from_quat(rng.normal(size=4))]
    for s in steps[1:]:
        rot.append(s * rot[-1])
    quat = Rotation.concatenate(rot).as_quat()
    pos = np.cumsum(rng.normal(0, 0.4, (n, 3)), 0)
    focal = rng.uniform(12, 110, n)
    return Trajectory(pos, quat, focal, fps=float(rng.choice([23.976, 25.0, 59.94])),
                      sensor_mm=[36.0, float(rng.uniform(15, 24))])


def test_zip_installs_and_imports_trajectories_exactly(addon_zip, tmp_path):
    exe = _bpy_python()
    # a v2 shot as the simulator films it: three segments, the second a cut, a walking subject
    shot = lenscraft.shoot({"initial": {"shot_size": "mediumShot"},
                            "segments": [{"movement": {"type": "arcLeft"}, "duration_s": 1.0},
                                         {"movement": {"type": "dollyIn"}, "duration_s": 0.5, "cut": True,
                                          "initial": {"shot_size": "closeUp"}},
                                         {"movement": {"type": "panRight"}, "duration_s": 0.6}],
                            "subject": {"class": "human", "motion": "linear"}})
    segments = shot.segments
    assert len(segments) == 3 and [s["cut"] for s in segments] == [False, True, False]
    trajs = [shot] + [_tumbling(seed, n) for seed, n in ((1, 60), (2, 7), (3, 121))]
    paths = [t.save(tmp_path / f"shot{k}.json") for k, t in enumerate(trajs)]
    steps = [{"op": "import", "path": str(p)} for p in paths] + [{"op": "import", "path": str(paths[0])}]
    outs = _run_blender(exe, addon_zip, steps, tmp_path / "blender-home")

    assert any("lenscraft" in m for m in outs[0]["modules"])  # installed and enabled
    for out, traj in zip(outs, trajs + [shot]):
        _assert_keys_equal(out, traj)
        assert out["cameras"] == ["LensCraftCamera"]  # a second import updates, never duplicates
    # one marker per segment, at the segment's first frame (Blender frame = frame + 1)
    want = [[f"LensCraft {k + 1}" + (" cut" if seg["cut"] else ""), seg["first"] + 1]
            for k, seg in enumerate(segments)]
    for out in (outs[0], outs[-1]):
        assert out["markers"] == sorted(want)
    assert outs[1]["markers"] == [["LensCraft 1", 1]]  # a file without segments is one
    # the subject proxy follows the subject: its centre and (Blender-axis) size every frame
    np.testing.assert_allclose(_values(outs[0]["box_location"]),
                               cv.blender_from_world_points(shot.subject.center), atol=1e-5)
    np.testing.assert_allclose(_values(outs[0]["box_scale"]), shot.subject.size[:, [0, 2, 1]], atol=1e-5)


def test_shoot_operator_films_with_a_running_service(addon_zip, tmp_path):
    exe = _bpy_python()
    from lenscraft.language.vocabulary import MOVEMENT_TYPES
    from lenscraft.service.process import free_port, served

    cube_location, cube_scale = [1.0, 2.0, 0.5], [2.0, 1.0, 3.0]
    with served() as url:
        step = {"op": "shoot", "url": url, "prompt": "slowly orbit around her to the left",
                "frames": 48, "fps": 24.0, "shot_size": "fullShot",
                "cube_location": cube_location, "cube_scale": cube_scale,
                "down_url": f"http://127.0.0.1:{free_port()}"}
        (out,) = _run_blender(exe, addon_zip, [step], tmp_path / "blender-home")
        # the same request, sent here: the selected cube's bounding box is the subject
        # (Blender x, y, z extents = our width, depth, height; its base centre the ground point)
        subject = {"class": "human", "size": [2.0, 3.0, 1.0], "position": [1.0, -1.0, -2.0]}
        body = {"spec": {"frames": 48, "fps": 24.0, "subject": subject,
                         "initial": {"shot_size": "fullShot"}},
                "engine": "simulator", "prompt": step["prompt"]}
        req = urllib.request.Request(url + "/shoot", json.dumps(body).encode(), method="POST",
                                     headers={"content-type": "application/json"})
        with urllib.request.urlopen(req, timeout=120) as res:
            traj = Trajectory.from_dict(json.loads(res.read()))
    assert traj.extra["translation"]["shot"]["initial"]["shot_size"] == "fullShot"  # the panel's field won
    _assert_keys_equal(out, traj)  # after the refused second shot too: nothing was keyed by it
    assert out["vocab"] == list(MOVEMENT_TYPES)  # the panel's fields offer the service's vocabulary
    assert len(out["down"]) == 1 and "no LensCraft service at" in out["down"][0]
    np.testing.assert_allclose(_values(out["box_scale"]), traj.subject.size[:, [0, 2, 1]], atol=1e-5)
    np.testing.assert_allclose(traj.subject.size[0], [2.0, 3.0, 1.0])


def test_addon_never_imports_lenscraft(addon_zip):
    """Blender's Python has no lenscraft: the add-on's source must not import it."""
    import zipfile

    src = zipfile.ZipFile(addon_zip).read("lenscraft_blender/__init__.py").decode()
    compile(src, "lenscraft_blender/__init__.py", "exec")
    imports = [ln.split()[1] for ln in src.splitlines() if ln.startswith(("import ", "from "))]
    assert not [m for m in imports if m.split(".")[0] in ("lenscraft", "numpy", "scipy", "torch")]
    assert sys.modules.get("lenscraft_blender") is None


def test_addon_command_checks_its_out(tmp_path, addon_zip):
    for out, says in ((tmp_path / "addon.txt", "should end in .zip"), (tmp_path, "is a folder")):
        done = subprocess.run(["lenscraft", "addon", "blender", "--out", str(out)], capture_output=True, text=True)
        assert done.returncode == 2 and says in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "addon.txt").exists()
    again = tmp_path / "again.zip"
    subprocess.run(["lenscraft", "addon", "blender", "--out", str(again)], check=True, capture_output=True)
    assert again.read_bytes() == addon_zip.read_bytes()  # the same bytes every time
