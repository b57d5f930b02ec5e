"""Tests for the pinhole camera model."""

import numpy as np
import pytest

from waa.world.camera import Camera


@pytest.fixture
def cam() -> Camera:
    return Camera.look_at("c", eye=[1.2, 0.4, 0.8], target=[0.5, 0.0, 0.0], width=320, height=240, fovy_deg=50)


def test_project_unproject_round_trip(cam):
    """Projecting points and lifting them with their depth recovers them exactly."""
    rng = np.random.default_rng(0)
    pts = rng.uniform([0.2, -0.3, -0.1], [0.8, 0.3, 0.3], size=(200, 3))
    uv, z = cam.project(pts)
    assert np.all(z > 0)
    back = cam.unproject(uv, z)
    np.testing.assert_allclose(back, pts, atol=1e-9)


def test_look_at_centres_target(cam):
    """The look-at target lands on the principal point."""
    uv, z = cam.project([0.5, 0.0, 0.0])
    np.testing.assert_allclose(uv, [160.0, 120.0], atol=1e-9)
    assert z == pytest.approx(np.linalg.norm(np.array([1.2, 0.4, 0.8]) - [0.5, 0.0, 0.0]))


def test_image_down_is_world_down(cam):
    """With +z up, a point above the target projects higher in the image (smaller v)."""
    (_, v_low), _ = cam.project([0.5, 0.0, 0.0])
    (_, v_high), _ = cam.project([0.5, 0.0, 0.1])
    assert v_high < v_low


def test_rays_pass_through_points(cam):
    """The ray through a projected point passes through that point."""
    p = np.array([0.6, 0.1, 0.05])
    uv, _ = cam.project(p)
    o, d = cam.rays(uv)
    t = np.dot(p - o, d)
    np.testing.assert_allclose(o + t * d, p, atol=1e-9)
    assert np.linalg.norm(d) == pytest.approx(1.0)


def test_unproject_depth_image_matches_pointwise(cam):
    """Lifting a constant depth image agrees with per-pixel unprojection."""
    depth = np.full((240, 320), 1.5)
    depth[0, 0] = np.inf
    pts, flat = cam.unproject_depth(depth, stride=7)
    assert 0 not in flat
    rows, cols = np.divmod(flat, 320)
    np.testing.assert_allclose(pts, cam.unproject(np.column_stack([cols + 0.5, rows + 0.5]), 1.5))


def test_resized_keeps_rays(cam):
    """Resizing scales intrinsics so the same ray goes through the corresponding pixel."""
    small = cam.resized(160, 120)
    _, d1 = cam.rays([100.0, 60.0])
    _, d2 = small.rays([50.0, 30.0])
    np.testing.assert_allclose(d1, d2, atol=1e-12)


def test_dict_round_trip(cam):
    """A camera survives serialisation."""
    c2 = Camera.from_dict(cam.to_dict())
    np.testing.assert_allclose(c2.K, cam.K)
    np.testing.assert_allclose(c2.T_base_cam, cam.T_base_cam)


def test_rejects_bad_rotation():
    """A non-rotation extrinsic is refused."""
    T = np.eye(4)
    T[0, 0] = 2.0
    with pytest.raises(ValueError, match="rotation"):
        Camera("bad", 10, 10, np.eye(3), T)


def test_rejects_bad_point_shape(cam):
    """Points with the wrong number of coordinates are refused with the shape."""
    with pytest.raises(ValueError, match="3 coordinates"):
        cam.project([1.0, 2.0])
