"""Fast bulk projection for rendering (same model as :meth:`Camera.project`).

NumPy's ``(N, 3) @ (3, 3)`` goes through a slow path on this kind of machine
(~20 ms for 150k points); ``einsum`` computes the same product about 4x faster. In
single precision (``float32=True``, plenty for pixels: 0.1 mm at 3 m) the transposed
product ``R^T P^T`` is one BLAS call, ~5x faster again. The camera math itself stays in
:mod:`waa.world.camera`; tests compare the two.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera


def project_points(
    camera: Camera, points: NDArray[np.float64], float32: bool = False
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(uv, depth)`` of base-frame points (N, 3), as :meth:`Camera.project` returns them."""
    if float32:  # (3, 3) @ (3, N) is one BLAS call on rows that stay contiguous
        R = camera.T_base_cam[:3, :3].T.astype(np.float32)
        t = (R @ camera.T_base_cam[:3, 3].astype(np.float32))[:, None]
        x, y, z = R @ np.asarray(points, dtype=np.float32).T - t
        safe = np.where(np.abs(z) < 1e-12, np.float32(1e-12), z)
        K = camera.K.astype(np.float32)
        return np.stack([K[0, 0] * x / safe + K[0, 2], K[1, 1] * y / safe + K[1, 2]], axis=1), z
    R, t = camera.T_base_cam[:3, :3], camera.T_base_cam[:3, 3]
    pc = np.einsum("ni,ij->nj", np.asarray(points, dtype=np.float64) - t, R)
    z = pc[:, 2]
    safe = np.where(np.abs(z) < 1e-12, 1e-12, z)
    K = camera.K
    uv = np.empty((len(pc), 2))
    uv[:, 0] = K[0, 0] * pc[:, 0] / safe + K[0, 2]
    uv[:, 1] = K[1, 1] * pc[:, 1] / safe + K[1, 2]
    return uv, z
