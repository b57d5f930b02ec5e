"""The motion room: action rehearsal on a CPU (IK, collision-checked planning, execution).

The paper plans with cuRobo on a GPU; this is the CPU equivalent from real libraries:
``mink`` IK for the TCP (finger-pad midpoint), MuJoCo collision queries on a planning
copy of the live scene, OMPL RRTConnect (after a straight-line attempt), ``toppra``
retiming within the Panda's limits, and a dense re-check of the exact path executed.

Typical use (all poses in the robot base frame, quaternions x, y, z, w)::

    from waa.motion import MotionBackend
    motion = MotionBackend(world)
    p = motion.propose([0.5, 0.0, 0.1], quat_xyzw=None, approach_distance=0.04,
                       allowed_contacts=("cube",))   # None keeps the current orientation
    p.feasibility.ok, p.feasibility.reason, p.feasibility.message
    p.q_goal            # (7,) goal joints for the ghost robot, None when unreachable
    p.shift([0, 0, 0.01], frame="base"); p.rotate(5.0)   # edits re-plan; robot unmoved
    report = motion.execute(p)   # only ok + unexpired + densely re-checked plans run
    motion.move_tcp_delta([0.10, 0, 0])   # shortened to 3 cm, reported in .note
    motion.rotate_tcp_delta(-8.0); motion.close_gripper().empty

Proposal API for the workspace (drawing) and tools (editing):

* ``Proposal.position`` (3,), ``Proposal.quat_xyzw`` (4,): the target TCP pose.
* ``Proposal.q_goal``: goal arm configuration (7,) to draw the ghost at; set when
  IK converged (also when that configuration collides, so the collision can be
  seen), ``None`` when unreachable. ``Proposal.q_pre``: the pre-pose, if any.
* ``Proposal.ghost_qpos()``: full ``qpos`` (live model layout) with the arm at
  ``q_goal`` and a held object carried along, ready to render as the ghost.
* ``Proposal.feasibility``: ``ok``, ``reason`` (:class:`Reason`: ``unreachable``,
  ``joint_limit``, ``target_in_collision``, ``start_in_collision``,
  ``planning_failed``, ``expired``), ``message``, ``contacts``; ``to_dict()``.
* ``Proposal.plan``: ``path`` (N, 7) at the control rate, ``duration``, ``segments``.
* ``Proposal.shift(delta, frame)``, ``rotate(angle_deg)``, ``set_target(...)``,
  ``copy()``, ``is_expired()`` (robot or objects moved since planning),
  ``executable()`` (the feasibility, or ``expired``), ``summary()``.

Allowances are explicit: ``allowed_contacts`` lets the gripper and a held object (not the arm) touch
named objects at and into the goal; contacts present at the start may persist but
not deepen; a held object (gripper closed, touching both fingers) is attached to the
hand and checked against the scene. See :mod:`waa.motion.collision`.
"""

from waa.motion.backend import MotionBackend
from waa.motion.collision import CollisionChecker, Contact
from waa.motion.config import (
    CollisionConfig,
    ExecutionConfig,
    IKConfig,
    MotionBounds,
    MotionConfig,
    PlannerConfig,
    TimingConfig,
)
from waa.motion.errors import InvalidTargetError, MotionError, NotExecutableError, UnsupportedWorldError
from waa.motion.execute import ExecutionReport, execute_proposal
from waa.motion.feasibility import Feasibility, Reason
from waa.motion.ik import IKResult, IKSolver
from waa.motion.local import GripperReport, LocalMotionReport, clamp_rotation, clamp_translation
from waa.motion.planner import JointPlanner, PlanResult
from waa.motion.proposal import Proposal
from waa.motion.rehearsal import Plan, Rehearsal
from waa.motion.scene import PlanningScene
from waa.motion.timing import TimedPath, retime_segments, retime_toppra

__all__ = [
    "CollisionChecker",
    "CollisionConfig",
    "Contact",
    "ExecutionConfig",
    "ExecutionReport",
    "Feasibility",
    "GripperReport",
    "IKConfig",
    "IKResult",
    "IKSolver",
    "InvalidTargetError",
    "JointPlanner",
    "LocalMotionReport",
    "MotionBackend",
    "MotionBounds",
    "MotionConfig",
    "MotionError",
    "NotExecutableError",
    "Plan",
    "PlanResult",
    "PlannerConfig",
    "PlanningScene",
    "Proposal",
    "Reason",
    "Rehearsal",
    "TimedPath",
    "TimingConfig",
    "UnsupportedWorldError",
    "clamp_rotation",
    "clamp_translation",
    "retime_segments",
    "retime_toppra",
    "execute_proposal",
]
