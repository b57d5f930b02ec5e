"""Tests of the fast bulk projection."""

import numpy as np

from waa.world.camera import Camera, project_points

CAM = Camera.look_at("c", [1.0, 0.0, 0.5], [0.0, 0.0, 0.0], 64, 48, 50.0)


def test_project_points_matches_camera_project():
    """The fast projection equals Camera.project."""
    p = np.random.default_rng(0).uniform(-0.3, 0.3, (500, 3))
    uv, z = project_points(CAM, p)
    uv2, z2 = CAM.project(p)
    assert np.allclose(uv, uv2, atol=1e-9) and np.allclose(z, z2, atol=1e-12)
