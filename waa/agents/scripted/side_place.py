"""Placing into a compartment under a board (a shelf's layers): in from its open side, not from above.

The compartment's box (its detected region) and its fixture's box give the geometry: the board
above it leaves no way down, so the held object is carried in front of one of the box's long
sides at the compartment's height and pushed in horizontally. The sides are tried in the order
they face the table's free middle; a side closed by a board refuses the push (the straight-line
rehearsal of the drag), and the next one is tried. An object taller than the compartment (a book
held upright by its top) is turned with the hand: the hand pitched about its closing direction
until it points into the compartment, so the object lies along the push.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial.transform import Rotation

from waa.agents.scripted.skills import Skill, SkillFailed, detect, move, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

#: Clearances (m): under the held object, to the compartment's far side, and in front of the opening.
FLOOR_GAP, BACK_GAP, FRONT_GAP = 0.012, 0.02, 0.015

#: How far (m) inside the opening the held object's middle must be before it is let go.
MIDDLE_IN = 0.03

#: Room (m) left between the object and a compartment's side walls when it is moved along the opening.
SIDE_GAP = 0.015

#: Thickness (m) allowed for the fixture's top board above its top layer.
BOARD = 0.005


def boarded_fixture(target_query: str) -> str | None:
    """The fixture whose boards close a compartment from above ('top region of the shelf': the
    layer under the shelf's top board), or ``None`` for a target reached from above."""
    m = re.fullmatch(r"(?:top|bottom) region of the ((?:\w+ )*shelf)", target_query)
    return m[1] if m else None


def open_sides(slot_box, table_centre) -> list[np.ndarray]:
    """Outward horizontal normals of the compartment box's two long sides, the one facing the
    table's middle first (a shelf opens on a long side, towards the free table)."""
    lo, hi = np.asarray(slot_box, float)
    ext, centre = hi - lo, (lo + hi) / 2
    axis = 1 if ext[0] >= ext[1] else 0  # the long sides face along the short axis
    out = []
    for sign in (1.0, -1.0):
        n = np.zeros(3)
        n[axis] = sign
        out.append(n)
    towards = np.asarray(table_centre, float) - centre
    return sorted(out, key=lambda n: -float(n @ towards))


def pitched(hand_quat_xyzw, inward: np.ndarray) -> list[Rotation]:
    """Base-frame rotations that turn a top-down hand to point along ``inward`` (horizontal): a
    yaw putting the closing direction across ``inward``, then a quarter turn about it; both signs
    of the closing direction, the smaller yaw first."""
    hand = Rotation.from_quat(hand_quat_xyzw)
    closing = hand.as_matrix()[:, 0]
    now = np.arctan2(closing[1], closing[0])
    out = []
    for side in (1.0, -1.0):
        c = side * np.cross([0.0, 0.0, 1.0], inward)
        yaw = (np.arctan2(c[1], c[0]) - now + np.pi) % (2 * np.pi) - np.pi
        # rotating -z by +90 deg about c gives c x (-z); choose the sign that gives `inward`
        sign = 1.0 if np.cross(c, [0.0, 0.0, -1.0]) @ inward > 0 else -1.0
        out.append((abs(yaw), Rotation.from_rotvec(sign * np.pi / 2 * c) * Rotation.from_euler("z", yaw)))
    return [r for _, r in sorted(out, key=lambda t: t[0])]


def _corners(box) -> np.ndarray:
    lo, hi = np.asarray(box, float)
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def held_corners(held_box, tcp_xyz, hand_quat_xyzw, thin: float = 0.035) -> np.ndarray:
    """Corners, relative to the TCP, of the held object's box aligned with the hand: across the
    closing direction and along it, read back from its axis-aligned box (a box turned by the
    closing direction's yaw spans ``t|cos| + w|sin|`` in x and ``t|sin| + w|cos|`` in y);
    near 45 degrees, where the two are alike, the pinched side is taken as ``thin``."""
    lo, hi = np.asarray(held_box, float)
    ext, centre = hi - lo, (lo + hi) / 2 - np.asarray(tcp_xyz, float)
    closing = Rotation.from_quat(hand_quat_xyzw).as_matrix()[:, 0]
    c = np.array([closing[0], closing[1], 0.0]) / max(np.linalg.norm(closing[:2]), 1e-9)
    d = np.array([-c[1], c[0], 0.0])
    a, b = abs(c[0]), abs(c[1])
    if abs(a * a - b * b) > 0.35:
        t, w = np.linalg.solve([[a, b], [b, a]], ext[:2])
    else:
        t = thin
        w = (ext[0] - t * a) / b if b > a else (ext[1] - t * b) / a
    t = max(float(t), 0.005)
    w = max(float(w), t)
    mid = float(centre[:2] @ d[:2])  # where the fingers hold it across its width
    return np.array(
        [
            i * t / 2 * c + (mid + j * w / 2) * d + np.array([0.0, 0.0, z])
            for i in (-1, 1)
            for j in (-1, 1)
            for z in (lo[2] - tcp_xyz[2], hi[2] - tcp_xyz[2])
        ]
    )


def goal_tcp(slot_box, held_rel: np.ndarray, inward: np.ndarray) -> np.ndarray | None:
    """Where the TCP goes so that the held object (``held_rel``: its corners relative to the TCP,
    already turned) rests inside the compartment: ``FLOOR_GAP`` above its floor (or midway up when
    that leaves less room above), centred across, its middle
    at the compartment's middle along ``inward`` but no nearer its far side than ``BACK_GAP``;
    ``None`` when it is taller than the compartment."""
    lo, hi = np.asarray(slot_box, float)
    rlo, rhi = held_rel.min(axis=0), held_rel.max(axis=0)
    room = hi[2] - lo[2] - (rhi[2] - rlo[2])  # what the object leaves of the compartment's height
    if room < 0.008:
        return None
    z = lo[2] + min(FLOOR_GAP, room / 2) - rlo[2]  # a tall object in the middle of the height
    centre = (lo + hi) / 2
    goal = np.array([centre[0], centre[1], z]) - np.append(((rlo + rhi) / 2)[:2], 0.0)
    far = float(np.max(held_rel @ inward))
    back = float(np.max(_corners(slot_box) @ inward))
    excess = float(goal @ inward) + far - (back - BACK_GAP)
    if excess > 0:
        goal = goal - excess * inward
    return goal


def side_place(p: ScriptedPilot, held_query: str, target_query: str, fixture_query: str, held: dict) -> Skill:
    """Carry the held object into the compartment ``target_query`` of ``fixture_query`` from its
    open side, release it and withdraw the hand."""
    if p.hand_quat is None:
        raise SkillFailed("the hand's orientation is not known: no side placement")
    slot = yield from detect(p, target_query)
    fixture = yield from detect(p, fixture_query)
    table = yield from detect(p, "table")
    slot_box = np.asarray(slot["box"], float)
    # its ceiling is not seen from above: the fixture's top board, or the floor of the layer above it
    slot_box[1, 2] = fixture["box"][1][2] - BOARD
    if target_query.startswith("bottom "):
        above = yield from detect(p, target_query.replace("bottom ", "top ", 1))
        slot_box[1, 2] = min(slot_box[1, 2], above["box"][0][2] - 0.002)
    height = slot_box[1, 2] - slot_box[0, 2]
    hand0 = p.hand_quat  # the grasp's orientation: every turn below starts from it
    rel = held_corners(held["box"], tcp(p), hand0)
    fb = yield ("locate_point", {"query": target_query}, f"anchor on the {target_query}")
    if not fb.ok:
        raise SkillFailed(f"could not locate '{target_query}': {fb.message}")
    anchor, point_id = np.asarray(fb.data["position"], float), fb.data["point_id"]
    refused = []
    for inward_out in open_sides(slot_box, table["centroid"]):
        inward = -inward_out
        tall = rel[:, 2].max() - rel[:, 2].min() > height - 2 * FLOOR_GAP
        turns = pitched(hand0, inward) if tall else [Rotation.identity()]
        for turn in turns:
            held_rel = turn.apply(rel)
            goal = goal_tcp(slot_box, held_rel, inward)
            if goal is None:
                refused.append(f"the {held_query} is taller than the compartment ({height * 100:.0f} cm)")
                continue
            quat = [round(float(v), 5) for v in (turn * Rotation.from_quat(hand0)).as_quat()]
            face = float(np.max(_corners(fixture["box"]) @ inward_out))
            shifts = _lateral_room(slot_box, held_rel, goal, inward)
            tried = yield from _approach(p, point_id, anchor, goal, held_rel, inward_out, face, quat, shifts, refused)
            if tried is None:
                continue
            goal, before = tried
            p.hand_quat = quat
            # a pinched object may pivot between the pads as the hand turns: place it as it hangs now
            now = yield from detect(p, held_query)
            seen = _corners(now["box"]) - tcp(p)
            if np.ptp(seen[:, 2]) > np.ptp(held_rel[:, 2]) + 0.01:
                regoal = goal_tcp(slot_box, seen, inward)
                if regoal is None:
                    yield from _withdraw(p, before, inward_out)
                    refused.append(f"the {held_query} turned in the fingers and no longer fits the height")
                    continue
                goal, held_rel = regoal + (goal - goal_tcp(slot_box, held_rel, inward)), seen
                yield from move(p, [0.0, 0.0, goal[2] - tcp(p)[2]], "vertical", "to the height it fits at now")
            yield from _push_in(p, goal, held_query)
            # released only with its middle well inside the opening (else it tips out onto the table)
            middle = float((tcp(p) + held_rel.mean(axis=0)) @ inward)
            opening = float(np.min(_corners(slot_box) @ inward))
            if middle < opening + MIDDLE_IN:
                yield from _withdraw(p, before, inward_out)
                refused.append(f"pushed in only until its middle was {(middle - opening) * 100:.1f} cm inside")
                continue
            yield ("open_gripper", {}, f"release the {held_query} in the {target_query}")
            yield from _withdraw(p, before, inward_out)
            return True
    p.hand_quat = hand0  # what a top-down retry turns from
    raise SkillFailed("no side of the compartment took the object: " + "; ".join(dict.fromkeys(refused)))


def _lateral_room(slot_box, held_rel: np.ndarray, goal: np.ndarray, inward: np.ndarray) -> list[np.ndarray]:
    """The TCP goal moved across the opening: centred, then as far to either side as the
    compartment leaves room for the object (``SIDE_GAP`` from its side walls)."""
    across = np.array([-inward[1], inward[0], 0.0])
    lo, hi = np.asarray(slot_box, float)
    span = held_rel @ across
    walls = _corners(slot_box) @ across
    here = float(goal @ across)
    right = walls.max() - SIDE_GAP - (here + span.max())
    left = walls.min() + SIDE_GAP - (here + span.min())
    return [np.zeros(3)] + [d * across for d in (right, left) if abs(d) > 0.01]


def _approach(p, point_id, anchor, goal, held_rel, outward, face, quat, shifts, refused) -> Skill:
    """Rehearse and carry the held object to the opening: clear of the fixture's face first, then
    already partly in (something stands in front of it); when a rehearsal names another object in
    the way, the same along the opening, shifted away from it. Returns ``(goal, before)`` or ``None``."""
    innermost = float(goal @ outward) + float(np.min(held_rel @ outward))
    outside = max(face + FRONT_GAP - innermost, 0.0)
    for shift in shifts:
        blocked_by_other = False
        for d in (outside, 0.6 * outside, 0.3 * outside, 0.0):
            before = goal + shift + d * outward
            args = {"point_id": point_id, "offset_xyz_m": [round(float(v), 4) for v in before - anchor]}
            args["quaternion_xyzw"] = quat
            fb = yield ("preview_pose", args, "rehearse the held object at the compartment's open side")
            if fb.ok and fb.data.get("feasible"):
                fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, "carry it to the opening")
                if fb.ok:
                    return goal + shift, before
            why = fb.message.split(" — ", 1)[-1][:200]
            refused.append(why)
            if "unreachable" in why or "joint_limit" in why:
                return None  # deeper in along this side is no nearer the robot's reach
            blocked_by_other = blocked_by_other or bool(re.search(r"touches (?!\S*shelf)\S+ \(", why))
        if not blocked_by_other:
            return None
    return None


def _push_in(p: ScriptedPilot, goal: np.ndarray, why: str) -> Skill:
    """Horizontal drags towards ``goal``, halved when refused; returns how far the TCP moved (m)."""
    start, frac = tcp(p), 1.0
    for _ in range(10):
        rest = goal - tcp(p)
        rest[2] = 0.0
        if np.linalg.norm(rest) < 0.006 or frac < 0.2:
            break
        ok = yield from move(p, frac * rest, "horizontal", f"push the {why} in")
        if not ok:
            frac *= 0.5
    return float(np.linalg.norm((tcp(p) - start)[:2]))


def _withdraw(p: ScriptedPilot, before: np.ndarray, outward: np.ndarray) -> Skill:
    """Back the hand out of the opening to where it came from, then raise it."""
    back = float((before - tcp(p)) @ outward)
    if back > 0.005:
        for _ in range(3):
            rest = before - tcp(p)
            rest[2] = 0.0
            if np.linalg.norm(rest) < 0.01:
                break
            yield from move(p, rest, "horizontal", "withdraw the hand from the compartment")
    yield from move(p, [0.0, 0.0, 0.06], "vertical", "raise the hand")
