"""Malformed role outputs are corrected or the edit is deferred: never a crash, never a half-written library."""

import pytest

from tests.agents.openai_server import FakeOpenAI, text_of
from tests.skills.demo_files import CLOSE_AT, libero_file
from tests.skills.evolution.scripted import ACCEPT, Script, backends, candidate, library_copy, proposal
from waa.skills import history
from waa.skills.evolution.learn import learn
from waa.skills.history import ensure_base, versions
from waa.skills.library import SkillLibrary, content_hash

FRAMES = [CLOSE_AT - 1, CLOSE_AT]


def _run(tmp_path, script, **kw):
    lib = library_copy(tmp_path)
    demo = libero_file(tmp_path / "demo.hdf5", n_demos=1)
    before = content_hash(lib)
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        summary = learn([demo], lib, b["learner"], b["editor"], b["reviewer"], on_demo=None, **kw)
    assert srv.errors == []
    return lib, before, summary


def test_learner_reply_corrected_then_used(tmp_path):
    """A Learner reply that is not JSON gets the problem back and a corrected answer is used."""
    script = Script(
        learner=["I think the robot grasps something.", {"candidates": [candidate(FRAMES)]}],
        editor=[proposal(FRAMES)],
        reviewer=[ACCEPT],
    )
    lib, _, summary = _run(tmp_path, script)
    assert len(script.requests["learner"]) == 2
    assert "holds no JSON object" in text_of(script.requests["learner"][1])
    assert summary.counts()["added"] == 1 and "release_on_stack" in SkillLibrary.load(lib).names()


def test_unknown_frames_and_bad_wording_corrected_then_deferred(tmp_path):
    """Frames outside the demonstration and a bare number are sent back; still broken after the bound: deferred."""
    bad_frame = candidate([999])
    bare_number = proposal(FRAMES)
    bare_number["sections"]["Approach"] = "Lift the object 4 cm above the base."
    script = Script(
        learner=[{"candidates": [bad_frame]}, {"candidates": [candidate(FRAMES)]}],
        editor=[bare_number, "{not json", {"operation": "paint"}],
    )
    lib, before, summary = _run(tmp_path, script)
    assert "[999] are not frames of the demonstration" in text_of(script.requests["learner"][1])
    second = text_of(script.requests["editor"][1])
    assert "does not validate" in second and "SKILL.md" in second and "4 cm" in second
    assert script.requests["reviewer"] == []
    outcome = summary.reports[0].outcomes[0]
    assert outcome.status == "deferred" and "stayed malformed" in outcome.reason
    assert content_hash(lib) == before and [r.version for r in versions(lib)] == ["1"]


def test_learner_malformed_to_the_end_gives_no_candidates(tmp_path):
    """A Learner that never answers usable JSON ends the demonstration with a note, not an exception."""
    script = Script(learner=["no", "still no", "[1, 2]"])
    lib, before, summary = _run(tmp_path, script)
    r = summary.reports[0]
    assert r.candidates == 0 and "stayed malformed" in r.note and content_hash(lib) == before


def test_failed_version_write_leaves_the_library_as_it_was(tmp_path, monkeypatch):
    """If recording the version fails, the live library keeps its bytes and no snapshot is left behind."""
    lib = library_copy(tmp_path)
    ensure_base(lib)

    def refuse(root, records):
        raise OSError("disk full")

    monkeypatch.setattr(history, "_write_records", refuse)
    script = Script(learner=[{"candidates": [candidate(FRAMES)]}], editor=[proposal(FRAMES)], reviewer=[ACCEPT])
    before = content_hash(lib)
    demo = libero_file(tmp_path / "demo.hdf5", n_demos=1)
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        summary = learn([demo], lib, b["learner"], b["editor"], b["reviewer"], on_demo=None)
    outcome = summary.reports[0].outcomes[0]
    assert outcome.status == "deferred" and "disk full" in outcome.reason
    assert content_hash(lib) == before and not (lib / "release_on_stack").exists()
    assert not history.snapshot_path(lib, "2").exists()


def test_endpoint_down_defers(tmp_path):
    """A 400 from the endpoint during review defers the candidate with the endpoint's message."""
    from tests.agents.openai_server import error

    class Broken(Script):
        def __call__(self, request):
            if request["messages"][0]["content"].startswith("You are the Reviewer"):
                return error(400, "reviewer quota exhausted")
            return super().__call__(request)

    script = Broken(learner=[{"candidates": [candidate(FRAMES)]}], editor=[proposal(FRAMES)])
    lib, before, summary = _run(tmp_path, script)
    outcome = summary.reports[0].outcomes[0]
    assert outcome.status == "deferred" and "reviewer quota exhausted" in outcome.reason
    assert content_hash(lib) == before


@pytest.mark.parametrize("op", ["revise", "retire"])
def test_revise_or_retire_of_a_missing_skill_is_sent_back(tmp_path, op):
    """Revising or retiring a skill that does not exist is answered with the list of skills."""
    p = proposal(FRAMES, skill="no_such_skill", operation=op)
    script = Script(learner=[{"candidates": [candidate(FRAMES)]}], editor=[p, p, p])
    _run(tmp_path, script)
    assert "there is no skill 'no_such_skill'" in text_of(script.requests["editor"][1])
