"""Collision queries: scene, self-collision, allowances, readable reasons."""

import numpy as np
import pytest

from waa.motion.collision import REST_DEPTH, CollisionChecker, Contact, dense_points, describe_contacts
from waa.motion.ik import IKSolver
from waa.motion.scene import PlanningScene

from .conftest import tcp_rotation

# Found by sampling: link1 folds into the hand; nothing else is touched.
SELF_COLLIDING = [0.732, -0.363, -1.018, -3.072, 0.014, 1.086, 0.594]


@pytest.fixture(scope="module")
def scene(lift_world):
    return PlanningScene(lift_world)


def _low_pose(scene, lift_world, z: float) -> np.ndarray:
    """IK (no collision check) for the TCP at height z above the cube-free table area."""
    st = lift_world.robot_state()
    res = IKSolver(scene).solve([0.45, 0.15, z], tcp_rotation(lift_world), st.joint_positions)
    assert res.ok, res.message
    return res.q


def test_current_configuration_is_free(scene):
    """The init configuration is collision-free."""
    assert CollisionChecker(scene)(scene.q_current)


def test_hand_in_the_table_names_the_table(scene, lift_world):
    """A TCP 1 cm below the table top collides with the table, with a positive depth."""
    table_z = lift_world.workspace_center()[2]
    q = _low_pose(scene, lift_world, table_z - 0.01)
    contacts = CollisionChecker(scene).contacts(q)
    assert contacts and any(c.other == "table" and c.depth > 0 for c in contacts)
    text = describe_contacts(contacts, scene.names)
    assert "touches the table" in text
    assert not any(s in text for s in ("robot0_", "gripper0_", "_collision"))  # robot bodies in words


def test_self_collision_is_detected(scene):
    """Arm links folding into the hand are a self-collision."""
    contacts = CollisionChecker(scene).contacts(SELF_COLLIDING)
    assert contacts and all(c.self_collision for c in contacts)
    assert any("link1" in c.robot_part or "link1" in c.other for c in contacts)


def test_joint_limits_make_a_configuration_invalid(scene):
    """A configuration beyond a joint limit is invalid even without contacts."""
    q = scene.q_current.copy()
    q[3] = 0.5  # joint 4 range ends at -0.07 rad
    assert not CollisionChecker(scene)(q)


def test_allowed_contacts_apply_to_the_gripper_only(scene, lift_world):
    """An allowed label lets the fingers touch it, but arm links touching it still collide."""
    table_z = lift_world.workspace_center()[2]
    q = _low_pose(scene, lift_world, table_z + 0.003)
    strict = CollisionChecker(scene)
    assert not strict(q) and all(c.robot_part.startswith("gripper0_") for c in strict.contacts(q))
    assert CollisionChecker(scene, allowed=("table",))(q)
    contacts = CollisionChecker(scene, allowed=("table",)).contacts(SELF_COLLIDING)
    assert contacts  # the allowance does not excuse self-collisions


def test_start_contacts_may_persist_but_not_deepen(scene, lift_world):
    """A start touching the table may move away, not further into it."""
    table_z = lift_world.workspace_center()[2]
    q_touch = _low_pose(scene, lift_world, table_z + 0.012)
    q_up = _low_pose(scene, lift_world, table_z + 0.05)
    q_down = _low_pose(scene, lift_world, table_z + 0.0)
    assert not CollisionChecker(scene)(q_touch)
    checker = CollisionChecker(scene, start_q=q_touch)
    assert checker.start_contacts == ["table"]
    assert checker(q_touch) and checker(q_up)
    assert not checker(q_down)


def test_dense_check_finds_the_failing_segment(scene, lift_world):
    """first_invalid reports the segment of a polyline that dips into the table."""
    table_z = lift_world.workspace_center()[2]
    q_a = _low_pose(scene, lift_world, table_z + 0.06)
    q_b = _low_pose(scene, lift_world, table_z - 0.02)
    checker = CollisionChecker(scene)
    assert checker.first_invalid(np.stack([q_a, q_a]), 0.005) is None
    hit = checker.first_invalid(np.stack([q_a, q_a, q_b]), 0.005)
    assert hit is not None and hit[0] == 2 and any(c.other == "table" for c in hit[1])


def test_describe_is_deepest_first(scene):
    """Summaries list the deepest contact first, in words, and count the rest."""
    cs = [
        Contact("robot0_link3", "cube", 0.001),
        Contact("gripper0_leftfinger", "table", 0.01),
        Contact("robot0_link4", "cube", 0.002),
        Contact("robot0_link5", "table", 0.0),
    ]
    text = describe_contacts(cs, scene.names, limit=2)
    assert text.startswith("the left finger touches the table (10.0 mm deep); the arm's link 4 touches the red cube")
    assert text.endswith("and 2 more")


def test_hand_meets_the_static_base_but_link1_does_not(scene, lift_world):
    """The hand folded against the pedestal collides with it; link 1 resting on link 0 never counts."""
    st = lift_world.robot_state()
    res = IKSolver(scene).solve([0.2, 0.0, -0.1], tcp_rotation(lift_world), st.joint_positions)
    assert res.ok
    contacts = CollisionChecker(scene).contacts(res.q)
    assert any(c.other.startswith("mount0_") and c.self_collision for c in contacts)
    assert not any({c.robot_part, c.other} == {"robot0_link1", "robot0_link0"} for c in contacts)
    assert not CollisionChecker(scene).contacts(scene.q_current)


def test_dense_points_cover_the_polyline():
    """Dense points start and end on the polyline ends, pass every vertex, and are never farther apart than asked."""
    path = np.array([[0.0] * 7, [0.1] + [0.0] * 6, [0.1, 0.023] + [0.0] * 5])
    pts, seg = dense_points(path, 0.01)
    assert np.allclose(pts[0], path[0]) and np.allclose(pts[-1], path[-1])
    assert np.max(np.abs(np.diff(pts, axis=0))) <= 0.01 + 1e-12
    assert any(np.allclose(p, path[1]) for p in pts)
    assert seg[0] == 0 and set(seg[1:]) == {1, 2} and len(pts) == 1 + 10 + 3


@pytest.fixture()
def holding_cube(lift_world):
    """A scene holding the cube where it lies (on the table, far below the hand): lowering the
    arm presses the held cube straight into the table while the hand stays clear of it."""
    scene = PlanningScene(lift_world)
    scene.sync(lift_world, held="cube")
    yield scene
    scene.sync(lift_world, held=None)


def _lowered(scene, lift_world, dz: float) -> np.ndarray:
    st = lift_world.robot_state()
    res = IKSolver(scene).solve(st.tcp_position + [0.0, 0.0, dz], tcp_rotation(lift_world), st.joint_positions)
    assert res.ok, res.message
    return res.q


def test_a_held_object_may_rest_on_its_support_only_with_the_rest_allowance(holding_cube, lift_world):
    """The held cube 2 mm into the table collides, unless a lowering allows it to rest there."""
    q = _lowered(holding_cube, lift_world, -0.002)
    strict = CollisionChecker(holding_cube)
    assert not strict(q) and all(c.robot_part == "held cube" and c.other == "table" for c in strict.contacts(q))
    resting = CollisionChecker(holding_cube, rest_depth=REST_DEPTH)
    assert resting(q) and resting.resting_on(q) == ["table"]
    assert strict.resting_on(q) == [] and not resting.too_deep_rest(q)


def test_a_rest_deeper_than_allowed_collides_and_says_so(holding_cube, lift_world):
    """Pressed in deeper than the rest depth, the held cube collides, and the checker tells it is a rest too deep."""
    q = _lowered(holding_cube, lift_world, -(REST_DEPTH + 0.004))
    resting = CollisionChecker(holding_cube, rest_depth=REST_DEPTH)
    assert not resting(q) and resting.too_deep_rest(q)
    assert any(c.depth > REST_DEPTH for c in resting.contacts(q))


def test_the_hand_never_rests(scene, lift_world):
    """Fingers meeting the table are a collision even with the rest allowance (it is the held object's only)."""
    table_z = lift_world.workspace_center()[2]
    q = _low_pose(scene, lift_world, table_z + 0.003)
    resting = CollisionChecker(scene, rest_depth=REST_DEPTH)
    assert not resting(q) and not resting.too_deep_rest(q) and resting.resting_on(q) == []


def test_rest_depth_is_validated(scene):
    """A negative or centimetre-deep rest allowance is refused with its value."""
    with pytest.raises(ValueError, match="rest_depth"):
        CollisionChecker(scene, rest_depth=-0.001)
    with pytest.raises(ValueError, match="rest_depth"):
        CollisionChecker(scene, rest_depth=0.02)
