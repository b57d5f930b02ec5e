"""Scripted skills for opening drawers (closing one: :mod:`~waa.agents.scripted.drawer_close`).

Same contract as :mod:`~waa.agents.scripted.skills`: generators yielding
``(tool, arguments, intent)`` and receiving the call's feedback. The geometry they need
comes from the feedback of ``detect_region`` / ``locate_point`` (centroids and boxes)
and from the rehearsal tools' feasibility verdicts, never from the simulator.

Drawers are opened with a horizontal grasp of the handle bar: the tool's approach axis
(+Z) points against the pull direction and the fingers close vertically across the bar,
then the TCP is dragged out along the pull direction. A handle too low for that is hooked
(:mod:`~waa.agents.scripted.drawer_hook`), which also finishes a pull seen to have slipped.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from waa.agents.scripted import sim_data
from waa.agents.scripted.drags import best_drag
from waa.agents.scripted.drawer_path import loose_in_way
from waa.agents.scripted.refusals import contacts, touched
from waa.agents.scripted.refusals import reason as refusal_reason
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, move, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

# Tool frame: +X is the finger closing axis, +Z the approach direction (see RobotState).
UP = np.array([0.0, 0.0, 1.0])
DOWN_QUAT = [1.0, 0.0, 0.0, 0.0]  # tool +Z pointing straight down, fingers closing along base x
_PANEL_BEHIND_FRONT = 0.046  # a drawer panel's inner side behind its handle's front face (m)
_LOW_HANDLE = 0.08  # a handle this high above the cabinet's foot cannot be faced with the fingers closing vertically


def unit_vector(v: ArrayLike, what: str) -> NDArray[np.float64]:
    """``v`` scaled to length 1; ``what`` names it in the error when it has no direction."""
    v = np.asarray(v, float)
    n = float(np.linalg.norm(v))
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"{what} must be a non-zero finite vector, got {v.tolist()}")
    return v / n


def frame_quat(approach: ArrayLike, closing: ArrayLike) -> list[float]:
    """Quaternion (xyzw, base frame) of the tool with +Z along ``approach`` and +X along
    ``closing`` (made orthogonal to the approach; +Y completes a right-handed frame)."""
    z = unit_vector(approach, "approach")
    x = np.asarray(closing, float) - np.dot(closing, z) * z
    x = unit_vector(x, "closing axis (not parallel to the approach)")
    R = np.column_stack([x, np.cross(z, x), z])
    return [float(c) for c in Rotation.from_matrix(R).as_quat()]


def pull_direction(handle_box: ArrayLike, handle_centroid: ArrayLike, body_centroid: ArrayLike) -> NDArray:
    """Horizontal unit vector a drawer slides out along.

    A handle bar is long across the pull: when its box is clearly elongated in one
    horizontal axis, the pull is the other axis; its sign (and the direction when the
    box says nothing) comes from the cabinet's centroid towards the handle.
    """
    box = np.asarray(handle_box, float)
    away = np.asarray(handle_centroid, float)[:2] - np.asarray(body_centroid, float)[:2]
    away = unit_vector(away, "handle minus cabinet centroid")
    ext = box[1, :2] - box[0, :2]
    if ext.max() > 2.0 * max(ext.min(), 1e-6):
        d = np.zeros(2)
        d[int(np.argmin(ext))] = 1.0
        d *= np.sign(np.dot(d, away)) or 1.0
    else:
        d = away
    return np.array([d[0], d[1], 0.0])


def handle_grasp_quat(pull: ArrayLike, flip: bool = False) -> list[float]:
    """Tool pointing against ``pull`` (into the cabinet), fingers closing vertically. Of the two
    such frames, the one with tool +X down (the wrist's usual side); ``flip`` gives the other."""
    z = -unit_vector(pull, "pull")
    return frame_quat(z, UP if flip else -UP)


def preview_at(p: ScriptedPilot, point_id: str, anchor, goal, quat, why: str, refusals: list | None = None) -> Skill:
    """Rehearse the pose ``goal`` from the anchor ``point_id``; its action id, or ``None`` (its
    feedback then goes to ``refusals``)."""
    off = [round(float(v), 4) for v in np.asarray(goal, float) - anchor]
    args = {"point_id": point_id, "offset_xyz_m": off}
    if quat is not None:
        args["quaternion_xyzw"] = [round(float(q), 5) for q in quat]
    fb = yield ("preview_pose", args, why)
    if fb.ok and fb.data.get("feasible"):
        return fb.data["action_id"]
    if refusals is not None:
        refusals.append(fb)
    return None


def located_point(p: ScriptedPilot, query: str) -> Skill:
    """Locate ``query`` as an anchor point: its point id and base-frame position."""
    fb = yield ("locate_point", {"query": query}, f"anchor on the {query}")
    if not fb.ok:
        raise SkillFailed(f"could not locate '{query}': {fb.message}")
    return fb.data["point_id"], np.asarray(fb.data["position"], float)


def allow_contact(p: ScriptedPilot, region: dict, what: str) -> Skill:
    """Ask for grasp candidates of ``region``: the harness then lets the gripper touch it."""
    fb = yield ("propose_grasps", {"region_id": region["region_id"]}, f"declare the {what} as the contact target")
    return fb.ok


def drag_along(p: ScriptedPilot, direction, distance: float, why: str, step: float = 0.03) -> Skill:
    """Drag the TCP ``distance`` along ``direction``; returns the distance made.

    A horizontal drag moves along one view's horizontal direction only, and the harness
    bounds each drag to ``step`` (3 cm), so each turn draws one drag, in the view that
    expresses the largest part of what is left to the goal point, as long as the bound
    allows: a line at an angle to both views then takes one drag per 3 cm of each view's
    share (not two drags per 3 cm of the line), and the views alternate on their own.
    A drag that moves less than a quarter of what it drew counts as a stall; two end the pull."""
    d = unit_vector(direction, "direction")
    start = tcp(p)
    goal = start + distance * d
    stalls = 0
    for _ in range(2 * int(np.ceil(distance / step)) + 3):
        if distance - float(np.dot(tcp(p) - start, d)) < 0.004:
            break
        rest = goal - tcp(p)
        rest[2] = 0.0
        found = best_drag(p.view.canvas, p.view.profile, tcp(p), rest, "horizontal", max_len=0.97 * step)
        if found is None:
            break
        args, part = found
        before = tcp(p)
        fb = yield ("move_tcp_delta", args, why)
        if not fb.ok and not fb.moved_robot:
            break  # refused outright: the same drag from the same state would be refused again
        if not fb.ok or np.linalg.norm(tcp(p) - before) < max(0.25 * float(np.linalg.norm(part)), 0.003):
            stalls += 1
            if stalls >= 2:
                break
    return float(np.dot(tcp(p) - start, d))


# ---------------------------------------------------------------------- drawers
def _handle_geometry(p: ScriptedPilot, part: str) -> Skill:
    handle = yield from detect(p, f"{part} drawer handle")
    body = yield from detect(p, "cabinet")
    pull = pull_direction(handle["box"], handle["centroid"], body["centroid"])
    return handle, pull, body


def _grip_point(handle: dict, anchor: NDArray, pull: NDArray, depth: float) -> NDArray:
    """Where the finger pads should close: ``depth`` inside the handle's outermost face (the bar),
    at the anchor's height and lateral position."""
    box = np.asarray(handle["box"], float)
    corners = np.array([[x, y] for x in box[:, 0] for y in box[:, 1]])
    front = float(np.max(corners @ pull[:2]))
    return anchor + (front - depth - float(anchor[:2] @ pull[:2])) * pull


def open_drawer(
    p: ScriptedPilot,
    part: str,
    travel: float = 0.155,
    depths: tuple[float, ...] = (0.006, 0.0, -0.005),
    min_travel: float | None = None,
) -> Skill:
    """Grasp the ``part`` drawer's handle bar horizontally and pull it out by ``travel`` (m).

    ``depths``: how far inside the handle's front face the pads close, tried in order (the
    fingertips must clear the drawer faces above and below). The pull counts when the drawer is
    seen ``min_travel`` open (default: :data:`~waa.agents.scripted.drawer_hook.OPEN_TRAVEL`); a
    pull the grip slipped in is finished with the fingertips hooked behind the bar."""
    need = travel - 0.025 if min_travel is None else min_travel
    handle, pull, body = yield from _handle_geometry(p, part)
    if float(handle["centroid"][2]) - float(np.asarray(body["box"])[0][2]) < _LOW_HANDLE:
        from waa.agents.scripted.drawer_hook import hook_detected  # (that module builds on this one)

        # the hand is some 20 cm across its fingers: facing a low handle would put it into the table
        return (yield from hook_detected(p, part, handle, pull, body, min_travel))
    yield from allow_contact(p, handle, f"{part} drawer handle")
    point_id, anchor = yield from located_point(p, f"{part} drawer handle")
    action, refusals, owner = None, [], sim_data.label(handle).split("/", 1)[0]
    for quat in (handle_grasp_quat(pull), handle_grasp_quat(pull, flip=True)):
        for depth in depths:
            grip = _grip_point(handle, anchor, pull, depth)
            why = f"rehearse gripping the {part} handle"
            action = yield from preview_at(p, point_id, anchor, grip, quat, why, refusals)
            said = refusals[-1] if action is None else None
            stuck = said is not None and refusal_reason(said) in ("joint_limit", "unreachable")
            if action is not None or stuck or (said is not None and loose_in_way([said], owner)):
                break  # (a few mm deeper or shallower brings no joint back inside its limits, moves nothing aside)
        if action is not None:
            break
    if action is None:  # no grip of it: hook it (that fails with this refusal's reason too)
        from waa.agents.scripted.drawer_hook import hook_further

        why = f"no feasible horizontal grasp of the {part} drawer handle{touched_by_refusals(refusals)}"
        return (yield from hook_further(p, part, travel, min_travel, why))
    fb = yield ("execute_action", {"action_id": action}, f"fingers around the {part} drawer handle")
    if not fb.ok:
        raise SkillFailed(f"could not reach the {part} drawer handle: {fb.message}")
    fb = yield ("close_gripper", {}, f"grip the {part} drawer handle")
    if fb.data.get("empty"):
        yield ("open_gripper", {}, "missed: reopen")
        raise SkillFailed(f"the fingers missed the {part} drawer handle")
    pulled = yield from drag_along(p, pull, travel, f"pull the {part} drawer open")
    yield ("open_gripper", {}, "let go of the handle")
    yield from _retreat(p, point_id, anchor, pull, quat)
    if pulled < need and pulled > 0.05:
        # the hand met something before the drawer was out: finish from inside the drawer
        pulled += yield from _hook_pull(p, part, point_id, anchor, pull, travel - pulled)
    from waa.agents.scripted.drawer_hook import verified  # (that module builds on this one)

    return (yield from verified(p, part, pulled, min_travel))


def hook_open(p: ScriptedPilot, part: str, travel: float = 0.155) -> Skill:
    """Open the ``part`` drawer when its handle cannot be gripped from the front: take the
    handle's own grasp candidates (from above or the side), pull along the drawer's axis, and
    finish a pull stopped short with the fingertips hooked behind the front panel."""
    handle, pull, _ = yield from _handle_geometry(p, part)
    fb = yield ("propose_grasps", {"region_id": handle["region_id"]}, f"grasp candidates for the {part} drawer handle")
    if not fb.ok:
        raise SkillFailed(f"no grasp candidate of the {part} drawer handle: {fb.message}")
    point_id, anchor = yield from located_point(p, f"{part} drawer handle")
    tried, seeds = 0, fb.data["seeds"]
    for seed in seeds:
        fb = yield ("preview_grasp", {"seed_id": seed["seed_id"]}, f"rehearse {seed['seed_id']} on the handle")
        if not fb.ok or not fb.data.get("feasible"):
            continue
        tried += 1
        fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, f"fingers round the {part} drawer handle")
        if not fb.ok:
            yield ("open_gripper", {}, "reset after a failed approach")
            yield from lift(p, 0.05)
            continue
        fb = yield ("close_gripper", {}, f"grip the {part} drawer handle")
        if fb.data.get("empty"):
            yield ("open_gripper", {}, "missed: reopen")
            yield from lift(p, 0.05)
            continue
        pulled = yield from drag_along(p, pull, travel, f"pull the {part} drawer open")
        yield ("open_gripper", {}, "let go of the handle")
        yield from lift(p, 0.06)
        if travel - 0.025 > pulled > 0.05:
            pulled += yield from _hook_pull(p, part, point_id, anchor, pull, travel - pulled)
        from waa.agents.scripted.drawer_hook import verified

        return (yield from verified(p, part, pulled))
    raise SkillFailed(f"none of the {len(seeds)} handle grasps was feasible ({tried} reached)")


def _hook_pull(p: ScriptedPilot, part: str, point_id: str, anchor: NDArray, pull: NDArray, rest: float) -> Skill:
    """Pull a partly open drawer further with the closed fingertips hooked behind its front
    panel, from above (the hand then stands clear of whatever stopped the handle grasp).

    The panel's inner side is taken ``_PANEL_BEHIND_FRONT`` behind the handle's front face
    (bar, standoffs and panel), from a fresh detection of the handle."""
    handle = yield from detect(p, f"{part} drawer handle")
    yield from allow_contact(p, handle, f"{part} drawer")  # opening the gripper cleared it
    box = np.asarray(handle["box"], float)
    corners = np.array([[x, y] for x in box[:, 0] for y in box[:, 1]])
    along = float(np.max(corners @ pull[:2])) - _PANEL_BEHIND_FRONT - 0.02  # finger half width and a gap
    hook = anchor + (along - float(anchor[:2] @ pull[:2])) * pull
    hook[2] = float(handle["centroid"][2]) + 0.008  # hand above the drawer walls, fingertips above its floor
    q = frame_quat([0.0, 0.0, -1.0], [-pull[1], pull[0], 0.0])  # fingers side by side along the panel
    yield ("close_gripper", {}, "fingers together to hook the drawer")
    action = yield from preview_at(p, point_id, anchor, hook + [0, 0, 0.08], q, "rehearse above the open drawer")
    if action is None:
        return 0.0
    fb = yield ("execute_action", {"action_id": action}, "above the inside of the open drawer")
    if not fb.ok:
        return 0.0
    for _ in range(4):
        if tcp(p)[2] - hook[2] < 0.006:
            break
        ok = yield from move(p, [0, 0, hook[2] - tcp(p)[2]], "vertical", "fingertips down inside the drawer")
        if not ok:
            return 0.0
    slack = 0.02 - 0.01  # the fingers travel this far before they meet the panel
    made = yield from drag_along(p, pull, rest + slack + 0.01, "pull the drawer out by its front panel")
    yield from lift(p, 0.08)
    yield ("open_gripper", {}, "reopen")
    return made - slack


def _retreat(p: ScriptedPilot, point_id: str, anchor: NDArray, pull: NDArray, quat) -> Skill:
    """Back off and up from the handle with a planned motion: at the end of a pull the arm is
    stretched, and straight local moves from there often have no IK solution."""
    back = tcp(p) + 0.06 * pull + np.array([0.0, 0.0, 0.08])
    for q in (quat, DOWN_QUAT):
        action = yield from preview_at(p, point_id, anchor, back, q, "rehearse backing off the handle")
        if action is not None:
            fb = yield ("execute_action", {"action_id": action}, "back off the handle")
            if fb.ok:
                return True
    ok = yield from move(p, pull * 0.03, "horizontal", "back off the handle")
    yield from lift(p, 0.06)
    return ok


def touched_by_refusals(refusals: list) -> str:
    """What refused poses (their feedback) touched, most often first, by scene name
    (``; in the refused poses the hand touches X, the hand touches Y``: the expert's own note, which
    :func:`~waa.agents.scripted.refusals.touched_in_note` reads back): a later strategy moves a
    loose one out of the way."""
    names = [n for fb in refusals for n in touched(contacts(fb))]
    ranked = sorted(set(names), key=lambda n: (-names.count(n), names.index(n)))
    return f"; in the refused poses {', '.join(f'the hand touches {n}' for n in ranked)}" if ranked else ""
