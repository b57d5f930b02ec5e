"""Tests of reading refused rehearsals: what the hand touched, and a mere graze of the table."""

import pytest

from waa.agents.scripted.refusals import blockers, free_part, grazes_table, held_touches, prepose_refused

GRAZE = (
    "action_6: TCP target [0.344, 0.044, 0.030] m — NOT executable (target_in_collision): the target pose is in "
    "collision: gripper0_rightfinger touches living_room_table (within 0.7 mm of the clearance); "
    "gripper0_leftfinger touches living_room_table (within 0.6 mm of the clearance)"
)
CABINET = (
    "NOT executable (target_in_collision): the target pose is in collision: gripper0_right_gripper touches "
    "wooden_cabinet_1 (10.8 mm deep); robot0_link6 touches akita_black_bowl_1 (34.6 mm deep)"
)


def test_a_graze_of_the_table_is_told_from_a_collision():
    """Fingertips within the table's clearance margin, and nothing else: a graze; anything deeper is not."""
    assert grazes_table(GRAZE) == 0.0
    assert grazes_table("gripper0_leftfinger touches living_room_table (0.4 mm deep)") == 0.0004
    assert grazes_table(CABINET) is None
    assert grazes_table("gripper0_right_gripper touches table (52.3 mm deep)") is None
    assert grazes_table("out of reach") is None


def test_blockers_leave_out_the_object_the_table_and_the_robot():
    """What the hand met, other than the object it reaches for."""
    assert blockers(CABINET, "akita_black_bowl_1") == ["wooden_cabinet_1"]
    assert blockers(GRAZE, "cream_cheese_1") == []


def test_a_refusal_at_the_pre_pose_is_told_from_one_at_the_grasp():
    """Only a rehearsal whose approach failed where it starts reads as refused at the pre-pose."""
    at_start = (
        "NOT executable (target_in_collision): the pre-pose 6 cm before the target fails: the target pose is in "
        "collision: gripper0_right_gripper touches wooden_cabinet_1 (4.5 mm deep)"
    )
    assert prepose_refused(at_start)
    assert not prepose_refused(CABINET)
    assert not prepose_refused(GRAZE)


def test_what_the_held_object_touches():
    """The neighbours a refused motion names for the held object, the table and the robot left out."""
    lift = (
        "the straight-line motion collides after 0%: held chocolate_pudding_1 touches akita_black_bowl_1 "
        "(0.4 mm deep); held chocolate_pudding_1 touches akita_black_bowl_1 (0.3 mm deep); "
        "held chocolate_pudding_1 touches main_table (1.0 mm deep)"
    )
    assert held_touches(lift) == ["akita_black_bowl_1"]
    assert held_touches(CABINET) == []


def test_the_free_part_of_a_refused_motion():
    """How much of a straight-line motion was free before it collided, a margin off; 0 when unsaid."""
    assert free_part("nothing moved: the straight-line motion collides after 62%: gripper0 touches x") == (
        pytest.approx(0.52)
    )
    assert free_part("the straight-line motion collides after 5%: ...") == 0.0
    assert free_part(CABINET) == 0.0
