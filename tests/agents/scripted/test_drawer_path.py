"""Tests of finding and clearing what stands in a drawer pull's way."""

from __future__ import annotations

import numpy as np
import pytest

from waa.agents.scripted.drawer_path import _CLEAR, _SHIFT, loose_in_way, shift_out


def test_loose_in_way_keeps_loose_objects_once_in_order():
    """The cabinet's own parts, the table and the robot are not in the way; a bowl and a bottle are, once each."""
    said = [
        "collides: gripper0_leftfinger touches akita_black_bowl_1 (within 1.7 mm); robot0_link6 touches table",
        "in collision: gripper0_right_gripper touches wooden_cabinet_1 (5 mm deep); gripper0_rightfinger touches "
        "wine_bottle_1; gripper0_leftfinger touches akita_black_bowl_1",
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
