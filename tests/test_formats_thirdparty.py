"""Every camera file under ../shared/thirdparty/ (made by others) imports, stands upright and
moves the way its name or caption says; the inspector reads a sensible movement from each."""

import importlib.util
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import THIRDPARTY

from lenscraft.formats import guess_format, import_file
from lenscraft.geometry.lens import project
from lenscraft.geometry.rotations import quat_to_matrix, yaw_pitch_roll

ET_SHOTS = ("2011_F_EuMeT2wBo_00014_00001", "2011_KAeAqaA0Llg_00005_00001", "2011_MCkKihQrNA4_00014_00000")


def _files(pattern):
    return sorted(p.relative_to(THIRDPARTY).as_posix() for p in THIRDPARTY.glob(pattern)) if THIRDPARTY.exists() else []


CAMERA_FILES = (_files("realestate10k/*.txt") + _files("motionctrl/*/*.json")
                + _files("datadop/*transforms*.json"))
ET_FILES = [f"et/{kind}/{name}.txt" for kind in ("traj", "traj_raw") for name in ET_SHOTS]


def load(rel: str):
    path = THIRDPARTY / rel
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MotionCtrl holds no lens; E.T. rotations are float16-rounded
        if rel.startswith("et/"):
            kind, name = rel.split("/")[1], Path(rel).stem
            char = "char_raw" if kind == "traj_raw" else "char"
            return import_file(path, "kitti", char=THIRDPARTY / "et" / char / f"{name}.npy",
                               intrinsics=THIRDPARTY / "et" / "intrinsics" / f"{name}.npy")
        return import_file(path)


def camera_frame_motion(traj):
    """Displacement (3,) from frame 0 to the last in frame 0's camera axes (x right, y up,
    z back) and the total roll (radians, > 0 = up leans to the camera's left)."""
    r0 = quat_to_matrix(traj.rotation[0])
    _, _, roll = yaw_pitch_roll(traj.rotation)
    return (traj.position[-1] - traj.position[0]) @ r0, roll[-1] - roll[0]


def test_fixtures_found(thirdparty):
    assert len(CAMERA_FILES) == 10 + 20 + 20 + 4


@pytest.mark.parametrize("rel", CAMERA_FILES + ET_FILES)
def test_imports(thirdparty, rel):
    traj = load(rel)
    assert traj.n_frames >= 16
    assert np.all(np.isfinite(traj.position)) and np.allclose(np.linalg.norm(traj.rotation, axis=1), 1)
    assert traj.engine.startswith("import:")
    _, pitch, roll = yaw_pitch_roll(traj.rotation[:1])
    # these are handheld / dolly shots of people and rooms: upright, not upside down
    assert abs(np.degrees(roll[0])) < 20 and abs(np.degrees(pitch[0])) < 45, rel


def test_format_guessing(thirdparty):
    assert {guess_format(THIRDPARTY / f) for f in _files("realestate10k/*.txt")} == {"re10k"}
    assert {guess_format(THIRDPARTY / f) for f in _files("motionctrl/*/*.json")} == {"motionctrl"}
    assert {guess_format(THIRDPARTY / f) for f in _files("datadop/*transforms*.json")} == {"nerfstudio"}
    assert {guess_format(THIRDPARTY / f) for f in ET_FILES} == {"kitti"}


def test_re10k_18_and_19_columns_agree(thirdparty, tmp_path):
    src = THIRDPARTY / "realestate10k" / "0f47577ab3441480.txt"
    lines = src.read_text().splitlines()
    (tmp_path / "18.txt").write_text("\n".join([lines[0]] + [" ".join(ln.split()[1:]) for ln in lines[1:]]) + "\n")
    a, b = load(str(src.relative_to(THIRDPARTY))), import_file(tmp_path / "18.txt", "re10k", fps=a_fps(src))
    np.testing.assert_allclose(a.position, b.position, atol=1e-12)
    np.testing.assert_allclose(a.rotation, b.rotation, atol=1e-12)
    assert a.fps == pytest.approx(b.fps)
    assert a.extra["imported_from"]["url"].startswith("https://www.youtube.com/")


def a_fps(src):
    stamps = [int(ln.split()[0]) for ln in src.read_text().splitlines()[1:]]
    return (len(stamps) - 1) * 1e6 / (stamps[-1] - stamps[0])


# MotionCtrl's named motions, in the camera's own axes (x right, y up, z back).
MOTIONCTRL_AXES = {
    "L": (0, -1), "R": (0, +1), "U": (1, +1), "D": (1, -1),
    "I": (2, -1), "I_0.2x": (2, -1), "I_0.4x": (2, -1), "I_1.0x": (2, -1), "I_2.0x": (2, -1),
    "O": (2, +1), "O_0.2x": (2, +1), "O_0.4x": (2, +1), "O_1.0x": (2, +1), "O_2.0x": (2, +1),
}


@pytest.mark.parametrize("name,axis_sign", sorted(MOTIONCTRL_AXES.items()))
def test_motionctrl_moves_as_named(thirdparty, name, axis_sign):
    move, _ = camera_frame_motion(load(f"motionctrl/basic/test_camera_{name}.json"))
    axis, sign = axis_sign
    assert np.sign(move[axis]) == sign and abs(move[axis]) > 5 * np.delete(np.abs(move), axis).max()


@pytest.mark.parametrize("name,sign", [("SPIN-ACW-60", +1), ("SPIN-CW-60", -1)])
def test_motionctrl_spins_roll(thirdparty, name, sign):
    move, roll = camera_frame_motion(load(f"motionctrl/basic/test_camera_{name}.json"))
    # clockwise as the viewer sees the picture = the camera's up leans to its right
    assert np.sign(roll) == sign and abs(np.degrees(roll)) > 30 and np.abs(move).max() < 1e-6


@pytest.mark.parametrize("name,axis,sign", [
    ("2011_F_EuMeT2wBo_00014_00001", 0, +1),  # "The camera trucks right and pushes in"
    ("2011_KAeAqaA0Llg_00005_00001", 0, -1),  # "the camera trucks left"
    ("2011_MCkKihQrNA4_00014_00000", 0, +1),  # "the camera trucks right alongside them"
])
def test_et_moves_as_captioned_with_the_character_in_view(thirdparty, name, axis, sign):
    for kind in ("traj", "traj_raw"):
        traj = load(f"et/{kind}/{name}.txt")
        move, _ = camera_frame_motion(traj)
        assert np.sign(move[axis]) == sign
        ndc, depth = project(traj.subject.center[:, None], traj.position, traj.rotation,
                             traj.focal_length_mm, traj.sensor_mm)
        assert np.all(depth > 0.5)  # the character stays in front of the camera
        assert np.all(np.abs(ndc[0]) < 1)  # and starts inside the frame
        assert traj.subject.size[0, 1] == pytest.approx(1.7)
    # traj is traj_raw moved so the character starts at the origin: same shot
    a, b = load(f"et/traj/{name}.txt"), load(f"et/traj_raw/{name}.txt")
    np.testing.assert_allclose(a.position - a.subject.center, b.position - b.subject.center, atol=2e-3)
    np.testing.assert_allclose(np.abs(np.sum(a.rotation * b.rotation, 1)), 1, atol=1e-5)


def test_datadop_worlds_are_turned_upright(thirdparty):
    """DataDoP's MonST3R worlds are y-down (first camera up = file -Y); the importer finds the
    up axis from the cameras and the shot comes out level with +Y up."""
    with pytest.warns(UserWarning, match="-y"):
        traj = import_file(THIRDPARTY / "datadop" / "text_rgbd_case3_transforms_cleaning.json")
    _, up, _ = (quat_to_matrix(traj.rotation)[:, :, i] for i in range(3))
    assert np.all(up[:, 1] > 0.9)
    move, _ = camera_frame_motion(traj)
    assert move[2] < 0 and abs(move[2]) > abs(move[0])  # "The camera steadily moves forward"


# --- the inspector's reading ---------------------------------------------------------------

HAS_INSPECT = importlib.util.find_spec("lenscraft.inspect") is not None

# What each file should read as. Sets where the name or caption allows several words.
EXPECTED = {
    "motionctrl/basic/test_camera_L.json": {"truckLeft", "panLeft"},
    "motionctrl/basic/test_camera_R.json": {"truckRight", "panRight"},
    "motionctrl/basic/test_camera_U.json": {"pedestalUp", "craneUp"},
    "motionctrl/basic/test_camera_D.json": {"pedestalDown", "craneDown"},
    "motionctrl/basic/test_camera_SPIN-CW-60.json": {"dutchRight"},
    "motionctrl/basic/test_camera_SPIN-ACW-60.json": {"dutchLeft"},
    # "moves right while yawing left": a truck right with a pan left, or the arc right they make
    "datadop/text_rgbd_case1_transforms_cleaning.json": {"truckRight", "panLeft", "arcRight"},
    "datadop/text_rgbd_case2_transforms_cleaning.json": {"dollyIn", "truckLeft"},  # "moves left and forward"
    "datadop/text_rgbd_case3_transforms_cleaning.json": {"dollyIn"},  # "steadily moves forward"
    # E.T.: when the character moves, the camera's motion relative to it may read as an arc.
    # F_EuMeT2wBo moves 13 cm right, 11 cm in and 5 cm up in a second: too small to name one
    # word; its direction is checked above (test_et_moves_as_captioned...), here only "moves".
    "et/traj/2011_KAeAqaA0Llg_00005_00001.txt": {"truckLeft", "arcLeft", "track", "follow"},
    "et/traj/2011_MCkKihQrNA4_00014_00000.txt": {"truckRight", "arcLeft", "arcRight", "track", "follow"},
}
for _n in ("I", "I_0.2x", "I_0.4x", "I_1.0x", "I_2.0x"):
    EXPECTED[f"motionctrl/basic/test_camera_{_n}.json"] = {"dollyIn"}
for _n in ("O", "O_0.2x", "O_0.4x", "O_1.0x", "O_2.0x"):
    EXPECTED[f"motionctrl/basic/test_camera_{_n}.json"] = {"dollyOut"}


#: real clips the inspector v2 misreads today, each with its cause (docs/inspector.md): the
#: mark is strict, so a fix shows up as an unexpected pass to be moved back
#: file -> why its reading is known to miss (a strict xfail). None now: DataDoP case 2's
#: move left and forward, in MonST3R's scene units, reads since the importer records the
#: scene depth those units fix (``scene_depth_m``)
KNOWN_MISSES: dict[str, str] = {}


def _cases():
    for rel in CAMERA_FILES + ET_FILES:
        why = KNOWN_MISSES.get(rel)
        yield pytest.param(rel, marks=pytest.mark.xfail(reason=why, strict=True)) if why else rel


@pytest.mark.skipif(not HAS_INSPECT, reason="lenscraft.inspect (the inspector, interface (I)) is not built yet")
@pytest.mark.parametrize("rel", list(_cases()))
def test_inspector_reads_a_sensible_movement(thirdparty, rel):
    from lenscraft.inspect import inspect_trajectory
    from lenscraft.language.vocabulary import MOVEMENT_SPEEDS, MOVEMENT_TYPES

    reading = inspect_trajectory(load(rel))
    # the v2 reading (DESIGN.md §6): one movement, or segments; a compound move is a list
    segments = reading.shot.get("segments") or [{"movement": reading.shot["movement"]}]
    names = []
    for seg in segments:
        mv = seg["movement"]
        kind = mv["type"]
        names += [kind] if isinstance(kind, str) else list(kind)
        assert mv.get("speed") is None or mv["speed"] in MOVEMENT_SPEEDS
    assert names and all(n in MOVEMENT_TYPES for n in names), (rel, names)
    assert set(names) != {"static"}, rel  # every one of these clips moves
    want = EXPECTED.get(rel.replace("traj_raw", "traj"))
    if want is not None:
        assert want & set(names), (rel, reading.shot)
    json.loads(reading.to_json())
