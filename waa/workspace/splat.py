"""Z-buffered splat rendering of a labelled point cloud through any calibrated camera.

Each point covers a square of ``s_i = clip(ceil(k f max(v, d_i) / z_i), s_min, s_max)``
pixels for focal length ``f``, voxel size ``v``, the point's own sample spacing ``d_i``
where the cloud knows it (a measuring pixel's footprint: a far camera samples sparser than
the voxel) and its depth ``z_i``, so near and far, dense and sparse surfaces all stay closed.
The nearest fragment wins each pixel; the panel keeps that fragment's depth and label,
which is what drags and overlays read back. A final pass fills the gaps that remain inside
surfaces: an empty pixel, or one showing a surface far behind, that is mostly surrounded
by nearer fragments takes the nearest of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from waa.perception.sources.labels import PointLabel
from waa.world.camera import Camera, project_points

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
    """Splat sizing and gap filling.

    Attributes:
        voxel: Spacing of the cloud's points (m).
        scale: Splat edge as a multiple of the voxel's projected size at the point's depth.
        min_size: Smallest splat edge (px).
        max_size: Largest splat edge (px).
        fill_passes: Gap-filling passes (each closes gaps up to ~2 px wide); 0 = none.
        fill_neighbours: A pixel is a gap when at least this many of its 8 neighbours are
            nearer (by ``fill_gap`` and 1 % of the depth).
        fill_gap: Depth step (m) beyond which a neighbour counts as in front.
        depth_adaptive: Size each splat from its own depth; ``False`` sizes all of them
            from the median depth of the points in view (one filter: cheaper, for
            compact clouds such as the ghost).
    """

    voxel: float = 0.003
    scale: float = 1.6
    min_size: int = 1
    max_size: int = 15
    fill_passes: int = 2
    fill_neighbours: int = 5
    fill_gap: float = 0.01
    depth_adaptive: bool = True

    def __post_init__(self) -> None:
        if self.voxel <= 0 or self.scale <= 0 or not 1 <= self.min_size <= self.max_size:
            raise ValueError("voxel and scale must be positive and 1 <= min_size <= max_size")
        if self.fill_passes < 0 or not 1 <= self.fill_neighbours <= 8 or self.fill_gap <= 0:
            raise ValueError("fill_passes >= 0, 1 <= fill_neighbours <= 8 and fill_gap > 0 are required")


_INDEX_BITS = 32  # low bits of a z-buffer key: the point index; high bits: depth in 0.1 mm
_EMPTY = np.int64(1 << 62)  # exactly representable as a float (scipy passes cval as one)
_OFFSETS = [(dr, dc) for dr in (0, 1, 2) for dc in (0, 1, 2) if (dr, dc) != (1, 1)]


def fill_gaps(keys: NDArray[np.int64], config: SplatConfig) -> NDArray[np.int64]:
    """Close gaps inside surfaces of a (H, W) key image (see the module docstring)."""
    H, W = keys.shape
    for _ in range(config.fill_passes):
        depth = np.full((H + 2, W + 2), np.inf, np.float32)
        inner = depth[1:-1, 1:-1]
        hit = keys != _EMPTY
        inner[hit] = (keys[hit] >> _INDEX_BITS) * np.float32(1e-4)
        # the neighbour must be nearer by the gap (empty pixels: any neighbour counts)
        z = np.where(hit, inner, np.float32(0))
        limit = np.where(hit, z - np.maximum(np.float32(config.fill_gap), np.float32(0.01) * z), np.float32(np.inf))
        nearer = np.zeros((H, W), np.int8)
        for dr, dc in _OFFSETS:
            nearer += depth[dr : dr + H, dc : dc + W] < limit
        gap = nearer >= config.fill_neighbours
        if not gap.any():
            break
        rows, cols = np.nonzero(gap)
        best = np.full(len(rows), _EMPTY, np.int64)
        padded = np.full((H + 2, W + 2), _EMPTY, np.int64)
        padded[1:-1, 1:-1] = keys
        for dr, dc in _OFFSETS:
            np.minimum(best, padded[rows + dr, cols + dc], out=best)
        keys = keys.copy()
        keys[rows, cols] = best
    return keys


def _spread(keys: NDArray[np.int64], before: bool) -> NDArray[np.int64]:
    """Each pixel's minimum with its upper and left neighbours (``before``) or lower and right ones."""
    out = keys.copy()
    if before:
        np.minimum(out[:, 1:], keys[:, :-1], out=out[:, 1:])
        np.minimum(out[1:], out[:-1].copy(), out=out[1:])
    else:
        np.minimum(out[:, :-1], keys[:, 1:], out=out[:, :-1])
        np.minimum(out[:-1], out[1:].copy(), out=out[:-1])
    return out


def zbuffer_splat(
    camera: Camera,
    points: NDArray[np.float64],
    config: SplatConfig | None = None,
    spacing: NDArray[np.float32] | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.intp]]:
    """Nearest square splat per pixel, gaps filled.

    Each point first lands on its own pixel of the layer of its splat size, keyed
    ``depth * 2^32 + index`` so one integer minimum keeps the nearest point and knows
    which it is. A square minimum filter of size ``s`` spreads every key over its square,
    which is exactly a z-buffered square splat; it is built as a cascade from the largest
    size down: the running result grows by one pixel (a 2 x 2 minimum, alternately towards
    the bottom-right and the top-left, as the squares of ``scipy.ndimage.minimum_filter``
    grow from size ``s - 1`` to ``s``) and then takes in the layer of size ``s - 1``. So
    every size costs a few shifted minimums over the image instead of a filter of its own.

    Returns:
        ``(depth, winner)``: depth (H, W) (``inf`` where empty) and the index of the
        point that won each pixel (H, W) (``-1`` where empty).
    """
    cfg = config or SplatConfig()
    W, H = camera.width, camera.height
    keys = np.full((H, W), _EMPTY, np.int64)
    if len(points):
        uv, z = project_points(camera, points, float32=True)
        ok = (z > 1e-3) & (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H) & (z < 6.0)
        ids = np.flatnonzero(ok)
        if len(ids):
            zq = np.round(z[ids] * 1e4).astype(np.int64)
            key = (zq << _INDEX_BITS) | ids
            zs = z[ids] if cfg.depth_adaptive else np.full(len(ids), np.median(z[ids]))
            edge = cfg.voxel if spacing is None else np.maximum(np.float32(cfg.voxel), spacing[ids])
            size = np.clip(np.ceil(cfg.scale * camera.K[0, 0] * edge / zs), cfg.min_size, cfg.max_size)
            size = size.astype(np.intp)
            lo, hi = int(size.min()), int(size.max())
            rows, cols = uv[ids, 1].astype(np.intp), uv[ids, 0].astype(np.intp)
            # only the window the splats can reach is worked on (a ghost covers a small part)
            r0, r1 = max(int(rows.min()) - hi, 0), min(int(rows.max()) + hi + 1, H)
            c0, c1 = max(int(cols.min()) - hi, 0), min(int(cols.max()) + hi + 1, W)
            h, w = r1 - r0, c1 - c0
            layers = np.full((hi - lo + 1, h, w), _EMPTY, np.int64)  # layer k: points of splat size lo + k
            np.minimum.at(layers.reshape(-1), ((size - lo) * h + rows - r0) * w + cols - c0, key)
            # a splat of size s at pixel p covers [p - (s - 1) // 2, p + s // 2] (scipy's square
            # footprint), so growing it from s - 1 to s adds the pixel after it (s even) or before it
            window = layers[-1]
            for s in range(hi, 1, -1):
                window = _spread(window, before=s % 2 == 0)
                if s - 1 >= lo:
                    window = np.minimum(window, layers[s - 1 - lo])
            keys[r0:r1, c0:c1] = window
            keys = fill_gaps(keys, cfg)
    keys = keys.ravel()
    hit = keys != _EMPTY
    winner = np.full(H * W, -1, np.intp)
    winner[hit] = keys[hit] & ((1 << _INDEX_BITS) - 1)
    depth = np.full(H * W, np.inf, np.float32)
    depth[hit] = (keys[hit] >> _INDEX_BITS) * 1e-4
    return depth.reshape(H, W), winner.reshape(H, W)


def typical_splat_px(camera: Camera, depth: NDArray[np.float32], config: SplatConfig) -> float:
    """Splat edge (px) at the median depth of a rendered panel (0 when it is empty)."""
    hit = np.isfinite(depth)
    if not hit.any():
        return 0.0
    size = config.scale * camera.K[0, 0] * config.voxel / float(np.median(depth[hit]))
    return float(np.clip(np.ceil(size), config.min_size, config.max_size))


def render_points(
    camera: Camera,
    points: NDArray[np.float64],
    colors: NDArray[np.uint8],
    labels: NDArray[np.int32] | None = None,
    config: SplatConfig | None = None,
    background: tuple[int, int, int] = BACKGROUND,
    spacing: NDArray[np.float32] | None = None,
) -> PanelRender:
    """Render a (labelled) cloud through ``camera`` (``spacing``: per-point sample spacing, m); see the
    module docstring."""
    depth, winner = zbuffer_splat(camera, points, config, spacing)
    # one gather per image: an empty pixel's winner (-1) picks the appended last row, the background
    rgb = np.concatenate([np.asarray(colors, np.uint8).reshape(-1, 3), [background]]).astype(np.uint8)[winner]
    if labels is not None:
        label = np.append(np.asarray(labels).astype(np.int8), np.int8(PointLabel.NONE))[winner]
    else:
        label = np.where(winner >= 0, np.int8(PointLabel.SCENE), np.int8(PointLabel.NONE))
    return PanelRender(camera, rgb, depth, label)
