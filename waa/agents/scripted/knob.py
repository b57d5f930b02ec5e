"""Scripted skill for a stove knob: sweep the closed fingertips round its vertical axis.

Same contract as :mod:`~waa.agents.scripted.skills`. The lever crosses the whole dial, so a
sweep in the turning sense at lever height meets it wherever it points and carries it along
(right-handed about +Z = counter-clockwise from above = "on").
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.agents.scripted.articulated import DOWN_QUAT, allow_contact, located_point, preview_at, unit_vector
from waa.agents.scripted.drags import drag_for
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot


def sweep_sign(turn_on: bool) -> float:
    """Rotation sense about +Z that turns the knob on (+1: counter-clockwise from above)."""
    return 1.0 if turn_on else -1.0


def arc_points(centre: ArrayLike, radius: float, start: float, sweep: float, step: float) -> list[NDArray]:
    """Points on a horizontal circle from angle ``start`` through ``sweep`` (rad, signed), at most
    ``step`` rad apart (the start excluded)."""
    if radius <= 0 or step <= 0:
        raise ValueError("radius and step must be positive")
    c = np.asarray(centre, float)
    n = max(1, int(np.ceil(abs(sweep) / step)))
    angles = start + sweep * np.arange(1, n + 1) / n
    return [c + radius * np.array([np.cos(a), np.sin(a), 0.0]) for a in angles]


def tangent_step(centre: ArrayLike, tcp_pos: ArrayLike, radius: float, sign: float, length: float) -> NDArray:
    """Horizontal displacement moving ``tcp_pos`` about ``centre`` in the sense ``sign`` (+1:
    counter-clockwise from above) by ``length``, pulled back onto the circle of ``radius``."""
    r = np.asarray(tcp_pos, float)[:2] - np.asarray(centre, float)[:2]
    u = unit_vector(r, "TCP offset from the knob axis")
    t = sign * np.array([-u[1], u[0]])
    d = length * t + (radius - float(np.linalg.norm(r))) * u
    return np.array([d[0], d[1], 0.0])


def _angle_about(centre: NDArray, point: NDArray) -> float:
    r = np.asarray(point, float)[:2] - centre[:2]
    return float(np.arctan2(r[1], r[0]))


def turn_knob(
    p: ScriptedPilot,
    query: str,
    turn_on: bool,
    radius: float = 0.035,
    height: float = 0.037,
    n_probe: int = 8,
    max_drags: int = 16,
) -> Skill:
    """Push the knob's lever round its vertical axis with the closed fingertips.

    A start beside the lever is found by rehearsal: poses at lever height are probed
    around the axis, stepping backwards (against the turning sense) from the robot's
    side until one is collision-free, so the lever lies just ahead. The fingertips then
    move tangentially; a drag the knob's resistance stops early is a push on the lever,
    and pushing goes on until the fingertips have carried it ``turn`` rad (on: well past
    the on threshold; off: into the stop below zero).
    """
    region = yield from detect(p, query)
    box = np.asarray(region["box"], float)
    centre = np.array([*(0.5 * (box[0, :2] + box[1, :2])), box[0, 2] + height])
    yield from allow_contact(p, region, query)
    point_id, anchor = yield from located_point(p, query)
    yield ("close_gripper", {}, "fingers together to push the lever")
    sign = sweep_sign(turn_on)
    action, start = None, np.pi
    for k in range(n_probe):
        start = np.pi - sign * k * (2 * np.pi / n_probe)
        goal = centre + radius * np.array([np.cos(start), np.sin(start), 0.0])
        action = yield from preview_at(p, point_id, anchor, goal, DOWN_QUAT, "rehearse a start beside the lever")
        if action is not None:
            break
    if action is None:
        raise SkillFailed(f"no free spot beside the lever of '{query}'")
    fb = yield ("execute_action", {"action_id": action}, "fingertips beside the lever")
    if not fb.ok:
        raise SkillFailed(f"could not reach the {query}: {fb.message}")
    # on: well past the on threshold; off: all the way into the stop at zero (it may stand anywhere
    # up to 2.1 rad on, and only the last few milliradians before the stop count as off), so an off
    # sweep goes on until the lever stops the fingertips
    turn = 1.0 if turn_on else 2.2
    contact_at, carried, refused, held = None, 0.0, 0, 0
    for _ in range(max_drags):
        before = _angle_about(centre, tcp(p))
        d = tangent_step(centre, tcp(p), radius, sign, 0.025)
        fb = yield ("move_tcp_delta", _drag_args(p, d), f"push the lever {'on' if turn_on else 'off'}")
        refused = 0 if fb.ok else refused + 1
        if refused >= 2:  # the same drag refused again: the arm cannot go on round this circle
            break
        ex = (fb.data or {}).get("execution") or {}
        moved = sign * float(np.angle(np.exp(1j * (_angle_about(centre, tcp(p)) - before))))
        if contact_at is None and (ex.get("stopped_early") or not fb.ok):
            contact_at = before
        if contact_at is not None:
            carried += max(moved, 0.0)
            if carried >= turn:
                break
            held = held + 1 if moved < 0.05 else 0
            if not turn_on and held >= 2:  # the lever against its stop: off
                break
    yield from lift(p, 0.06)
    yield ("open_gripper", {}, "reopen")
    if contact_at is None:
        raise SkillFailed(f"the fingertips never met the lever of '{query}'")
    if turn_on and carried < 0.5 * turn:
        raise SkillFailed(f"the lever of '{query}' was carried only {carried:.2f} rad of {turn:.2f}")
    if not turn_on and held < 2:
        raise SkillFailed(f"the lever of '{query}' was carried {carried:.2f} rad but never came to its stop")
    return carried


def _drag_args(p: ScriptedPilot, delta) -> dict:
    args = drag_for(p.view.canvas, p.view.profile, tcp(p), delta, "horizontal")
    if args is None:
        raise SkillFailed("no Contact view shows the lever push")
    return args
