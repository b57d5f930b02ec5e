"""Rows from traces: folders no `waa eval` wrote (GUI, branches) give the same rows and reports."""

from tests.traces.fakes import turn_kwargs
from waa.eval.report import TABLES_FILE, write_reports
from waa.eval.trace_rows import rows_from_traces
from waa.traces import EpisodeInfo, EpisodeWriter


def _episode(folder, task: str, pilot: str, success: bool, turns: int) -> None:
    w = EpisodeWriter(folder, EpisodeInfo(task, 3, "put the bowl on the plate", {"name": pilot}))
    for i in range(1, turns + 1):
        w.record_turn(**turn_kwargs(i))
    w.finish(success=success, terminated_by="success" if success else "handed_over")
    w.close()


def test_each_trace_is_a_row_with_its_outcome(tmp_path):
    """Task, split, pilot, verdict, turns, physical operations and the folder come from episode.json."""
    _episode(tmp_path / "a" / "first", "libero_pro/goal_swap/2", "scripted", False, 2)
    _episode(tmp_path / "branches" / "second", "libero_pro/goal_swap/2", "human", True, 3)
    rows = rows_from_traces(tmp_path)
    assert [(r.pilot, r.success, r.turns, r.terminated_by) for r in rows] == [
        ("scripted", False, 2, "handed_over"),
        ("human", True, 3, "success"),
    ]
    assert {r.split for r in rows} == {"libero_pro/goal_swap"} and rows[1].folder == "branches/second"
    assert rows[1].physical_ops == sum(bool(turn_kwargs(i)["feedback"].moved_robot) for i in (1, 2, 3))


def test_report_of_a_folder_of_traces_has_the_tables(tmp_path):
    """`waa report` on a folder without results.jsonl builds the LIBERO-Pro table from its traces."""
    _episode(tmp_path / "ep", "libero_pro/goal_swap/2", "human", True, 3)
    write_reports(tmp_path)
    tables = (tmp_path / TABLES_FILE).read_text()
    assert "traces in" in tables and "LIBERO-Pro success" in tables and "1 successes" in tables
