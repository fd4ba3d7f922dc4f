"""The storyboard PNG (``preview.png``): what a user sees first of a shot.

Left, a top-down plan: the ground grid in metres, the subject's box footprints at the
sampled frames and its path, the camera path coloured by time, the camera's view pyramid
at the sampled frames, a north arrow and a scale bar. Right, 4-6 camera views at evenly
spaced frames: the ground to the horizon, the projected VBox and ABox (wireframes clipped
to the frame), the rule-of-thirds grid and the 90% action-safe rectangle. Each view's
border has its frame's colour on the time scale, as does its pyramid in the plan.

A shot of several segments (DESIGN.md §6) shows each: the plan marks every boundary on the
camera path (a cut as a dashed jump, never drawn as travel), the time scale marks the
boundaries, each camera view is labelled with its segment's number and movement, and the
views are chosen so that every segment shows at least one (``segments.storyboard_frames``).

Drawn with matplotlib's object API on an Agg canvas (no pyplot state, no display needed)
and written atomically.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from lenscraft.errors import InputError
from lenscraft.geometry.lens import box_corners, project
from lenscraft.preview import geometry as G
from lenscraft.preview.describe import (
    facts_line,
    format_length,
    resolved_shot,
    shot_caption,
    shot_line,
)
from lenscraft.preview.segments import (
    MAX_VIEWS,
    even_frames,
    segment_of_frame,
    segment_rows,
    storyboard_frames,
    view_change,
)
from lenscraft.trajectory import Trajectory, write_text_atomic

# One palette for the storyboard and the HTML viewer (viewer/assets/viewer.js).
COLORS = {
    "vbox": "#1d6fa3",
    "abox": "#e4572e",
    "trail": "#7d8791",
    "sky": "#eef1f5",
    "ground": "#ddd7c9",
    "ground_grid": "#9c937f",
    "plan_bg": "#fafaf8",
    "plan_grid": "#dfe2e6",
    "guides": "#3c4650",
    "text": "#1f2933",
    "muted": "#5f6b76",
    "cut": "#c0392b",
}
# Segment k's colour is SEGMENT_COLORS[k % 8] (labels here, timeline bands in the viewer).
SEGMENT_COLORS = ("#4e79a7", "#f28e2b", "#59a14f", "#b07aa1", "#76b7b2", "#edc948",
                  "#ff9da7", "#9c755f")
TIME_CMAP = "viridis"
TIME_RANGE = (0.0, 0.88)  # the part of viridis used: purple (start) to green-yellow (end)
SAFE_AREA = 0.9  # action-safe: 90% of the frame
FIG_SIZE_IN = (16.0, 9.0)
DPI = 100


def render_storyboard(traj: Trajectory, path, *, n_views: int = 5, dpi: int = DPI) -> Path:
    """Draw ``traj`` as a storyboard PNG at ``path`` (16 x 9 in at ``dpi``: 1600 x 900 px by
    default) and return the path. ``n_views`` camera views (1-8, default 5) at evenly spaced
    frames; a shot of several segments gets at least one view a segment (``n_views`` raised
    to the segment count, at most 8; ``segments.storyboard_frames``). Works with or without
    ``traj.subject``. The file appears whole or not at all; an unwritable folder raises
    ``InputError``."""
    if not isinstance(traj, Trajectory):
        raise InputError(f"render_storyboard: expected a Trajectory, got {type(traj).__name__}")
    if not (isinstance(n_views, (int, np.integer)) and 1 <= n_views <= MAX_VIEWS):
        raise InputError(f"render_storyboard: n_views must be an integer from 1 to {MAX_VIEWS}, got {n_views!r}")
    rows = segment_rows(traj)
    frames = storyboard_frames(rows, traj.n_frames, int(n_views), view_change(traj, rows))
    fig = _figure(traj, frames, dpi, rows)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="white")
    return write_text_atomic(path, buf.getvalue())


def sample_frames(n_frames: int, n_views: int) -> np.ndarray:
    """Up to ``n_views`` distinct frame indices (V,), evenly spaced from first to last."""
    return even_frames(n_frames, n_views)


def time_colors(traj: Trajectory, frames=None) -> np.ndarray:
    """RGBA (F, 4) of frames on the storyboard's time scale (all frames by default)."""
    from matplotlib import colormaps

    frames = np.arange(traj.n_frames) if frames is None else np.asarray(frames)
    u = frames / max(traj.n_frames - 1, 1)
    return colormaps[TIME_CMAP](TIME_RANGE[0] + (TIME_RANGE[1] - TIME_RANGE[0]) * u)


def segment_color(k: int) -> str:
    """The colour of segment row ``k`` (from 0)."""
    return SEGMENT_COLORS[k % len(SEGMENT_COLORS)]


def _figure(traj: Trajectory, frames: np.ndarray, dpi: int, rows: list):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIG_SIZE_IN, dpi=dpi)
    FigureCanvasAgg(fig)
    fw, fh = FIG_SIZE_IN
    top = _header(fig, traj)  # figure fraction where the header ends
    # Plan: a square on the left, with the time scale under it.
    plan_h = min(0.74, top - 0.04 - 0.125)
    plan = fig.add_axes((0.045, 0.125, plan_h * fh / fw, plan_h))
    _draw_plan(plan, traj, frames, rows)
    cax = fig.add_axes((0.045, 0.055, plan_h * fh / fw, 0.016))
    _time_bar(fig, cax, traj, rows)
    x0 = 0.045 + plan_h * fh / fw + 0.06
    _layout_views(fig, traj, frames, rows, left=x0, right=0.985, bottom=0.04, top=top - 0.03)
    return fig


def _header(fig, traj: Trajectory) -> float:
    """Title (the caption) and two lines of facts; returns the figure fraction below them."""
    title = shot_caption(resolved_shot(traj)) or (
        "Camera path (no subject)" if traj.subject is None else "Camera trajectory"
    )
    title_lines = _wrap(title, 118).count("\n") + 1
    y = 0.972
    fig.text(0.045, y, _wrap(title, 118), fontsize=14, weight="bold", color=COLORS["text"],
             va="top", linespacing=1.25)
    y -= 0.034 * title_lines + 0.012
    asked = shot_line(traj.shot)
    if traj.shot is not None:
        asked = f"asked: {asked}" if asked else "asked: nothing (every field at its default)"
    # a v2 shot's line can be long: at most two lines of the monospaced font's width
    lines = [w for s in (asked, facts_line(traj)) if s for w in _wrap(s, 190).split("\n")]
    fig.text(0.045, y, "\n".join(lines), fontsize=9.5, color=COLORS["muted"], va="top",
             family="DejaVu Sans Mono", linespacing=1.5)
    return y - 0.027 * len(lines) - 0.01


def _wrap(text: str, width: int, max_lines: int = 2) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width, max_lines=max_lines, placeholder=" …"))


def _time_bar(fig, cax, traj: Trajectory, rows: list) -> None:
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import ListedColormap, Normalize

    cmap = ListedColormap(time_colors(traj, np.linspace(0, traj.n_frames - 1, 256)))
    bar = fig.colorbar(ScalarMappable(Normalize(0.0, max(traj.duration, 1e-9)), cmap),
                       cax=cax, orientation="horizontal")
    bar.set_label("time (s) — camera path, view pyramids and view borders", fontsize=8.5,
                  color=COLORS["muted"])
    bar.ax.tick_params(labelsize=8, colors=COLORS["muted"])
    bar.outline.set_visible(False)
    if len(rows) > 1:  # boundaries (cuts in red) and each segment's number on the bar
        bar.set_label("time (s) — camera path, view pyramids and view borders; "
                      "segments numbered, | boundary, red | cut", fontsize=8.5, color=COLORS["muted"])
        from matplotlib import patheffects

        halo = [patheffects.withStroke(linewidth=2, foreground=COLORS["text"])]
        for k, r in enumerate(rows):
            if k:
                cax.axvline(r["start_s"], color=COLORS["cut"] if r["cut"] else "white",
                            lw=2.6 if r["cut"] else 1.6, zorder=5)
            if len(rows) <= 24:
                cax.text(0.5 * (r["start_s"] + r["end_s"]), 0.5, str(r["number"]), ha="center",
                         va="center", fontsize=7, color="white", weight="bold", zorder=6,
                         path_effects=halo)


# --- the plan ------------------------------------------------------------------------


def _draw_plan(ax, traj: Trajectory, frames: np.ndarray, rows: list) -> None:
    """Top-down: x to the right, -Z (north; the heading of an unturned camera) up."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon

    colors = time_colors(traj, frames)
    xz = traj.position[:, [0, 2]]
    pts = [xz]
    # View pyramids cut at the subject's depth, seen from above: the hull of apex + corners.
    for k, i in enumerate(frames):
        fr = G.frustum_points(traj.position[i], traj.rotation[i], traj.focal_length_mm[i],
                              traj.sensor_mm, G.view_depth(traj, i))[:, [0, 2]]
        hull = _hull(fr)
        pts.append(hull)
        ax.add_patch(Polygon(hull, closed=True, facecolor=colors[k], alpha=0.10, lw=0, zorder=2))
        ax.add_patch(Polygon(hull, closed=True, fill=False, edgecolor=colors[k], lw=1.0,
                             alpha=0.9, zorder=3))
    if traj.subject is not None:
        pts.append(_draw_subject_plan(ax, traj, frames, colors))
    segs = np.stack([xz[:-1], xz[1:]], 1)
    travel = np.ones(len(segs), bool)  # a cut's jump (frame first-1 to first) is no travel
    travel[[r["first"] - 1 for r in rows if r["cut"] and r["first"] > 0]] = False
    if len(segs):
        lc = LineCollection(segs[travel], colors=time_colors(traj, np.arange(len(segs))[travel] + 0.5),
                            linewidths=3.0, zorder=5, capstyle="round")
        ax.add_collection(lc)
    if len(rows) > 1:
        _plan_boundaries(ax, xz, rows)
        # the path as points the legend's "best" placement steers clear of (it ignores
        # the LineCollection above)
        ax.plot(xz[:, 0], xz[:, 1], lw=0, marker="none")
    ax.scatter(xz[frames, 0], xz[frames, 1], s=42, c=colors, edgecolors="white",
               linewidths=1.2, zorder=6)
    # one label for sampled frames the camera takes at one place (a hold): "45 · 74"
    reach = max(float(np.ptp(np.concatenate(pts, 0), axis=0).max()), 1e-9)
    spots: list[tuple[np.ndarray, list[int]]] = []
    for i in frames:
        for spot, names in spots:
            if np.linalg.norm(xz[i] - spot) < 0.01 * reach:
                names.append(int(i))
                break
        else:
            spots.append((xz[i], [int(i)]))
    for spot, names in spots:
        ax.annotate(" · ".join(map(str, names)), spot, xytext=(6, 6), textcoords="offset points",
                    fontsize=8.5, color=COLORS["text"], zorder=7, weight="bold")
    ax.annotate("start", xz[0], xytext=(-8, -14), textcoords="offset points", fontsize=8,
                color=COLORS["muted"], ha="right")
    step, half = _plan_frame(ax, np.concatenate(pts, 0))
    legend = _plan_legend(ax, traj, rows)
    _scale_bar(ax, step, half, legend)


def _plan_boundaries(ax, xz: np.ndarray, rows: list) -> None:
    """Each segment boundary on the camera path: a diamond with the number of the segment
    it starts; a cut, a dashed red jump from the old setup to a red cross at the new one."""
    from matplotlib import patheffects

    halo = [patheffects.withStroke(linewidth=2.5, foreground="white")]
    for k, r in enumerate(rows):
        if k == 0:
            continue
        p = xz[r["first"]]
        if r["cut"]:
            q = xz[r["first"] - 1]
            ax.plot([q[0], p[0]], [q[1], p[1]], color=COLORS["cut"], lw=1.4, ls=(0, (3, 2.5)),
                    zorder=6)
            ax.scatter([q[0]], [q[1]], s=30, marker="s", facecolors="white",
                       edgecolors=COLORS["cut"], linewidths=1.4, zorder=7)
            ax.scatter([p[0]], [p[1]], s=70, marker="X", c=COLORS["cut"], edgecolors="white",
                       linewidths=0.8, zorder=7)
            text, color = f"cut → {r['number']}", COLORS["cut"]
        else:
            ax.scatter([p[0]], [p[1]], s=58, marker="D", c=segment_color(k), edgecolors="white",
                       linewidths=1.2, zorder=7)
            text, color = f"→ {r['number']}", segment_color(k)
        ax.annotate(text, p, xytext=(-7, 7), textcoords="offset points", ha="right",
                    fontsize=8.5, color=color, weight="bold", zorder=8, path_effects=halo)


def _draw_subject_plan(ax, traj, frames, colors) -> np.ndarray:
    from matplotlib.patches import FancyArrowPatch, Polygon

    s = traj.subject
    ax.plot(s.center[:, 0], s.center[:, 2], color=COLORS["trail"], lw=1.2, ls=(0, (4, 3)),
            zorder=3)
    corners = box_corners(s.center[frames], s.size[frames], s.yaw[frames])  # (V, 8, 3)
    foot = corners[:, [0, 1, 5, 4]][..., [0, 2]]  # bottom face, (V, 4, 2)
    for k in range(len(frames)):
        last = k == len(frames) - 1
        ax.add_patch(Polygon(foot[k], closed=True, facecolor=COLORS["vbox"],
                             alpha=0.28 if last else 0.10, lw=0, zorder=4))
        ax.add_patch(Polygon(foot[k], closed=True, fill=False, edgecolor=colors[k], lw=1.3,
                             zorder=4))
        front = foot[k][[1, 2]]  # the +Z (front) edge
        ax.plot(front[:, 0], front[:, 1], color=COLORS["vbox"], lw=2.6, zorder=4,
                solid_capstyle="butt")
    for i in frames[[0, -1]] if len(frames) > 1 else frames:
        c, y = s.center[i], s.yaw[i]
        reach = 0.5 * float(max(s.size[i][0], s.size[i][2])) + 0.35 * float(np.max(s.size[i]))
        tip = c[[0, 2]] + reach * np.array([math.sin(y), math.cos(y)])
        ax.add_patch(FancyArrowPatch(c[[0, 2]], tip, arrowstyle="-|>", mutation_scale=11,
                                     color=COLORS["vbox"], lw=1.2, zorder=5))
    ac, asz, ay = G.attention_box(s, int(frames[-1]))
    abox = box_corners(ac, asz, ay)[[0, 1, 5, 4]][:, [0, 2]]
    ax.add_patch(Polygon(abox, closed=True, fill=False, edgecolor=COLORS["abox"], lw=1.2,
                         ls="--", zorder=5))
    return foot.reshape(-1, 2)


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (H, 2) of 2-D points, in order (degenerate sets come back as given)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        return points[ConvexHull(points).vertices]
    except (QhullError, ValueError):
        return points


def _plan_frame(ax, pts: np.ndarray) -> tuple[float, float]:
    """Limits, grid and labels of the plan; returns (grid step, half the extent) in metres."""
    from matplotlib.ticker import FuncFormatter, MultipleLocator
    lo, hi = pts.min(0), pts.max(0)
    mid, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2 * 1.12, 1e-3)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] + half, mid[1] - half)  # z grows downwards: -Z (north) is up
    ax.set_aspect("equal")
    step = G.nice_step(2 * half, 8)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MultipleLocator(step))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.grid(True, color=COLORS["plan_grid"], lw=0.8, zorder=0)
    ax.set_axisbelow(True)
    ax.set_facecolor(COLORS["plan_bg"])
    ax.tick_params(labelsize=8, colors=COLORS["muted"], length=0)
    for side in ax.spines.values():
        side.set_color("#c9ced4")
    ax.set_xlabel("x (m)", fontsize=9, color=COLORS["muted"])
    ax.set_ylabel("z (m)", fontsize=9, color=COLORS["muted"])
    ax.set_title("Plan (top view, grid in metres)", loc="left", fontsize=11,
                 color=COLORS["text"], weight="bold")
    ax.text(1.0, 1.012, "↑ north = −z", transform=ax.transAxes, ha="right", va="bottom",
            fontsize=9, color=COLORS["text"])
    return step, half


def _scale_bar(ax, step: float, half: float, legend) -> None:
    """A scale bar in the lower right corner, or the lower left where the legend sits."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    corner = "lower right"
    if legend is not None:
        box = legend.get_window_extent(ax.figure.canvas.get_renderer())
        frame = ax.get_window_extent()
        if box.x1 > frame.x0 + 0.6 * frame.width and box.y0 < frame.y0 + 0.2 * frame.height:
            corner = "lower left"
    ax.add_artist(AnchoredSizeBar(ax.transData, step, format_length(step), corner, pad=0.6,
                                  color=COLORS["text"], frameon=False, size_vertical=half * 0.008,
                                  fontproperties={"size": 8.5}))


def _plan_legend(ax, traj: Trajectory, rows: list):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    mid = time_colors(traj, [traj.n_frames // 2])[0]
    handles = [Line2D([], [], color=mid, lw=3, label="camera path"),
               Patch(facecolor=mid, alpha=0.25, edgecolor=mid, label="view at sampled frames")]
    if len(rows) > 1:
        handles.append(Line2D([], [], color="none", marker="D", markerfacecolor=segment_color(1),
                              markeredgecolor="white", ms=7,
                              label=f"segment boundary (→ k: segment k starts; {len(rows)} segments)"))
    if any(r["cut"] for r in rows[1:]):
        handles.append(Line2D([], [], color=COLORS["cut"], lw=1.4, ls=(0, (3, 2.5)), marker="X",
                              ms=7, label="cut: the camera jumps to a new setup"))
    if traj.subject is not None:
        handles += [
            Patch(facecolor=COLORS["vbox"], alpha=0.3, edgecolor=COLORS["vbox"],
                  label=f"subject box ({traj.subject.class_name}), thick edge = front"),
            Line2D([], [], color=COLORS["abox"], lw=1.2, ls="--", label="attention box"),
            Line2D([], [], color=COLORS["trail"], lw=1.2, ls=(0, (4, 3)), label="subject path"),
        ]
    # a sequence's path can reach any corner: let the legend find the emptiest one
    return ax.legend(handles=handles, loc="upper left" if len(rows) < 2 else "best", fontsize=8,
                     frameon=True, framealpha=0.9, edgecolor="#d5d9de")


# --- the camera views ----------------------------------------------------------------


def _layout_views(fig, traj, frames, segs, *, left, right, bottom, top) -> None:
    fw, fh = FIG_SIZE_IN
    aspect = traj.sensor_mm[1] / traj.sensor_mm[0]  # frame height / width
    n = len(frames)
    cols = 1 if n == 1 else 2
    rows = math.ceil(n / cols)
    gap_w, gap_h = 0.18, 0.42  # inches; the vertical gap holds each view's title
    avail_w, avail_h = (right - left) * fw, (top - bottom) * fh
    w = min((avail_w - gap_w * (cols - 1)) / cols, (avail_h - gap_h * rows) / rows / aspect)
    h = w * aspect
    total_h = rows * h + gap_h * rows
    x0 = left * fw + (avail_w - (cols * w + gap_w * (cols - 1))) / 2
    y_top = top * fh - (avail_h - total_h) / 2
    colors = time_colors(traj, frames)
    seg = segment_of_frame(segs, frames)
    for k, i in enumerate(frames):
        r, c = divmod(k, cols)
        x = x0 + c * (w + gap_w)
        y = y_top - (r + 1) * (h + gap_h) + 0.06
        ax = fig.add_axes((x / fw, y / fh, w / fw, h / fh))
        _draw_view(ax, traj, int(i), colors[k])
        if len(segs) > 1:
            _view_segment_label(ax, segs, int(seg[k]), int(i), w)
    if n % cols:  # a spare slot: the key to the views
        r, c = divmod(n, cols)
        x, y = x0 + c * (w + gap_w), y_top - (r + 1) * (h + gap_h) + 0.06
        _draw_view_key(fig.add_axes((x / fw, y / fh, w / fw, h / fh)), traj)


def _view_segment_label(ax, rows: list, k: int, frame: int, width_in: float) -> None:
    """The view's segment, in its top-left corner: ``2/3  panLeft (slow)`` on the segment's
    colour; ``cut → 3/3 …`` on the first frame of a cut, in red."""
    from matplotlib.colors import to_rgba

    row = rows[k]
    cut = row["cut"] and frame == row["first"]
    text = f"{'cut → ' if cut else ''}{row['number']}/{len(rows)}  {row['label']}"
    room = max(12, int(width_in * 72 / (8.0 * 0.62)) - 4)  # characters across the view
    if len(text) > room:
        text = text[:room - 1] + "…"
    color = COLORS["cut"] if cut else segment_color(k)
    ax.text(0.015, 0.975, text, transform=ax.transAxes, ha="left", va="top", fontsize=8.0,
            color=COLORS["text"], weight="bold", zorder=10,
            bbox=dict(boxstyle="round,pad=0.3", facecolor=to_rgba("white", 0.88),
                      edgecolor=color, lw=1.6))


def _draw_view_key(ax, traj: Trajectory) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax.set_axis_off()
    handles = []
    if traj.subject is not None:
        handles += [
            Patch(facecolor=COLORS["vbox"], alpha=0.35, edgecolor=COLORS["vbox"],
                  label="subject box (thick outline: its front face)"),
            Line2D([], [], color=COLORS["abox"], lw=1.3, ls=(0, (4, 2)), marker="+", ms=8,
                   label="attention box and its centre"),
        ]
    handles += [
        Line2D([], [], color=COLORS["guides"], lw=0.8, alpha=0.7, ls=(0, (5, 4)),
               label="rule of thirds"),
        Line2D([], [], color=COLORS["guides"], lw=0.8, alpha=0.7, ls=(0, (1, 2)),
               label=f"action-safe area ({SAFE_AREA:.0%})"),
        Patch(facecolor=COLORS["ground"],
              label=f"ground (grid every {format_length(G.ground_step(traj))}) and sky"),
    ]
    ax.legend(handles=handles, loc="center left", fontsize=8.5, frameon=False,
              title="In the camera views", title_fontproperties={"size": 9.5, "weight": "bold"},
              alignment="left")


def _draw_view(ax, traj: Trajectory, i: int, color) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_rgba
    from matplotlib.patches import Polygon, Rectangle

    pos, rot, f, sensor = traj.position[i], traj.rotation[i], traj.focal_length_mm[i], traj.sensor_mm
    scale = G.scene_scale(traj)
    near = 1e-3 * min(scale, G.view_depth(traj, i))
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_facecolor(COLORS["sky"])
    # Ground to the horizon: a huge quad round the camera, clipped to the near plane.
    big = 1e4 * max(scale, float(np.linalg.norm(pos)))
    quad = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], float) * big
    ground = G.clip_polygon(quad + [pos[0], 0, pos[2]], pos, rot, f, sensor, near)
    if len(ground) >= 3:
        ax.add_patch(Polygon(ground, closed=True,
                             facecolor=COLORS["ground"], lw=0, zorder=1))
    step = G.ground_step(traj)
    center = traj.subject.center[i][[0, 2]] if traj.subject is not None else pos[[0, 2]]
    reach = max(14 * step, 2.0 * float(np.linalg.norm(pos[[0, 2]] - center)))
    pieces, alpha = G.fade_grid(G.ground_grid(center, reach, step), pos[[0, 2]], reach)
    pieces, alpha = pieces[alpha > 0.02], alpha[alpha > 0.02]
    _, d = project(pieces.reshape(-1, 3), pos, rot, f, sensor)
    keep = np.any(d.reshape(-1, 2) >= near, axis=1)  # clip_segments drops the same ones
    lines = G.clip_segments(pieces, pos, rot, f, sensor, near)
    rgba = np.tile(to_rgba(COLORS["ground_grid"]), (len(lines), 1))
    rgba[:, 3] = alpha[keep]
    ax.add_collection(LineCollection(lines, colors=rgba, linewidths=0.8, zorder=2))
    if traj.subject is not None:
        _draw_subject_view(ax, traj, i, near)
    elif abs(pos[1]) < 1e-3 * scale:
        ax.text(0, -0.78, "camera at ground level (y = 0)", ha="center", va="center",
                fontsize=8.5, color=COLORS["muted"], zorder=9)
    for v in (-1 / 3, 1 / 3):  # rule of thirds
        ax.axvline(v, color=COLORS["guides"], lw=0.8, alpha=0.55, ls=(0, (5, 4)), zorder=8)
        ax.axhline(v, color=COLORS["guides"], lw=0.8, alpha=0.55, ls=(0, (5, 4)), zorder=8)
    ax.add_patch(Rectangle((-SAFE_AREA, -SAFE_AREA), 2 * SAFE_AREA, 2 * SAFE_AREA, fill=False,
                           edgecolor=COLORS["guides"], lw=0.8, alpha=0.6, ls=(0, (1, 2)),
                           zorder=8))
    for side in ax.spines.values():
        side.set_color(color)
        side.set_linewidth(3.0)
    ax.set_title(f"frame {i}  ·  {traj.times[i]:.2f} s  ·  {f:.0f} mm", loc="left",
                 fontsize=9, color=COLORS["text"], pad=4)


def _draw_subject_view(ax, traj: Trajectory, i: int, near: float) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon

    pos, rot, f, sensor = traj.position[i], traj.rotation[i], traj.focal_length_mm[i], traj.sensor_mm
    s = traj.subject
    corners = box_corners(s.center[i], s.size[i], s.yaw[i])  # (8, 3)
    ndc, depth = project(corners, pos, rot, f, sensor)
    if np.all(depth > near):
        ax.add_patch(Polygon(_hull(ndc), closed=True,
                             facecolor=COLORS["vbox"], alpha=0.22, lw=0, zorder=4))
    edges = G.clip_segments(corners[G.BOX_EDGES], pos, rot, f, sensor, near)
    ax.add_collection(LineCollection(edges, colors=COLORS["vbox"],
                                     linewidths=1.4, zorder=5))
    face = corners[G.FRONT_FACE]
    front = G.clip_segments(np.stack([face, np.roll(face, -1, 0)], 1), pos, rot, f, sensor, near)
    ax.add_collection(LineCollection(front, colors=COLORS["vbox"],
                                     linewidths=2.8, zorder=5))
    ac, asz, ay = G.attention_box(s, i)
    aedges = G.clip_segments(G.box_segments(ac, asz, ay), pos, rot, f, sensor, near)
    ax.add_collection(LineCollection(aedges, colors=COLORS["abox"],
                                     linewidths=1.3, linestyles=(0, (4, 2)), zorder=6))
    c_ndc, c_depth = project(ac[None], pos, rot, f, sensor)
    if c_depth[0] > near and np.all(np.abs(c_ndc[0]) < 1.2):
        ax.plot(*c_ndc[0], marker="+", ms=9, mew=1.6, color=COLORS["abox"], zorder=7)
    pts = edges.reshape(-1, 2)
    overlaps = len(pts) and np.all(pts.min(0) <= 1.0) and np.all(pts.max(0) >= -1.0)
    if not overlaps:
        ax.text(0, 0, "subject out of frame", ha="center", va="center", fontsize=9,
                color=COLORS["muted"], zorder=9,
                bbox=dict(boxstyle="round", facecolor="white", alpha=0.8, lw=0))
