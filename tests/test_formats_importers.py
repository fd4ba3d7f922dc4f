"""Importers on files written the other tools' way (not by our exporters): variants of
transforms.json, COLMAP camera models, a Z-up USD stage, a CSV with its own column order."""

import json
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lenscraft.formats import import_file
from lenscraft.formats.conventions import ZUP_FROM_WORLD
from lenscraft.geometry.lens import vertical_fov_rad


def test_transforms_json_with_camera_angle_x(tmp_path):
    """Blender-NeRF style: camera_angle_x, a +Y-up world, one intrinsics set at the top."""
    rng = np.random.default_rng(0)
    rot = Rotation.from_euler("y", rng.uniform(-1, 1, (6, 1))).as_matrix()
    frames = [{"file_path": f"r_{i}", "transform_matrix": np.r_[np.c_[rot[i], [i, 1.5, 3.0]], [[0, 0, 0, 1]]].tolist()}
              for i in range(6)]
    (tmp_path / "transforms.json").write_text(json.dumps({"camera_angle_x": 0.69, "w": 800, "h": 400, "frames": frames}))
    traj = import_file(tmp_path / "transforms.json")
    np.testing.assert_allclose(traj.position[:, 0], np.arange(6))
    np.testing.assert_allclose(Rotation.from_quat(traj.rotation).as_matrix(), rot, atol=1e-12)
    hfov = 2 * np.arctan(traj.sensor_mm[0] / 2 / traj.focal_length_mm)
    np.testing.assert_allclose(hfov, 0.69)
    assert traj.sensor_mm[0] / traj.sensor_mm[1] == pytest.approx(2.0)


def test_transforms_json_z_up_world_is_turned_upright(tmp_path):
    """A nerfstudio dataset world (Z-up): auto finds +z and turns it to our +Y."""
    rot = Rotation.from_euler("z", [[0.0], [0.3], [0.6]]).as_matrix() @ ZUP_FROM_WORLD  # level cameras in a Z-up world
    frames = [{"transform_matrix": np.r_[np.c_[r, [0, 0, 1.6]], [[0, 0, 0, 1]]].tolist(), "fl_x": 500, "fl_y": 500}
              for r in rot]
    (tmp_path / "transforms.json").write_text(json.dumps({"w": 640, "h": 480, "frames": frames}))
    with pytest.warns(UserWarning, match=r"\+z"):
        traj = import_file(tmp_path / "transforms.json")
    np.testing.assert_allclose(traj.position[0], [0, 1.6, 0], atol=1e-12)  # height 1.6 is now +Y
    up = Rotation.from_quat(traj.rotation).as_matrix()[:, :, 1]
    np.testing.assert_allclose(up, np.tile([0, 1, 0], (3, 1)), atol=1e-12)
    np.testing.assert_allclose(vertical_fov_rad(traj.focal_length_mm, traj.sensor_mm[1]), 2 * np.arctan(240 / 500))


def test_colmap_simple_radial_and_name_order(tmp_path):
    (tmp_path / "cameras.txt").write_text("# c\n7 SIMPLE_RADIAL 1000 500 800 500 250 0.01\n")
    q = Rotation.from_euler("y", [[0.2], [0.1]]).as_quat()  # xyzw
    lines = ["# images"]
    for img_id, name, qq, tx in ((5, "frame_10.png", q[0], 2.0), (9, "frame_2.png", q[1], 1.0)):
        lines += [f"{img_id} {qq[3]} {qq[0]} {qq[1]} {qq[2]} {tx} 0 0 7 {name}", "100 200 -1"]
    (tmp_path / "images.txt").write_text("\n".join(lines) + "\n")
    traj = import_file(tmp_path / "images.txt")
    assert traj.n_frames == 2
    # frame_2 comes before frame_10 (natural order); position = -R^T t, back in our axes
    r = Rotation.from_quat(q[1]).as_matrix()
    c_cv = -r.T @ [1.0, 0, 0]
    np.testing.assert_allclose(traj.position[0], c_cv * [1, -1, -1], atol=1e-12)
    assert traj.focal_length_mm[0] == pytest.approx(800 / 1000 * 36)
    assert traj.sensor_mm[1] == pytest.approx(traj.focal_length_mm[0] / (800 / 500))


def test_colmap_without_cameras_txt_warns(tmp_path):
    (tmp_path / "images.txt").write_text("1 1 0 0 0 0 0 0 1 a.png\n\n2 1 0 0 0 0 0 1 1 b.png\n\n")
    with pytest.warns(UserWarning, match="no focal length"):
        traj = import_file(tmp_path, "colmap")
    np.testing.assert_allclose(traj.position[1], [0, 0, 1.0])  # t_z = 1: camera at -1 along its view: our +Z


def test_usd_z_up_centimetre_stage(tmp_path):
    from pxr import Gf, Usd, UsdGeom

    stage = Usd.Stage.CreateNew(str(tmp_path / "cam.usda"))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 0.01)
    stage.SetTimeCodesPerSecond(24)
    stage.SetStartTimeCode(1)
    stage.SetEndTimeCode(3)
    cam = UsdGeom.Camera.Define(stage, "/shot/cam")
    xf = cam.AddTransformOp()
    for t, x in ((1, 0.0), (2, 100.0), (3, 200.0)):
        # a Z-up camera at height 160 cm looking along +Y (Blender-style rotation (90, 0, 0))
        m = np.eye(4)
        m[:3, :3] = ZUP_FROM_WORLD  # columns: camera x = +X, camera y = +Z, camera z = -Y
        m[:3, 3] = [x, 0, 160]
        xf.Set(Gf.Matrix4d(m.T.tolist()), t)
    cam.CreateFocalLengthAttr(50.0)  # tenths of a cm = mm
    cam.CreateHorizontalApertureAttr(36.0)
    cam.CreateVerticalApertureAttr(24.0)
    stage.Save()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        traj = import_file(tmp_path / "cam.usda")
    assert traj.n_frames == 3 and traj.fps == 24
    np.testing.assert_allclose(traj.position, [[0, 1.6, 0], [1, 1.6, 0], [2, 1.6, 0]], atol=1e-12)
    np.testing.assert_allclose(traj.rotation, np.tile([0, 0, 0, 1.0], (3, 1)), atol=1e-12)  # looking down our -Z
    np.testing.assert_allclose(traj.focal_length_mm, 50.0)
    np.testing.assert_allclose(traj.sensor_mm, [36, 24])


def test_csv_other_column_order_and_case(tmp_path):
    (tmp_path / "a.csv").write_text("QW,QX,QY,QZ,X,Y,Z,Time\n1,0,0,0,0,0,0,0\n1,0,0,0,1,0,0,0.5\n")
    with pytest.warns(UserWarning, match="no focal_mm column"):
        traj = import_file(tmp_path / "a.csv")
    assert traj.fps == 2.0
    np.testing.assert_allclose(traj.position[1], [1, 0, 0])
