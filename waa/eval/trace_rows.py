"""Result rows read from episode traces, for folders that no ``waa eval`` wrote (GUI, ``waa run``).

A person's episode from the Canvas-GUI, a branch or a single ``waa run`` has a trace but no
``results.jsonl``; :func:`rows_from_traces` reads each ``episode.json`` under a folder into the
same :class:`~waa.eval.results.EpisodeRow` an evaluation writes, so ``waa report`` builds the
same tables from them.
"""

from __future__ import annotations

from pathlib import Path

from waa.eval.plan import split_of
from waa.eval.results import EpisodeRow, usage_fields
from waa.models.transcript import numeric_counters
from waa.traces.reader import EpisodeTrace
from waa.traces.records import EPISODE_FILE


def row_from_trace(trace: EpisodeTrace, root: Path) -> EpisodeRow:
    """The row of one recorded episode (``folder`` relative to ``root``)."""
    ep = trace.episode
    outcome = ep.get("outcome") or {}
    usage = numeric_counters(ep.get("usage") or {})
    return EpisodeRow(
        task=ep["task"],
        split=split_of(ep["task"]),
        init_index=int(ep.get("init_index") or 0),
        episode=0,
        pilot=(ep.get("pilot") or {}).get("name") or "?",
        success=bool(outcome.get("success")),
        status="finished" if ep.get("status") == "finished" else "crashed",
        turns=len(trace),
        physical_ops=sum(bool((t.feedback or {}).get("moved_robot")) for t in trace.turns),
        wall_s=float((ep.get("timings") or {}).get("wall_s") or 0.0),
        failure_reason=ep.get("failure_reason"),
        terminated_by=outcome.get("terminated_by"),
        folder=str(trace.folder.relative_to(root)),
        usage=usage,
        usage_by_role=ep.get("usage_by_role") or {},
        **usage_fields(usage),
    )


def rows_from_traces(root: str | Path) -> list[EpisodeRow]:
    """A row per readable episode folder under ``root``, oldest first (unreadable ones are left out)."""
    base = Path(root)
    rows = []
    for f in sorted(base.rglob(EPISODE_FILE), key=lambda p: p.stat().st_mtime):
        try:
            rows.append(row_from_trace(EpisodeTrace.open(f.parent), base))
        except Exception:  # not an episode, or written by an older format: not part of the table
            continue
    return rows
