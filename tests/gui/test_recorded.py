"""Recorded episodes for the page: listed, read and confined to the runs folder."""

from __future__ import annotations

import numpy as np
import pytest

from waa.gui.errors import GuiError
from waa.gui.recorded import canvas_file, list_episodes, read_episode, resolve
from waa.tools import Feedback, ToolCall
from waa.traces import EpisodeInfo, EpisodeWriter


@pytest.fixture
def runs(tmp_path):
    """A runs folder with one two-turn episode written by the trace writer."""
    w = EpisodeWriter(tmp_path / "lift" / "ep", EpisodeInfo("robosuite/lift", 0, "lift the cube", {"name": "human"}))
    for k in (1, 2):
        call = ToolCall(name="open_gripper", raw_arguments="{}", arguments={})
        img = np.full((8, 8, 3), 40 * k, np.uint8)
        w.record_turn(prompt="p", call=call, feedback=Feedback(True, f"opened {k}"), canvas=img, state=None)
    w.finish(success=False, failure_reason="goal not reached", agent_success=None, terminated_by="budget")
    w.close()
    return tmp_path


def test_listed_and_read_with_the_trace_reader(runs):
    """The episode is listed with its pilot and turns; its turns carry call and feedback; Canvas files exist."""
    (ep,) = list_episodes(runs)
    assert ep["path"] == "lift/ep" and ep["pilot"] == "human" and ep["turns"] == 2 and ep["success"] is False
    data = read_episode(runs, "lift/ep")
    assert [t["feedback"]["message"] for t in data["turns"]] == ["opened 1", "opened 2"]
    assert canvas_file(runs, "lift/ep", 2).read_bytes()[:4] == b"\x89PNG"


def test_paths_outside_the_runs_folder_or_without_an_episode_are_refused(runs):
    """'..' escapes and folders without episode.json are refused; a missing turn says which exist."""
    with pytest.raises(GuiError, match="outside the runs folder"):
        resolve(runs / "lift", "../../etc")
    with pytest.raises(GuiError, match="holds no recorded episode"):
        resolve(runs, "lift")
    with pytest.raises(GuiError, match="turn 7 is not in"):
        canvas_file(runs, "lift/ep", 7)
