"""Many pinhole cameras that share intrinsics, as arrays (for scoring view candidates).

Scoring ~100 candidate views per turn with one :class:`Camera` object each spends
most of its time building and validating objects; a batch keeps the poses as arrays
and projects for all of them at once. Same model as :meth:`Camera.project`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera


@dataclass
class CameraBatch:
    """``C`` cameras: shared ``K`` and image size, rotations ``R`` (C, 3, 3) and optical
    centres ``t`` (C, 3) in the base frame (OpenCV axes, columns of ``R`` = camera x, y, z)."""

    K: NDArray[np.float64]
    width: int
    height: int
    R: NDArray[np.float64]
    t: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.t)

    @classmethod
    def from_cameras(cls, cams: Sequence[Camera]) -> CameraBatch:
        if not cams:
            raise ValueError("a camera batch needs at least one camera")
        c0 = cams[0]
        if any(c.width != c0.width or c.height != c0.height or not np.allclose(c.K, c0.K) for c in cams):
            raise ValueError("cameras of a batch must share intrinsics and image size")
        R = np.stack([c.T_base_cam[:3, :3] for c in cams])
        t = np.stack([c.T_base_cam[:3, 3] for c in cams])
        return cls(c0.K.copy(), c0.width, c0.height, R, t)

    @classmethod
    def look_at(
        cls, eyes: NDArray[np.float64], target: NDArray[np.float64], width: int, height: int, fovy_deg: float
    ) -> CameraBatch:
        """Cameras at ``eyes`` (C, 3) looking at ``target`` with image up = world up
        (as :meth:`Camera.look_at`; eyes must not lie straight above the target)."""
        z = np.asarray(target, dtype=np.float64) - eyes
        z /= np.linalg.norm(z, axis=1, keepdims=True)
        x = np.cross(z, [0.0, 0.0, 1.0])
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        y = np.cross(z, x)
        f = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2.0)
        K = np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]])
        return cls(K, width, height, np.stack([x, y, z], axis=2), np.asarray(eyes, dtype=np.float64).copy())

    @property
    def forwards(self) -> NDArray[np.float64]:
        """Unit optical axes (C, 3)."""
        return self.R[:, :, 2]

    def resized(self, width: int, height: int) -> CameraBatch:
        K = self.K.copy()
        K[0] *= width / self.width
        K[1] *= height / self.height
        return CameraBatch(K, width, height, self.R, self.t)

    def subset(self, idx: NDArray[np.intp]) -> CameraBatch:
        return CameraBatch(self.K, self.width, self.height, self.R[idx], self.t[idx])

    def project(self, points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(uv, depth)`` of base-frame points (N, 3) in every camera: (C, N, 2), (C, N)."""
        u, v, z = self._uvz(points)
        return np.stack([u, v], axis=-1), z

    def _uvz(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        p = np.asarray(points, dtype=np.float64)
        pc = np.matmul(p[None] - self.t[:, None], self.R)  # row form of R^T (p - t), per camera
        z = pc[..., 2]
        safe = np.where(np.abs(z) < 1e-12, 1e-12, z)
        u = self.K[0, 0] * pc[..., 0] / safe + self.K[0, 2]
        v = self.K[1, 1] * pc[..., 1] / safe + self.K[1, 2]
        return u, v, z

    def pixels(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        """Integer column, row (``-1`` outside the image or behind) and depth: (C, N)."""
        u, v, z = self._uvz(points)
        ok = (z > 1e-3) & (u >= 0) & (u < self.width) & (v >= 0) & (v < self.height)
        return np.where(ok, u, -1).astype(np.int64), np.where(ok, v, -1).astype(np.int64), z

    def camera(self, i: int, name: str) -> Camera:
        """Camera ``i`` as a :class:`Camera`."""
        T = np.eye(4)
        T[:3, :3] = self.R[i]
        T[:3, 3] = self.t[i]
        return Camera(name, self.width, self.height, self.K.copy(), T)
