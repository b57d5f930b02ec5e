"""Reading traces: damaged lines are skipped with a warning, missing headers are explained."""

import pytest

from tests.traces.fakes import turn_kwargs
from waa.traces import EpisodeTrace, EpisodeWriter, TraceFormatError, TraceWarning


def test_damaged_middle_line_is_skipped_with_its_number(tmp_path, info):
    """A corrupt line inside the file is skipped, named by its line number, and later turns still load."""
    w = EpisodeWriter(tmp_path, info)
    w.record_turn(**turn_kwargs(1))
    with open(tmp_path / "turns.jsonl", "ab") as f:  # damaged on disk between two turns the writer appends
        f.write(b"{not json}\n")
    w.record_turn(**turn_kwargs(2))
    w.close()
    with pytest.warns(TraceWarning, match="unreadable line 2"):
        trace = EpisodeTrace.open(tmp_path)
    assert [t.turn for t in trace] == [1, 2] and len(trace.problems) == 1


def test_missing_episode_file(tmp_path):
    """A folder without episode.json is refused with the reason."""
    with pytest.raises(TraceFormatError, match="episode.json is missing"):
        EpisodeTrace.open(tmp_path)


def test_open_by_episode_file_and_unknown_turn(tmp_path, info):
    """The episode.json path opens the folder; asking for a turn that is not there names the count."""
    w = EpisodeWriter(tmp_path, info)
    w.record_turn(**turn_kwargs(1))
    w.close()
    trace = EpisodeTrace.open(tmp_path / "episode.json")
    assert trace.folder == tmp_path and trace.success is None
    with pytest.raises(KeyError, match="has 1 readable turns"):
        trace.turn(5)


def test_turn_without_canvas_or_state(tmp_path, info):
    """Canvas and state are optional; loading them then answers None."""
    w = EpisodeWriter(tmp_path, info)
    kw = turn_kwargs(1)
    kw.pop("canvas"), kw.pop("state")
    w.record_turn(**kw)
    w.close()
    trace = EpisodeTrace.open(tmp_path)
    assert trace.load_canvas(trace[0]) is None and trace.load_state(trace[0]) is None
