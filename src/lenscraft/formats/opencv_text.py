"""The OpenCV-axes formats of camera-controlled video models and structure-from-motion:
RealEstate10K (CameraCtrl's layout), MotionCtrl JSON, COLMAP text models and E.T.'s KITTI
lines. All use the OpenCV camera (x right, y down, z forward) in a y-down world; the axis
changes are ``conventions.opencv_*`` (an identity pose = our camera at the origin looking
down -Z)."""

from __future__ import annotations

import json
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
    natural_key,
    normalized_from_lens,
    num,
    numeric_rows,
    nums,
    read_text,
    snap_fps,
    warn_notes,
)
from lenscraft.geometry.lens import DEFAULT_SENSOR_MM
from lenscraft.trajectory import SubjectTrack, Trajectory, write_text_atomic

COMMON_OPTIONS = ("fps", "unit_scale", "sensor_width_mm", "focal_mm")


def _where(path: Path, linenos) -> list[str]:
    return [f"{path} line {n}" for n in linenos]


def _fixed_focal(fmt, path, opts, hint):
    if opts.get("focal_mm") is not None:
        f = float(opts["focal_mm"])
        if not f > 0:
            raise InputError(f"focal_mm: expected a positive number, got {f!r}")
        return f
    return default_focal(fmt, path, hint)


# --- RealEstate10K -----------------------------------------------------------------------


def write_re10k(scene: Scene, path: Path) -> list[Path]:
    """URL line, then per frame ``timestamp_us fx fy cx cy 0 0`` + world-to-camera 3x4
    row-major (OpenCV), intrinsics normalized by the image size (principal point 0.5, 0.5)."""
    w2c = cv.opencv_w2c_from_pose(scene.position, scene.world_from_camera)
    fx_n, fy_n = normalized_from_lens(scene.focal_mm, scene.sensor_mm)
    first = str(scene.trajectory.extra.get("imported_from", {}).get("url", "lenscraft"))
    lines = [first.splitlines()[0] if first.strip() else "lenscraft"]
    for i in range(scene.n_frames):
        stamp = int(round(scene.times[i] * 1e6))
        lines.append(f"{stamp} {num(fx_n[i])} {num(fy_n[i])} 0.5 0.5 0 0 {nums(w2c[i])}")
    return [write_text_atomic(path, "\n".join(lines) + "\n")]


def read_re10k(path: Path, **opts) -> Trajectory:
    """Read a RealEstate10K pose file: 19 numbers a line (with ``timestamp_us``) or 18
    (without). The first line (the clip's URL) is skipped when it is not numbers. Options:
    fps (used when lines have no timestamps; default 30), sensor_width_mm (36), unit_scale."""
    check_options("re10k", opts, ("fps", "unit_scale", "sensor_width_mm"))
    text = read_text(path)
    lines = text.splitlines()
    url = lines[0].strip() if lines else ""
    skip = 0 if _all_numbers(url) else 1
    rows = numeric_rows(path, text, (18, 19), what="[timestamp_us] fx fy cx cy 0 0 + 3x4 world-to-camera", skip=skip)
    lengths = {len(r) for _, r in rows}
    if len(lengths) > 1:
        raise InputError(f"{path}: lines mix 18 and 19 numbers; use one layout throughout")
    data = np.stack([r for _, r in rows])
    stamps = None
    if data.shape[1] == 19:
        stamps, data = data[:, 0], data[:, 1:]
    rot, notes = cv.checked_rotations(data[:, 6:].reshape(-1, 3, 4)[:, :, :3], _where(path, [n for n, _ in rows]))
    warn_notes(notes)
    w2c = data[:, 6:].reshape(-1, 3, 4).copy()
    w2c[:, :, :3] = rot
    position, world_from_camera = cv.pose_from_opencv_w2c(w2c)
    focal, sensor = lens_from_normalized(data[:, 0], data[:, 1], float(opts.get("sensor_width_mm", DEFAULT_SENSOR_MM[0])))
    if stamps is not None and len(stamps) > 1 and np.any(np.diff(stamps) <= 0):
        k = int(np.flatnonzero(np.diff(stamps) <= 0)[0])
        raise InputError(f"{path}: timestamp_us must increase frame to frame; pose {k + 2} has "
                         f"{stamps[k + 1]:.0f} after {stamps[k]:.0f}")
    fps = check_fps(opts.get("fps"))
    if fps is None:
        fps = 30.0
        if stamps is not None and len(stamps) > 1 and stamps[-1] > stamps[0]:
            span = stamps[-1] - stamps[0]  # microseconds, each stamp rounded to 0.5 us
            fps = snap_fps((len(stamps) - 1) * 1e6 / span, 1.0 / span)
    extra = {"url": url} if skip else {}
    if stamps is not None:
        extra["first_timestamp_us"] = int(stamps[0])
    return build_trajectory("re10k", path, position, world_from_camera, focal, fps=fps,
                            sensor_mm=sensor, unit_scale=float(opts.get("unit_scale", 1.0)), extra=extra)


def _all_numbers(line: str) -> bool:
    toks = line.split()
    try:
        [float(t) for t in toks]
    except ValueError:
        return False
    return bool(toks)


# --- MotionCtrl ----------------------------------------------------------------------------


def write_motionctrl(scene: Scene, path: Path) -> list[Path]:
    """JSON list of per-frame world-to-camera 3x4 (12 floats, row-major, OpenCV axes);
    MotionCtrl expects them relative to frame 0 (the exporter's default for this format)."""
    w2c = cv.opencv_w2c_from_pose(scene.position, scene.world_from_camera)
    return [write_text_atomic(path, json.dumps([m.ravel().tolist() for m in w2c]) + "\n")]


def read_motionctrl(path: Path, **opts) -> Trajectory:
    """A JSON list of world-to-camera poses, each 12 floats (3x4 row-major), a 3x4 or a 4x4
    nested list. Holds no focal length or frame rate: options focal_mm (default 37.52 with a
    warning), fps (30), unit_scale."""
    check_options("motionctrl", opts, ("fps", "unit_scale", "focal_mm"))
    try:
        data = json.loads(read_text(path))
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not JSON ({err})") from None
    if not isinstance(data, list) or not data:
        raise InputError(f"{path}: expected a JSON list of 3x4 world-to-camera poses (MotionCtrl)")
    mats = []
    for i, item in enumerate(data):
        try:
            a = np.asarray(item, float)
        except (TypeError, ValueError):
            raise InputError(f"{path} pose {i}: not an array of numbers") from None
        if a.size not in (12, 16) or not np.all(np.isfinite(a)):
            raise InputError(f"{path} pose {i}: expected 12 numbers (3x4) or 16 (4x4), got {a.size}")
        mats.append(a.reshape(-1, 4)[:3])
    w2c = np.stack(mats)
    rot, notes = cv.checked_rotations(w2c[:, :, :3], [f"{path} pose {i}" for i in range(len(w2c))])
    warn_notes(notes)
    w2c[:, :, :3] = rot
    position, world_from_camera = cv.pose_from_opencv_w2c(w2c)
    focal = _fixed_focal("MotionCtrl", path, opts, "pass focal_mm to set it")
    return build_trajectory("motionctrl", path, position, world_from_camera, focal,
                            fps=check_fps(opts.get("fps")) or 30.0, unit_scale=float(opts.get("unit_scale", 1.0)))


# --- E.T. KITTI lines ------------------------------------------------------------------------


def write_kitti(scene: Scene, path: Path) -> list[Path]:
    """12 floats a line: camera-to-world 3x4 row-major, OpenCV axes (E.T.'s ``traj/*.txt``)."""
    c2w = cv.opencv_c2w_from_pose(scene.position, scene.world_from_camera)
    return [write_text_atomic(path, "".join(nums(m) + "\n" for m in c2w))]


def read_kitti(path: Path, **opts) -> Trajectory:
    """E.T./KITTI camera-to-world lines (12 floats, OpenCV). Options: char (path of an E.T.
    character track .npy, T x 3 in the same world -> a 1.7 m human box following it),
    intrinsics (path of a .npy fx, fy, cx, cy in pixels -> focal length and sensor aspect),
    focal_mm, fps (default 25, E.T.'s rate), sensor_width_mm (36), unit_scale."""
    check_options("kitti", opts, ("fps", "unit_scale", "sensor_width_mm", "focal_mm", "char", "intrinsics"))
    text = read_text(path)
    rows = numeric_rows(path, text, (12,), what="camera-to-world 3x4 row-major")
    c2w = np.stack([r for _, r in rows]).reshape(-1, 3, 4)
    rot, notes = cv.checked_rotations(c2w[:, :, :3], _where(path, [n for n, _ in rows]))
    warn_notes(notes)
    c2w[:, :, :3] = rot
    position, world_from_camera = cv.pose_from_opencv_c2w(c2w)
    width = float(opts.get("sensor_width_mm", DEFAULT_SENSOR_MM[0]))
    sensor = np.array(DEFAULT_SENSOR_MM, float)
    if opts.get("intrinsics") is not None:
        k = _load_npy(Path(opts["intrinsics"]), "intrinsics").ravel()
        if k.size != 4:
            raise InputError(f"{opts['intrinsics']}: expected 4 numbers fx, fy, cx, cy (pixels), got {k.size}")
        fx, fy, cx, cy = (float(v) for v in k)
        if cx <= 0 or cy <= 0:
            raise InputError(f"{opts['intrinsics']}: principal point must be positive (the image centre)")
        # E.T. stores the principal point at the image centre, so the image is 2cx x 2cy.
        focal, sensor = lens_from_normalized(fx / (2 * cx), fy / (2 * cy), width)
        focal = float(focal[0])
    else:
        focal = _fixed_focal("KITTI", path, opts, "pass intrinsics (an E.T. intrinsics .npy) or focal_mm")
    scale = float(opts.get("unit_scale", 1.0))
    subject = None
    if opts.get("char") is not None:
        subject = _et_character(Path(opts["char"]), position, scale)
    return build_trajectory("kitti", path, position, world_from_camera, focal,
                            fps=check_fps(opts.get("fps")) or 25.0, sensor_mm=sensor, unit_scale=scale,
                            subject=subject)


#: E.T. treats the character as a point; we give it the paper's 1.7 m human box.
ET_CHARACTER_HEIGHT_M = 1.7


def _et_character(path: Path, camera_position: np.ndarray, unit_scale: float) -> SubjectTrack:
    """An E.T. character centre track (T, 3, OpenCV world) -> a human box of height 1.7 m
    centred on it, facing the camera's first position (E.T. stores no heading)."""
    from lenscraft.subject.classes import subject_class

    pts = _load_npy(path, "char")
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"{path}: expected a T x 3 array of character centres, got shape {pts.shape}")
    if len(pts) != len(camera_position):
        raise InputError(f"{path}: {len(pts)} character frames but the camera track has {len(camera_position)}")
    center = cv.world_from_opencv_world_points(pts) / unit_scale
    human = subject_class("human")
    size = np.asarray(human.size, float) * (ET_CHARACTER_HEIGHT_M / human.size[1])
    to_cam = camera_position[0] / unit_scale - center[0]
    yaw = float(np.arctan2(to_cam[0], to_cam[2])) if np.hypot(to_cam[0], to_cam[2]) > 1e-9 else 0.0
    ratio = size / np.asarray(human.size, float)
    return SubjectTrack(center=center, size=size, yaw=np.full(len(center), yaw), class_name="human",
                        attention_center=np.asarray(human.abox_offset) * ratio,
                        attention_size=np.asarray(human.abox_size) * ratio)


def _load_npy(path: Path, what: str) -> np.ndarray:
    try:
        a = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as err:
        raise InputError(f"{what}: cannot read {path} as a .npy array ({err})") from None
    a = np.asarray(a, float)
    if not np.all(np.isfinite(a)):
        raise InputError(f"{path}: NaN or infinite values")
    return a


# --- COLMAP ------------------------------------------------------------------------------------

COLMAP_IMAGE_WIDTH = 1920
_FX_FY_MODELS = {"PINHOLE", "OPENCV", "FULL_OPENCV", "OPENCV_FISHEYE", "FOV", "THIN_PRISM_FISHEYE"}
_F_MODELS = {"SIMPLE_PINHOLE", "SIMPLE_RADIAL", "RADIAL", "SIMPLE_RADIAL_FISHEYE", "RADIAL_FISHEYE"}


def write_colmap(scene: Scene, path: Path) -> list[Path]:
    """A COLMAP text model in folder ``path``: cameras.txt (PINHOLE, one camera if the focal
    length is fixed, else one per frame; images 1920 px wide), images.txt (world-to-camera
    ``QW QX QY QZ TX TY TZ``, OpenCV, images ``frame_00000.png`` ...), empty points3D.txt."""
    folder = Path(path)
    if folder.suffix == ".txt":
        folder = folder.parent
    w = COLMAP_IMAGE_WIDTH
    h = int(round(w * scene.sensor_mm[1] / scene.sensor_mm[0]))
    fx_n, fy_n = normalized_from_lens(scene.focal_mm, scene.sensor_mm)
    fixed = bool(np.all(scene.focal_mm == scene.focal_mm[0]))
    n_cams = 1 if fixed else scene.n_frames
    cams = ["# Camera list with one line of data per camera:",
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]", f"# Number of cameras: {n_cams}"]
    for c in range(n_cams):
        cams.append(f"{c + 1} PINHOLE {w} {h} {num(fx_n[c] * w)} {num(fy_n[c] * h)} {num(w / 2)} {num(h / 2)}")
    w2c = cv.opencv_w2c_from_pose(scene.position, scene.world_from_camera)
    q = cv.quat_wxyz_from_xyzw(cv.quats_from_rotations(w2c[:, :, :3]))
    imgs = ["# Image list with two lines of data per image:",
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME",
            "#   POINTS2D[] as (X, Y, POINT3D_ID)",
            f"# Number of images: {scene.n_frames}, mean observations per image: 0",
            f"# lenscraft fps {num(scene.fps)}"]
    for i in range(scene.n_frames):
        cam = 1 if fixed else i + 1
        imgs.append(f"{i + 1} {nums(q[i])} {nums(w2c[i, :, 3])} {cam} frame_{i:05d}.png")
        imgs.append("")
    pts = "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[]\n# Number of points: 0\n"
    return [write_text_atomic(folder / "cameras.txt", "\n".join(cams) + "\n"),
            write_text_atomic(folder / "images.txt", "\n".join(imgs) + "\n"),
            write_text_atomic(folder / "points3D.txt", pts)]


def read_colmap(path: Path, **opts) -> Trajectory:
    """A COLMAP text model: ``path`` is its folder or its images.txt (cameras.txt beside it
    gives the focal length; without it the default, with a warning). Frames are the images
    in natural order of NAME. Options: fps (default: the ``# lenscraft fps`` comment, else
    30), sensor_width_mm (36), focal_mm, unit_scale."""
    check_options("colmap", opts, COMMON_OPTIONS)
    path = Path(path)
    images = path / "images.txt" if path.is_dir() else path
    text = read_text(images)
    lines = text.splitlines()
    entries, fps_comment, i = [], None, 0
    while i < len(lines):
        s, lineno = lines[i].strip(), i + 1
        i += 1
        if s.startswith("# lenscraft fps"):
            fps_comment = float(s.split()[-1])
        if not s or s.startswith("#"):
            continue
        tok = s.split()
        if len(tok) < 10:
            raise InputError(f"{images} line {lineno}: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME (10 fields), got {len(tok)}")
        from lenscraft.formats._common import parse_numbers
        vals = parse_numbers(images, lineno, tok[1:9])
        entries.append((natural_key(" ".join(tok[9:])), lineno, vals[:4], vals[4:7], int(vals[7])))
        i += 1  # the POINTS2D line that follows every image line
    if not entries:
        raise InputError(f"{images}: no images found (expected COLMAP images.txt lines)")
    entries.sort(key=lambda e: e[0])
    qwxyz = np.stack([e[2] for e in entries])
    norms = np.linalg.norm(qwxyz, axis=1)
    if np.any(np.abs(norms - 1) > 1e-3):
        k = int(np.argmax(np.abs(norms - 1)))
        raise InputError(f"{images} line {entries[k][1]}: quaternion norm {norms[k]:.4g}; expected a unit quaternion")
    w2c = np.zeros((len(entries), 3, 4))
    w2c[:, :, :3] = cv.rotations_from_quats(cv.quat_xyzw_from_wxyz(qwxyz / norms[:, None]))
    w2c[:, :, 3] = np.stack([e[3] for e in entries])
    position, world_from_camera = cv.pose_from_opencv_w2c(w2c)
    width = float(opts.get("sensor_width_mm", DEFAULT_SENSOR_MM[0]))
    cameras_txt = images.parent / "cameras.txt"
    sensor = np.array(DEFAULT_SENSOR_MM, float)
    if opts.get("focal_mm") is not None or not cameras_txt.exists():
        focal = _fixed_focal("COLMAP images.txt without cameras.txt", images, opts, "pass focal_mm to set it")
    else:
        cams = _colmap_cameras(cameras_txt)
        missing = [e for e in entries if e[4] not in cams]
        if missing:
            raise InputError(f"{images} line {missing[0][1]}: camera {missing[0][4]} is not in {cameras_txt}")
        norm = np.array([cams[e[4]] for e in entries])
        focal, sensor = lens_from_normalized(norm[:, 0], norm[:, 1], width)
    fps = check_fps(opts.get("fps")) or fps_comment or 30.0
    return build_trajectory("colmap", images, position, world_from_camera, focal, fps=fps,
                            sensor_mm=sensor, unit_scale=float(opts.get("unit_scale", 1.0)))


def _colmap_cameras(path: Path) -> dict[int, tuple[float, float]]:
    """camera id -> (fx / W, fy / H) from a COLMAP cameras.txt."""
    from lenscraft.formats._common import parse_numbers

    out = {}
    for lineno, line in enumerate(read_text(path).splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        tok = s.split()
        if len(tok) < 5:
            raise InputError(f"{path} line {lineno}: expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[], got {len(tok)} fields")
        model = tok[1]
        vals = parse_numbers(path, lineno, [tok[0]] + tok[2:])
        cam_id, w, h, params = int(vals[0]), vals[1], vals[2], vals[3:]
        if model in _FX_FY_MODELS and len(params) >= 2:
            fx, fy = params[0], params[1]
        elif model in _F_MODELS and len(params) >= 1:
            fx = fy = params[0]
        else:
            raise InputError(f"{path} line {lineno}: camera model {model!r} with {len(params)} parameters is not supported; "
                             f"supported: {', '.join(sorted(_FX_FY_MODELS | _F_MODELS))}")
        if w <= 0 or h <= 0:
            raise InputError(f"{path} line {lineno}: image size must be positive")
        out[cam_id] = (fx / w, fy / h)
    return out
