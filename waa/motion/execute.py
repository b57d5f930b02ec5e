"""Executing plans in the :class:`~waa.world.base.World` and reporting what happened.

:func:`lower_held` is the one motion here that plans as well: a straight lowering of a
held object that may end with the object pressed onto what lies below it (the rest
allowance of :mod:`waa.motion.collision`), cut short where it comes to rest.

Reports name what was touched in words; the simulator's names are their privileged data.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from waa.motion.cartesian import cartesian_path
from waa.motion.collision import REST_DEPTH, CollisionChecker
from waa.motion.config import ExecutionConfig
from waa.motion.errors import NotExecutableError
from waa.motion.feasibility import Feasibility, Reason
from waa.motion.ik import rotation_angle_deg
from waa.motion.proposal import Proposal
from waa.motion.rehearsal import Plan, Rehearsal
from waa.perception.grounding.sim_names import PRIVILEGED_KEY, SceneNames
from waa.world.protocol import MujocoWorld


@dataclass
class ExecutionReport:
    """Outcome of executing a plan.

    Attributes:
        reached: The TCP ended within tolerance of the target pose.
        stopped_early: The controller did not converge on the path's end (blocked or slow).
        position_error: Final TCP distance to the target (m).
        angle_error_deg: Final orientation error (degrees).
        contacts: Everything the robot touched on the way (labels, robot excluded).
        unplanned_contacts: Of those, what the plan did not allow for (not the held
            object, not an allowed grasp target, not something touched at the start).
        steps: Control steps used.
        message: One line for the pilot.
        words: What messages call each of ``contacts`` (label -> words).
    """

    reached: bool
    stopped_early: bool
    position_error: float
    angle_error_deg: float
    contacts: list[str] = field(default_factory=list)
    unplanned_contacts: list[str] = field(default_factory=list)
    steps: int = 0
    message: str = ""
    words: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form: what was touched in words, by its simulator names under
        :data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY`."""
        return {
            "reached": self.reached,
            "stopped_early": self.stopped_early,
            "position_error_mm": round(self.position_error * 1000, 1),
            "angle_error_deg": round(self.angle_error_deg, 2),
            "contacts": [self.words.get(c, "something") for c in self.contacts],
            "unplanned_contacts": [self.words.get(c, "something") for c in self.unplanned_contacts],
            "message": self.message,
            PRIVILEGED_KEY: {"contacts": list(self.contacts), "unplanned_contacts": list(self.unplanned_contacts)},
        }


def run_plan(
    world: MujocoWorld,
    plan: Plan,
    position: NDArray[np.float64],
    R: NDArray[np.float64],
    planned_contacts: set[str],
    config: ExecutionConfig,
    names: SceneNames,
) -> ExecutionReport:
    """Follow a densely re-checked plan, settle, and compare the TCP with the target
    (``names`` words what it touched).

    Raises:
        NotExecutableError: The plan did not pass the dense re-check.
    """
    if not plan.dense_checked:
        raise NotExecutableError("the plan has not passed the dense collision re-check; it is never executed")
    res = world.follow_joint_path(plan.path, settle=True)
    st = world.robot_state()
    pe = float(np.linalg.norm(st.tcp_position - position))
    ae = rotation_angle_deg(Rotation.from_quat(st.tcp_quat_xyzw).as_matrix(), R)
    touched = sorted(set(res.contacts))
    unplanned = sorted(set(touched) - planned_contacts)
    words = {c: names.of(c) for c in touched}
    reached = pe <= config.position_tolerance and ae <= config.angle_tolerance_deg
    parts = [
        "reached the target" if reached else "did not reach the target",
        f"TCP error {pe * 1000:.1f} mm / {ae:.1f} deg",
    ]
    if not res.reached:
        parts.append(f"stopped early: {res.stopped_reason}")
    if unplanned:
        parts.append(f"touched {', '.join(words[c] for c in unplanned)} on the way")
    msg = "; ".join(parts)
    return ExecutionReport(reached, not res.reached, pe, ae, touched, unplanned, res.steps, msg, words)


def execute_proposal(proposal: Proposal) -> ExecutionReport:
    """Execute a feasible, unexpired proposal in its world.

    Raises:
        NotExecutableError: The proposal is infeasible, has no plan, or expired
            (the robot or the scene moved since it was planned: re-plan it first).
    """
    verdict = proposal.executable()
    if not verdict.ok or proposal.plan is None:
        raise NotExecutableError(f"the proposal is not executable: {verdict.message}")
    r = proposal._rehearsal
    planned = set(proposal.allowed_contacts)
    if proposal.start and proposal.start.held:
        planned.add(proposal.start.held)
    planned |= set(r.checker(()).start_contacts)
    names = r.scene.names
    return run_plan(r.world, proposal.plan, proposal.position, proposal.rotation, planned, r.config.execution, names)


_REST_STEP = 0.002  # m between IK waypoints of a lowering: where it is cut short, it is this close to resting


@dataclass
class RestingMotion:
    """Outcome of :func:`lower_held`.

    Attributes:
        feasibility: The rehearsal's verdict; when not ok, nothing moved.
        execution: What happened when it ran (``None`` when nothing ran).
        resting_on: What the held object rests on at the end of the planned motion (labels).
        fraction: Share of the requested displacement planned and run (below 1: cut short
            where the held object comes to rest).
        held: What messages call the held object (``the held akita black bowl``).
        resting_words: What they call each of ``resting_on``.
    """

    feasibility: Feasibility
    execution: ExecutionReport | None
    resting_on: list[str]
    fraction: float
    held: str = "the held object"
    resting_words: list[str] = field(default_factory=list)

    @property
    def rests(self) -> bool:
        """Whether the message says the held object rests on something: it came to rest in the
        motion, or already rested there so that nothing moved."""
        if self.execution is None:
            return self.feasibility.details.get("stage") == "already_resting"
        return bool(self.resting_on)

    @property
    def message(self) -> str:
        if self.execution is None:
            return f"nothing moved: {self.feasibility.message}"
        parts = [self.execution.message]
        if self.resting_on:
            short = f", after {self.fraction * 100:.0f}% of the motion" if self.fraction < 1.0 else ""
            parts.insert(0, f"{self.held} rests on {', '.join(self.resting_words)}{short}")
        return "; ".join(parts)


def lower_held(
    r: Rehearsal, position: NDArray[np.float64], R: NDArray[np.float64], allowed: tuple[str, ...] = ()
) -> RestingMotion | None:
    """Lower the held object in a straight line to the TCP ``position`` (rotation ``R`` kept),
    letting it come to rest on what lies below: the motion may end with the held object pressed
    onto a support up to :data:`~waa.motion.collision.REST_DEPTH` deep, and where going on would
    press it deeper, the motion is cut short at the last waypoint before that. Any other contact
    (the hand, the arm, the held object meeting something from the side) refuses the motion as
    usual. Returns ``None`` when nothing is held (the motion is then an ordinary one)."""
    scene = r.sync(True)
    if scene.held is None:
        return None
    q0 = scene.q_current
    checker = CollisionChecker(scene, allowed, q0, rest_depth=REST_DEPTH)
    res = r.config.planner.dense_resolution
    path = cartesian_path(r.ik, checker, q0, position, R, _REST_STEP, res)
    names = scene.names
    held = {"held": scene.held.label}
    said = names.of("held " + scene.held.label)
    waypoints, fraction = path.waypoints, 1.0
    if not path.ok:
        hit = checker.first_invalid(waypoints, res) if path.contacts else None
        resting = hit is not None and checker.too_deep_rest(waypoints[hit[0]])
        if resting and hit[0] < 2:  # the first step already presses it in
            on = checker.resting_on(q0) or sorted({c.other for c in path.contacts})
            on_words = [names.of(c) for c in on]
            msg = f"{said} already rests on {', '.join(on_words)}; lowering it further presses it in"
            feas = Feasibility.failure(path.reason, msg, path.contacts, [], stage="already_resting", **held)
            return RestingMotion(feas, None, on, 0.0, said, on_words)
        if not resting:
            feas = Feasibility.failure(path.reason, path.message, path.contacts, **path.details(), **held)
            return RestingMotion(feas, None, [], 0.0, said)
        waypoints = waypoints[: hit[0]]
        fraction = (len(waypoints) - 1) / (len(path.waypoints) - 1)
    end_q = waypoints[-1]
    on = checker.resting_on(end_q)
    end_position, end_R = scene.tcp_pose(end_q)
    timed = r.time_and_check(waypoints, checker)
    if timed is None:
        msg = "the timed lowering fails the dense collision re-check"
        feas = Feasibility.failure(Reason.PLANNING_FAILED, msg, **held)
        return RestingMotion(feas, None, on, 0.0, said, [names.of(c) for c in on])
    plan = Plan(timed.positions, timed.dt, [waypoints], ["cartesian"], True)
    planned = set(allowed) | set(checker.start_contacts) | set(on) | {scene.held.label}
    report = run_plan(r.world, plan, end_position, end_R, planned, r.config.execution, names)
    feas = Feasibility.success(f"feasible: straight lowering, {plan.duration:.1f} s", **held)
    return RestingMotion(feas, report, on, fraction, said, [names.of(c) for c in on])
