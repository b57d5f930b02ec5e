"""The planning copy: kinematics, isolation from the live world, held objects."""

import numpy as np
import pytest

from waa.motion.errors import UnsupportedWorldError
from waa.motion.scene import PlanningScene


def test_tcp_matches_the_world(lift_world):
    """FK of the current configuration in the copy gives the world's own TCP pose."""
    scene = PlanningScene(lift_world)
    st = lift_world.robot_state()
    p, R = scene.tcp_pose(st.joint_positions)
    assert np.allclose(p, st.tcp_position, atol=1e-6)
    assert np.allclose(R @ [0, 0, 1], st.tcp_matrix[:3, 2], atol=1e-6)


def test_planning_never_touches_the_live_state(lift_world):
    """Moving the arm in the copy leaves the live qpos unchanged."""
    scene = PlanningScene(lift_world)
    before = lift_world.data.qpos.copy()
    scene.set_arm(scene.q_current + 0.3)
    assert np.array_equal(lift_world.data.qpos, before)
    assert not np.allclose(scene.data.qpos[scene.arm_qpos_adr], before[scene.arm_qpos_adr])


def test_unsupported_world_is_rejected():
    """A world without a MuJoCo model gets a clear error."""
    with pytest.raises(UnsupportedWorldError, match="MuJoCo"):
        PlanningScene(object())


def test_no_object_is_held_with_an_open_gripper(lift_world):
    """With the gripper open nothing is attached."""
    scene = PlanningScene(lift_world)
    assert scene.held is None


def test_an_attached_object_follows_the_hand(lift_world):
    """A forced attachment moves the cube rigidly with the tool frame."""
    scene = PlanningScene(lift_world)
    scene.sync(lift_world, held="cube")
    assert scene.held is not None and scene.held.label == "cube"
    q0 = scene.q_current
    p0, _ = scene.tcp_pose(q0)
    Tb = scene.T_base_world
    a = scene.held.qpos_adr
    cube0 = Tb[:3, :3] @ scene.data.qpos[a : a + 3] + Tb[:3, 3]
    q1 = q0.copy()
    q1[0] += 0.3
    p1, _ = scene.tcp_pose(q1)
    cube1 = Tb[:3, :3] @ scene.data.qpos[a : a + 3] + Tb[:3, 3]
    # the cube keeps its distance to the TCP while both move
    assert np.linalg.norm(p1 - p0) > 0.05
    assert np.linalg.norm(cube1 - p1) == pytest.approx(np.linalg.norm(cube0 - p0), abs=1e-6)


def test_unknown_held_label_is_an_error(lift_world):
    """Forcing an attachment of a missing object raises ValueError."""
    scene = PlanningScene(lift_world)
    with pytest.raises(ValueError, match="no such object"):
        scene.sync(lift_world, held="teapot")


def test_a_joint_pushed_just_past_its_limit_still_plans_from_inside(lift, lift_world):
    """A contact that pushed a joint slightly past its limit does not freeze the arm: the scene plans
    from the nearest configuration inside the limits and the next move executes; far past it stays refused."""
    import mujoco

    from waa.motion.scene import START_LIMIT_SLACK

    adr = lift_world.arm_qpos_adr[6]
    hi = lift_world.joint_limits[6, 1]
    for past, ok in ((0.5 * START_LIMIT_SLACK, True), (2 * START_LIMIT_SLACK, False)):
        lift_world.data.qpos[adr] = hi + past
        mujoco.mj_forward(lift_world.model, lift_world.data)
        rep = lift.move_tcp_delta([0.0, 0.0, 0.02])
        assert rep.executed is ok, rep.message
