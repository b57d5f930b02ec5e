"""Tests of z-buffered splat rendering and the fast projection."""

import numpy as np
import pytest
from scipy.ndimage import binary_erosion
from scipy.spatial import Delaunay

from waa.perception.sources.labels import PointLabel
from waa.workspace.splat import SplatConfig, render_points, zbuffer_splat
from waa.world.camera import Camera

CAM = Camera.look_at("c", [1.0, 0.0, 0.5], [0.0, 0.0, 0.0], 64, 48, 50.0)


def test_single_point_lands_on_its_pixel_with_its_depth():
    """A lone point fills its own pixel with its depth, colour and label."""
    p = np.array([[0.0, 0.0, 0.0]])
    (u, v), z = CAM.project(p[0])
    pr = render_points(CAM, p, np.array([[10, 20, 30]], np.uint8), np.array([1]), SplatConfig(max_size=1))
    r, c = int(v), int(u)
    assert abs(pr.depth[r, c] - z) < 1e-4
    assert pr.rgb[r, c].tolist() == [10, 20, 30] and pr.label[r, c] == PointLabel.ROBOT
    assert np.isinf(pr.depth).sum() == pr.depth.size - 1 and (pr.label == PointLabel.NONE).sum() == pr.depth.size - 1


def test_nearer_point_wins_the_pixel():
    """Of two points on one ray the nearer one is drawn."""
    eye = CAM.position
    far, near = eye + 0.8 * (np.zeros(3) - eye), eye + 0.5 * (np.zeros(3) - eye)
    depth, winner = zbuffer_splat(CAM, np.array([far, near]), SplatConfig(max_size=1))
    hit = winner >= 0
    assert hit.sum() == 1 and winner[hit][0] == 1


def test_splats_grow_to_close_a_surface():
    """Sparse points on a plane leave no holes once splatted at their voxel size."""
    xs, ys = np.meshgrid(np.arange(-0.1, 0.1, 0.01), np.arange(-0.1, 0.1, 0.01))
    plane = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1)
    cam = Camera.look_at("top", [0.0, 0.001, 0.5], [0.0, 0.0, 0.0], 64, 64, 20.0)
    sparse = zbuffer_splat(cam, plane, SplatConfig(voxel=0.0001, max_size=1))[1]
    closed = zbuffer_splat(cam, plane, SplatConfig(voxel=0.01, scale=1.2))[1]
    mid = (slice(20, 44), slice(20, 44))
    assert (sparse[mid] < 0).mean() > 0.5 and (closed[mid] >= 0).all()


def test_flat_object_silhouette_has_no_empty_pixel():
    """A flat box sampled sparser than its splats leaves no empty (or see-through) pixel inside its silhouette."""
    xs, ys = np.meshgrid(np.arange(-0.05, 0.05 + 1e-9, 0.004), np.arange(-0.03, 0.03 + 1e-9, 0.004))
    top = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.02)], 1)
    table_xy = np.meshgrid(np.arange(-0.3, 0.3, 0.004), np.arange(-0.3, 0.3, 0.004))
    table = np.stack([table_xy[0].ravel(), table_xy[1].ravel(), np.zeros(table_xy[0].size)], 1)
    cam = Camera.look_at("contact", [0.35, 0.12, 0.3], [0.0, 0.0, 0.0], 160, 160, 45.0)
    depth, winner = zbuffer_splat(cam, np.concatenate([top, table]), SplatConfig(voxel=0.003))
    corners = np.array([[x, y, 0.02] for x in (-0.05, 0.05) for y in (-0.03, 0.03)])
    uv, _ = cam.project(corners)
    rows, cols = np.mgrid[0:160, 0:160]
    pix = np.stack([cols.ravel() + 0.5, rows.ravel() + 0.5], 1)
    inside = Delaunay(uv).find_simplex(pix).reshape(160, 160) >= 0
    inside = binary_erosion(inside, iterations=1)
    assert inside.sum() > 500
    assert (winner[inside] >= 0).all() and (winner[inside] < len(top)).all()


def test_gap_filling_keeps_silhouette_edges():
    """Gap filling closes holes inside a surface but does not grow it into the background."""
    cfg = SplatConfig(voxel=0.0001, max_size=1, fill_passes=2)
    xs, ys = np.meshgrid(np.arange(-0.05, 0.05, 0.0025), np.arange(-0.05, 0.05, 0.0025))  # ~1 per pixel
    plane = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1)
    plane = plane[np.random.default_rng(0).random(len(plane)) > 0.2]  # a fifth of the samples missing
    cam = Camera.look_at("top", [0.0, 0.001, 0.5], [0.0, 0.0, 0.0], 64, 64, 20.0)
    filled = zbuffer_splat(cam, plane, cfg)[1] >= 0
    raw = zbuffer_splat(cam, plane, SplatConfig(voxel=0.0001, max_size=1, fill_passes=0))[1] >= 0
    uv, _ = cam.project(np.array([[x, y, 0.0] for x in (-0.05, 0.05) for y in (-0.05, 0.05)]))
    lo, hi = np.floor(uv.min(axis=0)).astype(int) + 2, np.ceil(uv.max(axis=0)).astype(int) - 2
    assert (~raw[lo[1] : hi[1], lo[0] : hi[0]]).any() and filled[lo[1] : hi[1], lo[0] : hi[0]].all()
    assert not filled[: lo[1] - 3].any() and not filled[hi[1] + 3 :].any()


def _reference_splat_keys(cam, points, cfg):
    """Square splats by one scipy minimum filter per splat size (the definition the cascade must meet)."""
    from scipy.ndimage import minimum_filter

    from waa.workspace.splat import _EMPTY, _INDEX_BITS

    uv, z = cam.project(points)
    H, W = cam.height, cam.width
    ok = np.flatnonzero((z > 1e-3) & (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H))
    size = np.clip(np.ceil(cfg.scale * cam.K[0, 0] * cfg.voxel / z[ok]), cfg.min_size, cfg.max_size).astype(int)
    key = (np.round(z[ok] * 1e4).astype(np.int64) << _INDEX_BITS) | ok
    keys = np.full((H, W), _EMPTY, np.int64)
    for s in np.unique(size):
        layer = np.full((H, W), _EMPTY, np.int64)
        sel = size == s
        np.minimum.at(layer, (uv[ok[sel], 1].astype(int), uv[ok[sel], 0].astype(int)), key[sel])
        keys = np.minimum(keys, minimum_filter(layer, size=int(s), mode="constant", cval=_EMPTY))
    return keys


def test_splat_cascade_equals_one_square_filter_per_size():
    """Without gap filling, every pixel's winner is the nearest point whose own square covers it."""
    rng = np.random.default_rng(1)
    pts = rng.uniform([-0.15, -0.15, -0.05], [0.15, 0.15, 0.25], size=(3000, 3))
    cam = Camera.look_at("c", [0.5, 0.2, 0.4], [0.0, 0.0, 0.05], 96, 80, 50.0)
    for cfg in (SplatConfig(fill_passes=0), SplatConfig(voxel=0.006, max_size=9, fill_passes=0)):
        keys = _reference_splat_keys(cam, pts, cfg)
        _, winner = zbuffer_splat(cam, pts, cfg)
        hit = keys != np.int64(1 << 62)  # the empty key
        assert hit.mean() > 0.15
        assert np.array_equal(winner >= 0, hit)
        assert np.array_equal(winner[hit], keys[hit] & ((1 << 32) - 1))


def test_per_point_spacing_closes_a_sparsely_measured_surface():
    """Points sampled sparser than the voxel close their surface when each carries its own spacing."""
    xs, ys = np.meshgrid(np.arange(-0.1, 0.1, 0.01), np.arange(-0.1, 0.1, 0.01))
    plane = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1)
    cam = Camera.look_at("top", [0.0, 0.001, 0.5], [0.0, 0.0, 0.0], 64, 64, 20.0)
    cfg = SplatConfig(voxel=0.002, scale=1.2, fill_passes=0)
    mid = (slice(20, 44), slice(20, 44))
    plain = zbuffer_splat(cam, plane, cfg)[1]
    spaced = zbuffer_splat(cam, plane, cfg, spacing=np.full(len(plane), 0.01, np.float32))[1]
    assert (plain[mid] < 0).mean() > 0.3 and (spaced[mid] >= 0).all()


def _reference_fill(keys, cfg):
    """Gap filling as first written: every pass tests every pixel against its 8 neighbours ``fill_step`` away."""
    from waa.workspace.splat import _EMPTY, _INDEX_BITS

    d = cfg.fill_step
    offsets = [(dr * d, dc * d) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
    H, W = keys.shape
    for _ in range(cfg.fill_passes):
        padded = np.full((H + 2 * d, W + 2 * d), _EMPTY, np.int64)
        padded[d:-d, d:-d] = keys
        depth = np.where(padded != _EMPTY, (padded >> _INDEX_BITS) * np.float32(1e-4), np.inf).astype(np.float32)
        z = depth[d:-d, d:-d]
        hit = np.isfinite(z)
        with np.errstate(invalid="ignore"):
            limit = np.where(hit, z - np.maximum(np.float32(cfg.fill_gap), np.float32(0.01) * z), np.inf)
        nearer = sum(depth[d + dr : d + dr + H, d + dc : d + dc + W] < limit for dr, dc in offsets)
        gap = nearer >= cfg.fill_neighbours
        if not gap.any():
            break
        best = np.min([padded[d + dr : d + dr + H, d + dc : d + dc + W] for dr, dc in offsets], axis=0)
        keys = np.where(gap, best, keys)
    return keys


def test_gap_filling_equals_testing_every_pixel_every_pass():
    """Looking only beside the pixels just filled gives the same image as testing every pixel in every pass."""
    from waa.workspace.splat import _EMPTY, _INDEX_BITS, fill_gaps

    rng = np.random.default_rng(3)
    depth = np.round(rng.choice([0.3, 0.31, 0.5, 0.9], size=(70, 90)) * 1e4).astype(np.int64)
    keys = (depth << _INDEX_BITS) | np.arange(depth.size).reshape(depth.shape)
    keys[rng.random(keys.shape) < 0.35] = _EMPTY
    for cfg in (SplatConfig(fill_passes=6), SplatConfig(fill_passes=4, fill_step=3), SplatConfig(fill_neighbours=3)):
        assert np.array_equal(fill_gaps(keys, cfg), _reference_fill(keys, cfg))


def test_wider_gap_test_closes_a_slit_the_plain_one_leaves():
    """A slit 3 px wide in a surface stays open with neighbours 1 px away and closes with them 3 px away."""
    plane = np.stack(np.meshgrid(np.arange(-0.1, 0.1, 0.0005), np.arange(-0.1, 0.1, 0.0005)), -1).reshape(-1, 2)
    cam = Camera.look_at("top", [0.0, 0.001, 0.5], [0.0, 0.0, 0.0], 128, 128, 20.0)
    u = cam.project(np.column_stack([plane, np.zeros(len(plane))]))[0][:, 0]
    slit = plane[(u < 61) | (u >= 64)]  # no sample projects into columns 61-63
    wall = np.column_stack([plane, np.full(len(plane), -0.2)])  # a surface far behind shows through the slit
    pts = np.concatenate([np.column_stack([slit, np.zeros(len(slit))]), wall])
    near = len(slit)
    mid = np.s_[40:88, 61:64]
    plain = zbuffer_splat(cam, pts, SplatConfig(voxel=0.0001, max_size=1))[1]
    wide = zbuffer_splat(cam, pts, SplatConfig(voxel=0.0001, max_size=1, fill_step=3))[1]
    assert (plain[mid] >= near).all() and (wide[mid] < near).all()


def test_coarse_grids_cover_the_squares_but_a_thin_rim_and_reach_little_beyond():
    """Splats drawn on coarse grids cover their squares less a rim of half a coarse pixel, and reach at most
    1.5 coarse pixels beyond them."""
    from scipy.ndimage import binary_dilation, binary_erosion

    rng = np.random.default_rng(2)
    pts = rng.uniform([-0.1, -0.1, 0.0], [0.1, 0.1, 0.05], size=(300, 3))
    cam = Camera.look_at("c", [0.25, 0.0, 0.15], [0.0, 0.0, 0.02], 256, 256, 45.0)
    exact = SplatConfig(voxel=0.015, max_size=64, fill_passes=0)
    coarse = SplatConfig(voxel=0.015, max_size=64, fill_passes=0, coarse_above=8)
    ref = _reference_splat_keys(cam, pts, exact) != np.int64(1 << 62)
    got = zbuffer_splat(cam, pts, coarse)[1] >= 0
    sizes = np.ceil(1.6 * cam.K[0, 0] * 0.015 / cam.project(pts)[1])
    assert sizes.min() <= 32 < sizes.max()  # two coarse levels: 4 and 8 px
    square = np.ones((3, 3), bool)
    assert (got | ~binary_erosion(ref, square, iterations=4)).all()
    assert not (got & ~binary_dilation(ref, square, iterations=12)).any()


def test_scaled_settings_grow_with_the_panel_and_keep_the_tuned_ones():
    """Scaled splat settings widen the largest splat and the gap test; a factor up to 1 changes nothing."""
    cfg = SplatConfig()
    assert cfg.scaled(1.0) is cfg and cfg.scaled(0.4) is cfg
    big = cfg.scaled(3.2)
    assert (big.max_size, big.fill_step, big.coarse_above, big.fill_passes) == (48, 3, 8, cfg.fill_passes)
    with pytest.raises(ValueError, match="coarse_above"):
        SplatConfig(coarse_above=-1)
    with pytest.raises(ValueError, match="fill_step"):
        SplatConfig(fill_step=0)
