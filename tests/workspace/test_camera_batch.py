"""Tests of the camera batch used to score view candidates."""

import numpy as np
import pytest

from waa.workspace.camera_batch import CameraBatch
from waa.world.camera import Camera

EYES = np.array([[1.0, 0.2, 0.6], [0.3, -0.8, 0.4], [-0.5, 0.5, 0.9]])


def test_look_at_and_projection_match_camera():
    """Batch look_at builds the same poses as Camera.look_at, and projects the same pixels."""
    b = CameraBatch.look_at(EYES, np.zeros(3), 96, 64, 45.0)
    pts = np.random.default_rng(1).uniform(-0.2, 0.2, (50, 3))
    uv, z = b.project(pts)
    for i, eye in enumerate(EYES):
        cam = Camera.look_at("c", eye, np.zeros(3), 96, 64, 45.0)
        assert np.allclose(b.camera(i, "c").T_base_cam, cam.T_base_cam, atol=1e-12)
        uv1, z1 = cam.project(pts)
        assert np.allclose(uv[i], uv1, atol=1e-9) and np.allclose(z[i], z1, atol=1e-12)


def test_pixels_mark_points_outside_as_minus_one():
    """Points behind a camera or outside its image get column and row -1."""
    b = CameraBatch.look_at(EYES[:1], np.zeros(3), 32, 32, 30.0)
    col, row, _ = b.pixels(np.array([[0.0, 0.0, 0.0], 2 * EYES[0], [0.0, 5.0, 0.0]]))
    assert col[0, 0] >= 0 and row[0, 0] >= 0
    assert col[0, 1] == -1 and col[0, 2] == -1


def test_resized_and_from_cameras():
    """from_cameras round-trips cameras; resizing scales the intrinsics; mixed intrinsics are refused."""
    cams = [Camera.look_at("c", e, np.zeros(3), 64, 64, 40.0) for e in EYES]
    b = CameraBatch.from_cameras(cams)
    assert np.allclose(b.forwards, [c.forward for c in cams])
    assert np.isclose(b.resized(32, 32).K[0, 0], cams[0].K[0, 0] / 2)
    with pytest.raises(ValueError, match=r"cameras of a batch must share intrinsics and image size"):
        CameraBatch.from_cameras([cams[0], cams[1].resized(32, 32)])
