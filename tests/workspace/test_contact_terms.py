"""Tests of the individual terms of the Contact-view objective (eq. 2)."""

import numpy as np

from tests.workspace.synthetic import box_points
from waa.workspace.contact_terms import (
    framing_score,
    horizontal_angle_deg,
    redundancy_penalty,
    stability_penalty,
    visibility_score,
    visible_fraction,
)
from waa.world.camera import Camera

CENTER = np.array([0.5, 0.0, 0.1])
REGION = box_points(CENTER, [0.02, 0.02, 0.02], 0.004)


def _cam(eye, size=160, fovy=40.0):
    return Camera.look_at("c", eye, CENTER, size, size, fovy)


def test_obstacle_between_view_and_region_lowers_visibility():
    """A wall placed between a candidate camera and the region lowers its S_vis."""
    cam = _cam(CENTER + [0.5, 0.0, 0.2])
    free = visibility_score(cam, REGION, REGION[:50], np.zeros((0, 3)))
    wall = box_points(CENTER + [0.25, 0.0, 0.1], [0.005, 0.12, 0.12], 0.006)
    blocked = visibility_score(cam, REGION, REGION[:50], wall)
    other_side = visibility_score(_cam(CENTER + [-0.5, 0.0, 0.2]), REGION, REGION[:50], wall)
    assert free > 0.3 and blocked < 0.1 * free
    assert other_side > 0.3  # the wall only hides the region from its own side


def test_region_outside_the_image_is_not_visible():
    """Targets behind the camera or outside its image count as unseen."""
    cam = _cam(CENTER + [0.5, 0.0, 0.2])
    behind = REGION + [1.5, 0.0, 0.5]
    assert visible_fraction(cam, behind, np.zeros((0, 3))) == 0.0


def test_framing_prefers_the_region_filling_the_target_fraction():
    """A camera at a framing distance scores higher than one far away or one too close."""
    d = lambda r: CENTER + np.array([r, 0.0, 0.0])  # noqa: E731
    near, good, far = (framing_score(_cam(d(r)), REGION, target_fill=0.3) for r in (0.06, 0.13, 1.5))
    assert good > far and good > near and good > 0.5


def test_redundancy_high_for_same_direction_low_for_orthogonal():
    """E_red is largest for identical directions and zero for horizontal orthogonal views."""
    a, b = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    assert redundancy_penalty(a, a) == 1.0
    assert redundancy_penalty(a, b) == 0.0
    assert redundancy_penalty(a, b, fg=a) == 0.5


def test_stability_zero_for_same_view_and_grows_with_change():
    """E_stab is 0 without change and grows with rotation and displacement."""
    c0 = _cam(CENTER + [0.5, 0.0, 0.2])
    c1 = _cam(CENTER + [0.5, 0.05, 0.2])
    c2 = _cam(CENTER + [0.0, 0.5, 0.2])
    assert stability_penalty(c0, None) == 0.0
    assert stability_penalty(c0, c0) < 1e-6
    assert 0 < stability_penalty(c1, c0) < stability_penalty(c2, c0)


def test_horizontal_angle():
    """Cameras on the +x and +y axes see the region along horizontally orthogonal directions."""
    a = _cam(CENTER + [0.5, 0.0, 0.3])
    b = _cam(CENTER + [0.0, 0.5, 0.1])
    assert abs(horizontal_angle_deg(a, b) - 90.0) < 1e-6
