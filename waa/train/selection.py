"""Which turns of a successful episode become training examples (paper sec. 3.3).

Clean executions only: refused or failed calls, previews never acted on and identical queries
repeated with no robot motion in between are dropped. A recovery segment (an empty grasp up to the
next holding grasp; a blocked plan up to the next feasible plan or reached execution) is found and
described (:class:`Segment`) but enters only when the caller accepts it: the paper includes
*separately reviewed* recovery segments (:mod:`waa.train.review`). The failing turn that opens a
segment is always dropped.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from waa.traces.records import TurnRecord

#: Pseudo-calls the ``openai`` pilot records for a malformed reply.
_PSEUDO = ("no_function_call", "several_function_calls")


@dataclass
class Segment:
    """A recovery segment of one episode.

    Attributes:
        index: Its number within the episode (0-based, in turn order).
        kind: ``empty_grasp`` or ``blocked_plan``.
        opened_by: The failing turn that opened it (never an example).
        turns: Its turns that the other rules keep, in order: the candidate examples.
        resolved: Whether it reached its resolution (a holding grasp; a feasible plan or reached execution).
        failures: Further failing turns inside it (dropped: refused, blocked, another empty grasp).
        span: Every turn number from the opening one to its last turn (dropped ones included).
    """

    index: int
    kind: str
    opened_by: TurnRecord
    turns: list[TurnRecord] = field(default_factory=list)
    resolved: bool = False
    failures: int = 0
    span: list[int] = field(default_factory=list)


@dataclass
class Selected:
    """A kept turn.

    Attributes:
        turn: The record.
        recovery: ``None`` for a clean turn, else the segment kind (``empty_grasp``, ``blocked_plan``).
        segment: The index of its :class:`Segment`, for a recovery turn.
    """

    turn: TurnRecord
    recovery: str | None = None
    segment: int | None = None


@dataclass
class Selection:
    """The outcome of :func:`select_turns`.

    Attributes:
        kept: The examples: clean turns and the turns of accepted segments, in turn order.
        dropped: Turns left out, per reason (``recovery`` counts the turns of segments not accepted).
        segments: Every recovery segment found, accepted or not.
        reasons: Why each dropped turn was dropped (turn number -> reason), ``recovery`` included.
    """

    kept: list[Selected]
    dropped: dict[str, int]
    segments: list[Segment]
    reasons: dict[int, str] = field(default_factory=dict)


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


def _mark_segments(turns: list[TurnRecord]) -> tuple[dict[int, str | int | None], list[Segment]]:
    """First pass: each turn's mark (``None`` clean, ``"drop:REASON"``, or the index of its segment)."""
    marks: dict[int, str | int | None] = {}
    segments: list[Segment] = []
    open_: Segment | None = None
    for t in turns:
        if open_ is not None:
            open_.span.append(t.turn)
        if open_ is not None and open_.kind == "empty_grasp" and _holding_grasp(t):
            marks[t.turn], open_.resolved, open_ = open_.index, True, None
            continue
        if open_ is not None and open_.kind == "blocked_plan" and _unblocked(t) and not _blocked(t):
            marks[t.turn], open_.resolved, open_ = open_.index, True, None
            continue
        if _empty_grasp(t):
            marks[t.turn] = "drop:empty_grasp"
            if open_ is not None and open_.kind == "empty_grasp":
                open_.failures += 1  # another empty grasp: the same recovery goes on
            else:  # a blocked plan's segment ends unresolved; the empty grasp opens its own
                if open_ is not None:
                    open_.span.pop()
                open_ = Segment(len(segments), "empty_grasp", t, span=[t.turn])
                segments.append(open_)
        elif _blocked(t):
            marks[t.turn] = "drop:blocked_plan"
            if open_ is not None:
                open_.failures += 1
            else:
                open_ = Segment(len(segments), "blocked_plan", t, span=[t.turn])
                segments.append(open_)
        elif _refused(t):
            marks[t.turn] = "drop:refused"
            if open_ is not None:
                open_.failures += 1
        else:
            marks[t.turn] = open_.index if open_ is not None else None
    return marks, segments


def _dropped(mark: str | int | None) -> bool:
    return isinstance(mark, str)


def select_turns(turns: list[TurnRecord], accept: Callable[[Segment], bool] | None = None) -> Selection:
    """The examples of one successful episode (see the module docstring).

    Args:
        turns: The episode's turns, in order.
        accept: Decides which recovery segments enter (called once per segment, after every rule ran);
            ``None`` accepts none.
    """
    marks, segments = _mark_segments(turns)
    seen_queries: set[str] = set()  # since the robot last moved: a query after motion sees a new scene
    for t in turns:
        if (t.feedback or {}).get("moved_robot"):
            seen_queries.clear()
        elif not _dropped(marks[t.turn]) and _kind(t) == "query":
            key = json.dumps([t.call.get("name"), t.call.get("arguments")], sort_keys=True)
            if key in seen_queries:
                marks[t.turn] = "drop:repeated_query"
            seen_queries.add(key)
    referenced: set[str] = set()
    for t in reversed(turns):
        if _dropped(marks[t.turn]):
            continue
        produced = _data(t).get("action_id")
        if _kind(t) == "proposal" and isinstance(produced, str) and produced not in referenced:
            marks[t.turn] = "drop:discarded_preview"
            continue
        referenced |= _values((t.call or {}).get("arguments"))
    for t in turns:
        mark = marks[t.turn]
        if isinstance(mark, int):
            segments[mark].turns.append(t)
    accepted = {s.index for s in segments if accept is not None and s.turns and accept(s)}
    kept, dropped, reasons = [], {}, {}
    for t in turns:
        mark = marks[t.turn]
        if isinstance(mark, str):
            reasons[t.turn] = mark[5:]
        elif mark is None:
            kept.append(Selected(t))
        elif mark in accepted:
            kept.append(Selected(t, segments[mark].kind, mark))
        else:
            reasons[t.turn] = "recovery"
    for reason in reasons.values():
        dropped[reason] = dropped.get(reason, 0) + 1
    return Selection(kept, dropped, segments, reasons)
