"""TCP inverse kinematics with mink: convergence and the reasons it gives up."""

import numpy as np
import pytest

from waa.motion.collision import CollisionChecker
from waa.motion.config import IKConfig
from waa.motion.feasibility import Reason
from waa.motion.ik import IKSolver
from waa.motion.scene import PlanningScene

from .conftest import angle_deg, tcp_rotation


@pytest.fixture(scope="module")
def solver(lift_world):
    return IKSolver(PlanningScene(lift_world))


def test_reachable_target_converges(solver, lift_world):
    """A target 10 cm away converges within the IK tolerances, and FK confirms it."""
    st = lift_world.robot_state()
    target = st.tcp_position + [0.05, -0.08, 0.05]
    res = solver.solve(target, tcp_rotation(lift_world), st.joint_positions)
    assert res.ok and res.reason is Reason.OK
    p, R = solver.scene.tcp_pose(res.q)
    assert np.linalg.norm(p - target) < 1.5e-3
    assert angle_deg(R, tcp_rotation(lift_world)) < 0.75


def test_only_arm_joints_move(solver, lift_world):
    """Fingers and objects keep their values in the IK's own configuration."""
    st = lift_world.robot_state()
    solver.solve(st.tcp_position + [0.0, 0.1, 0.0], tcp_rotation(lift_world), st.joint_positions)
    q_full = solver.configuration.q
    arm = solver.scene.arm_qpos_adr
    others = np.setdiff1d(np.arange(len(q_full)), arm)
    assert np.allclose(q_full[others], lift_world.data.qpos[others], atol=1e-9)


def test_far_target_is_unreachable_with_residual(solver, lift_world):
    """A target 1.5 m away is reported unreachable with its residual."""
    st = lift_world.robot_state()
    res = solver.solve(st.tcp_position + [1.5, 0, 0], tcp_rotation(lift_world), st.joint_positions)
    assert not res.ok and res.reason is Reason.UNREACHABLE
    assert "reach" in res.message and "residual" in res.message
    assert res.position_error > 0.5


def test_target_behind_the_joint_limits(solver, lift_world):
    """A target right above the base needs joints beyond their limits."""
    st = lift_world.robot_state()
    res = solver.solve([0.05, 0.0, 0.3], tcp_rotation(lift_world), st.joint_positions)
    assert not res.ok and res.reason is Reason.JOINT_LIMIT
    assert "limit" in res.message


def test_colliding_solutions_are_rejected(solver, lift_world):
    """With a checker, a TCP inside the table is 'target in collision' naming the table."""
    st = lift_world.robot_state()
    table_z = lift_world.workspace_center()[2]
    target = [0.45, 0.15, table_z - 0.01]
    res = solver.solve(target, tcp_rotation(lift_world), st.joint_positions, CollisionChecker(solver.scene))
    assert not res.ok and res.reason is Reason.TARGET_IN_COLLISION
    assert any(c.other == "table" for c in res.contacts) and "table" in res.message
    assert solver.solve(target, tcp_rotation(lift_world), st.joint_positions).ok  # kinematically fine


def test_restarts_are_deterministic(lift_world):
    """Two solvers with the same seed give the same answer."""
    st = lift_world.robot_state()
    a = IKSolver(PlanningScene(lift_world), IKConfig(seed=3)).solve([0.05, 0, 0.3], np.eye(3), st.joint_positions)
    b = IKSolver(PlanningScene(lift_world), IKConfig(seed=3)).solve([0.05, 0, 0.3], np.eye(3), st.joint_positions)
    assert np.array_equal(a.q, b.q) and a.reason == b.reason
