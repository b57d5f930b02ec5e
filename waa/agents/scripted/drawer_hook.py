"""Opening a drawer by hooking the closed fingertips behind its handle bar, and checking it is open.

Same contract as :mod:`~waa.agents.scripted.skills`. A bar a few centimetres above the table (a
cabinet's bottom drawer) has no grasp: the hand is as wide across its fingers as a drawer is tall,
so fingers closing vertically put it into the table, and a hand pointing down over the bar meets
the drawer above. What fits is the hand pointing down and leaning into the cabinet, its fingers
together and side by side along the bar, the fingertips just above the gap between the bar and
the drawer's front. Dragged down there, the tips slip into the gap; each pull drag then also
presses down a little, so the tips stay behind the bar instead of riding up over it.

Whether a drawer is open is observed, never assumed from the hand's travel (a grip slips): the
handle's detection against the cabinet's other handles (:func:`~waa.agents.scripted.drawer_close.open_by`),
or against its own first detection when no other handle shows. A pull that left the drawer short
is taken up again from where the handle now is.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.agents.scripted import sim_data
from waa.agents.scripted.articulated import (
    UP,
    frame_quat,
    located_point,
    preview_at,
    pull_direction,
    touched_by_refusals,
)
from waa.agents.scripted.drags import best_drag
from waa.agents.scripted.drawer_close import open_by
from waa.agents.scripted.drawer_path import loose_in_way, set_aside
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

#: How far out a drawer counts as open (m): LIBERO's cabinets slide 16 cm and count as open past 14;
#: the handles' detections put a drawer 1-2 mm short of its joint.
OPEN_TRAVEL = 0.143
_STOP = 0.155  # a pull further out than it stands aims no further than this (LIBERO's cabinets stop at 16 cm)
_TILTS = (50.0, 60.0, 40.0)  # the hand's lean from pointing straight down, towards the cabinet (deg)
_GAP = 0.25  # the fingertips this fraction of the handle's depth in front of the drawer face (the gap)
_RISE = 0.006  # fingertips above the bar's top when the hook pose is rehearsed (it must touch nothing)
_BACK = (0.03, 0.045)  # the rehearsed pose back along the approach from the hook pose (m)
_STEP = 0.028  # along the pull per drag (the harness bounds a drag to 3 cm)
_PRESS = 0.008  # and down, so the fingertips stay hooked behind the bar
_REACH_OUT = 0.12  # the leaning hand reaches this far out beyond the fingertips along the pull (m)


def hook_quat(pull: ArrayLike, tilt_deg: float) -> list[float]:
    """The tool pointing down and leaning ``tilt_deg`` into the cabinet (against ``pull``), the
    fingers closing along the handle bar (across the pull)."""
    pull = np.asarray(pull, float)
    t = np.radians(tilt_deg)
    approach = -np.cos(t) * UP - np.sin(t) * pull
    return frame_quat(approach, [-pull[1], pull[0], 0.0])


def hook_point(handle_box: ArrayLike, pull: ArrayLike, gap: float = _GAP, rise: float = _RISE) -> NDArray:
    """Where the fingertips hook: across the bar at the handle box's middle, along the pull in the gap
    between bar and drawer face (``gap`` of the box's depth in front of its back), ``rise`` above its top."""
    box = np.asarray(handle_box, float)
    pull = np.asarray(pull, float)
    corners = np.array([[x, y] for x in box[:, 0] for y in box[:, 1]])
    along = corners @ pull[:2]
    back, depth = float(along.min()), float(along.max() - along.min())
    mid = 0.5 * (box[0] + box[1])
    point = mid + (back + gap * depth - float(mid[:2] @ pull[:2])) * pull
    point[2] = float(box[1, 2]) + rise
    return point


def _seen_open(body: dict, part: str, handle: dict, pull: NDArray) -> float | None:
    out = open_by(body, part, handle, pull, unknown=np.nan)
    return None if np.isnan(out) else out


def observe_open(p: ScriptedPilot, part: str) -> Skill:
    """``(how far the drawer stands open or None, handle detection, pull)`` from fresh detections
    (``None``: no other handle of the cabinet is in view to measure against)."""
    handle = yield from detect(p, f"{part} drawer handle")
    body = yield from detect(p, "cabinet")
    pull = pull_direction(handle["box"], handle["centroid"], body["centroid"])
    return _seen_open(body, part, handle, pull), handle, pull


def _travel(handle: dict, first: dict, pull: NDArray) -> float:
    return float((np.asarray(handle["centroid"], float) - np.asarray(first["centroid"], float))[:2] @ pull[:2])


def _drag_fb(p: ScriptedPilot, delta, why: str, axis: str = "diagonal") -> Skill:
    """One drag of ``delta`` (what the best view can express of it): ``(the TCP's displacement,
    feedback)``, the feedback ``None`` when no view shows the motion."""
    found = best_drag(p.view.canvas, p.view.profile, tcp(p), delta, axis, max_len=0.029)
    if found is None:
        return np.zeros(3), None
    before = tcp(p)
    fb = yield ("move_tcp_delta", found[0], why)
    return (tcp(p) - before if fb.moved_robot else np.zeros(3)), fb


def _drag(p: ScriptedPilot, delta, why: str, axis: str = "diagonal") -> Skill:
    """:func:`_drag_fb`'s displacement only."""
    moved, _ = yield from _drag_fb(p, delta, why, axis)
    return moved


def _pull_hooked(p: ScriptedPilot, pull: NDArray, distance: float, part: str) -> Skill:
    """Pull ``distance`` along ``pull`` pressing down; stops after two drags that made under a
    quarter of their pull (the drawer at its stop, the tips off the bar, or a drag refused).
    Returns the feedback of the refused drags (it names what stood in the way)."""
    start, stalls, refused = tcp(p), 0, []
    why = f"pull the {part} drawer out, fingertips hooked"
    for _ in range(int(np.ceil(distance / (0.7 * _STEP))) + 2):
        rest = distance - float((tcp(p) - start) @ pull)
        if rest < 0.004:
            break
        along = min(_STEP, rest)
        moved, fb = yield from _drag_fb(p, along * pull - _PRESS * UP, why)
        if fb is not None and not fb.moved_robot:
            refused.append(fb)
        if float(moved @ pull) < 0.25 * along:
            stalls += 1
            if stalls >= 2:
                break
    return refused


def _hook_pose(p: ScriptedPilot, part: str, point_id: str, anchor, tip: NDArray, pull: NDArray, refusals) -> Skill:
    """The first feasible pose back along the approach from the hook, over the leans tried:
    ``(action id, approach)``, or ``(None, None)``."""
    for tilt in _TILTS:
        approach = -np.cos(np.radians(tilt)) * UP - np.sin(np.radians(tilt)) * pull
        quat = hook_quat(pull, tilt)
        for back in _BACK:
            why = f"rehearse the fingertips over the {part} handle's gap, hand leaning {tilt:.0f} deg"
            action = yield from preview_at(p, point_id, anchor, tip - back * approach, quat, why, refusals)
            if action is not None:
                return action, approach
    return None, None


def _hook_and_pull(p: ScriptedPilot, part: str, action: str, approach: NDArray, tip, pull, distance) -> Skill:
    """Run the rehearsed pose, slip the fingertips into the gap, pull, and take them out again.
    Returns the feedback of the pull's refused drags."""
    fb = yield ("execute_action", {"action_id": action}, f"fingertips over the {part} handle's gap")
    if not fb.ok:
        raise SkillFailed(f"could not reach over the {part} drawer handle: {fb.message}")
    for _ in range(3):  # down along the approach until the tips meet the bar's back or the gap
        rest = tip - tcp(p)
        if np.linalg.norm(rest) < 0.004:
            break
        moved = yield from _drag(p, rest, f"fingertips into the gap behind the {part} handle")
        if np.linalg.norm(moved) < 0.003:
            break
    yield from _drag(p, -0.01 * UP, "press the fingertips down behind the bar", axis="vertical")
    refused = yield from _pull_hooked(p, pull, distance, part)
    yield from _drag(p, -0.03 * approach, "fingertips out of the gap")
    yield from lift(p, 0.05)
    return refused


def hook_open(
    p: ScriptedPilot,
    part: str,
    need: float = OPEN_TRAVEL,
    rounds: int = 3,
    already: float = 0.0,
    observed: tuple | None = None,
) -> Skill:
    """Open the ``part`` drawer at least ``need`` (m, observed) with the fingertips hooked behind its
    handle bar, hooking again from the handle's new place after a slip, up to ``rounds`` pulls.
    ``already``: how far it stands open when no other handle of the cabinet shows to measure that;
    ``observed``: :func:`observe_open`'s answer just now (saves observing again).

    Before the first pull the hand is rehearsed where the pull will end: a loose object it would
    touch there (a bowl in front of the drawer) is carried out of the way first, as is one a pull
    drag was refused for. Returns how far the drawer stands open. Raises :class:`SkillFailed` when
    no hook pose is feasible or the drawer is still short after the last pull (or one gained nothing)."""
    seen, handle, pull = observed or (yield from observe_open(p, part))
    first, refusals, declared, checked = handle, [], False, False
    owner = sim_data.label(handle).split("/", 1)[0]
    out = already if seen is None else seen
    for _ in range(rounds):
        if out >= need:
            return out
        point_id, anchor = yield from located_point(p, f"{part} drawer handle")
        tip = hook_point(handle["box"], pull)
        distance = need - out + 0.02
        end_along = float(tip[:2] @ pull[:2]) + distance + _REACH_OUT
        if not checked:  # the hand halfway and at the end of the pull
            checked, said, quat = True, [], hook_quat(pull, _TILTS[0])
            for k in (0.5, 1.0):
                why = f"rehearse the hand {'where the pull ends' if k == 1 else 'halfway through the pull'}"
                yield from preview_at(p, point_id, anchor, tip + k * distance * pull, quat, why, said)
            if (yield from set_aside(p, loose_in_way(said, owner), pull, end_along, tip)):
                declared = False  # (opening the fingers cleared the declaration)
        if not declared:  # (asking for its grasps declares it, and its cabinet, as what the hand may touch)
            yield ("propose_grasps", {"region_id": handle["region_id"]}, f"declare the {part} handle as the contact")
            yield ("close_gripper", {}, "fingers together to hook the handle")
            declared = True
        action, approach = yield from _hook_pose(p, part, point_id, anchor, tip, pull, refusals)
        if action is None:
            raise SkillFailed(f"no feasible pose to hook the {part} drawer handle{touched_by_refusals(refusals)}")
        refused = yield from _hook_and_pull(p, part, action, approach, tip, pull, distance)
        before = out
        seen, handle, pull = yield from observe_open(p, part)
        out = already + _travel(handle, first, pull) if seen is None else seen
        if out < need and (yield from set_aside(p, loose_in_way(refused, owner), pull, end_along, tip)):
            declared = False
        elif out < before + 0.005:
            break
    if out >= need:
        return out
    raise SkillFailed(
        f"the {part} drawer stands only {out:.3f} m open after hooking its handle{touched_by_refusals(refusals)}"
    )


def verified(p: ScriptedPilot, part: str, pulled: float, need: float | None = None) -> Skill:
    """How far the ``part`` drawer is seen open after a pull the hand made ``pulled`` (m) of: a grip
    slips, so a drawer seen short of ``need`` (default :data:`OPEN_TRAVEL`) is pulled further with
    the fingertips hooked behind its bar. With nothing to measure it against, the hand's travel."""
    need = OPEN_TRAVEL if need is None else need
    if pulled < 0.03:
        raise SkillFailed(f"the {part} drawer came out only {pulled:.3f} m")
    seen, handle, pull = yield from observe_open(p, part)
    if seen is None:
        if pulled < need:
            raise SkillFailed(f"the {part} drawer came out only {pulled:.3f} m")
        return pulled
    if seen >= need:
        return seen
    return (yield from hook_open(p, part, need, observed=(seen, handle, pull)))


def hook_detected(
    p: ScriptedPilot, part: str, handle: dict, pull: NDArray, body: dict, need: float | None = None
) -> Skill:
    """:func:`hook_open` from detections just made (the handle, its pull and the cabinet)."""
    seen = _seen_open(body, part, handle, pull)
    return (yield from hook_open(p, part, OPEN_TRAVEL if need is None else need, observed=(seen, handle, pull)))


def hook_further(p: ScriptedPilot, part: str, travel: float, min_travel: float | None, why: str) -> Skill:
    """A drawer handle no grip fits (``why``), hooked instead: out to :data:`OPEN_TRAVEL` when
    ``min_travel`` is ``None``, else ``travel`` further than it stands now, up to its stop."""
    seen, handle, pull = yield from observe_open(p, part)
    need = OPEN_TRAVEL if min_travel is None else min((seen or 0.0) + travel, _STOP)
    try:
        return (yield from hook_open(p, part, need, observed=(seen, handle, pull)))
    except SkillFailed as e:
        raise SkillFailed(f"{why}; hooked instead: {e}") from e
