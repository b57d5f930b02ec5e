"""Which turns of a successful episode become training examples (paper sec. 3.3).

Clean executions only: refused or failed calls, previews never acted on and identical queries
repeated with no robot motion in between are dropped. Recovery segments (an empty grasp up to
the next holding grasp; a blocked plan up to the next feasible plan or reached execution) are
kept only on request and marked for review; the failing turn that opens a segment is always
dropped.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from waa.traces.records import TurnRecord

#: Pseudo-calls the ``openai`` pilot records for a malformed reply.
_PSEUDO = ("no_function_call", "several_function_calls")


@dataclass
class Selected:
    """A kept turn.

    Attributes:
        turn: The record.
        recovery: ``None`` for a clean turn, else the segment kind (``empty_grasp``, ``blocked_plan``).
    """

    turn: TurnRecord
    recovery: str | None = None


def _data(t: TurnRecord) -> dict[str, Any]:
    return (t.feedback or {}).get("data") or {}


def _refused(t: TurnRecord) -> bool:
    call = t.call or {}
    return call.get("name") in _PSEUDO or bool(call.get("error")) or not (t.feedback or {}).get("ok")


def _empty_grasp(t: TurnRecord) -> bool:
    return (t.call or {}).get("name") == "close_gripper" and bool(_data(t).get("empty"))


def _holding_grasp(t: TurnRecord) -> bool:
    return (t.call or {}).get("name") == "close_gripper" and not _data(t).get("empty") and not _refused(t)


def _blocked(t: TurnRecord) -> bool:
    d = _data(t)
    return d.get("feasible") is False or (t.call or {}).get("name") == "execute_action" and d.get("reached") is False


def _unblocked(t: TurnRecord) -> bool:
    d = _data(t)
    return not _refused(t) and (d.get("feasible") is True or d.get("reached") is True)


def _values(x: Any) -> set[str]:
    if isinstance(x, dict):
        return set().union(*(_values(v) for v in x.values())) if x else set()
    if isinstance(x, list):
        return set().union(*(_values(v) for v in x)) if x else set()
    return {x} if isinstance(x, str) else set()


def _kind(t: TurnRecord) -> str:
    return (t.call or {}).get("class") or ""


def select_turns(turns: list[TurnRecord], recovery: bool = False) -> tuple[list[Selected], dict[str, int]]:
    """Kept turns of one successful episode, and how many were dropped for each reason."""
    dropped: dict[str, int] = {}
    marks: dict[int, str | None] = {}
    segment: str | None = None
    for t in turns:
        if segment == "empty_grasp" and _holding_grasp(t):
            marks[t.turn], segment = segment, None
            continue
        if segment == "blocked_plan" and _unblocked(t) and not _blocked(t):
            marks[t.turn], segment = segment, None
            continue
        if _empty_grasp(t):
            marks[t.turn], segment = "drop:empty_grasp", "empty_grasp"
        elif _blocked(t):
            marks[t.turn], segment = "drop:blocked_plan", segment or "blocked_plan"
        elif _refused(t):
            marks[t.turn] = "drop:refused"
        else:
            marks[t.turn] = segment
    seen_queries: set[str] = set()  # since the robot last moved: a query after motion sees a new scene
    for t in turns:
        if (t.feedback or {}).get("moved_robot"):
            seen_queries.clear()
        elif (marks[t.turn] is None or not marks[t.turn].startswith("drop:")) and _kind(t) == "query":
            key = json.dumps([t.call.get("name"), t.call.get("arguments")], sort_keys=True)
            if key in seen_queries:
                marks[t.turn] = "drop:repeated_query"
            seen_queries.add(key)
    referenced: set[str] = set()
    for t in reversed(turns):
        mark = marks[t.turn]
        if mark is not None and mark.startswith("drop:"):
            continue
        produced = _data(t).get("action_id")
        if _kind(t) == "proposal" and isinstance(produced, str) and produced not in referenced:
            marks[t.turn] = "drop:discarded_preview"
            continue
        referenced |= _values((t.call or {}).get("arguments"))
    kept = []
    for t in turns:
        mark = marks[t.turn]
        if mark is not None and mark.startswith("drop:"):
            dropped[mark[5:]] = dropped.get(mark[5:], 0) + 1
        elif mark is not None and not recovery:
            dropped["recovery"] = dropped.get("recovery", 0) + 1
        else:
            kept.append(Selected(t, mark))
    return kept, dropped
