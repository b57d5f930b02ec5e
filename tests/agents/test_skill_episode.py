"""A whole episode with skills over real HTTP: consult_mmskill, two Skill Agent stages, guidance expiry, the trace."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from tests.agents.openai_server import FakeOpenAI, completion, images_of, text_of
from waa.agents.skill_agent import EVIDENCE, GUIDANCE
from waa.episode import EpisodeConfig, run_episode
from waa.skills import SkillLibrary
from waa.traces import EpisodeTrace

QUESTION = "is the cube between the fingers?"
GUIDANCE_ARGS = {
    "applicability": "applicable",
    "reference_differences": ["the reference object is taller than this cube"],
    "uncertainty": ["finger depth hidden in Contact Front"],
}


def config(task: str, out, **over) -> EpisodeConfig:
    d = {"task": task, "init": 0, "out": str(out), **over}
    return EpisodeConfig.from_dict(d)


@pytest.fixture(scope="module")
def library(skill_library):
    return skill_library


class Server:
    """Main agent: consult, then a physical operation, then finish; the Skill Agent's stages by their one tool."""

    def __init__(self) -> None:
        self.main: list[dict] = []
        self.stage: dict[str, list[dict]] = {EVIDENCE: [], GUIDANCE: []}

    def __call__(self, req: dict):
        names = [t["function"]["name"] for t in req.get("tools", [])]
        if names == [EVIDENCE]:
            self.stage[EVIDENCE].append(req)
            ev = {"state_ids": ["grasped"], "reference_ids": ["g_front"], "reason": "tell one-sided contact apart"}
            return completion("", [(EVIDENCE, json.dumps(ev))])
        if names == [GUIDANCE]:
            self.stage[GUIDANCE].append(req)
            return completion("", [(GUIDANCE, json.dumps(GUIDANCE_ARGS))])
        self.main.append(req)
        step = [
            ("consult_mmskill", {"skill_id": "pick_place", "question": QUESTION}),
            ("open_gripper", {}),
            ("finish_task", {"success": False}),
        ][min(len(self.main) - 1, 2)]
        return completion("OBSERVED: x\nINTENT: y", [step])


def test_an_episode_consults_a_skill_and_the_guidance_expires(library, tmp_path):
    """Stage 1 without references, stage 2 with exactly the chosen one + the Canvas, text + guidance to the main
    agent, no reference image ever in a main request, guidance gone after the next physical operation."""
    srv_logic = Server()
    out = tmp_path / "ep"
    with FakeOpenAI(srv_logic) as srv:
        cfg = config(
            "robosuite/lift",
            out,
            pilot={"type": "openai"},
            models={"main": {"model": "main-test", "base_url": srv.base_url}, "imagination": {"model": "none"}},
            skills={"path": str(library)},
        )
        result = run_episode(cfg, on_turn=None, overwrite=True)
    assert result.turns == 3 and result.terminated_by == "finish_task"
    lib = SkillLibrary.load(library)
    skill = lib.get("pick_place")
    trace = EpisodeTrace.open(out)
    canvas1 = np.asarray(trace.load_canvas(trace.turn(1)))

    (s1,), (s2,) = srv_logic.stage[EVIDENCE], srv_logic.stage[GUIDANCE]
    imgs1, imgs2 = images_of(s1), images_of(s2)
    assert len(imgs1) == 1 and np.array_equal(imgs1[0], canvas1)  # no reference image in stage 1
    ref = np.asarray(Image.open(skill.references()["g_front"][1].image).convert("RGB"))
    assert len(imgs2) == 2 and np.array_equal(imgs2[0], ref) and np.array_equal(imgs2[1], canvas1)
    assert QUESTION in text_of(s1) and "reference g_side" in text_of(s1)

    m1, m2, m3 = srv_logic.main
    system = m1["messages"][0]["content"]
    assert "- pick_place: " in system and "- stack: " in system and "consult_mmskill" in system
    refs = [np.asarray(Image.open(r.image).convert("RGB")) for _, r in skill.references().values()]
    for m in (m1, m2, m3):
        (img,) = images_of(m)  # only the Canvas, never a reference image
        assert not any(img.shape == r.shape and np.array_equal(img, r) for r in refs)
    t2, t3 = text_of(m2), text_of(m3)
    assert skill.text in t2 and "finger depth hidden in Contact Front" in t2 and "SKILL GUIDANCE (turn 1" in t2
    assert skill.text in t3 and "finger depth hidden" not in t3
    assert "SKILL GUIDANCE: expired: the guidance for pick_place from turn 1 expired when turn 2 (open_gripper)" in t3

    calls = getattr(trace.turn(1), "model_calls", None) or trace.turn(1).extra["model_calls"]
    roles = [c["role"] for c in calls]
    assert roles == ["main", "skill_evidence", "skill_guidance"]
    assert (
        result.usage_by_role["skill_evidence"]["model_calls"]
        == 1
        == result.usage_by_role["skill_guidance"]["model_calls"]
    )
    assert [trace.turn(n).skill_guidance is not None for n in (1, 2, 3)] == [False, True, False]
    pinned = trace.episode["config"]["skills"]
    assert (pinned["name"], pinned["version"], pinned["hash"]) == ("test-lib", "3", lib.info.hash)
    assert result.skills["hash"] == lib.info.hash


def test_a_broken_library_stops_before_the_episode(library, tmp_path):
    """--skills on a broken folder fails with the problems, and --skills none runs zero-shot."""
    from waa.config_codec import ConfigError
    from waa.episode.build import build_skill_agent

    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "library.yaml").write_text("name: bad\nversion: 1\n")
    (bad / "x").mkdir()
    cfg = config(
        "robosuite/lift", tmp_path / "o", pilot={"type": "openai"}, models={"model": "m"}, skills={"path": str(bad)}
    )
    with pytest.raises(ConfigError, match=r"x: a skill folder needs a SKILL.md"):
        build_skill_agent(cfg)
    assert build_skill_agent(config("robosuite/lift", tmp_path / "o", skills={"path": "none"})) is None
    pinned = config(
        "robosuite/lift", tmp_path / "o", models={"model": "m"}, skills={"path": str(library), "hash": "sha256:0"}
    )
    with pytest.raises(ConfigError, match="skills.hash: the document pins sha256:0"):
        build_skill_agent(pinned)


def test_pinning_validates_the_library_before_anything_runs(library, tmp_path, capsys):
    """pin_skills fills name/version/hash, needs a Skill Agent model, and `waa eval` stops on a broken library."""
    from waa.cli import main
    from waa.config_codec import ConfigError
    from waa.episode.build import pin_skills

    lib = SkillLibrary.load(library)
    pinned = pin_skills(config("robosuite/lift", tmp_path / "o", models={"model": "m"}, skills={"path": str(library)}))
    assert (pinned.skills.name, pinned.skills.version, pinned.skills.hash) == ("test-lib", "3", lib.info.hash)
    with pytest.raises(ConfigError, match="--skills needs a model for the Skill Agent"):
        pin_skills(config("robosuite/lift", tmp_path / "o", skills={"path": str(library)}))
    bad = tmp_path / "bad"
    bad.mkdir()
    argv = ["eval", "--suite", "robosuite", "--skills", str(bad), "--model", "m", "--pilot", "openai"]
    assert main([*argv, "--out", str(tmp_path / "ev")]) == 2  # (a --dry-run lists the plan without the library)
    assert "missing library.yaml" in capsys.readouterr().err
    assert not (tmp_path / "ev").exists(), "nothing ran"


def test_zero_shot_offers_no_skill_function_and_no_skill_prompt(tmp_path):
    """--skills none (the default): consult_mmskill is neither offered nor described, the prompt has no skill
    section, and a model calling it anyway is told there is no such tool."""
    requests: list[dict] = []

    def responder(req: dict):
        requests.append(req)
        step = (
            ("consult_mmskill", {"skill_id": "pick_place"})
            if len(requests) == 1
            else ("finish_task", {"success": False})
        )
        return completion("OBSERVED: x\nINTENT: y", [step])

    out = tmp_path / "ep"
    with FakeOpenAI(responder) as srv:
        cfg = config(
            "robosuite/lift",
            out,
            pilot={"type": "openai"},
            models={"main": {"model": "main-test", "base_url": srv.base_url}, "imagination": {"model": "none"}},
            skills={"path": "none"},
        )
        result = run_episode(cfg, on_turn=None, overwrite=True)
    assert result.turns == 2 and result.skills is None
    for req in requests:
        assert "consult_mmskill" not in {t["function"]["name"] for t in req["tools"]}
        system = req["messages"][0]["content"]
        assert "consult_mmskill" not in system and "SKILL" not in system.upper()
    first = text_of(requests[0])  # before the model tried: nothing of skills anywhere in the request
    assert "consult_mmskill" not in first and "SKILL" not in first.upper()
    assert "There is no tool named 'consult_mmskill'" in text_of(requests[1])
    trace = EpisodeTrace.open(out)
    assert "consult_mmskill" not in {
        t["function"]["name"] for t in trace.tools(trace.turn(1).model_calls[0]["tools_ref"])
    }
