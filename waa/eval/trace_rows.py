"""Result rows read from episode traces, for folders that no ``waa eval`` wrote (GUI, ``waa run``).

A person's episode from the Canvas-GUI, a branch or a single ``waa run`` has a trace but no
``results.jsonl``; :func:`rows_from_traces` reads each ``episode.json`` under a folder into the
same :class:`~waa.eval.results.EpisodeRow` an evaluation writes, so ``waa report`` builds the
same tables from them.

The folder may come from elsewhere, so it is read as recorded data through
:class:`~waa.traces.recorded.RecordedFolder`: linked folders are not descended into, an
``episode.json`` or ``turns.jsonl`` that leads out is not read, both are read bounded with finite
numbers only (a turn line over the size limit is skipped, more than :attr:`ReadLimits.turns`
turns refuse the trace), and a trace whose header does not have the fields of a row is left
out with a warning naming it.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

from waa.eval.plan import split_of
from waa.eval.results import EpisodeRow, usage_fields
from waa.models.transcript import numeric_counters
from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace
from waa.traces.recorded import RecordedFolder, finite
from waa.traces.records import EPISODE_FILE, TURNS_FILE


def row_from_record(episode: dict[str, Any], turns: list[dict[str, Any]], folder: str) -> EpisodeRow:
    """The row of one recorded episode: its ``episode.json`` content and its decoded turn records.

    Raises:
        ValueError: If a field does not have the type of a row's (see :meth:`EpisodeRow.from_dict`).
        KeyError: If ``episode.json`` names no task.
    """
    if not isinstance(episode, dict):
        raise ValueError("episode.json is not a JSON object")
    outcome = episode.get("outcome") or {}
    pilot = episode.get("pilot") or {}
    timings = episode.get("timings") or {}
    if not all(isinstance(x, dict) for x in (outcome, pilot, timings)):
        raise ValueError("outcome, pilot and timings must be JSON objects")
    usage = numeric_counters(_dict(episode.get("usage")))
    task = episode["task"]
    if not isinstance(task, str):
        raise ValueError(f"task must be text, not {type(task).__name__}")
    fields = {
        "task": task,
        "split": split_of(task),
        "init_index": episode.get("init_index") or 0,
        "episode": 0,
        "pilot": pilot.get("name") or "?",
        "success": bool(outcome.get("success")),
        "status": "finished" if episode.get("status") == "finished" else "crashed",
        "turns": len(turns),
        "physical_ops": sum(bool(_dict(t.get("feedback")).get("moved_robot")) for t in turns),
        "wall_s": timings.get("wall_s") or 0.0,
        "failure_reason": episode.get("failure_reason"),
        "terminated_by": outcome.get("terminated_by"),
        "folder": folder,
        "usage": usage,
        "usage_by_role": episode.get("usage_by_role") or {},
        **usage_fields(usage),
    }
    return EpisodeRow.from_dict(fields)  # type-checks every field


def _dict(x: Any) -> dict[str, Any]:
    return x if isinstance(x, dict) else {}


def row_from_trace(trace: EpisodeTrace, root: Path) -> EpisodeRow:
    """The row of an opened trace (``folder`` relative to ``root``)."""
    turns = [t.to_dict() for t in trace.turns]
    return row_from_record(trace.episode, turns, str(Path(trace.folder).relative_to(root)))


def read_trace_row(folder: RecordedFolder, rel: str) -> EpisodeRow:
    """The row of the episode folder ``folder`` (named ``rel`` in its run folder), read as recorded data.

    Raises:
        RecordedDataError: A refused ``episode.json`` / ``turns.jsonl`` (link out, too big, too many turns).
        ValueError, KeyError: A header without the fields of a row.
    """
    episode = finite(folder.read_json(EPISODE_FILE, "episode header"), folder.name(EPISODE_FILE))
    turns: list[dict[str, Any]] = []
    if os.path.lexists(folder.root / TURNS_FILE):
        for _, item in folder.read_jsonl(TURNS_FILE, max_lines=folder.limits.turns):
            if isinstance(item, dict):  # unreadable lines (a killed writer's last one) are skipped, as the reader does
                turns.append(item)
    return row_from_record(episode, turns, rel)


def rows_from_traces(root: str | Path) -> list[EpisodeRow]:
    """A row per readable episode folder under ``root``, oldest first (unreadable ones left out with a warning)."""
    base = RecordedFolder(root)
    found: list[tuple[float, EpisodeRow]] = []
    for rel in base.walk(EPISODE_FILE):
        sub = os.path.dirname(rel)
        try:
            folder = base.subfolder(sub) if sub else base
            row = read_trace_row(folder, sub or ".")
        except (RecordedDataError, ValueError, KeyError, TypeError) as e:
            warnings.warn(f"{base.name(rel)}: left out of the report: {e}", stacklevel=2)
            continue
        found.append(((base.root / rel).stat().st_mtime, row))
    return [row for _, row in sorted(found, key=lambda x: x[0])]
