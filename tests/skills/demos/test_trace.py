"""Reading our own episode folders as demonstrations."""

import json

import pytest

from waa.skills.demos import DemoError, read_trace


def test_restored_frames_have_poses_and_privileged_contacts(stack_trace, stack_demo):
    """Every recorded turn becomes a frame with a TCP pose; restored contacts show what the fingers pinch."""
    demo = stack_demo
    turns = [json.loads(line) for line in (stack_trace / "turns.jsonl").read_text().splitlines()]
    observed = [f for f in demo.frames if not f.partial]
    assert [f.index for f in observed] == [t["turn"] for t in turns]
    assert all(f.ee_position is not None and f.privileged is not None for f in observed)
    assert demo.pilot == "scripted" and demo.success is True
    assert any("skill segmentation" in s for s in demo.privileged_sources)
    after_close = next(t["turn"] for t in turns if t["call"]["name"] == "close_gripper") + 1
    assert demo.frame(after_close).privileged.pinched(), "the closed fingers should pinch the cube"
    assert demo.load_image(1).ndim == 3


def test_last_turn_adds_a_partial_frame_from_feedback(stack_trace):
    """The state after the last turn is not recorded: a partial frame carries what its feedback said."""
    demo = read_trace(stack_trace, restore=False)
    last = demo.frames[-1]
    assert last.partial and last.image is None and last.privileged is None
    assert last.index == demo.frames[-2].index + 1
    assert demo.load_image(last.index) is None


def test_not_an_episode_folder(tmp_path):
    """A folder without episode.json is refused with the reason."""
    with pytest.raises(DemoError, match="episode.json is missing"):
        read_trace(tmp_path)
