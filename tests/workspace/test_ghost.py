"""Tests of the ghost preview drawing."""

import numpy as np
import pytest

from waa.workspace.ghost import GHOST_COLOR, GhostSpec, draw_ghost
from waa.world.camera import Camera

CAM = Camera.look_at("c", [0.6, 0.0, 0.4], [0.0, 0.0, 0.0], 64, 64, 40.0)


def _square(z):
    xs, ys = np.meshgrid(np.linspace(-0.03, 0.03, 20), np.linspace(-0.03, 0.03, 20))
    return np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, z)], 1)


def test_spec_validation():
    """A goal needs 7 finite angles and a plausible opening."""
    GhostSpec(tuple([0.0] * 7), 0.04)
    with pytest.raises(
        ValueError, match=r"q_goal must be 7 finite joint angles, got \[0\.0, 0\.0, 0\.0, 0\.0, 0\.0, 0\.0\]"
    ):
        GhostSpec(tuple([0.0] * 6))
    with pytest.raises(ValueError, match=r"gripper_opening must lie in \[0, 0\.1\] m, got 0\.5"):
        GhostSpec(tuple([0.0] * 7), gripper_opening=0.5)


def test_ghost_in_front_is_stronger_than_behind():
    """Ghost pixels in front of the scene blend strongly purple, hidden ones faintly."""
    rgb = np.full((64, 64, 3), 100, np.uint8)
    far = np.full((64, 64), 10.0, np.float32)
    near = np.full((64, 64), 0.05, np.float32)
    pts = _square(0.0)
    front = draw_ghost(rgb, far, CAM, pts)
    behind = draw_ghost(rgb, near, CAM, pts)
    col = np.asarray(GHOST_COLOR, float)
    dist = lambda img: np.linalg.norm(img.astype(float) - col, axis=2).min()  # noqa: E731
    assert dist(front) < dist(behind) < np.linalg.norm(100 - col)
    assert (np.abs(front.astype(int) - 100).sum(axis=2) > 0).sum() > 20  # the ghost covers a patch
    assert np.array_equal(rgb, np.full((64, 64, 3), 100, np.uint8))  # input untouched
