"""Fast bulk projection for rendering (same model as :meth:`Camera.project`).

NumPy's ``(N, 3) @ (3, 3)`` goes through a slow path on this kind of machine
(~20 ms for 150k points); ``einsum`` computes the same product about 4x faster. The
camera math itself stays in :mod:`waa.world.camera`; tests compare the two.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera


def project_points(camera: Camera, points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(uv, depth)`` of base-frame points (N, 3), as :meth:`Camera.project` returns them."""
    R, t = camera.T_base_cam[:3, :3], camera.T_base_cam[:3, 3]
    pc = np.einsum("ni,ij->nj", np.asarray(points, dtype=np.float64) - t, R)
    z = pc[:, 2]
    safe = np.where(np.abs(z) < 1e-12, 1e-12, z)
    K = camera.K
    uv = np.empty((len(pc), 2))
    uv[:, 0] = K[0, 0] * pc[:, 0] / safe + K[0, 2]
    uv[:, 1] = K[1, 1] * pc[:, 1] / safe + K[1, 2]
    return uv, z
