"""Tests of z-buffered splat rendering and the fast projection."""

import numpy as np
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
