"""Per-episode results: one row per finished episode, appended to ``results.jsonl`` as it ends.

Each line is written and fsynced on its own, so an interrupted run leaves every finished
episode on disk and at worst a partial last line, which the reader skips. If an episode
appears twice (a retried crash), the last row wins.
"""

from __future__ import annotations

import csv
import json
import os
import warnings
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from waa.eval.errors import ResultsFormatError

RESULTS_FILE = "results.jsonl"
CSV_FILE = "results.csv"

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
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in known})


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
        """Write one row and make it durable before returning."""
        line = json.dumps(row.to_dict(), ensure_ascii=False, allow_nan=False) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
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


def read_rows(path: str | Path) -> list[EpisodeRow]:
    """Rows of a ``results.jsonl`` (or of a run folder); unreadable lines are skipped with a warning.

    Raises:
        ResultsFormatError: If the path does not exist.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS_FILE
    if not path.exists():
        raise ResultsFormatError(f"{path} does not exist: is this a `waa eval` results folder?")
    latest: dict[str, EpisodeRow] = {}
    for i, line in enumerate(path.read_bytes().split(b"\n"), start=1):
        if not line.strip():
            continue
        try:
            row = EpisodeRow.from_dict(json.loads(line.decode("utf-8")))
        except (ValueError, TypeError, UnicodeDecodeError) as e:
            warnings.warn(f"{path}: skipped unreadable line {i}: {e}", stacklevel=2)
            continue
        latest.pop(row.key, None)  # re-insert: a retried episode moves to where it finished
        latest[row.key] = row
    return list(latest.values())


CSV_COLUMNS = [f.name for f in fields(EpisodeRow) if f.name != "usage"]


def write_csv(rows: list[EpisodeRow], path: str | Path) -> Path:
    """Every row as CSV (all columns but the raw usage dict)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.to_dict().items()})
    os.replace(tmp, path)
    return path
