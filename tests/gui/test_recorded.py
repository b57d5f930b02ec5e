"""Recorded episodes for the page: listed, read and confined to the runs folder, every read bounded."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from waa.gui.errors import RecordedError
from waa.gui.recorded import canvas_image, list_episodes, open_episode, read_episode, runs_folder
from waa.tools import Feedback, ToolCall
from waa.traces import EpisodeInfo, EpisodeWriter
from waa.traces.recorded import ReadLimits, RecordedFolder


def write_episode(folder, turns: int = 2) -> None:
    """A ``turns``-turn episode written by the trace writer, each turn with its Canvas."""
    w = EpisodeWriter(folder, EpisodeInfo("robosuite/lift", 0, "lift the cube", {"name": "human"}))
    for k in range(1, turns + 1):
        call = ToolCall(name="open_gripper", raw_arguments="{}", arguments={})
        img = np.full((8, 8, 3), 40 * k, np.uint8)
        w.record_turn(prompt="p", call=call, feedback=Feedback(True, f"opened {k}"), canvas=img, state=None)
    w.finish(success=False, failure_reason="goal not reached", agent_success=None, terminated_by="budget")
    w.close()


def rewrite_turns(folder, **fields) -> None:
    """Set ``fields`` in every turn record of ``folder``'s turns.jsonl."""
    p = folder / "turns.jsonl"
    lines = [json.loads(x) for x in p.read_text().splitlines() if x.strip()]
    p.write_text("".join(json.dumps({**d, **fields}) + "\n" for d in lines))


@pytest.fixture
def runs(tmp_path):
    """A runs folder with one two-turn episode at lift/ep, and a folder outside it."""
    write_episode(tmp_path / "runs" / "lift" / "ep")
    (tmp_path / "outside").mkdir()
    return tmp_path / "runs"


def test_listed_and_read_through_the_runs_folder(runs):
    """The episode is listed with its pilot and turns; its turns carry call and feedback; the Canvas is a PNG."""
    (ep,) = list_episodes(runs)
    assert ep["path"] == "lift/ep" and ep["pilot"] == "human" and ep["turns"] == 2 and ep["success"] is False
    data = read_episode(runs, "lift/ep")
    assert [t["feedback"]["message"] for t in data["turns"]] == ["opened 1", "opened 2"]
    image, media = canvas_image(runs, "lift/ep", 2)
    assert image[:4] == b"\x89PNG" and media == "image/png"


@pytest.mark.parametrize(
    ("path", "status", "reason"),
    [
        ("../outside", 400, "'..' is refused"),
        ("/etc", 400, "absolute path is refused"),
        ("", 400, "non-empty relative path"),
        ("lift", 404, "holds no recorded episode"),
        ("nowhere", 404, "holds no recorded episode"),
    ],
)
def test_paths_the_page_may_not_name_are_refused(runs, path, status, reason):
    """'..', absolute and empty paths are refused (400); a folder without episode.json is not found (404)."""
    with pytest.raises(RecordedError, match=reason) as e:
        read_episode(runs, path)
    assert e.value.status == status and "\n" not in str(e.value)


def test_a_linked_folder_leading_out_is_refused_and_not_listed(runs):
    """An episode folder linked in from outside the runs folder is refused when named and left out of the list."""
    write_episode(runs.parent / "outside" / "ep")
    os.symlink(runs.parent / "outside" / "ep", runs / "linked")
    with pytest.raises(RecordedError, match="a link leading outside") as e:
        read_episode(runs, "linked")
    assert e.value.status == 400
    assert [ep["path"] for ep in list_episodes(runs)] == ["lift/ep"]


@pytest.mark.parametrize(
    ("canvas", "status", "reason"),
    [
        ("../../../outside/x.png", 422, "'..' is refused"),
        ("/etc/passwd", 422, "absolute path is refused"),
        ("canvas/missing.png", 404, "is missing"),
    ],
)
def test_canvas_paths_leading_out_or_missing_are_refused(runs, canvas, status, reason):
    """A turn whose Canvas path is absolute, holds '..' or names no file gets a one-line reason, not a read."""
    rewrite_turns(runs / "lift" / "ep", canvas=canvas)
    with pytest.raises(RecordedError, match=reason) as e:
        canvas_image(runs, "lift/ep", 1)
    assert e.value.status == status


def test_a_canvas_linked_out_or_corrupt_is_refused(runs):
    """A Canvas that is a link to a file outside, or not an image, is refused (422)."""
    ep = runs / "lift" / "ep"
    secret = runs.parent / "outside" / "secret.png"
    secret.write_bytes((ep / "canvas" / "turn_0001.png").read_bytes())
    (ep / "canvas" / "turn_0001.png").unlink()
    os.symlink(secret, ep / "canvas" / "turn_0001.png")
    with pytest.raises(RecordedError, match="a link leading outside") as e:
        canvas_image(runs, "lift/ep", 1)
    assert e.value.status == 422
    (ep / "canvas" / "turn_0002.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 64)
    with pytest.raises(RecordedError, match="not a readable image") as e:
        canvas_image(runs, "lift/ep", 2)
    assert e.value.status == 422


def test_a_turns_file_linked_out_is_refused_not_taken_for_missing(runs):
    """turns.jsonl as a link to a file outside the runs folder refuses the episode (422) instead of reading it."""
    ep = runs / "lift" / "ep"
    outside = runs.parent / "outside" / "turns.jsonl"
    (ep / "turns.jsonl").rename(outside)
    os.symlink(outside, ep / "turns.jsonl")
    with pytest.raises(RecordedError, match="a link leading outside") as e:
        read_episode(runs, "lift/ep")
    assert e.value.status == 422


def test_unreadable_headers_are_refused_in_one_line_and_left_out_of_the_list(runs):
    """An episode.json that is not JSON, or JSON but not an object, is refused (422) and not listed."""
    write_episode(runs / "bad")
    for text, reason in (("{not json", "not valid JSON"), ("[1, 2]", "not a JSON object but list")):
        (runs / "bad" / "episode.json").write_text(text)
        with pytest.raises(RecordedError, match=reason) as e:
            read_episode(runs, "bad")
        assert e.value.status == 422 and "\n" not in str(e.value)
        assert [ep["path"] for ep in list_episodes(runs)] == ["lift/ep"]


def test_too_many_turns_are_refused_and_bad_lines_are_skipped_with_a_reason(runs):
    """More turn records than the limit refuse the episode; lines of the wrong shape are skipped and named."""
    ep = runs / "lift" / "ep"
    good = (ep / "turns.jsonl").read_text().splitlines()[0]
    bad = ['{"turn": "one", "call": {}, "feedback": {}}', "[1]", '{"turn": 3, "call": 5, "feedback": {}}', "{oops"]
    (ep / "turns.jsonl").write_text("\n".join([good, *bad]) + "\n")
    data = read_episode(runs, "lift/ep")
    assert [t["turn"] for t in data["turns"]] == [1] and len(data["problems"]) == 4
    assert "'turn' must be a positive integer" in data["problems"][0] and "not valid JSON" in data["problems"][3]
    (ep / "turns.jsonl").write_text((good + "\n") * 11)
    with pytest.raises(RecordedError, match="more than 10 records") as e:
        open_episode(RecordedFolder(runs, ReadLimits(turns=10)), "lift/ep")
    assert e.value.status == 422


def test_a_missing_runs_folder_lists_nothing_and_is_not_found(tmp_path):
    """A runs folder that does not exist lists no episodes and answers 404 when an episode is asked for."""
    assert list_episodes(tmp_path / "nope") == []
    with pytest.raises(RecordedError, match="not a folder") as e:
        runs_folder(tmp_path / "nope")
    assert e.value.status == 404


def test_a_missing_turn_says_which_exist(runs):
    """A turn the episode does not have is not found, with the range it has."""
    with pytest.raises(RecordedError, match=r"turn 7 is not in 'lift/ep' \(it has turns 1..2\)") as e:
        canvas_image(runs, "lift/ep", 7)
    assert e.value.status == 404
