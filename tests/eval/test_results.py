"""results.jsonl: durable appends, partial lines skipped, latest row per episode, CSV."""

import csv

import pytest

from tests.eval.rows import row
from waa.eval import ResultsFormatError, ResultsLog, read_rows
from waa.eval.results import EpisodeRow, usage_fields, write_csv


def test_rows_read_back_and_a_retry_replaces_the_first_attempt(tmp_path):
    """Every appended row reads back; a later row of the same episode wins."""
    log = ResultsLog(tmp_path)
    log.append(row("robosuite/lift", 1, True))
    log.append(row("robosuite/lift", 2, False, status="crashed", failure_reason="worker died"))
    log.append(row("robosuite/lift", 2, True))
    rows = log.rows()
    assert [(r.init_index, r.success, r.status) for r in rows] == [(1, True, "finished"), (2, True, "finished")]


def test_partial_last_line_is_skipped_and_never_glued_to(tmp_path):
    """A killed writer's partial line is skipped; the next append starts on a new line."""
    log = ResultsLog(tmp_path)
    log.append(row("robosuite/lift", 1, True))
    with open(log.path, "ab") as f:
        f.write(b'{"task": "robosuite/li')
    with pytest.warns(UserWarning, match="unreadable line 2"):
        assert len(log.rows()) == 1
    log.append(row("robosuite/stack", 0, False))
    with pytest.warns(UserWarning, match="unreadable line 2"):  # still skipped, never glued to
        assert [r.task for r in log.rows()] == ["robosuite/lift", "robosuite/stack"]


def test_missing_results_is_a_clear_error(tmp_path):
    """Reading a folder without results.jsonl names the folder."""
    with pytest.raises(ResultsFormatError, match="waa eval"):
        read_rows(tmp_path)


def test_bad_status_is_refused():
    """A row's status is one of finished / crashed / timeout."""
    with pytest.raises(ValueError, match="status"):
        row("robosuite/lift", 0, False, status="weird")


def test_usage_names_map_to_columns():
    """OpenAI-style usage names fill the model-call, token and cost columns."""
    u = usage_fields({"prompt_tokens": 1200, "completion_tokens": 30, "calls": 4, "cost_usd": 0.01})
    assert u == {"model_calls": 4, "input_tokens": 1200, "output_tokens": 30, "cost_usd": 0.01}
    assert usage_fields({})["model_calls"] is None


def test_csv_has_every_episode(tmp_path):
    """results.csv holds a line per row with the per-episode columns."""
    rows = [row("robosuite/lift", i, i % 2 == 0, model_calls=3) for i in range(3)]
    with open(write_csv(rows, tmp_path / "r.csv")) as f:
        got = list(csv.DictReader(f))
    assert [g["init_index"] for g in got] == ["0", "1", "2"]
    assert got[1]["success"] == "False" and got[0]["model_calls"] == "3" and got[0]["cost_usd"] == ""
    assert set(got[0]) >= {"task", "split", "turns", "physical_ops", "wall_s", "failure_reason", "folder"}
    assert EpisodeRow.from_dict({**rows[0].to_dict(), "future_field": 1}).task == "robosuite/lift"
