"""Joint-space planning: validity first, straight line, RRTConnect, dense re-check."""

from types import SimpleNamespace

import numpy as np
import pytest

from waa.motion.collision import Contact, dense_points
from waa.motion.config import PlannerConfig
from waa.motion.feasibility import Reason
from waa.motion.planner import JointPlanner, search_seed

LIMITS = np.array([[-2.9, 2.9], [-1.76, 1.76], [-2.9, 2.9], [-3.07, -0.07], [-2.9, 2.9], [-0.02, 3.75], [-2.9, 2.9]])
HOME = np.array([0.0, 0.2, 0.0, -2.6, 0.0, 2.9, 0.78])


class _Words:
    """Names in words, as a scene's :class:`~waa.perception.grounding.sim_names.SceneNames` gives them."""

    def of(self, label: str) -> str:
        return "the " + label.replace("_", " ")


class BoxChecker:
    """A joint-space obstacle: joints 1 and 2 may not both be near their box centre."""

    scene = SimpleNamespace(names=_Words())  # how the planner's messages name the contacts

    def __init__(self, centre: tuple[float, float] = (0.0, 0.2), half: float = 0.25) -> None:
        self.centre, self.half, self.calls = np.array(centre), half, 0

    def __call__(self, q) -> bool:
        self.calls += 1
        q = np.asarray(q)
        return not np.all(np.abs(q[:2] - self.centre) < self.half)

    def contacts(self, q) -> list[Contact]:
        return [] if self(q) else [Contact("robot0_link7", "box", 0.01)]

    def first_invalid(self, path, resolution):
        for q, i in zip(*dense_points(path, resolution), strict=True):
            if not self(q):
                return int(i), self.contacts(q)
        return None


@pytest.fixture()
def planner() -> JointPlanner:
    return JointPlanner(LIMITS, PlannerConfig(timeout=2.0))


def test_free_straight_line_is_taken(planner):
    """With nothing in the way the plan is the straight two-point line."""
    a, b = HOME + [0.6, 0, 0, 0, 0, 0, 0], HOME + [1.2, 0.1, 0, 0, 0, 0, 0]
    res = planner.plan(a, b, BoxChecker())
    assert res.ok and res.method == "straight" and len(res.waypoints) == 2


@pytest.mark.parametrize("simplify", ["fast", "full", "none"])
def test_blocked_line_is_planned_around(simplify):
    """A box across the straight line makes RRTConnect find a path that passes the dense re-check."""
    planner = JointPlanner(LIMITS, PlannerConfig(timeout=2.0, simplify=simplify))
    a, b = HOME + [-0.6, 0, 0, 0, 0, 0, 0], HOME + [0.6, 0, 0, 0, 0, 0, 0]
    checker = BoxChecker()
    res = planner.plan(a, b, checker)
    assert res.ok and res.method == "rrtconnect"
    assert np.allclose(res.waypoints[0], a) and np.allclose(res.waypoints[-1], b)
    # the guarantee is validity at every dense_resolution step (the clearance covers what lies between)
    assert checker.first_invalid(res.waypoints, planner.config.dense_resolution) is None


def test_goal_in_collision_fails_before_searching(planner):
    """A goal inside the obstacle is reported without running RRTConnect."""
    res = planner.plan(HOME + [-0.6, 0, 0, 0, 0, 0, 0], HOME, BoxChecker())
    assert not res.ok and res.reason is Reason.TARGET_IN_COLLISION
    assert "solve" not in res.timings and "box" in res.message


def test_start_in_collision_is_reported(planner):
    """A start inside the obstacle is 'start in collision'."""
    res = planner.plan(HOME, HOME + [0.6, 0, 0, 0, 0, 0, 0], BoxChecker())
    assert not res.ok and res.reason is Reason.START_IN_COLLISION


def test_unsolvable_problem_reports_planning_failed():
    """When the goal is walled off, planning fails with the blocking contact named."""

    class Wall(BoxChecker):
        def __call__(self, q) -> bool:
            self.calls += 1
            return not (-0.05 < np.asarray(q)[0] < 0.05)

    planner = JointPlanner(LIMITS, PlannerConfig(timeout=0.2, attempts=1))
    res = planner.plan(HOME + [-0.5, 0, 0, 0, 0, 0, 0], HOME + [0.5, 0, 0, 0, 0, 0, 0], Wall())
    assert not res.ok and res.reason is Reason.PLANNING_FAILED and "box" in res.message


def test_a_timed_out_search_is_retried_once(monkeypatch):
    """A search that times out gets one fresh retry by default, then planning fails."""

    class Wall(BoxChecker):
        def __call__(self, q) -> bool:
            return not (-0.05 < np.asarray(q)[0] < 0.05)

    planner = JointPlanner(LIMITS, PlannerConfig(timeout=0.1, attempts=3))
    runs = []
    real = planner._rrt
    monkeypatch.setattr(planner, "_rrt", lambda *a: runs.append(1) or real(*a))
    res = planner.plan(HOME + [-0.5, 0, 0, 0, 0, 0, 0], HOME + [0.5, 0, 0, 0, 0, 0, 0], Wall())
    assert not res.ok and len(runs) == 2


def test_same_seed_plans_the_same_path():
    """Re-seeding the planner reproduces its RRTConnect paths exactly, search after search."""
    planner = JointPlanner(LIMITS, PlannerConfig())
    a, b = HOME + [-0.6, 0, 0, 0, 0, 0, 0], HOME + [0.6, 0, 0, 0, 0, 0, 0]
    runs = []
    for _ in range(2):
        planner.set_seed(7)
        runs.append([planner.plan(a, b, BoxChecker()).waypoints for _ in range(3)])
    for first, second in zip(*runs, strict=True):
        assert first.shape == second.shape and np.array_equal(first, second)
    assert planner.searches == 3


def test_different_seeds_explore_differently():
    """Distinct seeds give distinct search seeds, and not every seed finds the same path."""
    planner = JointPlanner(LIMITS, PlannerConfig(simplify="none"))
    a, b = HOME + [-0.6, 0, 0, 0, 0, 0, 0], HOME + [0.6, 0, 0, 0, 0, 0, 0]
    paths = []
    for seed in (1, 2, 3):
        planner.set_seed(seed)
        paths.append(planner.plan(a, b, BoxChecker()).waypoints)
    assert len({search_seed(s, 0) for s in (1, 2, 3)}) == 3
    assert any(p.shape != paths[0].shape or not np.array_equal(p, paths[0]) for p in paths[1:])


def test_iteration_budget_bounds_a_hopeless_search():
    """In iteration mode a walled-off search stops after max_iterations, and the verdict names no wall time."""

    class Wall(BoxChecker):
        def __call__(self, q) -> bool:
            return not (-0.05 < np.asarray(q)[0] < 0.05)

    cfg = PlannerConfig(max_iterations=50, attempts=1, timeout_retries=0)
    res = JointPlanner(LIMITS, cfg).plan(HOME + [-0.5, 0, 0, 0, 0, 0, 0], HOME + [0.5, 0, 0, 0, 0, 0, 0], Wall())
    assert not res.ok and res.reason is Reason.PLANNING_FAILED
    assert f"{cfg.max_iterations} RRTConnect iterations" in res.message and " s of search" not in res.message


def test_bad_seed_is_refused():
    """A negative or non-integer seed is refused with the value given."""
    planner = JointPlanner(LIMITS)
    with pytest.raises(ValueError, match="non-negative int, got -1"):
        planner.set_seed(-1)
    with pytest.raises(ValueError, match="termination must be"):
        PlannerConfig(termination="forever")
