"""The control context: memory, budgets, pending action and its compact rendering."""

import pytest

from waa.workspace.control import ControlConfig, ControlContext


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_paper_budgets_are_the_defaults():
    """Defaults follow the paper: 50 turns, 50 physical operations, one hour, 6 Imagination turns."""
    c = ControlConfig()
    assert (c.max_turns, c.max_physical_ops, c.max_wall_s, c.max_imagination_turns) == (50, 50, 3600.0, 6)


def test_moving_call_counts_and_expires_pending_action():
    """A call that moved the robot counts as a physical operation and expires the pending action."""
    ctx = ControlContext()
    action = ctx.references.add("action", None, "grasp seed_1")
    ctx.record("preview_grasp", {"seed_id": "seed_1"}, True, f"{action.id} planned", False)
    assert ctx.references.pending_action() is action
    ctx.record("close_gripper", {}, True, "closed, opening 2.1 cm", True)
    assert ctx.turns == 2 and ctx.physical_ops == 1
    assert ctx.references.pending_action() is None


def test_budgets_stop_the_episode():
    """Each budget, when used up, gives the reason to stop."""
    clock = FakeClock()
    ctx = ControlContext(ControlConfig(max_turns=3, max_physical_ops=2, max_wall_s=60), clock=clock)
    assert ctx.budget_exhausted() is None
    ctx.record("open_gripper", {}, True, "opened", True)
    ctx.record("open_gripper", {}, True, "opened", True)
    assert "physical-operation budget used (2/2)" in ctx.budget_exhausted()
    ctx = ControlContext(ControlConfig(max_turns=1), clock=clock)
    ctx.record("detect_region", {"query": "bowl"}, False, "no match", False)
    assert "turn budget used (1/1" in ctx.budget_exhausted()
    ctx = ControlContext(ControlConfig(max_wall_s=60), clock=clock)
    clock.t += 61
    assert "time budget used" in ctx.budget_exhausted()


def test_render_is_compact_and_complete():
    """The rendering has every section, shows only recent memory, and stays short."""
    ctx = ControlContext(ControlConfig(memory_shown=3, feedback_chars=40), clock=FakeClock())
    ctx.references.add("region", None, "black bowl")
    for i in range(5):
        ctx.record("rotate_tcp_delta", {"angle_deg": 5.0}, True, f"rotated {i} " + "x" * 80, True)
    ctx.references.add("action", None, "lift 5 cm")
    ctx.set_skill_guidance("keep the gripper closed while carrying")
    text = ctx.render()
    assert text.splitlines()[0] == "BUDGET: turn 6/50, physical ops 5/50, time 0:00/60:00"
    assert "(2 earlier turns omitted)" in text and "t1 " not in text and "t5 rotate_tcp_delta(angle_deg=5)" in text
    assert "PENDING ACTION: action_2 lift 5 cm (not executed)" in text
    assert "VALID REFERENCES: region_1 (black bowl); action_2 (lift 5 cm)" in text
    assert "SKILL GUIDANCE: keep the gripper closed" in text
    assert max(len(line) for line in text.splitlines()) < 160


def test_empty_context_render():
    """Before any turn the context says so instead of leaving sections empty."""
    text = ControlContext().render()
    assert "(none yet)" in text and "PENDING ACTION: none" in text and "VALID REFERENCES: none" in text


def test_snapshot_is_json_able():
    """The snapshot for the trace is plain JSON."""
    import json

    ctx = ControlContext()
    ctx.record("finish_task", {"success": True}, True, "episode ended", False)
    snap = json.loads(json.dumps(ctx.snapshot()))
    assert snap["memory"][0]["tool"] == "finish_task" and snap["physical_ops"] == 0


def test_config_validation():
    """Non-positive budgets are refused."""
    with pytest.raises(ValueError, match="max_turns must be >= 1"):
        ControlConfig(max_turns=0)
    with pytest.raises(ValueError, match="max_wall_s must be positive"):
        ControlConfig(max_wall_s=0)


def test_skill_guidance_expires_at_the_next_physical_operation():
    """Guidance survives queries, expires when a call moves the robot and the context says why; the skill text stays."""
    ctx = ControlContext()
    ctx.record("detect_region", {"query": "bowl"}, True, "region_1", False)
    ctx.set_skill_consultation("stack", "SKILL stack text", "applicable; rim hidden")
    ctx.record("consult_mmskill", {"skill_id": "stack"}, True, "guidance", False)
    ctx.record("locate_point", {"query": "plate"}, True, "point_1", False)
    text = ctx.render()
    line = "SKILL GUIDANCE (turn 2, for the scene and pending action of then; it expires when either changes): "
    assert line + "applicable; rim hidden" in text
    assert "SKILL stack text" in text
    ctx.record("close_gripper", {}, True, "closed", True)
    text = ctx.render()
    assert ctx.skill_guidance is None and "applicable; rim hidden" not in text
    assert "SKILL GUIDANCE: expired: the guidance for stack from turn 2 expired when turn 4 (close_gripper)" in text
    assert "ACTIVE SKILL" in text and "SKILL stack text" in text
    assert ctx.snapshot()["skill_guidance_expired"] == ctx.skill_guidance_expired


def test_a_failed_consultation_keeps_the_text_without_guidance():
    """A consultation without guidance shows the skill text and no guidance line; a new one clears the expiry note."""
    ctx = ControlContext()
    ctx.set_skill_consultation("stack", "old text", "fine")
    ctx.record("open_gripper", {}, True, "opened", True)
    ctx.set_skill_consultation("pick_place", "new text", None)
    text = ctx.render()
    assert "new text" in text and "old text" not in text and "SKILL GUIDANCE" not in text
