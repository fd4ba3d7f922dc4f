"""Axis checks against hand-computed cases, read straight from the written files.

Case "front": a camera at (0, 0, 5) looking down world -Z at the origin, level (identity).
Case "above": a camera at (0, 10, 0) looking straight down -Y at the origin; its up vector
is world -Z (look_at's choice looking down), so its axes are x = +X, y = -Z, z (back) = +Y.
"""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lenscraft.formats import export, import_file
from lenscraft.geometry.rotations import look_at_quat
from lenscraft.trajectory import Trajectory

SENSOR = (36.0, 24.0)
FOCAL = 50.0


def shot(position, target) -> Trajectory:
    q = look_at_quat(np.asarray(position, float), np.asarray(target, float))
    return Trajectory(np.tile(position, (2, 1)), np.tile(q, (2, 1)), FOCAL, fps=25.0, sensor_mm=SENSOR)


FRONT = ((0.0, 0.0, 5.0), (0.0, 0.0, 0.0))
ABOVE = ((0.0, 10.0, 0.0), (0.0, 0.0, 0.0))


def test_cases_are_what_the_docstring_says():
    np.testing.assert_allclose(shot(*FRONT).rotation[0], [0, 0, 0, 1], atol=1e-12)
    m = Rotation.from_quat(shot(*ABOVE).rotation[0]).as_matrix()
    np.testing.assert_allclose(m, np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]).T, atol=1e-12)


def first_numbers(path: Path, skip: int = 0) -> np.ndarray:
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return np.array([float(v) for v in lines[skip].replace(",", " ").split()])


# OpenCV world-to-camera: x_cam = R x_world + t, world y-down (our +Y up -> -y).
# front: the world origin is 5 m straight ahead (camera +z); the view direction, our -Z,
# is the OpenCV world's +z, which R sends to camera +z.
W2C_FRONT = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5.0]])
# above: camera looks down (the OpenCV world's +y, since that world is y-down) -> camera +z;
# the image's down direction (camera +y) is our +Z, the OpenCV world's -z.
W2C_ABOVE = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 10.0]])


@pytest.mark.parametrize("case,want", [(FRONT, W2C_FRONT), (ABOVE, W2C_ABOVE)])
def test_opencv_world_to_camera(tmp_path, case, want):
    export(shot(*case), "re10k", tmp_path / "a.txt")
    row = first_numbers(tmp_path / "a.txt", skip=1)
    np.testing.assert_allclose(row[7:].reshape(3, 4), want, atol=1e-12)
    np.testing.assert_allclose(row[1:5], [FOCAL / 36, FOCAL / 24, 0.5, 0.5])  # normalized fx fy cx cy
    # the target (world origin, OpenCV world = ours flipped) lands in front, image centre
    cam = want @ np.array([0, 0, 0, 1.0])
    assert cam[2] > 0 and np.allclose(cam[:2], 0)
    export(shot(*case), "motionctrl", tmp_path / "m.json", relative=False)
    np.testing.assert_allclose(np.reshape(json.loads((tmp_path / "m.json").read_text())[0], (3, 4)), want, atol=1e-12)
    export(shot(*case), "colmap", tmp_path / "c")
    line = next(ln for ln in (tmp_path / "c" / "images.txt").read_text().splitlines() if ln and ln[0] != "#")
    img = np.array([float(v) for v in line.split()[:9]])
    r = Rotation.from_quat(np.r_[img[2:5], img[1]]).as_matrix()  # QW QX QY QZ
    np.testing.assert_allclose(np.c_[r, img[5:8]], want, atol=1e-12)


@pytest.mark.parametrize("case,want", [
    (FRONT, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -5.0]]),
    (ABOVE, [[1, 0, 0, 0], [0, 0, 1, -10.0], [0, -1, 0, 0]]),
])
def test_kitti_camera_to_world_opencv(tmp_path, case, want):
    export(shot(*case), "kitti", tmp_path / "k.txt")
    np.testing.assert_allclose(first_numbers(tmp_path / "k.txt").reshape(3, 4), want, atol=1e-12)


@pytest.mark.parametrize("case,loc,euler_deg", [
    (FRONT, [0, -5, 0], [90, 0, 0]),  # Blender's classic camera looking along +Y
    (ABOVE, [0, 0, 10], [0, 0, 0]),  # Blender's unrotated camera looks down -Z
])
def test_blender_z_up(case, loc, euler_deg):
    """Blender location (x, y, z) = ours (x, -z, y); rotations turned with the world."""
    from lenscraft.formats._common import prepare
    from lenscraft.formats.blender import script_data

    data = script_data(prepare(shot(*case)))
    np.testing.assert_allclose(data["location"][0], loc, atol=1e-12)
    np.testing.assert_allclose(np.degrees(data["rotation_euler"][0]), euler_deg, atol=1e-9)
    assert data["lens_mm"][0] == FOCAL and data["sensor_mm"] == list(SENSOR)


@pytest.mark.parametrize("case,c2w", [
    # nerfstudio world is Z-up: ours (x, y, z) -> (x, -z, y); OpenGL camera (z back)
    (FRONT, [[1, 0, 0, 0], [0, 0, -1, -5.0], [0, 1, 0, 0], [0, 0, 0, 1]]),
    (ABOVE, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 10.0], [0, 0, 0, 1]]),
])
def test_nerfstudio_opengl_zup(tmp_path, case, c2w):
    export(shot(*case), "nerfstudio", tmp_path / "p.json")
    doc = json.loads((tmp_path / "p.json").read_text())
    cam = doc["camera_path"][0]
    np.testing.assert_allclose(np.reshape(cam["camera_to_world"], (4, 4)), c2w, atol=1e-12)
    assert cam["fov"] == pytest.approx(np.degrees(2 * np.arctan(12 / FOCAL)))
    assert cam["aspect"] == pytest.approx(1.5) and doc["fps"] == 25.0


@pytest.mark.parametrize("case,rxyz", [(FRONT, [0, 0, 0]), (ABOVE, [-90, 0, 0])])
def test_chan_nuke(tmp_path, case, rxyz):
    """Nuke is +Y up and its camera looks -Z: position as is; looking down is rx = -90."""
    export(shot(*case), "chan", tmp_path / "a.chan")
    row = first_numbers(tmp_path / "a.chan")
    assert row[0] == 1  # Nuke frames start at 1
    np.testing.assert_allclose(row[1:4], case[0], atol=1e-12)
    np.testing.assert_allclose(row[4:7], rxyz, atol=1e-9)
    assert row[7] == pytest.approx(np.degrees(2 * np.arctan(12 / FOCAL)))


def test_chan_rotation_order_is_zxy():
    """Nuke's ZXY: R = Ry(ry) Rx(rx) Rz(rz) -- yaw, then pitch, then roll in the camera's
    own terms. A camera turned 90 deg left then tilted 30 deg down then rolled 10 deg."""
    from lenscraft.formats.conventions import (
        nuke_euler_deg_from_rotation,
        rotation_from_nuke_euler_deg,
    )

    def about(axis, deg):
        return Rotation.from_rotvec(np.radians(deg) * np.eye(3)[axis]).as_matrix()

    m = about(1, 90) @ about(0, -30) @ about(2, 10)
    np.testing.assert_allclose(nuke_euler_deg_from_rotation(m[None])[0], [-30, 90, 10], atol=1e-9)
    np.testing.assert_allclose(rotation_from_nuke_euler_deg(np.array([-30, 90, 10.0])), m, atol=1e-12)
    fwd = -m[:, 2]  # looks to world -X (turned left from -Z), 30 deg down
    np.testing.assert_allclose(fwd, [-np.cos(np.radians(30)), -0.5, 0], atol=1e-12)


@pytest.mark.parametrize("case", [FRONT, ABOVE])
def test_gltf_usd_csv_are_our_axes(tmp_path, case):
    """glTF, USD (upAxis Y) and our CSV share our axes: the pose is written unchanged."""
    import pygltflib
    from pxr import Usd, UsdGeom

    traj = shot(*case)
    q = traj.rotation[0]
    export(traj, "gltf", tmp_path / "a.glb")
    node = pygltflib.GLTF2().load(str(tmp_path / "a.glb")).nodes[0]
    np.testing.assert_allclose(node.translation, case[0], atol=1e-6)
    np.testing.assert_allclose(node.rotation, q, atol=1e-6)
    export(traj, "usd", tmp_path / "a.usda")
    stage = Usd.Stage.Open(str(tmp_path / "a.usda"))
    assert UsdGeom.GetStageUpAxis(stage) == "Y" and UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    xf = np.array(UsdGeom.Xformable(stage.GetPrimAtPath("/World/Camera")).ComputeLocalToWorldTransform(0))
    np.testing.assert_allclose(xf[3, :3], case[0], atol=1e-12)  # USD matrices are row-vector
    np.testing.assert_allclose(xf[:3, :3].T, Rotation.from_quat(q).as_matrix(), atol=1e-12)
    export(traj, "csv", tmp_path / "a.csv")
    np.testing.assert_allclose(first_numbers(tmp_path / "a.csv", skip=1)[2:9], np.r_[case[0], q], atol=1e-12)


def test_identity_in_opencv_files_is_a_level_camera_looking_down_minus_z(tmp_path):
    """What an SfM file's first (identity) pose means here: at the origin, looking down our
    -Z, up +Y, so imported RealEstate10K / MotionCtrl / E.T. shots stand upright."""
    (tmp_path / "m.json").write_text(json.dumps([[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]] * 2))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = import_file(tmp_path / "m.json")
    np.testing.assert_allclose(t.rotation[0], [0, 0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(t.position[0], 0, atol=1e-12)
