"""Every hostile case of the evaluation room, watched: refused in one line or read in part, nothing run or read."""

import pytest

from tests.eval.hostile_cases import (
    CASES,
    REPORTS,
    report_links,
    results_huge_line,
    results_mistyped_rows,
    results_nonfinite_rows,
    row_folder_absolute,
    row_folder_traversal,
    traces_episode_link,
    traces_huge_line,
    traces_linked_folder,
    traces_many_turns,
    traces_turns_link,
)
from tests.eval.rows import row
from tests.hostile import SECRET, Scratch, run_case
from waa.cli import main
from waa.eval.results import ResultsLog
from waa.traces.errors import RecordedDataError


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_hostile_case(case, tmp_path):
    """The case's command refuses it (or reads it in part) with no process, pickle, outside read or traceback."""
    outcome = run_case(case, tmp_path)
    assert outcome.problems(case.expect_error) == []


def test_report_replaces_links_and_keeps_the_secret(tmp_path):
    """Report names that were links to a file outside become the reports; the file outside is unchanged."""
    s = Scratch(tmp_path)
    assert main(report_links(s)) == 0
    run = s.data / "run"
    assert s.secret.read_bytes() == SECRET + b"\n"
    for name in REPORTS:
        assert not (run / name).is_symlink() and SECRET not in (run / name).read_bytes()
    assert "2 episodes" in (run / "tables.md").read_text()
    assert not [p for p in run.iterdir() if p.name.endswith(".tmp")]


def test_index_never_links_outside(tmp_path):
    """A row whose folder climbs out gets no report link in index.html, whatever lies there."""
    for build in (row_folder_traversal, row_folder_absolute):
        s = Scratch(tmp_path / build.__name__)
        assert main(build(s)) == 0
        page = (s.data / "run" / "index.html").read_text()
        assert "(no report)" in page and "report.html" not in page


def test_rows_read_in_part_keep_the_good_ones(tmp_path, capsys):
    """A 100 MB line, non-finite and mistyped rows are skipped with one warning line each; the good rows count."""
    for build, good in ((results_huge_line, 2), (results_nonfinite_rows, 2), (results_mistyped_rows, 2)):
        s = Scratch(tmp_path / build.__name__)
        assert main(build(s)) == 0
        assert f"{good} episodes" in (s.data / "run" / "tables.md").read_text()
        err = capsys.readouterr().err.splitlines()
        assert err and all(line.startswith("waa report: warning: ") for line in err)


def test_traces_left_out_are_named_and_the_good_one_reported(tmp_path, capsys):
    """Beside hostile traces the good episode alone is reported (a 100 MB turn line is skipped, its trace kept)."""
    cases = [(traces_episode_link, 1), (traces_turns_link, 1), (traces_linked_folder, 1), (traces_many_turns, 1)]
    for build, episodes in [*cases, (traces_huge_line, 2)]:
        s = Scratch(tmp_path / build.__name__)
        assert main(build(s)) == 0
        tables = (s.data / "runs" / "tables.md").read_text()
        assert f"{episodes} episodes, {episodes} successes" in tables
        assert all(line.startswith("waa report: warning: ") for line in capsys.readouterr().err.splitlines())


def test_results_append_refuses_a_link_out(tmp_path):
    """`waa eval` never appends a row through a results.jsonl that links out of the run folder."""
    s = Scratch(tmp_path)
    run = s.data / "run"
    run.mkdir()
    (run / "results.jsonl").symlink_to(s.outside / "planted.jsonl")
    with pytest.raises(RecordedDataError, match="a link leading outside"):
        ResultsLog(run).append(row("robosuite/lift", 0, True))
    assert not (s.outside / "planted.jsonl").exists()
