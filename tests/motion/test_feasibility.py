"""Feasibility reports."""

import pytest

from waa.motion.collision import Contact
from waa.motion.feasibility import Feasibility, Reason
from waa.perception.grounding.sim_names import PRIVILEGED_KEY


def test_failure_needs_a_real_reason():
    """A failure cannot carry the OK reason."""
    with pytest.raises(ValueError, match="reason other than OK"):
        Feasibility.failure(Reason.OK, "nope")


def test_to_dict_keeps_the_contacts_privileged():
    """The JSON form carries the reason value; the contacts' simulator names are under the privileged key."""
    contacts = [Contact("robot0_link7", "table", 0.004), Contact("robot0_link7", "table", 0.001)]
    f = Feasibility.failure(Reason.TARGET_IN_COLLISION, "in collision", contacts, stage="prepose")
    d = f.to_dict()
    assert d["ok"] is False and d["reason"] == "target_in_collision" and d["stage"] == "prepose"
    listed = d[PRIVILEGED_KEY]["contacts"]
    assert listed == [{"robot_part": "robot0_link7", "other": "table", "depth_m": 0.004, "self_collision": False}]
    assert "contacts" not in d and "robot0_link7" not in repr({k: v for k, v in d.items() if k != PRIVILEGED_KEY})


def test_listed_contacts_follow_the_message():
    """A failure whose message lists no contact says so in its data too."""
    f = Feasibility.failure(Reason.PLANNING_FAILED, "rests on it", [Contact("held cube", "table", 0.006)], [])
    assert f.to_dict()[PRIVILEGED_KEY]["contacts"] == []
