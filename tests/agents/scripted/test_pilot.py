"""Tests of the scripted pilot's construction."""

import pytest

from waa.agents.scripted.pilot import ScriptedConfig, ScriptedPilot


def test_scripted_pilot_options_override_its_config():
    """Keyword options set fields of the scripted config and are validated like it."""
    assert ScriptedPilot(max_grasp_seeds=6).config.max_grasp_seeds == 6
    assert ScriptedPilot(ScriptedConfig(release_gap_m=0.02), max_grasp_seeds=2).config.release_gap_m == 0.02
    with pytest.raises(ValueError, match="max_grasp_seeds >= 1"):
        ScriptedPilot(max_grasp_seeds=0)
    with pytest.raises(TypeError, match="nonsense"):
        ScriptedPilot(nonsense=1)


def test_fingers_are_tracked_through_the_pilots_own_gripper_calls():
    """A close_gripper answered marks the fingers closed, an open_gripper answered marks them open."""
    from waa.tools import Feedback

    p = ScriptedPilot()
    assert not p.fingers_closed
    p._last_call = ("close_gripper", {}, "")
    p._note_gripper(Feedback(True, "closed on nothing"))
    assert p.fingers_closed
    p._last_call = ("detect_region", {}, "")
    p._note_gripper(Feedback(True, "region_1"))
    assert p.fingers_closed
    p._last_call = ("open_gripper", {}, "")
    p._note_gripper(Feedback(True, "opened to 7.8 cm"))
    assert not p.fingers_closed


def test_a_grasp_rehearsal_opens_closed_fingers_first():
    """With the fingers closed (after a push), the grasp skill opens them before rehearsing a candidate."""
    from waa.agents.scripted.skills import _rehearsed

    p = ScriptedPilot()
    p.fingers_closed = True
    gen = _rehearsed(p, {"seed_id": "seed_3"}, "bowl", [])
    assert next(gen)[0] == "open_gripper"
    p.fingers_closed = False
    assert next(_rehearsed(p, {"seed_id": "seed_3"}, "bowl", []))[0] == "preview_grasp"


def _plan(got: list):
    got.append((yield ("detect_region", {"query": "bowl"}, "find the bowl")))
    got.append((yield ("detect_region", {"query": "bowl"}, "find the bowl again")))
    yield ("move_tcp_delta", {"axis": "vertical", "end": [10, 10]}, "lift")
    yield ("detect_region", {"query": "bowl"}, "find the bowl after the lift")


def test_a_repeated_query_before_any_execution_is_answered_from_memory():
    """The same detect_region asked twice with nothing executed between costs one turn; after an
    execution it is asked again."""
    from waa.tools import Feedback

    p, got = ScriptedPilot(), []
    p._gen = _plan(got)
    assert p._next_call(None, first=True)[2] == "find the bowl"
    answer = Feedback(True, "region_1: 'bowl'", {"region_id": "region_1"})
    assert p._next_call(answer, first=False)[0] == "move_tcp_delta"
    assert got == [answer, answer]
    assert p._next_call(Feedback(True, "moved"), first=False)[2] == "find the bowl after the lift"


def test_query_reuse_can_be_switched_off():
    """With ``reuse_queries=False`` every query the plan asks is issued."""
    from waa.tools import Feedback

    p = ScriptedPilot(reuse_queries=False)
    p._gen = _plan([])
    p._next_call(None, first=True)
    assert p._next_call(Feedback(True, "region_1", {"region_id": "region_1"}), first=False)[2] == "find the bowl again"
