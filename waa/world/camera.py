"""Pinhole camera: the one place where projection math lives.

Conventions (OpenCV): camera frame x right, y down, z forward. Pixel ``(u, v)`` has
``u`` along image columns and ``v`` along rows, origin at the top-left corner of the
top-left pixel, so the centre of pixel ``(i, j)`` (row ``i``, column ``j``) is
``(j + 0.5, i + 0.5)``. Depth is the metric z distance along the optical axis (not the
ray length).

Extrinsics are the camera pose in the robot base frame, ``T_base_cam``: a point
``p_cam`` in the camera frame maps to ``p_base = R @ p_cam + t``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def _as_points(x: ArrayLike, dim: int) -> tuple[FloatArray, bool]:
    arr = np.asarray(x, dtype=np.float64)
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.shape[-1] != dim:
        raise ValueError(f"expected points with {dim} coordinates, got shape {np.shape(x)}")
    return arr, single


@dataclass(frozen=True)
class Camera:
    """A calibrated pinhole camera.

    Attributes:
        name: Camera name (a scene camera such as ``agentview`` or a virtual one).
        width: Image width in pixels.
        height: Image height in pixels.
        K: 3x3 intrinsic matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``.
        T_base_cam: 4x4 pose of the camera in the robot base frame.
    """

    name: str
    width: int
    height: int
    K: FloatArray
    T_base_cam: FloatArray

    def __post_init__(self) -> None:
        K = np.asarray(self.K, dtype=np.float64)
        T = np.asarray(self.T_base_cam, dtype=np.float64)
        if K.shape != (3, 3) or T.shape != (4, 4):
            raise ValueError("K must be 3x3 and T_base_cam 4x4")
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"image size must be positive, got {self.width}x{self.height}")
        R = T[:3, :3]
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise ValueError("T_base_cam rotation is not a proper rotation matrix")
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "T_base_cam", T)

    # ------------------------------------------------------------------ builders
    @classmethod
    def from_fovy(cls, name: str, width: int, height: int, fovy_deg: float, T_base_cam: ArrayLike) -> Camera:
        """Square-pixel camera with vertical field of view ``fovy_deg``.

        ``f = (H / 2) / tan(fovy / 2)``, principal point at the image centre.
        """
        f = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2.0)
        K = np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]])
        return cls(name, width, height, K, np.asarray(T_base_cam, dtype=np.float64))

    @classmethod
    def look_at(
        cls,
        name: str,
        eye: ArrayLike,
        target: ArrayLike,
        width: int,
        height: int,
        fovy_deg: float,
        up: ArrayLike = (0.0, 0.0, 1.0),
    ) -> Camera:
        """Camera at ``eye`` (base frame) whose optical axis passes through ``target``."""
        eye = np.asarray(eye, dtype=np.float64)
        z = np.asarray(target, dtype=np.float64) - eye
        z /= np.linalg.norm(z)
        up = np.asarray(up, dtype=np.float64)
        if abs(np.dot(z, up / np.linalg.norm(up))) > 0.999:
            up = np.array([1.0, 0.0, 0.0])  # looking straight along `up`: pick another
        x = np.cross(z, up)  # image right
        x /= np.linalg.norm(x)
        y = np.cross(z, x)  # image down
        T = np.eye(4)
        T[:3, :3] = np.column_stack([x, y, z])
        T[:3, 3] = eye
        return cls.from_fovy(name, width, height, fovy_deg, T)

    def resized(self, width: int, height: int) -> Camera:
        """Same pose and field of view at another resolution."""
        sx, sy = width / self.width, height / self.height
        K = self.K.copy()
        K[0] *= sx
        K[1] *= sy
        return Camera(self.name, width, height, K, self.T_base_cam)

    # ------------------------------------------------------------------ properties
    @property
    def position(self) -> FloatArray:
        """Optical centre in the base frame."""
        return self.T_base_cam[:3, 3].copy()

    @property
    def forward(self) -> FloatArray:
        """Unit optical axis (camera +z) in the base frame."""
        return self.T_base_cam[:3, 2].copy()

    @property
    def fovy_deg(self) -> float:
        return float(np.rad2deg(2.0 * np.arctan(0.5 * self.height / self.K[1, 1])))

    # ------------------------------------------------------------------ projection
    def to_camera(self, points_base: ArrayLike) -> FloatArray:
        """Base-frame points (N, 3) to camera-frame points (N, 3)."""
        p, single = _as_points(points_base, 3)
        R, t = self.T_base_cam[:3, :3], self.T_base_cam[:3, 3]
        out = (p - t) @ R
        return out[0] if single else out

    def project(self, points_base: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Project base-frame points to pixels.

        ``[u, v, 1]^T ~ K (R^T (p - t))``.

        Returns:
            ``(uv, depth)``: pixel coordinates (N, 2) and camera-frame z (N,). Points
            behind the camera get ``depth <= 0``; their ``uv`` is meaningless.
        """
        p, single = _as_points(points_base, 3)
        pc = np.atleast_2d(self.to_camera(p))
        z = pc[:, 2]
        safe = np.where(np.abs(z) < 1e-12, 1e-12, z)
        u = self.K[0, 0] * pc[:, 0] / safe + self.K[0, 2]
        v = self.K[1, 1] * pc[:, 1] / safe + self.K[1, 2]
        uv = np.column_stack([u, v])
        return (uv[0], z[0]) if single else (uv, z)

    def in_image(self, uv: ArrayLike) -> NDArray[np.bool_]:
        """Whether pixel coordinates fall inside the image."""
        uv, _ = _as_points(uv, 2)
        return (uv[:, 0] >= 0) & (uv[:, 0] < self.width) & (uv[:, 1] >= 0) & (uv[:, 1] < self.height)

    def rays(self, uv: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Rays through pixels: ``(origins, unit directions)`` in the base frame."""
        uv, single = _as_points(uv, 2)
        d_cam = np.column_stack(
            [
                (uv[:, 0] - self.K[0, 2]) / self.K[0, 0],
                (uv[:, 1] - self.K[1, 2]) / self.K[1, 1],
                np.ones(len(uv)),
            ]
        )
        d = d_cam @ self.T_base_cam[:3, :3].T
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        o = np.broadcast_to(self.position, d.shape).copy()
        return (o[0], d[0]) if single else (o, d)

    def unproject(self, uv: ArrayLike, depth: ArrayLike) -> FloatArray:
        """Lift pixels with metric z-depth to base-frame points (N, 3)."""
        uv, single = _as_points(uv, 2)
        z = np.broadcast_to(np.asarray(depth, dtype=np.float64).reshape(-1), (len(uv),))
        pc = np.column_stack(
            [
                (uv[:, 0] - self.K[0, 2]) / self.K[0, 0] * z,
                (uv[:, 1] - self.K[1, 2]) / self.K[1, 1] * z,
                z,
            ]
        )
        p = pc @ self.T_base_cam[:3, :3].T + self.T_base_cam[:3, 3]
        return p[0] if single else p

    def unproject_depth(self, depth: ArrayLike, stride: int = 1) -> tuple[FloatArray, NDArray[np.intp]]:
        """Lift a whole depth image (H, W) to base-frame points.

        Returns:
            ``(points, pixel_index)``: points (M, 3) for pixels with finite positive
            depth, and their flat indices ``row * W + col`` into the image.
        """
        depth = np.asarray(depth, dtype=np.float64)
        if depth.shape != (self.height, self.width):
            raise ValueError(f"depth shape {depth.shape} != camera size {(self.height, self.width)}")
        rows, cols = np.mgrid[0 : self.height : stride, 0 : self.width : stride]
        rows, cols = rows.ravel(), cols.ravel()
        z = depth[rows, cols]
        ok = np.isfinite(z) & (z > 0)
        rows, cols, z = rows[ok], cols[ok], z[ok]
        uv = np.column_stack([cols + 0.5, rows + 0.5])
        return self.unproject(uv, z), rows * self.width + cols

    # ------------------------------------------------------------------ io
    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "width": self.width,
            "height": self.height,
            "K": self.K.tolist(),
            "T_base_cam": self.T_base_cam.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> Camera:
        return cls(d["name"], int(d["width"]), int(d["height"]), np.array(d["K"]), np.array(d["T_base_cam"]))


# Fast bulk projection for rendering (the same model as Camera.project): NumPy's ``(N, 3) @ (3, 3)``
# takes a slow path on this kind of machine (~20 ms for 150k points); ``einsum`` computes the same
# product about 4x faster. In single precision (``float32=True``, plenty for pixels: 0.1 mm at 3 m)
# the transposed product ``R^T P^T`` is one BLAS call, ~5x faster again. tests/world compare the two.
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
