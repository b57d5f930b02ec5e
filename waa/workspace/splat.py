"""Z-buffered splat rendering of a labelled point cloud through any calibrated camera.

Each point covers a square of ``s`` pixels, ``s = clip(ceil(k f v / z_med), s_min, s_max)``
for focal length ``f``, voxel size ``v`` and the median depth ``z_med`` of the points
in view, so the framed surfaces stay closed. The nearest fragment wins each pixel; the panel keeps that fragment's depth
and label, which is what drags and overlays read back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import minimum_filter

from waa.perception.labels import PointLabel
from waa.workspace.projection import project_points
from waa.world.camera import Camera

BACKGROUND = (38, 40, 46)


@dataclass
class PanelRender:
    """A rendered view: colour (H, W, 3) uint8, metric z-depth (H, W) float32 (``inf``
    where empty) and the :class:`PointLabel` per pixel (H, W) int8 (``-1`` empty);
    ``label`` is ``None`` for images taken from a camera rather than the cloud."""

    camera: Camera
    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    label: NDArray[np.int8] | None


@dataclass(frozen=True)
class SplatConfig:
    """Splat sizing: ``scale`` x the projected voxel at the median depth of the points
    in view, between ``min_size`` and ``max_size`` pixels."""

    voxel: float = 0.003
    scale: float = 1.6
    min_size: int = 1
    max_size: int = 7

    def __post_init__(self) -> None:
        if self.voxel <= 0 or self.scale <= 0 or not 1 <= self.min_size <= self.max_size:
            raise ValueError("voxel and scale must be positive and 1 <= min_size <= max_size")


_INDEX_BITS = 32  # low bits of a z-buffer key: the point index; high bits: depth in 0.1 mm


def zbuffer_splat(
    camera: Camera,
    points: NDArray[np.float64],
    config: SplatConfig | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.intp]]:
    """Nearest square splat per pixel.

    Each point first lands on its own pixel, keyed ``depth * 2^32 + index`` so one
    integer minimum keeps the nearest point and knows which it is; a minimum filter
    of the splat size then spreads every key over its square, which is exactly a
    z-buffered square splat of that size. The size follows from the median depth of
    the points in view (the Contact views frame one neighbourhood, so depths are
    close).

    Returns:
        ``(depth, winner)``: depth (H, W) (``inf`` where empty) and the index of the
        point that won each pixel (H, W) (``-1`` where empty).
    """
    cfg = config or SplatConfig()
    W, H = camera.width, camera.height
    empty = np.int64(1 << 62)  # exactly representable as a float (scipy passes cval as one)
    keys = np.full(H * W, empty, np.int64)
    if len(points):
        uv, z = project_points(camera, points)
        ok = (z > 1e-3) & (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H) & (z < 6.0)
        ids = np.flatnonzero(ok)
        if len(ids):
            zq = np.round(z[ids] * 1e4).astype(np.int64)
            pix = uv[ids, 1].astype(np.int64) * W + uv[ids, 0].astype(np.int64)
            np.minimum.at(keys, pix, (zq << _INDEX_BITS) | ids)
            size = cfg.scale * camera.K[0, 0] * cfg.voxel / float(np.median(z[ids]))
            size = int(np.clip(np.ceil(size), cfg.min_size, cfg.max_size))
            if size > 1:
                keys = minimum_filter(keys.reshape(H, W), size=size, mode="constant", cval=empty).ravel()
    hit = keys != empty
    winner = np.full(H * W, -1, np.intp)
    winner[hit] = keys[hit] & ((1 << _INDEX_BITS) - 1)
    depth = np.full(H * W, np.inf, np.float32)
    depth[hit] = (keys[hit] >> _INDEX_BITS) * 1e-4
    return depth.reshape(H, W), winner.reshape(H, W)


def render_points(
    camera: Camera,
    points: NDArray[np.float64],
    colors: NDArray[np.uint8],
    labels: NDArray[np.int32] | None = None,
    config: SplatConfig | None = None,
    background: tuple[int, int, int] = BACKGROUND,
) -> PanelRender:
    """Render a (labelled) cloud through ``camera``; see the module docstring."""
    depth, winner = zbuffer_splat(camera, points, config)
    hit = winner >= 0
    rgb = np.empty((camera.height, camera.width, 3), np.uint8)
    rgb[:] = background
    rgb[hit] = colors[winner[hit]]
    label = np.full(winner.shape, int(PointLabel.NONE), np.int8)
    if labels is not None:
        label[hit] = labels[winner[hit]]
    else:
        label[hit] = int(PointLabel.SCENE)
    return PanelRender(camera, rgb, depth, label)
