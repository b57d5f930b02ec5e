"""End-to-end `waa eval`: interrupted and resumed run, tables checked against results, faults, reports.

The small eval is robosuite/lift and robosuite/stack, two episodes each, scripted pilot, 8 turns
(lift succeeds in about 6, stack runs out of turns), two workers.
"""

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.output import read_rest, read_until
from waa.eval import read_rows

EVAL = [
    "--tasks",
    "robosuite/lift",
    "robosuite/stack",
    "--episodes",
    "2",
    "--max-turns",
    "8",
    "--workers",
    "2",
    "--no-bar",
]


#: ``[2/4] OK   robosuite/lift init 17: 6 turns, ...``: the runner's line for a finished episode.
EPISODE_LINE = re.compile(r"^\[\d+/4\] \w+\s+(\S+) init (\d+):", re.M)


def waa(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "waa.cli", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw
    )


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """Run the small eval, interrupt it with SIGINT once it reports its first finished episode, then resume it."""
    out = tmp_path_factory.mktemp("eval") / "run"
    proc = waa("eval", *EVAL, "--out", str(out))
    try:
        said = read_until(proc, r"^\[1/4\] ")  # the runner prints an episode's line after appending its row
    except BaseException:
        proc.kill()
        raise
    proc.send_signal(signal.SIGINT)
    first_out = "".join(said) + read_rest(proc)
    interrupted = {
        "rc": proc.returncode,
        "out": first_out,
        "lines": _lines(out / "results.jsonl"),
        "tables": (out / "tables.md").exists(),
    }
    proc = waa("eval", *EVAL, "--out", str(out))
    second_out = read_rest(proc)
    return {"out": out, "interrupted": interrupted, "rc": proc.returncode, "stdout": second_out}


def test_sigint_leaves_a_consistent_folder(run):
    """Ctrl-C stops the run with rc 130; every episode it reported is a whole row, nothing else is; reports exist."""
    it = run["interrupted"]
    assert it["rc"] == 130, it["out"]
    assert re.search(r"waa eval: interrupted; \d episode\(s\) left; run the same command again", it["out"])
    reported = EPISODE_LINE.findall(it["out"])
    rows = [json.loads(line) for line in it["lines"]]  # each line a whole row
    assert reported, it["out"]
    # every reported episode is a row; a row appended in the instant before the interrupt may be unreported
    assert {(r["task"], r["init_index"]) for r in rows} >= {(task, int(init)) for task, init in reported}
    assert len(rows) - len(reported) in (0, 1) and len(rows) < 4, (rows, it["out"])
    assert it["tables"]


def test_resume_runs_only_the_missing_episodes(run):
    """The re-run skips the finished episodes: four rows in all, the first ones untouched."""
    assert run["rc"] == 0, run["stdout"]
    done = len(run["interrupted"]["lines"])
    assert f"{done} already done, {4 - done} to run" in run["stdout"]
    lines = _lines(run["out"] / "results.jsonl")
    assert len(lines) == 4
    assert lines[:done] == run["interrupted"]["lines"]
    rows = read_rows(run["out"])
    assert (
        sorted((r.task, r.status) for r in rows)
        == [("robosuite/lift", "finished")] * 2 + [("robosuite/stack", "finished")] * 2
    )
    assert len({r.init_index for r in rows if r.task == "robosuite/lift"}) == 2  # inits vary


def test_tables_match_the_per_episode_file(run):
    """Success cells, averages and means in the reports agree with results.jsonl."""
    out = run["out"]
    rows = read_rows(out)
    summary = json.loads((out / "summary.json").read_text())
    tables = (out / "tables.md").read_text()
    for task, name in (("robosuite/lift", "Cube lift"), ("robosuite/stack", "Cube stack")):
        rs = [r for r in rows if r.task == task]
        k = sum(r.success for r in rs)
        assert summary["splits"][task] == {"successes": k, "episodes": 2, "percent": 50.0 * k}
        assert f"| {name} | {50.0 * k:.1f} ({k}/2) |" in tables
    lift = [r for r in rows if r.task == "robosuite/lift"]
    assert all(r.success and r.turns <= 8 for r in lift)  # the scripted pilot lifts in ~6 turns
    avg = (100.0 * sum(r.success for r in rows if r.task == "robosuite/lift") / 2 + 100.0 * sum(
        r.success for r in rows if r.task == "robosuite/stack") / 2) / 2  # fmt: skip
    assert summary["robosuite_avg"] == pytest.approx(avg)
    assert summary["per_episode"]["turns"] == pytest.approx(sum(r.turns for r in rows) / 4)
    for r in rows:
        assert r.wall_s > 0 and r.startup_s is not None and r.build_s is not None
        assert (out / r.folder / "report.html").exists()
        assert (out / r.folder / "episode.json").exists()


def test_outputs_index_chart_csv_and_report_regeneration(run):
    """index.html links every episode report; `waa report` regenerates the deleted reports."""
    out = run["out"]
    for name in ("tables.md", "index.html", "success_by_split.png", "results.csv"):
        (out / name).unlink()
    proc = waa("report", str(out))
    text, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0, text
    index = (out / "index.html").read_text()
    for r in read_rows(out):
        assert f"href='{r.folder}/report.html'" in index
    assert (out / "success_by_split.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len((out / "results.csv").read_text().splitlines()) == 5


def test_resuming_with_other_settings_is_refused(run):
    """A different budget in the same folder is an error, not a mixed run."""
    other = ["9" if a == "8" else a for a in EVAL]
    proc = waa("eval", *other, "--out", str(run["out"]))
    text, _ = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "max_turns" in text


def test_compare_two_runs(run, tmp_path):
    """`waa compare` of a run with itself shows zero differences for both tasks."""
    proc = waa("compare", str(run["out"]), str(run["out"]), "--out", str(tmp_path / "c.md"))
    text, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0, text
    for task in ("robosuite/lift", "robosuite/stack"):
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| {task} "))
        assert "| +0.0 | 2 |" in line
    assert (tmp_path / "c.md").read_text().strip() == text.strip()


def test_crashed_and_hung_workers_are_recorded_and_the_rest_completes(tmp_path):
    """A segfaulting and a hanging episode are recorded with their reasons; the third one finishes."""
    out = tmp_path / "faulty"
    args = ["eval", "--tasks", "robosuite/lift", "robosuite/stack", "robosuite/restack", "--episodes", "1"]
    args += [
        "--pilot",
        "faulty",
        "--pilot-module",
        "tests.eval.faulty_pilots",
        "--pilot-option",
        "crash_on=stack the red",
    ]
    args += [
        "--pilot-option",
        "hang_on=restack",
        "--pilot-option",
        f"pid_file={tmp_path / 'hung.pid'}",
        "--max-turns",
        "1",
        "--watchdog-s",
        "60",
        "--workers",
        "2",
    ]
    proc = waa(*args, "--out", str(out), "--no-bar", cwd=Path(__file__).resolve().parents[2])
    text, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, text
    rows = {r.task: r for r in read_rows(out)}
    assert rows["robosuite/lift"].status == "finished" and rows["robosuite/lift"].turns == 1
    assert rows["robosuite/stack"].status == "crashed"
    assert "SIGSEGV" in rows["robosuite/stack"].failure_reason
    assert rows["robosuite/restack"].status == "timeout"
    assert "watchdog" in rows["robosuite/restack"].failure_reason
    assert not any(r.success for r in rows.values())
    assert "HUNG" in text and "CRASH" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["statuses"] == {"finished": 1, "crashed": 1, "timeout": 1}
    pid = int((tmp_path / "hung.pid").read_text())
    with pytest.raises(ProcessLookupError, match="No such process"):  # the hung process did not outlive the run
        os.kill(pid, 0)


def test_unknown_pilot_fails_before_any_episode(tmp_path):
    """An unknown pilot name is refused up front with the list of pilots."""
    proc = waa("eval", "--tasks", "robosuite/lift", "--pilot", "nobody", "--out", str(tmp_path / "x"))
    text, _ = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "unknown pilot" in text and "scripted" in text
    assert not (tmp_path / "x" / "results.jsonl").exists()
