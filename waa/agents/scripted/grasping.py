"""The scripted grasp: rehearse the proposed candidates until one holds the object.

Same contract as :mod:`~waa.agents.scripted.skills`. Two kinds of refused candidate get one
more try each, planned to a pose above the grasp and then lowered straight down: one whose
fingertips merely graze the table (a flat box) is tried a few millimetres higher, and one
refused at its pre-pose (the approach's start meets something overhead, such as a cabinet's
upper drawers beside the object) is approached from closer above. A grasped object whose lift
is refused because it touches a neighbour is slid away from it first.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from waa.agents.scripted import sim_data
from waa.agents.scripted.refusals import blockers, contacts, free_part, grazes_table, held_touches, prepose_refused
from waa.agents.scripted.skills import Skill, SkillFailed, detect, lift, lift_answer, move, move_to

if TYPE_CHECKING:
    from waa.agents.scripted.pilot import ScriptedPilot

#: Margin (m) added to a table graze's depth when a candidate is raised clear of it: past the
#: rehearsal's 3 mm clearance, with 1 mm to spare.
CLEAR_MARGIN = 0.004
#: How far (m) a just-grasped object is slid away from a neighbour that keeps it from being lifted.
SLIDE_FREE = 0.02
#: The lowest lift (m) that still tells a held object from one left on the table (it rises 2 cm).
LOWEST_LIFT = 0.025
#: Height (m) above the grasp a candidate is planned to before it is lowered: the usual one, and
#: the closer one for a candidate whose pre-pose was refused (the grasp approach is 6 cm).
ABOVE, CLOSE_ABOVE = 0.06, 0.03


def _rehearsed(p: ScriptedPilot, seed: dict, blocked_by: str, retry: dict[str, list]) -> Skill:
    """Rehearse a grasp candidate and move there; returns its hand orientation, or ``None``.
    A refusal worth another try is noted in ``retry`` (``table``: a graze, with its depth;
    ``prepose``: refused at the approach's start)."""
    if p.fingers_closed:  # (a push or a hook closed them): closed fingers would land on the object
        yield ("open_gripper", {}, "open the fingers for the grasp")
    fb = yield ("preview_grasp", {"seed_id": seed["seed_id"]}, f"rehearse {seed['seed_id']}")
    if not fb.ok or not fb.data.get("feasible"):
        listed = contacts(fb)
        p.grasp_blockers.extend(blockers(listed, blocked_by))
        graze = grazes_table(listed)
        if graze is not None:
            retry["table"].append({**seed, "graze_m": graze})
        elif prepose_refused(fb):
            retry["prepose"].append(seed)
        return None
    quat = fb.data.get("quaternion_xyzw")
    fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, "move to the grasp")
    if not fb.ok:
        yield ("open_gripper", {}, "reset after a failed approach")
        yield from lift(p, 0.05)
        return None
    return quat


def _from_above(p: ScriptedPilot, query: str, seed: dict, rise: float, above: float, why: str) -> Skill:
    """A candidate ``rise`` higher than proposed, planned to a pose ``above`` over it, then lowered
    straight down; returns its hand orientation, or ``None``."""
    fb = yield ("locate_point", {"query": query}, f"anchor on the {query}")
    if not fb.ok:
        return None
    anchor = np.asarray(fb.data["position"], float)
    goal = np.asarray(seed["position"], float) + [0.0, 0.0, rise]
    quat = [round(float(v), 5) for v in seed["quaternion_xyzw"]]
    off = [round(float(v), 4) for v in goal + [0.0, 0.0, above] - anchor]
    fb = yield (
        "preview_pose",
        {"point_id": fb.data["point_id"], "offset_xyz_m": off, "quaternion_xyzw": quat},
        f"rehearse {seed['seed_id']} {why}",
    )
    if not fb.ok or not fb.data.get("feasible"):
        return None
    fb = yield ("execute_action", {"action_id": fb.data["action_id"]}, f"above {seed['seed_id']}")
    if not fb.ok:
        return None
    ok = yield from move_to(p, goal, "vertical", f"down to the {query}", tol=0.003)
    return quat if ok else None


def _retried(p: ScriptedPilot, query: str, retry: dict[str, list]) -> Skill:
    """The next one-off retry of a refused candidate, the first of its kind (its kind's list is
    emptied: each kind is retried once); ``False`` when none is left."""
    if retry["table"]:
        seed = retry["table"][0]
        retry["table"].clear()
        rise = CLEAR_MARGIN + seed["graze_m"]
        why = f"{rise * 1000:.0f} mm higher, from above (its fingertips grazed the table)"
        return (yield from _from_above(p, query, seed, rise, ABOVE, why))
    if retry["prepose"]:
        seed = retry["prepose"][0]
        retry["prepose"].clear()
        why = f"from {CLOSE_ABOVE * 100:.0f} cm above (its approach was refused where it starts)"
        return (yield from _from_above(p, query, seed, 0.0, CLOSE_ABOVE, why))
    return False


def _lift_held(p: ScriptedPilot, query: str, height: float = 0.08) -> Skill:
    """Lift a just-grasped object ``height``. When the lift is refused because the held object
    touches a neighbour (its edge under a bowl's rim), it is slid ``SLIDE_FREE`` along the table
    away from that neighbour's centre first, then lifted again; when the hand meets something
    overhead part of the way up (a cabinet's upper drawers), it is lifted as far as was free
    (at least ``LOWEST_LIFT``: a planned transport goes on from there)."""
    fb = yield from lift_answer(p, height)
    if fb is None or fb.ok:
        return fb is not None
    touched = held_touches(contacts(fb))
    if touched:
        here = yield from detect(p, query)
        other = yield from detect(p, touched[0])
        away = np.asarray(here["centroid"], float)[:2] - np.asarray(other["centroid"], float)[:2]
        n = float(np.linalg.norm(away))
        if n < 1e-3:
            return False
        yield from move(p, [*(away / n * SLIDE_FREE), 0.0], "horizontal", f"slide the {query} away from {touched[0]}")
        fb = yield from lift_answer(p, height)
        if fb is None or fb.ok:
            return fb is not None
    part = free_part(fb) * height
    return part >= LOWEST_LIFT and (yield from lift(p, part))


def grasp(p: ScriptedPilot, query: str, max_seeds: int = 4, region: dict | None = None, rounds: int = 3) -> Skill:
    """Try the grasp candidates of ``query`` (detected now unless ``region`` is its fresh
    detection) until one holds, and lift it. Returns the held object's region data.

    A grasp that closes on nothing is followed by a fresh detection: when the object has
    moved (the approach bumped it, or it was settling), the candidates are proposed anew
    from where it lies now, up to ``rounds`` times. After the candidates come the one-off
    retries of the module docstring."""
    if region is None:
        region = yield from detect(p, query)
    for _ in range(rounds):
        fb = yield ("propose_grasps", {"region_id": region["region_id"]}, f"grasp candidates for the {query}")
        if not fb.ok:
            raise SkillFailed(f"no grasp for '{query}': {fb.message}")
        moved, seeds = None, fb.data["seeds"][:max_seeds]
        retry: dict[str, list] = {"table": [], "prepose": []}
        k = 0
        while True:
            if k < len(seeds):
                grasp_quat = yield from _rehearsed(p, seeds[k], sim_data.label(region, query), retry)
                k += 1
            else:
                grasp_quat = yield from _retried(p, query, retry)
                if grasp_quat is False:
                    break
            if grasp_quat is None:
                continue
            fb = yield ("close_gripper", {}, f"close on the {query}")
            if fb.data.get("empty"):
                yield ("open_gripper", {}, "empty grasp: reopen")
                yield from lift(p, 0.05)
                now = yield from detect(p, query)
                if np.linalg.norm(np.subtract(now["centroid"], region["centroid"])) > 0.01:
                    moved = now  # it is elsewhere now: propose from where it lies
                    break
                continue
            yield from _lift_held(p, query)
            p.hand_quat = grasp_quat  # local motions keep it: the orientation the object is held in
            held = yield from detect(p, query)
            rose = max(held["box"][0][2] - region["box"][0][2], held["centroid"][2] - region["centroid"][2])
            if rose < 0.02:  # it stayed on the table (an object held by its edge hangs tilted: its centre rises)
                yield ("open_gripper", {}, f"the {query} did not come up: release and retry")
                continue
            return held
        if moved is None:
            break
        region = moved
    raise SkillFailed(f"no grasp candidate of '{query}' held")
