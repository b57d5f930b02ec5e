"""The rehearsal pipeline: target pose -> IK -> collision-checked plan -> timed, re-checked path.

:class:`Rehearsal` owns the planning copy of one live world and the solvers built on
it; :meth:`Rehearsal.plan_pose` is what a :class:`~waa.motion.proposal.Proposal` calls
whenever it is created or edited.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.motion.cartesian import cartesian_path
from waa.motion.collision import CollisionChecker, describe_contacts
from waa.motion.config import MotionConfig
from waa.motion.errors import MotionError
from waa.motion.feasibility import Feasibility, Reason
from waa.motion.ik import IKSolver
from waa.motion.planner import JointPlanner
from waa.motion.scene import PlanningScene, require_mujoco_world
from waa.motion.timing import TimedPath, retime_segments, retime_toppra
from waa.world.protocol import MujocoWorld


@dataclass
class Plan:
    """An executable motion.

    Attributes:
        path: (N, 7) joint path sampled at the control period ``dt``; exactly what
            ``World.follow_joint_path`` will be given.
        dt: Sample period (s).
        waypoints: Collision-checked polylines the path was timed from, per segment.
        segments: What each segment is (``straight``, ``rrtconnect``, ``approach``).
        dense_checked: The sampled ``path`` passed the dense collision re-check.
    """

    path: NDArray[np.float64]
    dt: float
    waypoints: list[NDArray[np.float64]] = field(default_factory=list)
    segments: list[str] = field(default_factory=list)
    dense_checked: bool = False

    @property
    def duration(self) -> float:
        return (len(self.path) - 1) * self.dt


@dataclass
class StartState:
    """The robot and scene a plan was made from (a plan expires when they change)."""

    q: NDArray[np.float64]
    gripper_closed: bool
    held: str | None
    object_positions: NDArray[np.float64]


@dataclass
class PlanOutcome:
    """What :meth:`Rehearsal.plan_pose` returns."""

    feasibility: Feasibility
    q_goal: NDArray[np.float64] | None
    q_pre: NDArray[np.float64] | None
    plan: Plan | None
    start: StartState
    timings: dict[str, float]


def controller_speed(world: MujocoWorld) -> float | None:
    r"""Fastest joint speed the world's position controller can track (rad/s), if known.

    The sim world commands a target at most ``max_joint_step`` ahead of the current
    joint angle and robosuite's PD (critically damped, :math:`k_d = 2\sqrt{k_p}`)
    then settles at the speed where :math:`k_p e = k_d v`, i.e.
    :math:`v = \sqrt{k_p}\,\Delta_{max} / 2` (~0.31 rad/s at kp=150, 0.05 rad):
    a plan faster than that lags further and further behind and cuts corners.
    """
    wc = getattr(world, "config", None)
    step = getattr(wc, "max_joint_step", None)
    if step is None:
        return None
    kp = getattr(wc, "kp", None)
    if kp is None:
        return float(step) * float(getattr(wc, "control_freq", 20))
    return float(np.sqrt(kp) * step / 2.0)


class Rehearsal:
    """Plans for one live MuJoCo world (see :mod:`waa.motion` for the overview)."""

    def __init__(self, world: MujocoWorld, config: MotionConfig | None = None) -> None:
        require_mujoco_world(world)
        self.world = world
        self.config = config or MotionConfig()
        self._scene: PlanningScene | None = None
        self._ik: IKSolver | None = None
        self.planner = JointPlanner(world.joint_limits, self.config.planner)

    # ------------------------------------------------------------------ scene
    def sync(self, held: str | bool | None = True) -> PlanningScene:
        """Bring the planning copy up to the live state (rebuilt when the world loaded a new model)."""
        if self._scene is None or self._scene.source_model is not self.world.model:
            self._scene = PlanningScene(self.world, self.config.collision)
            self._ik = IKSolver(self._scene, self.config.ik)
        self._scene.sync(self.world, held)
        return self._scene

    @property
    def scene(self) -> PlanningScene:
        return self._scene if self._scene is not None else self.sync()

    @property
    def ik(self) -> IKSolver:
        if self._ik is None:
            self.sync()
        assert self._ik is not None
        return self._ik

    def start_state(self) -> StartState:
        s = self.scene
        d = self.world.data
        return StartState(
            q=d.qpos[s.arm_qpos_adr].copy(),
            gripper_closed=bool(getattr(self.world, "gripper_closed", False)),
            held=s.held.label if s.held else None,
            object_positions=d.qpos[s.free_pos_adr].copy(),
        )

    def checker(self, allowed: tuple[str, ...] | frozenset[str] = (), from_start: bool = True) -> CollisionChecker:
        s = self.scene
        return CollisionChecker(s, allowed, s.q_current if from_start else None)

    # ------------------------------------------------------------------ timing
    @property
    def dt(self) -> float:
        freq = getattr(getattr(self.world, "config", None), "control_freq", 20)
        return 1.0 / float(freq)

    def _limits(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self.config.velocity_limits(controller_speed(self.world)), self.config.acceleration_limits()

    def time_and_check(self, waypoints: ArrayLike, checker: CollisionChecker) -> TimedPath | None:
        """toppra retiming, densely re-checked; falls back to stop-at-waypoints retiming.

        Returns ``None`` when no retimed path passes the dense re-check.
        """
        v, a = self._limits()
        res = self.config.planner.dense_resolution
        try:
            timed = retime_toppra(waypoints, v, a, self.dt, self.config.timing.gridpoints)
            if checker.first_invalid(timed.positions, res) is None:
                return timed
        except MotionError:
            pass  # no smooth parametrisation: the stop-at-waypoints one below always exists
        timed = retime_segments(waypoints, v, a, self.dt)
        return timed if checker.first_invalid(timed.positions, res) is None else None

    # ------------------------------------------------------------------ planning
    def _approach(
        self,
        p: NDArray[np.float64],
        R: NDArray[np.float64],
        distance: float,
        q_target: NDArray[np.float64],
        strict: CollisionChecker,
        loose: CollisionChecker,
    ) -> tuple[Feasibility | None, NDArray[np.float64] | None, NDArray[np.float64]]:
        """Pre-pose ``distance`` back along tool -Z and the straight approach from it.

        Returns:
            (failure or None, pre-pose configuration, approach waypoints).
        """
        pre_ik = self.ik.solve(p - distance * R[:, 2], R, q_target, strict)
        if not pre_ik.ok:
            msg = f"the pre-pose {distance * 100:.0f} cm before the target fails: {pre_ik.message}"
            fail = Feasibility.failure(
                pre_ik.reason, msg, pre_ik.contacts, stage="prepose", out_of_reach=pre_ik.out_of_reach
            )
            return fail, None, np.zeros((0, 7))
        step, res = self.config.execution.cartesian_step, self.config.planner.dense_resolution
        approach = cartesian_path(self.ik, loose, pre_ik.q, p, R, step, res)
        if not approach.ok:
            reason = approach.reason if approach.reason != Reason.START_IN_COLLISION else Reason.PLANNING_FAILED
            msg = f"the straight approach from the pre-pose fails: {approach.message}"
            fail = Feasibility.failure(reason, msg, approach.contacts, **approach.details())
            return fail, pre_ik.q, approach.waypoints
        return None, pre_ik.q, approach.waypoints

    def ghost_qpos(self, q: ArrayLike) -> NDArray[np.float64]:
        """Full ``qpos`` of the live model with the arm at ``q`` (a held object carried
        along), for drawing a ghost robot; the live world is not touched."""
        self.scene.set_arm(np.asarray(q, dtype=np.float64))
        out = self.scene.data.qpos.copy()
        self.scene.set_arm(self.scene.q_current)
        return out

    def plan_pose(
        self,
        position: ArrayLike,
        R: ArrayLike,
        approach_distance: float = 0.0,
        allowed_contacts: tuple[str, ...] = (),
        held: str | bool | None = True,
    ) -> PlanOutcome:
        """Solve and plan a TCP target (base frame) from the robot's current state.

        With ``approach_distance > 0`` the plan goes to a pre-pose that far back along
        tool -Z, then straight along tool +Z into the target. ``allowed_contacts``
        (object labels the gripper may touch) apply to the goal and to the final
        segment into it: the approach when there is one, the whole plan otherwise.
        """
        t_all = time.perf_counter()
        scene = self.sync(held)
        start = self.start_state()
        q0 = scene.q_current
        p = np.asarray(position, dtype=np.float64)
        R = np.asarray(R, dtype=np.float64)
        strict = self.checker(())
        loose = self.checker(tuple(allowed_contacts)) if allowed_contacts else strict
        timings: dict[str, float] = {}

        def done(feas: Feasibility, q_goal=None, q_pre=None, plan=None) -> PlanOutcome:
            timings["total"] = time.perf_counter() - t_all
            if strict.start_contacts and feas.ok:
                kept = ", ".join(scene.names.of(c) for c in strict.start_contacts)
                feas.message += f" (keeps touching {kept} as at the start, not deeper)"
            feas.details.update({f"time_{k}": v for k, v in timings.items()})
            return PlanOutcome(feas, q_goal, q_pre, plan, start, timings)

        if not strict(q0):
            contacts = strict.contacts(q0)
            why = describe_contacts(contacts, scene.names) if contacts else "outside the joint limits"
            return done(
                Feasibility.failure(Reason.START_IN_COLLISION, f"the robot starts in collision: {why}", contacts)
            )
        t = time.perf_counter()
        goal_ik = self.ik.solve(p, R, q0, loose)
        timings["ik"] = time.perf_counter() - t
        q_goal = goal_ik.q if goal_ik.reason in (Reason.OK, Reason.TARGET_IN_COLLISION) else None
        ik_details = {
            "ik_position_error": goal_ik.position_error,
            "ik_angle_error_deg": goal_ik.angle_error_deg,
        }
        if not goal_ik.ok:
            fail = Feasibility.failure(
                goal_ik.reason, goal_ik.message, goal_ik.contacts, out_of_reach=goal_ik.out_of_reach, **ik_details
            )
            return done(fail, q_goal)
        q_pre = None
        segments: list[tuple[str, NDArray[np.float64], CollisionChecker]] = []
        if approach_distance > 0:
            t = time.perf_counter()
            fail, q_pre, approach = self._approach(p, R, approach_distance, goal_ik.q, strict, loose)
            timings["ik"] += time.perf_counter() - t
            if fail is not None:
                fail.details.update(ik_details)
                return done(fail, q_goal, q_pre)
            q_goal = approach[-1]
            segments.append(("approach", approach, loose))
        t = time.perf_counter()
        transit = self.planner.plan(q0, q_pre if q_pre is not None else q_goal, strict if q_pre is not None else loose)
        timings["plan"] = time.perf_counter() - t
        if not transit.ok:
            return done(
                Feasibility.failure(transit.reason, transit.message, transit.contacts, **ik_details),
                q_goal,
                q_pre,
            )
        segments.insert(0, (transit.method, transit.waypoints, strict if q_pre is not None else loose))
        t = time.perf_counter()
        pieces = []
        for name, wp, chk in segments:
            timed = self.time_and_check(wp, chk)
            if timed is None:
                msg = f"the timed {name} path fails the dense collision re-check"
                return done(Feasibility.failure(Reason.PLANNING_FAILED, msg, **ik_details), q_goal, q_pre)
            pieces.append(timed.positions if not pieces else timed.positions[1:])
        timings["timing"] = time.perf_counter() - t
        plan = Plan(np.concatenate(pieces), self.dt, [w for _, w, _ in segments], [n for n, _, _ in segments], True)
        feas = Feasibility.success(f"feasible: {' + '.join(plan.segments)} plan, {plan.duration:.1f} s", **ik_details)
        return done(feas, q_goal, q_pre, plan)
