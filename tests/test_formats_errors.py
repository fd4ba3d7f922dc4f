"""Bad input: wrong formats, wrong column counts and rotations that are not rotations give
an error naming the file and line (or a warning when a rotation is only slightly off); the
CLI maps them to exit code 2 and lists the formats."""

import json
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lenscraft.cli import main
from lenscraft.errors import InputError
from lenscraft.formats import EXPORT_FORMATS, IMPORT_FORMATS, export, import_file
from lenscraft.trajectory import Trajectory


def kitti_line(m):
    return " ".join(repr(float(v)) for v in np.asarray(m).ravel()) + "\n"


def pose(rot=np.eye(3), t=(0, 0, 0)):
    return np.c_[rot, t]


def test_wrong_column_count_names_file_and_line(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text("https://example.invalid\n" + "0 0.5 0.9 0.5 0.5 0 0 " + kitti_line(pose()) + "1 2 3\n")
    with pytest.raises(InputError, match=r"a\.txt line 3: expected 18 or 19 numbers .* got 3"):
        import_file(f, "re10k")
    f.write_text(kitti_line(pose()) + " ".join(kitti_line(pose()).split()[:10]) + "\n")
    with pytest.raises(InputError, match=r"line 2: expected 12 numbers"):
        import_file(f, "kitti")


def test_not_a_number_names_the_token(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text(kitti_line(pose()) + kitti_line(pose()).replace("0.0", "zero", 1))
    with pytest.raises(InputError, match=r"line 2: 'zero' is not a number"):
        import_file(f, "kitti")


def test_mixed_layouts_rejected(tmp_path):
    f = tmp_path / "a.txt"
    row = "0.5 0.9 0.5 0.5 0 0 " + kitti_line(pose())
    f.write_text("url\n" + "0 " + row + row)
    with pytest.raises(InputError, match="mix 18 and 19"):
        import_file(f, "re10k")


@pytest.mark.parametrize("bad,what", [
    (np.diag([1.0, 1.0, -1.0]), "a reflection"),
    (np.eye(3) * 1.5, "a scaled matrix"),
    (np.array([[1, 0.3, 0], [0, 1, 0], [0, 0, 1.0]]), "a sheared matrix"),
    (np.zeros((3, 3)), "zeros"),
])
def test_rotation_that_is_not_a_rotation_is_an_error(tmp_path, bad, what):
    f = tmp_path / "a.txt"
    f.write_text(kitti_line(pose()) + kitti_line(pose()) + kitti_line(pose(bad)))
    with pytest.raises(InputError, match=r"a\.txt line 3: the rotation is not a rotation"):
        import_file(f, "kitti", focal_mm=35.0)


def test_nearly_orthonormal_is_fixed_with_a_warning(tmp_path, rng):
    good = Rotation.random(5, random_state=1).as_matrix()
    noisy = good + rng.normal(scale=2e-3, size=good.shape)
    f = tmp_path / "a.txt"
    f.write_text("".join(kitti_line(pose(m, (i, 0, 0))) for i, m in enumerate(noisy)))
    with pytest.warns(UserWarning, match=r"a\.txt line 1: 5 rotation\(s\) not quite orthonormal"):
        traj = import_file(f, "kitti", focal_mm=35.0)
    m = Rotation.from_quat(traj.rotation).as_matrix()
    np.testing.assert_allclose(np.swapaxes(m, 1, 2) @ m, np.broadcast_to(np.eye(3), m.shape), atol=1e-12)
    assert np.abs(m - np.diag([1, -1, -1]) @ good @ np.diag([1, -1, -1])).max() < 1e-2


def test_exact_rotations_import_silently(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text("".join(kitti_line(pose(m)) for m in Rotation.random(4, random_state=2).as_matrix()))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        import_file(f, "kitti", focal_mm=35.0)


def test_unknown_focal_falls_back_with_a_warning(tmp_path):
    f = tmp_path / "a.json"
    f.write_text(json.dumps([pose().ravel().tolist()] * 3))
    with pytest.warns(UserWarning, match="no focal length; using the default 37.52 mm"):
        traj = import_file(f, "motionctrl")
    assert np.all(traj.focal_length_mm == 37.52)


@pytest.mark.parametrize("content,match", [
    ([[1, 2, 3]], r"pose 0: expected 12 numbers"),
    ({"a": 1}, "expected a JSON list"),
    ([["x"] * 12], "pose 0: not an array of numbers"),
])
def test_motionctrl_bad(tmp_path, content, match):
    f = tmp_path / "a.json"
    f.write_text(json.dumps(content))
    with pytest.raises(InputError, match=match):
        import_file(f, "motionctrl")


def test_nerfstudio_bad(tmp_path):
    f = tmp_path / "t.json"
    f.write_text(json.dumps({"frames": [{"transform_matrix": np.eye(4).tolist()}, {"file_path": "x.png"}]}))
    with pytest.raises(InputError, match=r"frames\[1\]: missing transform_matrix"):
        import_file(f)
    f.write_text(json.dumps({"camera_path": [{"camera_to_world": [1, 2, 3], "fov": 40}]}))
    with pytest.raises(InputError, match=r"camera_path\[0\].camera_to_world: expected a 4x4"):
        import_file(f)


def test_colmap_bad(tmp_path):
    (tmp_path / "images.txt").write_text("# header\n1 1 0 0 0 0 0 0 1\n\n")
    with pytest.raises(InputError, match=r"images\.txt line 2: expected IMAGE_ID .* got 9"):
        import_file(tmp_path)
    (tmp_path / "images.txt").write_text("1 1 0 0 0 0 0 0 1 a.png\n\n")
    (tmp_path / "cameras.txt").write_text("1 EQUIRECT 100 50 1\n")
    with pytest.raises(InputError, match=r"cameras\.txt line 1: camera model 'EQUIRECT'"):
        import_file(tmp_path)
    (tmp_path / "images.txt").write_text("1 2 0 0 0 0 0 0 1 a.png\n\n")
    with pytest.raises(InputError, match="quaternion norm"):
        import_file(tmp_path)


def test_csv_bad(tmp_path):
    f = tmp_path / "a.csv"
    f.write_text("frame,x,y,z\n0,1,2,3\n")
    with pytest.raises(InputError, match="line 1: header lacks qx, qy, qz, qw"):
        import_file(f)
    f.write_text("x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,1\n0,0,0,0,0\n")
    with pytest.raises(InputError, match="line 3: expected 7 values"):
        import_file(f, focal_mm=30.0)


def test_et_character_length_must_match(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text(kitti_line(pose()) * 3)
    np.save(tmp_path / "c.npy", np.zeros((4, 3)))
    with pytest.raises(InputError, match="4 character frames but the camera track has 3"):
        import_file(f, "kitti", focal_mm=30.0, char=tmp_path / "c.npy")


def test_unknown_format_and_option(tmp_path):
    traj = Trajectory(np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)), 35.0)
    with pytest.raises(InputError, match="unknown export format 'fbx'; export formats: gltf, usd"):
        export(traj, "fbx", tmp_path / "a.fbx")
    export(traj, "csv", tmp_path / "a.csv")
    with pytest.raises(InputError, match="unknown import format 'blender'"):
        import_file(tmp_path / "a.csv", "blender")
    with pytest.raises(InputError, match="unknown option.*char"):
        import_file(tmp_path / "a.csv", "csv", char="x.npy")
    with pytest.raises(InputError, match="unit_scale"):
        export(traj, "csv", tmp_path / "b.csv", unit_scale=0)


def test_wrong_format_for_the_file(tmp_path):
    traj = Trajectory(np.zeros((3, 3)), np.tile([0, 0, 0, 1.0], (3, 1)), 35.0)
    export(traj, "kitti", tmp_path / "k.txt")
    with pytest.raises(InputError, match=r"k\.txt line 1: expected 18 or 19 numbers"):
        import_file(tmp_path / "k.txt", "re10k")
    with pytest.raises(InputError, match="not JSON"):
        import_file(tmp_path / "k.txt", "nerfstudio")


def test_no_partial_file_on_failure(tmp_path):
    """Files are written atomically: a failed export leaves the old file untouched."""
    out = tmp_path / "a.csv"
    out.write_text("old")
    traj = Trajectory(np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)), 35.0)
    with pytest.raises(InputError):
        export(traj, "csv", out, frames=1)
    assert out.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.csv"]


# --- CLI -----------------------------------------------------------------------------------


def test_cli_export_import_roundtrip(tmp_path, capsys):
    rng = np.random.default_rng(3)
    traj = Trajectory(rng.normal(size=(9, 3)), Rotation.random(9, random_state=3).as_quat(),
                      rng.uniform(20, 60, 9), fps=24.0)
    traj.save(tmp_path / "t.json")
    assert main(["export", str(tmp_path / "t.json"), "--format", "re10k", "--out", str(tmp_path / "a.txt")]) == 0
    assert main(["import", str(tmp_path / "a.txt"), "--format", "re10k", "--out", str(tmp_path / "b.json")]) == 0
    back = Trajectory.load(tmp_path / "b.json")
    np.testing.assert_allclose(back.position, traj.position, atol=1e-12)
    assert back.fps == 24.0
    assert main(["export", str(tmp_path / "t.json"), "-f", "csv", "-o", str(tmp_path / "c.csv"),
                 "--relative", "--unit-scale", "100", "--frames", "5"]) == 0
    assert len((tmp_path / "c.csv").read_text().splitlines()) == 6
    assert main(["import", str(tmp_path / "c.csv"), "-o", str(tmp_path / "d.json"), "--unit-scale", "100"]) == 0
    np.testing.assert_allclose(Trajectory.load(tmp_path / "d.json").position[0], 0, atol=1e-12)


def test_cli_bad_format_exit_2_lists_formats(tmp_path, capsys):
    Trajectory(np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)), 35.0).save(tmp_path / "t.json")
    assert main(["export", str(tmp_path / "t.json"), "--format", "maya", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert all(f in err for f in EXPORT_FORMATS)
    (tmp_path / "k.txt").write_text(kitti_line(pose()))
    assert main(["import", str(tmp_path / "k.txt"), "--format", "fbx", "--out", str(tmp_path / "y.json")]) == 2
    err = capsys.readouterr().err
    assert all(f in err for f in IMPORT_FORMATS)
    assert main(["import", str(tmp_path / "nope.txt"), "--out", str(tmp_path / "y.json")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_cli_import_et_with_character(thirdparty, tmp_path, capsys):
    et = thirdparty / "et"
    name = "2011_F_EuMeT2wBo_00014_00001"
    code = main(["import", str(et / "traj" / f"{name}.txt"), "--format", "kitti",
                 "--char", str(et / "char" / f"{name}.npy"), "--intrinsics", str(et / "intrinsics" / f"{name}.npy"),
                 "--out", str(tmp_path / "et.json")])
    assert code == 0
    traj = Trajectory.load(tmp_path / "et.json")
    assert traj.subject is not None and traj.fps == 25.0
    assert traj.focal_length_mm[0] == pytest.approx(456 / 640 * 36)


def test_guess_one_line_files(tmp_path):
    from lenscraft.formats import guess_format

    (tmp_path / "k.txt").write_text(kitti_line(pose()))
    assert guess_format(tmp_path / "k.txt") == "kitti"
    (tmp_path / "r.txt").write_text("https://x\n" + "0 0.5 0.9 0.5 0.5 0 0 " + kitti_line(pose()))
    assert guess_format(tmp_path / "r.txt") == "re10k"
    (tmp_path / "u.txt").write_text("hello world\n")
    with pytest.raises(InputError, match="cannot tell the camera format; give --format"):
        guess_format(tmp_path / "u.txt")
