"""Generation with the LensCraft network: the only place that knows the order of the steps
(engine contract (E): ``lenscraft.shoot(..., engine="model")``).

1. check every input (``InputError`` before any compute);
2. express the subject (and any source or keyframes) in the network's frame (representation.py);
3. condition: the given high-level fields as phrase embeddings; fields the prompt leaves open
   come from the encoder's tokens when camera frames are known (keyframes, a source) and are
   the field's mean embedding otherwise;
4. decode the camera track; back to world metres;
5. keyframes: bend the track through them (keyframes.py).

``sample`` is the batched core (arrays in, arrays out) used by ``generate`` and by the
evaluation scripts.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import torch

from lenscraft.errors import InputError
from lenscraft.model import checkpoint as ckpt_io
from lenscraft.model.config import HIGH_FIELD_KEYS
from lenscraft.model.keyframes import parse_keyframes, project
from lenscraft.model.representation import (
    camera_features,
    camera_from_features,
    frame_for,
    subject_features,
)


@functools.lru_cache(maxsize=4)
def _load(path: str | None) -> ckpt_io.Checkpoint:
    return ckpt_io.load(path)


def load_model(weights: str | Path | None = None) -> ckpt_io.Checkpoint:
    """The checkpoint at ``weights`` (default: ``$LENSCRAFT_MODEL_WEIGHTS``, else the shipped
    small weights), cached."""
    return _load(str(weights_path(weights).resolve()))


def _t(x) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(x, np.float32))


def v1_segments(model: ckpt_io.Checkpoint, asked: np.ndarray, n_frames: int, fps: float = 30.0):
    """Segment rows (B, 1, SEG_DIM) and seg_valid (B, 1) of v1 descriptions given as high-level
    codes (B, 10): each one segment over the whole shot (``model/condition.py``)."""
    from lenscraft.language.schema import parse_shot
    from lenscraft.model.condition import condition_of, pad_conditions

    conds = []
    for row in np.asarray(asked):
        d: dict = {}
        for i, key in enumerate(HIGH_FIELD_KEYS):
            if row[i] >= 0:
                section, field = key.split(".")
                d.setdefault(section, {})[field] = model.phrases.values[i][row[i]]
        conds.append(condition_of(parse_shot(d), [0], n_frames, fps, 1.0))
    _, segs, valid = pad_conditions(conds)
    return segs, valid


@torch.inference_mode()
def sample(model: ckpt_io.Checkpoint, asked: np.ndarray, subject: dict, camera: dict | None = None,
           visible: np.ndarray | None = None, batch_size: int = 256, segments: np.ndarray | None = None,
           seg_valid: np.ndarray | None = None) -> dict:
    """Generate camera tracks for a batch.

    asked (B, 10) int codes of the high-level fields (-1 = open); subject: ``center`` (B, T, 3),
    ``yaw`` (B, T), ``size``, ``abox_offset``, ``abox_size`` (B, 3), world metres; camera
    (optional): ``position`` (B, T, 3), ``rotation`` (B, T, 4), ``focal_length_mm`` (B, T) of
    the known frames, ``visible`` (B, T) bool marking them; segments (B, S, SEG_DIM) and
    seg_valid (B, S) (v2 weights only; ``model/condition.py``; default: each shot one v1
    segment of ``asked``). Returns ``position``, ``rotation``, ``focal_length_mm`` in world
    metres.
    """
    cfg, norm, net = model.config, model.normalization, model.net
    if cfg.shot_language == "v2" and segments is None:
        segments, seg_valid = v1_segments(model, asked, np.asarray(subject["center"]).shape[1])
    center = np.asarray(subject["center"], float)
    b, t = center.shape[:2]
    frame = frame_for(cfg.frame, center, subject["yaw"], subject["size"])
    sub, vbox = subject_features(frame, center, subject["yaw"], subject["size"],
                                 subject["abox_offset"], subject["abox_size"])
    sub, vbox = _t((sub - norm.subject_mean) / norm.subject_std), _t((vbox - norm.vbox_mean) / norm.vbox_std)
    if camera is not None:
        cam = camera_features(frame, camera["position"], camera["rotation"], camera["focal_length_mm"], cfg.rotation)
        cam = _t((np.nan_to_num(cam) - norm.camera_mean) / norm.camera_std)
        vis = torch.from_numpy(np.asarray(visible, bool))
    else:
        cam, vis = torch.zeros(b, t, cfg.camera_dim), torch.zeros(b, t, dtype=torch.bool)
    asked_t = torch.from_numpy(np.asarray(asked, np.int64))
    valid = torch.ones(b, t, dtype=torch.bool)
    outs = []
    for s in range(0, b, batch_size):
        sl = slice(s, s + batch_size)
        cond, present = model.phrases.targets(asked_t[sl])
        open_ = (asked_t[sl] < 0) & vis[sl].any(1, keepdim=True)
        if open_.any():  # fields the prompt leaves open: read them from the known frames
            tokens = net.encode(cam[sl], sub[sl], vbox[sl], vis[sl], valid[sl])[:, : cfg.n_high]
            cond = torch.where(open_[..., None], torch.nn.functional.normalize(tokens, dim=-1), cond)
            present = present | open_
        seg = {} if segments is None else {"segments": _t(segments[sl]),
                                           "seg_valid": torch.from_numpy(np.asarray(seg_valid[sl], bool))}
        outs.append(net.decode(cond, sub[sl], vbox[sl], valid[sl], present, **seg).numpy())
    feats = np.concatenate(outs) * norm.camera_std + norm.camera_mean
    pos, rot, focal = camera_from_features(frame, feats, cfg.rotation)
    return {"position": pos, "rotation": rot, "focal_length_mm": focal}


def _check_finite(name: str, a) -> np.ndarray:
    a = np.asarray(a, float)
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} holds NaN or infinite values")
    return a


def _subject_arrays(subject, n_frames: int) -> dict:
    if subject is None:
        raise InputError("engine 'model': a subject track is required")
    if subject.n_frames == 1 and n_frames > 1:
        subject = type(subject)(np.repeat(subject.center, n_frames, 0), subject.size[0], subject.yaw[0],
                                subject.class_name, subject.attention_center, subject.attention_size)
    if subject.n_frames != n_frames:
        raise InputError(f"subject: the track has {subject.n_frames} frames but {n_frames} were asked for")
    center = _check_finite("subject.center", subject.center)
    size = _check_finite("subject.size", subject.size)[0]
    if np.any(size <= 0):
        raise InputError(f"subject.size: must be positive, got {size.tolist()}")
    return {"center": center[None], "yaw": _check_finite("subject.yaw", subject.yaw)[None],
            "size": size[None], "abox_offset": _check_finite("subject.attention_box.center", subject.attention_center)[None],
            "abox_size": _check_finite("subject.attention_box.size", subject.attention_size)[None]}, subject


def _asked(shot, model) -> np.ndarray:
    asked = np.full((1, len(HIGH_FIELD_KEYS)), -1, np.int64)
    if shot is None:
        return asked
    if isinstance(shot, dict):
        from lenscraft.language.schema import parse_shot
        shot = parse_shot(shot)
    for i, key in enumerate(HIGH_FIELD_KEYS):
        value = shot.get(*key.split("."))
        if value is not None:
            asked[0, i] = model.phrases.values[i].index(value)
    return asked


def _pinned(camera: dict, visible, kfs, n_frames: int):
    """A copy of the camera arrays (1, T, ...) with the keyframes' values written at their
    frames, and the visibility mask (1, T) with those frames shown (``visible`` None: none
    shown before)."""
    cam = {k: v.copy() for k, v in camera.items()}
    visible = np.zeros((1, n_frames), bool) if visible is None else visible.copy()
    for k in kfs:
        visible[0, k["frame"]] = True
        for key in ("position", "rotation", "focal_length_mm"):
            if key in k:
                cam[key][0, k["frame"]] = k[key]
    return cam, visible


def generate(shot, subject, n_frames: int, fps: float, *, keyframes: list[dict] | None = None,
             source=None, seed: int = 0, weights: str | Path | None = None):
    """Engine "model": a camera Trajectory in world metres (engine contract (E)).

    shot: Shot | dict | None (the high-level description; None with a source reconstructs it;
    a v2 shot needs weights trained with v2 conditioning, else ``InputError``);
    subject: trajectory.SubjectTrack with ``n_frames`` frames (or 1, held still);
    keyframes: [{"frame", "position"?, "rotation"?, "focal_length_mm"?}]; source: a
    Trajectory whose camera the network reads (resampled to ``n_frames`` if needed);
    seed: unused (the network is deterministic), kept for the engine signature;
    weights: a checkpoint path (default: the shipped small weights).
    """
    from lenscraft.trajectory import Trajectory

    if not isinstance(n_frames, (int, np.integer)) or n_frames < 2:
        raise InputError(f"frames: expected an integer >= 2, got {n_frames!r}")
    if not (isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0):
        raise InputError(f"fps: expected a positive number, got {fps!r}")
    model = load_model(weights)
    if isinstance(shot, dict):
        from lenscraft.language.schema import parse_shot
        shot = parse_shot(shot)
    if model.config.shot_language == "v2":
        return _generate_v2(model, shot, subject, n_frames, fps, keyframes=keyframes, source=source,
                            seed=seed)
    if shot is not None and shot.is_v2:
        raise InputError(v1_only_message(weights))
    if n_frames > model.config.max_frames:
        return _generate_long(shot, subject, n_frames, fps, keyframes=keyframes, source=source,
                              seed=seed, weights=weights, native=model.config.max_frames)
    kfs = parse_keyframes(keyframes, n_frames)
    subj, subject = _subject_arrays(subject, n_frames)
    asked = _asked(shot, model)
    camera = visible = None
    if source is not None:
        if not isinstance(source, Trajectory):
            raise InputError(f"source: expected a Trajectory, got {type(source).__name__}")
        for name in ("position", "rotation", "focal_length_mm"):
            _check_finite(f"source.camera.{name}", getattr(source, name))
        if source.n_frames != n_frames:
            source = source.resample(n_frames=n_frames)
        camera = {"position": source.position[None], "rotation": source.rotation[None],
                  "focal_length_mm": source.focal_length_mm[None]}
        visible = np.ones((1, n_frames), bool)
    out = sample(model, asked, subj, camera, visible)
    if kfs:
        # Frames the keyframes leave partly open take the values of a first generation.
        base = out if camera is None else sample(model, asked, subj)
        cam, visible = _pinned(camera or base, visible, kfs, n_frames)
        out = sample(model, asked, subj, cam, visible)
        pos, rot, focal = project(out["position"][0], out["rotation"][0], out["focal_length_mm"][0], kfs)
    else:
        pos, rot, focal = out["position"][0], out["rotation"][0], out["focal_length_mm"][0]
    shot_dict = None
    if shot is not None:
        shot_dict = shot if isinstance(shot, dict) else shot.to_dict()
    return Trajectory(pos, rot, focal, float(fps), subject=subject, shot=shot_dict, engine="model")


def _generate_long(shot, subject, n_frames: int, fps: float, *, keyframes, source, seed,
                   weights, native: int):
    """A shot longer than the network's ``max_frames``: generated at ``native`` frames over
    the same duration (the subject and any source resampled to them; the decoder reads
    progress u = t / (n - 1), so the move spans the shot), upsampled with C2 splines (a
    cubic spline for position and log focal length, ``scipy``'s ``RotationSpline`` for the
    rotation: no jump in speed or turn rate at the native frames), then bent through the
    keyframes at the full length, so they stay exact."""
    from lenscraft.trajectory import SubjectTrack, Trajectory

    kfs = parse_keyframes(keyframes, n_frames)
    _, subject_full = _subject_arrays(subject, n_frames)
    duration = (n_frames - 1) / fps
    native_fps = (native - 1) / duration
    sub_native = subject_full
    if isinstance(subject_full, SubjectTrack):
        holder = Trajectory(np.zeros((n_frames, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (n_frames, 1)),
                            np.full(n_frames, 35.0), fps, subject=subject_full)
        sub_native = holder.resample(n_frames=native).subject
    src = None if source is None else source.resample(n_frames=native)
    short = generate(shot, sub_native, native, native_fps, source=src, seed=seed, weights=weights)
    pos, rot, focal = upsample(short.position, short.rotation, short.focal_length_mm, n_frames)
    if kfs:
        pos, rot, focal = project(pos, rot, focal, kfs)
    return Trajectory(pos, rot, focal, float(fps), subject=subject_full, shot=short.shot,
                      engine="model")


def upsample(position, rotation, focal_length_mm, n_frames: int):
    """Camera arrays (T, 3), (T, 4) [x, y, z, w], (T,) over the same span at ``n_frames``
    frames, through C2 splines (cubic for position and log focal length, ``RotationSpline``
    for the rotation)."""
    from scipy.interpolate import CubicSpline
    from scipy.spatial.transform import Rotation, RotationSpline

    t_old = np.linspace(0.0, 1.0, len(position))
    t_new = np.linspace(0.0, 1.0, n_frames)
    pos = CubicSpline(t_old, position, axis=0)(t_new)
    focal = np.exp(CubicSpline(t_old, np.log(focal_length_mm))(t_new))
    rot = RotationSpline(t_old, Rotation.from_quat(rotation))(t_new).as_quat()
    rot = np.where(rot[:, 3:4] < 0, -rot, rot)
    return pos, rot, focal


def weights_path(weights: str | Path | None = None) -> Path:
    """The checkpoint the model engine uses: ``weights``, else ``$LENSCRAFT_MODEL_WEIGHTS``,
    else the shipped small weights."""
    return Path(weights) if weights is not None else ckpt_io.default_path()


def takes_v2(weights: str | Path | None = None) -> bool:
    """Whether the weights were trained with v2 conditioning (``shot_language`` "v2")."""
    return load_model(weights).config.shot_language == "v2"


def v1_only_message(weights: str | Path | None = None) -> str:
    """Why v1 weights do not film a v2 shot, and what to do (the exit-2 message)."""
    return (f"engine: the 'model' engine's weights ({weights_path(weights)}) were trained on v1 "
            "descriptions only (one movement, no v2 conditioning); this shot uses shot language v2 "
            "(segments, a compound move, pace, amount, duration or style). Film it with --engine "
            "simulator, or train v2 weights (lenscraft train --data-mix v2) and point "
            "$LENSCRAFT_MODEL_WEIGHTS at their model.safetensors")


def _generate_v2(model: ckpt_io.Checkpoint, shot, subject, n_frames: int, fps: float, *, keyframes,
                 source, seed: int):
    """Engine "model" with v2 weights: any v1 or v2 shot, at any length.

    1. the segment table: where each segment starts and ends in ``n_frames`` (the sequence
       simulator's timing, ``condition.segment_table``), and the condition rows;
    2. the network at W = min(n_frames, max_frames) frames over the same duration (the
       subject and any source resampled to W; segment spans are progress, the same at any
       W), upsampled through C2 splines when W < n_frames, piece by piece between cuts
       (``upsample_cuts``);
    3. the style layer (``simulate.style.add_style``, seeded by ``seed``) on the frames of
       styled segments: the shake is seeded noise, which a deterministic network trained
       with pose losses learns only as its mean;
    4. keyframes bent in at the full length (exact)."""
    from lenscraft.language.schema import Shot
    from lenscraft.model.condition import condition_of, segment_table
    from lenscraft.trajectory import SubjectTrack, Trajectory

    shot = Shot() if shot is None else shot
    kfs = parse_keyframes(keyframes, n_frames)
    subj, subject = _subject_arrays(subject, n_frames)
    first, last, cut, resolved = segment_table(shot, subject, n_frames, fps)
    cond = condition_of(shot, first, n_frames, fps, float(np.max(subj["size"])))
    native = min(n_frames, model.config.max_frames)
    sub_native, src = subj, source
    if source is not None:
        if not isinstance(source, Trajectory):
            raise InputError(f"source: expected a Trajectory, got {type(source).__name__}")
        for name in ("position", "rotation", "focal_length_mm"):
            _check_finite(f"source.camera.{name}", getattr(source, name))
        src = source if source.n_frames == native else source.resample(n_frames=native)
    if native < n_frames:
        holder = Trajectory(np.zeros((n_frames, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (n_frames, 1)),
                            np.full(n_frames, 35.0), fps, subject=subject)
        short = holder.resample(n_frames=native).subject
        sub_native, _ = _subject_arrays(short if isinstance(short, SubjectTrack) else subject, native)
    camera = visible = None
    if src is not None:
        camera = {"position": src.position[None], "rotation": src.rotation[None],
                  "focal_length_mm": src.focal_length_mm[None]}
        visible = np.ones((1, native), bool)
    seg = {"segments": cond.segments[None], "seg_valid": np.ones((1, len(cond.segments)), bool)}
    out = sample(model, cond.asked[None], sub_native, camera, visible, **seg)
    if kfs and native == n_frames:  # the network sees the keyframes at its own frames
        cam, visible = _pinned(camera or out, visible, kfs, n_frames)
        out = sample(model, cond.asked[None], sub_native, cam, visible, **seg)
    pos, rot, focal = out["position"][0], out["rotation"][0], out["focal_length_mm"][0]
    if native < n_frames:
        pos, rot, focal = upsample_cuts(pos, rot, focal, n_frames, [a for a, c in zip(first, cut) if c])
    pos, rot = _styled(shot, pos, rot, focal, first, last, subj, fps, seed)
    if kfs:
        pos, rot, focal = project(pos, rot, focal, kfs)
    traj = Trajectory(pos, rot, focal, float(fps), subject=subject, shot=shot.to_dict(), engine="model")
    traj.extra["segments"] = [{"first": int(a), "last": int(b), "cut": bool(c)} for a, b, c in zip(first, last, cut)]
    if resolved is not None:
        traj.extra["shot_resolved"] = resolved
    return traj


def _styled(shot, pos, rot, focal, first, last, subj, fps: float, seed: int):
    """The style layer (``simulate.style``) on each segment's frames: its own style, else the
    shot's; the position noise scales with the distance to the subject's centre."""
    from lenscraft.geometry.rotations import quat_to_matrix
    from lenscraft.language import vocabulary as V
    from lenscraft.simulate.framing import matrix_to_quat_fast
    from lenscraft.simulate.style import add_style

    codes = np.zeros((1, len(pos)), int)
    for seg, a, b in zip(shot.segment_list(), first, last):
        codes[0, a: b + 1] = V.STYLES.index(seg.style or shot.style or "locked")
    if not codes.any():
        return pos, rot
    p, m = add_style(pos[None], quat_to_matrix(rot)[None], focal[None], codes, subj["center"], fps,
                     np.random.default_rng(seed + 1))
    q = matrix_to_quat_fast(m)[0]
    return p[0], np.where(q[:, 3:4] < 0, -q, q)


def upsample_cuts(position, rotation, focal_length_mm, n_frames: int, cuts):
    """``upsample`` piece by piece between cuts: ``cuts`` the first frames (of ``n_frames``)
    of segments that cut to a new setup. Each piece's frames are splined through the native
    frames that fall inside it only (a spline across a cut would smear the jump into its
    neighbours), held at the piece's ends where they lie between a cut and its first native
    frame; a piece with one native frame holds it."""
    from scipy.interpolate import CubicSpline
    from scipy.spatial.transform import Rotation, RotationSpline

    if not cuts:
        return upsample(position, rotation, focal_length_mm, n_frames)
    w = len(position)
    t_old = np.linspace(0.0, 1.0, w)
    t_new = np.linspace(0.0, 1.0, n_frames)
    bounds = [0.0, *(c / (n_frames - 1) for c in cuts), 2.0]
    pos, rot = np.zeros((n_frames, 3)), np.zeros((n_frames, 4))
    focal = np.zeros(n_frames)
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        new = (t_new >= lo - 1e-9) & (t_new < hi - 1e-9)
        old = (t_old >= lo - 1e-9) & (t_old < hi - 1e-9)
        if not new.any():
            continue
        if not old.any():  # no native frame inside: the nearest one after the cut
            old = np.zeros(w, bool)
            old[min(int(np.searchsorted(t_old, lo)), w - 1)] = True
        to, tn = t_old[old], np.clip(t_new[new], t_old[old][0], t_old[old][-1])
        if old.sum() == 1:
            pos[new], rot[new], focal[new] = position[old], rotation[old], focal_length_mm[old]
            continue
        pos[new] = CubicSpline(to, position[old], axis=0)(tn)
        focal[new] = np.exp(CubicSpline(to, np.log(focal_length_mm[old]))(tn))
        rot[new] = RotationSpline(to, Rotation.from_quat(rotation[old]))(tn).as_quat()
    rot = np.where(rot[:, 3:4] < 0, -rot, rot)
    return pos, rot, focal
