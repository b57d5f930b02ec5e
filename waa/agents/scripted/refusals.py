"""Reading a refused rehearsal: what the hand touched, and whether a small shift would clear it.

The rehearsal's refusals name each contact as ``<robot part> touches <thing> (<how>)``, where
``<how>`` is ``N mm deep`` (past the clearance) or ``within N mm of the clearance`` (closer than
the clearance, not touching); see :meth:`waa.motion.collision.Contact.describe`.
"""

from __future__ import annotations

import re

_TOUCH = re.compile(r"\S+ touches (\S+) \(([^)]*)\)")
_DEEP = re.compile(r"([0-9.]+) mm deep")
_AFTER = re.compile(r"the straight-line motion collides after ([0-9.]+)%")
_PREPOSE = re.compile(r"the pre-pose [0-9.]+ cm before the target fails")


def blockers(message: str, own: str) -> list[str]:
    """What a refused rehearsal says the hand touches (``... touches wooden_cabinet_1 (...)``),
    other than the object ``own`` itself, the table and the robot."""
    names = re.findall(r"touches ([A-Za-z0-9_]+)", message)
    robot = ("robot0", "gripper0", "floor")
    return [n for n in names if n != own and not n.endswith("table") and not n.startswith(robot)]


def _shallow(message: str, accept, limit_mm: float) -> float | None:
    """The deepest contact (m, 0 inside the clearance) when every contact in ``message`` is
    with something ``accept`` takes and under ``limit_mm`` deep; ``None`` otherwise."""
    touches = _TOUCH.findall(message)
    if not touches:
        return None
    deepest = 0.0
    for what, how in touches:
        deep = _DEEP.fullmatch(how)
        if not accept(what) or not ("clearance" in how or (deep and float(deep[1]) < limit_mm)):
            return None
        deepest = max(deepest, float(deep[1]) / 1000 if deep else 0.0)
    return deepest


def grazes_table(message: str) -> float | None:
    """How deep (m) a refused rehearsal found the fingers in the table, when that is all it found and
    no more than a graze: inside the clearance margin (``... touches living_room_table (within 0.7 mm
    of the clearance)``: 0) or under 3 mm deep (``(0.3 mm deep)``); ``None`` otherwise."""
    return _shallow(message, lambda what: what.endswith("table"), 3.0)


def held_touches(message: str) -> list[str]:
    """What a refused motion says the held object touches (``held chocolate_pudding_1 touches
    akita_black_bowl_1 (0.4 mm deep)``), the table left out, in order, without repeats."""
    names = re.findall(r"held \S+ touches ([A-Za-z0-9_]+)", message)
    return [n for n in dict.fromkeys(names) if not n.endswith("table") and not n.startswith(("robot0", "gripper0"))]


def free_part(message: str) -> float:
    """The share of a refused straight-line motion that was free (``... collides after 62%``),
    with a step's margin taken off: 0.52; 0 when the message gives none."""
    m = _AFTER.search(message)
    return max(float(m[1]) - 10.0, 0.0) / 100.0 if m else 0.0


def prepose_refused(message: str) -> bool:
    """Whether a refused grasp rehearsal failed at its pre-pose (the point the straight approach
    starts from, ``the pre-pose 6 cm before the target fails: ...``) rather than at the grasp:
    an approach from closer above may pass where the pre-pose meets something overhead."""
    return _PREPOSE.search(message) is not None
