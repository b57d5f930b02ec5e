"""Tests of laying a long held object along a narrow goal strip: which regions are strips, how the hand tilts."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.agents.scripted.lay_along import ELONGATION, MAX_WIDTH, strip_axis, tilted

DOWN = Rotation.from_euler("x", 180, degrees=True).as_quat()  # tool +Z pointing down


def test_a_long_narrow_box_is_a_strip_along_its_long_side():
    """A 20 x 1.2 cm region is a strip along x; turned, along y."""
    box = [[0.45, -0.24, 0.22], [0.65, -0.228, 0.237]]
    assert np.allclose(strip_axis(box), [1.0, 0.0, 0.0])
    turned = [[-0.24, 0.45, 0.22], [-0.228, 0.65, 0.237]]
    assert np.allclose(strip_axis(turned), [0.0, 1.0, 0.0])


@pytest.mark.parametrize(
    "size",
    [
        (0.20, 0.20 / ELONGATION * 1.2),  # not elongated enough
        (0.60, MAX_WIDTH * 1.5),  # elongated but too wide: a tray, not a cradle
    ],
)
def test_squat_or_wide_boxes_are_no_strips(size):
    """A region about as wide as long, or wider than a cradle, is not a strip."""
    box = [[0.0, 0.0, 0.0], [size[0], size[1], 0.01]]
    assert strip_axis(box) is None


@pytest.mark.parametrize("tilt", [45.0, 60.0, 90.0])
def test_the_tilted_hand_points_down_towards_the_strip(tilt):
    """Tilted by t from hanging down towards +x, tool +Z leans t towards +x, still in the x-z plane."""
    z = tilted(DOWN, np.array([1.0, 0.0, 0.0]), tilt, 0.0).as_matrix()[:, 2]
    assert z[0] == pytest.approx(np.sin(np.radians(tilt)), abs=1e-9)
    assert z[2] == pytest.approx(-np.cos(np.radians(tilt)), abs=1e-9) and abs(z[1]) < 1e-9


def test_a_turn_swings_the_tilted_hand_about_the_vertical():
    """A 25 deg turn keeps the lean from the vertical and swings its horizontal part by 25 deg."""
    z0 = tilted(DOWN, np.array([0.0, -1.0, 0.0]), 60.0, 0.0).as_matrix()[:, 2]
    z1 = tilted(DOWN, np.array([0.0, -1.0, 0.0]), 60.0, 25.0).as_matrix()[:, 2]
    assert z1[2] == pytest.approx(z0[2])
    swing = np.degrees(np.arctan2(z1[1], z1[0]) - np.arctan2(z0[1], z0[0]))
    assert swing == pytest.approx(25.0)
