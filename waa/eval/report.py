"""Reports of a run folder, regenerated from ``results.jsonl`` alone (``waa report RUN_DIR``).

A folder without ``results.jsonl`` (the GUI's episodes, branches, ``waa run`` outputs) is
reported from the traces under it (:mod:`waa.eval.trace_rows`).

Writes ``results.csv``, ``tables.md`` (LIBERO-Pro, robosuite and cost tables, per-task
success, failures), ``summary.json`` (the aggregates, machine-readable), ``index.html``
and ``success_by_split.png``.

The folder may come from elsewhere: ``results.jsonl``, ``run.json`` and the traces are read
through :class:`~waa.traces.recorded.RecordedFolder`, everything is read before anything is
written, and each report is written through a fresh file renamed over its name
(:func:`~waa.eval.files.write_atomic`), so a report name that is a link out is replaced, not
written through.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from waa.eval.chart import success_chart
from waa.eval.files import write_atomic
from waa.eval.html_index import render_index
from waa.eval.results import CSV_FILE, RESULTS_FILE, EpisodeRow, read_rows, write_csv
from waa.eval.tables import (
    cost_summary,
    cost_table,
    failures_list,
    libero_pro_table,
    mean_of_rates,
    per_task_table,
    rates_by,
    robosuite_table,
    skill_setting,
)
from waa.traces.recorded import RecordedFolder, finite

RUN_FILE = "run.json"
TABLES_FILE = "tables.md"
SUMMARY_FILE = "summary.json"
INDEX_FILE = "index.html"
CHART_FILE = "success_by_split.png"


def read_run_file(run_dir: Path) -> dict[str, Any] | None:
    """``run.json`` of a run folder (``None`` when there is none), read as recorded data.

    Raises:
        RecordedDataError: If it is a link out of the folder, too big, not JSON, or holds a non-finite number.
    """
    if not os.path.lexists(run_dir / RUN_FILE):
        return None
    folder = RecordedFolder(run_dir)
    d = finite(folder.read_json(RUN_FILE, "run settings"), folder.name(RUN_FILE))
    return d if isinstance(d, dict) else {}


def _get(d: Any, key: str) -> Any:
    return d.get(key) if isinstance(d, dict) else None


def run_label(run_dir: Path) -> str:
    """A short name of a run for table rows: pilot (model) and point-cloud source.

    Raises:
        RecordedDataError: For a refused ``run.json`` (see :func:`read_run_file`); one without the
            settings it names is labelled by the folder's name.
    """
    episode = _get(_get(read_run_file(run_dir), "config"), "episode")
    if not isinstance(episode, dict):
        return run_dir.name
    pilot_type = _get(episode.get("pilot"), "type")
    model = _get(episode.get("models"), "model") if pilot_type != "scripted" else None
    name = pilot_type if isinstance(pilot_type, str) else "?"
    pilot = f"{name} ({model})" if isinstance(model, str) and model else name
    source = _get(episode.get("harness"), "source")
    return f"WAA / {pilot}, {source if isinstance(source, str) else 'sim'}"


def summary_record(rows: list[EpisodeRow]) -> dict:
    """Aggregates: success per split and per task, the averages and the per-episode means."""
    splits = rates_by(rows)
    libero = [r for s, r in splits.items() if s.startswith("libero_pro/")]
    robo = [r for s, r in splits.items() if s.startswith("robosuite/")]
    return {
        "episodes": len(rows),
        "successes": sum(r.success for r in rows),
        "splits": {
            s: {"successes": r.successes, "episodes": r.episodes, "percent": r.percent} for s, r in splits.items()
        },
        "tasks": {t: {"successes": r.successes, "episodes": r.episodes} for t, r in rates_by(rows, "task").items()},
        "libero_pro_avg": mean_of_rates(libero),
        "robosuite_avg": mean_of_rates(robo),
        "per_episode": vars(cost_summary(rows)),
        "statuses": {s: sum(r.status == s for r in rows) for s in ("finished", "crashed", "timeout")},
        "skills": skill_setting(rows),
    }


def markdown_report(rows: list[EpisodeRow], label: str) -> str:
    runs = [(f"{label}, {skill_setting(rows)}", rows)]  # zero-shot / seed / evolved, as in table 1
    parts = [f"# {label}", "", f"{len(rows)} episodes, {sum(r.success for r in rows)} successes.", ""]
    if any(r.split.startswith("libero_pro/") for r in rows):
        parts += ["## LIBERO-Pro success (%)", "", libero_pro_table(runs), ""]
    if any(r.split.startswith("robosuite/") for r in rows):
        parts += ["## robosuite success (%)", "", robosuite_table(runs), ""]
    parts += ["## Per-episode cost (means)", "", cost_table(runs), ""]
    parts += ["## Per task", "", per_task_table(rows), "", "## Failures", "", failures_list(rows), ""]
    return "\n".join(parts)


def write_reports(run_dir: str | Path) -> list[Path]:
    """(Re)generate every report of a run folder; returns the paths written."""
    from waa.eval.trace_rows import rows_from_traces

    run_dir = Path(run_dir)
    if not os.path.lexists(run_dir / RESULTS_FILE) and run_dir.is_dir() and (traced := rows_from_traces(run_dir)):
        rows, label = traced, f"traces in {run_dir.name}"
    else:
        rows, label = read_rows(run_dir, require_rows=True), run_label(run_dir)
    written = [write_csv(rows, run_dir / CSV_FILE)]
    written.append(write_atomic(run_dir / TABLES_FILE, markdown_report(rows, label)))
    written.append(write_atomic(run_dir / SUMMARY_FILE, json.dumps(summary_record(rows), indent=2)))
    chart = None
    if rows:
        written.append(success_chart(rates_by(rows), run_dir / CHART_FILE, f"{label}: success per split"))
        chart = CHART_FILE
    written.append(write_atomic(run_dir / INDEX_FILE, render_index(rows, label, run_dir, chart)))
    return written
