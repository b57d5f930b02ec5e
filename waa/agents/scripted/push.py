"""Scripted push: slide an object over the table to a goal region with the closed fingertips.

Same contract as :mod:`~waa.agents.scripted.skills`. The object's box and centroid come
from ``detect_region``; free sides behind it from the rehearsal's verdicts.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from waa.agents.scripted.articulated import _allow_contact, _drag_along, _locate, _preview, frame_quat
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, move, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot


def push_to(
    p: ScriptedPilot, obj_query: str, target_query: str, height: float = 0.021, tol: float = 0.015, rounds: int = 5
) -> Skill:
    """Push ``obj_query`` horizontally until its centroid is within ``tol`` of ``target_query``'s
    centre: closed fingertips lowered behind it on the far side from the goal (the TCP
    ``height`` above its lowest visible point, so the fingertips meet a low rim and still
    clear the table), then drags towards the goal, re-aiming from a fresh detection after
    each round. A slant that found a free side is tried first in the next round."""
    region = yield from detect(p, obj_query)
    yield from _allow_contact(p, region, obj_query)
    target_id, goal = yield from _locate(p, target_query)
    yield ("close_gripper", {}, "fingers together to push")
    last, stuck = 0.0, 0
    for _ in range(rounds):
        c = np.asarray(region["centroid"], float)
        box = np.asarray(region["box"], float)
        d = goal[:2] - c[:2]
        dist = float(np.linalg.norm(d))
        if dist < tol:
            return True
        u0 = d / dist
        action = None
        # straight at the goal first; when something stands behind the object, a slanted leg
        # (re-aimed in the next round) from a free side
        slants = [0.0, 35.0, -35.0, 60.0, -60.0]
        if last in slants:
            slants.remove(last)
            slants.insert(0, last)
        for slant in slants:
            a = np.radians(slant)
            u = np.array([u0[0] * np.cos(a) - u0[1] * np.sin(a), u0[0] * np.sin(a) + u0[1] * np.cos(a), 0.0])
            # the object's extent along the push, from its box, plus a finger's half width and a gap
            reach = 0.5 * float(np.abs(box[1, :2] - box[0, :2]) @ np.abs(u[:2])) + 0.02
            behind = np.array([*(c[:2] - reach * u[:2]), box[0, 2] + height])
            q = frame_quat([0.0, 0.0, -1.0], [-u[1], u[0], 0.0])  # the hand's long side across the push
            action = yield from _preview(p, target_id, goal, behind + [0, 0, 0.06], q, "rehearse above behind it")
            if action is not None:
                break
        if action is None:
            raise SkillFailed(f"no feasible pose behind the {obj_query}")
        last, leg = slant, dist * max(np.cos(a), 0.3)
        yield ("execute_action", {"action_id": action}, f"above the far side of the {obj_query}")
        frac = 1.0
        for _ in range(4):
            if abs(tcp(p)[2] - behind[2]) < 0.006:
                break
            down = frac * (behind[2] - tcp(p)[2])
            ok = yield from move(p, [0, 0, down], "vertical", "lower the fingertips to push height")
            if not ok:
                frac *= 0.5  # the table is closer under the fingertips than estimated: stop a little higher
                if frac < 0.25:
                    break
        step = min(0.03 / max(abs(u[0]), abs(u[1])), 0.042)  # the 3 cm bound holds per axis
        yield from _drag_along(p, u, leg, f"push the {obj_query} towards the {target_query}", step)
        yield from lift(p, 0.05)
        region = yield from detect(p, obj_query)
        stuck = stuck + 1 if np.linalg.norm(np.asarray(region["centroid"], float)[:2] - goal[:2]) > dist - 0.01 else 0
        if stuck >= 2:
            raise SkillFailed(f"pushing made no progress on the {obj_query} (something blocks it)")
    c = np.asarray(region["centroid"], float)
    if np.linalg.norm(goal[:2] - c[:2]) >= 2 * tol:
        raise SkillFailed(f"the {obj_query} stopped {np.linalg.norm(goal[:2] - c[:2]):.3f} m from the goal")
    return True
