"""Trying one strategy after another: a step is given up only when every strategy was refused.

A strategy is a named skill factory. When one raises :class:`SkillFailed`, the robot is
brought back to a neutral state (fingers open, hand raised) and the next is tried; when the
last one fails too, the step fails with every strategy and its reason listed, which the
pilot's final ``finish_task(false)`` intent then carries into the trace.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from waa.agents.scripted.skills import Skill, SkillFailed, lift

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

Strategy = tuple[str, Callable[[], Skill]]


def recover(p: ScriptedPilot, why: str, moved: bool = True) -> Skill:
    """Open the fingers (dropping anything held) and raise the hand, ready for another try; a
    strategy that moved nothing left the robot as it found it, and open fingers stay as they are."""
    if p.fingers_closed:
        yield ("open_gripper", {}, f"{why}: open the fingers before the next strategy")
    if moved:
        yield from lift(p, 0.06)
    p.hand_quat = None


def _watched(skill: Skill, moved: list[bool]) -> Skill:
    """``skill`` itself, noting in ``moved[0]`` whether any of its calls moved the robot or gripper."""
    try:
        call = next(skill)
        while True:
            fb = yield call
            moved[0] = moved[0] or bool(getattr(fb, "moved_robot", False))
            call = skill.send(fb)
    except StopIteration as stop:
        return stop.value


def attempt(p: ScriptedPilot, what: str, strategies: list[Strategy]) -> Skill:
    """Run ``strategies`` in order until one succeeds; returns its result.

    Raises:
        SkillFailed: Every strategy failed; the message lists each one with its reason.
    """
    if not strategies:
        raise ValueError(f"no strategy given for {what}")
    refused: list[str] = []
    for k, (name, make) in enumerate(strategies):
        moved = [False]
        try:
            result = yield from _watched(make(), moved)
        except SkillFailed as e:
            refused.append(f"{k + 1}. {name}: {e}")
            p.refused.append(f"{what} — {name}: {e}")
            if k + 1 < len(strategies):
                yield from recover(p, f"'{name}' was refused", moved[0])
            continue
        return result
    raise SkillFailed(f"every strategy to {what} was refused: " + "; ".join(refused))
