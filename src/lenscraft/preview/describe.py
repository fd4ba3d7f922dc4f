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
    """The shot as the compiler resolved it (every default filled in): the trajectory's
    ``shot_resolved`` (DESIGN.md §6) when it has segments (a v2 shot), else the
    ``instruction`` a v1 simulator trajectory carries (fuller than its ``shot_resolved``),
    else whichever of ``shot_resolved`` and the asked-for shot it has."""
    extra = traj.extra if isinstance(traj.extra, dict) else {}
    resolved = extra.get("shot_resolved")
    if isinstance(resolved, dict) and resolved.get("segments"):
        return resolved
    ins = extra.get("instruction")
    if not isinstance(ins, dict) or "initial" not in ins:
        return resolved if isinstance(resolved, dict) else traj.shot
    shot = {"initial": ins.get("initial"),
            "movement": {"type": ins.get("movement_type"), "speed": ins.get("speed")},
            "final": ins.get("final")}
    return {k: {f: v for f, v in part.items() if v is not None}
            for k, part in shot.items() if isinstance(part, dict)}


def shot_line(shot: dict[str, Any] | None) -> str | None:
    """The SCD as one compact line: ``initial: closeUp, eye, front | dollyIn
    (smoothStartStop) | final: extremeCloseUp``; a v2 shot's segments one after another,
    ``initial: longShot | truckRight + dollyIn (slow, small), 3 s ; static ; cut →
    craneUp (30°)``; None without a shot."""
    if not isinstance(shot, dict) or not shot:
        return None
    parts = []
    for section in ("initial", "movement", "final"):
        part = shot.get(section)
        if isinstance(part, dict) and part:
            if section == "movement" and isinstance(part.get("type"), (list, tuple)):
                part = {**part, "type": " + ".join(map(str, part["type"]))}
            values = ", ".join(_value(v) for v in part.values() if v is not None)
            parts.append(values if section == "movement" else f"{section}: {values}")
    segments = shot.get("segments")
    if isinstance(segments, list) and segments:
        parts.append(" ; ".join(_segment_phrase(seg) for seg in segments))
    for key in ("style", "duration_s"):
        if shot.get(key) is not None:
            parts.append(f"{key}: {shot[key]:g} s" if key == "duration_s" else f"{key}: {shot[key]}")
    return " | ".join(parts) or None


def _segment_phrase(seg: Any) -> str:
    from lenscraft.preview.segments import movement_label

    if not isinstance(seg, dict):
        return "?"
    bits = [movement_label(seg.get("movement")) or "movement left to the compiler"]
    if isinstance(seg.get("duration_s"), (int, float)):
        bits.append(f"{seg['duration_s']:g} s")
    for part in ("initial", "final"):
        if isinstance(seg.get(part), dict) and seg[part]:
            bits.append(f"{part}: " + ", ".join(_value(v) for v in seg[part].values() if v is not None))
    return ("cut → " if seg.get("cut") else "") + ", ".join(bits)


def _value(v: Any) -> str:
    from lenscraft.preview.segments import amount_text

    return amount_text(v) or str(v) if isinstance(v, dict) else str(v)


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
