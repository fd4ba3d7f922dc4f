"""Plain per-frame tables: Nuke ``.chan`` and CSV.

Nuke's world and camera match ours (+Y up, camera looks -Z), so a .chan needs no axis change,
only the rotation order: Nuke's default ZXY (``conventions.NUKE_ROTATION_ORDER``).
The CSV is LensCraft's own axes, one row a frame, for spreadsheets and game engines' importers;
its ``segment`` column numbers each frame's segment from 1 (DESIGN.md §6) and ``cut`` is 1 on
the first frame of a segment that starts with a cut (a .chan has no place for either).
"""

from __future__ import annotations

import csv
import io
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
    num,
    numeric_rows,
    nums,
    parse_numbers,
    read_text,
)
from lenscraft.geometry.lens import DEFAULT_SENSOR_MM, focal_from_vertical_fov
from lenscraft.trajectory import write_text_atomic

#: Nuke numbers frames from 1.
CHAN_FIRST_FRAME = 1
CSV_COLUMNS = ("frame", "time", "x", "y", "z", "qx", "qy", "qz", "qw", "focal_mm", "segment", "cut")


def write_chan(scene: Scene, path: Path) -> list[Path]:
    """``frame tx ty tz rx ry rz vfov`` a line: degrees, rotation order ZXY (Nuke's default),
    frames from 1, vertical FOV of the sensor's height."""
    euler = cv.nuke_euler_deg_from_rotation(scene.world_from_camera)
    vfov = np.degrees(scene.vertical_fov_rad)
    lines = [
        f"{i + CHAN_FIRST_FRAME} {nums(scene.position[i])} {nums(euler[i])} {num(vfov[i])}"
        for i in range(scene.n_frames)
    ]
    return [write_text_atomic(path, "\n".join(lines) + "\n")]


def read_chan(path: Path, **opts):
    """A Nuke .chan: 7 (no vfov) or 8 numbers a line. Options: fps (default 30), sensor_mm
    (the sensor the vfov is measured on; default 36 x 20.25), unit_scale."""
    check_options("chan", opts, ("fps", "unit_scale", "sensor_mm"))
    rows = numeric_rows(path, read_text(path), (7, 8), what="frame tx ty tz rx ry rz [vfov]")
    if len({len(r) for _, r in rows}) > 1:
        raise InputError(f"{path}: lines mix 7 and 8 numbers")
    data = np.stack([r for _, r in rows])
    sensor = np.asarray(opts.get("sensor_mm", DEFAULT_SENSOR_MM), float).reshape(2)
    rot = cv.rotation_from_nuke_euler_deg(data[:, 4:7])
    if data.shape[1] == 8:
        vfov = data[:, 7]
        if np.any((vfov <= 0) | (vfov >= 180)):
            bad = rows[int(np.argmax((vfov <= 0) | (vfov >= 180)))][0]
            raise InputError(f"{path} line {bad}: vfov must be in (0, 180) degrees")
        focal = focal_from_vertical_fov(np.radians(vfov), sensor[1])
    else:
        focal = default_focal("this .chan", path, "it has no vfov column")
    return build_trajectory("chan", path, data[:, 1:4], rot, focal, fps=check_fps(opts.get("fps")) or 30.0,
                            sensor_mm=sensor, unit_scale=float(opts.get("unit_scale", 1.0)))


def write_csv(scene: Scene, path: Path) -> list[Path]:
    """Header ``frame,time,x,y,z,qx,qy,qz,qw,focal_mm,segment,cut``, then a row a frame in
    LensCraft's axes (world +Y up; quaternion world_from_camera, camera looks -Z); ``segment``
    from 1 (1 throughout for a one-segment shot), ``cut`` 1 where a cut starts a segment."""
    from lenscraft.preview.segments import segment_of_frame, segment_rows

    q = cv.quats_from_rotations(scene.world_from_camera)
    rows = segment_rows(scene.trajectory)
    seg = segment_of_frame(rows, np.arange(scene.n_frames))
    cut = np.zeros(scene.n_frames, int)
    cut[[r["first"] for r in rows if r["cut"]]] = 1
    buf = io.StringIO()
    buf.write(",".join(CSV_COLUMNS) + "\n")
    for i in range(scene.n_frames):
        vals = [num(scene.times[i]), *(num(v) for v in scene.position[i]), *(num(v) for v in q[i]), num(scene.focal_mm[i])]
        buf.write(f"{i}," + ",".join(vals) + f",{seg[i] + 1},{cut[i]}\n")
    return [write_text_atomic(path, buf.getvalue())]


def read_csv(path: Path, **opts):
    """A CSV with a header naming at least x,y,z,qx,qy,qz,qw (any order; ``time`` gives the
    frame rate, ``focal_mm`` the lens, ``segment`` and ``cut`` the segment table, kept when
    it has more than one segment). Options: fps, sensor_mm, focal_mm, unit_scale."""
    check_options("csv", opts, ("fps", "unit_scale", "sensor_mm", "focal_mm"))
    text = read_text(path)
    reader = csv.reader(io.StringIO(text))
    try:
        header = [h.strip().lower() for h in next(reader)]
    except StopIteration:
        raise InputError(f"{path}: empty file") from None
    need = ("x", "y", "z", "qx", "qy", "qz", "qw")
    missing = [c for c in need if c not in header]
    if missing:
        raise InputError(f"{path} line 1: header lacks {', '.join(missing)}; expected columns {','.join(CSV_COLUMNS)}")
    rows = []
    for lineno, row in enumerate(reader, start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise InputError(f"{path} line {lineno}: expected {len(header)} values (as the header), got {len(row)}")
        rows.append(parse_numbers(path, lineno, [c.strip() for c in row]))
    if not rows:
        raise InputError(f"{path}: no data rows")
    data = np.stack(rows)
    col = {name: data[:, header.index(name)] for name in header}
    q = np.stack([col[c] for c in ("qx", "qy", "qz", "qw")], -1)
    norms = np.linalg.norm(q, axis=1)
    if np.any(np.abs(norms - 1) > 1e-3):
        k = int(np.argmax(np.abs(norms - 1)))
        raise InputError(f"{path} line {k + 2}: quaternion norm {norms[k]:.4g}; expected a unit quaternion")
    rot = cv.rotations_from_quats(q / norms[:, None])
    fps = check_fps(opts.get("fps"))
    if fps is None:
        fps = 30.0
        if "time" in col and len(data) > 1:
            t = col["time"]
            if t[-1] <= t[0]:
                raise InputError(f"{path}: time must increase")
            fps = (len(t) - 1) / (t[-1] - t[0])
    if opts.get("focal_mm") is not None:
        focal = float(opts["focal_mm"])
    elif "focal_mm" in col:
        focal = col["focal_mm"]
    else:
        focal = default_focal("this CSV", path, "no focal_mm column")
    sensor = np.asarray(opts.get("sensor_mm", DEFAULT_SENSOR_MM), float).reshape(2)
    pos = np.stack([col["x"], col["y"], col["z"]], -1)
    traj = build_trajectory("csv", path, pos, rot, focal, fps=fps, sensor_mm=sensor,
                            unit_scale=float(opts.get("unit_scale", 1.0)))
    if "segment" in col:
        table = _csv_segments(path, col["segment"], col.get("cut"))
        if len(table) > 1:
            traj.extra["segments"] = table
    return traj


def _csv_segments(path: Path, seg: np.ndarray, cut) -> list[dict]:
    """The segment table of the ``segment`` (from 1, each row the same or one more) and
    ``cut`` (0 or 1, 1 only where a segment starts) columns; line numbers count the header."""
    cut = np.zeros(len(seg)) if cut is None else cut
    step = np.diff(seg, prepend=seg[0] - 1)
    bad = (seg != np.round(seg)) | ~np.isin(step, (0, 1))
    bad[0] = seg[0] != 1
    if bad.any():
        k = int(np.argmax(bad))
        raise InputError(f"{path} line {k + 2}: segment {seg[k]:g} after "
                         f"{'nothing' if k == 0 else f'{seg[k - 1]:g}'}; segments number the frames "
                         "1, 1, ..., 2, 2, ... (each row the same as the one before or one more, from 1)")
    wrong = ~np.isin(cut, (0, 1)) | ((cut == 1) & (step == 0)) | ((cut == 1) & (np.arange(len(seg)) == 0))
    if wrong.any():
        k = int(np.argmax(wrong))
        raise InputError(f"{path} line {k + 2}: cut {cut[k]:g}; cut is 1 only on the first row of a "
                         "segment after the first (where the camera jumps), else 0")
    first = np.flatnonzero(step == 1)
    last = np.r_[first[1:] - 1, len(seg) - 1]
    return [{"first": int(a), "last": int(b), "cut": bool(cut[a])} for a, b in zip(first, last)]
