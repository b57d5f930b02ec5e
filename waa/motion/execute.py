"""Executing plans in the :class:`~waa.world.base.World` and reporting what happened."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from waa.motion.config import ExecutionConfig
from waa.motion.errors import NotExecutableError
from waa.motion.ik import rotation_angle_deg
from waa.motion.proposal import Proposal
from waa.motion.rehearsal import Plan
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
    """

    reached: bool
    stopped_early: bool
    position_error: float
    angle_error_deg: float
    contacts: list[str] = field(default_factory=list)
    unplanned_contacts: list[str] = field(default_factory=list)
    steps: int = 0
    message: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "reached": self.reached,
            "stopped_early": self.stopped_early,
            "position_error_mm": round(self.position_error * 1000, 1),
            "angle_error_deg": round(self.angle_error_deg, 2),
            "contacts": self.contacts,
            "unplanned_contacts": self.unplanned_contacts,
            "message": self.message,
        }


def run_plan(
    world: MujocoWorld,
    plan: Plan,
    position: NDArray[np.float64],
    R: NDArray[np.float64],
    planned_contacts: set[str],
    config: ExecutionConfig,
) -> ExecutionReport:
    """Follow a densely re-checked plan, settle, and compare the TCP with the target.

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
    reached = pe <= config.position_tolerance and ae <= config.angle_tolerance_deg
    parts = [
        "reached the target" if reached else "did not reach the target",
        f"TCP error {pe * 1000:.1f} mm / {ae:.1f} deg",
    ]
    if not res.reached:
        parts.append(f"stopped early: {res.stopped_reason}")
    if unplanned:
        parts.append(f"touched {', '.join(unplanned)} on the way")
    return ExecutionReport(reached, not res.reached, pe, ae, touched, unplanned, res.steps, "; ".join(parts))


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
    return run_plan(r.world, proposal.plan, proposal.position, proposal.rotation, planned, r.config.execution)
