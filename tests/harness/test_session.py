"""Tests for the harness: every tool bound to the real world, bad calls never move the robot."""

import numpy as np
import pytest

from waa.harness import Harness
from waa.world import make_world


@pytest.fixture(scope="module")
def harness():
    world = make_world("robosuite/lift", 2)
    h = Harness(world)
    h.build_canvas()
    yield h
    h.close()
    world.close()


def _q(h):
    return h.world.robot_state().joint_positions.copy()


def test_every_main_tool_is_bound(harness):
    """No main-agent tool is left without a handler (imagination/skill tools answer 'not configured')."""
    assert harness.registry.unbound() == []


@pytest.mark.parametrize(
    "name,args,needle",
    [
        ("execute_action", {"action_id": "action_99"}, "action_99"),
        ("execute_action", {"action_id": 5}, "action_id"),
        ("preview_pose", {"point_id": "point_1", "offset_xyz_m": [0, 0]}, "offset_xyz_m"),
        ("rotate_tcp_delta", {"angle_deg": 45}, "angle_deg"),
        ("move_tcp_delta", {"axis": "sideways", "end": [10, 10]}, "axis"),
        ("move_tcp_delta", {"axis": "horizontal", "end": [5000, 5000]}, "canvas"),
        ("propose_grasps", {"region_id": "seed_1"}, "seed_1"),
        ("detect_region", {"query": "purple elephant"}, "candidates"),
        ("teleport", {}, "teleport"),
        ("close_gripper", "{not json", "JSON"),
    ],
)
def test_bad_calls_are_refused_and_nothing_moves(harness, name, args, needle):
    """Wrong types, unknown ids, out-of-range values, unknown tools: refused with the reason; robot unmoved."""
    harness.build_canvas()
    q0 = _q(harness)
    _, fb = harness.call(name, args)
    assert not fb.ok
    assert needle.lower() in fb.message.lower()
    assert not fb.moved_robot
    np.testing.assert_allclose(_q(harness), q0, atol=1e-6)


def test_infeasible_proposal_is_refused_feasible_one_moves(harness):
    """Executing a proposal inside the table is refused; a feasible one moves the robot."""
    harness.build_canvas()
    _, fb = harness.call("detect_region", {"query": "red cube"})
    assert fb.ok
    _, fb = harness.call("locate_point", {"query": "red cube"})
    point = fb.data["point_id"]
    _, fb = harness.call("preview_pose", {"point_id": point, "offset_xyz_m": [0.0, 0.0, -0.2]})
    assert fb.ok and fb.data["feasible"] is False
    q0 = _q(harness)
    _, fb = harness.call("execute_action", {"action_id": fb.data["action_id"]})
    assert not fb.ok and not fb.moved_robot
    np.testing.assert_allclose(_q(harness), q0, atol=1e-6)
    _, fb = harness.call("preview_pose", {"point_id": point, "offset_xyz_m": [0.0, 0.0, 0.15]})
    assert fb.data["feasible"] is True
    target = np.array(fb.data["position"])
    _, fb = harness.call("execute_action", {"action_id": fb.data["action_id"]})
    assert fb.ok and fb.moved_robot
    assert np.linalg.norm(harness.world.robot_state().tcp_position - target) < 0.005


def test_expired_proposal_is_refused(harness):
    """A proposal made before the robot moved cannot be executed afterwards."""
    harness.build_canvas()
    _, fb = harness.call("locate_point", {"query": "red cube"})
    _, fb = harness.call("preview_pose", {"point_id": fb.data["point_id"], "offset_xyz_m": [0.02, 0.0, 0.12]})
    action = fb.data["action_id"]
    harness.call("rotate_tcp_delta", {"angle_deg": 5})
    q0 = _q(harness)
    _, fb = harness.call("execute_action", {"action_id": action})
    assert not fb.ok and "expired" in fb.message.lower()
    np.testing.assert_allclose(_q(harness), q0, atol=1e-6)


def test_privileged_backends_are_named(harness):
    """The sim grounding and the planning scene are reported as privileged backends."""
    backends = {(role, name): priv for role, name, priv in harness.backends()}
    assert backends[("grounding", "sim")] is True
    assert backends[("planning_scene", "sim")] is True


class _Skills:
    """The least a skill provider needs: a catalogue and a consult handler."""

    def catalogue(self) -> str:
        return "- pick_place: pick a thing up and put it down"

    def consult(self, h, args):
        from waa.tools import Feedback

        return Feedback(True, f"consulted {args.skill_id}")


def test_consult_mmskill_is_offered_only_with_a_skill_library():
    """Without skills the function is not in the tool set (a call to it is an unknown tool); enabling skills adds
    it and keeps what was bound before (the Imagination Agent)."""
    from waa.tools import Feedback

    world = make_world("robosuite/lift", 2)
    h = Harness(world)
    try:
        assert "consult_mmskill" not in h.registry and "imagine_action" in h.registry
        assert "consult_mmskill" not in {t["function"]["name"] for t in h.registry.openai_tools()}
        _, fb = h.call("consult_mmskill", {"skill_id": "pick_place"})
        assert not fb.ok and "There is no tool named 'consult_mmskill'" in fb.message
        assert h.skill_catalogue() == "" and h.skill_images() == []

        class Imagination:
            def imagine(self, harness, args):
                return Feedback(True, "imagined")

        h.enable_imagination(Imagination())
        h.enable_skills(_Skills())
        assert "consult_mmskill" in h.registry and h.registry.unbound() == []
        assert h.call("consult_mmskill", {"skill_id": "pick_place"})[1].message == "consulted pick_place"
        assert h.call("imagine_action", {"instruction": "look"})[1].message == "imagined"
        assert h.skill_mode() == "agent"
    finally:
        h.close()
        world.close()
