"""Scripted push: slide an object over the table to a goal region with the closed fingertips.

Same contract as :mod:`~waa.agents.scripted.skills`. The object's box and centroid come
from ``detect_region``; free sides behind it from the rehearsal's verdicts.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING

import numpy as np

from waa.agents.scripted.articulated import allow_contact, drag_along, frame_quat, located_point, preview_at
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, move, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot


def push_to(
    p: ScriptedPilot,
    obj_query: str,
    target_query: str | None,
    height: float = 0.021,
    tol: float = 0.015,
    rounds: int = 5,
    shift: tuple[float, float] | None = None,
) -> Skill:
    """Push ``obj_query`` horizontally until its centroid is within ``tol`` of ``target_query``'s
    centre (or, with ``target_query`` ``None``, of where ``shift`` (x, y, m) moves it): closed
    fingertips lowered behind it on the far side from the goal (the TCP ``height`` above its
    lowest visible point, so the fingertips meet a low rim and still clear the table), then
    drags towards the goal, re-aiming from a fresh detection after each round. A side where the
    lowering stops above the object's top is given up for the next (the wrist leaning over the
    object, then slanted legs); the one that worked is tried first in the next round."""
    region = yield from detect(p, obj_query)
    yield from allow_contact(p, region, obj_query)
    if target_query is None:
        if shift is None:
            raise ValueError("push_to needs a target query or a shift")
        target_id, anchor = yield from located_point(p, obj_query)
        goal = anchor.copy()
        goal[:2] = np.asarray(region["centroid"], float)[:2] + np.asarray(shift, float)
        target_query = "spot closer to the robot"
    else:
        target_id, anchor = yield from located_point(p, target_query)
        goal = anchor
    yield ("close_gripper", {}, "fingers together to push")
    last, stuck = (0.0, 0.0), 0
    for _ in range(rounds):
        c = np.asarray(region["centroid"], float)
        box = np.asarray(region["box"], float)
        d = goal[:2] - c[:2]
        dist = float(np.linalg.norm(d))
        if dist < tol:
            return True
        u0 = d / dist
        # straight at the goal first; when something stands behind the object, the wrist leaning
        # over the object (away from it), then slanted legs (re-aimed in the next round) from a free side
        tries = [(0.0, 0.0), (0.0, 30.0), (35.0, 0.0), (-35.0, 0.0), (60.0, 0.0), (-60.0, 0.0)]
        tries.remove(last)
        tries.insert(0, last)
        for slant, lean in tries:
            a = np.radians(slant)
            u = np.array([u0[0] * np.cos(a) - u0[1] * np.sin(a), u0[0] * np.sin(a) + u0[1] * np.cos(a), 0.0])
            if (yield from _behind(p, target_id, anchor, box, c, u, height, lean, obj_query)):
                break
        else:
            raise SkillFailed(f"no feasible pose behind the {obj_query} at push height")
        last, leg = (slant, lean), dist * max(np.cos(a), 0.3)  # the side found: pushed along its u
        yield from drag_along(p, u, leg, f"push the {obj_query} towards the {target_query}")
        yield from lift(p, 0.05)
        region = yield from detect(p, obj_query)
        stuck = stuck + 1 if np.linalg.norm(np.asarray(region["centroid"], float)[:2] - goal[:2]) > dist - 0.01 else 0
        if stuck >= 2:
            raise SkillFailed(f"pushing made no progress on the {obj_query} (something blocks it)")
    c = np.asarray(region["centroid"], float)
    if np.linalg.norm(goal[:2] - c[:2]) >= 2 * tol:
        raise SkillFailed(f"the {obj_query} stopped {np.linalg.norm(goal[:2] - c[:2]):.3f} m from the goal")
    return True


def _behind(p: ScriptedPilot, target_id: str, anchor, box, c, u, height: float, lean: float, what: str) -> Skill:
    """Closed fingertips down behind the object on the far side from ``u``, the TCP ``height`` above
    its lowest point; the hand's long side across the push, its wrist leaning ``lean`` degrees
    towards the push (over the object, away from what stands behind it). False, with the hand
    left above, when the pose above is refused or the lowering stops above the object's top
    (a push from there would pass over it)."""
    # the object's extent along the push, from its box, plus a finger's half width and a gap
    reach = 0.5 * float(np.abs(box[1, :2] - box[0, :2]) @ np.abs(u[:2])) + 0.02
    behind = np.array([*(c[:2] - reach * u[:2]), box[0, 2] + height])
    t = np.radians(lean)
    q = frame_quat([-u[0] * np.sin(t), -u[1] * np.sin(t), -np.cos(t)], [-u[1], u[0], 0.0])
    action = yield from preview_at(p, target_id, anchor, behind + [0, 0, 0.06], q, "rehearse above behind it")
    if action is None:
        return False
    fb = yield ("execute_action", {"action_id": action}, f"above the far side of the {what}")
    if not fb.ok:
        return False
    frac = 1.0
    for _ in range(4):
        if abs(tcp(p)[2] - behind[2]) < 0.006:
            return True
        down = frac * (behind[2] - tcp(p)[2])
        ok = yield from move(p, [0, 0, down], "vertical", "lower the fingertips to push height")
        if not ok:
            if tcp(p)[2] > box[1, 2] - 0.005:
                return False  # stopped above the object: the hand meets something else behind it
            frac *= 0.5  # the table is closer under the fingertips than estimated: stop a little higher
            if frac < 0.25:
                break
    return True


def pull_closer(p: ScriptedPilot, obj_query: str, distance: float = 0.12) -> Skill:
    """Bring an object lying far out ``distance`` towards the robot before grasping it.

    First by pushing it from its far side; when no pose behind it is feasible (it lies at the
    edge of the reach), by dragging it from inside with the closed fingertips, the hand leaning
    forward (a bowl's near wall then moves with the fingers)."""
    region = yield from detect(p, obj_query)
    c = np.asarray(region["centroid"], float)
    toward = -c[:2] / max(float(np.linalg.norm(c[:2])), 1e-6)  # the robot base is the frame's origin
    try:
        return (yield from push_to(p, obj_query, None, shift=(*(toward * distance),), tol=0.03, rounds=3))
    except SkillFailed as e:
        behind = str(e)
    yield from lift(p, 0.05)
    region = yield from detect(p, obj_query)
    yield from allow_contact(p, region, obj_query)
    point_id, anchor = yield from located_point(p, obj_query)
    c = np.asarray(region["centroid"], float)
    floor = float(region["box"][0][2])
    away = -toward
    yield ("close_gripper", {}, "fingers together to drag it from inside")
    action, inside = None, None
    for lean in (45.0, 30.0, 60.0):
        a = np.radians(lean)
        q = frame_quat([away[0] * np.sin(a), away[1] * np.sin(a), -np.cos(a)], [-away[1], away[0], 0.0])
        inside = np.array([*(c[:2] + 0.01 * away), floor + 0.028])
        action = yield from preview_at(p, point_id, anchor, inside + [0, 0, 0.07], q, "rehearse above its inside")
        if action is not None:
            break
    if action is None:
        raise SkillFailed(f"cannot bring the {obj_query} closer: {behind}; no pose above its inside is feasible either")
    fb = yield ("execute_action", {"action_id": action}, f"above the inside of the {obj_query}")
    if not fb.ok:
        raise SkillFailed(f"could not reach above the {obj_query}: {fb.message}")
    for _ in range(4):
        if tcp(p)[2] - inside[2] < 0.006:
            break
        ok = yield from move(p, [0, 0, inside[2] - tcp(p)[2]], "vertical", f"fingertips down into the {obj_query}")
        if not ok:
            break
    yield from drag_along(p, np.array([*toward, 0.0]), distance, f"drag the {obj_query} towards the robot")
    yield from lift(p, 0.06)
    yield ("open_gripper", {}, "reopen")
    moved = yield from detect(p, obj_query)
    made = float((np.asarray(moved["centroid"], float)[:2] - c[:2]) @ toward)
    if made < 0.03:
        raise SkillFailed(f"cannot bring the {obj_query} closer: {behind}; dragged from inside it moved {made:.3f} m")
    return made


def slide_clear(p: ScriptedPilot, obj_query: str, distance: float = 0.08) -> Skill:
    """Push an object ``distance`` away from the fixture its refused grasps touched (the hand's
    body meets a cabinet beside it), straight out from the fixture's nearest side."""
    if not p.grasp_blockers:
        raise SkillFailed("not tried: no grasp rehearsal was refused for touching something else")
    blocker = Counter(p.grasp_blockers).most_common(1)[0][0]
    obj = yield from detect(p, obj_query)
    fixture = yield from detect(p, blocker)
    c = np.asarray(obj["centroid"], float)[:2]
    box = np.asarray(fixture["box"], float)[:, :2]
    away = c - np.clip(c, box[0], box[1])  # from the fixture's nearest point in plan
    if np.linalg.norm(away) < 1e-3:  # under or inside its box: away from its centre
        away = c - np.asarray(fixture["centroid"], float)[:2]
    away /= max(float(np.linalg.norm(away)), 1e-6)
    try:
        return (yield from push_to(p, obj_query, None, shift=(*(away * distance),), tol=0.02, rounds=3))
    except SkillFailed as e:
        raise SkillFailed(f"cannot slide the {obj_query} clear of {blocker}: {e}") from None
