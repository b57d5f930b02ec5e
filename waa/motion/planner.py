"""Collision-free joint-space paths: a straight line when it is free, else OMPL RRTConnect.

Order of work, cheapest verdict first:

1. start and goal validity (a goal in collision would otherwise cost RRTConnect's
   whole timeout before it gives up);
2. the straight joint-space line, densely checked (most short motions are free);
3. RRTConnect with a coarse motion check, OMPL's path simplification (vertex
   reduction + partial shortcuts by default, the full pass optional), then a dense
   re-check of the simplified polyline at ``dense_resolution``; a path that fails
   the re-check is discarded and planning is retried.

Repeatability: every search re-seeds OMPL's seed generator from the planner's seed and a
count of the searches made since it was set (:meth:`JointPlanner.set_seed`), and by default
stops after a number of RRTConnect iterations rather than a wall-clock budget, so the same
problems plan the same way at any machine load.

Only a polyline that passed the dense re-check is returned as a plan.

Why a finite resolution is enough: between two checked configurations ``dense_resolution``
rad apart no robot point moves more than ``dense_resolution * r`` (r = its distance
from the shoulder axis, <= ~1.1 m with a held object), and a point moving in a straight
line whose ends are both ``clearance`` away from an obstacle cannot reach it while the
step is shorter than ``2 * clearance``: 0.005 rad * 1.1 m = 5.5 mm < 2 * 3 mm.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from waa.motion.collision import CollisionChecker, Contact, describe_contacts
from waa.motion.config import PlannerConfig
from waa.motion.feasibility import Reason

ou.setLogLevel(ou.LogLevel.LOG_WARN)


def search_seed(seed: int, search: int) -> int:
    """OMPL seed of the ``search``-th RRTConnect run after :meth:`JointPlanner.set_seed` (stable, 1..2^31-1)."""
    digest = hashlib.sha256(f"{seed}:{search}".encode()).digest()
    return int.from_bytes(digest[:4], "big") % (2**31 - 1) + 1


def _reseed_ompl(seed: int) -> None:
    """Re-seed the generator every new OMPL sampler draws its seed from (OMPL logs an error
    when that happens after sampling started; here it is the point, so it is silenced)."""
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        ou.RNG.setSeed(seed)
    finally:
        ou.setLogLevel(ou.LogLevel.LOG_WARN)


class _IterationBudget:
    """OMPL termination condition: true after ``limit`` polls (RRTConnect polls once per iteration),
    or once ``time_cap`` seconds have passed (a backstop that should never be what stops a search)."""

    def __init__(self, limit: int, time_cap: float) -> None:
        self.limit, self.polls, self.capped = limit, 0, False
        self._deadline = time.monotonic() + time_cap

    def __call__(self) -> bool:
        self.polls += 1
        if self.polls > self.limit:
            return True
        if self.polls % 64 == 0 and time.monotonic() > self._deadline:
            self.capped = True
            return True
        return False


@dataclass
class PlanResult:
    """A planning outcome.

    Attributes:
        ok: A densely re-checked path exists.
        waypoints: (K, 7) polyline from start to goal (empty when not ok).
        method: ``straight`` or ``rrtconnect``.
        reason, message, contacts: Verdict when not ok.
        timings: Seconds spent per stage (``straight``, ``solve``, ``simplify``, ``recheck``).
    """

    ok: bool
    waypoints: NDArray[np.float64]
    method: str = ""
    reason: Reason = Reason.OK
    message: str = ""
    contacts: list[Contact] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)


def _fail(reason: Reason, message: str, contacts: list[Contact], timings: dict[str, float]) -> PlanResult:
    return PlanResult(False, np.zeros((0, 7)), "", reason, message, contacts, timings)


class JointPlanner:
    """Plans between two arm configurations with a given :class:`CollisionChecker`."""

    def __init__(self, joint_limits: ArrayLike, config: PlannerConfig | None = None) -> None:
        self.config = config or PlannerConfig()
        self.limits = np.asarray(joint_limits, dtype=np.float64)
        self.set_seed(self.config.seed)

    def set_seed(self, seed: int) -> None:
        """Seed the searches that follow: the k-th RRTConnect run from now uses ``search_seed(seed, k)``."""
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"a planner seed must be a non-negative int, got {seed!r}")
        self.seed, self.searches = seed, 0

    def plan(self, q_start: ArrayLike, q_goal: ArrayLike, checker: CollisionChecker) -> PlanResult:
        """Collision-free polyline from ``q_start`` to ``q_goal``."""
        c = self.config
        qs = np.asarray(q_start, dtype=np.float64)
        qg = np.asarray(q_goal, dtype=np.float64)
        timings: dict[str, float] = {}
        if not checker(qs):
            contacts = checker.contacts(qs)
            why = describe_contacts(contacts, checker.scene.names) if contacts else "it is outside the joint limits"
            return _fail(
                Reason.START_IN_COLLISION,
                f"the robot's start configuration is invalid: {why}",
                contacts,
                timings,
            )
        if not checker(qg):
            contacts = checker.contacts(qg)
            why = describe_contacts(contacts, checker.scene.names) if contacts else "it is outside the joint limits"
            return _fail(Reason.TARGET_IN_COLLISION, f"the goal configuration is invalid: {why}", contacts, timings)
        t0 = time.perf_counter()
        hit = checker.first_invalid(np.stack([qs, qg]), c.dense_resolution)
        timings["straight"] = time.perf_counter() - t0
        if hit is None:
            return PlanResult(True, np.stack([qs, qg]), "straight", timings=timings)
        last_contacts = hit[1]
        timeouts = searches = 0
        for _ in range(c.attempts):
            searches += 1
            path, t_solve, t_simp = self._rrt(qs, qg, checker)
            timings["solve"] = timings.get("solve", 0.0) + t_solve
            timings["simplify"] = timings.get("simplify", 0.0) + t_simp
            if path is None:
                timeouts += 1
                if timeouts > c.timeout_retries:
                    break  # start and goal are valid, yet repeated searches found nothing
                continue
            t0 = time.perf_counter()
            hit = checker.first_invalid(path, c.dense_resolution)
            timings["recheck"] = timings.get("recheck", 0.0) + time.perf_counter() - t0
            if hit is None:
                return PlanResult(True, path, "rrtconnect", timings=timings)
            last_contacts = hit[1]
        blocked = describe_contacts(last_contacts, checker.scene.names) if last_contacts else "joint limits"
        if c.termination == "iterations":  # no wall time in the message: it must read the same at any load
            spent = f"{searches} searches of up to {c.max_iterations} RRTConnect iterations"
        else:
            spent = f"{timings.get('solve', 0.0):.1f} s of search"
        msg = f"no collision-free path found in {spent} (the direct path is blocked: {blocked})"
        return _fail(Reason.PLANNING_FAILED, msg, last_contacts, timings)

    def _rrt(
        self, qs: NDArray[np.float64], qg: NDArray[np.float64], checker: CollisionChecker
    ) -> tuple[NDArray[np.float64] | None, float, float]:
        c = self.config
        n = len(qs)
        _reseed_ompl(search_seed(self.seed, self.searches))  # before any sampler of this search exists
        self.searches += 1
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        lo = self.limits[:, 0] + c.joint_margin
        hi = self.limits[:, 1] - c.joint_margin
        for i in range(n):
            # never let the bounds exclude the start or goal themselves
            bounds.setLow(i, float(min(lo[i], qs[i], qg[i])))
            bounds.setHigh(i, float(max(hi[i], qs[i], qg[i])))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(lambda s: checker([s[i] for i in range(n)]))
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(c.coarse_resolution / space.getMaximumExtent())
        start, goal = space.allocState(), space.allocState()
        for i in range(n):
            start[i] = float(qs[i])
            goal[i] = float(qg[i])
        ss.setStartAndGoalStates(start, goal)
        planner = og.RRTConnect(si)
        planner.setRange(c.rrt_range)
        ss.setPlanner(planner)
        t0 = time.perf_counter()
        if c.termination == "iterations":
            budget = _IterationBudget(c.max_iterations, c.time_cap)
            ss.solve(ob.PlannerTerminationCondition(budget))
        else:
            ss.solve(c.timeout)
        t_solve = time.perf_counter() - t0
        if not ss.haveExactSolutionPath():
            return None, t_solve, 0.0
        t0 = time.perf_counter()
        if c.simplify == "full":
            ss.simplifySolution(c.simplify_time)
        p = ss.getSolutionPath()
        if c.simplify == "fast":
            # vertex reduction + partial shortcuts: ~5x cheaper than the full pass, ~25% longer paths
            simplifier = og.PathSimplifier(si)
            simplifier.reduceVertices(p)
            simplifier.partialShortcutPath(p)
        t_simp = time.perf_counter() - t0
        path = np.array([[p.getState(k)[i] for i in range(n)] for k in range(p.getStateCount())])
        path[0], path[-1] = qs, qg
        return path, t_solve, t_simp
