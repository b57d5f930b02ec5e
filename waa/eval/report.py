"""Reports of a run folder, regenerated from ``results.jsonl`` alone (``waa report RUN_DIR``).

A folder without ``results.jsonl`` (the GUI's episodes, branches, ``waa run`` outputs) is
reported from the traces under it (:mod:`waa.eval.trace_rows`).

Writes ``results.csv``, ``tables.md`` (LIBERO-Pro, robosuite and cost tables, per-task
success, failures), ``summary.json`` (the aggregates, machine-readable), ``index.html``
and ``success_by_split.png``.
"""

from __future__ import annotations

import json
from pathlib import Path

from waa.eval.chart import success_chart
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

TABLES_FILE = "tables.md"
SUMMARY_FILE = "summary.json"
INDEX_FILE = "index.html"
CHART_FILE = "success_by_split.png"


def run_label(run_dir: Path) -> str:
    """A short name of a run for table rows: pilot (model) and point-cloud source."""
    try:
        cfg = json.loads((run_dir / "run.json").read_text())["config"]
    except (OSError, ValueError, KeyError):
        return run_dir.name
    episode = cfg.get("episode", {})
    model = (episode.get("models") or {}).get("model") if episode.get("pilot", {}).get("type") != "scripted" else None
    name = (episode.get("pilot") or {}).get("type", "?")
    pilot = f"{name} ({model})" if model else name
    return f"WAA / {pilot}, {(episode.get('harness') or {}).get('source', 'sim')}"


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
    if not (run_dir / RESULTS_FILE).exists() and run_dir.is_dir() and (traced := rows_from_traces(run_dir)):
        rows, label = traced, f"traces in {run_dir.name}"
    else:
        rows, label = read_rows(run_dir), run_label(run_dir)
    written = [write_csv(rows, run_dir / CSV_FILE)]
    (run_dir / TABLES_FILE).write_text(markdown_report(rows, label), encoding="utf-8")
    (run_dir / SUMMARY_FILE).write_text(json.dumps(summary_record(rows), indent=2), encoding="utf-8")
    written += [run_dir / TABLES_FILE, run_dir / SUMMARY_FILE]
    chart = None
    if rows:
        written.append(success_chart(rates_by(rows), run_dir / CHART_FILE, f"{label}: success per split"))
        chart = CHART_FILE
    (run_dir / INDEX_FILE).write_text(render_index(rows, label, run_dir, chart), encoding="utf-8")
    written.append(run_dir / INDEX_FILE)
    return written
