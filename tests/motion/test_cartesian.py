"""Straight-line Cartesian motion through step-wise IK."""

import numpy as np
import pytest

from waa.motion.cartesian import cartesian_path
from waa.motion.collision import CollisionChecker
from waa.motion.feasibility import Reason
from waa.motion.ik import IKSolver
from waa.motion.scene import PlanningScene

from .conftest import angle_deg, tcp_rotation


@pytest.fixture(scope="module")
def parts(lift_world):
    scene = PlanningScene(lift_world)
    return scene, IKSolver(scene), CollisionChecker(scene, start_q=scene.q_current)


def test_tcp_follows_the_line_with_orientation_kept(parts, lift_world):
    """Every waypoint's TCP lies within 1.5 mm of the segment and keeps the orientation."""
    scene, ik, checker = parts
    st = lift_world.robot_state()
    R = tcp_rotation(lift_world)
    goal = st.tcp_position + [0.03, -0.02, 0.05]
    res = cartesian_path(ik, checker, st.joint_positions, goal, R)
    assert res.ok and len(res.waypoints) >= 10
    a, d = st.tcp_position, goal - st.tcp_position
    for q in res.waypoints:
        p, Rq = scene.tcp_pose(q)
        t = np.clip(np.dot(p - a, d) / np.dot(d, d), 0, 1)
        assert np.linalg.norm(a + t * d - p) < 1.5e-3
        assert angle_deg(Rq, R) < 1.0
    assert np.linalg.norm(scene.tcp_pose(res.waypoints[-1])[0] - goal) < 1.5e-3


def test_line_into_the_table_stops(parts, lift_world):
    """A straight line ending below the table top is refused, naming the table."""
    _, ik, checker = parts
    st = lift_world.robot_state()
    table_z = lift_world.workspace_center()[2]
    goal = [st.tcp_position[0], st.tcp_position[1], table_z - 0.01]
    res = cartesian_path(ik, checker, st.joint_positions, goal, tcp_rotation(lift_world))
    assert not res.ok and res.reason in (Reason.TARGET_IN_COLLISION, Reason.PLANNING_FAILED)
    assert "table" in res.message or "cube" in res.message
