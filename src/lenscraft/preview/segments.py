"""A trajectory's segments (DESIGN.md §6) in the words and numbers that the storyboard, the
viewer's timeline and the exporters' markers share: one row a segment with its frames,
times, cut flag, movement and a short label.

Segments are numbered from 1 wherever a person reads them (storyboard, timeline, Blender
marker names, the CSV ``segment`` column); frames from 0, as in the trajectory file.
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from lenscraft.trajectory import Trajectory, check_segments

#: The most storyboard views; a shot with more segments shows this many of them.
MAX_VIEWS = 8


def segment_table(traj: Trajectory) -> list[dict[str, Any]]:
    """``traj.segments``, also for a trajectory resampled after its table was written
    (``Trajectory.resample`` keeps ``extra`` as it was): a table that covers another frame
    count is first checked against its own length, then carried over by time
    (``remap_segments``)."""
    table = traj.extra.get("segments")
    if isinstance(table, list) and table and isinstance(table[-1], dict):
        n_src = table[-1].get("last")
        if isinstance(n_src, int) and not isinstance(n_src, bool) and n_src + 1 != traj.n_frames:
            return remap_segments(check_segments(table, n_src + 1), n_src + 1, traj.n_frames)
    return traj.segments


def remap_segments(table: list[dict[str, Any]], n_src: int, n_dst: int) -> list[dict[str, Any]]:
    """A segment table of ``n_src`` frames carried to ``n_dst`` frames over the same span of
    time: segment k starts at the first new frame at or after its old start time (the
    boundary frame starts the next segment). Segments left without a frame are dropped
    (their cut flag passes to the segment that takes their place); each entry's ``source``
    is its index in ``table``."""
    if n_src == n_dst:
        return [dict(s) for s in table]
    u = np.array([s["first"] for s in table], float) / max(n_src - 1, 1)
    first = np.minimum(np.ceil(u * (n_dst - 1) - 1e-9).astype(int), n_dst - 1)
    out: list[dict[str, Any]] = []
    for k, f in enumerate(first):
        seg = {"first": int(f), "last": -1, "cut": bool(table[k]["cut"]), "source": k}
        if out and out[-1]["first"] == f:  # the earlier one lost its frames: this one owns f
            seg["cut"] = (seg["cut"] or out[-1]["cut"]) and f > 0
            out[-1] = seg
        else:
            out.append(seg)
    for a, b in zip(out, out[1:]):
        a["last"] = b["first"] - 1
    out[-1]["last"] = n_dst - 1
    return out


def segment_rows(traj: Trajectory, table: Optional[list[dict[str, Any]]] = None) -> list[dict[str, Any]]:
    """One row a segment: ``number`` (from 1), ``first``, ``last``, ``cut``, ``start_s``,
    ``end_s`` (segment k spans [t_k, t_k+1], the last ends on the last frame), the
    resolved ``movement`` dict (from ``traj.extra["shot_resolved"]`` when it has one for
    that segment, else the shot's movement for a one-segment shot, else None),
    ``duration_s`` and ``label`` (``movement_label``, or ``"segment k"``)."""
    table = segment_table(traj) if table is None else table
    written = traj.extra.get("segments")
    moves = _movements(traj, len(written) if isinstance(written, list) and written else len(table))
    rows = []
    for k, seg in enumerate(table):
        end = seg["last"] + 1 if k + 1 < len(table) else seg["last"]
        move = moves[seg.get("source", k)]
        rows.append({
            "number": k + 1, "first": seg["first"], "last": seg["last"], "cut": bool(seg["cut"]),
            "start_s": seg["first"] / traj.fps, "end_s": end / traj.fps,
            "duration_s": (end - seg["first"]) / traj.fps,
            "movement": move, "label": movement_label(move) or f"segment {k + 1}",
        })
    return rows


def _movements(traj: Trajectory, n: int) -> list[Optional[dict[str, Any]]]:
    resolved = traj.extra.get("shot_resolved")
    segs = resolved.get("segments") if isinstance(resolved, dict) else None
    if isinstance(segs, list) and len(segs) == n:
        return [s.get("movement") if isinstance(s, dict) and isinstance(s.get("movement"), dict) else None
                for s in segs]
    if n == 1:
        from lenscraft.preview.describe import resolved_shot

        for shot in (resolved, resolved_shot(traj)):
            move = shot.get("movement") if isinstance(shot, dict) else None
            if isinstance(move, dict) and move.get("type"):
                return [move]
    return [None] * n


def movement_label(move: Optional[dict[str, Any]]) -> Optional[str]:
    """``truckRight + dollyIn (slow, small)``, ``craneUp (30°)``, ``static``: the names
    done together, then the pace and the amount where given; None without a type."""
    if not isinstance(move, dict) or not move.get("type"):
        return None
    names = move["type"]
    names = [names] if isinstance(names, str) else [str(n) for n in names]
    if names == ["static"]:  # a hold has no pace or amount to speak of
        return "static"
    details = [str(move["pace"])] if move.get("pace") else []
    amount = amount_text(move.get("amount"))
    if amount:
        details.append(amount)
    return " + ".join(names) + (f" ({', '.join(details)})" if details else "")


def amount_text(amount: Any) -> Optional[str]:
    """An amount word as it is, numbers with their unit: ``30°``, ``1.2 m``, ``0.5× dist``,
    ``zoom ×2``."""
    if isinstance(amount, str):
        return amount
    if not isinstance(amount, dict):
        return None
    units = {"angle_deg": "{:g}°", "distance_m": "{:.3g} m", "distance_ratio": "{:.3g}× dist",
             "zoom_ratio": "zoom ×{:.3g}"}
    bits = [units[k].format(float(v)) for k, v in amount.items()
            if k in units and isinstance(v, (int, float)) and math.isfinite(v)]
    return ", ".join(bits) or None


def segment_of_frame(rows: list[dict[str, Any]], frames) -> np.ndarray:
    """The row index (F,) of the segment each frame belongs to."""
    firsts = np.array([r["first"] for r in rows])
    return np.searchsorted(firsts, np.asarray(frames), side="right") - 1


def even_frames(n_frames: int, n_views: int) -> np.ndarray:
    """Up to ``n_views`` distinct frame indices (V,), evenly spaced from first to last."""
    return np.unique(np.round(np.linspace(0, n_frames - 1, n_views)).astype(int))


def view_change(traj: Trajectory, rows: list[dict[str, Any]]) -> np.ndarray:
    """How much the picture has changed by each frame (T,), cumulative from 0: the camera's
    travel and the subject's, over the camera-subject distance, plus the camera's turn in
    radians and the log of its zoom; a cut's jump counts nothing (it is a new shot)."""
    from scipy.spatial.transform import Rotation

    if traj.n_frames < 2:
        return np.zeros(traj.n_frames)
    q = Rotation.from_quat(traj.rotation)
    turn = (q[:-1].inv() * q[1:]).magnitude()  # (T-1,) radians
    reach = np.full(traj.n_frames, float(np.max(np.ptp(traj.position, axis=0))) or 1.0)
    moved = np.linalg.norm(np.diff(traj.position, axis=0), axis=-1)
    if traj.subject is not None:
        reach = np.maximum(np.linalg.norm(traj.position - traj.subject.center, axis=-1), 1e-9)
        moved = moved + np.linalg.norm(np.diff(traj.subject.center, axis=0), axis=-1)
    step = moved / reach[:-1] + turn + np.abs(np.diff(np.log(traj.focal_length_mm)))
    step[[r["first"] - 1 for r in rows if r["cut"] and r["first"] > 0]] = 0.0
    return np.r_[0.0, np.cumsum(step)]


def storyboard_frames(rows: list[dict[str, Any]], n_frames: int, n_views: int,
                      change: Optional[np.ndarray] = None) -> np.ndarray:
    """Frames (V,) for the storyboard's camera views, sorted and distinct.

    One segment: ``n_views`` frames evenly spaced from first to last. Several: every
    segment's first frame (a cut shows its new setup), the shot's last frame, the last frame
    before each cut (the setup it leaves), then the middles of the longest gaps, ``n_views``
    in all, raised to the segment count when that is larger, never past ``MAX_VIEWS``: a
    shot of more segments shows ``MAX_VIEWS`` of them, spread evenly. With ``change``
    (``view_change``), gaps are measured and split by how much the picture changes, so a
    hold gets no second view of the same picture (fewer views then, rather than copies)."""
    if len(rows) <= 1:
        return even_frames(n_frames, n_views)
    budget = min(max(n_views, len(rows)), MAX_VIEWS, n_frames)
    if len(rows) > budget:
        keep = np.unique(np.round(np.linspace(0, len(rows) - 1, budget)).astype(int))
        return np.array([rows[k]["first"] for k in keep])
    frames_apart = change is None or not change[-1] > 0
    chosen = {r["first"] for r in rows}
    for f in [n_frames - 1] + [r["first"] - 1 for r in rows if r["cut"]]:
        start = rows[int(segment_of_frame(rows, f))]["first"]
        if len(chosen) < budget and (frames_apart or change[f] - change[start] >= 0.02 * change[-1]):
            chosen.add(f)  # the setup a segment ends on, unless it is the one it began with
    dead: set[int] = set()  # gaps (by their first frame) that no new frame splits
    while len(chosen) < budget:
        pts = np.array(sorted(chosen))
        room = (np.diff(pts) >= 2) & ~np.isin(pts[:-1], list(dead))
        gaps = np.diff(pts) if frames_apart else np.diff(change[pts])
        gaps = np.where(room, gaps, -1.0)
        k = int(np.argmax(gaps))
        if not room[k] or (not frames_apart and gaps[k] < 0.02 * change[-1]):
            break
        a, b = int(pts[k]), int(pts[k + 1])
        if frames_apart:
            chosen.add(a + (b - a) // 2)
            continue
        # the frame halfway in change; it must differ from both neighbours' pictures
        mid = a + 1 + int(np.argmin(np.abs(change[a + 1:b] - 0.5 * (change[a] + change[b]))))
        if min(change[mid] - change[a], change[b] - change[mid]) < 0.01 * change[-1]:
            dead.add(a)
        else:
            chosen.add(mid)
    return np.array(sorted(chosen))


def export_rows(scene) -> list[dict[str, Any]]:
    """The segment rows of an exporter's prepared scene, times on the scene's clock; []
    for a one-segment shot, which exporters mark with nothing (the file stays as a v1
    shot's)."""
    rows = segment_rows(scene.trajectory)
    return rows if len(rows) > 1 else []
