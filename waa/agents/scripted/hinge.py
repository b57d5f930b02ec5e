"""Scripted skills for a hinged door (a microwave's): swing it along its arc with the fingertips.

Same contract as :mod:`~waa.agents.scripted.skills`. The door's geometry comes from two
detections: the door itself (the body's instance whose name says ``door``) and the body's top
side, which the door never covers. From their boxes: the front normal (the axis along which the
door stands furthest out of the top's footprint), the hinge side (the door sits towards it),
the hinge line and roughly how far the door is open (:func:`door_frame`).

The door is a radial line about a vertical hinge, so closed fingertips moving on a circle round
the hinge carry it along whatever its exact angle, like the knob's lever
(:mod:`~waa.agents.scripted.knob`): closing pushes its outer face from a start found outside it;
opening first pulls the handle a little by a grasp and then pushes the inner face from a start
found inside the gap. A sweep ends when two drags stall (the door met its frame or its stop).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.agents.scripted import sim_data
from waa.agents.scripted.articulated import allow_contact, frame_quat, located_point, preview_at
from waa.agents.scripted.drags import best_drag
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, tcp

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

_THICK = 0.03  # door slab and handle, along the door's normal (m); only shapes the angle estimate


@dataclass(frozen=True)
class DoorFrame:
    """A hinged door in the base frame: ``hinge`` (a point of the vertical hinge line, at the door's
    mid height), ``closed`` (unit, from the hinge along the shut door), ``normal`` (unit, out of the
    shut door's front), ``angle`` (rad, opening from ``closed`` towards ``normal``, rough), ``length``
    (hinge to free edge, m) and ``top`` (the door's top height)."""

    hinge: NDArray[np.float64]
    closed: NDArray[np.float64]
    normal: NDArray[np.float64]
    angle: float
    length: float
    top: float

    def point(self, angle: float, radius: float, z: float) -> NDArray[np.float64]:
        """The point at ``radius`` from the hinge line along the door opened by ``angle``, at height ``z``."""
        d = np.cos(angle) * self.closed + np.sin(angle) * self.normal
        return np.array([*(self.hinge[:2] + radius * d[:2]), z])

    def angle_of(self, point: ArrayLike) -> float:
        """Opening angle (rad) of the ray from the hinge line through ``point``."""
        r = np.asarray(point, float)[:2] - self.hinge[:2]
        return float(np.arctan2(r @ self.normal[:2], r @ self.closed[:2]))


def door_frame(door_box: ArrayLike, door_centroid: ArrayLike, top_box: ArrayLike) -> DoorFrame:
    """The door's hinge, axes and rough opening from the boxes of the door and of the body's top.

    Raises:
        ValueError: The boxes are not ``(2, 3)`` min/max corners.
    """
    db, tb = np.asarray(door_box, float), np.asarray(top_box, float)
    if db.shape != (2, 3) or tb.shape != (2, 3):
        raise ValueError(f"boxes must be (2, 3) min/max corners, got {db.shape} and {tb.shape}")
    centre, half = 0.5 * (tb[0] + tb[1]), np.maximum(0.5 * (tb[1] - tb[0]), 1e-3)
    rel = (np.asarray(door_centroid, float) - centre)[:2] / half[:2]
    k = int(np.argmax(np.abs(rel)))  # the front axis: the door stands out of the top's footprint along it
    j = 1 - k
    sign_n = 1.0 if rel[k] > 0 else -1.0
    side = 1.0 if 0.5 * (db[0, j] + db[1, j]) > centre[j] else -1.0  # the hinge side: the door sits towards it
    ext = db[1, :2] - db[0, :2]
    shut = ext[k] < ext[j]
    hinge = np.zeros(3)
    hinge[k] = db[0, k] if sign_n > 0 else db[1, k]  # the door's side towards the body
    # shut: the hinge is the door's far end on its side. Open: a box cannot tell a door short of
    # the perpendicular from one past it; read it as past it (hinge at the door's edge towards the
    # body's middle, angle above 90 deg), so a sweep shutting it starts outside it either way.
    far, near = (db[1, j], db[0, j]) if side > 0 else (db[0, j], db[1, j])
    hinge[j] = far if shut else near
    hinge[2] = 0.5 * (db[0, 2] + db[1, 2])
    closed, normal = np.zeros(3), np.zeros(3)
    closed[j], normal[k] = -side, sign_n
    if shut:
        angle = float(np.arctan2(max(ext[k] - 2 * _THICK, 0.0), ext[j]))
        length = float(ext[j])
    else:
        angle = float(np.pi - np.arctan2(ext[k], max(ext[j] - _THICK, 1e-3)))
        length = float(np.hypot(ext[k], max(ext[j] - _THICK, 0.0)))
    return DoorFrame(hinge, closed, normal, angle, length, float(db[1, 2]))


def _door(p: ScriptedPilot, noun: str) -> Skill:
    """Detect the body, its door (the instance named ``door``) and its top; returns (door region, frame)."""
    body = yield from detect(p, noun)
    labels = [i["label"] for i in sim_data.instances(body)]
    door_label = next((lb for lb in labels if "door" in lb.rsplit("/", 1)[-1]), None)
    if door_label is None:
        raise SkillFailed(f"the {noun} has no part named as a door (parts: {', '.join(labels) or 'none'})")
    door = yield from detect(p, door_label)
    top = yield from detect(p, f"top side of the {noun}")
    if sim_data.label(top) == sim_data.label(door):
        raise SkillFailed(f"the top side of the {noun} grounded on its door")
    return door, door_frame(door["box"], door["centroid"], top["box"])


def _sweep(p: ScriptedPilot, f: DoorFrame, sign: float, until: float, why: str, max_drags: int = 18) -> Skill:
    """Move the TCP round the hinge line in the sense ``sign`` (+1 opening) until its angle passes
    ``until``; two stalled drags end it. Returns the angle swept (rad)."""
    start = f.angle_of(tcp(p))
    radius = float(np.linalg.norm(tcp(p)[:2] - f.hinge[:2]))
    stalls = 0
    for _ in range(max_drags):
        a = f.angle_of(tcp(p))
        if sign * (a - until) >= 0:
            break
        step = min(0.028, radius * abs(until - a) + 0.004)
        goal = f.point(a + sign * step / radius, radius, tcp(p)[2])
        rest = goal - tcp(p)
        rest[2] = 0.0
        found = best_drag(p.view.canvas, p.view.profile, tcp(p), rest, "horizontal", max_len=0.029)
        if found is None:
            break
        args, part = found
        before = tcp(p)
        fb = yield ("move_tcp_delta", args, why)
        moved = float(np.linalg.norm(tcp(p) - before))
        if not fb.ok or moved < max(0.25 * float(np.linalg.norm(part)), 0.003):
            stalls += 1
            if stalls >= 2:
                break
        else:
            stalls = 0
    return sign * (f.angle_of(tcp(p)) - start)


def _start(p: ScriptedPilot, f: DoorFrame, point_id: str, anchor, angles, radius: float, why: str) -> Skill:
    """Rehearse fingertip starts at ``angles`` (in order) and go to the first feasible one."""
    quat = None
    for a in angles:
        radial = f.point(a, 1.0, 0.0) - f.point(a, 0.0, 0.0)
        quat = frame_quat([0.0, 0.0, -1.0], radial)  # fingers side by side along the door: a narrow push
        for z in (f.top - 0.016, f.top - 0.024):  # the hand's body just above the door's top
            action = yield from preview_at(p, point_id, anchor, f.point(a, radius, z), quat, why)
            if action is not None:
                fb = yield ("execute_action", {"action_id": action}, why.replace("rehearse ", ""))
                if fb.ok:
                    return a
    return None


def close_door(p: ScriptedPilot, noun: str) -> Skill:
    """Push the ``noun``'s hinged door shut with the fingertips on its outer face."""
    door, f = yield from _door(p, noun)
    if f.angle < np.radians(3):
        return 0.0  # already shut
    yield from allow_contact(p, door, f"{noun} door")
    point_id, anchor = yield from located_point(p, sim_data.label(door))
    yield ("close_gripper", {}, "fingers together to push the door")
    radius = 0.65 * f.length
    # from far outside the door inwards: the first free start lies outside it (those between the
    # door and its frame are free too, so the order matters)
    # (an open door's box reads the same at ``angle`` and at 180 deg less: stay beyond both)
    lo = min(f.angle, np.pi - f.angle) if f.angle > np.pi / 2 else f.angle
    angles = [a for a in np.radians(np.arange(170, 0, -10)) if lo + np.radians(10) < a < f.angle + np.radians(35)]
    a0 = yield from _start(p, f, point_id, anchor, angles, radius, "rehearse the fingertips outside the door")
    if a0 is None:
        raise SkillFailed(f"no free start outside the {noun} door within reach")
    yield from _sweep(p, f, -1.0, np.radians(-25), f"push the {noun} door shut", max_drags=30)
    yield from lift(p, 0.06)
    yield ("open_gripper", {}, "reopen")
    _, after = yield from _door(p, noun)
    if after.angle > np.radians(3):
        raise SkillFailed(f"the {noun} door still stands open (~{np.degrees(after.angle):.0f} deg by its box)")
    return a0


def open_door(p: ScriptedPilot, noun: str, goal: float = np.radians(95)) -> Skill:
    """Pull the ``noun``'s door ajar by a grasp of its handle, then push its inner face round to ``goal``."""
    door, f = yield from _door(p, noun)
    if f.angle < np.radians(12):
        yield from _pull_ajar(p, noun, door, f)
        door, f = yield from _door(p, noun)
    if f.angle < np.radians(8):
        raise SkillFailed(f"the {noun} door did not come ajar (~{np.degrees(f.angle):.0f} deg by its box)")
    yield from allow_contact(p, door, f"{noun} door")
    point_id, anchor = yield from located_point(p, sim_data.label(door))
    yield ("close_gripper", {}, "fingers together to push the door")
    radius = 0.8 * f.length
    angles = [a for a in np.radians(np.arange(60, 0, -4)) if a < f.angle - np.radians(4)]
    a0 = yield from _start(p, f, point_id, anchor, angles, radius, "rehearse the fingertips inside the door")
    if a0 is None:
        raise SkillFailed(f"no free start between the {noun} door and its frame")
    swept = yield from _sweep(p, f, 1.0, goal, f"push the {noun} door open", max_drags=24)
    reached = f.angle_of(tcp(p))  # the fingertips pushed the inner face: the door stands at least this open
    yield from lift(p, 0.06)
    yield ("open_gripper", {}, "reopen")
    if reached < goal - np.radians(15):
        raise SkillFailed(f"the fingertips carried the {noun} door only to {np.degrees(reached):.0f} deg")
    return swept


def _pull_ajar(p: ScriptedPilot, noun: str, door: dict, f: DoorFrame, travel: float = 0.1) -> Skill:
    """Grip the shut door's handle and pull it round the hinge by ``travel`` (m of arc at the grip).

    The handle stands out of the door's front near its free edge: the pads close across it with the
    hand pointing into the door, its outermost face taken from the door's box (the handle is what
    stands furthest out), a few lateral offsets from the free edge rehearsed in turn."""
    box = np.asarray(door["box"], float)
    corners = np.array([[x, y] for x in box[:, 0] for y in box[:, 1]])
    outer = float(np.max(corners @ f.normal[:2]))  # the handle's front
    yield ("open_gripper", {}, "fingers apart to take the handle")
    yield from allow_contact(p, door, f"{noun} door")  # (after opening: opening the fingers clears it)
    point_id, anchor = yield from located_point(p, sim_data.label(door))
    tried = []
    for inset in (0.025, 0.035, 0.015, 0.045):
        free = f.point(0.0, f.length - inset, f.hinge[2])
        grip = free + (outer - 0.006 - float(free[:2] @ f.normal[:2])) * f.normal
        for closing in (f.closed, -f.closed):
            quat = frame_quat(-f.normal, closing)
            action = yield from preview_at(p, point_id, anchor, grip, quat, f"rehearse taking the {noun} door handle")
            if action is None:
                continue
            ex = yield ("execute_action", {"action_id": action}, f"fingers round the {noun} door handle")
            if not ex.ok:
                tried.append(f"{inset * 100:.1f} cm in: {ex.message}")
                break
            cl = yield ("close_gripper", {}, f"grip the {noun} door handle")
            if cl.data.get("empty"):
                tried.append(f"{inset * 100:.1f} cm in: the fingers closed on nothing")
                yield ("open_gripper", {}, "missed: reopen")
                yield from _away(p, 0.05 * f.normal[:2])
                break
            radius = float(np.linalg.norm(tcp(p)[:2] - f.hinge[:2]))
            until = f.angle_of(tcp(p)) + travel / radius
            made = yield from _sweep(p, f, 1.0, until, f"pull the {noun} door ajar", 6)
            yield ("open_gripper", {}, "let go of the handle")
            yield from allow_contact(p, door, f"{noun} door")  # backing off may graze it
            a = f.angle_of(tcp(p))
            out = -np.sin(a) * f.closed + np.cos(a) * f.normal  # the ajar door's outward normal
            yield from _away(p, 0.05 * out[:2])
            yield from lift(p, 0.08)
            return made
    raise SkillFailed(f"no grip of the {noun} door handle held ({'; '.join(tried) or 'none feasible'})")


def _away(p: ScriptedPilot, delta_xy) -> Skill:
    found = best_drag(p.view.canvas, p.view.profile, tcp(p), [*delta_xy, 0.0], "horizontal", max_len=0.029)
    if found is not None:
        yield ("move_tcp_delta", found[0], "back off the handle")
