"""Words about a trajectory for people: the shot's caption, its SCD in one line, and a line
of facts (frames, fps, lens, subject). Shared by the storyboard and the HTML viewer."""

from __future__ import annotations

from typing import Any

from lenscraft.errors import InputError


def shot_caption(shot: dict[str, Any] | None) -> str | None:
    """The English caption (language/captions.py, style 0) of an SCD dict, or None when
    there is no shot or it does not parse (an imported path may carry foreign keys)."""
    if not shot:
        return None
    from lenscraft.language.captions import caption
    from lenscraft.language.schema import parse_shot

    try:
        return caption(parse_shot(shot))
    except InputError:
        return None


def resolved_shot(traj) -> dict[str, Any] | None:
    """The shot as the compiler resolved it (every default filled in), from the
    ``instruction`` a simulator trajectory carries; else the shot that was asked for."""
    ins = traj.extra.get("instruction") if isinstance(traj.extra, dict) else None
    if not isinstance(ins, dict) or "initial" not in ins:
        return traj.shot
    shot = {"initial": ins.get("initial"),
            "movement": {"type": ins.get("movement_type"), "speed": ins.get("speed")},
            "final": ins.get("final")}
    return {k: {f: v for f, v in part.items() if v is not None}
            for k, part in shot.items() if isinstance(part, dict)}


def shot_line(shot: dict[str, Any] | None) -> str | None:
    """The SCD as one compact line: ``initial: closeUp, eye, front | dollyIn
    (smoothStartStop) | final: extremeCloseUp``; None without a shot."""
    if not isinstance(shot, dict) or not shot:
        return None
    parts = []
    for section in ("initial", "movement", "final"):
        part = shot.get(section)
        if isinstance(part, dict) and part:
            values = ", ".join(str(v) for v in part.values() if v is not None)
            parts.append(values if section == "movement" else f"{section}: {values}")
    return " | ".join(parts) or None


def facts_line(traj) -> str:
    """Frames, fps, duration, lens and subject of a Trajectory in one line."""
    f = traj.focal_length_mm
    lo, hi = f"{f.min():.0f}", f"{f.max():.0f}"
    lens = f"{lo} mm" if lo == hi else f"{lo}-{hi} mm"
    bits = [
        f"{traj.n_frames} frame{'s' if traj.n_frames != 1 else ''} @ {traj.fps:g} fps "
        f"({traj.duration:.2f} s)",
        f"lens {lens} on {traj.sensor_mm[0]:g} x {traj.sensor_mm[1]:g} mm",
        f"engine {traj.engine}",
    ]
    if traj.subject is not None:
        w, h, d = traj.subject.size[0]
        bits.append(f"subject {traj.subject.class_name} {format_length(w)} x {format_length(h)} x "
                    f"{format_length(d)}")
    else:
        bits.append("no subject (camera path only)")
    return " · ".join(bits)


def format_length(x: float) -> str:
    """A length with a unit that suits it: 4 mm, 35 cm, 1.75 m, 30 m."""
    if x < 0.01:
        return f"{x * 1000:.3g} mm"
    if x < 1.0:
        return f"{x * 100:.3g} cm"
    return f"{x:.3g} m"
