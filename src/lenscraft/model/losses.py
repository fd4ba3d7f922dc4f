"""The five losses (paper §3 "Loss Function"):

    L = L_init + α L_rel + β L_speed + γ L_clip + λ L_cycle,   α=8, β=20, γ=50, λ=5

L_init: discrepancy at frame 0; L_rel: of every frame's offset from frame 0; L_speed: of
frame-to-frame offsets; L_clip: 1 - cos(encoder token, phrase embedding) over the present
high- and low-level fields; L_cycle: 1 - cos(high-level tokens, tokens of the re-encoded
output). The paper sums over frames; we average (over valid frames and present fields), so
that the weights do not depend on the number of frames.

L_screen (ours, weight ``screen``, 0 = the paper's five losses): where the subject lands on
screen. Four points of the subject (bottom, centre and top of its VBox's vertical axis, and
the centre of its attention box) are
projected through the predicted and the true camera of every frame; the loss is the mean
distance of the two projections in NDC units. It measures what the viewer sees (framing,
apparent size, screen motion), which the pose discrepancy weighs only weakly: a subject put
on the left third instead of the centre is a ~8 degree rotation, 1 - cos = 0.01
(docs/training.md).

L_motion (ours, weight ``motion``, 0 = off): the camera's change since frame 0 in the units
the inspector reads a movement in: the position offset error over the camera-subject
distance at frame 0, plus the angle of the rotation-offset error in radians, plus the
log-focal offset error. The paper's discrepancy is nearly blind to the small moves that
tell a pan from an arc or a static shot from a drift: its rotation term grows with the
square of the angle (0.1 rad costs 0.008), and positions are z-scored (std ~1.4 subject
sizes), so a camera that should stand still and drifts 3% of a 2-size distance costs 0.04
(docs/training.md "L_motion"). This term is linear near zero, so it pulls a standing
camera to a stop and a turn to its angle.

L_size (ours, weight ``size``, 0 = off): the apparent size the inspector reads a shot size
from. For every shot size's region of interest (a box between the ABox and the VBox,
``language.meaning.SHOT_ROI``) and every frame, |log occupancy through the predicted camera
- log occupancy through the true one|, averaged over the (frame, size) pairs the true
camera sees whole. Sizes are told apart by ratios (a medium close-up and a medium shot of
a subject whose ABox is nearly its VBox differ by a few percent), so the error is taken
in log, linear near zero, and at every distance alike: the pose discrepancy weighs a 10%
distance error of a close-up 0.05 subject sizes, and L_screen's points leave the frame
(clamped) in a close-up (docs/training.md "Why L_size").
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F

from lenscraft.geometry.lens import BOX_CORNER_SIGNS, DEFAULT_FOCAL_MM, DEFAULT_SENSOR_MM
from lenscraft.language.meaning import SHOT_ROI
from lenscraft.model.discrepancy import discrepancy, features_to_pose, relative
from lenscraft.model.network import LensCraftNet
from lenscraft.model.phrases import PhraseTable
from lenscraft.model.schedules import add_noise, sample_visible


@dataclass(frozen=True)
class LossWeights:
    init: float = 1.0
    rel: float = 8.0  # α
    speed: float = 20.0  # β
    clip: float = 50.0  # γ
    cycle: float = 5.0  # λ
    feat: float = 0.0  # not in the paper: MSE of normalized camera features (docs/training.md)
    screen: float = 0.0  # not in the paper: L_screen, subject points on screen (docs/training.md)
    motion: float = 0.0  # not in the paper: L_motion, change since frame 0 in inspector units
    size: float = 0.0  # not in the paper: L_size, log occupancy of every shot size's ROI

    def total(self, losses: dict, terms=None) -> torch.Tensor:
        """Weighted sum of ``losses`` over ``terms`` (default: every term)."""
        return sum(getattr(self, k) * losses[k] for k in (terms or ALL_TERMS))


#: Every loss term, and those that judge the generated camera (validation: L_clip and
#: L_cycle there only ask the encoder to read a fully masked track).
ALL_TERMS = ("init", "rel", "speed", "clip", "cycle", "feat", "screen", "motion", "size")
GENERATION_TERMS = ("init", "rel", "speed", "feat", "screen", "motion", "size")


def _masked_mean(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    mask = mask.to(x.dtype)
    return (x * mask).sum() / mask.sum().clamp(min=1.0)


def pose_losses(pred: torch.Tensor, target: torch.Tensor, frame_valid: torch.Tensor, rotation: str):
    """L_init, L_rel, L_speed of camera features pred, target (B, T, C); frame_valid (B, T)."""
    p, m, f = features_to_pose(pred.float(), rotation)
    q, n, g = features_to_pose(target.float(), rotation)
    init = discrepancy(p[:, 0], m[:, 0], f[:, 0], q[:, 0], n[:, 0], g[:, 0]).mean()
    rel = discrepancy(*relative(p, m, f, 0), *relative(q, n, g, 0))
    speed = discrepancy(*relative(p, m, f, None), *relative(q, n, g, None))
    both = frame_valid[:, 1:] & frame_valid[:, :-1]
    return init, _masked_mean(rel, frame_valid[:, 1:]), _masked_mean(speed, both)


#: Projections are clamped to this many NDC units (a point near the camera plane).
NDC_CLAMP = 3.0


def subject_points(subject: torch.Tensor, vbox: torch.Tensor, norm: dict) -> torch.Tensor:
    """Normalized subject (B, T, 5) and VBox (B, 9) features -> (B, T, 4, 3) canonical
    points: bottom, centre and top of the subject's vertical axis, and the centre of its
    attention box (ABox: the face of a person, what a close-up frames)."""
    centre = subject[..., :3] * norm["subject_std"][:3] + norm["subject_mean"][:3]
    box = vbox * norm["vbox_std"] + norm["vbox_mean"]  # size (3), ABox offset (3), ABox size (3)
    up = torch.zeros(centre.shape[:2] + (3, 3), dtype=centre.dtype, device=centre.device)
    up[..., 1] = torch.tensor([-0.5, 0.0, 0.5], dtype=centre.dtype, device=centre.device)
    axis = centre[..., None, :] + up * box[:, None, None, 1:2]
    # ABox offset is in the subject's own frame: turn it by the heading (yaw_matrix convention)
    sin, cos = subject[..., 3], subject[..., 4]  # heading channels are not normalized
    ox, oy, oz = box[:, None, 3], box[:, None, 4], box[:, None, 5]
    abox = centre + torch.stack([cos * ox + sin * oz, oy.expand_as(cos), -sin * ox + cos * oz], -1)
    return torch.cat([axis, abox[..., None, :]], dim=-2)


def _camera_view(camera: torch.Tensor, points: torch.Tensor, norm: dict, rotation: str):
    """Unclamped NDC (B, T, P, 2) and depth (B, T, P) of canonical points (B, T, P, 3) seen
    by cameras with normalized features (B, T, C); the camera looks down -Z
    (geometry/lens.py ``project``). Depth is clamped at 1e-2 for the division only."""
    p, m, logf = features_to_pose(camera.float(), rotation)
    p = p * norm["camera_std"][:3] + norm["camera_mean"][:3]
    focal = DEFAULT_FOCAL_MM * torch.exp(logf * norm["camera_std"][-1] + norm["camera_mean"][-1])
    local = torch.einsum("btji,btpj->btpi", m, points - p[..., None, :])  # camera_from_canonical
    depth = -local[..., 2]
    half = torch.tensor([DEFAULT_SENSOR_MM[0] / 2, DEFAULT_SENSOR_MM[1] / 2], device=camera.device)
    ndc = local[..., :2] / depth.clamp(min=1e-2)[..., None] * focal[..., None, None] / half
    return ndc, depth


def screen_positions(camera: torch.Tensor, points: torch.Tensor, norm: dict, rotation: str) -> torch.Tensor:
    """NDC (B, T, P, 2) of canonical points (B, T, P, 3) seen by cameras with normalized
    features (B, T, C), clamped to +-NDC_CLAMP; the camera looks down -Z."""
    return _camera_view(camera, points, norm, rotation)[0].clamp(-NDC_CLAMP, NDC_CLAMP)


def screen_loss(pred, target, subject, vbox, frame_valid, norm: dict, rotation: str) -> torch.Tensor:
    """L_screen: mean NDC distance between the subject points seen by pred and by target."""
    pts = subject_points(subject.float(), vbox.float(), norm)
    d = torch.linalg.norm(screen_positions(pred, pts, norm, rotation)
                          - screen_positions(target, pts, norm, rotation), dim=-1).mean(-1)  # (B, T)
    return _masked_mean(d, frame_valid)


def motion_loss(pred, target, subject, frame_valid, norm: dict, rotation: str) -> torch.Tensor:
    """L_motion: error of each frame's change since frame 0, (position offset / camera-subject
    distance at frame 0) + (rotation offset angle, radians) + |log-focal offset|, averaged
    over frames 1..T-1 that are valid."""
    p, m, f = features_to_pose(pred.float(), rotation)
    q, n, g = features_to_pose(target.float(), rotation)
    std, mean = norm["camera_std"], norm["camera_mean"]
    p, q = p * std[:3] + mean[:3], q * std[:3] + mean[:3]  # canonical units (subject sizes)
    centre0 = subject[:, 0, :3].float() * norm["subject_std"][:3] + norm["subject_mean"][:3]
    d0 = torch.linalg.norm(q[:, 0] - centre0, dim=-1).clamp(min=1e-2)  # (B,)
    dp = (p[:, 1:] - p[:, :1]) - (q[:, 1:] - q[:, :1])
    move = torch.sqrt((dp ** 2).sum(-1) + 1e-12) / d0[:, None]
    rel_p = m[:, :1].transpose(-1, -2) @ m[:, 1:]
    rel_q = n[:, :1].transpose(-1, -2) @ n[:, 1:]
    # ||A - B||_F^2 = 8 sin^2(angle / 2): its square root over 2 is the angle near zero
    turn = torch.sqrt(((rel_p - rel_q) ** 2).sum((-1, -2)) / 2.0 + 1e-12)
    zoom = (((f[:, 1:] - f[:, :1]) - (g[:, 1:] - g[:, :1])) * std[-1]).abs()
    return _masked_mean(move + turn + zoom, frame_valid[:, 1:])


def roi_corners(subject: torch.Tensor, vbox: torch.Tensor, norm: dict) -> torch.Tensor:
    """(B, T, K, 8, 3) canonical corners of every shot size's region of interest
    (K = len(SHOT_SIZES); ``language.meaning.SHOT_ROI``: offset (1 - f) ABox offset, size
    (1 - f) ABox size + f VBox size), turned by the subject's heading, as the inspector
    builds them (inspect/frames.py ``SubjectArrays.roi``)."""
    f = torch.tensor([v[0] for v in SHOT_ROI.values()], dtype=torch.float32, device=subject.device)
    centre = subject[..., :3].float() * norm["subject_std"][:3] + norm["subject_mean"][:3]  # (B, T, 3)
    box = vbox.float() * norm["vbox_std"] + norm["vbox_mean"]
    size, abox_offset, abox_size = box[:, :3], box[:, 3:6], box[:, 6:9]
    offset = (1.0 - f)[None, :, None] * abox_offset[:, None]  # (B, K, 3) subject frame
    half = ((1.0 - f)[None, :, None] * abox_size[:, None] + f[None, :, None] * size[:, None]) / 2
    signs = torch.tensor(BOX_CORNER_SIGNS, dtype=torch.float32, device=subject.device)  # (8, 3)
    local = offset[:, :, None] + signs * half[:, :, None]  # (B, K, 8, 3)
    sin, cos = subject[..., 3].float(), subject[..., 4].float()  # (B, T), heading channels
    sin, cos = sin[:, :, None, None], cos[:, :, None, None]
    x, y, z = local[:, None, ..., 0], local[:, None, ..., 1], local[:, None, ..., 2]
    turned = torch.stack([cos * x + sin * z, y.expand_as(cos * x), -sin * x + cos * z], -1)
    return centre[:, :, None, None, :] + turned  # (B, T, K, 8, 3)


def roi_occupancy(camera: torch.Tensor, corners: torch.Tensor, norm: dict, rotation: str):
    """Occupancy (B, T, K) of ROI corners (B, T, K, 8, 3) through cameras (B, T, C): the
    larger of the projected box's width and height as a fraction of the frame
    (geometry/lens.py ``occupancy``), with NDC clamped to +-NDC_CLAMP; and (B, T, K) True
    where the ROI is seen whole (every corner in front and inside the clamp)."""
    b, t, k = corners.shape[:3]
    ndc, depth = _camera_view(camera, corners.reshape(b, t, k * 8, 3), norm, rotation)
    ndc, depth = ndc.reshape(b, t, k, 8, 2), depth.reshape(b, t, k, 8)
    whole = (depth > 1e-2).all(-1) & (ndc.abs() < NDC_CLAMP).all(-1).all(-1)
    ndc = ndc.clamp(-NDC_CLAMP, NDC_CLAMP)
    ext = ndc.amax(-2) - ndc.amin(-2)  # (B, T, K, 2)
    return ext.amax(-1) / 2.0, whole


def size_loss(pred, target, subject, vbox, frame_valid, norm: dict, rotation: str) -> torch.Tensor:
    """L_size: mean |log occupancy (pred) - log occupancy (target)| of every shot size's ROI,
    over the valid frames' ROIs that the target camera sees whole."""
    corners = roi_corners(subject, vbox, norm)
    occ_p, _ = roi_occupancy(pred, corners, norm, rotation)
    occ_t, whole = roi_occupancy(target, corners, norm, rotation)
    err = (torch.log(occ_p.clamp(min=1e-4)) - torch.log(occ_t.clamp(min=1e-4))).abs()
    return _masked_mean(err, whole & frame_valid[..., None])


def cosine_loss(a: torch.Tensor, b: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    """Mean of 1 - cos over the last axis (…, E), restricted to ``mask`` (…) if given."""
    d = 1.0 - F.cosine_similarity(a.float(), b.float(), dim=-1)
    return d.mean() if mask is None else _masked_mean(d, mask)


def objective(net: LensCraftNet, phrases: PhraseTable, batch: dict, *, teacher: float,
              mask_ratio: float, noise: float, weights: LossWeights = LossWeights(),
              generator=None, norm: dict | None = None) -> dict[str, torch.Tensor]:
    """One training forward pass. ``batch``: camera (B, T, C), subject (B, T, 5), vbox (B, 9),
    frame_valid (B, T) bool, codes (B, F) long (-1 missing): the resolved fields, targets of
    the encoder; asked (B, 10) long, optional: the high-level fields as the description gave
    them (missing -> the field's mean embedding), the decoder's text; segments (B, S,
    SEG_DIM) and seg_valid (B, S), for v2 weights (``model/condition.py``). ``teacher`` is the
    teacher-forcing ratio: the decoder gets ``teacher * text + (1 - teacher) * encoder token``
    (both unit vectors in text space). ``norm``: the feature normalization as tensors
    (``Normalization.tensors()``), needed by L_screen. Returns every loss and their weighted
    sum under "loss"."""
    cfg = net.cfg
    camera, valid = batch["camera"], batch["frame_valid"]
    visible = sample_visible(valid, mask_ratio, generator)
    tokens = net.encode(add_noise(camera, visible, noise, generator), batch["subject"],
                        batch["vbox"], visible, valid)  # (B, F, E)
    text, present = phrases.targets(batch["codes"][:, : cfg.n_fields])
    clip = cosine_loss(tokens, text, present)
    high = F.normalize(tokens[:, : cfg.n_high].float(), dim=-1)
    asked = batch.get("asked")
    if asked is None:
        given, given_present = text[:, : cfg.n_high], present[:, : cfg.n_high]
    else:
        given, given_present = phrases.targets(asked)
    cond = teacher * given + (1.0 - teacher) * high
    seg = {k: batch[k] for k in ("segments", "seg_valid") if k in batch}  # v2 weights
    pred = net.decode(cond, batch["subject"], batch["vbox"], valid, given_present, **seg)
    init, rel, speed = pose_losses(pred, camera, valid, cfg.rotation)
    out = {"init": init, "rel": rel, "speed": speed, "clip": clip,
           "feat": _masked_mean(((pred.float() - camera.float()) ** 2).mean(-1), valid)}
    # ours, off by default; each needs the feature normalization, computed only when weighted
    subject, vbox, rot = batch["subject"], batch["vbox"], cfg.rotation
    camera_terms = {
        "screen": lambda: screen_loss(pred, camera, subject, vbox, valid, norm, rot),
        "motion": lambda: motion_loss(pred, camera, subject, valid, norm, rot),
        "size": lambda: size_loss(pred, camera, subject, vbox, valid, norm, rot),
    }
    for name, term in camera_terms.items():
        if getattr(weights, name) > 0:
            if norm is None:
                raise ValueError(f"L_{name} needs the feature normalization (norm=...)")
            out[name] = term()
        else:
            out[name] = torch.zeros((), device=camera.device)
    if weights.cycle > 0:
        re = net.encode(pred, batch["subject"], batch["vbox"], valid, valid)[:, : cfg.n_high]
        out["cycle"] = cosine_loss(re, high.detach())
    else:
        out["cycle"] = torch.zeros((), device=camera.device)
    out["loss"] = weights.total(out)
    return out
