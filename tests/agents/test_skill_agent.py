"""The Skill Agent over real HTTP: two stages with their own context, bounds, corrections and failures."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from tests.agents.openai_server import FakeOpenAI, closed_port_url, completion, images_of, text_of
from waa.agents.skill_agent import EVIDENCE, GUIDANCE, SkillAgent, SkillAgentConfig
from waa.harness import Harness
from waa.models.config import ModelConfig
from waa.skills import SkillLibrary
from waa.tools.limits import MAX_SKILL_REASON_CHARS, MAX_SKILL_STATEMENT_CHARS
from waa.workspace.control import ControlContext
from waa.world import make_world

GOOD_GUIDANCE = {
    "applicability": "applicable",
    "reference_differences": ["the cube is smaller than the bowl in the reference"],
    "uncertainty": ["finger depth hidden in Contact Front"],
}


class Stages:
    """A test model: answers each stage from its own list of replies (the last one repeats)."""

    def __init__(self, evidence: list, guidance: list) -> None:
        self.replies = {EVIDENCE: list(evidence), GUIDANCE: list(guidance)}
        self.requests: dict[str, list[dict]] = {EVIDENCE: [], GUIDANCE: []}

    def __call__(self, req: dict):
        (stage,) = [t["function"]["name"] for t in req["tools"]]
        self.requests[stage].append(req)
        queue = self.replies[stage]
        reply = queue.pop(0) if len(queue) > 1 else queue[0]
        if isinstance(reply, str):
            return completion(reply)
        return completion("choosing", [(stage, json.dumps(reply))])


@pytest.fixture(scope="module")
def scene(skill_library):
    """robosuite/lift with its Canvas, and the library whose pick_place has three captured references."""
    world = make_world("robosuite/lift", 0)
    h = Harness(world)
    h.build_canvas()
    yield h, SkillLibrary.load(skill_library)
    h.close()
    world.close()


def consult(h, lib, script: Stages, url: str, args: dict, **config):
    agent = SkillAgent(lib, ModelConfig(model="skill-test", base_url=url, max_retries=0), SkillAgentConfig(**config))
    h.enable_skills(agent)
    h.control = ControlContext(h.config.control, h.references)  # a clean slate per test
    call, fb = h.call("consult_mmskill", args)
    agent.close()
    return fb


def test_two_stages_see_the_right_images_and_the_main_agent_gets_text_and_guidance(scene):
    """Stage 1: only the Canvas; stage 2: exactly the chosen references then the Canvas; the main agent: text only."""
    h, lib = scene
    ev = {"state_ids": ["grasped"], "reference_ids": ["g_side", "g_front"], "reason": "check the closing line"}
    script = Stages([ev], [GOOD_GUIDANCE])
    with FakeOpenAI(script) as srv:
        fb = consult(h, lib, script, srv.base_url, {"skill_id": "pick_place", "question": "is it centred?"})
    assert fb.ok, fb.message
    (s1,) = script.requests[EVIDENCE]
    (s2,) = script.requests[GUIDANCE]
    imgs1, imgs2 = images_of(s1), images_of(s2)
    assert len(imgs1) == 1 and np.array_equal(imgs1[0], h.canvas.image)
    skill = lib.get("pick_place")
    refs = skill.references()
    expected = [np.asarray(Image.open(refs[r][1].image).convert("RGB")) for r in ("g_side", "g_front")]
    assert len(imgs2) == 3
    assert np.array_equal(imgs2[0], expected[0]) and np.array_equal(imgs2[1], expected[1])
    assert np.array_equal(imgs2[2], h.canvas.image)  # the current Canvas comes last
    t1, t2 = text_of(s1), text_of(s2)
    assert "is it centred?" in t1 and skill.text in t1 and "reference g_side: positive, panel contact_side" in t1
    assert "REFERENCE g_front (state grasped, negative, panel contact_front" in t2 and "pre_now" not in t2
    ctx = h.context_text()
    assert skill.text in ctx and "finger depth hidden in Contact Front" in ctx and "applicable" in ctx
    assert "data:image" not in fb.message and skill.text in fb.message
    assert fb.data["consultation"]["evidence"]["reference_ids"] == ["g_side", "g_front"]
    assert not fb.moved_robot


def test_bounds_are_corrected_inside_the_stage_with_actionable_messages(scene):
    """Too many states, a too-long reason, a foreign reference and an over-long statement get one correction each."""
    h, lib = scene
    bad_ev = {
        "state_ids": ["grasped", "pre_grasp", "released"],
        "reference_ids": ["g_side"],
        "reason": "r" * (MAX_SKILL_REASON_CHARS + 1),
    }
    foreign = {"state_ids": ["pre_grasp"], "reference_ids": ["g_side"], "reason": "ok"}
    good_ev = {"state_ids": ["pre_grasp"], "reference_ids": [], "reason": "text suffices"}
    long_g = {**GOOD_GUIDANCE, "uncertainty": ["u" * (MAX_SKILL_STATEMENT_CHARS + 1)]}
    script = Stages([bad_ev, foreign, good_ev], [long_g, GOOD_GUIDANCE])
    with FakeOpenAI(script) as srv:
        fb = consult(h, lib, script, srv.base_url, {"skill_id": "pick_place"}, max_turns=3)
    assert fb.ok, fb.message
    second, third = (text_of(r) for r in script.requests[EVIDENCE][1:])
    assert "'state_ids' may hold at most 2 items, got 3" in second
    history = script.requests[EVIDENCE][1]["messages"]
    assert [m["role"] for m in history] == ["system", "user", "assistant", "user"]
    assert '(called select_skill_evidence({"state_ids": ["grasped", "pre_grasp", "released"]' in history[2]["content"]
    assert f"'reason' must be at most {MAX_SKILL_REASON_CHARS} characters" in second
    assert "reference 'g_side' belongs to state 'grasped': add that state or drop it" in third
    g2 = text_of(script.requests[GUIDANCE][1])
    assert f"'uncertainty[0]' must be at most {MAX_SKILL_STATEMENT_CHARS} characters" in g2
    assert len(images_of(script.requests[GUIDANCE][0])) == 1  # no reference chosen: only the Canvas
    assert fb.data["consultation"]["turns"] == {"evidence": 3, "guidance": 2}


def test_a_model_that_never_complies_gives_a_failed_consultation(scene):
    """No call and no JSON, max_turns times: a failed consultation (not an exception), text kept, no guidance."""
    h, lib = scene
    script = Stages(["I think the skill applies."], [GOOD_GUIDANCE])
    with FakeOpenAI(script) as srv:
        fb = consult(h, lib, script, srv.base_url, {"skill_id": "stack"}, max_turns=2)
    assert not fb.ok and "consultation failed: no valid select_skill_evidence call in 2 replies" in fb.message
    assert len(script.requests[EVIDENCE]) == 2 and not script.requests[GUIDANCE]
    assert h.control.active_skill[0] == "stack" and h.control.skill_guidance is None
    assert "SKILL GUIDANCE" not in h.context_text()


def test_json_reply_without_function_calls_is_accepted(scene):
    """An endpoint without tool calls may answer with the arguments as a JSON object."""
    h, lib = scene
    ev = json.dumps({"state_ids": [], "reference_ids": [], "reason": "text is enough"})
    script = Stages([f"Here: {ev}"], [json.dumps(GOOD_GUIDANCE)])
    with FakeOpenAI(script) as srv:
        fb = consult(h, lib, script, srv.base_url, {"skill_id": "stack"})
    assert fb.ok and fb.data["consultation"]["guidance"] == GOOD_GUIDANCE


def test_endpoint_down_and_unknown_skill_are_refusals(scene):
    """A dead endpoint is a failed consultation; an unknown skill id is refused before any model call."""
    h, lib = scene
    script = Stages([{}], [{}])
    fb = consult(h, lib, script, closed_port_url(), {"skill_id": "stack"})
    assert not fb.ok and "the Skill Agent's endpoint failed" in fb.message
    with FakeOpenAI(script) as srv:
        fb = consult(h, lib, script, srv.base_url, {"skill_id": "stak"})
    assert not fb.ok and "Did you mean 'stack'" in fb.message and not srv.requests


def test_a_branch_keeps_the_consulted_skill_and_its_guidance(scene):
    """The session snapshot of a turn carries ACTIVE SKILL and SKILL GUIDANCE, so a branch shows the same context."""
    from waa.harness.snapshot import decode_session, restore_session, save_session

    h, lib = scene
    script = Stages([{"state_ids": [], "reference_ids": [], "reason": "text"}], [GOOD_GUIDANCE])
    with FakeOpenAI(script) as srv:
        assert consult(h, lib, script, srv.base_url, {"skill_id": "stack"}).ok
    doc, arrays = save_session(h)
    h.control = ControlContext(h.config.control, h.references)
    restore_session(h, decode_session(json.loads(json.dumps(doc)), arrays))
    assert h.control.active_skill[0] == "stack" and "finger depth hidden" in h.control.skill_guidance
    text = h.context_text()
    assert lib.get("stack").text in text and "SKILL GUIDANCE (turn " in text and "finger depth hidden" in text


def test_stage_two_sees_the_task_the_latest_feedback_and_the_skill_text(scene):
    """The guidance stage is given what the shared prompt refers to: the skill text and the workspace's latest
    feedback (and the task), besides the chosen evidence and the Canvas."""
    h, lib = scene
    ev = {"state_ids": ["grasped"], "reference_ids": [], "reason": "text suffices"}
    script = Stages([ev], [GOOD_GUIDANCE])
    with FakeOpenAI(script) as srv:
        agent = SkillAgent(lib, ModelConfig(model="skill-test", base_url=srv.base_url, max_retries=0))
        h.enable_skills(agent)
        h.control = ControlContext(h.config.control, h.references)
        _, located = h.call("locate_point", {"query": "red cube"})
        _, fb = h.call("consult_mmskill", {"skill_id": "pick_place"})
        agent.close()
    assert fb.ok, fb.message
    (s2,) = script.requests[GUIDANCE]
    t2 = text_of(s2)
    latest = " ".join(located.message.split())[:300]
    assert f"LATEST FEEDBACK: {latest}" in t2 and lib.get("pick_place").text in t2
    assert f"TASK OF THE MAIN AGENT: {h.world.instruction}" in t2


def test_guidance_expires_when_the_scene_or_the_pending_action_changes(scene):
    """Guidance lasts through looking (queries) but not past a new proposal, a discarded one or a motion; the
    context says which turn and call ended it and why."""
    h, lib = scene
    ev = {"state_ids": [], "reference_ids": [], "reason": "text"}
    script = Stages([ev], [GOOD_GUIDANCE])
    with FakeOpenAI(script) as srv:
        agent = SkillAgent(lib, ModelConfig(model="skill-test", base_url=srv.base_url, max_retries=0))
        h.enable_skills(agent)
        h.control = ControlContext(h.config.control, h.references)
        for a in h.references.valid("action"):
            h.references.discard(a.id)

        def consult() -> None:
            assert h.call("consult_mmskill", {"skill_id": "stack"})[1].ok
            assert h.control.skill_guidance is not None and "SKILL GUIDANCE (turn" in h.context_text()

        consult()
        _, fb = h.call("locate_point", {"query": "red cube"})  # looking changes neither scene nor plan
        assert fb.ok and h.control.skill_guidance is not None
        point = fb.data["point_id"]
        _, fb = h.call("preview_pose", {"point_id": point, "offset_xyz_m": [0.0, 0.0, 0.15]})
        action, turn = fb.data["action_id"], h.control.turns
        assert h.control.skill_guidance is None
        expired = h.control.skill_guidance_expired
        assert f"expired when turn {turn} (preview_pose) changed the pending action (none -> {action})" in expired
        assert f"SKILL GUIDANCE: expired: the guidance for stack from turn {turn - 2}" in h.context_text()
        consult()
        assert h.control.skill_guidance_basis == [h.references.epoch, action]
        h.call("discard_action", {"action_id": action})
        assert f"(discard_action) changed the pending action ({action} -> none)" in h.control.skill_guidance_expired
        consult()
        _, fb = h.call("rotate_tcp_delta", {"angle_deg": 3})
        assert fb.moved_robot and h.control.skill_guidance is None
        assert f"turn {h.control.turns} (rotate_tcp_delta) moved the robot" in h.control.skill_guidance_expired
        agent.close()
    assert len(script.requests[GUIDANCE]) == 3
