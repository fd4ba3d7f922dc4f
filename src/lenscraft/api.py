"""``lenscraft.shoot``: one call from a shot (or a prompt) and a subject to a camera
trajectory, behind which the engines sit (interface (E) of CONTRACTS.md).

>>> import lenscraft
>>> traj = lenscraft.shoot({"initial": {"shot_size": "closeUp"}, "movement": {"type": "dollyOut"},
...                         "frames": 30})
>>> traj.n_frames, traj.engine
(30, 'simulator')
"""

from __future__ import annotations

import importlib
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from lenscraft.errors import InputError, MissingDependencyError
from lenscraft.language.schema import Shot, Spec, SubjectSpec, load_spec, parse_shot, parse_spec
from lenscraft.trajectory import SubjectTrack, Trajectory

#: engine name -> "module:function" (looked up lazily, so that the simulator needs no torch)
ENGINES = {
    "simulator": "lenscraft.api:_simulator_engine",
    "model": "lenscraft.model.pipeline:generate",
    "et": "lenscraft.evaluate.baselines:generate_et",
    "ccd": "lenscraft.evaluate.baselines:generate_ccd",
}
_SCENE_KEYS = {"subject", "frames", "fps"}


def shoot(
    shot: Shot | Spec | dict | str | Path | None = None,
    *,
    prompt: str | None = None,
    subject: SubjectSpec | SubjectTrack | dict | str | None = None,
    frames: int | None = None,
    fps: float | None = None,
    engine: str = "simulator",
    keyframes: list[dict] | None = None,
    source: Trajectory | None = None,
    seed: int = 0,
) -> Trajectory:
    """Film a shot.

    shot: a ``Shot``, a ``Spec`` (shot + subject, frames, fps), a dict of either, or the
        path of a JSON/YAML spec file; None = every field left to the compiler's defaults.
    prompt: free text, turned into a shot by ``lenscraft.text.translator.translate``;
        fields given in ``shot`` win over the prompt's.
    subject: a ``SubjectSpec`` (or its dict: class, size, motion, attention_box, ...), a
        per-frame ``SubjectTrack``, a class name, or None (the spec's subject, else a
        standing 1.75 m human).
    frames, fps: default the spec's; without frames the shot lasts as long as its moves
        take at their pace (``shot_frames``; ``frames=30`` gives the paper's one-second
        shots, and the learned engines default to it); fps defaults to 30. A track fixes
        the frames.
    engine: "simulator" (default), "model", "et" or "ccd".
    keyframes: [{"frame": i, "position"?: [3], "rotation"?: [x, y, z, w],
        "focal_length_mm"?: f}, ...]; the simulator bends its path smoothly through them.
    source: a full source camera trajectory (the learned engines condition on it).
    seed: seeds the engine's random choices.

    Returns a ``Trajectory`` in world metres with ``.subject``, ``.shot`` (the SCD asked
    for) and ``.engine`` set. Raises ``InputError`` on bad input."""
    spec = _as_spec(shot)
    readings = None if prompt is None else _prompt_readings(spec, prompt)
    if readings is not None:
        spec = readings[0][0]
    if isinstance(subject, SubjectTrack):
        if frames is not None and frames != subject.n_frames:
            raise InputError(f"frames: {frames} asked, but the subject track has {subject.n_frames} frames")
        frames = subject.n_frames
    frames = spec.frames if frames is None else frames
    fps = spec.fps if fps is None else fps
    if frames is not None and (isinstance(frames, bool) or not isinstance(frames, (int, np.integer))):
        raise InputError(f"frames: expected a whole number of frames (>= 2), got {frames!r}")
    if not isinstance(fps, (int, float, np.floating, np.integer)) or not (math.isfinite(fps) and fps > 0):
        raise InputError(f"fps: must be a positive number, got {fps!r}")
    if frames is not None and frames < 2:
        raise InputError(f"frames: a shot needs at least 2 frames, got {frames}")
    from lenscraft.trajectory import MAX_FRAMES

    if frames is not None and frames > MAX_FRAMES:
        raise InputError(f"frames: {frames:,} is more than the limit of {MAX_FRAMES:,} frames")
    fps = float(fps)
    if engine not in ENGINES:
        raise InputError(f"engine: unknown engine {engine!r}; engines: {', '.join(ENGINES)}")
    subject_in = spec.subject if subject is None else subject
    translation = None
    if readings is not None:
        # the reading is chosen on a two-frame track: only whether the subject moves matters
        probe = subject_in if isinstance(subject_in, SubjectTrack) else _as_track(subject_in, 2, fps, seed)
        spec, translation = _first_fileable(readings, probe, prompt)
        if subject is None:
            subject_in = spec.subject
    v2_model = engine == "model" and spec.shot().is_v2 and _model_takes_v2()
    if engine != "simulator" and spec.shot().is_v2 and not v2_model:
        if engine == "model":
            from lenscraft.model.pipeline import v1_only_message

            raise InputError(v1_only_message())
        raise InputError(
            f"engine: the {engine!r} engine films v1 descriptions only (one movement, at its "
            "trained length); this shot uses shot language v2 (segments, a compound move, "
            "pace, amount, duration or style). Film it with --engine simulator")
    if frames is None:
        # v2 weights film a v2 shot as long as its moves take, as the simulator does
        frames = shot_frames(spec.shot(), subject_in, fps, seed) if engine == "simulator" or v2_model else 30
    frames = int(frames)
    track = _as_track(subject_in, frames, fps, seed)
    keyframes = _check_keyframes(keyframes, frames)
    if engine not in ENGINES:
        raise InputError(f"engine: unknown engine {engine!r}; engines: {', '.join(ENGINES)}")
    generate = _load_engine(engine)
    traj = generate(spec.shot(), track, frames, fps, keyframes=keyframes, source=source, seed=seed)
    traj.engine = traj.engine or engine
    if traj.shot is None:
        traj.shot = spec.shot().to_dict()
    if traj.subject is None:
        traj.subject = track
    if translation is not None:
        traj.extra["prompt"] = prompt
        traj.extra["translation"] = translation
    return traj


# --- inputs ---------------------------------------------------------------------------


def _as_spec(shot) -> Spec:
    if shot is None:
        return Spec()
    if isinstance(shot, Spec):
        return shot
    if isinstance(shot, Shot):
        return _spec_of(shot)
    if isinstance(shot, (str, Path)):
        return load_spec(shot)
    if isinstance(shot, dict):
        if _SCENE_KEYS & set(shot):
            return parse_spec(shot)
        return _spec_of(parse_shot(shot))
    raise InputError(f"shot: expected a Shot, Spec, dict or spec file path, got {type(shot).__name__}")


def _spec_of(shot: Shot) -> Spec:
    return Spec(initial=shot.initial, movement=shot.movement, final=shot.final,
                segments=shot.segments, style=shot.style, duration_s=shot.duration_s)


#: How many of the translator's readings of a prompt are tried, most probable first, before
#: giving up on a prompt whose readings all contradict themselves.
PROMPT_CANDIDATES = 20


def _prompt_readings(spec: Spec, prompt: str) -> list[tuple[Spec, float, dict]]:
    """The translator's most probable readings of ``prompt`` (best first), each merged with
    the fields given explicitly in ``spec`` (those win), with its probability and what the
    translator could not map (``{"unsupported": [...], "notes": [...]}``). The prompt's
    subject (class, size, motion) is used unless ``spec`` names one."""
    try:
        from lenscraft.text.translator import translate
    except ImportError as err:
        raise MissingDependencyError(
            f"a prompt needs the translator (lenscraft.text.translator), which is not available: {err}"
        ) from None
    if not isinstance(prompt, str) or not prompt.strip():
        raise InputError("prompt: expected some text describing the shot")
    given = spec.shot().to_dict()
    own_subject = "subject" in spec.model_fields_set
    out = []
    for cand in translate(prompt, top_k=PROMPT_CANDIDATES):
        found = cand.shot.to_dict()  # v1 form where v1 can say it (the learned engines film it)
        for section, fields in given.items():
            if section == "segments" or not isinstance(fields, dict):
                found[section] = fields  # explicit segments, style or duration win whole
                if section == "segments":
                    found.pop("movement", None)
                    found.pop("final", None)
            elif section in ("movement", "final") and "segments" in found and "segments" not in given:
                # a v1 flag (--movement, --end-shot) on a v2 reading: the first segment's
                # movement, the last segment's final
                seg = found["segments"][0 if section == "movement" else -1]
                seg.setdefault(section, {}).update(fields)
            elif fields or section not in found:
                found.setdefault(section, {}).update(fields)
        if "segments" in found:
            for section in ("movement", "final"):
                if not found.get(section):
                    found.pop(section, None)
        subject = (spec.subject.model_dump(by_alias=True, exclude_none=True) if own_subject
                   else cand.spec.get("subject", {}))
        scene = {"subject": subject, "frames": spec.frames, "fps": spec.fps}
        info = {"unsupported": list(cand.unsupported), "notes": list(cand.notes)}
        out.append((parse_spec({**found, **scene}), float(cand.probability), info))
    return out


def _first_fileable(readings: list[tuple[Spec, float, dict]], track: SubjectTrack,
                    prompt: str) -> tuple[Spec, dict]:
    """The most probable reading that can be filmed around this subject (the compiler
    accepts it). A less probable reading is used with a warning naming why the better ones
    were dropped; none at all -> ``InputError`` with the best reading's contradiction.

    Returns (spec, translation): ``translation`` = {rank, probability, shot (the reading
    filmed), subject, unsupported (phrases of the prompt it could not map), notes}, which
    ``shoot`` stores as ``traj.extra["translation"]``."""
    from lenscraft.simulate import compile_shot
    from lenscraft.subject import SubjectBatch

    subjects = SubjectBatch.from_tracks([track])
    moving = bool(subjects.moving[0])
    first_error = None
    for rank, (spec, prob, *rest) in enumerate(readings, start=1):
        shot = spec.shot()
        try:
            if shot.is_v2:
                from lenscraft.simulate.sequence import from_shots, resolve

                why = resolve(from_shots([shot], np.array([moving]), spec.fps), subjects, spec.fps)[2][0]
                if why:
                    raise InputError(why)
            else:
                compile_shot(shot, moving)
        except InputError as err:
            first_error = first_error or err
            continue
        if rank > 1:
            warnings.warn(
                f"the most probable reading of the prompt cannot be filmed ({first_error}); "
                f"using reading #{rank} (p = {prob:.3f}): {shot.to_dict()}",
                UserWarning, stacklevel=3)
        info = rest[0] if rest else {}
        return spec, {"rank": rank, "probability": prob, "shot": shot.to_dict(),
                      "subject": spec.subject.model_dump(by_alias=True, exclude_none=True,
                                                         include={"class_name", "size", "motion"}),
                      "unsupported": list(info.get("unsupported", ())),
                      "notes": list(info.get("notes", ()))}
    raise InputError(
        f"prompt: none of the {len(readings)} most probable readings of {prompt[:80]!r} can be "
        f"filmed; the best one fails with: {first_error}. Give the conflicting fields explicitly "
        "(flags or --spec) to override the prompt"
    )


def _as_track(subject, frames: int, fps: float, seed: int) -> SubjectTrack:
    from lenscraft.subject import track_from_spec

    if isinstance(subject, SubjectTrack):
        if not (np.all(np.isfinite(subject.center)) and np.all(np.isfinite(subject.yaw))):
            raise InputError("subject: the track holds NaN or infinite values")
        if np.any(subject.size <= 0) or np.any(subject.attention_size <= 0):
            raise InputError("subject.size: every extent must be a positive number of metres")
        return subject
    if isinstance(subject, SubjectSpec):
        return track_from_spec(subject, frames, fps, seed)
    if subject is None or isinstance(subject, (str, dict)):
        return track_from_spec(subject, frames, fps, seed)
    raise InputError(f"subject: expected a SubjectSpec, SubjectTrack, dict or class name, got {type(subject).__name__}")


def _check_keyframes(keyframes, frames: int) -> list[dict] | None:
    if keyframes is None:
        return None
    if not isinstance(keyframes, list):
        raise InputError("keyframes: expected a list of {frame, position?, rotation?, focal_length_mm?}")
    out = []
    for k, kf in enumerate(keyframes):
        if not isinstance(kf, dict) or "frame" not in kf:
            raise InputError(f"keyframes[{k}]: expected a dict with a 'frame' key")
        unknown = set(kf) - {"frame", "position", "rotation", "focal_length_mm"}
        if unknown:
            raise InputError(f"keyframes[{k}]: unknown keys {sorted(unknown)}; allowed: frame, position, rotation, focal_length_mm")
        f = kf["frame"]
        if isinstance(f, bool) or not isinstance(f, (int, np.integer)) or not 0 <= f < frames:
            raise InputError(f"keyframes[{k}].frame: expected a frame index in 0..{frames - 1}, got {f!r}")
        clean: dict[str, Any] = {"frame": int(f)}
        for key, n in (("position", 3), ("rotation", 4)):
            if key in kf:
                v = np.asarray(kf[key], float).reshape(-1) if _numbers(kf[key]) else None
                if v is None or v.shape != (n,) or not np.all(np.isfinite(v)):
                    raise InputError(f"keyframes[{k}].{key}: expected {n} finite numbers")
                if key == "rotation":
                    if np.linalg.norm(v) < 1e-9:
                        raise InputError(f"keyframes[{k}].rotation: a zero quaternion")
                    v = v / np.linalg.norm(v)
                clean[key] = v
        if "focal_length_mm" in kf:
            v = kf["focal_length_mm"]
            if not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise InputError(f"keyframes[{k}].focal_length_mm: expected a positive number, got {v!r}")
            clean["focal_length_mm"] = float(v)
        out.append(clean)
    return out


def _numbers(v) -> bool:
    try:
        np.asarray(v, float)
        return True
    except (TypeError, ValueError):
        return False


def _model_takes_v2() -> bool:
    """Whether the model engine's weights (``$LENSCRAFT_MODEL_WEIGHTS``, else the shipped
    ones) were trained with v2 conditioning (docs/model.md "v2 conditioning")."""
    from lenscraft.model.pipeline import takes_v2

    return takes_v2()


def _load_engine(name: str):
    module, func = ENGINES[name].split(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as err:
        raise MissingDependencyError(
            f"engine {name!r} needs {module}, which could not be imported ({err}); "
            "install lenscraft with its dependencies (pip install -e .)"
        ) from None
    fn = getattr(mod, func, None)
    if fn is None:
        raise MissingDependencyError(f"engine {name!r}: {module} has no {func}()")
    return fn


# --- the simulator engine -------------------------------------------------------------


def _simulator_engine(shot: Shot | None, subject: SubjectTrack, n_frames: int, fps: float, *,
                      keyframes: list[dict] | None = None, source: Trajectory | None = None,
                      seed: int = 0) -> Trajectory:
    """Engine "simulator": compile the shot (defaults for what is left out, no random
    choices), simulate it around the subject, bend it through any keyframes."""
    from lenscraft.simulate import compile_shot, simulate
    from lenscraft.subject import SubjectBatch

    if source is not None:
        raise InputError("source: the simulator engine does not take a source trajectory; "
                         "use engine='model' to restyle a source camera path")
    if subject.n_frames != n_frames:
        raise InputError(f"subject: the track has {subject.n_frames} frames, the shot {n_frames}")
    shot = Shot() if shot is None else shot
    batch = SubjectBatch.from_tracks([subject])
    if needs_sequence(shot):
        traj = _film_sequence(shot, batch, subject, n_frames, fps, seed)
    else:
        instruction = compile_shot(shot, bool(batch.moving[0]))
        cam = simulate(instruction, batch, n_frames, fps, np.random.default_rng(seed))
        if shot.style not in (None, "locked"):
            cam = _styled(cam, batch, shot.style, fps, seed)
        traj = cam.trajectory(0, fps=fps, subject=subject, shot=shot.to_dict(), engine="simulator")
        traj.extra["instruction"] = instruction.model_dump()
        traj.extra["segments"] = [{"first": 0, "last": n_frames - 1, "cut": False}]
        resolved = shot.to_dict()
        resolved["duration_s"] = (n_frames - 1) / fps
        traj.extra["shot_resolved"] = resolved
    if keyframes:
        traj = apply_keyframes(traj, keyframes)
    return traj


def needs_sequence(shot: Shot) -> bool:
    """Shots the v2 sequence simulator films (``simulate.sequence``): segments, a compound
    move or an explicit amount. Every other shot — v1, with or without pace, duration or
    style — is filmed by the paper's simulator (``simulate.simulator``), which ends on its
    final setup exactly."""
    return (shot.segments is not None or isinstance(shot.movement.type, tuple)
            or shot.movement.amount is not None)


def _styled(cam, batch, style: str, fps: float, seed: int):
    """A v1 camera batch with the style layer on top (``simulate.style``)."""
    from lenscraft.geometry.rotations import quat_to_matrix
    from lenscraft.language import vocabulary as V
    from lenscraft.simulate.framing import matrix_to_quat_fast
    from lenscraft.simulate.style import add_style

    codes = np.full(cam.position.shape[:2], V.STYLES.index(style))
    pivot = batch.center  # the subject's centre: the distance the position noise scales with
    pos, rot = add_style(cam.position, quat_to_matrix(cam.rotation), cam.focal_length_mm, codes,
                         pivot, fps, np.random.default_rng(seed + 1))
    cam.position, cam.rotation = pos, matrix_to_quat_fast(rot)
    return cam


def _film_sequence(shot: Shot, batch, subject: SubjectTrack, n_frames: int, fps: float, seed: int):
    from lenscraft.simulate import sequence as S

    moving = np.asarray(batch.moving)
    seq = S.from_shots([shot], moving, fps, frames=[n_frames])
    amount, duration, reason = S.resolve(seq, batch, fps)
    if reason[0]:
        raise InputError(reason[0])
    _check_spans(seq, duration, fps)
    out = S.render(seq, batch, fps, amount, duration, np.random.default_rng(seed))
    if out.shoved[0] >= 0:  # filmed all the same: the user sees the path and the reason
        warnings.warn(S.shove_message(int(out.shoved[0]), fps), UserWarning, stacklevel=3)
    traj = Trajectory(out.position[0], out.rotation[0], out.focal_length_mm[0], fps,
                      subject=subject, shot=shot.to_dict(), engine="simulator")
    traj.extra["segments"] = [{"first": int(a), "last": int(b), "cut": bool(c)}
                              for a, b, c in zip(out.first, out.last, seq.cut)]
    traj.extra["shot_resolved"] = S.resolved_shot(shot, seq, amount, duration, batch, 0)
    return traj


def _check_spans(seq, duration, fps: float) -> None:
    from lenscraft.simulate import sequence as S

    _, _, first, last, _ = S.frame_spans(seq, duration, fps)
    short = np.flatnonzero(last < first)
    if len(short):
        k = int(seq.k[short[0]])
        raise InputError(f"segments[{k}]: {duration[short[0]]:.3g} s is shorter than one frame at "
                         f"{fps:g} fps; make it longer or raise the fps")


def shot_frames(shot: Shot, subject, fps: float, seed: int = 0) -> int:
    """How many frames a shot takes at its pace: round(fps x duration) + 1 (DESIGN.md §6).
    The duration is the shot's ``duration_s`` when given, else the segments' own (amount ÷
    pace, ``simulate.sequence.resolve``); a v1 move lasts as long as its travel from its
    initial to its final setup takes at its pace (a hold ``meaning.HOLD_S``, a follow or
    track ``meaning.RIDE_S``)."""
    from lenscraft.language import meaning as M
    from lenscraft.subject import SubjectBatch

    probe = subject if isinstance(subject, SubjectTrack) else _as_track(subject, 2, fps, seed)
    batch = SubjectBatch.from_tracks([probe])
    if shot.duration_s is not None:
        seconds = float(shot.duration_s)
    elif needs_sequence(shot):
        from lenscraft.simulate import sequence as S

        seq = S.from_shots([shot], np.asarray(batch.moving), fps)
        amount, duration, reason = S.resolve(seq, batch, fps)
        if reason[0]:
            raise InputError(reason[0])
        seconds = float(duration.sum())
    else:
        seconds = _v1_seconds(shot, batch, fps)
    from lenscraft.trajectory import MAX_FRAMES

    if seconds > M.MAX_TOTAL_S:
        raise InputError(f"duration: {seconds:.4g} s is more than the {M.MAX_TOTAL_S:g} s a shot may last")
    frames = int(round(fps * seconds)) + 1
    if frames > MAX_FRAMES:
        raise InputError(f"fps: {seconds:.4g} s at {fps:g} fps makes {frames:,} frames, more than the "
                         f"limit of {MAX_FRAMES:,}; lower the fps or the duration")
    return max(frames, 2)


#: a v1 move is never shorter than this (s): a tiny reframe still reads as a move
MIN_MOVE_S = 0.5


def _v1_seconds(shot: Shot, batch, fps: float) -> float:
    """The time a v1 move takes at its pace: its travel (metres, degrees or log focal ratio,
    on its axis) measured on a 30-frame film of it around the subject frozen at its start,
    over ``meaning.pace_speed``."""
    from lenscraft.geometry.rotations import rotation_angle_between
    from lenscraft.language import meaning as M
    from lenscraft.language import vocabulary as V
    from lenscraft.simulate import compile_shot, simulate
    from lenscraft.subject import SubjectBatch

    name = shot.movement.type or "static"
    axes = V.MOVEMENT_AXIS[name]
    if not axes:
        return M.HOLD_S
    if axes[0][0] == "ride":
        return M.RIDE_S
    still = SubjectBatch(np.repeat(batch.center[:, :1], 30, 1), batch.size,
                         np.repeat(batch.yaw[:, :1], 30, 1), batch.abox_offset, batch.abox_size,
                         batch.class_index, batch.motion_index)
    moving = bool(batch.moving[0])  # follow / track rules need the real motion flag
    cam = simulate(compile_shot(shot, moving), still, 30, fps)
    axis = axes[0][0]
    unit = V.AXIS_UNIT[axis]
    if unit == "distance":
        travel = float(np.linalg.norm(cam.position[0, -1] - cam.position[0, 0]))
    elif unit == "angle":
        travel = float(np.degrees(rotation_angle_between(cam.rotation[0, 0], cam.rotation[0, -1])))
    else:
        travel = float(abs(np.log(cam.focal_length_mm[0, -1] / cam.focal_length_mm[0, 0])))
    speed = float(M.pace_speed(axis, shot.movement.pace or "normal", batch.size[0]))
    return max(travel / speed, MIN_MOVE_S)


def apply_keyframes(traj: Trajectory, keyframes: list[dict]) -> Trajectory:
    """Bend a trajectory through keyframes: the offsets (position, rotation as a rotation
    vector, log focal length) needed at each keyframe are interpolated linearly between
    keyframes and added to every frame; the first and last frames keep the simulated pose
    unless they are keyframes themselves."""
    t = np.arange(traj.n_frames)
    pos, rot, focal = traj.position.copy(), Rotation.from_quat(traj.rotation), traj.focal_length_mm.copy()

    def spread(frames, values):
        frames, values = list(frames), [list(np.ravel(v)) for v in values]
        for end in (0, traj.n_frames - 1):  # ends that are not keyframes keep the simulated pose
            if end not in frames:
                frames.append(end)
                values.append([0.0] * len(values[0]))
        order = np.argsort(frames)
        fr, val = np.asarray(frames)[order], np.asarray(values, float)[order]
        return np.stack([np.interp(t, fr, val[:, j]) for j in range(val.shape[1])], -1)

    for key in ("position", "rotation", "focal_length_mm"):
        hits = [kf for kf in keyframes if key in kf]
        if not hits:
            continue
        frames = [kf["frame"] for kf in hits]
        if key == "position":
            pos = pos + spread(frames, [kf["position"] - pos[kf["frame"]] for kf in hits])
        elif key == "focal_length_mm":
            off = spread(frames, [[math.log(kf["focal_length_mm"] / focal[kf["frame"]])] for kf in hits])
            focal = focal * np.exp(off[:, 0])
        else:
            offs = [(Rotation.from_quat(kf["rotation"]) * rot[kf["frame"]].inv()).as_rotvec() for kf in hits]
            rot = Rotation.from_rotvec(spread(frames, offs)) * rot
    quat = rot.as_quat()
    quat = np.where(quat[:, 3:4] < 0, -quat, quat)
    return Trajectory(pos, quat, focal, traj.fps, traj.sensor_mm, traj.subject, traj.shot,
                      traj.engine, dict(traj.extra))


# --- writing a shot to a folder ---------------------------------------------------------


def save_shot(traj: Trajectory, out, *, export: str | None = None) -> list[Path]:
    """Write ``out/trajectory.json`` and ``out/preview.png`` (the storyboard of
    ``lenscraft.preview.render_storyboard``; skipped with a warning when that is not
    available), and with ``export`` the file(s) of ``lenscraft.formats.export`` as
    ``out/trajectory_<format><ext>``. Everything is rendered before anything is renamed
    into place, so a failure leaves no partial files. Returns the paths written."""
    import os
    import tempfile
    import warnings

    exporter = None
    if export is not None:
        try:
            from lenscraft.formats import export as exporter
        except ImportError:
            raise InputError("--export: the formats module (lenscraft.formats) is not available") from None
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    preview_tmp = None
    try:
        render = _storyboard()
        if render is not None:
            fd, name = tempfile.mkstemp(prefix=".preview.", suffix=".png", dir=out)
            os.close(fd)
            preview_tmp = Path(name)
            render(traj, preview_tmp)
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(preview_tmp, 0o666 & ~umask)
        if exporter is not None:
            written += [Path(p) for p in exporter(traj, export, _export_path(out, export))]
        written.insert(0, traj.save(out / "trajectory.json"))
        if preview_tmp is not None:
            os.replace(preview_tmp, out / "preview.png")
            preview_tmp = None
            written.insert(1, out / "preview.png")
        else:
            warnings.warn("no preview.png: the storyboard renderer (lenscraft.preview) is not available",
                          stacklevel=2)
    finally:
        if preview_tmp is not None:
            preview_tmp.unlink(missing_ok=True)
    return written


def _storyboard():
    try:
        from lenscraft.preview import render_storyboard
    except ImportError:
        return None
    return render_storyboard


def _export_path(out: Path, fmt: str) -> Path:
    """Where ``--export FMT`` writes: OUT/trajectory_<fmt><ext> (the format's usual extension;
    COLMAP writes a folder)."""
    key = fmt.strip().lower()
    try:
        from lenscraft import formats

        key = formats._check_format(fmt, formats.EXPORT_FORMATS, "export")
        ext = formats._EXPORTERS[key][3]
    except (AttributeError, KeyError):
        ext = ".out"
    return out / f"trajectory_{key}" if ext == "/" else out / f"trajectory_{key}{ext}"
