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

from dataclasses import dataclass, replace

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
        fill_step: Distance (px) of the 8 neighbours the gap test looks at, along rows, columns
            and diagonals: a gap up to about twice as wide closes in one pass.
        depth_adaptive: Size each splat from its own depth; ``False`` sizes all of them
            from the median depth of the points in view (one filter: cheaper, for
            compact clouds such as the ghost).
        coarse_above: Splats wider than this (px) are drawn on grids coarsened by powers of
            two (see :func:`zbuffer_splat`); 0 = every splat at full resolution.
    """

    voxel: float = 0.003
    scale: float = 1.6
    min_size: int = 1
    max_size: int = 15
    fill_passes: int = 2
    fill_neighbours: int = 5
    fill_gap: float = 0.01
    fill_step: int = 1
    depth_adaptive: bool = True
    coarse_above: int = 0

    def __post_init__(self) -> None:
        if self.voxel <= 0 or self.scale <= 0 or not 1 <= self.min_size <= self.max_size:
            raise ValueError("voxel and scale must be positive and 1 <= min_size <= max_size")
        if self.fill_passes < 0 or not 1 <= self.fill_neighbours <= 8 or self.fill_gap <= 0 or self.fill_step < 1:
            raise ValueError(
                "fill_passes >= 0, 1 <= fill_neighbours <= 8, fill_gap > 0 and fill_step >= 1 are required"
            )
        if self.coarse_above < 0:
            raise ValueError(f"coarse_above must be >= 0 (0: no coarse grids), got {self.coarse_above}")

    def scaled(self, factor: float) -> SplatConfig:
        """These settings for images ``factor`` times wider than the ones they are tuned for (same field
        of view): the largest splat and the gap test's reach grow with the focal length, and splats
        wider than :data:`COARSE_ABOVE` px (or ``coarse_above``) go to coarse grids, so no cascade runs
        longer than at the tuned size. ``factor <= 1``: unchanged."""
        if factor <= 1:
            return self
        return replace(
            self,
            max_size=max(self.max_size, round(self.max_size * factor)),
            fill_step=round(self.fill_step * factor),
            coarse_above=self.coarse_above or COARSE_ABOVE,
        )


#: Splats wider than this (px) go to coarse grids in :meth:`SplatConfig.scaled` settings: their edges
#: then sit on a grid of at most a quarter of their width, which does not show, and the cascades stay short.
COARSE_ABOVE = 8
_INDEX_BITS = 32  # low bits of a z-buffer key: the point index; high bits: depth in 0.1 mm
_EMPTY = np.int64(1 << 62)  # exactly representable as a float (scipy passes cval as one)
#: Metric depth (float32) of every 0.1 mm step a key can hold (the splats keep points nearer than 6 m),
#: rounded from the double product as a masked conversion would; the last entry stands for empty.
_DEPTH_TABLE = np.append((np.arange(60_001) * 1e-4).astype(np.float32), np.float32(np.inf))
_OFFSETS = [(dr, dc) for dr in (0, 1, 2) for dc in (0, 1, 2) if (dr, dc) != (1, 1)]


def _depth_of(keys: NDArray[np.int64]) -> NDArray[np.float32]:
    """Metric depth (float32) of every key, ``inf`` where empty. The depth is at most 16 bits of 0.1 mm
    and 1e-4 has a 24-bit mantissa, so the single-precision product is exactly the rounded double one."""
    z = (keys >> _INDEX_BITS).astype(np.float32) * np.float32(1e-4)
    np.copyto(z, np.float32(np.inf), where=keys == _EMPTY)
    return z


def _gaps_everywhere(padded: NDArray[np.int64], config: SplatConfig) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Rows and columns (of the unpadded image) of every gap pixel of a key image padded by ``fill_step``
    empty pixels.

    For an empty pixel the count of nearer neighbours is its count of non-empty ones; a surface pixel
    needs a neighbour nearer than its limit (one minimum over the neighbours, separable, says whether
    there is any), and only those few are counted exactly.
    """
    n, d = config.fill_neighbours, config.fill_step
    depth = _depth_of(padded)
    H, W = depth.shape[0] - 2 * d, depth.shape[1] - 2 * d
    z = depth[d:-d, d:-d]
    hit = np.isfinite(z)
    padded_hit = np.isfinite(depth).view(np.int8)
    count = np.zeros((H, W), np.int8)
    for dr, dc in _OFFSETS:
        count += padded_hit[dr * d : dr * d + H, dc * d : dc * d + W]
    gap = (count >= n) & ~hit  # empty: any neighbour is nearer
    # a surface pixel: the neighbour must be nearer by the gap
    with np.errstate(invalid="ignore"):  # inf - inf on empty pixels, which are not surface pixels
        limit = z - np.maximum(np.float32(config.fill_gap), np.float32(0.01) * z)
    low = np.minimum(np.minimum(depth[:, :W], depth[:, d : d + W]), depth[:, 2 * d :])
    low = np.minimum(np.minimum(low[:H], low[d : d + H]), low[2 * d :])
    rows, cols = np.nonzero(hit & (low < limit))
    if len(rows):
        nearer = np.zeros(len(rows), np.int8)
        lim = limit[rows, cols]
        for dr, dc in _OFFSETS:
            nearer += depth[rows + dr * d, cols + dc * d] < lim
        keep = nearer >= n
        gap[rows[keep], cols[keep]] = True
    return np.nonzero(gap)


def _gaps_among(
    padded: NDArray[np.int64], rows: NDArray[np.intp], cols: NDArray[np.intp], config: SplatConfig
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Those of the pixels ``rows, cols`` that are gaps (the same test as :func:`_gaps_everywhere`)."""
    d = config.fill_step
    z = _depth_of(padded[rows + d, cols + d])
    with np.errstate(invalid="ignore"):  # empty pixels: any non-empty neighbour is nearer
        limit = np.where(np.isfinite(z), z - np.maximum(np.float32(config.fill_gap), np.float32(0.01) * z), np.inf)
    nearer = np.zeros(len(rows), np.int8)
    for dr, dc in _OFFSETS:
        nearer += _depth_of(padded[rows + dr * d, cols + dc * d]) < limit
    keep = nearer >= config.fill_neighbours
    return rows[keep], cols[keep]


def fill_gaps(keys: NDArray[np.int64], config: SplatConfig) -> NDArray[np.int64]:
    """Close gaps inside surfaces of a (H, W) key image (see the module docstring).

    Every pass fills all gaps of the image it starts from with their nearest neighbour. Only a pixel
    beside one just filled can become a gap, so after the first pass only those are looked at.
    """
    H, W = keys.shape
    d = config.fill_step
    padded = np.full((H + 2 * d, W + 2 * d), _EMPTY, np.int64)
    padded[d:-d, d:-d] = keys
    around = np.array([(dr - 1, dc - 1) for dr, dc in [*_OFFSETS, (1, 1)]]) * d
    rows = cols = None
    for _ in range(config.fill_passes):
        rows, cols = _gaps_everywhere(padded, config) if rows is None else _gaps_among(padded, rows, cols, config)
        if not len(rows):
            break
        best = np.full(len(rows), _EMPTY, np.int64)
        for dr, dc in _OFFSETS:
            np.minimum(best, padded[rows + dr * d, cols + dc * d], out=best)
        padded[rows + d, cols + d] = best
        # the next pass's candidates: the filled pixels and their neighbours, inside the image
        nr, nc = (rows[:, None] + around[:, 0]).ravel(), (cols[:, None] + around[:, 1]).ravel()
        inside = (nr >= 0) & (nr < H) & (nc >= 0) & (nc < W)
        flat = np.unique(nr[inside] * W + nc[inside])
        rows, cols = flat // W, flat % W
    return padded[d:-d, d:-d]


def _grow(a: NDArray[np.int64], b: NDArray[np.int64], before: bool) -> None:
    """Each pixel of ``a`` takes its minimum with its upper and left neighbours (``before``) or its
    lower and right ones, in place; ``b`` (same shape) is scratch, so nothing is copied."""
    if before:
        np.minimum(a[:, 1:], a[:, :-1], out=b[:, 1:])
        b[:, 0] = a[:, 0]
        np.minimum(b[1:], b[:-1], out=a[1:])
        a[0] = b[0]
    else:
        np.minimum(a[:, :-1], a[:, 1:], out=b[:, :-1])
        b[:, -1] = a[:, -1]
        np.minimum(b[:-1], b[1:], out=a[:-1])
        a[-1] = b[-1]


def _square_splats(
    shape: tuple[int, int],
    rows: NDArray[np.intp],
    cols: NDArray[np.intp],
    size: NDArray[np.intp],
    key: NDArray[np.int64],
) -> tuple[int, int, NDArray[np.int64]]:
    """``(r0, c0, window)``: the z-buffered squares of the points (pixel ``rows, cols``, edge ``size``)
    within an image of ``shape``, over the window (top-left ``r0, c0``) they can reach.

    The points are grouped by size; the cascade takes in each group where its size is reached,
    straight into the running window (one scatter per point, no image per size).
    """
    H, W = shape
    lo, hi = int(size.min()), int(size.max())
    # only the window the splats can reach is worked on (a ghost covers a small part)
    r0, r1 = max(int(rows.min()) - hi, 0), min(int(rows.max()) + hi + 1, H)
    c0, c1 = max(int(cols.min()) - hi, 0), min(int(cols.max()) + hi + 1, W)
    h, w = r1 - r0, c1 - c0
    order = np.argsort(size, kind="stable")
    flat = ((rows - r0) * w + cols - c0)[order]
    key = key[order]
    start = np.searchsorted(size[order], np.arange(lo, hi + 2))
    window = np.full((h, w), _EMPTY, np.int64)
    scratch = np.empty_like(window)
    flat_window = window.reshape(-1)

    def take_in(s: int) -> None:
        a, b = start[s - lo], start[s - lo + 1]
        if b > a:
            np.minimum.at(flat_window, flat[a:b], key[a:b])

    # a splat of size s at pixel p covers [p - (s - 1) // 2, p + s // 2] (scipy's square
    # footprint), so growing it from s - 1 to s adds the pixel after it (s even) or before it
    take_in(hi)
    for s in range(hi, 1, -1):
        _grow(window, scratch, before=s % 2 == 0)
        if s - 1 >= lo:
            take_in(s - 1)
    return r0, c0, window


def zbuffer_splat(
    camera: Camera,
    points: NDArray[np.float64],
    config: SplatConfig | None = None,
    spacing: NDArray[np.float32] | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.intp]]:
    """Nearest square splat per pixel, gaps filled.

    Each point is keyed ``depth * 2^32 + index`` so one integer minimum keeps the nearest
    point and knows which it is. A square minimum filter of size ``s`` spreads every key
    over its square, which is exactly a z-buffered square splat; it is built as a cascade
    from the largest size down: the running result grows by one pixel (a 2 x 2 minimum,
    alternately towards the bottom-right and the top-left, as the squares of
    ``scipy.ndimage.minimum_filter`` grow from size ``s - 1`` to ``s``) and then takes in the
    points of size ``s - 1`` on their own pixels. So every size costs a few shifted minimums
    over the image instead of a filter of its own.

    With ``coarse_above = T > 0``, a splat wider than ``T`` px is drawn on the grid coarsened
    ``2^L`` times (the least ``L`` with ``s <= T 2^L``), ``ceil(s / 2^L)`` coarse pixels wide and
    centred as near its point as that grid allows, and that grid's result is repeated back to full
    resolution under the finer ones (the z-buffer is exact across grids): a cascade never runs
    longer than ``T`` steps on any grid, at the price of edges on a ``2^L`` px grid, within half a
    coarse pixel of the full-resolution square's (at most a quarter of the splat's width).

    Returns:
        ``(depth, winner)``: depth (H, W) (``inf`` where empty) and the index of the
        point that won each pixel (H, W) (``-1`` where empty).
    """
    cfg = config or SplatConfig()
    W, H = camera.width, camera.height
    depth = np.full((H, W), np.inf, np.float32)
    winner = np.full((H, W), -1, np.intp)
    if not len(points):
        return depth, winner
    uv, z = project_points(camera, points, float32=True)
    ok = (z > 1e-3) & (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H) & (z < 6.0)
    ids = np.flatnonzero(ok)
    if not len(ids):
        return depth, winner
    zq = np.round(z[ids] * 1e4).astype(np.int64)
    key = (zq << _INDEX_BITS) | ids
    zs = z[ids] if cfg.depth_adaptive else np.full(len(ids), np.median(z[ids]))
    edge = cfg.voxel if spacing is None else np.maximum(np.float32(cfg.voxel), spacing[ids])
    size = np.clip(np.ceil(cfg.scale * camera.K[0, 0] * edge / zs), cfg.min_size, cfg.max_size)
    size = size.astype(np.intp)
    rows, cols = uv[ids, 1].astype(np.intp), uv[ids, 0].astype(np.intp)
    level = np.zeros(len(size), np.intp)
    if cfg.coarse_above:
        while (big := size > cfg.coarse_above << level).any():
            level += big
    # the key image is padded to whole pixels of the coarsest grid, so each grid's pixels are whole blocks
    top = 1 << int(level.max())
    keys = np.full((-(-H // top) * top, -(-W // top) * top), _EMPTY, np.int64)
    box = [H, 0, W, 0]  # rows and columns any splat reached
    for lv in np.unique(level).tolist():
        sel = level == lv
        f = 1 << lv
        shape = ((H + f - 1) >> lv, (W + f - 1) >> lv)
        coarse_size = -(-size[sel] // f)
        # an odd square is centred on its coarse pixel's centre, an even one on its corner: each
        # goes to the coarse pixel that puts that centre nearest the point's pixel
        even = (coarse_size % 2 == 0) if lv else 0
        half = even * (f // 2)
        r0, c0, win = _square_splats(
            shape,
            np.clip(((rows[sel] + half) >> lv) - even, 0, shape[0] - 1),
            np.clip(((cols[sel] + half) >> lv) - even, 0, shape[1] - 1),
            coarse_size,
            key[sel],
        )
        h, w = win.shape
        # each coarse pixel's key over its f x f block: a reshaped view of the key image, no copies
        part = keys[r0 << lv : (r0 + h) << lv, c0 << lv : (c0 + w) << lv].reshape(h, f, w, f)
        np.minimum(part, win[:, None, :, None], out=part)
        box = [min(box[0], r0 << lv), max(box[1], (r0 + h) << lv), min(box[2], c0 << lv), max(box[3], (c0 + w) << lv)]
    # a pass grows a surface by at most fill_step pixels: beyond this margin every pixel stays empty
    m = cfg.fill_passes * cfg.fill_step
    r0, r1, c0, c1 = max(box[0] - m, 0), min(box[1] + m, H), max(box[2] - m, 0), min(box[3] + m, W)
    filled = fill_gaps(keys[r0:r1, c0:c1], cfg)
    # np.where, not masked assignment: a mask as irregular as a splat image is slow to index with
    winner[r0:r1, c0:c1] = np.where(filled != _EMPTY, filled & ((1 << _INDEX_BITS) - 1), -1)
    # depth from a table of every 0.1 mm step (points lie nearer than 6 m; the last entry: empty)
    depth[r0:r1, c0:c1] = np.take(_DEPTH_TABLE, np.minimum(filled >> _INDEX_BITS, len(_DEPTH_TABLE) - 1))
    return depth, winner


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
    # (np.take: several times faster than fancy indexing with an image of indices)
    palette = np.concatenate([np.asarray(colors, np.uint8).reshape(-1, 3), [background]]).astype(np.uint8)
    rgb = np.take(palette, winner, axis=0)
    if labels is not None:
        label = np.take(np.append(np.asarray(labels).astype(np.int8), np.int8(PointLabel.NONE)), winner)
    else:
        label = np.where(winner >= 0, np.int8(PointLabel.SCENE), np.int8(PointLabel.NONE))
    return PanelRender(camera, rgb, depth, label)
