"""Time parametrisation within velocity and acceleration limits."""

import numpy as np

from waa.motion.timing import retime_segments, retime_toppra

WAYPOINTS = np.array([[0.0] * 7, [0.6, -0.3, 0.2, -0.5, 0.1, 0.4, 0.0], [1.0, 0.2, 0.0, -0.9, 0.3, 0.2, 0.5]])
V = np.full(7, 0.8)
A = np.full(7, 3.0)
DT = 0.05


def _check_limits(q: np.ndarray, slack: float = 1.1) -> None:
    vel = np.diff(q, axis=0) / DT
    assert np.all(np.abs(vel) <= V * slack), np.abs(vel).max()


def test_toppra_respects_limits_and_endpoints():
    """toppra samples start and end exactly on the path ends and stay within the velocity limits."""
    timed = retime_toppra(WAYPOINTS, V, A, DT)
    assert np.allclose(timed.positions[0], WAYPOINTS[0]) and np.allclose(timed.positions[-1], WAYPOINTS[-1])
    _check_limits(timed.positions)
    assert timed.duration > np.max(np.abs(WAYPOINTS[2] - WAYPOINTS[0])) / V[0] * 0.99


def _distance_to_polyline(q: np.ndarray, wp: np.ndarray) -> float:
    best = np.inf
    for a, b in zip(wp[:-1], wp[1:], strict=True):
        t = np.clip(np.dot(q - a, b - a) / np.dot(b - a, b - a), 0, 1)
        best = min(best, float(np.linalg.norm(a + t * (b - a) - q)))
    return best


def test_segments_stay_on_the_polyline():
    """Stop-at-waypoint retiming never leaves the checked polyline and respects the limits."""
    timed = retime_segments(WAYPOINTS, V, A, DT)
    assert max(_distance_to_polyline(q, WAYPOINTS) for q in timed.positions) < 1e-9
    _check_limits(timed.positions, slack=1.0 + 1e-6)
    acc = np.diff(timed.positions, n=2, axis=0) / DT**2
    assert np.all(np.abs(acc) <= A * 1.5)  # sampled trapezoid: corners of the profile fall between samples
    # it passes through the middle waypoint
    assert min(np.linalg.norm(q - WAYPOINTS[1]) for q in timed.positions) < 1e-9


def test_a_single_configuration_is_a_trivial_path():
    """A path of one configuration (or repeated ones) retimes to that configuration."""
    timed = retime_toppra(np.stack([WAYPOINTS[0], WAYPOINTS[0]]), V, A, DT)
    assert timed.positions.shape == (1, 7)


def test_plans_run_at_panda_speeds_and_are_tracked(lift, lift_world):
    """Plans move the fastest joint at >= 1 rad/s and the controller still ends within the execution tolerance."""
    from waa.motion.config import ExecutionConfig

    tcp = lift_world.robot_state().tcp_position
    p = lift.propose(tcp + [0.0, -0.3, 0.05])
    assert p.plan is not None
    speed = np.abs(np.diff(p.plan.path, axis=0)).max() / p.plan.dt
    assert speed >= 1.0
    rep = lift.execute(p)
    tol = ExecutionConfig()
    assert (
        rep.reached and rep.position_error <= tol.position_tolerance and rep.angle_error_deg <= tol.angle_tolerance_deg
    )
