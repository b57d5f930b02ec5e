"""Tests of z-buffered splat rendering and the fast projection."""

import numpy as np

from waa.perception.labels import PointLabel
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
