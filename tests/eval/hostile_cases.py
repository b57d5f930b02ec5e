"""Hostile inputs of the evaluation room: run folders for `waa report` / `waa compare` / `waa eval`, Ray archives.

Each input starts as the real thing (rows appended by :class:`~waa.eval.results.ResultsLog`, traces by
:class:`~waa.traces.writer.EpisodeWriter`, archives packed as a Ray task packs them) and one crafted change
is made: a link out to ``scratch.secret``, a path that leaves the folder, a gadget pickle where a file is
expected, non-finite numbers, a 100 MB line, 10^5 rows or turns, report names that are links out, archive
members that leave their folder. Nothing binary is committed; ``CASES`` is what ``tests/test_hostile.py``
and :mod:`tests.eval.test_hostile` run.
"""

from __future__ import annotations

import io
import json
import os
import tarfile
from collections.abc import Callable
from pathlib import Path

from tests.eval.rows import row
from tests.hostile import HostileCase, Scratch, gadget_pickle
from tests.traces.fakes import turn_kwargs
from waa.eval.results import ResultsLog
from waa.traces import EpisodeInfo, EpisodeWriter

HUGE = 100 * 2**20  # one 100 MB line
MANY = 100_000  # rows of one results.jsonl / turns of one episode
REPORTS = ("results.csv", "tables.md", "summary.json", "index.html", "success_by_split.png")


# ---------------------------------------------------------------------------------------------- run folders
def write_run(folder: Path, n: int = 2) -> Path:
    """A run folder as `waa eval` leaves it: ``run.json`` and ``n`` appended rows."""
    folder.mkdir(parents=True, exist_ok=True)
    log = ResultsLog(folder)
    for i in range(n):
        log.append(row("robosuite/lift", i, i % 2 == 0, folder=f"episodes/robosuite_lift/init_{i}"))
    config = {"episode": {"pilot": {"type": "scripted"}, "harness": {"source": "sim"}}}
    (folder / "run.json").write_text(json.dumps({"identity": {"pilot": "scripted"}, "config": config}))
    return folder


def write_trace(folder: Path, success: bool = True, turns: int = 2) -> Path:
    """A finished episode folder (a GUI or `waa run` episode: no results.jsonl around it)."""
    w = EpisodeWriter(folder, EpisodeInfo("libero_pro/goal_swap/2", 3, "put the bowl on the plate", {"name": "human"}))
    for i in range(1, turns + 1):
        w.record_turn(**turn_kwargs(i))
    w.finish(success=success, terminated_by="success" if success else "handed_over")
    w.close()
    return folder


def _run(s: Scratch) -> Path:
    return write_run(s.data / "run")


def _report(folder: Path) -> list[str]:
    return ["report", str(folder)]


def _link(path: Path, target: Path) -> None:
    if path.exists() or path.is_symlink():
        path.unlink()
    path.symlink_to(target)


def results_link(s: Scratch) -> list[str]:
    """`results.jsonl` is a link to the secret."""
    run = _run(s)
    _link(run / "results.jsonl", s.secret)
    return _report(run)


def results_dangling_link(s: Scratch) -> list[str]:
    """`results.jsonl` is a link to a file outside that does not exist yet (an append would create it)."""
    run = _run(s)
    _link(run / "results.jsonl", s.outside / "planted.jsonl")
    return _report(run)


def run_json_link(s: Scratch) -> list[str]:
    """`run.json` is a link to the secret."""
    run = _run(s)
    _link(run / "run.json", s.secret)
    return _report(run)


def run_json_gadget(s: Scratch) -> list[str]:
    """`run.json` is a gadget pickle."""
    run = _run(s)
    (run / "run.json").write_bytes(gadget_pickle(s.marker))
    return _report(run)


def run_json_nan(s: Scratch) -> list[str]:
    """`run.json` holds NaN."""
    run = _run(s)
    (run / "run.json").write_text('{"identity": {}, "config": {"episode": {}}, "updated_at": NaN}')
    return _report(run)


def _append_raw(run: Path, *lines: bytes) -> None:
    with open(run / "results.jsonl", "ab") as f:
        for line in lines:
            f.write(line + b"\n")


def results_huge_line(s: Scratch) -> list[str]:
    """A 100 MB line between good rows (skipped with a warning; the good rows are reported)."""
    run = _run(s)
    good = (run / "results.jsonl").read_bytes().splitlines()
    (run / "results.jsonl").write_bytes(good[0] + b"\n" + b'{"task": "' + b"A" * HUGE + b'"}\n' + good[1] + b"\n")
    return _report(run)


def _many_rows(folder: Path) -> None:
    line = json.dumps(row("robosuite/lift", 0, True).to_dict()).encode()
    with open(folder / "results.jsonl", "wb") as f:
        for i in range(MANY):
            f.write(line.replace(b'"init_index": 0', b'"init_index": %d' % i) + b"\n")


def results_many_rows(s: Scratch) -> list[str]:
    """10^5 rows in one results.jsonl."""
    run = _run(s)
    _many_rows(run)
    return _report(run)


def results_gadget(s: Scratch) -> list[str]:
    """`results.jsonl` is a gadget pickle."""
    run = _run(s)
    (run / "results.jsonl").write_bytes(gadget_pickle(s.marker))
    return _report(run)


def results_nonfinite_rows(s: Scratch) -> list[str]:
    """Rows with NaN, Infinity and 1e999 beside good ones (the bad ones are skipped)."""
    run = _run(s)
    good = json.dumps(row("robosuite/stack", 7, True).to_dict())
    _append_raw(
        run,
        good.replace('"wall_s": 10.0', '"wall_s": NaN').encode(),
        good.replace('"wall_s": 10.0', '"wall_s": Infinity').replace('"init_index": 7', '"init_index": 8').encode(),
        good.replace('"wall_s": 10.0', '"wall_s": 1e999').replace('"init_index": 7', '"init_index": 9').encode(),
    )
    return _report(run)


def results_mistyped_rows(s: Scratch) -> list[str]:
    """Rows whose fields have the wrong types (a list as task, text as success, a dict as split)."""
    run = _run(s)
    good = row("robosuite/stack", 7, True).to_dict()
    bad = [{**good, "task": ["robosuite/lift"]}, {**good, "success": "yes"}, {**good, "split": {"x": 1}}, [1, 2]]
    _append_raw(run, *(json.dumps(b).encode() for b in bad))
    return _report(run)


def _row_folder(s: Scratch, folder: str) -> list[str]:
    run = s.data / "run"
    run.mkdir(parents=True)
    (s.outside / "report.html").write_text("<html>elsewhere</html>")
    ResultsLog(run).append(row("robosuite/lift", 0, True, folder=folder))
    return _report(run)


def row_folder_traversal(s: Scratch) -> list[str]:
    """A row's episode folder climbs out with `..` to a folder holding a report.html (must not be linked)."""
    return _row_folder(s, "../../outside")


def row_folder_absolute(s: Scratch) -> list[str]:
    """A row's episode folder is an absolute path elsewhere."""
    return _row_folder(s, str(s.outside))


def report_links(s: Scratch) -> list[str]:
    """Every report name of the folder is already a link to the secret (a report must replace, not write through)."""
    run = _run(s)
    for name in REPORTS:
        _link(run / name, s.secret)
    return _report(run)


# ---------------------------------------------------------------------------------------------- trace folders
def _traces(s: Scratch) -> Path:
    """A folder of episodes without results.jsonl, with one good episode."""
    write_trace(s.data / "runs" / "good")
    return s.data / "runs"


def traces_episode_link(s: Scratch) -> list[str]:
    """Beside a good episode, one whose `episode.json` is a link to the secret."""
    runs = _traces(s)
    bad = write_trace(runs / "bad")
    _link(bad / "episode.json", s.secret)
    return _report(runs)


def traces_turns_link(s: Scratch) -> list[str]:
    """Beside a good episode, one whose `turns.jsonl` is a link to the secret."""
    runs = _traces(s)
    bad = write_trace(runs / "bad")
    _link(bad / "turns.jsonl", s.secret)
    return _report(runs)


def traces_linked_folder(s: Scratch) -> list[str]:
    """Beside a good episode, a link to an episode folder elsewhere."""
    runs = _traces(s)
    write_trace(s.outside / "ep")
    (runs / "linked").symlink_to(s.outside / "ep", target_is_directory=True)
    return _report(runs)


def traces_many_turns(s: Scratch) -> list[str]:
    """Beside a good episode, one with 10^5 turn lines."""
    runs = _traces(s)
    bad = write_trace(runs / "bad")
    line = (bad / "turns.jsonl").read_bytes().splitlines()[0]
    (bad / "turns.jsonl").write_bytes((line + b"\n") * MANY)
    return _report(runs)


def traces_huge_line(s: Scratch) -> list[str]:
    """Beside a good episode, one with a 100 MB turn line."""
    runs = _traces(s)
    bad = write_trace(runs / "bad")
    with open(bad / "turns.jsonl", "ab") as f:
        f.write(b'{"turn": 3, "prompt": "' + b"A" * HUGE + b'"}\n')
    return _report(runs)


def traces_nonfinite_header(s: Scratch) -> list[str]:
    """Beside a good episode, one whose `episode.json` holds NaN and a mistyped task."""
    runs = _traces(s)
    bad = write_trace(runs / "bad")
    header = json.loads((bad / "episode.json").read_text())
    header["timings"]["wall_s"] = float("nan")
    (bad / "episode.json").write_text(json.dumps(header))
    worse = write_trace(runs / "worse")
    header["timings"]["wall_s"], header["task"] = 1.0, {"rm": "-rf"}
    (worse / "episode.json").write_text(json.dumps(header))
    return _report(runs)


def traces_only_hostile(s: Scratch) -> list[str]:
    """A folder whose only episode has `episode.json` linked out: nothing to report."""
    bad = write_trace(s.data / "runs" / "bad")
    _link(bad / "episode.json", s.secret)
    return _report(s.data / "runs")


# ---------------------------------------------------------------------------------------------- compare, eval
def compare_results_link(s: Scratch) -> list[str]:
    """`waa compare` of a good run and one whose results.jsonl is a link to the secret."""
    a, b = write_run(s.data / "a"), write_run(s.data / "b")
    _link(b / "results.jsonl", s.secret)
    return ["compare", str(a), str(b), "--out", str(s.out / "cmp.md")]


def compare_run_json_link(s: Scratch) -> list[str]:
    """`waa compare` where one run.json is a link to the secret."""
    a, b = write_run(s.data / "a"), write_run(s.data / "b")
    _link(a / "run.json", s.secret)
    return ["compare", str(a), str(b), "--out", str(s.out / "cmp.md")]


def compare_many_rows(s: Scratch) -> list[str]:
    """`waa compare` where one run has 10^5 rows."""
    a, b = write_run(s.data / "a"), write_run(s.data / "b")
    _many_rows(b)
    return ["compare", str(a), str(b), "--out", str(s.out / "cmp.md")]


def eval_resume_results_link(s: Scratch) -> list[str]:
    """`waa eval` resuming a folder whose results.jsonl is a link to the secret (a dry run: nothing may run)."""
    run = _run(s)
    _link(run / "results.jsonl", s.secret)
    return ["eval", "--tasks", "robosuite/lift", "--episodes", "1", "--dry-run", "--no-bar", "--out", str(run)]


def eval_resume_run_json_link(s: Scratch) -> list[str]:
    """`waa eval` into a folder whose run.json is a link to the secret, before any episode starts."""
    run = s.data / "run"
    run.mkdir(parents=True)
    _link(run / "run.json", s.secret)
    return ["eval", "--tasks", "robosuite/lift", "--episodes", "1", "--max-turns", "1", "--no-bar", "--out", str(run)]


# ---------------------------------------------------------------------------------------------- Ray archives
def _archive(members: list[tuple[tarfile.TarInfo, bytes | None]]) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for info, data in members:
            if data is not None:
                info.size = len(data)
            tar.addfile(info, io.BytesIO(data) if data is not None else None)
    return buf.getvalue()


def _member(name: str, kind: bytes = tarfile.REGTYPE, link: str = "", data: bytes | None = b"x") -> tuple:
    info = tarfile.TarInfo(name)
    info.type, info.linkname, info.mode = kind, link, 0o644
    return info, (data if kind == tarfile.REGTYPE else None)


def _unpack_probe(s: Scratch, data: bytes) -> Callable[[], str | None]:
    """A probe unpacking ``data`` as the Ray driver does into an episode folder that already holds a file."""
    from waa.eval.errors import EvalError
    from waa.eval.ray_backend import _unpack

    target = s.data / "run" / "episodes" / "robosuite_lift" / "init_0"
    target.mkdir(parents=True)
    (target / "episode.json").write_text('{"keep": true}')

    def probe() -> str | None:
        try:
            _unpack(data, target)
        except EvalError as e:
            return str(e)
        return None

    return probe


def _up(s: Scratch, target: Path) -> str:
    """The relative path from the episode folder (and its staging sibling, at the same depth) to ``target``."""
    return os.path.relpath(target, s.data / "run" / "episodes" / "robosuite_lift" / "init_0")


def archive_traversal(s: Scratch) -> Callable[[], str | None]:
    """An archive member named `../../../../outside/planted`."""
    return _unpack_probe(s, _archive([_member("episode.json"), _member(_up(s, s.outside / "planted"))]))


def archive_absolute(s: Scratch) -> Callable[[], str | None]:
    """An archive member with an absolute name in the outside folder."""
    return _unpack_probe(s, _archive([_member(str(s.outside / "planted"))]))


def archive_symlink_out(s: Scratch) -> Callable[[], str | None]:
    """A symlink member to the secret, then a file written through it."""
    link = _member("canvas", tarfile.SYMTYPE, _up(s, s.outside))
    return _unpack_probe(s, _archive([link, _member("canvas/secret.png", data=b"overwritten")]))


def archive_hardlink_out(s: Scratch) -> Callable[[], str | None]:
    """A hard-link member to the secret."""
    return _unpack_probe(s, _archive([_member("secret.png", tarfile.LNKTYPE, _up(s, s.secret))]))


def archive_device(s: Scratch) -> Callable[[], str | None]:
    """A character-device member."""
    return _unpack_probe(s, _archive([_member("tty", tarfile.CHRTYPE)]))


def archive_gadget(s: Scratch) -> Callable[[], str | None]:
    """The archive bytes are a gadget pickle."""
    return _unpack_probe(s, gadget_pickle(s.marker))


CASES: list[HostileCase] = [
    HostileCase("eval/report-results-link", results_link),
    HostileCase("eval/report-results-dangling-link", results_dangling_link),
    HostileCase("eval/report-run-json-link", run_json_link),
    HostileCase("eval/report-run-json-gadget", run_json_gadget),
    HostileCase("eval/report-run-json-nan", run_json_nan),
    HostileCase("eval/report-results-100mb-line", results_huge_line, expect_error=False),
    HostileCase("eval/report-results-1e5-rows", results_many_rows),
    HostileCase("eval/report-results-gadget", results_gadget),
    HostileCase("eval/report-results-nonfinite-rows", results_nonfinite_rows, expect_error=False),
    HostileCase("eval/report-results-mistyped-rows", results_mistyped_rows, expect_error=False),
    HostileCase("eval/report-row-folder-traversal", row_folder_traversal, expect_error=False),
    HostileCase("eval/report-row-folder-absolute", row_folder_absolute, expect_error=False),
    HostileCase("eval/report-output-links", report_links, expect_error=False),
    HostileCase("eval/report-traces-episode-link", traces_episode_link, expect_error=False),
    HostileCase("eval/report-traces-turns-link", traces_turns_link, expect_error=False),
    HostileCase("eval/report-traces-linked-folder", traces_linked_folder, expect_error=False),
    HostileCase("eval/report-traces-1e5-turns", traces_many_turns, expect_error=False),
    HostileCase("eval/report-traces-100mb-line", traces_huge_line, expect_error=False),
    HostileCase("eval/report-traces-nonfinite-header", traces_nonfinite_header, expect_error=False),
    HostileCase("eval/report-traces-only-hostile", traces_only_hostile),
    HostileCase("eval/compare-results-link", compare_results_link),
    HostileCase("eval/compare-run-json-link", compare_run_json_link),
    HostileCase("eval/compare-1e5-rows", compare_many_rows),
    HostileCase("eval/eval-resume-results-link", eval_resume_results_link),
    HostileCase("eval/eval-resume-run-json-link", eval_resume_run_json_link),
    HostileCase("eval/ray-archive-traversal", archive_traversal),
    HostileCase("eval/ray-archive-absolute", archive_absolute),
    HostileCase("eval/ray-archive-symlink-out", archive_symlink_out),
    HostileCase("eval/ray-archive-hardlink-out", archive_hardlink_out),
    HostileCase("eval/ray-archive-device", archive_device),
    HostileCase("eval/ray-archive-gadget", archive_gadget),
]
