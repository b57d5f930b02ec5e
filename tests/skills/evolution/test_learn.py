"""The learning loop end to end over real HTTP: Learner -> Editor ⇄ Reviewer -> versioned library."""

import json

from PIL import Image

from tests.agents.openai_server import FakeOpenAI, text_of
from tests.skills.evolution.scripted import ACCEPT, Script, backends, candidate, library_copy, proposal, revise
from waa.skills.evolution.config import EvolutionConfig
from waa.skills.evolution.learn import learn
from waa.skills.history import diff, frozen, versions
from waa.skills.library import SkillLibrary, content_hash


def _release_frames(trace):
    turns = [json.loads(line) for line in (trace / "turns.jsonl").read_text().splitlines()]
    t = next(t["turn"] for t in turns if t["call"]["name"] == "open_gripper")
    return [t - 1, t]


def test_rejected_once_then_accepted_enters_as_new_version(stack_trace, tmp_path):
    """A candidate the Reviewer rejects once and accepts after revision is a new version with full provenance."""
    lib = library_copy(tmp_path)
    frames = _release_frames(stack_trace)
    issue = "Verify treats contact as success; require the cube to stay on the base after opening."
    script = Script(
        learner=[{"candidates": [candidate(frames)]}],
        editor=[
            proposal(frames, panel="no_such_panel"),
            proposal(frames, panel="contact_front"),
            proposal(frames, checks=["after opening, the top object stays on the base"], panel="contact_front"),
        ],
        reviewer=[revise(issue), ACCEPT],
    )
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        lines = []
        summary = learn([stack_trace], lib, b["learner"], b["editor"], b["reviewer"], None, False, lines.append)
    assert srv.errors == []
    assert summary.counts() == {"added": 1, "revised": 0, "retired": 0, "deferred": 0}
    assert summary.start_version == "1" and summary.end_version == "2"
    assert len(lines) == 1 and "added 1" in lines[0] and "v1 -> v2" in lines[0]
    skill = SkillLibrary.load(lib).get("release_on_stack")
    assert skill.provenance["source"] == "demonstration" and skill.provenance["frames"] == frames
    assert skill.states["resting_on_base"].checks == ("after opening, the top object stays on the base",)
    ref = skill.states["resting_on_base"].references[0]
    assert ref.image.is_file() and ref.source["turn"] == frames[-1] and ref.panel == "contact_front"
    calib = json.loads(ref.calibration.read_text())
    with Image.open(ref.image) as im:
        assert list(im.size) == calib["rect"][2:] and calib["camera"]["name"] == "contact_front"
    assert "no panel 'no_such_panel'" in text_of(script.requests["editor"][1])
    rec = versions(lib)[-1]
    assert rec.version == "2" and rec.parent == "1" and rec.hash == content_hash(lib)
    e = rec.edit
    assert e["operation"] == "add" and e["demonstration"] == stack_trace.name and e["frames"] == frames
    assert [r["verdict"] for r in e["rounds"]] == ["revise", "accept"] and e["rounds"][0]["issues"] == [issue]
    assert e["models"] == {"learner": "test-learner", "editor": "test-learner", "reviewer": "test-reviewer"}
    assert e["candidate"]["source_frames"] == frames
    calls = [json.loads(line) for line in (lib / e["calls"]).read_text().splitlines()]
    assert [c["role"] for c in calls] == ["learner", "editor", "editor", "reviewer", "editor", "reviewer"]
    image_refs = [p["image_url"]["url"] for p in calls[0]["messages"][1]["content"] if p["type"] == "image_url"]
    assert image_refs and all((lib / e["calls"]).parent.joinpath(u.split(":", 1)[1]).is_file() for u in image_refs)
    # the Reviewer's issues reached the Editor, in the Editor's own context
    assert issue in text_of(script.requests["editor"][2])
    assert issue not in text_of(script.requests["reviewer"][0])
    # frozen versions: v1 without the skill, v2 with it
    assert not (frozen(lib, "1") / "release_on_stack").exists()
    assert (frozen(lib, "2") / "release_on_stack" / "SKILL.md").is_file()
    assert "+name: release_on_stack" in diff(lib, "1", "2")
    assert SkillLibrary.load(frozen(lib, "1")).info.version == "1"


def test_learner_never_sees_existing_skill_text(stack_trace, tmp_path):
    """Checked from what the server received: no skill text in the Learner's requests (the Editor's has it)."""
    lib = library_copy(tmp_path)
    frames = _release_frames(stack_trace)
    script = Script(
        learner=[{"candidates": [candidate(frames)]}], editor=[{"operation": "defer", "rationale": "covered"}]
    )
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        learn([stack_trace], lib, b["learner"], b["editor"], b["reviewer"], restore=False, on_demo=None)
    skills = SkillLibrary.load(lib).skills.values()
    snippets = [s.description for s in skills] + [sec for s in skills for sec in s.sections.values()]
    learner_text = "\n".join(text_of(r) for r in script.requests["learner"])
    editor_text = text_of(script.requests["editor"][0])
    assert script.requests["learner"] and not [s for s in snippets if s in learner_text]
    assert all(s in editor_text for s in snippets)
    assert "FRAME" in learner_text and "close_gripper" in learner_text


def test_deferred_candidate_does_not_enter(stack_trace, tmp_path):
    """A candidate rejected in every one of the K rounds is deferred; the library keeps its version and bytes."""
    lib = library_copy(tmp_path)
    frames = _release_frames(stack_trace)
    before = content_hash(lib)
    k = 2
    script = Script(
        learner=[{"candidates": [candidate(frames)]}],
        editor=[proposal(frames)] * k,
        reviewer=[revise("still unsupported by the frames")] * k,
    )
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        summary = learn(
            [stack_trace], lib, b["learner"], b["editor"], b["reviewer"], EvolutionConfig(max_rounds=k), False, None
        )
    assert summary.counts()["deferred"] == 1 and summary.end_version == "1"
    assert len(script.requests["reviewer"]) == k
    assert content_hash(lib) == before and [r.version for r in versions(lib)] == ["1"]
    assert not (lib / "release_on_stack").exists()
    outcome = summary.reports[0].outcomes[0]
    assert "within 2 review rounds" in outcome.reason and "still unsupported" in outcome.reason
