"""Tests of finding and clearing what stands in a drawer pull's way."""

from __future__ import annotations

import numpy as np
import pytest

from waa.agents.scripted.drawer_path import _CLEAR, _HAND_HALF, _SHIFT, loose_in_way, shift_out, shift_side
from waa.perception.grounding.sim_names import PRIVILEGED_KEY
from waa.tools import Feedback


def _refused(*pairs) -> Feedback:
    """A refused drag's feedback: the contacts its message lists, by their scene names, in the data."""
    listed = [{"robot_part": a, "other": b, "depth_m": 0.001, "self_collision": False} for a, b in pairs]
    return Feedback(
        False,
        "nothing moved: the left finger touches the akita black bowl",
        {"feasibility": {PRIVILEGED_KEY: {"contacts": listed}}},
    )


def test_loose_in_way_keeps_loose_objects_once_in_order():
    """The cabinet's own parts, the table and the robot are not in the way; a bowl and a bottle are, once each."""
    said = [
        _refused(("gripper0_leftfinger", "akita_black_bowl_1"), ("robot0_link6", "table")),
        _refused(
            ("gripper0_right_gripper", "wooden_cabinet_1"),
            ("gripper0_rightfinger", "wine_bottle_1"),
            ("gripper0_leftfinger", "akita_black_bowl_1"),
        ),
    ]
    assert loose_in_way(said, "wooden_cabinet_1") == ["akita_black_bowl_1", "wine_bottle_1"]
    assert loose_in_way([], "wooden_cabinet_1") == []


def test_shift_out_carries_the_near_side_beyond_the_pull_within_bounds():
    """The object's near side along the pull ends the clearance beyond the pull's end, bounded both ways."""
    box = [[0.61, -0.075, -0.006], [0.74, 0.062, 0.037]]
    pull = np.array([0.0, 1.0, 0.0])
    assert shift_out(box, pull, -0.012) == pytest.approx(-0.012 + _CLEAR + 0.075)
    assert shift_out(box, pull, -0.3) == pytest.approx(_SHIFT[0])
    assert shift_out(box, pull, 0.3) == pytest.approx(_SHIFT[1])
    # along -y the near side is the box's other face
    assert shift_out(box, -pull, 0.0) == pytest.approx(np.clip(_CLEAR - (-0.062), *_SHIFT))


def test_shift_side_carries_the_object_past_the_hands_half_width_on_its_own_side():
    """An object off the drawer's axis goes further out on its own side until its near side clears the
    hand's half width; one already clear is carried the least."""
    pull = np.array([0.0, 1.0, 0.0])
    axis = np.array([0.41, -0.15, 0.1])
    bottle = [[0.433, -0.083, -0.011], [0.477, -0.039, 0.136]]  # 2.3 cm to 6.7 cm off the axis towards +x
    sign, d = shift_side(bottle, pull, axis)
    assert sign == -1.0  # +x is the negative side of the across-pull direction (-pull_y, pull_x) = (-1, 0)
    assert d == pytest.approx(_HAND_HALF + _CLEAR - 0.023)
    far = [[0.70, -0.1, 0.0], [0.75, -0.05, 0.1]]
    assert shift_side(far, pull, axis)[1] == pytest.approx(_SHIFT[0])
