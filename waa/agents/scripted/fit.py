"""Turning a held object so that it fits a slot (a caddy's narrow compartment).

A top-down pinch closes the fingers across the object's thinnest side, so the held object's
footprint is short along the hand's closing direction and long across it. A slot whose box is
much narrower one way than the other takes the object only when that short side lies along its
narrow side: the hand is turned about the vertical until its closing direction does.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

#: A slot narrower than this fraction of its length has a long axis the held object must follow.
ELONGATED = 0.75

#: Extra heights (m) above the release point at which a turned hand is rehearsed.
FIT_HEIGHTS = (0.05, 0.09)

#: Release poses (m, beside where the walls stopped the lowering) rehearsed in a slot.
NUDGES = ((0.0, 0.003), (0.0, -0.003), (0.003, 0.0), (-0.003, 0.0), (0.0, 0.006), (0.0, -0.006))

#: Shifts across the slot's narrow side (multiples of ``SHIFT_M``) tried at the lowest height.
SHIFTS, SHIFT_M = (0, 1, -1, 2, -2), 0.012


def closing_yaw_deg(hand_quat_xyzw) -> float:
    """The angle (deg) of the hand's closing direction (tool +X) in the base x-y plane."""
    closing = Rotation.from_quat(hand_quat_xyzw).as_matrix()[:, 0]
    return float(np.degrees(np.arctan2(closing[1], closing[0])))


def _wrap(deg: float) -> float:
    return float((deg + 180.0) % 360.0 - 180.0)


def fitting_yaws(hand_quat_xyzw, slot_box) -> list[float]:
    """Hand turns (deg about the base vertical) that put the closing direction along the slot's
    narrow side, the smaller turn first; empty when the slot is about as wide as it is long."""
    lo, hi = np.asarray(slot_box, float)[:, :2]
    ext = hi - lo
    if ext.min() > ELONGATED * ext.max():
        return []
    narrow = 0.0 if ext[0] < ext[1] else 90.0
    turn = _wrap(narrow - closing_yaw_deg(hand_quat_xyzw))
    turns = sorted({round(_wrap(turn), 1), round(_wrap(turn + 180.0), 1)}, key=abs)
    return turns


def square_tries(hand_quat_xyzw, slot_box) -> list[tuple]:
    """``(extra height, hand yaw, (0, 0))`` tries for a slot about as wide as it is long, after the
    usual ones: the closing direction along either side of it (a turned object's diagonal may not
    fit between its walls), the smaller turn first."""
    if fitting_yaws(hand_quat_xyzw, slot_box):
        return []
    now = closing_yaw_deg(hand_quat_xyzw)
    turns = sorted({round(_wrap(a - now), 1) for a in (0.0, 90.0, 180.0, -90.0)}, key=abs)
    return [(h, y, (0.0, 0.0)) for y in turns for h in FIT_HEIGHTS]


def slot_tries(hand_quat_xyzw, slot_box) -> list[tuple]:
    """``(extra height, hand yaw, (dx, dy))`` transport tries for a slot, before the usual ones: each
    fitting turn just above the slot, centred and then shifted across its narrow side (its visible
    points, hence its anchor, lie towards the walls the camera sees), then higher, centred."""
    lo, hi = np.asarray(slot_box, float)[:, :2]
    across = np.array([1.0, 0.0]) if (hi - lo)[0] < (hi - lo)[1] else np.array([0.0, 1.0])
    out: list[tuple] = []
    for yaw in fitting_yaws(hand_quat_xyzw, slot_box):
        out += [(FIT_HEIGHTS[0], yaw, tuple(k * SHIFT_M * across)) for k in SHIFTS]
        out += [(h, yaw, (0.0, 0.0)) for h in FIT_HEIGHTS[1:]]
    return out
