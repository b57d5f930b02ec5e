"""Tests of the image-space robot self-filter."""

import numpy as np

from waa.perception.sources.robot_mask import mask_robot, robot_depth
from waa.world.camera import Camera

CAM = Camera.look_at("test", [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], 64, 64, 60.0)


def _plate(z: float, half: float, spacing: float) -> np.ndarray:
    """Samples on a horizontal square of half size ``half`` at height ``z``."""
    g = np.arange(-half, half + 1e-9, spacing)
    x, y = np.meshgrid(g, g)
    return np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], axis=1)


def test_robot_depth_closes_the_gaps_between_samples():
    """Samples spaced wider than a pixel still give a closed square of their depth, nothing outside."""
    robot = _plate(0.5, 0.1, 0.012)  # ~1.2 px apart at 0.5 m
    d = robot_depth(CAM, robot, 0.012)
    uv, _ = CAM.project(robot)
    lo, hi = np.ceil(uv.min(axis=0)).astype(int), np.floor(uv.max(axis=0)).astype(int)
    inner = d[lo[1] : hi[1], lo[0] : hi[0]]
    assert np.allclose(inner, 0.5, atol=1e-4)
    assert np.isinf(d[:5, :5]).all()


def test_mask_drops_what_the_robot_hides_and_keeps_what_is_in_front():
    """Pixels behind the robot (the table) or at its depth become empty; a surface in front stays."""
    robot = _plate(0.5, 0.1, 0.005)
    table = np.full((64, 64), 1.0, np.float32)
    masked = mask_robot(table, CAM, robot, 0.005, margin=0.005)
    covered = np.isfinite(robot_depth(CAM, robot, 0.005))
    assert covered.sum() > 100
    assert np.isinf(masked[covered]).all() and np.all(masked[~covered] == 1.0)
    in_front = np.full((64, 64), 0.3, np.float32)
    assert np.array_equal(mask_robot(in_front, CAM, robot, 0.005), in_front)


def test_robot_behind_the_camera_masks_nothing():
    """Samples behind the optical centre project nowhere."""
    robot = _plate(1.5, 0.1, 0.01)
    assert np.isinf(robot_depth(CAM, robot, 0.01)).all()
