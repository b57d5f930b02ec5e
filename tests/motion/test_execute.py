"""Execution in the world: accuracy, refusals, and carrying a grasped cube."""

import numpy as np
import pytest

from waa.motion.collision import REST_DEPTH
from waa.motion.errors import NotExecutableError
from waa.motion.execute import run_plan
from waa.motion.rehearsal import Plan
from waa.perception.grounding.sim_names import PRIVILEGED_KEY

from .conftest import angle_deg, tcp_rotation


def test_reachable_target_is_reached(lift, lift_world):
    """Plan and execute a reachable target: TCP within 5 mm and 2 degrees."""
    st = lift_world.robot_state()
    target = st.tcp_position + [0.08, -0.12, 0.06]
    p = lift.propose(target)
    rep = lift.execute(p)
    now = lift_world.robot_state()
    assert rep.reached and not rep.stopped_early and not rep.unplanned_contacts
    assert np.linalg.norm(now.tcp_position - target) < 0.005
    assert angle_deg(tcp_rotation(lift_world), p.rotation) < 2.0


def test_reachable_target_is_reached_in_libero(libero, libero_world):
    """The same holds in a LIBERO-Pro scene with a rotated target."""
    st = libero_world.robot_state()
    p = libero.propose(st.tcp_position + [0.05, 0.1, -0.08])
    p.rotate(-8.0)
    rep = libero.execute(p)
    assert rep.reached and rep.position_error < 0.005 and rep.angle_error_deg < 2.0


def test_infeasible_proposal_is_never_executed(lift, lift_world):
    """Executing an unreachable proposal raises and the robot does not move."""
    before = lift_world.data.qpos.copy()
    p = lift.propose([1.6, 0.0, 0.3])
    with pytest.raises(NotExecutableError, match="not executable"):
        lift.execute(p)
    assert np.array_equal(lift_world.data.qpos, before)


def test_expired_proposal_is_refused(lift, lift_world):
    """A proposal planned before the robot moved is refused."""
    p = lift.propose(lift_world.robot_state().tcp_position + [0.0, 0.05, 0.0])
    lift.move_tcp_delta([0.0, 0.0, 0.02])
    with pytest.raises(NotExecutableError, match="expired"):
        lift.execute(p)


def test_unchecked_plan_is_never_run(lift, lift_world):
    """A plan without the dense re-check is refused before the world sees it."""
    q = lift_world.robot_state().joint_positions
    plan = Plan(np.stack([q, q + 0.01]), 0.05, dense_checked=False)
    with pytest.raises(NotExecutableError, match="dense"):
        run_plan(lift_world, plan, np.zeros(3), np.eye(3), set(), lift.config.execution, lift.rehearsal.scene.names)


def _cube_bottom(scene, q) -> float:
    """Lowest corner (base z) of the held cube's collision box at arm configuration q."""
    scene.set_arm(q)
    lows = []
    for g in np.flatnonzero(scene.held_geoms):
        if scene.model.geom_contype[g] == 0 and scene.model.geom_conaffinity[g] == 0:
            continue  # visual-only geom
        R, c, h = scene.data.geom_xmat[g].reshape(3, 3), scene.data.geom_xpos[g], scene.model.geom_size[g]
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
        lows.append(float((corners @ R.T + c)[:, 2].min()))
    return min(lows) - scene.T_world_base[2, 3]


def test_grasped_cube_is_carried_above_the_table(lift, lift_world):
    """Grasp the cube for real, then plan a low transport whose straight line would sweep it through the table."""
    cube = lift_world.privileged("test: cube pose").object_pose("cube")[0]
    table_z = float(lift_world.workspace_center()[2])
    lift.execute(lift.propose(cube, approach_distance=0.06, allowed_contacts=("cube",)))
    grip = lift.close_gripper()
    assert not grip.empty and grip.holding == "cube"
    box = lift_world.privileged("test: cube box").object_aabb("cube")
    tcp = lift_world.robot_state().tcp_position
    assert box[0][0] < tcp[0] < box[1][0] and box[0][1] < tcp[1] < box[1][1]  # cube between the pads
    assert lift.move_tcp_delta([0.0, 0.0, 0.03]).executed

    target = np.array([0.32, 0.0, -0.075])  # close to the base, cube just above the table
    p = lift.propose(target)
    scene = lift.rehearsal.scene
    assert scene.held is not None and scene.held.label == "cube"
    assert p.ok, p.feasibility.message
    straight = np.stack([p.plan.path[0], p.q_goal])
    hit = lift.rehearsal.checker(()).first_invalid(straight, 0.005)
    assert hit is not None and any(c.robot_part == "held cube" and c.other == "table" for c in hit[1])
    assert p.plan.segments == ["rrtconnect"]
    assert min(_cube_bottom(scene, q) for q in p.plan.path) > table_z

    rep = lift.execute(p)
    assert rep.reached and "table" not in rep.unplanned_contacts
    assert lift_world.privileged("test: cube pose").object_aabb("cube")[0][2] > table_z


def test_a_lowered_cube_comes_to_rest_on_the_table(lift, lift_world):
    """Lowering a grasped cube 3 cm when it hangs 2 cm above the table stops where it rests, and says so;
    a plain translation refuses the same lowering, and a further rest lowering presses it in no deeper."""
    cube = lift_world.privileged("test: cube pose").object_pose("cube")[0]
    lift.execute(lift.propose(cube, approach_distance=0.06, allowed_contacts=("cube",)))
    assert lift.close_gripper().holding == "cube"
    assert lift.move_tcp_delta([0.0, 0.0, 0.02]).executed
    box = lambda: lift_world.privileged("test: cube box").object_aabb("cube")  # noqa: E731
    lifted = box()[0][2]
    z0 = lift_world.robot_state().tcp_position[2]
    plain = lift.move_tcp_delta([0.0, 0.0, -0.03])
    assert not plain.executed and "the held red cube touches the table" in plain.message
    assert plain.feasibility.to_dict()[PRIVILEGED_KEY]["contacts"][0]["robot_part"] == "held cube"
    rep = lift.move_tcp_delta([0.0, 0.0, -0.03], rest=True)
    assert rep.executed and "the held red cube rests on the table" in rep.message, rep.message
    assert rep.resting_on == ["table"] and rep.to_dict()["rests"]
    dropped = z0 - lift_world.robot_state().tcp_position[2]
    assert 0.01 < dropped < 0.028 and -0.028 < rep.applied[2] < -0.01
    assert lifted - box()[0][2] > 0.01  # the cube came down with the hand
    again = lift.move_tcp_delta([0.0, 0.0, -0.03], rest=True)  # resting, it goes down no more than the rest depth
    assert "rests on the table" in again.message and again.applied[2] >= -REST_DEPTH, again.message
    assert again.resting_on == ["table"]


def test_a_rest_lowering_with_nothing_held_is_an_ordinary_motion(lift, lift_world):
    """With the hand empty, rest=True changes nothing: a lowering runs as a plain translation."""
    z0 = lift_world.robot_state().tcp_position[2]
    rep = lift.move_tcp_delta([0.0, 0.0, -0.02], rest=True)
    assert rep.executed and "rests" not in rep.message
    assert lift_world.robot_state().tcp_position[2] == pytest.approx(z0 - 0.02, abs=0.004)
