"""Scripted skill for pushing a drawer shut (the pulls are :mod:`~waa.agents.scripted.articulated`).

Same contract as :mod:`~waa.agents.scripted.skills`. How far the drawer stands open is read off the
other drawers' handles; the hand pushes from the first feasible of a list of poses (facing the
handle, flat, pointing down in front of or above the bar), a push the forearm stops is taken up
again with the hand leaning into it, and the handles verify the result.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.agents.scripted import sim_data
from waa.agents.scripted.articulated import (
    _LOW_HANDLE,
    _PANEL_BEHIND_FRONT,
    UP,
    allow_contact,
    drag_along,
    frame_quat,
    handle_grasp_quat,
    located_point,
    preview_at,
    pull_direction,
    touched_by_refusals,
)
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, move

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot


def open_by(body: dict, part: str, handle: dict, pull: NDArray, unknown: float = 0.2) -> float:
    """How far the ``part`` drawer stands open (m): its handle beyond the most pushed-in handle of
    the cabinet's other drawers (the cabinet's own box includes the open drawer, so its front
    says nothing). ``unknown`` when no other handle is visible: the push then runs until the
    closed drawer stops it."""
    others = [
        float(np.dot(np.asarray(i["centroid"], float)[:2], pull[:2]))
        for i in sim_data.instances(body)
        if i.get("centroid") is not None
        and i["label"].endswith("drawer_handle")
        and not i["label"].endswith(f"{part}_drawer_handle")
    ]
    if not others:
        return unknown
    return float(np.dot(np.asarray(handle["centroid"], float)[:2], pull[:2])) - min(others)


def _allow_drawer_contact(p: ScriptedPilot, part: str, handle: dict) -> Skill:
    """Declare the handle as the contact target, or (a low handle has no grasp candidate, and a
    refused proposal declares nothing) the drawer itself, a part of the same cabinet."""
    if (yield from allow_contact(p, handle, f"{part} drawer handle")):
        return True
    drawer = yield from detect(p, f"{part} drawer")
    return (yield from allow_contact(p, drawer, f"{part} drawer"))


def close_drawer(p: ScriptedPilot, part: str, standoff: float = 0.05, rounds: int = 2) -> Skill:
    """Push the ``part`` drawer shut with the closed fingers against its handle.

    A push that stops short (the forearm meets the cabinet over a low drawer) is taken up again from
    where the handle now is, with the hand leaning into the push (its wrist further out in front).
    Raises :class:`SkillFailed` when the drawer still stands open after ``rounds`` pushes."""
    pushed, out, refusals = 0.0, 0.0, []
    for k in range(rounds):
        handle = yield from detect(p, f"{part} drawer handle")
        body = yield from detect(p, "cabinet")
        pull = pull_direction(handle["box"], handle["centroid"], body["centroid"])
        out = open_by(body, part, handle, pull)
        if k > 0 and out < 0.01:
            return pushed
        if k == 0:  # (the declaration holds until the fingers open)
            yield from _allow_drawer_contact(p, part, handle)
        point_id, anchor = yield from located_point(p, f"{part} drawer handle")
        if k == 0:
            yield ("close_gripper", {}, "fingers together to push")
        low = float(handle["centroid"][2]) - float(np.asarray(body["box"])[0][2]) < _LOW_HANDLE
        poses = iter(_push_poses(pull, standoff, lean=k > 0, low=low))
        made, goal, tries = 0.0, 0.0, 0
        while tries < 2:  # a pose whose push is refused at once: the next feasible pose, once
            action, gap, raised = None, standoff, 0.0
            for quat, offset, why in poses:
                action = yield from preview_at(p, point_id, anchor, anchor + offset, quat, why, refusals)
                if action is not None:
                    gap, raised = float(offset @ pull), float(offset[2])
                    break
            if action is None:
                break
            tries += 1
            yield ("execute_action", {"action_id": action}, f"face the {part} drawer handle")
            # above the bar the fingertips meet the drawer's front, behind the bar: push that much further
            goal = gap + max(out, 0.0) + 0.02 + (_PANEL_BEHIND_FRONT if raised > 0.015 else 0.0)
            made = yield from drag_along(p, -pull, goal, f"push the {part} drawer shut")
            pushed += max(made - gap, 0.0)
            if "pointing down" not in why and "leaning" not in why:  # a hand facing the cabinet backs off first
                yield from move(p, pull * 0.04, "horizontal", "back off")
            yield from lift(p, 0.06)
            if made >= gap + 0.01:
                break
        if tries == 0 and k == 0:
            raise SkillFailed(f"no feasible pose facing the {part} drawer handle{touched_by_refusals(refusals)}")
        if made >= goal - 0.01 and tries:
            return pushed
        if pushed < 0.01:
            raise SkillFailed(f"every push of the {part} drawer was refused at once{touched_by_refusals(refusals)}")
        if tries == 0:
            break
    handle = yield from detect(p, f"{part} drawer handle")
    body = yield from detect(p, "cabinet")
    pull = pull_direction(handle["box"], handle["centroid"], body["centroid"])
    left = open_by(body, part, handle, pull, unknown=0.0)
    if left > 0.015:
        raise SkillFailed(f"the {part} drawer still stands {left:.3f} m open{touched_by_refusals(refusals)}")
    return pushed


def _push_poses(pull: NDArray, standoff: float, lean: bool, low: bool) -> list[tuple[list[float], NDArray, str]]:
    """Hand poses (quaternion, offset from the handle, why) to push a drawer in from, in order."""
    along = np.array([-pull[1], pull[0], 0.0])
    down = frame_quat([0.0, 0.0, -1.0], along)
    if lean:  # pointing down and leaning into the push: the wrist and forearm stay further out in front
        out = []
        for deg in (30.0, 45.0):
            a = np.radians(deg)
            q = frame_quat(-np.cos(a) * UP - np.sin(a) * pull, along)
            out += [(q, gap * pull, f"rehearse the hand leaning {deg:.0f} deg into the push") for gap in (0.03, 0.05)]
        return out + [(down, 0.03 * pull, "rehearse the hand pointing down")]
    # facing the handle (not for a low one: the hand's width across the fingers would reach into the
    # table); the hand facing it flat (fingers side by side along the bar) above the bar; or pointing
    # down with the fingertips in front of the bar (closer, and off to either side along the bar when
    # something stands in front of the drawer), or above the bar against the drawer's front (over an
    # object standing in front of it)
    flat = [
        (frame_quat(-pull, along), standoff * pull + dz * UP, "rehearse facing the handle, hand flat")
        for dz in (0.012, 0.024)
    ]
    down_poses = [
        (down, gap * pull + side * along, "rehearse facing the handle, hand pointing down")
        for gap in (standoff, 0.03)
        for side in (0.0, 0.03, -0.03)
    ]
    above = [
        (down, 0.03 * pull + side * along + 0.025 * UP, "rehearse the fingertips above the handle, hand pointing down")
        for side in (0.0, 0.03, -0.03)
    ]
    if low:  # above the bar first: clear of what stands on the table in front, and the longest push
        return above + down_poses + flat
    facing = [(handle_grasp_quat(pull, flip=f), standoff * pull, "rehearse facing the handle") for f in (False, True)]
    return facing + flat + down_poses + above
