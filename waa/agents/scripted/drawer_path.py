"""What stands in a drawer's way: loose objects the pulling hand would touch, set down further out.

Same contract as :mod:`~waa.agents.scripted.skills`. A bowl standing in front of a low drawer meets
the fingers before the drawer is out (the planning scene refuses the drag) and the drawer's front
after that; put a few centimetres aside it still does, so it is carried beyond what the hand sweeps:
out along the pull past where the pull ends, or across it past the hand's half width (the hand is as
wide as the drawer across its fingers), whichever is the shorter carry that a rehearsal allows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.agents.scripted.grasping import grasp
from waa.agents.scripted.refusals import blockers, contacts
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, move_to, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot
    from waa.tools import Feedback

_CLEAR = 0.04  # the object's near side this far clear of what the hand sweeps (m)
_SHIFT = (0.08, 0.22)  # the least and the most it is carried (m)
_HAND_HALF = 0.10  # the hand's half width across its fingers: it sweeps this far either side of the drawer's axis


def loose_in_way(refused: list[Feedback], fixture: str) -> list[str]:
    """Loose objects that refused motions (their feedback) say the hand touches: not the ``fixture``
    (a cabinet and its parts), the table or the robot; each once, in order."""
    names = [n for fb in refused for n in blockers(contacts(fb), fixture) if not n.startswith(fixture)]
    return list(dict.fromkeys(names))


def shift_out(box, pull: NDArray, end_along: float) -> float:
    """How far along ``pull`` to carry an object (its detection ``box``) so that its near side is
    ``_CLEAR`` beyond ``end_along`` (where the pull ends, along ``pull``), within ``_SHIFT``."""
    box = np.asarray(box, float)
    corners = np.array([[x, y] for x in box[:, 0] for y in box[:, 1]])
    near = float(np.min(corners @ pull[:2]))
    return float(np.clip(end_along + _CLEAR - near, *_SHIFT))


def shift_side(box, pull: NDArray, axis_point) -> tuple[float, float]:
    """``(sign, distance)`` across ``pull`` that carries an object (its detection ``box``) away from the
    drawer's axis (through ``axis_point``) until its near side is ``_CLEAR`` beyond the hand's half width."""
    box = np.asarray(box, float)
    across = np.array([-pull[1], pull[0]])
    corners = np.array([[x, y] for x in box[:, 0] for y in box[:, 1]]) - np.asarray(axis_point, float)[:2]
    lo, hi = float(np.min(corners @ across)), float(np.max(corners @ across))
    sign = 1.0 if lo + hi >= 0 else -1.0
    near = lo if sign > 0 else -hi
    return sign, float(np.clip(_HAND_HALF + _CLEAR - near, *_SHIFT))


def set_aside(p: ScriptedPilot, names: list[str], pull: NDArray, end_along: float, axis_point: NDArray) -> Skill:
    """Carry each of ``names`` (two at most) out of the pull's way: along ``pull`` beyond
    ``end_along``, else sideways away from the drawer's axis (through ``axis_point``). Returns
    whether one was moved; one that cannot be grasped or set down is left (the pull may still pass)."""
    moved = False
    for name in names[:2]:
        try:
            region = yield from detect(p, name)
            held = yield from grasp(p, name, p.config.max_grasp_seeds, region)
            yield from _carry(p, name, region, held, pull, end_along, axis_point)
            moved = True
        except SkillFailed:
            yield ("open_gripper", {}, f"could not carry the {name} aside: let go")
            yield from lift(p, 0.05)
    return moved


def _carry(p: ScriptedPilot, name: str, region: dict, held: dict, pull, end_along: float, axis_point) -> Skill:
    table = yield from detect(p, "table")
    hang = tcp(p)[2] - float(held["box"][0][2])
    release_z = float(table["top_z"]) + hang + p.config.release_gap_m
    fb = yield ("locate_point", {"query": name}, f"anchor on the {name}")
    if not fb.ok:
        raise SkillFailed(fb.message)
    point_id, anchor = fb.data["point_id"], np.asarray(fb.data["position"], float)
    start = np.asarray(region["centroid"], float)
    across = np.array([-pull[1], pull[0], 0.0])
    out = shift_out(region["box"], pull, end_along)
    sign, side = shift_side(region["box"], pull, axis_point)
    moves = sorted([(out, out * pull), (side, side * sign * across)], key=lambda m: m[0])
    spots = [start + d for _, d in moves] + [start + 0.5 * (moves[0][1] + moves[1][1])]
    for spot in spots:
        goal = np.array([spot[0], spot[1], release_z + 0.05])
        off = [round(float(v), 4) for v in goal - anchor]
        fb = yield ("preview_pose", {"point_id": point_id, "offset_xyz_m": off}, f"rehearse carrying the {name} aside")
        if fb.ok and fb.data.get("feasible"):
            break
    else:
        raise SkillFailed(f"no spot out of the drawer's way for the {name}")
    yield ("execute_action", {"action_id": fb.data["action_id"]}, f"carry the {name} out of the drawer's way")
    yield from move_to(p, [*tcp(p)[:2], release_z], "vertical", "lower onto the table")
    yield ("open_gripper", {}, f"release the {name}")
    yield from lift(p, 0.06)
