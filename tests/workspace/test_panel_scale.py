"""Tests of the settings for panels larger than the reference size: splats, shading and the ghost scale."""

import numpy as np
import pytest
from scipy.ndimage import binary_erosion

from waa.perception.sources.labels import PointLabel
from waa.workspace.builder import REFERENCE_PANEL, VisualWorkspace, WorkspaceConfig
from waa.workspace.ghost import GHOST_COLOR, blend_ghost
from waa.workspace.shading import ShadingConfig, lambert, shade_panel
from waa.workspace.splat import SplatConfig, render_points
from waa.world.camera import Camera


def _plane(spacing: float, half: float = 0.08) -> np.ndarray:
    g = np.arange(-half, half, spacing)
    a, b = np.meshgrid(g, g)
    return np.stack([a.ravel(), b.ravel(), np.zeros(a.size)], 1)


def test_reference_panel_keeps_the_tuned_settings():
    """At the reference size (and below) the workspace uses its configured settings unchanged."""
    for size in (REFERENCE_PANEL, 128):
        cfg = WorkspaceConfig(panel_size=size)
        ws = VisualWorkspace(None, cfg)  # type: ignore[arg-type]  (no capture is made)
        assert ws._splat_config is cfg.splat and ws._shading_config is cfg.shading
    assert WorkspaceConfig(panel_size=1024).panel_scale == pytest.approx(3.2)


def test_scaled_shading_widens_outlines_rims_and_smoothing():
    """Shading settings for a panel three times wider: outlines, rims and smoothing three times wider."""
    cfg = ShadingConfig()
    assert cfg.scaled(1.0) is cfg
    big = cfg.scaled(3.2)
    assert (big.edl_radius, big.held_rim, big.coarse) == (6, 6, 3)
    assert big.smooth_px == pytest.approx(3.2 * cfg.smooth_px)
    with pytest.raises(ValueError, match="coarse"):
        ShadingConfig(coarse=0)


def test_large_panel_closes_a_surface_the_tuned_splats_leave_open():
    """A surface sampled every 3 mm, seen from 20 cm in a 960 px panel: open with the tuned splats, closed scaled."""
    cam = Camera.look_at("c", [0.0, 0.001, 0.2], [0.0, 0.0, 0.0], 960, 960, 40.0)
    wall = _plane(0.003, 0.3) + [0.0, 0.0, -0.3]  # something far behind, seen through any gap
    pts = np.concatenate([_plane(0.003), wall])
    inner = binary_erosion(np.ones((960, 960), bool), iterations=300)  # the plane covers the middle
    tuned = render_points(cam, pts, np.zeros((len(pts), 3), np.uint8), config=SplatConfig())
    scaled = render_points(cam, pts, np.zeros((len(pts), 3), np.uint8), config=SplatConfig().scaled(3.0))
    assert (tuned.depth[inner] > 0.3).mean() > 0.05
    assert (scaled.depth[inner] < 0.21).all()


def test_coarse_lambert_matches_full_resolution_on_smooth_surfaces():
    """The Lambert factor worked out on a coarser grid is the full-resolution one on a curved surface,
    and leaves what is empty untouched."""
    cam = Camera.look_at("c", [0.4, 0.0, 0.3], [0.0, 0.0, 0.0], 300, 300, 40.0)
    rows, cols = np.mgrid[0:300, 0:300]
    depth = (0.45 + 0.0004 * rows + 1e-5 * (cols - 150) ** 2).astype(np.float32)
    depth[:, 240:] = np.inf  # nothing there
    full, coarse = lambert(depth, cam, 0.4, 9.0), lambert(depth, cam, 0.4, 9.0, coarse=3)
    inside = np.s_[30:270, 30:210]
    assert np.ptp(full[inside]) > 0.05  # the light does vary over the surface
    assert np.abs(coarse[inside] - full[inside]).max() < 0.01
    assert (coarse[:, 240:] == 1).all()


def test_large_panel_shading_looks_like_the_reference_one():
    """A scene shaded at 960 px with scaled settings matches the same scene at 320 px, block for block."""
    pts = np.concatenate([_plane(0.002, 0.15), _plane(0.002, 0.03) + [0.0, 0.0, 0.04]])
    colors = np.full((len(pts), 3), 200, np.uint8)
    labels = np.full(len(pts), int(PointLabel.SCENE))
    out = {}
    for size, factor in ((320, 1.0), (960, 3.0)):
        cam = Camera.look_at("c", [0.3, 0.1, 0.3], [0.0, 0.0, 0.0], size, size, 40.0)
        pr = render_points(cam, pts, colors, labels, SplatConfig().scaled(factor))
        rgb = shade_panel(pr.rgb, pr.depth, pr.label, cam, ShadingConfig().scaled(factor))
        out[size] = rgb.astype(float).mean(axis=2)
    small = out[960].reshape(320, 3, 320, 3).mean(axis=(1, 3))
    assert np.median(np.abs(small - out[320])) < 4.0


def test_ghost_blend_changes_only_the_ghost_and_its_outline():
    """Blending within the ghost's bounding box gives the image blended over the whole panel."""
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 255, (80, 90, 3), dtype=np.uint8)
    depth = rng.uniform(0.3, 0.6, (80, 90)).astype(np.float32)
    hit = np.zeros((80, 90), bool)
    hit[20:50, 30:70] = True
    hit[35:40, 40:45] = False
    gdepth = np.where(hit, 0.45, np.inf).astype(np.float32)
    got = blend_ghost(rgb, depth, gdepth, hit)
    out = rgb.astype(np.float32)
    col = np.asarray(GHOST_COLOR, np.float32)
    front = hit & (gdepth <= depth + 0.005)
    out[front] = 0.55 * out[front] + 0.45 * col
    out[hit & ~front] = 0.8 * out[hit & ~front] + 0.2 * col
    rim = hit & ~binary_erosion(hit, iterations=1, border_value=0)
    out[rim] = 0.1 * out[rim] + 0.9 * col
    assert np.array_equal(got, np.clip(out, 0, 255).astype(np.uint8))
    assert np.array_equal(blend_ghost(rgb, depth, gdepth, np.zeros_like(hit)), rgb)
