"""Editable action proposals: a target TCP pose with its IK solution, plan and verdict.

A :class:`Proposal` is what the workspace draws (a ghost robot at :attr:`Proposal.q_goal`)
and what the tools edit. Editing (:meth:`Proposal.shift`, :meth:`Proposal.rotate`,
:meth:`Proposal.set_target`) re-solves IK and re-plans from the robot's *current*
state; nothing moves the robot. Executing is :func:`waa.motion.execute.execute_proposal`.
"""

from __future__ import annotations

import copy
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from waa.motion.errors import InvalidTargetError
from waa.motion.feasibility import Feasibility, Reason
from waa.motion.rehearsal import Plan, Rehearsal, StartState
from waa.motion.validate import as_position, as_quaternion


class Proposal:
    """A pending TCP target and everything known about reaching it.

    Attributes:
        position: Target TCP position (m, base frame).
        quat_xyzw: Target tool orientation (base frame, unit quaternion x, y, z, w).
        approach_distance: Pre-pose distance back along tool -Z (m); 0 = none.
        allowed_contacts: Object labels the gripper may touch at and into the goal.
        q_goal: Goal arm configuration (7,) for the ghost robot: the IK solution when
            IK converged (also when that solution collides), ``None`` when unreachable.
        q_pre: Pre-pose configuration when an approach is planned.
        plan: The executable :class:`~waa.motion.rehearsal.Plan`, or ``None``.
        feasibility: Verdict (``ok``, ``reason``, ``message``, contacts).
        start: Robot / scene state the plan was made from.
        timings: Seconds per stage of the last (re)plan (``ik``, ``plan``, ``timing``, ``total``).
        history: One line per edit.
    """

    def __init__(
        self,
        rehearsal: Rehearsal,
        position: ArrayLike,
        quat_xyzw: ArrayLike | None = None,
        approach_distance: float = 0.0,
        allowed_contacts: tuple[str, ...] | list[str] = (),
    ) -> None:
        if not (np.isfinite(approach_distance) and 0.0 <= approach_distance <= 0.3):
            raise InvalidTargetError(f"approach_distance must be in [0, 0.3] m, got {approach_distance!r}")
        self._rehearsal = rehearsal
        self.position = as_position(position)
        if quat_xyzw is None:  # keep the current tool orientation
            quat_xyzw = rehearsal.world.robot_state().tcp_quat_xyzw
        self.quat_xyzw = as_quaternion(quat_xyzw)
        self.approach_distance = float(approach_distance)
        self.allowed_contacts = tuple(str(a) for a in allowed_contacts)
        self.q_goal: NDArray[np.float64] | None = None
        self.q_pre: NDArray[np.float64] | None = None
        self.plan: Plan | None = None
        self.feasibility: Feasibility = Feasibility.failure(Reason.PLANNING_FAILED, "not planned yet")
        self.start: StartState | None = None
        self.timings: dict[str, float] = {}
        self.history: list[str] = []
        self.replan()

    # ------------------------------------------------------------------ derived
    @property
    def rotation(self) -> NDArray[np.float64]:
        """Target tool rotation matrix (base frame)."""
        return Rotation.from_quat(self.quat_xyzw).as_matrix()

    @property
    def ok(self) -> bool:
        """Shortcut for ``feasibility.ok``."""
        return self.feasibility.ok

    @property
    def pre_position(self) -> NDArray[np.float64] | None:
        """Pre-pose TCP position, when an approach is planned."""
        if self.approach_distance <= 0:
            return None
        return self.position - self.approach_distance * self.rotation[:, 2]

    def ghost_qpos(self) -> NDArray[np.float64] | None:
        """Full ``qpos`` (live model layout) with the arm at :attr:`q_goal` and a held
        object carried along: what the workspace renders as the ghost. ``None`` when
        there is no goal configuration."""
        return None if self.q_goal is None else self._rehearsal.ghost_qpos(self.q_goal)

    # ------------------------------------------------------------------ editing
    def replan(self) -> Feasibility:
        """Solve and plan the current target from the robot's current state."""
        out = self._rehearsal.plan_pose(self.position, self.rotation, self.approach_distance, self.allowed_contacts)
        self.feasibility, self.q_goal, self.q_pre, self.plan = (
            out.feasibility,
            out.q_goal,
            out.q_pre,
            out.plan,
        )
        self.start, self.timings = out.start, out.timings
        return self.feasibility

    def set_target(self, position: ArrayLike, quat_xyzw: ArrayLike | None = None) -> Feasibility:
        """Replace the target pose (orientation kept when omitted) and re-plan."""
        self.position = as_position(position)
        if quat_xyzw is not None:
            self.quat_xyzw = as_quaternion(quat_xyzw)
        self.history.append(f"set target {np.round(self.position, 4).tolist()}")
        return self.replan()

    def shift(self, delta_xyz_m: ArrayLike, frame: Literal["base", "tool"] = "base") -> Feasibility:
        """Translate the target by a bounded delta in the base or tool frame and re-plan.

        The delta (converted to the base frame) is shortened along its direction to
        the configured bounds; the feasibility message says so.
        """
        from waa.motion.local import clamp_translation

        d = as_position(delta_xyz_m, "delta_xyz_m")
        if frame not in ("base", "tool"):
            raise InvalidTargetError(f"frame must be 'base' or 'tool', got {frame!r}")
        if frame == "tool":
            d = self.rotation @ d
        applied, note = clamp_translation(d, self._rehearsal.config.bounds)
        self.position = self.position + applied
        self.history.append(f"shift {np.round(applied, 4).tolist()} (base){' ' + note if note else ''}")
        feas = self.replan()
        if note:
            feas.message = f"{note}; {feas.message}"
        return feas

    def rotate(self, angle_deg: float) -> Feasibility:
        """Rotate the target about its own tool +Z (right-handed, bounded) and re-plan."""
        from waa.motion.local import clamp_rotation

        angle, note = clamp_rotation(angle_deg, self._rehearsal.config.bounds)
        R = self.rotation @ Rotation.from_euler("z", angle, degrees=True).as_matrix()
        self.quat_xyzw = Rotation.from_matrix(R).as_quat()
        self.history.append(f"rotate {angle:+.1f} deg about tool +Z{' ' + note if note else ''}")
        feas = self.replan()
        if note:
            feas.message = f"{note}; {feas.message}"
        return feas

    def copy(self) -> Proposal:
        """An independent copy (edit it and keep the original, e.g. for an abandoned imagination)."""
        other = copy.copy(self)
        other.history = list(self.history)
        other.feasibility = copy.deepcopy(self.feasibility)
        return other

    # ------------------------------------------------------------------ validity
    def is_expired(self) -> bool:
        """True when the robot or the scene moved since the plan was made."""
        if self.start is None:
            return True
        now = self._rehearsal.start_state()
        ex = self._rehearsal.config.execution
        if np.max(np.abs(now.q - self.start.q)) > ex.joint_tolerance:
            return True
        if now.gripper_closed != self.start.gripper_closed:
            return True
        moved = np.abs(now.object_positions - self.start.object_positions)
        return bool(moved.size and np.max(moved) > ex.object_tolerance)

    def executable(self) -> Feasibility:
        """The verdict for executing now: the plan's feasibility, or ``EXPIRED`` when the
        robot or the scene moved since it was planned (re-plan with :meth:`replan`)."""
        if not self.feasibility.ok or self.plan is None:
            return self.feasibility
        if self.is_expired():
            return Feasibility.failure(
                Reason.EXPIRED, "the proposal expired: the robot or the scene moved since it was planned; re-plan it"
            )
        return self.feasibility

    def summary(self) -> dict[str, Any]:
        """JSON-friendly state for feedback and traces."""
        return {
            "position": np.round(self.position, 4).tolist(),
            "quaternion_xyzw": np.round(self.quat_xyzw, 4).tolist(),
            "approach_distance": self.approach_distance,
            "feasibility": self.feasibility.to_dict(),
            "q_goal": None if self.q_goal is None else np.round(self.q_goal, 4).tolist(),
            "plan_duration_s": None if self.plan is None else round(self.plan.duration, 2),
        }
