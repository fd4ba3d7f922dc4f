"""E.T.'s own per-frame camera translation tags (REFERENCE.md §4), so that our readings
compare with the E.T. dataset's captions.

E.T. (the-exceptional-trajectories, ``src/processing/segmentation.py``) tags every pair of
consecutive poses with one of 27 translation patterns:

1. the camera-frame translation velocity, fps x the relative pose's translation, in
   OpenCV camera axes (x right, y down, z forward);
2. an axis counts where |v| > ``STATIC_THRESHOLD``; of several counting axes, one is
   dropped when (|strongest| - |it|) / |strongest| > ``DIFF_THRESHOLD``;
3. the signs of the kept axes index ``PATTERNS`` = ``product([0, 1, -1], repeat=3)``;
4. a mode filter over ``SMOOTH_WINDOW`` frames, then chunks shorter than
   ``MIN_CHUNK`` frames are merged into their longer neighbour (shortest first).

Rotations are not tagged (E.T. judged its SLAHMR rotations unreliable). E.T. runs at 25
fps; the thresholds are in its world units per second.

>>> import numpy as np
>>> pos = np.stack([np.linspace(0, 2.0, 26), np.zeros(26), np.zeros(26)], -1)[None]
>>> rot = np.tile([0.0, 0.0, 0.0, 1.0], (1, 26, 1))          # looking down -Z, right = +X
>>> names(et_tags(pos, rot, 25.0))[0][:2]
['trucking_right', 'trucking_right']
"""

from __future__ import annotations

from itertools import product

import numpy as np

from lenscraft.geometry.rotations import quat_to_matrix

STATIC_THRESHOLD = 0.02
DIFF_THRESHOLD = 0.4
SMOOTH_WINDOW = 56
MIN_CHUNK = 25
ET_FPS = 25.0

#: the 27 sign patterns over OpenCV camera (x, y, z), in E.T.'s order
PATTERNS = np.array(list(product([0, 1, -1], repeat=3)), int)
_AXIS_WORDS = ({1: "trucking_right", -1: "trucking_left"},
               {1: "boom_bottom", -1: "boom_top"},
               {1: "push_in", -1: "pull_out"})
#: pattern index -> E.T.'s name ("static", "push_in", "trucking_right-push_in", ...)
PATTERN_NAMES = tuple(
    "-".join(_AXIS_WORDS[a][int(s)] for a, s in enumerate(p) if s) or "static" for p in PATTERNS)


def camera_velocity(position, rotation, fps) -> np.ndarray:
    """Camera-frame translation velocity (B, T-1, 3) in OpenCV axes of B paths
    (position (B, T, 3), world_from_camera quaternions (B, T, 4) in our +Y-up axes)."""
    world_from_cam = quat_to_matrix(np.asarray(rotation, float))
    step = np.diff(np.asarray(position, float), axis=1)
    local = np.einsum("btji,btj->bti", world_from_cam[:, :-1], step) * fps  # OpenGL camera
    return local * np.array([1.0, -1.0, -1.0])  # -> OpenCV: y down, z forward


def raw_tags(velocity) -> np.ndarray:
    """Pattern index (B, N) of each velocity (B, N, 3), before smoothing."""
    mag = np.abs(velocity)
    valid = mag > STATIC_THRESHOLD
    strongest = np.where(valid, mag, 0.0).max(-1, keepdims=True)
    weak = (strongest - mag) / np.maximum(strongest, 1e-300) > DIFF_THRESHOLD
    keep = valid & ~weak
    signs = (np.sign(velocity) * keep).astype(int)
    # index in product([0, 1, -1], repeat=3): digit 0 -> 0, +1 -> 1, -1 -> 2, x most significant
    digit = np.where(signs < 0, 2, signs)
    return digit[..., 0] * 9 + digit[..., 1] * 3 + digit[..., 2]


def mode_filter(tags, window: int = SMOOTH_WINDOW) -> np.ndarray:
    """Sliding mode (B, N) over frames i - window//2 .. i + window//2 (clipped at the ends);
    ties go to the smallest index, as torch.mode's do."""
    b, n = tags.shape
    onehot = np.zeros((b, n + 1, len(PATTERNS)), np.int32)
    np.put_along_axis(onehot[:, 1:], tags[..., None], 1, -1)
    cum = np.cumsum(onehot, 1)
    half = window // 2
    i = np.arange(n)
    lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, n)
    return np.argmax(cum[:, hi] - cum[:, lo], -1)


def merge_short_chunks(tags, min_chunk: int = MIN_CHUNK) -> np.ndarray:
    """Merge runs shorter than ``min_chunk`` into their longer neighbour, shortest first.
    A loop over each shot's runs (a handful), not over frames."""
    out = np.array(tags, copy=True)
    for row in out:
        while True:
            edges = np.flatnonzero(np.diff(row)) + 1
            starts = np.concatenate([[0], edges])
            ends = np.concatenate([edges, [len(row)]])
            if len(starts) == 1:
                break
            lengths = ends - starts
            k = int(np.argmin(lengths))
            if lengths[k] >= min_chunk:
                break
            left = lengths[k - 1] if k > 0 else -1
            right = lengths[k + 1] if k + 1 < len(starts) else -1
            row[starts[k]:ends[k]] = row[starts[k - 1]] if left >= right else row[starts[k + 1]]
    return out


def et_tags(position, rotation, fps: float = ET_FPS) -> np.ndarray:
    """E.T.'s 27-class translation tags (B, T-1) of B camera paths (position (B, T, 3),
    rotation (B, T, 4)); indices into ``PATTERNS`` / ``PATTERN_NAMES``."""
    tags = raw_tags(camera_velocity(position, rotation, fps))
    return merge_short_chunks(mode_filter(tags))


def names(tags) -> list[list[str]]:
    """Tag indices (B, N) -> E.T.'s names."""
    return [[PATTERN_NAMES[int(t)] for t in row] for row in np.atleast_2d(tags)]


def runs(tags) -> list[tuple[int, int, str]]:
    """One shot's tags (N,) -> [(first pair, last pair, name), ...]."""
    tags = np.asarray(tags)
    edges = np.flatnonzero(np.diff(tags)) + 1
    starts = np.concatenate([[0], edges]).astype(int)
    ends = np.concatenate([edges, [len(tags)]]).astype(int) - 1
    return [(int(s), int(e), PATTERN_NAMES[int(tags[s])]) for s, e in zip(starts, ends)]
