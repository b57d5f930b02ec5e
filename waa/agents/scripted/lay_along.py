"""Laying a long held object along a narrow goal region (a bottle into a wine rack's cradle).

A bottle picked up by its neck hangs straight down from the hand. Set upright on a rack it
stands on the cradle's bars and tips over when let go; the rack's goal region is a long, narrow
strip along its cradle, which takes the bottle lying along it. So the hand is tilted about the
horizontal axis across the strip until the held object points along the strip (down-slanted,
its far end away from the robot first), its middle carried over the strip's middle (a
centimetre inwards, towards the target's middle), lowered until it rests there, and let go.

The strip is the target's goal region as ``detect_region`` finds it (``top region of the X``);
nothing here knows racks or bottles: a region at least ``ELONGATION`` times as long as it is
wide and no wider than ``MAX_WIDTH``, and a held object hanging at least ``MIN_HANG`` below
the hand, are what make this strategy apply.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial.transform import Rotation

from waa.agents.scripted import sim_data
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, lower_to, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

#: A held object reaching this far (m) below the hand is long enough to lie along a strip.
MIN_HANG = 0.09
#: A goal region this many times as long as wide, and at most this wide (m), is a strip.
ELONGATION, MAX_WIDTH = 3.0, 0.05
#: (tilt from hanging down (deg), turn about the vertical (deg)) rehearsed in order.
TILTS = ((60.0, 0.0), (45.0, 0.0), (60.0, 25.0), (60.0, -25.0), (75.0, 0.0), (45.0, 25.0), (45.0, -25.0))
#: Heights (m) of the held object's middle above the strip at the carry, lower first.
RISES = (0.11, 0.14)
#: How far (m) inside the strip, towards the target's middle, the held object's middle is aimed:
#: the strip is the goal's edge along the cradle, and what is let go onto it settles inwards.
INWARD = 0.01


class NotLaid(SkillFailed):
    """The strategy does not apply or found no feasible carry; nothing moved."""


def strip_axis(box) -> np.ndarray | None:
    """The horizontal unit axis along a box that is a strip (see module doc), else ``None``."""
    lo, hi = np.asarray(box, float)
    ext = (hi - lo)[:2]
    long_i = int(np.argmax(ext))
    if ext[long_i] < ELONGATION * ext[1 - long_i] or ext[1 - long_i] > MAX_WIDTH:
        return None
    axis = np.zeros(3)
    axis[long_i] = 1.0
    return axis


def tilted(hand_quat_xyzw, along: np.ndarray, tilt_deg: float, turn_deg: float) -> Rotation:
    """The hand tilted ``tilt_deg`` from pointing down towards ``along`` (a horizontal unit vector),
    then turned ``turn_deg`` about the vertical."""
    R0 = Rotation.from_quat(hand_quat_xyzw)
    down = R0.as_matrix()[:, 2]
    k = np.cross(down, along)
    k = k / np.linalg.norm(k)
    return Rotation.from_euler("z", turn_deg, degrees=True) * Rotation.from_rotvec(np.radians(tilt_deg) * k) * R0


def lay_along(p: ScriptedPilot, held_query: str, target_query: str, held: dict) -> Skill:
    """Lay the held object along the target's goal strip; raises :class:`NotLaid` (nothing moved)
    when the target has no strip, the object is not long, or no tilted carry over the strip is
    feasible, and :class:`SkillFailed` when the carry ran but did not arrive."""
    if p.hand_quat is None or tcp(p)[2] - held["box"][0][2] < MIN_HANG:
        raise NotLaid(f"the {held_query} is not held hanging from one end")
    query = f"top region of the {target_query}"
    fb = yield ("detect_region", {"query": query}, f"find the {query}")
    if not fb.ok or "region" not in (fb.data.get("kind", ""), *sim_data.label(fb.data).split("_")):
        raise NotLaid(f"the {target_query} has no goal region to lay the {held_query} along")
    axis = strip_axis(fb.data["box"])
    if axis is None:
        raise NotLaid(f"the {query} is not a narrow strip")
    region, centre = sim_data.label(fb.data), np.asarray(fb.data["centroid"], float)
    try:
        body = yield from detect(p, target_query)
    except SkillFailed as e:
        raise NotLaid(str(e)) from e
    if not region.startswith(f"{sim_data.label(body)}_"):  # the words found another fixture's region
        raise NotLaid(f"the {query} found {region}, not a region of {sim_data.label(body) or None}")
    across = np.array([-axis[1], axis[0], 0.0])
    side = float(np.dot(np.asarray(body["centroid"], float) - centre, across))
    centre = centre + INWARD * np.sign(side) * across
    along = axis if float(np.dot(axis[:2], centre[:2])) >= 0 else -axis  # its far end away from the robot
    fb = yield ("locate_point", {"query": query}, f"anchor on the {query}")
    if not fb.ok:
        raise NotLaid(f"could not locate the {query}: {fb.message}")
    anchor, point_id = np.asarray(fb.data["position"], float), fb.data["point_id"]
    reach = np.asarray(held["centroid"], float) - tcp(p)  # the held object's middle, seen from the hand
    R0 = Rotation.from_quat(p.hand_quat)
    for rise in RISES:
        for tilt, turn in TILTS:
            R = tilted(p.hand_quat, along, tilt, turn)
            goal = np.array([centre[0], centre[1], anchor[2] + rise]) - (R * R0.inv()).apply(reach)
            args = {
                "point_id": point_id,
                "offset_xyz_m": [round(float(v), 4) for v in goal - anchor],
                "quaternion_xyzw": [round(float(v), 5) for v in R.as_quat()],
            }
            why = f"rehearse laying the {held_query} along the {query}, tilted {tilt:.0f} deg, turned {turn:+.0f} deg"
            fb = yield ("preview_pose", args, why)
            if fb.ok and fb.data.get("feasible"):
                break
        else:
            continue
        break
    else:
        raise NotLaid(f"no feasible tilted carry over the {query}")
    fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, f"carry the {held_query} over the {query}")
    if not fb.ok:
        raise SkillFailed(f"the tilted carry over the {query} did not arrive: {fb.message}")
    yield from lower_to(p, tcp(p)[2] - rise, f"lower the {held_query} into the {query} until it rests there")
    yield ("open_gripper", {}, f"release the {held_query}")
    yield from lift(p, 0.06)
    return True
