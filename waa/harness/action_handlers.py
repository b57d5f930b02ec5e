"""Handlers of the proposal and execution tools.

Proposal tools (preview_pose, preview_grasp, discard_action) only rehearse: the robot
stays where it is. Execution tools move it: execute_action runs a pending plan (and
only a feasible, unexpired one), move_tcp_delta turns a drag on the last Canvas into a
bounded TCP displacement, rotate_tcp_delta and the gripper commands act directly.

A drag that lowers a held object may set it down: it is planned with the rest allowance
(:func:`waa.motion.execute.lower_held`), ends where the object comes to rest on what lies
below it, and the feedback names that support ("the held akita black bowl rests on the wooden
tray"; ``rests`` in the data).

Messages name things in words; the simulator's names of contacts and supports are in the data
under :data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY` (in the ``feasibility`` and ``execution``
records and, for a drag, its own).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from waa.harness.text import fmt_vec
from waa.motion.errors import MotionError
from waa.perception.grounding.sim_names import PRIVILEGED_KEY
from waa.tools import Feedback
from waa.workspace.errors import DragError
from waa.workspace.overlays import DragArrow

if TYPE_CHECKING:
    from waa.harness.session import Harness
    from waa.motion.proposal import Proposal


def _register_proposal(h: Harness, p: Proposal, label: str, parent: str) -> Feedback:
    ref = h.references.add("action", p, label=label, parent=parent, turn=h.control.turns + 1)
    f = p.feasibility
    verdict = "feasible" if f.ok else f"NOT executable ({f.reason.value})"
    msg = f"{ref.id}: TCP target {fmt_vec(p.position)} m — {verdict}: {f.message}. The purple preview shows it."
    return Feedback(True, msg, {"action_id": ref.id, "feasible": f.ok, **p.summary()})


def preview_pose(h: Harness, args) -> Feedback:
    point = h.references.get(args.point_id, "point").payload
    target = np.asarray(point.position, float) + np.asarray(args.offset_xyz_m, float)
    try:
        p = h.motion.propose(target, args.quaternion_xyzw)
    except MotionError as e:
        return Feedback.refused(str(e))
    return _register_proposal(h, p, f"pose at {args.point_id}{fmt_vec(args.offset_xyz_m)}", args.point_id)


def preview_grasp(h: Harness, args) -> Feedback:
    ref = h.references.get(args.seed_id, "seed")
    seed = ref.payload
    region = h.references.get(ref.parent, "region").payload if ref.parent in h.references else None
    allowed = _contact_labels(region.label) if region is not None else ()
    try:
        p = h.motion.propose(seed.position, seed.quat_xyzw, h.config.grasp_approach_m, allowed)
    except MotionError as e:
        return Feedback.refused(str(e))
    h.grasp_target = region.label if region is not None else None
    return _register_proposal(h, p, f"grasp {args.seed_id}", args.seed_id)


def discard_action(h: Harness, args) -> Feedback:
    h.references.discard(args.action_id)
    return Feedback(True, f"{args.action_id} discarded; nothing moved")


def execute_action(h: Harness, args) -> Feedback:
    p = h.references.get(args.action_id, "action").payload
    verdict = p.executable()
    if not verdict.ok:
        return Feedback.refused(
            f"{args.action_id} cannot be executed: {verdict.message}. Revise it with preview_pose / "
            "preview_grasp or discard it."
        )
    try:
        report = h.motion.execute(p)
    except MotionError as e:
        return Feedback.refused(str(e))
    h.references.mark_executed(args.action_id)
    return Feedback(report.reached, f"executed {args.action_id}: {report.message}", report.to_dict(), moved_robot=True)


def _contact_labels(label: str) -> tuple[str, ...]:
    """Collision labels a grasp target stands for: a fixture part (``cabinet/top_drawer_handle``)
    has no geoms labelled with its own name, its geoms carry the fixture's label."""
    owner = label.split("/", 1)[0]
    return (label,) if owner == label else (label, owner)


def _allowed(h: Harness) -> tuple[str, ...]:
    return _contact_labels(h.grasp_target) if h.grasp_target else ()


def move_tcp_delta(h: Harness, args) -> Feedback:
    try:
        drag = h.workspace.drag(args.axis, args.end, args.start, h.config.profile)
    except DragError as e:
        return Feedback.refused(f"move_tcp_delta: {e}")
    try:
        rep = h.motion.move_tcp_delta(drag.delta, allowed_contacts=_allowed(h), rest=True)
    except MotionError as e:
        return Feedback.refused(str(e))
    h.last_arrow = DragArrow(tuple(drag.start_xyz), tuple(drag.start_xyz + drag.delta), "drag")
    moved = rep.executed
    msg = (
        f"drag in {drag.panel} ({args.axis}) -> TCP moved {fmt_vec(rep.applied)} m"
        if moved
        else "drag converted but not executed"
    )
    if drag.note:
        msg += f"; {drag.note}"
    if rep.message:
        msg += f"; {rep.message}"
    data = {
        "panel": drag.panel,
        "requested_m": drag.requested.tolist(),
        "delta_m": drag.delta.tolist(),
        "start_kind": drag.start_kind,
        "execution": rep.execution.to_dict() if rep.execution else None,
        "feasibility": rep.feasibility.to_dict(),
        "rests": bool(rep.resting_on),
        PRIVILEGED_KEY: {"resting_on": list(rep.resting_on)},
    }
    return Feedback(moved, msg, data, moved_robot=moved)


def rotate_tcp_delta(h: Harness, args) -> Feedback:
    try:
        rep = h.motion.rotate_tcp_delta(args.angle_deg, allowed_contacts=_allowed(h))
    except MotionError as e:
        return Feedback.refused(str(e))
    msg = f"rotated {rep.applied[0]:+.1f} deg about tool +Z" if rep.executed else "rotation not executed"
    if rep.message:
        msg += f"; {rep.message}"
    return Feedback(rep.executed, msg, {"applied_deg": rep.applied[0]}, moved_robot=rep.executed)


def _gripper(h: Harness, closed: bool) -> Feedback:
    rep = h.motion.close_gripper() if closed else h.motion.open_gripper()
    if not closed:
        h.grasp_target = None
    data = {"opening_m": rep.opening, "settled": rep.settled, "empty": rep.empty}
    return Feedback(True, rep.message, data, moved_robot=True)


def open_gripper(h: Harness, args) -> Feedback:
    return _gripper(h, False)


def close_gripper(h: Harness, args) -> Feedback:
    return _gripper(h, True)


def finish_task(h: Harness, args) -> Feedback:
    h.agent_verdict = bool(args.success)
    return Feedback(True, f"episode ended by the pilot (its own verdict: {'success' if args.success else 'failure'})")


ACTION_HANDLERS = {
    "preview_pose": preview_pose,
    "preview_grasp": preview_grasp,
    "discard_action": discard_action,
    "execute_action": execute_action,
    "move_tcp_delta": move_tcp_delta,
    "rotate_tcp_delta": rotate_tcp_delta,
    "open_gripper": open_gripper,
    "close_gripper": close_gripper,
    "finish_task": finish_task,
}
