"""Proposals: feasibility verdicts, editing, expiry; planning never moves the robot."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.motion.errors import InvalidTargetError
from waa.motion.feasibility import Reason

from .conftest import angle_deg


def _frozen(world):
    return world.data.qpos.copy()


def test_reachable_target_is_feasible(lift, lift_world):
    """A nearby target gets an IK goal, a plan ending at it, and ok=True."""
    before = _frozen(lift_world)
    st = lift_world.robot_state()
    p = lift.propose(st.tcp_position + [0.05, 0.08, 0.03])
    assert p.ok and p.feasibility.reason is Reason.OK
    assert p.q_goal.shape == (7,) and np.allclose(p.plan.path[-1], p.q_goal)
    assert np.allclose(p.plan.path[0], st.joint_positions) and p.plan.dense_checked
    assert np.array_equal(lift_world.data.qpos, before)


def test_unreachable_target_moves_nothing(lift, lift_world):
    """An out-of-reach target is 'unreachable', has no ghost goal, and the robot stays put."""
    before = _frozen(lift_world)
    p = lift.propose([1.6, 0.0, 0.3])
    assert not p.ok and p.feasibility.reason is Reason.UNREACHABLE
    assert p.q_goal is None and p.plan is None
    assert np.array_equal(lift_world.data.qpos, before)


def test_target_inside_the_table(lift, lift_world):
    """A TCP below the table top is 'target in collision' with the table."""
    before = _frozen(lift_world)
    table_z = lift_world.workspace_center()[2]
    p = lift.propose([0.45, 0.15, table_z - 0.02])
    assert not p.ok and p.feasibility.reason is Reason.TARGET_IN_COLLISION
    assert "table" in p.feasibility.message and p.q_goal is not None  # the ghost can show the collision
    assert np.array_equal(lift_world.data.qpos, before)


def test_target_inside_an_object(libero, libero_world):
    """A TCP inside the LIBERO cabinet is 'target in collision' naming the cabinet."""
    before = _frozen(libero_world)
    box = libero_world.privileged("test: object box").object_aabb("wooden_cabinet_1")
    p = libero.propose(box.mean(axis=0))
    assert not p.ok and p.feasibility.reason is Reason.TARGET_IN_COLLISION
    assert any(c.other == "wooden_cabinet_1" for c in p.feasibility.contacts)
    assert np.array_equal(libero_world.data.qpos, before)


def test_shift_is_bounded_and_replans(lift, lift_world):
    """A 10 cm base-frame shift moves the target 3 cm, says so, and re-plans."""
    st = lift_world.robot_state()
    p = lift.propose(st.tcp_position + [0.0, 0.0, 0.05])
    start = p.position.copy()
    feas = p.shift([0.10, 0.0, 0.0])
    assert np.allclose(p.position - start, [0.03, 0.0, 0.0])
    assert "shortened" in feas.message and feas.ok
    assert np.allclose(p.plan.path[-1], p.q_goal)


def test_tool_frame_shift_follows_the_tool_axis(lift, lift_world):
    """A +2 cm tool-Z shift moves the target along the approach axis."""
    p = lift.propose(lift_world.robot_state().tcp_position + [0.0, 0.0, 0.05])
    start = p.position.copy()
    p.shift([0.0, 0.0, 0.02], frame="tool")
    assert np.allclose(p.position - start, 0.02 * p.rotation[:, 2], atol=1e-9)


def test_rotate_is_clipped_to_ten_degrees(lift, lift_world):
    """Rotating by 25 degrees turns the target by 10 degrees about tool +Z."""
    p = lift.propose(lift_world.robot_state().tcp_position + [0.0, 0.0, 0.05])
    R0 = p.rotation
    feas = p.rotate(25.0)
    assert "clipped" in feas.message
    rel = Rotation.from_matrix(R0.T @ p.rotation).as_rotvec(degrees=True)
    assert np.allclose(rel, [0, 0, 10.0], atol=1e-6)
    assert angle_deg(R0, p.rotation) == pytest.approx(10.0, abs=1e-6)


def test_approach_plans_a_pre_pose(lift, lift_world):
    """With an approach distance the plan passes a pre-pose 4 cm back along tool -Z."""
    st = lift_world.robot_state()
    p = lift.propose(st.tcp_position + [0.05, 0.0, -0.02], approach_distance=0.04)
    assert p.ok and p.plan.segments[-1] == "approach" and p.q_pre is not None
    pre, _ = lift.rehearsal.scene.tcp_pose(p.q_pre)
    assert np.linalg.norm(pre - p.pre_position) < 2e-3
    assert np.allclose(p.pre_position, p.position - 0.04 * p.rotation[:, 2])


@pytest.mark.parametrize("bad", [[0.1, 0.2], [0.1, np.nan, 0.2], "here"])
def test_bad_positions_are_rejected(lift, bad):
    """Malformed positions raise InvalidTargetError with a clear message."""
    with pytest.raises(InvalidTargetError, match="position"):
        lift.propose(bad)


def test_zero_quaternion_is_rejected(lift, lift_world):
    """A zero quaternion is refused."""
    with pytest.raises(InvalidTargetError, match="zero length"):
        lift.propose(lift_world.robot_state().tcp_position, [0, 0, 0, 0])


def test_copy_is_independent(lift, lift_world):
    """Editing a copy leaves the original proposal as it was."""
    p = lift.propose(lift_world.robot_state().tcp_position + [0.0, 0.0, 0.05])
    q = p.copy()
    q.shift([0.0, 0.02, 0.0])
    assert not np.allclose(p.position, q.position) and not np.allclose(p.q_goal, q.q_goal)


def test_proposal_expires_when_the_robot_moves(lift, lift_world):
    """After a local motion the old proposal is expired."""
    p = lift.propose(lift_world.robot_state().tcp_position + [0.0, 0.05, 0.0])
    assert not p.is_expired()
    assert p.executable().ok
    lift.move_tcp_delta([0.0, 0.0, 0.02])
    assert p.is_expired()
    verdict = p.executable()
    assert not verdict.ok and verdict.reason is Reason.EXPIRED
    assert p.replan().ok and not p.is_expired()  # re-planning from the new state revives it


def test_start_contacts_are_explicit(lift, lift_world):
    """Resting within the clearance of the table: strict settings say 'start in collision', defaults plan away."""
    from waa.motion import CollisionConfig, MotionBackend, MotionConfig

    table_z = lift_world.workspace_center()[2]
    st = lift_world.robot_state()
    low = lift.propose([st.tcp_position[0], st.tcp_position[1] + 0.15, table_z + 0.012], allowed_contacts=("table",))
    assert lift.execute(low).reached
    up = lift_world.robot_state().tcp_position + [0.0, 0.0, 0.05]
    strict = MotionBackend(lift_world, MotionConfig(collision=CollisionConfig(allow_start_contacts=False)))
    p = strict.propose(up)
    assert not p.ok and p.feasibility.reason is Reason.START_IN_COLLISION and "table" in p.feasibility.message
    q = lift.propose(up)
    assert q.ok and "keeps touching the table" in q.feasibility.message


def test_ghost_qpos_puts_the_arm_at_the_goal(lift, lift_world):
    """The ghost state has the goal arm joints and leaves everything else as it is."""
    p = lift.propose(lift_world.robot_state().tcp_position + [0.0, 0.06, 0.02])
    ghost = p.ghost_qpos()
    arm = lift_world.arm_qpos_adr
    assert np.allclose(ghost[arm], p.q_goal)
    others = np.setdiff1d(np.arange(len(ghost)), arm)
    assert np.allclose(ghost[others], lift_world.data.qpos[others])
    assert lift.propose([1.6, 0.0, 0.3]).ghost_qpos() is None
