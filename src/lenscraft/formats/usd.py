"""USD (.usda) through usd-core's ``pxr``.

USD cameras look down -Z with +Y up, like ours, and we write ``upAxis = "Y"``, so poses need
no axis change. ``metersPerUnit`` is 1 / unit_scale (1 for metres). Time codes are frames:
``timeCodesPerSecond = framesPerSecond = fps``, frame i at time code i. The camera
``/World/Camera`` has ``xformOp:translate`` (double3) and ``xformOp:orient`` (quatd) time
samples, ``focalLength`` time samples and fixed ``horizontalAperture`` / ``verticalAperture``
from the sensor. USD measures lens and filmback in **tenths of a scene unit** (mm on a
centimetre stage): on a metre stage 50 mm is written 0.5, i.e. value = mm / (100 x metersPerUnit).
The subject box is ``/World/Subject``, a ``Cube`` of size 1 with translate / orient / scale
time samples. A shot of several segments (DESIGN.md §6) carries them in the camera's
``customData`` as ``lenscraft:segments``, a dictionary of parallel arrays, one entry a
segment: ``first`` / ``last`` (int[], frames = time codes), ``startTimeCode`` /
``endTimeCode`` (double[]; a segment ends where the next starts), ``cut`` (bool[]) and
``label`` (string[], its movement); a one-segment shot has none.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lenscraft.errors import InputError, MissingDependencyError
from lenscraft.formats import conventions as cv
from lenscraft.formats._common import Scene, build_trajectory, check_fps, check_options, warn_notes
from lenscraft.preview.segments import export_rows
from lenscraft.trajectory import SubjectTrack, write_text_atomic

CAMERA_PATH = "/World/Camera"
SUBJECT_PATH = "/World/Subject"
SEGMENTS_KEY = "lenscraft:segments"


def _pxr():
    try:
        from pxr import Gf, Sdf, Usd, UsdGeom
    except ImportError:
        raise MissingDependencyError("USD export needs usd-core: pip install usd-core") from None
    return Gf, Sdf, Usd, UsdGeom


def tenths_per_mm(meters_per_unit: float) -> float:
    """USD lens units (tenths of a scene unit) per millimetre."""
    return 1.0 / (100.0 * meters_per_unit)


def write_usd(scene: Scene, path: Path) -> list[Path]:
    Gf, Sdf, Usd, UsdGeom = _pxr()
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    mpu = 1.0 / scene.unit_scale
    UsdGeom.SetStageMetersPerUnit(stage, mpu)
    stage.SetTimeCodesPerSecond(scene.fps)
    stage.SetFramesPerSecond(scene.fps)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(scene.n_frames - 1)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    cam = UsdGeom.Camera.Define(stage, CAMERA_PATH)
    translate = cam.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble)
    orient = cam.AddOrientOp(UsdGeom.XformOp.PrecisionDouble)
    q = cv.continuous_quats(cv.quats_from_rotations(scene.world_from_camera))
    k = tenths_per_mm(mpu)
    cam.CreateHorizontalApertureAttr(float(scene.sensor_mm[0] * k))
    cam.CreateVerticalApertureAttr(float(scene.sensor_mm[1] * k))
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.01 * scene.unit_scale, 10000.0 * scene.unit_scale))
    focal = cam.CreateFocalLengthAttr()
    for i in range(scene.n_frames):
        translate.Set(Gf.Vec3d(*map(float, scene.position[i])), float(i))
        orient.Set(Gf.Quatd(float(q[i, 3]), Gf.Vec3d(*map(float, q[i, :3]))), float(i))
        focal.Set(float(scene.focal_mm[i] * k), float(i))
    cam.GetPrim().SetCustomDataByKey("lenscraft:sensor_mm", Gf.Vec2d(*map(float, scene.sensor_mm)))
    rows = export_rows(scene)
    if rows:
        from pxr import Vt

        fps = scene.fps
        cam.GetPrim().SetCustomDataByKey(SEGMENTS_KEY, {
            "first": Vt.IntArray([r["first"] for r in rows]), "last": Vt.IntArray([r["last"] for r in rows]),
            "startTimeCode": Vt.DoubleArray([r["start_s"] * fps for r in rows]),
            "endTimeCode": Vt.DoubleArray([r["end_s"] * fps for r in rows]),
            "cut": Vt.BoolArray([r["cut"] for r in rows]), "label": Vt.StringArray([r["label"] for r in rows]),
        })
    if scene.subject_center is not None:
        cube = UsdGeom.Cube.Define(stage, SUBJECT_PATH)
        cube.CreateSizeAttr(1.0)
        cube.CreateDisplayColorAttr([Gf.Vec3f(0.95, 0.55, 0.15)])
        st = cube.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble)
        so = cube.AddOrientOp(UsdGeom.XformOp.PrecisionDouble)
        ss = cube.AddScaleOp(UsdGeom.XformOp.PrecisionDouble)
        sq = cv.continuous_quats(cv.quats_from_rotations(scene.subject_rotation))
        for i in range(scene.n_frames):
            st.Set(Gf.Vec3d(*map(float, scene.subject_center[i])), float(i))
            so.Set(Gf.Quatd(float(sq[i, 3]), Gf.Vec3d(*map(float, sq[i, :3]))), float(i))
            ss.Set(Gf.Vec3d(*map(float, scene.subject_size[i])), float(i))
        cube.GetPrim().SetCustomDataByKey("lenscraft:class", scene.trajectory.subject.class_name)
    stage.GetRootLayer().documentation = "LensCraft camera trajectory"
    return [write_text_atomic(path, stage.GetRootLayer().ExportToString())]


def _samples(attr, n, default):
    """Values (n, ...) at time codes 0..n-1 (held or interpolated by USD where unsampled)."""
    return np.array([np.array(attr.Get(float(i)) if attr.Get(float(i)) is not None else default, float) for i in range(n)])


def read_usd(path: Path, **opts):
    """The first ``Camera`` prim of a USD file: its local-to-world transform at each time code
    from start to end (any xformOps), focalLength and apertures in tenths of a scene unit,
    stage upAxis (Z-up stages are turned to +Y up) and metersPerUnit (positions come back in
    metres unless unit_scale is given). A ``Cube`` at /World/Subject becomes the subject box.
    Options: fps (default: timeCodesPerSecond), unit_scale."""
    Gf, Sdf, Usd, UsdGeom = _pxr()
    check_options("usd", opts, ("fps", "unit_scale"))
    try:
        stage = Usd.Stage.Open(str(path))
    except Exception:  # noqa: BLE001 — pxr raises Tf.ErrorException on a bad layer
        raise InputError(f"{path}: not a readable USD file (empty, truncated or not USD)") from None
    if stage is None:
        raise InputError(f"{path}: not a readable USD file")
    cams = [p for p in stage.Traverse() if p.IsA(UsdGeom.Camera)]
    if not cams:
        raise InputError(f"{path}: no Camera prim")
    cam = UsdGeom.Camera(cams[0])
    start, end = stage.GetStartTimeCode(), stage.GetEndTimeCode()
    if not stage.HasAuthoredTimeCodeRange():
        times = cam.GetFocalLengthAttr().GetTimeSamples() or [0.0]
        start, end = min(times), max(times)
    codes = np.arange(start, end + 0.5)
    mpu = UsdGeom.GetStageMetersPerUnit(stage)
    file_from_world = cv.ZUP_FROM_WORLD if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z else np.eye(3)
    cache = [UsdGeom.XformCache(float(c)) for c in codes]
    mats = np.array([np.array(c.GetLocalToWorldTransform(cams[0]), float) for c in cache])  # row-vector convention
    m3 = np.swapaxes(mats[:, :3, :3], 1, 2)
    scale = np.linalg.norm(m3, axis=1)
    rot, notes = cv.checked_rotations(m3 / scale[:, None, :], [f"{path} {cams[0].GetPath()} time {c:g}" for c in codes])
    warn_notes(notes)
    position, world_from_camera = cv.pose_from_opengl_c2w(
        np.concatenate([rot, mats[:, 3, :3, None]], axis=-1), file_from_world)
    k = tenths_per_mm(mpu)
    focal = np.array([cam.GetFocalLengthAttr().Get(float(c)) for c in codes], float) / k
    sensor = np.array([cam.GetHorizontalApertureAttr().Get(), cam.GetVerticalApertureAttr().Get()], float) / k
    unit_scale = float(opts.get("unit_scale", 1.0 / mpu))
    fps = check_fps(opts.get("fps")) or stage.GetTimeCodesPerSecond()
    subject = None
    sprim = stage.GetPrimAtPath(SUBJECT_PATH)
    if sprim and sprim.IsA(UsdGeom.Cube):
        cube = UsdGeom.Cube(sprim)
        edge = cube.GetSizeAttr().Get() or 2.0
        sm = np.array([np.array(c.GetLocalToWorldTransform(sprim), float) for c in cache])
        s3 = np.swapaxes(sm[:, :3, :3], 1, 2)
        size = np.linalg.norm(s3, axis=1) * edge
        srot = np.einsum("ij,tjk->tik", file_from_world.T, s3 / np.linalg.norm(s3, axis=1)[:, None, :])
        center = np.einsum("ij,tj->ti", file_from_world.T, sm[:, 3, :3])
        yaw = np.unwrap(np.arctan2(srot[:, 0, 2], srot[:, 2, 2]))
        cls = sprim.GetCustomDataByKey("lenscraft:class") or "object"
        subject = SubjectTrack(center=center / unit_scale, size=size / unit_scale, yaw=yaw, class_name=str(cls))
    traj = build_trajectory("usd", path, position, world_from_camera, focal, fps=fps, sensor_mm=sensor,
                            unit_scale=unit_scale, subject=subject)
    segs = cams[0].GetCustomDataByKey(SEGMENTS_KEY)
    if segs:  # frames counted from the start time code (0 as LensCraft writes them)
        from lenscraft.trajectory import check_segments

        try:
            table = [{"first": int(round(a - start)), "last": int(round(b - start)), "cut": bool(c)}
                     for a, b, c in zip(segs["first"], segs["last"], segs["cut"], strict=True)]
            traj.extra["segments"] = check_segments(table, traj.n_frames)
        except (KeyError, TypeError, ValueError, InputError) as err:
            raise InputError(f"{path} {cams[0].GetPath()} customData {SEGMENTS_KEY}: {err}") from None
    return traj
