"""Export -> import round trips over many random trajectories (property tests).

Text formats hold float64 text (shortest repr), so they come back to ~1e-12; glTF stores
32-bit floats (its spec) and USD's focalLength/apertures are 32-bit, so those are compared
to 1e-6 relative. Formats that cannot hold something are compared on what they hold:
MotionCtrl (no lens, poses relative to frame 0), KITTI (no lens), chan (a vfov: needs the
sensor to give back mm), re10k/COLMAP (normalized intrinsics: the sensor's width is 36 mm
by convention).
"""

import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from lenscraft.formats import EXPORT_FORMATS, IMPORT_FORMATS, export, import_file
from lenscraft.formats._common import prepare
from lenscraft.geometry.lens import vertical_fov_rad
from lenscraft.trajectory import SubjectTrack, Trajectory

COMMON_FPS = (24.0, 25.0, 30.0, 30000 / 1001, 50.0, 60.0, 12.0)
# format -> (file name, import options, what it holds)
CASES = {
    "re10k": ("shot.txt", {}, {"lens", "fps"}),
    "colmap": ("model", {}, {"lens", "fps"}),
    "nerfstudio": ("camera_path.json", {}, {"lens", "fps", "sensor"}),
    "csv": ("shot.csv", {}, {"focal", "fps"}),
    "kitti": ("shot.txt", {}, set()),
    "motionctrl": ("shot.json", {}, {"relative"}),
    "chan": ("shot.chan", {}, {"focal_with_sensor"}),
    "gltf": ("shot.glb", {}, {"lens", "fps", "sensor", "subject", "float32"}),
    "usd": ("shot.usda", {}, {"lens", "fps", "sensor", "subject", "float32_lens"}),
}


def random_trajectory(seed: int, *, subject: bool = True, common_fps: bool = False) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = int(rng.integers(2, 40))
    scale = float(rng.choice([0.01, 1.0, 10.0, 50.0]))
    fps = float(rng.choice(COMMON_FPS)) if common_fps else float(rng.uniform(5, 120))
    subj = None
    if subject:
        subj = SubjectTrack(center=rng.normal(size=(t, 3)) * scale, size=rng.uniform(0.05, 3, (t, 3)) * scale,
                            yaw=np.cumsum(rng.uniform(-0.3, 0.3, t)), class_name="human")
    return Trajectory(
        position=rng.normal(size=(t, 3)) * scale,
        rotation=Rotation.random(t, random_state=int(rng.integers(1 << 31))).as_quat(),
        focal_length_mm=rng.uniform(8, 300, t) if rng.random() < 0.7 else np.full(t, rng.uniform(8, 300)),
        fps=fps, sensor_mm=[36.0, float(rng.uniform(10, 40))], subject=subj,
    )


def roundtrip(traj: Trajectory, fmt: str, **export_kw) -> Trajectory:
    name, opts, _ = CASES[fmt]
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # formats without a lens warn that they use the default
        out = Path(tmp) / name
        export(traj, fmt, out, **export_kw)
        return import_file(out, fmt, **opts, **({"sensor_mm": traj.sensor_mm} if fmt == "chan" else {}))


def rot(q):
    return Rotation.from_quat(q).as_matrix()


def assert_same_poses(a_pos, a_rot, b: Trajectory, tol: float):
    scale = max(1.0, float(np.abs(a_pos).max()))
    np.testing.assert_allclose(b.position, a_pos, atol=tol * scale, rtol=0)
    np.testing.assert_allclose(rot(b.rotation), rot(a_rot), atol=tol, rtol=0)


def test_every_format_is_covered():
    assert set(CASES) == set(IMPORT_FORMATS)
    assert set(IMPORT_FORMATS) - {"gltf", "usd", "chan"} <= set(EXPORT_FORMATS)


@pytest.mark.parametrize("fmt", sorted(CASES))
@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_roundtrip(fmt, seed):
    holds = CASES[fmt][2]
    traj = random_trajectory(seed, common_fps="fps" in holds and fmt == "re10k")
    back = roundtrip(traj, fmt)
    assert back.n_frames == traj.n_frames
    tol = 1e-6 if "float32" in holds else 1e-9
    if "relative" in holds:
        ref = prepare(traj, relative=True)
        assert_same_poses(ref.position, Rotation.from_matrix(ref.world_from_camera).as_quat(), back, tol)
        np.testing.assert_allclose(back.position[0], 0, atol=1e-12)
    else:
        assert_same_poses(traj.position, traj.rotation, back, tol)
    lens_tol = 1e-6 if holds & {"float32", "float32_lens"} else 1e-9
    if holds & {"lens", "focal", "focal_with_sensor"}:
        np.testing.assert_allclose(back.focal_length_mm, traj.focal_length_mm, rtol=lens_tol)
    if "lens" in holds:
        np.testing.assert_allclose(back.sensor_mm, traj.sensor_mm, rtol=lens_tol)
        np.testing.assert_allclose(vertical_fov_rad(back.focal_length_mm, back.sensor_mm[1]),
                                   vertical_fov_rad(traj.focal_length_mm, traj.sensor_mm[1]), rtol=lens_tol)
    if "fps" in holds:
        assert back.fps == pytest.approx(traj.fps, rel=1e-6)
    if "subject" in holds:
        s, b = traj.subject, back.subject
        assert b is not None
        np.testing.assert_allclose(b.center, s.center, atol=tol * max(1.0, np.abs(s.center).max()))
        np.testing.assert_allclose(b.size, s.size, rtol=1e-6)
        np.testing.assert_allclose(np.angle(np.exp(1j * (b.yaw - s.yaw))), 0, atol=1e-6)


@pytest.mark.parametrize("fmt", sorted(CASES))
@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_relative_and_unit_scale(fmt, seed):
    """--relative makes frame 0 the identity at the origin and keeps every relative pose;
    --unit-scale S written and read back with the same S (or the file's own) is lossless."""
    traj = random_trajectory(seed, subject=False, common_fps=True)
    back = roundtrip(traj, fmt, relative=True, unit_scale=100.0) if fmt in ("nerfstudio", "gltf", "usd") else None
    if back is None:
        name, opts, _ = CASES[fmt]
        with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = Path(tmp) / name
            export(traj, fmt, out, relative=True, unit_scale=100.0)
            back = import_file(out, fmt, unit_scale=100.0)
    tol = 1e-6 if fmt == "gltf" else 1e-9
    np.testing.assert_allclose(back.position[0], 0, atol=tol)
    np.testing.assert_allclose(rot(back.rotation[0]), np.eye(3), atol=tol)
    r0 = rot(traj.rotation[0])
    want_pos = (traj.position - traj.position[0]) @ r0
    want_rot = np.einsum("ji,tjk->tik", r0, rot(traj.rotation))
    np.testing.assert_allclose(back.position, want_pos, atol=tol * max(1.0, np.abs(want_pos).max()))
    np.testing.assert_allclose(rot(back.rotation), want_rot, atol=tol)


@pytest.mark.parametrize("fmt", ["csv", "nerfstudio", "gltf"])
def test_resampling_keeps_duration(fmt):
    traj = random_trajectory(7, subject=False)
    for kw in ({"frames": 13}, {"fps": 10.0}):
        back = roundtrip(traj, fmt, **kw)
        if "frames" in kw:
            assert back.n_frames == 13
            assert back.duration == pytest.approx(traj.duration, rel=1e-5)
        else:  # a whole number of frames at the new rate: the duration moves by < half a frame
            assert back.fps == pytest.approx(10.0)
            assert abs(back.duration - traj.duration) <= 0.5 / 10.0 + 1e-9
        assert_same_poses(traj.position[[0, 0]], traj.rotation[[0, 0]], Trajectory(back.position[[0, 0]], back.rotation[[0, 0]], 35.0), 1e-6)


def measure(n: int = 200) -> dict[str, dict[str, float]]:
    """Largest round-trip errors per format over ``n`` random trajectories (docs/formats.md)."""
    out = {}
    for fmt, (_, _, holds) in sorted(CASES.items()):
        worst = {"position_rel": 0.0, "rotation": 0.0, "focal_rel": 0.0}
        for seed in range(n):
            traj = random_trajectory(seed, common_fps=fmt == "re10k")
            back = roundtrip(traj, fmt)
            if "relative" in holds:
                ref = prepare(traj, relative=True)
                pos, rm = ref.position, ref.world_from_camera
            else:
                pos, rm = traj.position, rot(traj.rotation)
            worst["position_rel"] = max(worst["position_rel"], float(np.abs(back.position - pos).max() / max(1.0, np.abs(pos).max())))
            worst["rotation"] = max(worst["rotation"], float(np.abs(rot(back.rotation) - rm).max()))
            if holds & {"lens", "focal", "focal_with_sensor"}:
                worst["focal_rel"] = max(worst["focal_rel"], float(np.abs(back.focal_length_mm / traj.focal_length_mm - 1).max()))
        out[fmt] = worst
    return out


if __name__ == "__main__":  # python tests/test_formats_roundtrip.py
    for fmt, worst in measure().items():
        print(f"{fmt:11s} " + "  ".join(f"{k} {v:.1e}" for k, v in worst.items()))
