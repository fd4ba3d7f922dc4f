"""nerfstudio ``camera_path.json`` (what ``ns-render camera-path`` reads) and the
``transforms.json`` of nerfstudio / instant-ngp datasets (also DataDoP / GenDoP's shots).

Both hold 4x4 camera-to-world matrices with OpenGL camera axes (x right, y up, z back, like
ours). Worlds differ: nerfstudio's own is Z-up, so we write Z-up (``conventions.ZUP_FROM_WORLD``)
and say so in a ``"lenscraft": {"world_up": "+z"}`` key; reading, ``up`` picks the file's up
axis: "auto" (default) takes our key when present, +z for a camera_path.json without it, and
for a transforms.json the world axis nearest the cameras' mean up vector (DataDoP's worlds
are y-down, its E.T. shot +Y up) with a warning when that is not +Y.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError
from lenscraft.formats import conventions as cv
from lenscraft.formats._common import (
    Scene,
    build_trajectory,
    check_fps,
    check_options,
    default_focal,
    lens_from_normalized,
    read_text,
    warn_notes,
)
from lenscraft.geometry.lens import DEFAULT_SENSOR_MM, focal_from_vertical_fov
from lenscraft.trajectory import write_text_atomic

RENDER_HEIGHT = 1080
_UPS = ("+x", "-x", "+y", "-y", "+z", "-z")


def write_nerfstudio(scene: Scene, path: Path) -> list[Path]:
    """camera_path.json: per frame ``camera_to_world`` (16 floats, row-major, OpenGL camera,
    Z-up world), ``fov`` (vertical, degrees) and ``aspect``; ``fps``, ``seconds``, render size."""
    c2w = cv.opengl_c2w_from_pose(scene.position, scene.world_from_camera, cv.ZUP_FROM_WORLD)
    fov = np.degrees(scene.vertical_fov_rad)
    doc = {
        "camera_type": "perspective",
        "render_height": RENDER_HEIGHT,
        "render_width": int(round(RENDER_HEIGHT * scene.aspect)),
        "camera_path": [
            {"camera_to_world": c2w[i].ravel().tolist(), "fov": float(fov[i]), "aspect": scene.aspect}
            for i in range(scene.n_frames)
        ],
        "fps": scene.fps,
        "seconds": scene.n_frames / scene.fps,
        "smoothness_value": 0.0,
        "is_cycle": False,
        "crop": None,
        "lenscraft": {"world_up": "+z", "sensor_mm": scene.sensor_mm.tolist(), "unit_scale": scene.unit_scale},
    }
    depth = scene.trajectory.extra.get("scene_depth_m")
    if isinstance(depth, (int, float)) and not isinstance(depth, bool):
        doc["lenscraft"]["scene_depth"] = float(depth) * scene.unit_scale  # scene units, as the poses
    return [write_text_atomic(path, json.dumps(doc, indent=1) + "\n")]


#: the depth (scene units) of what a MonST3R reconstruction films, written as
#: ``scene_depth_m`` for transforms whose frames carry ``monst3r_im_id`` (DataDoP's): its
#: network regresses each pair's points at a mean distance of 1 from the first camera
#: (DUSt3R's "avg_dis" normalization), and the global alignment holds the pairs' scale
#: factors at a geometric mean of 0.5 (``base_scale``), so the scene's points lie about 0.5
#: units away. The inspector reads such paths against that depth (docs/inspector.md).
MONST3R_SCENE_DEPTH = 0.5


def read_nerfstudio(path: Path, **opts):
    """A camera_path.json (``camera_path`` list) or a transforms.json (``frames`` list with
    ``transform_matrix``; intrinsics ``fl_x``/``fl_y``/``w``/``h`` or ``camera_angle_x``, at
    the top or per frame). Options: up ("auto" or one of +x -x +y -y +z -z), fps (camera_path:
    its own; transforms: 30), sensor_width_mm (36), unit_scale."""
    check_options("nerfstudio", opts, ("fps", "unit_scale", "sensor_width_mm", "up"))
    try:
        doc = json.loads(read_text(path))
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not JSON ({err})") from None
    if not isinstance(doc, dict) or not ("camera_path" in doc or "frames" in doc):
        raise InputError(f"{path}: expected a nerfstudio camera_path.json (\"camera_path\") or transforms.json (\"frames\")")
    width = float(opts.get("sensor_width_mm", DEFAULT_SENSOR_MM[0]))
    marker = doc.get("lenscraft") if isinstance(doc.get("lenscraft"), dict) else {}
    if "camera_path" in doc:
        c2w, focal, sensor, fps, kind = _camera_path(path, doc, width, marker)
    else:
        c2w, focal, sensor, fps, kind = _transforms(path, doc, width)
    where = [f"{path} {kind}[{i}]" for i in range(len(c2w))]
    rot, notes = cv.checked_rotations(c2w[:, :3, :3], where)
    warn_notes(notes)
    c2w[:, :3, :3] = rot
    up = _file_up(path, opts.get("up", "auto"), marker, kind, rot)
    position, world_from_camera = cv.pose_from_opengl_c2w(c2w, cv.file_from_world_for_up(up))
    fps = check_fps(opts.get("fps")) or fps
    unit_scale = float(opts.get("unit_scale", marker.get("unit_scale", 1.0)))
    traj = build_trajectory("nerfstudio", path, position, world_from_camera, focal, fps=fps, sensor_mm=sensor,
                            unit_scale=unit_scale, extra={"world_up": up})
    if kind == "frames" and all(isinstance(f, dict) and "monst3r_im_id" in f for f in doc["frames"]):
        # MonST3R's scenes (DataDoP's) have no metres; their depth is fixed instead
        traj.extra["scene_depth_m"] = MONST3R_SCENE_DEPTH / unit_scale
    elif isinstance(marker.get("scene_depth"), (int, float)) and not isinstance(marker["scene_depth"], bool):
        traj.extra["scene_depth_m"] = float(marker["scene_depth"]) / unit_scale  # our own export's
    return traj


def _matrix(path, where, value) -> np.ndarray:
    try:
        a = np.asarray(value, float)
    except (TypeError, ValueError):
        raise InputError(f"{path} {where}: not an array of numbers") from None
    if a.size not in (12, 16) or not np.all(np.isfinite(a)):
        raise InputError(f"{path} {where}: expected a 4x4 (16 numbers) or 3x4 matrix, got {a.size} numbers")
    m = np.eye(4)
    m[:3] = a.reshape(-1, 4)[:3]
    return m


def _camera_path(path, doc, width, marker):
    cams = doc["camera_path"]
    if not isinstance(cams, list) or not cams:
        raise InputError(f"{path}: camera_path must be a non-empty list")
    c2w, fov = [], []
    for i, cam in enumerate(cams):
        if not isinstance(cam, dict) or "camera_to_world" not in cam:
            raise InputError(f"{path} camera_path[{i}]: missing camera_to_world")
        c2w.append(_matrix(path, f"camera_path[{i}].camera_to_world", cam["camera_to_world"]))
        fov.append(cam.get("fov"))
    aspect = cams[0].get("aspect") or (doc.get("render_width", 16) / doc.get("render_height", 9))
    if "sensor_mm" in marker:
        sensor = np.asarray(marker["sensor_mm"], float)
    else:
        sensor = np.array([width, width / float(aspect)])
    if any(f is None for f in fov):
        focal = default_focal("camera_path.json", path, "some cameras have no fov")
    else:
        bad = next((i for i, f in enumerate(fov) if isinstance(f, bool) or not isinstance(f, (int, float))), None)
        if bad is not None:
            raise InputError(f"{path} camera_path[{bad}].fov: expected a vertical field of view in "
                             f"degrees (a number in (0, 180)), got {fov[bad]!r}")
        fov = np.asarray(fov, float)
        if np.any(~np.isfinite(fov) | (fov <= 0) | (fov >= 180)):
            raise InputError(f"{path}: fov must be a vertical field of view in degrees, in (0, 180)")
        focal = focal_from_vertical_fov(np.radians(fov), sensor[1])
    fps = doc.get("fps", 30.0)
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not (math.isfinite(fps) and fps > 0):
        raise InputError(f"{path}: fps must be a positive number, got {fps!r}")
    return np.stack(c2w), focal, sensor, float(fps), "camera_path"


def _transforms(path, doc, width):
    frames = doc["frames"]
    if not isinstance(frames, list) or not frames:
        raise InputError(f"{path}: frames must be a non-empty list")
    c2w, fx_n, fy_n = [], [], []
    for i, fr in enumerate(frames):
        if not isinstance(fr, dict) or "transform_matrix" not in fr:
            raise InputError(f"{path} frames[{i}]: missing transform_matrix")
        c2w.append(_matrix(path, f"frames[{i}].transform_matrix", fr["transform_matrix"]))
        k = _intrinsics(path, i, {**doc, **fr})
        if k is not None:
            fx_n.append(k[0])
            fy_n.append(k[1])
    if len(fx_n) == len(frames):
        focal, sensor = lens_from_normalized(fx_n, fy_n, width)
    else:
        focal = default_focal("transforms.json", path, "no fl_x/fl_y with w/h nor camera_angle_x")
        sensor = np.array(DEFAULT_SENSOR_MM, float)
    return np.stack(c2w), focal, sensor, 30.0, "frames"


def _intrinsics(path, i, d):
    """(fx / w, fy / h) or None."""
    w, h = d.get("w"), d.get("h")
    if d.get("fl_x") is not None and w and h:
        fx = float(d["fl_x"])
        fy = float(d.get("fl_y", fx))
        return fx / float(w), fy / float(h)
    if d.get("camera_angle_x") is not None:
        ax = float(d["camera_angle_x"])
        fx_n = 0.5 / math.tan(ax / 2)
        if d.get("camera_angle_y") is not None:
            fy_n = 0.5 / math.tan(float(d["camera_angle_y"]) / 2)
        elif w and h:
            fy_n = fx_n * float(w) / float(h)
        else:
            fy_n = fx_n * DEFAULT_SENSOR_MM[0] / DEFAULT_SENSOR_MM[1]
        return fx_n, fy_n
    return None


def _file_up(path, up, marker, kind, rot) -> str:
    if up != "auto":
        if up not in _UPS:
            raise InputError(f"up: expected auto or one of {', '.join(_UPS)}, got {up!r}")
        return up
    if marker.get("world_up") in _UPS:
        return marker["world_up"]
    if kind == "camera_path":
        return "+z"  # nerfstudio's world is Z-up
    mean_up = rot[:, :, 1].mean(axis=0)
    k = int(np.argmax(np.abs(mean_up)))
    guess = ("+" if mean_up[k] > 0 else "-") + "xyz"[k]
    if guess != "+y":
        warnings.warn(f"{path}: the cameras' mean up vector is nearest the file's {guess} axis; "
                      f"taking {guess} as up (pass up=+y to keep the file's axes)", UserWarning, stacklevel=3)
    return guess
