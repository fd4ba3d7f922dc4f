"""Camera style: a seeded noise layer over a planned path (``meaning.STYLE``, DESIGN.md §6).

Each style is band-limited noise — white noise filtered to the style's band, per
channel — added to the camera's orientation
(turns about its own Y, X and, at half the amplitude, Z axes) and position. The angular
RMS is ``STYLE[s]["rot"]`` times the vertical field of view of each frame, so a close-up
shakes as much on screen as a wide shot; the position RMS is ``STYLE[s]["pos"]`` times the
camera's distance to the pivot. ``locked`` adds nothing.

Shapes: B shots, T frames.
"""

from __future__ import annotations

import numpy as np

from lenscraft.language import meaning as M
from lenscraft.language import vocabulary as V
from lenscraft.simulate.framing import SENSOR
from lenscraft.simulate.moves import turn_local

#: channels: yaw, pitch, roll (rotation), then x, y, z (position)
N_CHANNELS = 6


def style_noise(styles, t_n: int, fps: float, rng: np.random.Generator) -> np.ndarray:
    """Unit-RMS band-limited noise (B, T, 6) for style codes ``styles`` (B, T) (a frame's
    own style picks its band; locked frames get 0): white noise filtered to the band in
    the frequency domain (flat between its edges), per channel, normalized to unit RMS."""
    b = styles.shape[0]
    out = np.zeros((b, t_n, N_CHANNELS))
    n_fft = max(2 * t_n, 64)  # padded so that short shots still resolve the lowest band
    freq = np.fft.rfftfreq(n_fft, 1.0 / fps)
    for code, name in enumerate(V.STYLES):
        lo, hi = M.STYLE[name]["band_hz"]
        mask = styles == code
        if hi <= 0 or not mask.any():
            continue
        rows = np.flatnonzero(mask.any(1))
        band = (freq >= lo) & (freq <= hi)
        if not band.any():  # a band above Nyquist: its nearest frequency
            band[np.argmin(np.abs(freq - lo))] = True
        spec = rng.standard_normal((len(rows), N_CHANNELS, len(freq))) \
            + 1j * rng.standard_normal((len(rows), N_CHANNELS, len(freq)))
        noise = np.fft.irfft(spec * band, n=n_fft, axis=-1)[..., :t_n]
        noise /= np.sqrt(np.mean(noise**2, axis=-1, keepdims=True)) + 1e-300
        out[rows] = np.where(mask[rows, :, None], noise.transpose(0, 2, 1), out[rows])
    return out


def add_style(position, rotation, focal_mm, styles, pivot, fps: float, rng: np.random.Generator):
    """Positions (B, T, 3) and world_from_camera matrices (B, T, 3, 3) with each frame's
    style noise added; ``styles`` (B, T) codes into ``vocabulary.STYLES``, ``pivot`` (B, T, 3)
    the point filmed (the position noise scales with the distance to it)."""
    if not np.any(styles > 0):
        return position, rotation
    b, t_n = styles.shape
    noise = style_noise(styles, t_n, fps, rng)
    rot_amp = np.array([M.STYLE[s]["rot"] for s in V.STYLES])[styles]
    pos_amp = np.array([M.STYLE[s]["pos"] for s in V.STYLES])[styles]
    vfov = 2.0 * np.arctan(SENSOR[1] / (2.0 * focal_mm))
    ang = (rot_amp * vfov)[..., None] * noise[..., :3]
    rot = turn_local(turn_local(turn_local(rotation, ang[..., 0], 1), ang[..., 1], 0),
                     0.5 * ang[..., 2], 2)
    dist = np.linalg.norm(position - pivot, axis=-1)
    pos = position + (pos_amp * dist)[..., None] * noise[..., 3:] / np.sqrt(3.0)
    return pos, rot
