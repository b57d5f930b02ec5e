"""Inline skill mode: consult_mmskill hands the main agent the skill text and its reference images itself."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from tests.agents.openai_server import FakeOpenAI, completion, images_of, text_of
from waa.agents.main_agent import OpenAIPilot
from waa.agents.pilot import PilotView
from waa.agents.skill_inline import InlineSkills
from waa.episode import EpisodeConfig
from waa.episode.build import build_skill_agent, pin_skills
from waa.harness import Harness
from waa.models.config import ModelConfig
from waa.models.transcript import Transcript, image_refs
from waa.skills import SkillLibrary
from waa.workspace.control import ControlContext
from waa.world import make_world


@pytest.fixture(scope="module")
def scene(skill_library):
    """robosuite/lift with inline skills over the library whose pick_place has three references
    (g_side, g_front in state grasped; pre_now in pre_grasp), shown at most two at a time."""
    world = make_world("robosuite/lift", 0)
    h = Harness(world)
    lib = SkillLibrary.load(skill_library)
    h.enable_skills(InlineSkills(lib, max_reference_images=2))
    h.build_canvas()
    yield h, lib
    h.close()
    world.close()


def view_of(h: Harness, tools: list | None = None) -> PilotView:
    """The PilotView of the next turn, built from the harness as the episode loop builds it."""
    canvas = h.build_canvas()
    return PilotView(
        turn=h.control.turns + 1,
        instruction=h.world.instruction,
        context=h.context_text(),
        canvas=canvas,
        profile=h.profile,
        coordinate_text=h.coordinate_text(),
        tools=tools if tools is not None else h.registry.openai_tools(),
        skills=h.skill_catalogue(),
        skill_mode=h.skill_mode(),
        skill_images=h.skill_images(),
    )


def rgb(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"))


def test_inline_consultation_puts_text_and_references_into_the_main_context(scene):
    """No model call; the skill text under ACTIVE SKILL, the first references within the budget as the skill
    references, recorded as a consultation; nothing expires at a motion; another skill replaces them."""
    h, lib = scene
    h.control = ControlContext(h.config.control, h.references)
    skill = lib.get("pick_place")
    transcript = Transcript()
    with transcript.recording():
        _, fb = h.call("consult_mmskill", {"skill_id": "pick_place", "question": "is the cube held?"})
    assert fb.ok and transcript.calls == []  # no Skill Agent, no model
    assert skill.text in fb.message and "g_side, g_front" in fb.message and "pre_now" not in fb.message
    c = fb.data["consultation"]
    assert (c["mode"], c["status"], c["question"]) == ("inline", "ok", "is the cube held?")
    assert c["evidence"]["reference_ids"] == ["g_side", "g_front"] and c["evidence"]["state_ids"] == ["grasped"]
    snap = h.control.snapshot()
    assert snap["active_skill"] == "pick_place" and snap["skill_references"] == ["g_side", "g_front"]
    assert "loaded inline" in snap["skill_guidance"]  # what the turn record keeps as its skill guidance
    ctx = h.context_text()
    assert skill.text in ctx and "SKILL REFERENCES (inline): pick_place is loaded inline" in ctx
    images = h.skill_images()
    refs = skill.references()
    assert [i.label.split(" ")[0] for i in images] == ["g_side", "g_front"]
    for img, rid in zip(images, ("g_side", "g_front"), strict=True):
        assert np.array_equal(img.image, rgb(refs[rid][1].image))
        assert "state grasped" in img.label and "past episode" in img.label
    _, fb = h.call("open_gripper", {})  # a physical operation: historical material does not expire
    assert fb.moved_robot and h.control.skill_references == ["g_side", "g_front"]
    assert "SKILL REFERENCES (inline)" in h.context_text() and len(h.skill_images()) == 2
    _, fb = h.call("consult_mmskill", {"skill_id": "stack"})
    assert fb.ok and h.control.active_skill[0] == "stack"
    assert h.control.skill_references == [r for r in lib.get("stack").references()][:2]


def test_the_main_agent_request_carries_the_references_before_the_canvas(scene):
    """Over real HTTP: the inline prompt section, each reference labelled and then the Canvas last; the recorded
    model call holds them as image references (what a trace stores)."""
    h, lib = scene
    h.control = ControlContext(h.config.control, h.references)
    h.call("consult_mmskill", {"skill_id": "pick_place"})
    view = view_of(h)
    seen: list[dict] = []

    def responder(req: dict):
        seen.append(req)
        return completion("OBSERVED: a\nINTENT: b", [("open_gripper", {})])

    transcript = Transcript()
    with FakeOpenAI(responder) as srv, transcript.recording():
        pilot = OpenAIPilot(ModelConfig(model="main-test", base_url=srv.base_url, max_retries=0))
        action = pilot.act(view)
        pilot.close()
    assert action.name == "open_gripper"
    (req,) = seen
    system = req["messages"][0]["content"]
    assert "- pick_place: " in system and "loaded by name" in system and "Skill Agent" not in system
    refs = lib.get("pick_place").references()
    imgs = images_of(req)
    assert len(imgs) == 3
    assert np.array_equal(imgs[0], rgb(refs["g_side"][1].image)) and np.array_equal(
        imgs[1], rgb(refs["g_front"][1].image)
    )
    assert np.array_equal(imgs[2], view.image)  # the current Canvas comes last
    parts = [p.get("text", "") for p in req["messages"][1]["content"] if p["type"] == "text"]
    assert parts[1].startswith("REFERENCE g_side (skill pick_place, state grasped")
    assert parts[-1] == "LATEST CANVAS (the current scene):"
    assert "2 REFERENCE image(s) of the active skill follow, from past episodes (not this scene)" in text_of(req)
    (call,) = transcript.calls
    assert call.role == "main" and len(image_refs(call.messages)) == 3 and len(call.images) == 3


def test_agent_mode_shows_the_main_agent_no_reference_image(skill_library):
    """In agent mode the harness hands the pilot no skill image: they stay in the Skill Agent's context."""
    models = {"main": {"model": "m", "base_url": "http://127.0.0.1:9/v1"}}  # never called
    agent_cfg = EpisodeConfig.from_dict({"models": models, "skills": {"path": str(skill_library)}})
    world = make_world("robosuite/lift", 0)
    h2 = Harness(world)
    try:
        h2.enable_skills(build_skill_agent(agent_cfg))
        assert h2.skill_mode() == "agent" and h2.skill_images() == []
    finally:
        h2.close()
        world.close()


def test_inline_mode_needs_no_skill_model(skill_library):
    """--skill-mode inline builds InlineSkills with the document's image budget; no model is needed to pin it,
    while agent mode still asks for one."""
    doc = {
        "task": "robosuite/lift",
        "skills": {"path": str(skill_library), "mode": "inline", "max_reference_images": 1},
    }
    cfg = pin_skills(EpisodeConfig.from_dict(doc))
    agent = build_skill_agent(cfg)
    assert isinstance(agent, InlineSkills) and agent.max_reference_images == 1
    assert agent.describe()["mode"] == "inline"
    from waa.config_codec import ConfigError

    doc["skills"]["mode"] = "agent"
    with pytest.raises(ConfigError, match="--skills needs a model for the Skill Agent.*--skill-mode inline"):
        pin_skills(EpisodeConfig.from_dict(doc))
