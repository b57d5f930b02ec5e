"""Feasibility reports."""

import pytest

from waa.motion.collision import Contact
from waa.motion.feasibility import Feasibility, Reason


def test_failure_needs_a_real_reason():
    """A failure cannot carry the OK reason."""
    with pytest.raises(ValueError):
        Feasibility.failure(Reason.OK, "nope")


def test_to_dict_names_the_contacts():
    """The JSON form carries the reason value and readable contacts."""
    f = Feasibility.failure(Reason.TARGET_IN_COLLISION, "in collision", [Contact("robot0_link7", "table", 0.004)])
    d = f.to_dict()
    assert d["ok"] is False and d["reason"] == "target_in_collision"
    assert "robot0_link7 touches table (4.0 mm deep)" in d["contacts"][0]
