"""Reading a refused rehearsal or motion: what the hand touched, and whether a small shift would clear it.

A rehearsal's or local motion's feedback carries a ``feasibility`` record
(:meth:`waa.motion.feasibility.Feasibility.to_dict`): where it failed (``stage``), how far a
straight line got (``collides_after_pct``), whether IK found the pose out of reach, and -- under
:data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY` -- the contacts its message lists, deepest
first, each with both sides' simulator names and its depth past the clearance (negative: closer
than the clearance without touching). The expert reads those, never the message's words.
"""

from __future__ import annotations

import re
from typing import Any

from waa.agents.scripted.sim_data import sim

_ROBOT = ("robot0", "gripper0")


def feasibility(fb: Any) -> dict[str, Any]:
    """The ``feasibility`` record of a rehearsal's or local motion's feedback (empty when it has none:
    a call refused before anything was planned)."""
    data = getattr(fb, "data", None) or {}
    return data.get("feasibility") or {}


def contacts(fb: Any) -> list[dict[str, Any]]:
    """The contacts a refused rehearsal or motion lists (``robot_part``, ``other``, ``depth_m``,
    ``self_collision``), deepest first."""
    return list(sim(feasibility(fb)).get("contacts") or [])


def _against(c: dict[str, Any]) -> str:
    """What the robot side of a contact meets; "" for the arm meeting the object it carries."""
    other = str(c.get("other", ""))
    return "" if other.startswith("held ") else other


def touched(listed: list[dict[str, Any]]) -> list[str]:
    """What the ``listed`` contacts say the robot touches, the table and the robot itself left out, in order."""
    names = [_against(c) for c in listed]
    return [n for n in names if n and not n.endswith("table") and not n.startswith(_ROBOT)]


#: The expert's own note of what refused poses touched (see ``articulated.touched_by_refusals``).
_NOTE = re.compile(r"in the refused poses ((?:the hand touches [A-Za-z0-9_]+(?:, )?)+)")


def touched_in_note(note: str) -> list[str]:
    """The scene names a strategy's failure note says refused poses touched (the expert's own words,
    ``...; in the refused poses the hand touches X, the hand touches Y``), in order."""
    return [n for m in _NOTE.findall(note) for n in re.findall(r"the hand touches ([A-Za-z0-9_]+)", m)]


def blockers(listed: list[dict[str, Any]], own: str) -> list[str]:
    """What the ``listed`` contacts say the hand touches, other than the object ``own`` itself, the
    table and the robot."""
    names = [_against(c) for c in listed]
    robot = (*_ROBOT, "floor")
    return [n for n in names if n and n != own and not n.endswith("table") and not n.startswith(robot)]


def _mm(depth_m: float) -> float:
    """A depth in millimetres as the message states it (one decimal)."""
    return float(f"{depth_m * 1000:.1f}")


def _shallow(listed: list[dict[str, Any]], accept, limit_mm: float) -> float | None:
    """The deepest contact (m, 0 inside the clearance) when every listed contact is with something
    ``accept`` takes and under ``limit_mm`` deep; ``None`` otherwise."""
    touches = [c for c in listed if _against(c)]
    if not touches:
        return None
    deepest = 0.0
    for c in touches:
        depth = float(c["depth_m"])
        deep = depth > 0
        if not accept(_against(c)) or (deep and _mm(depth) >= limit_mm):
            return None
        deepest = max(deepest, _mm(depth) / 1000 if deep else 0.0)
    return deepest


def grazes_table(listed: list[dict[str, Any]]) -> float | None:
    """How deep (m) a refused rehearsal found the fingers in the table, when that is all it found and
    no more than a graze: inside the clearance margin (0) or under 3 mm deep; ``None`` otherwise."""
    return _shallow(listed, lambda what: what.endswith("table"), 3.0)


def held_touches(listed: list[dict[str, Any]]) -> list[str]:
    """What the held object touches in the ``listed`` contacts of a refused motion, the table and the
    robot left out, in order, without repeats."""
    names = [_against(c) for c in listed if str(c.get("robot_part", "")).startswith("held ")]
    return [n for n in dict.fromkeys(names) if n and not n.endswith("table") and not n.startswith(_ROBOT)]


def free_part(fb: Any) -> float:
    """The share of a refused straight-line motion that was free (it collides after 62%), with a
    step's margin taken off: 0.52; 0 when the refusal gives none."""
    pct = feasibility(fb).get("collides_after_pct")
    return max(float(pct) - 10.0, 0.0) / 100.0 if pct is not None else 0.0


def prepose_refused(fb: Any) -> bool:
    """Whether a refused grasp rehearsal failed at its pre-pose (the point the straight approach
    starts from) rather than at the grasp: an approach from closer above may pass where the
    pre-pose meets something overhead."""
    return feasibility(fb).get("stage") == "prepose"


def out_of_reach(fb: Any) -> bool:
    """Whether a refused motion found its goal out of reach (within the arm's reach, yet no IK solution)."""
    return bool(feasibility(fb).get("out_of_reach"))


def rests(fb: Any) -> bool:
    """Whether a lowering drag's feedback says the held object rests on something (it came to rest,
    or already rested so that nothing moved)."""
    return bool((getattr(fb, "data", None) or {}).get("rests"))


def reason(fb: Any) -> str:
    """The refused rehearsal's reason code (``joint_limit``, ``unreachable`` ...; "" when none was planned)."""
    return str(feasibility(fb).get("reason") or "")
