"""Build the viewer page: one HTML file holding three.js, the app and the trajectory.

``viewer/assets/`` has the page template, its CSS and JS, and three.js copied from npm by
``build_assets.py``. Every script is inlined: three.js and OrbitControls as ``data:`` URLs
in an import map (so that the app's ``import ... from 'three'`` resolves without a
server or a network), the trajectory as a JSON script element with ``<``, ``>``, ``&``
and the JavaScript line separators escaped, so no value can close the element or
inject markup. Text reaches the page through ``textContent`` only.
"""

from __future__ import annotations

import base64
import html
import json
import re
import webbrowser
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from lenscraft.errors import LensCraftError
from lenscraft.preview import geometry as G
from lenscraft.preview.describe import facts_line, format_length, shot_caption, shot_line
from lenscraft.preview.segments import segment_rows, storyboard_frames, view_change
from lenscraft.preview.storyboard import (
    COLORS,
    SAFE_AREA,
    segment_color,
    time_colors,
)
from lenscraft.trajectory import Trajectory, write_text_atomic

N_SAMPLED_PYRAMIDS = 5  # as many as the storyboard's camera views


def asset(name: str) -> str:
    """The text of one file of ``viewer/assets/``."""
    path = resources.files("lenscraft.viewer").joinpath("assets", name)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise LensCraftError(
            f"viewer asset {name} is missing from the installed package; rebuild it with "
            "`npm ci && python -m lenscraft.viewer.build_assets`"
        ) from None


def three_manifest() -> dict[str, Any]:
    """Version and checksums of the bundled three.js (``assets/three-version.json``)."""
    return json.loads(asset("three-version.json"))


def _import_map() -> str:
    imports = {}
    for name, info in three_manifest()["files"].items():
        b64 = base64.b64encode(asset(name).encode("utf-8")).decode("ascii")
        imports[info["import_name"]] = f"data:text/javascript;base64,{b64}"
    return json.dumps({"imports": imports}, indent=1)


def script_json(value: Any) -> str:
    """JSON that is safe inside a ``<script type="application/json">`` element."""
    text = json.dumps(value, separators=(",", ":"), allow_nan=False)
    for ch, esc in (("<", "\\u003c"), (">", "\\u003e"), ("&", "\\u0026"),
                    ("\u2028", "\\u2028"), ("\u2029", "\\u2029")):
        text = text.replace(ch, esc)
    return text


def payload(traj: Trajectory) -> dict[str, Any]:
    """Everything the page draws, as plain JSON values: the trajectory per frame, its
    words, the storyboard's colours (one palette for both), the segments for the timeline
    and scale hints."""
    hex_colors = ["#%02x%02x%02x" % tuple(int(round(255 * c)) for c in rgba[:3])
                  for rgba in time_colors(traj)]
    pts = [traj.position]
    subject = None
    if traj.subject is not None:
        s = traj.subject
        subject = {
            "class": s.class_name, "center": s.center.tolist(), "size": s.size.tolist(),
            "yaw": s.yaw.tolist(), "abox_center": s.attention_center.tolist(),
            "abox_size": s.attention_size.tolist(),
        }
        pts.append(s.center + 0.5 * s.size)
        pts.append(s.center - 0.5 * s.size)
    depth = [G.view_depth(traj, i) for i in range(traj.n_frames)]
    rows = segment_rows(traj)
    # the storyboard's views (evenly spaced for one segment; one a segment at least)
    sampled = storyboard_frames(rows, traj.n_frames, N_SAMPLED_PYRAMIDS, view_change(traj, rows))
    for i in sampled:  # the drawn pyramids belong in the world view's first framing
        pts.append(G.frustum_points(traj.position[i], traj.rotation[i],
                                    traj.focal_length_mm[i], traj.sensor_mm, depth[i]))
    pts = np.concatenate(pts, 0)
    lo, hi = pts.min(0), pts.max(0)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), G.scene_scale(traj), 1e-3)
    step = G.ground_step(traj)
    return {
        "fps": traj.fps, "n_frames": traj.n_frames,
        "position": traj.position.tolist(), "rotation": traj.rotation.tolist(),
        "focal_length_mm": traj.focal_length_mm.tolist(), "sensor_mm": traj.sensor_mm.tolist(),
        "subject": subject, "shot": traj.shot,
        "title": shot_caption(traj.shot) or (
            "Camera path (no subject)" if traj.subject is None else "Camera trajectory"),
        "scd_line": shot_line(traj.shot), "facts": facts_line(traj),
        "colors": COLORS, "time_colors": hex_colors, "safe_area": SAFE_AREA,
        "sampled_frames": sampled.tolist(),
        "segments": [{"number": r["number"], "first": r["first"], "last": r["last"], "cut": r["cut"],
                      "start_s": r["start_s"], "end_s": r["end_s"], "label": r["label"],
                      "color": segment_color(k)} for k, r in enumerate(rows)],
        "frustum_depth": depth,
        "scene": {"center": ((lo + hi) / 2).tolist(), "radius": radius},
        "scale": G.scene_scale(traj), "ground_step": step, "ground_step_label": format_length(step),
        "grid_reach": max(30 * step, 3 * radius),
        "fog_reach": max(14 * step, 2.0 * float(np.median(_subject_distance(traj)))),
    }


def _subject_distance(traj: Trajectory) -> np.ndarray:
    """Camera-to-subject distance per frame (T,); without a subject, the camera height."""
    if traj.subject is None:
        return np.abs(traj.position[:, 1])
    return np.linalg.norm(traj.position - traj.subject.center, axis=-1)


def build_page(traj: Trajectory) -> str:
    """The whole self-contained HTML page for ``traj``."""
    data = payload(traj)
    parts = {
        "@@THREE_VERSION@@": html.escape(three_manifest()["version"]),
        "@@TITLE@@": html.escape(f"LensCraft · {data['title']}"),
        "@@CSS@@": asset("viewer.css"),
        "@@IMPORTMAP@@": _import_map(),
        "@@DATA@@": script_json(data),
        "@@APP@@": asset("viewer.js"),
    }
    template = asset("viewer.html")
    for key in parts:
        if template.count(key) != 1:
            raise LensCraftError(f"viewer template must hold {key} once")
    # One scan of the template: inserted text (which may hold anything) is never re-scanned.
    return _MARKER.sub(lambda m: parts[m.group(0)], template)


_MARKER = re.compile(r"@@(?:THREE_VERSION|TITLE|CSS|IMPORTMAP|DATA|APP)@@")


def write_page(traj: Trajectory, path: str | Path) -> Path:
    """Write the page for ``traj`` to ``path`` atomically and return the path."""
    return write_text_atomic(path, build_page(traj))


def open_in_browser(path: str | Path) -> bool:
    """Open a written page in the default browser; False when none could be started."""
    return webbrowser.open(Path(path).resolve().as_uri())
