"""``index.html``: every episode of a run with its outcome and a link to its ``report.html``."""

from __future__ import annotations

import html
from pathlib import Path, PurePosixPath

from waa.eval.results import EpisodeRow
from waa.eval.tables import rates_by
from waa.traces.recorded import RecordedFolder

_STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em;color:#222}
table{border-collapse:collapse;margin-bottom:1.5em}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px}
th{background:#f0f0f0}tr.ok td.v{background:#d8f0d8}tr.fail td.v{background:#f6d8d8}
tr.crashed td.v,tr.timeout td.v{background:#f3e0b5}td.r{max-width:48em}
"""


def _cell(v: object) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.1f}"
    return html.escape(str(v))


def render_index(rows: list[EpisodeRow], title: str, run_dir: Path, chart: str | None = None) -> str:
    """The index page (links are relative to ``run_dir``, so the folder can be moved).

    A row's ``folder`` is recorded data: it is linked only when its ``report.html`` lies inside
    ``run_dir`` (a relative path without ``..`` and no link out), so the page never points elsewhere.
    """
    folder = RecordedFolder(run_dir)
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
        f"<style>{_STYLE}</style></head><body><h1>{html.escape(title)}</h1>",
    ]
    rates = rates_by(rows)
    parts.append("<table><tr><th>split</th><th>success</th><th>episodes</th></tr>")
    for split, r in rates.items():
        parts.append(
            f"<tr><td>{html.escape(split)}</td><td>{r.percent:.1f}%</td><td>{r.successes}/{r.episodes}</td></tr>"
        )
    parts.append("</table>")
    if chart:
        parts.append(f"<p><img src='{html.escape(chart)}' alt='success per split'></p>")
    parts.append(
        "<table><tr><th>task</th><th>init</th><th>result</th><th>turns</th><th>ops</th><th>time (s)</th>"
        "<th>calls</th><th>cost ($)</th><th>reason</th><th>report</th></tr>"
    )
    for r in rows:
        cls = "ok" if r.success else ("fail" if r.status == "finished" else r.status)
        verdict = "success" if r.success else ("failure" if r.status == "finished" else r.status)
        report = (PurePosixPath(r.folder) / "report.html").as_posix()
        link = f"<a href='{html.escape(report)}'>report</a>" if folder.exists(report) else "(no report)"
        parts.append(
            f"<tr class='{cls}'><td>{html.escape(r.task)}</td><td>{r.init_index}</td><td class='v'>{verdict}</td>"
            f"<td>{r.turns}</td><td>{r.physical_ops}</td><td>{_cell(r.wall_s)}</td><td>{_cell(r.model_calls)}</td>"
            f"<td>{_cell(r.cost_usd)}</td><td class='r'>{_cell(r.failure_reason)}</td><td>{link}</td></tr>"
        )
    parts.append("</table></body></html>")
    return "\n".join(parts)
