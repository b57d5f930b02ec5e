"""Tests of reading refused rehearsals from their data: what the hand touched, and a mere graze of the table."""

import pytest

from waa.agents.scripted.refusals import (
    blockers,
    contacts,
    free_part,
    grazes_table,
    held_touches,
    out_of_reach,
    prepose_refused,
    rests,
    touched,
    touched_in_note,
)
from waa.perception.grounding.sim_names import PRIVILEGED_KEY
from waa.tools import Feedback


def _c(part: str, other: str, depth_m: float) -> dict:
    return {"robot_part": part, "other": other, "depth_m": depth_m, "self_collision": False}


GRAZE = [
    _c("gripper0_rightfinger", "living_room_table", -0.0007),
    _c("gripper0_leftfinger", "living_room_table", -6e-4),
]
CABINET = [_c("gripper0_right_gripper", "wooden_cabinet_1", 0.0108), _c("robot0_link6", "akita_black_bowl_1", 0.0346)]


def _refused(listed: list[dict], **where) -> Feedback:
    """A refused rehearsal's feedback as the harness gives it: words in the message, names in the data."""
    feas = {"ok": False, "reason": "target_in_collision", "stage": None, "collides_after_pct": None}
    feas.update(where)
    feas[PRIVILEGED_KEY] = {"contacts": listed}
    return Feedback(True, "action_6: NOT executable: the left finger touches the table", {"feasibility": feas})


def test_a_graze_of_the_table_is_told_from_a_collision():
    """Fingertips within the table's clearance margin, and nothing else: a graze; anything deeper is not."""
    assert grazes_table(GRAZE) == 0.0
    assert grazes_table([_c("gripper0_leftfinger", "living_room_table", 0.00041)]) == 0.0004  # as the message says it
    assert grazes_table(CABINET) is None
    assert grazes_table([_c("gripper0_right_gripper", "table", 0.0523)]) is None
    assert grazes_table([_c("gripper0_right_gripper", "table", 0.00296)]) is None  # says "3.0 mm deep"
    assert grazes_table([]) is None


def test_blockers_leave_out_the_object_the_table_and_the_robot():
    """What the hand met, other than the object it reaches for."""
    assert blockers(CABINET, "akita_black_bowl_1") == ["wooden_cabinet_1"]
    assert blockers(GRAZE, "cream_cheese_1") == []
    assert blockers([_c("robot0_link7", "robot0_link3", 0.002), _c("robot0_link7", "held plate_1", 0.01)], "") == []
    assert touched(CABINET + GRAZE) == ["wooden_cabinet_1", "akita_black_bowl_1"]


def test_contacts_come_from_the_data_not_the_message():
    """The listed contacts are read from the feasibility record; a refusal without one lists none."""
    assert contacts(_refused(CABINET)) == CABINET
    assert contacts(Feedback.refused("the left finger touches wooden_cabinet_1 (4.5 mm deep)")) == []


def test_a_refusal_at_the_pre_pose_is_told_from_one_at_the_grasp():
    """Only a rehearsal whose approach failed where it starts reads as refused at the pre-pose."""
    assert prepose_refused(_refused(CABINET, stage="prepose"))
    assert not prepose_refused(_refused(CABINET))
    assert not prepose_refused(Feedback.refused("the pre-pose 6 cm before the target fails"))


def test_what_the_held_object_touches():
    """The neighbours a refused motion names for the held object, the table and the robot left out."""
    lift = [
        _c("held chocolate_pudding_1", "akita_black_bowl_1", 0.0004),
        _c("held chocolate_pudding_1", "akita_black_bowl_1", 0.0003),
        _c("held chocolate_pudding_1", "main_table", 0.001),
    ]
    assert held_touches(lift) == ["akita_black_bowl_1"]
    assert held_touches(CABINET) == []


def test_the_free_part_of_a_refused_motion():
    """How much of a straight-line motion was free before it collided, a margin off; 0 when unsaid."""
    assert free_part(_refused(CABINET, collides_after_pct=62.0)) == pytest.approx(0.52)
    assert free_part(_refused(CABINET, collides_after_pct=5.0)) == 0.0
    assert free_part(_refused(CABINET)) == 0.0


def test_out_of_reach_and_resting_are_read_from_the_data():
    """A motion IK found out of reach, and a lowering that says its object rests, are data flags."""
    assert out_of_reach(_refused([], reason="unreachable", out_of_reach=True))
    assert not out_of_reach(_refused([], reason="unreachable", out_of_reach=False))
    assert rests(Feedback(True, "the held bowl rests on the plate", {"rests": True}))
    assert not rests(Feedback(True, "the held bowl rests on the plate", {}))


def test_the_expert_reads_back_its_own_note_only():
    """Names come back from the expert's own note of refused poses, never from quoted feedback words."""
    note = "open the top drawer — grip: no pose; in the refused poses the hand touches akita_black_bowl_1, the hand "
    note += "touches wine_rack_1; could not reach: the hand touches the wooden cabinet (1.0 mm deep)"
    assert touched_in_note(note) == ["akita_black_bowl_1", "wine_rack_1"]
    assert touched_in_note("every strategy was refused") == []
