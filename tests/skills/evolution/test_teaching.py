"""Human teaching: a failed attempt and a correction branched from it become recovery guidance."""

import json
import shutil

from tests.agents.openai_server import FakeOpenAI, text_of
from tests.skills.evolution.scripted import ACCEPT, Script, backends, candidate, library_copy, proposal
from waa.skills.evolution.learn import learn
from waa.skills.history import versions
from waa.skills.library import SkillLibrary


def _pair(stack_trace, tmp_path, turn, parent=None):
    """The real trace as a failed agent attempt and, branched from it at ``turn``, a human correction."""
    attempt, correction = tmp_path / "demos" / "attempt", tmp_path / "demos" / "correction"
    shutil.copytree(stack_trace, attempt)
    shutil.copytree(stack_trace, correction)
    ep = json.loads((attempt / "episode.json").read_text())
    ep["outcome"]["success"], ep["pilot"] = False, {"name": "openai", "model": "some-vlm"}
    (attempt / "episode.json").write_text(json.dumps(ep))
    ep = json.loads((correction / "episode.json").read_text())
    ep["pilot"], ep["parent"] = {"name": "human"}, {"run_dir": parent or str(attempt), "turn": turn}
    (correction / "episode.json").write_text(json.dumps(ep))
    return tmp_path / "demos"


def test_contrast_goes_through_the_same_loop(stack_trace, tmp_path):
    """The Learner gets both branches, must name the contrasting relation, and the result is a teaching version."""
    demos = _pair(stack_trace, tmp_path, turn=6)
    lib = library_copy(tmp_path)
    no_contrast = candidate([14, 15], kind="recovery")
    contrast = {"relation": "release timing", "failed": "opened above the base", "corrected": "opened on contact"}
    script = Script(
        learner=[
            {"candidates": [no_contrast]},
            {"candidates": [candidate([14, 15], kind="recovery", contrast=contrast)]},
        ],
        editor=[proposal([14, 15])],
        reviewer=[ACCEPT],
    )
    lines = []
    with FakeOpenAI(script) as srv:
        b = backends(srv)
        summary = learn([demos], lib, b["learner"], b["editor"], b["reviewer"], restore=False, on_demo=lines.append)
    assert len(summary.reports) == 1 and summary.reports[0].kind == "teaching"
    first = text_of(script.requests["learner"][0])
    assert "ATTEMPT FRAME 6" in first and "CORRECTION FRAME" in first and "ATTEMPT FRAME 5" not in first
    assert "'contrast' must give" in text_of(script.requests["learner"][1])
    skill = SkillLibrary.load(lib).get("release_on_stack")
    assert skill.provenance["source"] == "teaching"
    assert versions(lib)[-1].edit["candidate"]["contrast"] == contrast
    assert "(teaching)" in lines[0] and "added 1" in lines[0]


def test_parent_recorded_relative_to_another_folder_still_pairs(stack_trace, tmp_path):
    """A parent path given relative to where the branch was made still finds the attempt by its folder."""
    from waa.skills.demos import read_demonstrations
    from waa.skills.evolution.teaching import branch_turn

    demos = read_demonstrations(_pair(stack_trace, tmp_path, 6, parent="runs/elsewhere/attempt"), restore=False)
    correction = next(d for d in demos if d.pilot == "human")
    attempt, turn = branch_turn(correction, demos)
    assert attempt.name == "attempt" and turn == 6
