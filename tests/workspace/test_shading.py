"""Tests of panel shading: eye-dome outlines, normal shading, held-object rim, focus."""

import numpy as np
import pytest

from waa.perception.sources.labels import PointLabel
from waa.workspace.shading import HELD_COLOR, ShadingConfig, eye_dome, focus, lambert, shade_panel
from waa.workspace.splat import SplatConfig, zbuffer_splat
from waa.world.camera import Camera

CAM = Camera.look_at("c", [0.5, 0.0, 0.5], [0.0, 0.0, 0.0], 64, 64, 40.0)


def _step_depth():
    """A near square (0.5 m) in front of a far wall (0.8 m)."""
    d = np.full((64, 64), 0.8, np.float32)
    d[20:44, 20:44] = 0.5
    return d


def test_eye_dome_outlines_what_lies_behind_an_edge():
    """The far side of a depth edge darkens; a flat surface and the near side stay as they were."""
    f = eye_dome(_step_depth(), strength=60.0, radius=2, floor=0.03)
    assert f[30, 30] == pytest.approx(1.0) and f[5, 5] == pytest.approx(1.0)
    assert f[30, 18:20].max() < 0.5 and f[30, 20:23].min() == pytest.approx(1.0)
    flat = eye_dome(np.full((64, 64), 0.6, np.float32), 60.0, 2, 0.03)
    assert np.allclose(flat, 1.0)


def test_lambert_separates_a_table_from_a_wall():
    """A table lit from above renders brighter than a wall facing the camera, from the panel depth alone."""
    g = np.arange(-0.2, 0.2, 0.002)
    a, b = np.meshgrid(g, g)
    table = np.stack([a.ravel(), b.ravel(), np.zeros(a.size)], 1)
    wall = np.stack([np.full(a.size, 0.1), a.ravel(), 0.02 + 0.5 * (b.ravel() + 0.2)], 1)  # x = 0.1, facing +x

    def lit(pts):
        depth, _ = zbuffer_splat(CAM, pts, SplatConfig(voxel=0.002))
        values = lambert(depth, CAM, 0.5, 1.5)[np.isfinite(depth)]
        assert len(values) > 500
        return float(np.median(values))

    assert lit(table) > lit(wall) + 0.1


def test_held_object_gets_a_rim_and_the_region_draws_the_eye():
    """Held-object pixels get a coloured rim; pixels far from the region are dimmed, near ones are not."""
    rgb = np.full((64, 64, 3), 200, np.uint8)
    depth = np.full((64, 64), 0.7, np.float32)
    label = np.full((64, 64), int(PointLabel.SCENE), np.int8)
    label[25:40, 25:40] = int(PointLabel.HELD)
    cfg = ShadingConfig(edl_strength=0.0, lambert=0.0)
    out = shade_panel(rgb, depth, label, CAM, cfg)
    assert out[25, 30].tolist() == list(HELD_COLOR) and out[32, 32].tolist() == [200, 200, 200]
    centre = CAM.unproject(np.array([32.0, 32.0]), 0.7)
    f = focus(depth, CAM, centre, reach=0.05, dim=0.7)
    assert f[32, 32] == pytest.approx(1.0) and f[0, 0] == pytest.approx(0.7)


def test_config_is_validated():
    """Out-of-range strengths are refused."""
    with pytest.raises(ValueError, match="focus_dim"):
        ShadingConfig(focus_dim=0.0)
    with pytest.raises(ValueError, match="edl_radius"):
        ShadingConfig(edl_radius=0)
