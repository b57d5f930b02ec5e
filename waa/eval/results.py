"""Per-episode results: one row per finished episode, appended to ``results.jsonl`` as it ends.

Each line is written and fsynced on its own, so an interrupted run leaves every finished
episode on disk and at worst a partial last line, which the reader skips. If an episode
appears twice (a retried crash), the last row wins.

A results folder may come from elsewhere: ``results.jsonl`` is read through
:class:`~waa.traces.recorded.RecordedFolder` (no link out, lines bounded, at most
:data:`MAX_ROWS` rows, finite numbers only) and every row's fields are type-checked; a line
that fails is skipped with a warning, as a partial line is.
"""

from __future__ import annotations

import csv
import io
import json
import os
import warnings
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from waa.eval.errors import ResultsFormatError
from waa.eval.files import write_atomic
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder, finite

RESULTS_FILE = "results.jsonl"
CSV_FILE = "results.csv"

#: Rows one ``results.jsonl`` may hold: the paper's protocol is ~1,000 episodes; far more is not a run.
MAX_ROWS = 50_000

#: How a row's episode ended as a process: ran to its end, raised/died, or was killed by the watchdog.
STATUSES = ("finished", "crashed", "timeout")


@dataclass
class EpisodeRow:
    """One episode's outcome and cost.

    Attributes:
        task, split, init_index, episode: See :class:`~waa.eval.plan.EpisodeJob`.
        pilot: Pilot registry name.
        success: The benchmark's own check.
        status: ``finished``, ``crashed`` (the worker raised or died) or ``timeout`` (killed by the watchdog).
        turns, physical_ops: Main-agent turns and physical operations used.
        wall_s: Episode wall time (scene build included), seconds.
        model_calls, input_tokens, output_tokens, cost_usd: Model usage the pilot reported
            (``None`` when it reports none, e.g. the scripted pilot).
        failure_reason: Why it failed (``None`` on success).
        terminated_by: What ended it (``success``, ``finish_task``, ``budget``, ``pilot_error`` …).
        folder: Episode folder, relative to the run folder.
        startup_s: Process start to worker ready (interpreter + imports), for the first episode of a process.
        build_s: Scene build + harness set-up.
        process_s: Whole process time seen by the runner, for the first episode of a process.
        finished_at: Unix time the row was written.
        host: Machine that ran it.
        skills: The skill library consulted (``name``, ``version``, ``hash``), ``None`` for zero-shot.
        usage: Every numeric usage counter, summed over every model call of the episode.
        usage_by_role: The same per role (``main``, ``imagination``, ``grounding``, ``skill_*``).
    """

    task: str
    split: str
    init_index: int
    episode: int
    pilot: str
    success: bool
    status: str
    turns: int = 0
    physical_ops: int = 0
    wall_s: float = 0.0
    model_calls: float | None = None
    input_tokens: float | None = None
    output_tokens: float | None = None
    cost_usd: float | None = None
    failure_reason: str | None = None
    terminated_by: str | None = None
    folder: str = ""
    startup_s: float | None = None
    build_s: float | None = None
    process_s: float | None = None
    finished_at: float = 0.0
    host: str = ""
    usage: dict[str, Any] = field(default_factory=dict)
    skills: dict[str, Any] | None = None
    usage_by_role: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")

    @property
    def key(self) -> str:
        return f"{self.task}@{self.init_index}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EpisodeRow:
        """A row from its record (unknown keys ignored).

        Raises:
            ValueError: If a field has the wrong type (e.g. a list as ``task``) or ``status`` is unknown.
            TypeError: If a required field is missing.
        """
        if not isinstance(d, dict):
            raise ValueError(f"a row must be a JSON object, not {type(d).__name__}")
        known = {f.name for f in fields(cls)}
        kept = {k: v for k, v in d.items() if k in known}
        for k, v in kept.items():
            ok = _FIELD_TYPES[k]
            if not isinstance(v, ok) or (isinstance(v, bool) and bool not in ok):
                raise ValueError(f"field {k!r} holds {type(v).__name__} {str(v)[:40]!r}")
        return cls(**kept)


_NUM = (int, float)
#: What each field of a row may hold (``bool`` counts as a number only where it is listed).
_FIELD_TYPES: dict[str, tuple[type, ...]] = {
    **dict.fromkeys(("task", "split", "pilot", "status", "folder", "host"), (str,)),
    **dict.fromkeys(("failure_reason", "terminated_by"), (str, type(None))),
    **dict.fromkeys(("init_index", "episode", "turns", "physical_ops"), (int,)),
    "success": (bool,),
    **dict.fromkeys(("wall_s", "finished_at"), _NUM),
    **dict.fromkeys(
        ("model_calls", "input_tokens", "output_tokens", "cost_usd", "startup_s", "build_s", "process_s"),
        (*_NUM, type(None)),
    ),
    **dict.fromkeys(("usage", "usage_by_role"), (dict,)),
    "skills": (dict, type(None)),
}


def usage_fields(usage: dict[str, Any]) -> dict[str, float | None]:
    """Map a pilot's usage counters to the row's columns (common OpenAI-style names accepted)."""

    def first(*names: str) -> float | None:
        for n in names:
            v = usage.get(n)
            if isinstance(v, int | float) and not isinstance(v, bool):
                return v
        return None

    return {
        "model_calls": first("model_calls", "calls", "requests"),
        "input_tokens": first("input_tokens", "prompt_tokens"),
        "output_tokens": first("output_tokens", "completion_tokens"),
        "cost_usd": first("cost_usd", "cost"),
    }


class ResultsLog:
    """Append-only ``results.jsonl`` of a run folder."""

    def __init__(self, run_dir: str | Path) -> None:
        self.path = Path(run_dir) / RESULTS_FILE

    def append(self, row: EpisodeRow) -> None:
        """Write one row and make it durable before returning.

        Raises:
            RecordedDataError: If ``results.jsonl`` is a link leading out of the run folder (never appended to).
        """
        line = json.dumps(row.to_dict(), ensure_ascii=False, allow_nan=False) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        RecordedFolder(self.path.parent).path(self.path.name, "results file", must_exist=False)
        with open(self.path, "ab") as f:
            if f.tell() > 0 and not _ends_with_newline(self.path):
                f.write(b"\n")  # a killed writer left a partial line: never glue a row onto it
            f.write(line.encode("utf-8"))
            f.flush()
            os.fsync(f.fileno())

    def rows(self) -> list[EpisodeRow]:
        """Every readable row, latest per episode, in first-seen order."""
        return read_rows(self.path)


def _ends_with_newline(path: Path) -> bool:
    with open(path, "rb") as f:
        f.seek(-1, os.SEEK_END)
        return f.read(1) == b"\n"


def read_rows(path: str | Path, require_rows: bool = False) -> list[EpisodeRow]:
    """Rows of a ``results.jsonl`` (or of a run folder); unreadable lines are skipped with a warning.

    Args:
        path: A run folder or its ``results.jsonl``.
        require_rows: Refuse a file whose lines are all unreadable (for reports: a file of garbage is
            not an empty run). A resumed run tolerates it: a killed first row leaves only a partial line.

    Raises:
        ResultsFormatError: If the file does not exist (or, ``require_rows``, holds no readable row).
        RecordedDataError: If it is refused: a link leading out of its folder, more than :data:`MAX_ROWS`
            rows.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS_FILE
    if not os.path.lexists(path):
        raise ResultsFormatError(f"{path} does not exist: is this a `waa eval` results folder?")
    folder = RecordedFolder(path.parent)
    latest: dict[str, EpisodeRow] = {}
    unreadable = 0
    for i, item in folder.read_jsonl(path.name, max_lines=MAX_ROWS):
        try:
            if isinstance(item, RecordedDataError):
                raise item
            row = EpisodeRow.from_dict(finite(item, "row"))
        except (ValueError, TypeError, RecordedDataError) as e:
            unreadable += 1
            reason = str(e).removeprefix(f"{folder.name(path.name)}: line {i}").lstrip(": ").removesuffix("; skipped")
            warnings.warn(f"{path}: skipped unreadable line {i}: {reason}", stacklevel=2)
            continue
        latest.pop(row.key, None)  # re-insert: a retried episode moves to where it finished
        latest[row.key] = row
    if require_rows and unreadable and not latest:
        raise ResultsFormatError(f"{path}: no readable row ({unreadable} unreadable lines): not a results file")
    return list(latest.values())


CSV_COLUMNS = [f.name for f in fields(EpisodeRow) if f.name != "usage"]


def write_csv(rows: list[EpisodeRow], path: str | Path) -> Path:
    """Every row as CSV (all columns but the raw usage dict)."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None else v) for k, v in r.to_dict().items()})
    return write_atomic(path, buf.getvalue())
