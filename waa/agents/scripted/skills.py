"""The scripted expert's skills, written as generators of tool calls.

A skill yields ``(tool, arguments, intent)`` and receives the call's
:class:`~waa.tools.Feedback`; it returns what it achieved. Skills see only what any
pilot sees: the feedback of its own calls and the current Canvas (``pilot.view``),
whose calibration it uses to draw drags.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.spatial.transform import Rotation

from waa.agents.scripted import fit, refusals
from waa.agents.scripted.drags import drag_for
from waa.agents.scripted.naming import candidates_in, match_candidate
from waa.agents.scripted.sim_data import instances

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot
    from waa.tools import Feedback

Call = tuple[str, dict[str, Any], str]
Skill = Generator[Call, "Feedback", Any]


class SkillFailed(Exception):
    """A skill could not reach its goal (the message says where it stopped)."""


def tcp(p: ScriptedPilot) -> np.ndarray:
    return np.asarray(p.view.canvas.tcp, float)


def detect(p: ScriptedPilot, query: str) -> Skill:
    """detect_region; returns the feedback data (id, centroid, box, instances)."""
    query = p.aliases.get(query, query)
    fb = yield ("detect_region", {"query": query}, f"find the {query}")
    if not fb.ok:
        # the scene may call it otherwise ("frying pan" is chefmate_8_frypan_1): read its name off the list
        name = match_candidate(query, candidates_in(fb.data))
        if name is not None and name != query:
            again = yield ("detect_region", {"query": name}, f"find the {query}: the scene calls it {name}")
            if again.ok:
                p.aliases[query] = name
                _remember(p, again.data)
                return again.data
        raise SkillFailed(f"could not find '{query}': {fb.message}")
    _remember(p, fb.data)
    return fb.data


def _remember(p: ScriptedPilot, data: dict) -> None:
    """Note where every instance a detection saw lies (``p.seen``), for when the arm hides it later."""
    for i in instances(data):
        if i.get("centroid") is not None:
            p.seen[i["label"]] = i["centroid"]


def move(p: ScriptedPilot, delta, axis: str, why: str) -> Skill:
    """Drags moving the TCP by ``delta`` (bounded by the harness). A horizontal or diagonal
    drag moves along one view's horizontal direction only, so what the first view could not
    express is dragged in the other view."""
    goal = tcp(p) + np.asarray(delta, float)
    for k in range(1 if axis == "vertical" else 2):
        rest = goal - tcp(p)
        if k and np.linalg.norm(rest[:2]) < 0.002:
            break
        args = drag_for(p.view.canvas, p.view.profile, tcp(p), rest, axis)
        if args is None:
            return k > 0
        fb = yield ("move_tcp_delta", args, why)
        if not fb.ok:
            return False
    return True


def move_to(p: ScriptedPilot, goal, axis: str, why: str, tol: float = 0.004, max_drags: int = 4) -> Skill:
    """Drag repeatedly until the TCP is within ``tol`` of ``goal`` along the axis mode."""
    goal = np.asarray(goal, float)
    for _ in range(max_drags):
        d = goal - tcp(p)
        if axis == "horizontal":
            d[2] = 0.0
        elif axis == "vertical":
            d[:2] = 0.0
        if np.linalg.norm(d) < tol:
            return True
        ok = yield from move(p, d, axis, why)
        if not ok:
            return False
    return bool(np.linalg.norm((goal - tcp(p))[: 2 if axis == "horizontal" else 3]) < 3 * tol)


def lift(p: ScriptedPilot, height: float = 0.08, lowest: float = 0.02) -> Skill:
    """Lift the TCP ``height``; a lift refused because its top is out of reach (above a far shelf)
    is tried at half the height, down to ``lowest``: a planned transport can go on from there.
    Any other refusal (something overhead or beside) ends it."""
    fb = yield from lift_answer(p, height, lowest)
    return fb is not None and fb.ok


def lift_answer(p: ScriptedPilot, height: float = 0.08, lowest: float = 0.02) -> Skill:
    """:func:`lift`, returning the last lift's feedback (``None`` when no drag could be drawn)."""
    while True:
        args = drag_for(p.view.canvas, p.view.profile, tcp(p), np.array([0.0, 0.0, height]), "vertical")
        if args is None:
            return None
        fb = yield ("move_tcp_delta", args, f"lift {height * 100:.0f} cm")
        if fb.ok or height / 2 < lowest or not refusals.out_of_reach(fb):
            return fb
        height /= 2


#: (extra height above the release point (m), hand yaw (deg)) tried in order: higher
#: first, then a turned hand when something blocks the straight one, then lower.
TRANSPORT_TRIES = (
    (0.05, 0.0),
    (0.09, 0.0),
    (0.13, 0.0),
    (0.05, 45.0),
    (0.05, -45.0),
    (0.09, 90.0),
    (0.09, -90.0),
    (0.02, 0.0),  # last, lower: a high goal at the edge of the reach (the rack's top)
    (0.02, 90.0),
    (0.02, -90.0),
)


def _rot_z(deg: float) -> np.ndarray:
    return Rotation.from_euler("z", deg, degrees=True).as_matrix()


def _yawed(quat_xyzw, deg: float) -> list[float]:
    """The hand orientation turned by ``deg`` about the base-frame vertical."""
    q = (Rotation.from_euler("z", deg, degrees=True) * Rotation.from_quat(quat_xyzw)).as_quat()
    return [round(float(v), 5) for v in q]


def place(
    p: ScriptedPilot,
    held_query: str,
    target_query: str,
    release_gap: float = 0.015,
    held: dict | None = None,
    alternatives: tuple[str, ...] = (),
) -> Skill:
    """Carry the held object over ``target_query``, align it in the Contact views, lower, release.

    ``held`` is the held object's detection after lifting (detected now when omitted).
    ``alternatives``: other points of the same goal to carry it over when no transport over
    the first is feasible (the middle of a stove when its burner is hemmed in)."""
    if held is None:
        held = yield from detect(p, held_query)
    from waa.agents.scripted import side_place  # (it builds on this module's motions)

    side_refusal, fixture = "", side_place.boarded_fixture(target_query)
    if fixture is not None:  # a compartment under a board: in from its open side, else from above
        try:
            return (yield from side_place.side_place(p, held_query, target_query, fixture, held))
        except SkillFailed as e:
            side_refusal = f"; from the side: {e}"
            held = yield from detect(p, held_query)
    from waa.agents.scripted import lay_along

    if tcp(p)[2] - held["box"][0][2] >= lay_along.MIN_HANG:  # a long object: laid along a strip, if the goal is one
        try:
            return (yield from lay_along.lay_along(p, held_query, target_query, held))
        except lay_along.NotLaid as e:  # nothing moved: the held object's detection still holds
            side_refusal += f"; laid along: {e}"
        except SkillFailed as e:
            side_refusal += f"; laid along: {e}"
            held = yield from detect(p, held_query)
    hang = tcp(p)[2] - held["box"][0][2]  # how far the object reaches below the TCP
    grip_off = np.asarray(held["centroid"][:2]) - tcp(p)[:2]
    first_refusal, tries, align_tol = "", TRANSPORT_TRIES, 0.008
    if "compartment" in target_query and p.hand_quat is not None:
        # a slot: turn the held object's short side along the slot's narrow side, align it closely
        slot = yield from detect(p, target_query)
        tries = (
            *fit.slot_tries(p.hand_quat, slot["box"]),
            *TRANSPORT_TRIES,
            *fit.square_tries(p.hand_quat, slot["box"]),
        )
        align_tol = 0.004
    for target in (target_query, *alternatives):
        fb = yield ("locate_point", {"query": target}, f"anchor on the {target}")
        if not fb.ok:
            first_refusal = first_refusal or f"could not locate '{target}': {fb.message}"
            continue
        anchor = np.asarray(fb.data["position"], float)  # the top centre of the target
        point_id = fb.data["point_id"]
        top = anchor[2]
        release_z = top + hang + release_gap
        fb, shift = yield from _transport_preview(p, point_id, anchor, grip_off, release_z, target, tries)
        if fb.ok and fb.data.get("feasible"):
            target_query, anchor = target, anchor + [shift[0], shift[1], 0.0]  # aligned where it fitted
            break
        first_refusal = first_refusal or fb.message.split(" — ", 1)[-1].split(". The purple")[0]
    else:
        tried = "', '".join((target_query, *alternatives))
        raise SkillFailed(f"no feasible transport over '{tried}' (the first try: {first_refusal}){side_refusal}")
    fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, f"carry over the {target_query}")
    # correct the residual in the Contact views: where is the object now?
    for _ in range(3):
        held = yield from detect(p, held_query)
        if tcp(p)[2] - held["box"][1][2] > 0.05:  # its top lies well below the fingers: it is not held
            yield ("open_gripper", {}, f"the {held_query} slipped out on the way")
            yield from lift(p, 0.04)
            raise SkillFailed(f"the {held_query} slipped out of the fingers during the carry")
        err = anchor[:2] - np.asarray(held["centroid"][:2])
        if np.linalg.norm(err) < align_tol:
            break
        ok = yield from move(p, [err[0], err[1], 0.0], "horizontal", f"align the {held_query} over the target")
        if not ok:
            break
    # how far the object hangs below the hand, seen now (an object held by its edge hangs tilted,
    # and lifting it from the table may not have shown its lowest point)
    release_z = max(release_z, top + tcp(p)[2] - held["box"][0][2] + release_gap)
    lowered = yield from settle(p, release_z, release_gap, f"lower onto the {target_query} until it rests there")
    if not lowered and align_tol < 0.008:
        yield from _into_slot(p, point_id, anchor, release_z, target_query)
    elif not lowered and tcp(p)[2] > release_z + HIGH_RELEASE:
        # the hand or arm met something on the way down: go to the release pose itself, the hand turned
        fb, _ = yield from _transport_preview(p, point_id, anchor, grip_off, release_z, target_query, RELEASE_TRIES)
        if fb is not None and fb.ok and fb.data.get("feasible"):
            fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, f"down to the {target_query}")
            if fb.ok:
                yield from settle(p, release_z, release_gap, f"lower onto the {target_query} until it rests there")
    yield ("open_gripper", {}, f"release the {held_query}")
    yield from lift(p, 0.06)
    return True


#: A lowering that stops this far (m) above the release height lets the object fall too far.
HIGH_RELEASE = 0.02
#: Release poses rehearsed then, ``(extra height, hand yaw)``: the hand turned away from what it met.
RELEASE_TRIES = ((0.0, 45.0), (0.0, -45.0), (0.0, 90.0), (0.0, -90.0))


def _into_slot(p: ScriptedPilot, point_id: str, anchor, release_z: float, target: str) -> Skill:
    """The slot's walls stopped the lowering a few mm off its centre line (where its visible points
    put it): rehearse the release pose itself a few mm to either side and go to the first that fits."""
    here = tcp(p)
    for dx, dy in fit.NUDGES:
        off = [here[0] + dx - anchor[0], here[1] + dy - anchor[1], release_z - anchor[2]]
        args = {"point_id": point_id, "offset_xyz_m": [round(float(v), 4) for v in off]}
        fb = yield ("preview_pose", args, f"rehearse the release in the {target} {dx * 1000:+.0f}/{dy * 1000:+.0f} mm")
        if fb.ok and fb.data.get("feasible"):
            fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, f"down into the {target}")
            return fb.ok
    return False


def _transport_preview(
    p: ScriptedPilot, point_id: str, anchor, grip_off, release_z: float, target: str, tries=TRANSPORT_TRIES
) -> Skill:
    """Rehearse carrying the held object over ``anchor`` (``tries``: ``(extra height, hand yaw)``,
    higher first, then with the hand turned, or ``(extra height, hand yaw, (dx, dy))`` beside the
    anchor); returns the first feasible rehearsal's feedback and its shift, else the first refused one's."""
    first = None
    for extra, yaw, *beside in tries:
        shift = np.asarray(beside[0] if beside else (0.0, 0.0), float)
        # a yawed hand swings the held object's offset from the TCP with it
        goal_xy = anchor[:2] + shift - _rot_z(yaw)[:2, :2] @ grip_off
        offset = [goal_xy[0] - anchor[0], goal_xy[1] - anchor[1], release_z + extra - anchor[2]]
        args = {"point_id": point_id, "offset_xyz_m": [round(float(v), 4) for v in offset]}
        if yaw:
            if p.hand_quat is None:
                continue
            args["quaternion_xyzw"] = _yawed(p.hand_quat, yaw)
        why = f"rehearse carrying over the {target}" + (f", hand turned {yaw:+.0f} deg" if yaw else "")
        fb = yield ("preview_pose", args, why)
        if fb.ok and fb.data.get("feasible"):
            return fb, shift
        first = first or fb
    return first, np.zeros(2)


#: How far (m) below the expected contact a settling lowering aims: the detections' heights are
#: off by millimetres to a centimetre, and the harness cuts the lowering short where it rests.
SETTLE_BELOW = 0.01


def lower_to(p: ScriptedPilot, z: float, why: str, tol: float = 0.004, max_drags: int = 6) -> Skill:
    """Lower the TCP to height ``z``; a step refused (the held object would touch something)
    is retried at half its length, down to 5 mm: the object then rests just above it.
    Returns True at ``z``, or as soon as the harness says the held object rests on something."""
    frac = 1.0
    for _ in range(max_drags):
        down = z - tcp(p)[2]
        if down > -tol:
            return True
        step = frac * down
        if abs(step) < 0.005:
            return False
        args = drag_for(p.view.canvas, p.view.profile, tcp(p), np.array([0.0, 0.0, step]), "vertical")
        if args is None:
            return False
        fb = yield ("move_tcp_delta", args, why)
        if refusals.rests(fb):
            return True
        if not fb.ok:
            frac *= 0.5
    return False


def settle(p: ScriptedPilot, release_z: float, release_gap: float, why: str) -> Skill:
    """Lower the held object until it rests on its support: aimed ``SETTLE_BELOW`` under the height
    where it would touch (``release_z`` less ``release_gap``), so the lowering ends where the harness
    finds it resting (or there, when nothing is found under it). Returns whether it rests, or got at
    least as low as ``release_z``."""
    ok = yield from lower_to(p, release_z - release_gap - SETTLE_BELOW, why)
    return ok or bool(tcp(p)[2] <= release_z + 0.004)


def put_aside(p: ScriptedPilot, held_query: str, away_from: str, held: dict, release_gap: float = 0.015) -> Skill:
    """Set the held object (``held``: its detection) down on the table beside ``away_from``."""
    table = yield from detect(p, "table")
    hang = tcp(p)[2] - held["box"][0][2]
    fb = yield ("locate_point", {"query": away_from}, f"anchor next to the {away_from}")
    if not fb.ok:
        raise SkillFailed(fb.message)
    c = anchor = np.asarray(fb.data["position"], float)
    point_id = fb.data["point_id"]
    towards = np.asarray(table["centroid"][:2]) - c[:2]
    side = np.array([-towards[1], towards[0]]) if np.linalg.norm(towards) > 1e-3 else np.array([0.0, 1.0])
    side /= np.linalg.norm(side)
    table_z = float(table["top_z"])
    for sign in (1.0, -1.0):
        spot = c[:2] + sign * 0.12 * side
        release_z = table_z + hang + release_gap
        offset = [spot[0] - anchor[0], spot[1] - anchor[1], release_z + 0.05 - anchor[2]]
        fb = yield (
            "preview_pose",
            {"point_id": point_id, "offset_xyz_m": [round(float(v), 4) for v in offset]},
            f"rehearse setting the {held_query} aside",
        )
        if fb.ok and fb.data.get("feasible"):
            break
    else:
        raise SkillFailed(f"no free spot beside '{away_from}'")
    yield ("execute_action", {"action_id": fb.data["action_id"]}, f"carry the {held_query} aside")
    yield from move_to(p, [*tcp(p)[:2], release_z], "vertical", "lower onto the table")
    yield ("open_gripper", {}, f"release the {held_query}")
    yield from lift(p, 0.06)
    return True
