"""The files work in the tools they are for: every .glb passes the Khronos glTF validator,
every .usda reads back through pxr with the right time samples, and the Blender script
builds the right keyframes (in real bpy where it is installed, else in a recorder)."""

import json
import os
import shutil
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lenscraft.formats import export
from lenscraft.formats.conventions import ZUP_FROM_WORLD, rotation_from_blender_euler
from lenscraft.geometry.rotations import yaw_matrix
from lenscraft.trajectory import SubjectTrack, Trajectory

REPO = Path(__file__).resolve().parents[1]
VALIDATOR = REPO / "node_modules" / "gltf-validator"


def random_shot(seed: int, subject: bool = True) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = int(rng.integers(2, 30))
    subj = SubjectTrack(center=rng.normal(size=(t, 3)), size=rng.uniform(0.2, 2, (t, 3)),
                        yaw=np.cumsum(rng.uniform(-0.5, 0.5, t)), class_name="horse") if subject else None
    return Trajectory(rng.normal(size=(t, 3)) * 4, Rotation.random(t, random_state=seed).as_quat(),
                      rng.uniform(12, 120, t), fps=float(rng.choice([24, 25, 30000 / 1001, 48])),
                      sensor_mm=[36.0, float(rng.uniform(15, 30))], subject=subj)


# --- glTF -------------------------------------------------------------------------------------


def validate_gltf(path: Path) -> dict:
    if shutil.which("node") is None:
        pytest.skip("node is not installed: the Khronos glTF validator (npm gltf-validator) runs on Node.js")
    if not VALIDATOR.exists():
        pytest.skip(f"{VALIDATOR} missing: run `npm ci` at the repository root (package.json lists gltf-validator)")
    done = subprocess.run(["node", str(REPO / "tests" / "gltf_validate.cjs"), str(path)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("seed,relative,subject", [(0, False, True), (1, True, True), (2, False, False), (3, False, True)])
def test_glb_passes_khronos_validator(tmp_path, seed, relative, subject):
    traj = random_shot(seed, subject)
    export(traj, "gltf", tmp_path / "a.glb", relative=relative, unit_scale=1.0 if seed != 3 else 100.0)
    report = validate_gltf(tmp_path / "a.glb")
    issues = report["issues"]
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
    # the one info: the validator's support for KHR_animation_pointer is partial
    assert {m["code"] for m in issues["messages"]} <= {"INCOMPLETE_EXTENSION_SUPPORT"}
    assert report["info"]["animationCount"] == 1
    assert "KHR_animation_pointer" in report["info"]["extensionsUsed"]


def test_glb_animates_yfov_through_pointer(tmp_path):
    import pygltflib

    traj = random_shot(4)
    export(traj, "gltf", tmp_path / "a.glb")
    g = pygltflib.GLTF2().load(str(tmp_path / "a.glb"))
    (anim,) = g.animations
    pointer = [c for c in anim.channels if c.target.path == "pointer"]
    assert [c.target.extensions["KHR_animation_pointer"]["pointer"] for c in pointer] == ["/cameras/0/perspective/yfov"]
    assert g.cameras[0].perspective.aspectRatio == pytest.approx(traj.sensor_mm[0] / traj.sensor_mm[1])
    times = g.accessors[anim.samplers[0].input]
    assert times.max[0] == pytest.approx(traj.duration, rel=1e-6)  # seconds, not frames
    assert {c.target.path for c in anim.channels if c.target.node == 1} == {"translation", "rotation", "scale"}


# --- USD --------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_usda_time_samples(tmp_path, seed):
    from pxr import Usd, UsdGeom

    traj = random_shot(seed)
    unit = 100.0 if seed == 1 else 1.0
    export(traj, "usd", tmp_path / "a.usda", unit_scale=unit)
    stage = Usd.Stage.Open(str(tmp_path / "a.usda"))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == pytest.approx(1.0 / unit)
    assert stage.GetTimeCodesPerSecond() == pytest.approx(traj.fps)
    assert stage.GetFramesPerSecond() == pytest.approx(traj.fps)
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, traj.n_frames - 1)
    cam = UsdGeom.Camera(stage.GetPrimAtPath("/World/Camera"))
    ops = cam.GetOrderedXformOps()
    assert [op.GetOpName() for op in ops] == ["xformOp:translate", "xformOp:orient"]
    assert ops[0].GetTimeSamples() == list(map(float, range(traj.n_frames)))
    assert cam.GetFocalLengthAttr().GetTimeSamples() == list(map(float, range(traj.n_frames)))
    tenths = 1.0 / (100.0 / unit)  # tenths of a scene unit per mm: 0.01 on metres, 1 on centimetres
    for i in (0, traj.n_frames // 2, traj.n_frames - 1):
        m = np.array(cam.ComputeLocalToWorldTransform(float(i)))
        np.testing.assert_allclose(m[3, :3], traj.position[i] * unit, atol=1e-9)
        np.testing.assert_allclose(m[:3, :3].T, Rotation.from_quat(traj.rotation[i]).as_matrix(), atol=1e-9)
        assert cam.GetFocalLengthAttr().Get(float(i)) == pytest.approx(traj.focal_length_mm[i] * tenths, rel=1e-6)
    assert cam.GetHorizontalApertureAttr().Get() == pytest.approx(36.0 * tenths, rel=1e-6)
    assert cam.GetVerticalApertureAttr().Get() == pytest.approx(traj.sensor_mm[1] * tenths, rel=1e-6)
    gf_cam = cam.GetCamera(0.0)  # USD's own reading of the lens: the same vertical FOV
    assert gf_cam.GetFieldOfView(gf_cam.FOVVertical) == pytest.approx(
        np.degrees(2 * np.arctan(traj.sensor_mm[1] / 2 / traj.focal_length_mm[0])), rel=1e-5)
    cube = UsdGeom.Cube(stage.GetPrimAtPath("/World/Subject"))
    last = np.array(cube.ComputeLocalToWorldTransform(float(traj.n_frames - 1)))
    np.testing.assert_allclose(last[3, :3], traj.subject.center[-1] * unit, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(last[:3, :3], axis=1), traj.subject.size[-1] * unit, rtol=1e-9)


# --- Blender ---------------------------------------------------------------------------------


class _Recorder(types.SimpleNamespace):
    """A stand-in for a bpy ID: attributes are set freely, keyframe_insert records them."""

    def keyframe_insert(self, data_path, frame):
        self.keys.setdefault(data_path, {})[frame] = np.array(getattr(self, data_path), float)


def fake_bpy():
    """The few bpy calls the generated script makes, recording what it keys."""
    objects, made = [], {}

    def new(kind):
        def make(name, data=None):
            rec = _Recorder(name=name, data=data, keys={}, animation_data=None, from_pydata=lambda v, e, f: made.update(verts=v, faces=f),
                            update=lambda: None)
            made.setdefault(kind, []).append(rec)
            return rec
        return make

    scene = types.SimpleNamespace(render=types.SimpleNamespace(), unit_settings=types.SimpleNamespace(),
                                  collection=types.SimpleNamespace(objects=types.SimpleNamespace(link=objects.append)),
                                  frame_set=lambda f: None)
    bpy = types.ModuleType("bpy")
    bpy.context = types.SimpleNamespace(scene=scene)
    bpy.data = types.SimpleNamespace(cameras=types.SimpleNamespace(new=new("cameras")),
                                     objects=types.SimpleNamespace(new=new("objects")),
                                     meshes=types.SimpleNamespace(new=new("meshes")))
    return bpy, scene, objects, made


@pytest.mark.parametrize("seed", range(6))
def test_blender_script_in_recorder(tmp_path, seed, monkeypatch):
    """The script compiles and, run against a recorder of bpy calls, keys every frame with
    the pose turned into Blender's Z-up world, the lens, sensor, fps and the subject box."""
    traj = random_shot(seed)
    (path,) = export(traj, "blender", tmp_path / "shot.py")
    code = compile(path.read_text(), str(path), "exec")
    bpy, scene, objects, made = fake_bpy()
    monkeypatch.setitem(sys.modules, "bpy", bpy)
    exec(code, {"__name__": "__main__"})
    cam, box = objects
    assert scene.camera is cam and scene.frame_start == 1 and scene.frame_end == traj.n_frames
    assert scene.render.fps / scene.render.fps_base == pytest.approx(traj.fps, rel=1e-12)
    lens = cam.data
    assert (lens.sensor_fit, lens.sensor_width, lens.sensor_height) == ("VERTICAL", 36.0, traj.sensor_mm[1])
    frames = range(1, traj.n_frames + 1)
    loc = np.stack([cam.keys["location"][f] for f in frames])
    rot = rotation_from_blender_euler(np.stack([cam.keys["rotation_euler"][f] for f in frames]))
    np.testing.assert_allclose(loc @ ZUP_FROM_WORLD, traj.position, atol=1e-12)  # back: (x, z, -y)
    np.testing.assert_allclose(ZUP_FROM_WORLD.T @ rot, Rotation.from_quat(traj.rotation).as_matrix(), atol=1e-9)
    np.testing.assert_allclose([lens.keys["lens"][f] for f in frames], traj.focal_length_mm)
    # the box: Blender-local x = width, y = depth, z = height; rotation = the heading about Z
    np.testing.assert_allclose(np.stack([box.keys["scale"][f] for f in frames]), traj.subject.size[:, [0, 2, 1]], atol=1e-12)
    brot = rotation_from_blender_euler(np.stack([box.keys["rotation_euler"][f] for f in frames]))
    np.testing.assert_allclose(ZUP_FROM_WORLD.T @ brot @ ZUP_FROM_WORLD, yaw_matrix(traj.subject.yaw), atol=1e-9)
    assert len(made["verts"]) == 8 and len(made["faces"]) == 6


def _bpy_python():
    """A Python that can import bpy: this one, or $LENSCRAFT_BPY_PYTHON."""
    try:
        import bpy  # noqa: F401
        return sys.executable
    except ImportError:
        pass
    exe = os.environ.get("LENSCRAFT_BPY_PYTHON")
    if exe and Path(exe).exists():
        return exe
    pytest.skip("bpy is not importable: the bpy wheel (5.0.1, 374 MB, Python 3.11 only) pins numpy<2 "
                "while LensCraft runs on numpy 2, so install it in its own venv (`python3.11 -m venv v && "
                "v/bin/pip install bpy`) and set LENSCRAFT_BPY_PYTHON=v/bin/python to run this test")


_PROBE = """
import json, sys
import bpy
sys.argv = [sys.argv[0]]
exec(compile(open(SCRIPT).read(), SCRIPT, "exec"), {"__name__": "__main__"})
scene = bpy.context.scene
cam = bpy.data.objects["LensCraftCamera"]
box = bpy.data.objects["LensCraftSubject"]
out = {"fps": scene.render.fps / scene.render.fps_base, "start": scene.frame_start, "end": scene.frame_end,
       "camera_is_scene_camera": scene.camera == cam, "sensor": [cam.data.sensor_width, cam.data.sensor_height],
       "fit": cam.data.sensor_fit, "frames": []}
for f in range(scene.frame_start, scene.frame_end + 1):
    scene.frame_set(f)
    out["frames"].append({"cam": [list(r) for r in cam.matrix_world], "lens": cam.data.lens,
                          "box": [list(r) for r in box.matrix_world]})
# halfway between two keys: linear interpolation of location
scene.frame_set(scene.frame_start, subframe=0.5)
out["half"] = list(cam.matrix_world.translation)
print("RESULT" + json.dumps(out))
"""


def test_blender_script_runs_in_bpy(tmp_path):
    exe = _bpy_python()
    traj = random_shot(11)
    (path,) = export(traj, "blender", tmp_path / "shot.py")
    done = subprocess.run([exe, "-c", f"SCRIPT = {str(path)!r}\n" + _PROBE], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    out = json.loads(done.stdout.split("RESULT", 1)[1])
    assert out["camera_is_scene_camera"] and (out["start"], out["end"]) == (1, traj.n_frames)
    assert out["fps"] == pytest.approx(traj.fps, rel=1e-6)
    assert out["fit"] == "VERTICAL" and out["sensor"] == pytest.approx([36.0, traj.sensor_mm[1]], rel=1e-6)
    for i, fr in enumerate(out["frames"]):
        m = np.array(fr["cam"])
        np.testing.assert_allclose(ZUP_FROM_WORLD.T @ m[:3, 3], traj.position[i], atol=1e-4)  # Blender keeps float32
        np.testing.assert_allclose(ZUP_FROM_WORLD.T @ m[:3, :3], Rotation.from_quat(traj.rotation[i]).as_matrix(), atol=1e-5)
        assert fr["lens"] == pytest.approx(traj.focal_length_mm[i], rel=1e-6)
        b = np.array(fr["box"])
        np.testing.assert_allclose(ZUP_FROM_WORLD.T @ b[:3, 3], traj.subject.center[i], atol=1e-4)
        np.testing.assert_allclose(np.linalg.norm(b[:3, :3], axis=0), traj.subject.size[i][[0, 2, 1]], rtol=1e-5)
    mid = ZUP_FROM_WORLD.T @ np.array(out["half"])
    np.testing.assert_allclose(mid, traj.position[:2].mean(0), atol=1e-4)


def test_glb_of_an_imported_et_shot_passes_validator(thirdparty, tmp_path):
    """Real data through the whole path: E.T. KITTI + character -> Trajectory -> .glb."""
    import warnings

    from lenscraft.formats import import_file

    name = "2011_MCkKihQrNA4_00014_00000"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = import_file(thirdparty / "et" / "traj" / f"{name}.txt", "kitti",
                           char=thirdparty / "et" / "char" / f"{name}.npy",
                           intrinsics=thirdparty / "et" / "intrinsics" / f"{name}.npy")
    export(traj, "gltf", tmp_path / "et.glb")
    issues = validate_gltf(tmp_path / "et.glb")["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]
