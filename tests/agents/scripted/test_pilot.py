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


def _proposals():
    yield ("propose_grasps", {"region_id": "region_1"}, "grasps of the bowl")
    yield ("propose_grasps", {"region_id": "region_1"}, "the bowl again")
    yield ("propose_grasps", {"region_id": "region_2"}, "grasps of the plate")
    yield ("propose_grasps", {"region_id": "region_1"}, "the bowl after the plate")


def test_a_repeated_grasp_proposal_is_reused_only_while_it_is_the_latest():
    """propose_grasps declares the contact target: asked again right away it costs no turn, asked
    again after another region's proposal it is issued (the target must switch back)."""
    from waa.tools import Feedback

    p = ScriptedPilot()
    p._gen = _proposals()
    assert p._next_call(None, first=True)[2] == "grasps of the bowl"
    seeds = Feedback(True, "2 grasp candidates for region_1", {"seeds": []})
    assert p._next_call(seeds, first=False)[2] == "grasps of the plate"
    assert p._next_call(Feedback(True, "1 grasp candidate for region_2", {"seeds": []}), first=False)[2] == (
        "the bowl after the plate"
    )
