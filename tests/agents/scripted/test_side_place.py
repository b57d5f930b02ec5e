"""Tests for the geometry of placing into a compartment from its open side."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.agents.scripted.side_place import (
    BACK_GAP,
    FLOOR_GAP,
    boarded_fixture,
    goal_tcp,
    held_corners,
    open_sides,
    pitched,
)

#: A shelf layer 30 cm wide in x, 17 cm deep in y, 13 cm tall (a LIBERO two-layer shelf's top layer).
SLOT = np.array([[0.40, 0.21, 0.045], [0.70, 0.38, 0.176]])


def _top_down(closing_deg: float) -> list[float]:
    return list(
        (Rotation.from_euler("z", closing_deg, degrees=True) * Rotation.from_euler("x", 180, degrees=True)).as_quat()
    )


def test_boarded_fixture_reads_the_shelf_layers_only():
    """A shelf's top / bottom regions are compartments under a board; other targets are reached from above."""
    assert boarded_fixture("top region of the shelf") == "shelf"
    assert boarded_fixture("bottom region of the cabinet shelf") == "cabinet shelf"
    assert boarded_fixture("top side of the shelf") is None
    assert boarded_fixture("inside of the front compartment of the caddy") is None


def test_open_sides_are_the_long_sides_facing_the_table_first():
    """The long sides' outward normals, the one facing the table's middle first."""
    first, second = open_sides(SLOT, [0.5, -0.1, 0.0])
    assert first.tolist() == [0.0, -1.0, 0.0] and second.tolist() == [0.0, 1.0, 0.0]
    (first, _) = open_sides(SLOT, [0.5, 0.9, 0.0])
    assert first.tolist() == [0.0, 1.0, 0.0]


@pytest.mark.parametrize("closing", [0.0, 54.0, -100.0])
def test_pitched_hand_points_into_the_compartment(closing):
    """Each turn points the hand's approach (+Z) along the inward direction, its closing direction level."""
    inward = np.array([0.0, 1.0, 0.0])
    turns = pitched(_top_down(closing), inward)
    assert len(turns) == 2
    for turn in turns:
        m = (turn * Rotation.from_quat(_top_down(closing))).as_matrix()
        assert np.allclose(m[:, 2], inward, atol=1e-9)
        assert abs(m[2, 0]) < 1e-9


def test_held_corners_recover_a_turned_book():
    """A 3 x 11 cm book pinched across its thickness at 30 deg is read back as 3 x 11 cm, not its 12 cm-wide box."""
    c = np.array([np.cos(np.pi / 6), np.sin(np.pi / 6)])
    d = np.array([-c[1], c[0]])
    foot = np.array([i * 0.015 * c + j * 0.055 * d for i in (-1, 1) for j in (-1, 1)])
    box = [[*foot.min(axis=0), 0.0], [*foot.max(axis=0), 0.13]]
    rel = held_corners(box, [0.0, 0.0, 0.15], _top_down(30.0))
    assert np.ptp(rel @ np.append(c, 0.0)) == pytest.approx(0.03, abs=1e-6)
    assert np.ptp(rel @ np.append(d, 0.0)) == pytest.approx(0.11, abs=1e-6)


def test_goal_rests_the_object_inside_or_refuses_it():
    """The turned object sits FLOOR_GAP above the floor, short of the far side; one too tall is refused."""
    inward = np.array([0.0, 1.0, 0.0])
    lying = np.array([[x, y, z] for x in (-0.015, 0.015) for y in (-0.02, 0.12) for z in (-0.04, 0.04)])
    goal = goal_tcp(SLOT, lying, inward)
    placed = lying + goal
    assert placed[:, 2].min() == pytest.approx(SLOT[0, 2] + FLOOR_GAP)
    assert placed[:, 1].max() <= SLOT[1, 1] - BACK_GAP + 1e-9
    assert SLOT[0, 0] < placed[:, 0].min() and placed[:, 0].max() < SLOT[1, 0]
    upright = lying * [1.0, 1.0, 2.0]
    assert goal_tcp(SLOT, upright, inward) is None
    nearly = lying * [1.0, 1.0, 1.5]  # 12 cm in a 13.1 cm layer: midway up, not FLOOR_GAP above the floor
    placed = nearly + goal_tcp(SLOT, nearly, inward)
    assert placed[:, 2].min() - SLOT[0, 2] == pytest.approx(SLOT[1, 2] - placed[:, 2].max())
