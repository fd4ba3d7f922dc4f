"""The canonical frame of a shot, the one home of its definition: origin at the subject's
first-frame ground point ``(cx, 0, cz)``, axes turned by its first-frame heading (front =
+Z), lengths divided by the subject's size ``s = max(w, h, d)`` of its VBox. The ground
stays at y = 0, so a camera's height above the ground (what makes a low or a high angle)
is kept. The network's features (``model/representation.py``) and the dataset's
statistics (``dataset/normalization.py``) both use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lenscraft.geometry.rotations import yaw_matrix


@dataclass
class CanonicalFrame:
    """The similarity transform world -> canonical of each sample.

    origin (B, 3) world metres; yaw (B,) radians; scale (B,) metres per canonical unit.
    ``canonical = R(yaw)^T (world - origin) / scale``.
    """

    origin: np.ndarray
    yaw: np.ndarray
    scale: np.ndarray

    @classmethod
    def identity(cls, batch: int) -> "CanonicalFrame":
        return cls(np.zeros((batch, 3)), np.zeros(batch), np.ones(batch))

    @classmethod
    def of_subject(cls, center: np.ndarray, yaw: np.ndarray, size: np.ndarray) -> "CanonicalFrame":
        """From subject ``center`` (B, T, 3), ``yaw`` (B, T) and VBox ``size`` (B, 3)."""
        origin = center[:, 0].copy()
        origin[:, 1] = 0.0
        return cls(origin, yaw[:, 0].copy(), np.max(size, axis=-1))

    def points_to_canonical(self, p: np.ndarray) -> np.ndarray:
        """World points (B, T, 3) -> canonical (B, T, 3)."""
        r = yaw_matrix(self.yaw)  # (B, 3, 3) world_from_canonical rotation
        return np.einsum("bji,btj->bti", r, p - self.origin[:, None]) / self.scale[:, None, None]

    def points_to_world(self, p: np.ndarray) -> np.ndarray:
        """Canonical points (B, T, 3) -> world metres (B, T, 3)."""
        r = yaw_matrix(self.yaw)
        return np.einsum("bij,btj->bti", r, p * self.scale[:, None, None]) + self.origin[:, None]

    def rotations_to_canonical(self, world_from_camera: np.ndarray) -> np.ndarray:
        """(B, T, 3, 3) world_from_camera -> canonical_from_camera."""
        return np.einsum("bji,btjk->btik", yaw_matrix(self.yaw), world_from_camera)

    def rotations_to_world(self, canonical_from_camera: np.ndarray) -> np.ndarray:
        return np.einsum("bij,btjk->btik", yaw_matrix(self.yaw), canonical_from_camera)

    def to_dict(self) -> dict:
        return {"origin": self.origin, "yaw": self.yaw, "scale": self.scale}
