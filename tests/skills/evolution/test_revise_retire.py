"""Revising keeps applicability conditions unless the evidence contradicts them; retiring keeps the old version."""

from tests.agents.openai_server import FakeOpenAI, text_of
from tests.skills.demo_files import CLOSE_AT, libero_file
from tests.skills.evolution.scripted import ACCEPT, Script, backends, candidate, library_copy, proposal
from waa.skills.evolution.learn import learn
from waa.skills.history import frozen, versions
from waa.skills.library import SkillLibrary

FRAMES = [CLOSE_AT - 1, CLOSE_AT]


def _learn(tmp_path, script):
    lib = library_copy(tmp_path)
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        summary = learn(
            [libero_file(tmp_path / "d.hdf5", 1)], lib, b["learner"], b["editor"], b["reviewer"], on_demo=None
        )
    return lib, summary


def test_revise_must_keep_when_to_use_unless_contradicted(tmp_path):
    """A revision that silently rewrites when_to_use is sent back; kept, it is accepted as the skill's next version."""
    seed_stack = SkillLibrary.load(library_copy(tmp_path / "ref")).get("stack")
    changed = proposal(FRAMES, skill="stack", operation="revise", when_to_use="Whenever a cube is held.")
    kept = proposal(FRAMES, skill="stack", operation="revise", when_to_use=seed_stack.when_to_use)
    script = Script(learner=[{"candidates": [candidate(FRAMES)]}], editor=[changed, kept], reviewer=[ACCEPT])
    lib, summary = _learn(tmp_path, script)
    assert "when_to_use changed" in text_of(script.requests["editor"][1])
    assert summary.counts()["revised"] == 1
    stack = SkillLibrary.load(lib).get("stack")
    assert stack.when_to_use == seed_stack.when_to_use and stack.version == "2"
    assert stack.provenance["revises"] == {"version": seed_stack.version, "source": "seed"}
    assert SkillLibrary.load(frozen(lib, "1")).get("stack").body == seed_stack.body


def test_retire_removes_the_skill_from_the_new_version_only(tmp_path):
    """An accepted retirement drops the skill from the live library; the frozen previous version still has it."""
    retire = {"operation": "retire", "skill": "restack", "rationale": "superseded by stack", "evidence_frames": FRAMES}
    script = Script(learner=[{"candidates": [candidate(FRAMES)]}], editor=[retire], reviewer=[ACCEPT])
    lib, summary = _learn(tmp_path, script)
    assert summary.counts()["retired"] == 1
    assert "restack" not in SkillLibrary.load(lib).names()
    assert "restack" in SkillLibrary.load(frozen(lib, "1")).names()
    assert versions(lib)[-1].edit["operation"] == "retire"
    assert "RETIRE skill restack" in text_of(script.requests["reviewer"][0])
