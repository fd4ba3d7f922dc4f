"""Round trip: sample shot descriptions across the whole vocabulary, compile and simulate
them around static and moving subjects, inspect the trajectories, and compare what the
inspector reads with what was asked (``CompiledBatch.resolved_codes``: every field filled,
unspecified ones as the compiler chose them).

    python -m lenscraft.inspect.roundtrip [--shots 2000] [--seed 0] [--markdown]

prints the read-back rate of every field and lists every miss grouped by cause. The
inspector sees only the camera arrays and the subject boxes (``SubjectBatch``), as it would
a trajectory file.

Two rates are given for each setup field. ``blind``: the inspector's reading with no help.
``rate``: where several shot sizes fit the frame equally well (``shot_size_match``: their
ROIs look the same from the camera, e.g. a book whose ABox is its VBox, a table's top as
wide as the table, a tall subject seen from straight above), the asked size is read if it
is among them, and angle, view and framing are measured about its ROI. That never accepts
a size that fits worse than another.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter, defaultdict
from dataclasses import dataclass, field

import numpy as np

from lenscraft.inspect import inspect_batch
from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V

SETUP = tuple(V.SETUP_FIELDS)
#: fields compared: (section, field) -> frame index read (0 = initial, -1 = final)
COMPARED = [("initial", f) for f in SETUP] + [("movement", "type"), ("movement", "speed")] + [
    ("final", f) for f in SETUP]
#: fraction of fields left unspecified (-1) when sampling codes
UNSPECIFIED = 0.25


def sample_codes(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """(n,) codes for the 10 high-level fields, uniform over each vocabulary, with
    ``UNSPECIFIED`` of them -1."""
    codes = {}
    for section, f in V.HIGH_LEVEL_FIELDS:
        k = len(V.field_values(section, f))
        c = rng.integers(0, k, n)
        codes[V.field_key(section, f)] = np.where(rng.random(n) < UNSPECIFIED, -1, c)
    return codes


@dataclass
class RoundTrip:
    """Everything one round trip produced (B valid shots)."""

    asked: dict[str, np.ndarray]  # resolved codes (B,) per dotted field
    moving: np.ndarray  # (B,) bool
    subjects: object  # SubjectBatch
    camera: object  # CameraBatch
    reading: dict[str, np.ndarray]  # inspect_batch output, ties resolved toward the asked size
    blind: dict[str, np.ndarray]  # inspect_batch output with no preference
    rejected: dict[str, int] = field(default_factory=dict)  # compiler reject reasons
    instruction: object = None  # InstructionBatch (low-level: easing, scale, ...)

    def measured(self, key: str, blind: bool = False) -> np.ndarray:
        """Measured code (B,) of a dotted field."""
        r = self.blind if blind else self.reading
        section, f = key.split(".")
        if section == "movement":
            return r["movement_type" if f == "type" else "movement_speed"]
        return r[f][:, 0 if section == "initial" else -1]

    def scored(self, key: str, blind: bool = False) -> np.ndarray:
        """(B,) bool: the shots a field is scored on. The speed class is the profile of a
        movement, so it is scored on moving shots whose movement type was read back."""
        if key != "movement.speed":
            return np.ones(len(self.moving), bool)
        mt = self.asked["movement.type"]
        # a hold has no speed; a follow or track rides with its subject at the subject's
        # own speed, so the asked profile is not the camera's to keep
        own = ~np.isin(mt, [V.MOVEMENT_TYPES.index(m) for m in ("static", "follow", "track")])
        return own & (self.measured("movement.type", blind) == mt)

    def rates(self, blind: bool = False) -> dict[str, float]:
        out = {}
        for key in (V.field_key(s, f) for s, f in COMPARED):
            keep = self.scored(key, blind)
            out[key] = float(np.mean((self.measured(key, blind) == self.asked[key])[keep]))
        return out

    def speed_rate_unlimited(self) -> float:
        """Speed class read back on the scored shots without an acceleration limit (the
        limit blends the easing towards linear, so it changes the profile itself)."""
        keep = self.scored("movement.speed") & ~np.isfinite(self.instruction.max_acceleration)
        return float(np.mean((self.measured("movement.speed") == self.asked["movement.speed"])[keep]))


def run(shots: int = 2000, seed: int = 0, frames: int = 30, fps: float = 30.0) -> RoundTrip:
    """Sample, compile (keeping valid rows), simulate and inspect ``shots`` shots: half
    with a static subject of any class, half with a moving subject of a dynamic class."""
    from lenscraft.simulate import REJECT_REASONS, compile_codes, simulate
    from lenscraft.subject import SUBJECT_CLASSES, sample_subjects

    rng = np.random.default_rng(seed)
    names = list(SUBJECT_CLASSES)
    dynamic = np.array([i for i, n in enumerate(names) if SUBJECT_CLASSES[n].dynamic])
    kept: list[dict] = []
    kept_moving = []
    rejected: Counter = Counter()
    total = 0
    while total < shots:
        n = 3 * (shots - total) + 16
        codes = sample_codes(n, rng)
        moving = rng.random(n) < 0.5
        compiled = compile_codes(codes, moving, rng)
        rejected.update(REJECT_REASONS[r] for r in compiled.reason[~compiled.valid])
        idx = np.flatnonzero(compiled.valid)[: shots - total]
        kept.append({"compiled": compiled, "idx": idx})
        kept_moving.append(moving[idx])
        total += len(idx)
    asked = {k: np.concatenate([c["compiled"].resolved_codes[k][c["idx"]] for c in kept])
             for k in kept[0]["compiled"].resolved_codes}
    instruction = _concat_instructions([c["compiled"].instruction.subset(c["idx"]) for c in kept])
    moving = np.concatenate(kept_moving)
    class_index = np.where(moving, rng.choice(dynamic, shots), rng.integers(0, len(names), shots))
    motion_index = np.where(moving, rng.integers(1, len(V.SUBJECT_MOTIONS), shots), 0)
    subjects = sample_subjects(class_index, motion_index, frames, fps, rng)
    camera = simulate(instruction, subjects, frames, fps, rng)
    asked["movement.speed"] = np.asarray(camera.speed_filmed)  # see run_uniform
    reading, blind = _read_back(camera, subjects, asked, fps)
    return RoundTrip(asked, moving, subjects, camera, reading, blind, dict(rejected), instruction)


def _read_back(camera, subjects, asked: dict, fps: float):
    """The inspector's readings of the simulated shots: told the asked first and last shot
    sizes (where two sizes fit the frame equally), and blind."""
    shots, frames = camera.position.shape[:2]
    prefer = np.full((shots, frames), -1)
    prefer[:, 0] = asked["initial.shot_size"]
    prefer[:, -1] = asked["final.shot_size"]
    args = (camera.position, camera.rotation, camera.focal_length_mm, camera.sensor_mm, fps, subjects)
    return inspect_batch(*args, prefer_shot_size=prefer), inspect_batch(*args)


def run_uniform(shots: int = 2000, seed: int = 0, frames: int = 30, fps: float = 30.0) -> RoundTrip:
    """Like :func:`run`, but the shots are drawn by the dataset's sampler
    (``lenscraft.dataset.sampling.sample_shots``): movement types uniform over all 23,
    50/50 static / moving subjects, follow and track always with a moving subject. This is
    the sample the dataset's round trip is held to; it has far fewer ``static`` shots."""
    from lenscraft.dataset.sampling import sample_shots
    from lenscraft.simulate import simulate
    from lenscraft.subject import sample_subjects

    rng = np.random.default_rng(seed)
    draw = sample_shots(shots, rng)
    asked = {k: np.asarray(v) for k, v in draw.compiled.resolved_codes.items()}
    instruction = draw.compiled.instruction
    subjects = sample_subjects(draw.class_index, draw.motion_index, frames, fps, rng)
    camera = simulate(instruction, subjects, frames, fps, rng)
    # the speed class held to is the one filmed: an acceleration limit that the asked
    # profile cannot meet flattens it (simulator.CameraBatch.speed_filmed)
    asked["movement.speed"] = np.asarray(camera.speed_filmed)
    reading, blind = _read_back(camera, subjects, asked, fps)
    return RoundTrip(asked, np.asarray(draw.moving), subjects, camera, reading, blind,
                     dict(draw.rejections), instruction)


def per_movement(rt: RoundTrip) -> str:
    """Markdown table: movement type read back per asked type, static / moving subject."""
    got, want = rt.measured("movement.type"), rt.asked["movement.type"]
    lines = ["| movement | static subject | moving subject |", "|---|---|---|"]
    for i, name in enumerate(V.MOVEMENT_TYPES):
        cells = []
        for sel in (~rt.moving, rt.moving):
            m = (want == i) & sel
            cells.append(f"{100 * np.mean(got[m] == i):.0f}% ({int(m.sum())})" if m.any() else "—")
        lines.append(f"| {name} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def _concat_instructions(parts):
    if len(parts) == 1:
        return parts[0]
    from lenscraft.simulate import InstructionBatch

    items = [p.instruction(i) for p in parts for i in range(len(p))]
    return InstructionBatch.from_instructions(items)


# --- causes of misses ------------------------------------------------------------------


def _cause(rt: RoundTrip, key: str, i: int) -> str:
    """A short, measured reason why field ``key`` of shot ``i`` was not read as asked."""
    section, f = key.split(".")
    r = rt.reading
    frame = 0 if section == "initial" else -1
    want = rt.asked[key][i]
    if f == "shot_size":
        ratio = r["occupancy_ratio"][i, frame]
        got = r["shot_size"][i, frame]
        if not np.isfinite(ratio[want]):
            return "asked ROI not wholly in front of the camera"
        return (f"asked ROI occupancy x scale = {ratio[want]:.3f} (1 = on target); "
                f"{V.SHOT_SIZES[got] if got >= 0 else '-'} fits better ({ratio[got]:.3f})")
    if f == "camera_angle":
        e = r["elevation_deg"][i, frame]
        h = r["camera_height"][i, frame]
        hs = rt.subjects.size[i, 1]
        return (f"elevation {e:.1f} deg, camera height {h / hs:.3f} x subject height "
                f"(low needs < -{M.EYE_BAND_DEG:.0f} deg or < -2 deg within "
                f"{2 * 0.05:.2f} x height of the ground)")
    if f == "subject_view":
        az = r["azimuth_deg"][i, frame]
        target = np.degrees(M.VIEW_AZIMUTH[V.SUBJECT_VIEWS[want]])
        off = (az - target + 180) % 360 - 180
        el = r["elevation_deg"][i, frame]
        return f"azimuth {off:+.0f} deg off the asked view (elevation {el:.0f} deg)"
    if f == "subject_framing":
        x, y = r["framing_ndc"][i, frame]
        return f"ROI centre at NDC ({x:+.2f}, {y:+.2f})"
    if key == "movement.type":
        return f"[{movement_cause(rt, i)}] " + _channels(rt, i)
    if key == "movement.speed":
        return f"speed channel {r['speed_channel'][i]}"
    return ""


#: movement-miss causes, measured on the trajectory (see docs/inspector.md)
CAUSES = {
    "box": "camera brushed the subject's box (pushed off its path)",
    "spin": "camera spins about its view axis looking steeply down",
    "reversed": "the asked move's channel goes the other way",
    "weak": "the asked move's channel is under 0.1 rad (6 deg)",
    "compound": "the asked move is there, but a larger other move goes with it",
    "moved": "the asked static camera moves",
    "frame": "a follow/track read as a relative move, or the other way round",
    "other": "other",
}
#: movement family -> (the inspector's channel, sign of the first word of the pair)
ASKED_CHANNEL = {
    "pan": ("pan_effective", +1), "tilt": ("tilt_effective", +1), "dutch": ("roll", +1),
    "zoom": ("zoom", +1), "dollyIn": ("distance", -1), "dollyOut": ("distance", +1),
    "dollyInZoomOut": ("distance", -1), "dollyOutZoomIn": ("distance", +1),
    "arc": ("orbit_turned", -1), "crane": ("elevation", +1), "truck": ("lateral", -1),
    "pedestal": ("vertical", +1),
}
_FIRST = ("Left", "Up", "In")


def movement_cause(rt: RoundTrip, i: int) -> str:
    """The measured cause of a movement-type miss of shot ``i`` (a key of ``CAUSES``)."""
    r = rt.reading
    asked = V.MOVEMENT_TYPES[rt.asked["movement.type"][i]]
    if np.min(r["box_clearance"][i]) < 0.05 * rt.subjects.size[i].max():
        return "box"
    if abs(r["roll"][i]) > 0.5 and np.max(np.abs(r["pitch_deg"][i])) > 50.0:
        return "spin"
    family = next((k for k in sorted(ASKED_CHANNEL, key=len, reverse=True) if asked.startswith(k)), None)
    if family is None:
        return {"static": "moved", "follow": "frame", "track": "frame"}.get(asked, "other")
    channel, sign = ASKED_CHANNEL[family]
    if channel not in r:
        return "other"
    value = r[channel][i]
    if family in ("pan", "tilt", "dutch", "zoom", "arc", "crane", "truck", "pedestal"):
        sign = sign if asked.endswith(_FIRST) else -sign
    if value * sign < -0.05:
        return "reversed"
    if abs(value) < 0.1:
        return "weak"
    return "compound"


#: the movement channels a miss lists (movement.read_movement's outputs)
LISTED = ("camera_excursion", "subject_travel", "distance", "orbit", "orbit_turned", "elevation",
          "towards", "lateral", "vertical", "turn", "zoom", "pan_effective", "tilt_effective",
          "pan", "tilt", "roll")


def _channels(rt: RoundTrip, i: int) -> str:
    """The movement channels of shot ``i`` in one line."""
    from lenscraft.inspect.movement import Thresholds

    r = rt.reading
    still = r["camera_excursion"][i] < Thresholds().fixed_position
    keys = ("camera_excursion", "subject_travel", "zoom", "pan_effective", "tilt_effective",
            "pan", "tilt", "roll") if still else LISTED
    ch = {c: r[c][i] for c in keys if c in r}
    ch["clearance"] = np.min(r["box_clearance"][i]) / rt.subjects.size[i].max()
    where = "camera stands still" if still else (
        f"read in the {'world' if r['frame'][i] else 'subject'} frame")
    return f"{where}; " + ", ".join(f"{k} {v:+.2f}" for k, v in ch.items())


def misses(rt: RoundTrip) -> dict[str, dict[tuple[str, str], list[tuple[int, str]]]]:
    """field -> (asked, read) -> [(shot index, cause)]."""
    out: dict = {}
    for section, f in COMPARED:
        key = V.field_key(section, f)
        values = V.field_values(section, f)
        got = rt.measured(key)
        groups = defaultdict(list)
        for i in np.flatnonzero((got != rt.asked[key]) & rt.scored(key)):
            read = values[got[i]] if got[i] >= 0 else "(unreadable)"
            groups[(values[rt.asked[key][i]], read)].append((int(i), _cause(rt, key, i)))
        out[key] = dict(sorted(groups.items(), key=lambda kv: -len(kv[1])))
    return out


#: fields whose every miss the report lists (the ones the round trip is held to)
LIST_ALL = tuple(V.field_key("initial", f) for f in SETUP) + ("movement.type",)


def report(rt: RoundTrip, markdown: bool = False, examples: int = 3) -> str:
    """Rates per field and the misses grouped by (asked, read) with measured causes: every
    miss of ``LIST_ALL``, ``examples`` per group of the other fields."""
    from lenscraft.subject import CLASS_NAMES

    rates, blind = rt.rates(), rt.rates(blind=True)
    n = len(rt.moving)
    lines = [f"{n} shots ({int(rt.moving.sum())} with a moving subject); rejected by the "
             f"compiler while sampling: {rt.rejected or 'none'}", ""]
    lines += ["| field | read back | blind | scored | misses |", "|---|---|---|---|---|"]
    for key, rate in rates.items():
        scored = int(rt.scored(key).sum())
        lines.append(f"| {key} | {100 * rate:.2f}% | {100 * blind[key]:.2f}% | {scored} | "
                     f"{int(round((1 - rate) * scored))} |")
    setup4 = [V.field_key("initial", f) for f in SETUP]
    lines += ["", f"initial setup, all four fields pooled: "
                  f"{100 * np.mean([rates[k] for k in setup4]):.2f}%; movement speed on shots "
                  f"without an acceleration limit: {100 * rt.speed_rate_unlimited():.2f}%"]
    mt_miss = np.flatnonzero(rt.measured("movement.type") != rt.asked["movement.type"])
    causes = Counter(movement_cause(rt, i) for i in mt_miss)
    lines += ["", "movement-type misses by measured cause: " + ", ".join(
        f"{CAUSES[c]}: {causes[c]}" for c in CAUSES if causes[c])]
    for key, groups in misses(rt).items():
        if not groups:
            continue
        lines += ["", f"### {key}: {sum(len(v) for v in groups.values())} misses", ""]
        for (want, got), items in groups.items():
            lines.append(f"- asked {want}, read {got}: {len(items)}")
            for i, cause in (items if key in LIST_ALL else items[:examples]):
                cls = CLASS_NAMES[rt.subjects.class_index[i]]
                motion = V.SUBJECT_MOTIONS[rt.subjects.motion_index[i]]
                mt = V.MOVEMENT_TYPES[rt.asked["movement.type"][i]]
                setup = "/".join(V.field_values("initial", f)[rt.asked[f"initial.{f}"][i]]
                                 for f in SETUP)
                lines.append(f"  - #{i} {cls} {motion}, {mt}, initial {setup}: {cause}")
    text = "\n".join(lines)
    return text if markdown else text.replace("### ", "")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--shots", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--examples", type=int, default=3, help="examples listed per miss group")
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--uniform", action="store_true",
                        help="draw shots with the dataset's sampler (movement types uniform)")
    args = parser.parse_args(argv)
    rt = (run_uniform if args.uniform else run)(args.shots, args.seed, args.frames)
    sys.stdout.write(report(rt, args.markdown, args.examples) + "\n")
    if args.uniform:
        sys.stdout.write("\n" + per_movement(rt) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
