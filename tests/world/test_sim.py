"""Tests for the shared simulated-world machinery (rendering, control, snapshots)."""

import numpy as np
import pytest

from waa.world.camera import Camera
from waa.world.errors import WorldError


@pytest.fixture(scope="module")
def world(lift_world):
    return lift_world


@pytest.mark.parametrize("cam_name", ["agentview", "frontview", "sideview"])
def test_rendered_depth_round_trip_on_cube_top(world, cam_name):
    """A known point on the cube's top face, projected and lifted with rendered depth, is within 5 mm."""
    world.reset("robosuite/lift", 0)
    box = world.privileged("test").object_aabb("cube")
    top = box[1, 2]
    cam = world.camera(cam_name, 256, 256)
    frame = world.render(cam)
    uv, _ = cam.project([*(0.5 * (box[0, :2] + box[1, :2])), top])
    centre = np.floor(uv) + 0.5  # the pixel that sees the point
    o, d = cam.rays(centre)
    truth = o + (top - o[2]) / d[2] * d  # where that pixel's ray meets the top face
    back = cam.unproject(centre, frame.depth[int(uv[1]), int(uv[0])])
    assert np.linalg.norm(back - truth) < 0.005


def test_virtual_camera_sees_table_at_known_height(world):
    """A virtual camera's depth lifts a table pixel onto the table plane (within 5 mm)."""
    c = world.workspace_center()
    cam = Camera.look_at("virt", c + [0.3, 0.35, 0.6], c + [0.15, 0.1, 0.0], 200, 160, 45)
    frame = world.render(cam)
    target = c + np.array([0.15, 0.1, 0.0])
    uv, _ = cam.project(target)
    back = cam.unproject(uv, frame.depth[int(uv[1]), int(uv[0])])
    assert abs(back[2] - c[2]) < 0.005


def test_follow_joint_path_reaches_goal(world):
    """A short joint path is tracked to its end."""
    world.reset("robosuite/lift", 0)
    q0 = world.robot_state().joint_positions
    goal = q0 + np.array([0.1, -0.05, 0.0, 0.08, 0.0, -0.05, 0.1])
    path = np.linspace(q0, goal, 30)
    res = world.follow_joint_path(path)
    assert res.reached, res
    np.testing.assert_allclose(world.robot_state().joint_positions, goal, atol=5e-3)


def test_follow_joint_path_rejects_bad_input(world):
    """Paths outside the joint limits or with the wrong shape are refused; nothing moves."""
    q0 = world.robot_state().joint_positions.copy()
    with pytest.raises(WorldError, match="joint limits"):
        world.follow_joint_path([q0 + [5, 0, 0, 0, 0, 0, 0]])
    with pytest.raises(ValueError, match="shape"):
        world.follow_joint_path(np.zeros((3, 6)))
    with pytest.raises(ValueError, match="non-finite"):
        world.follow_joint_path([q0 * np.nan])
    np.testing.assert_allclose(world.robot_state().joint_positions, q0, atol=1e-6)


def test_gripper_closes_on_nothing(world):
    """Closing in free space ends nearly shut (so an empty grasp is detectable); opening reopens."""
    world.reset("robosuite/lift", 0)
    closed = world.close_gripper()
    assert closed.settled and closed.opening < 0.005
    opened = world.open_gripper()
    assert opened.opening > 0.07


def test_state_round_trip(world):
    """get_state / set_state restores the scene and robot exactly, and refuses other tasks."""
    world.reset("robosuite/lift", 0)
    snap = world.get_state()
    q = world.robot_state().joint_positions.copy()
    world.follow_joint_path(np.linspace(q, q + 0.1, 10))
    world.set_state(snap)
    np.testing.assert_allclose(world.robot_state().joint_positions, q, atol=1e-9)
    with pytest.raises(WorldError, match="task"):
        world.set_state({**snap, "task": "robosuite/stack"})


def test_tcp_between_finger_pads(world):
    """The TCP is the finger-pad midpoint and tool +Z points down at the home pose."""
    s = world.robot_state()
    z_axis = s.tcp_matrix[:3, 2]
    assert z_axis[2] < -0.95
    pads = world.to_base(world.data.geom_xpos[world.pad_geom_ids])
    np.testing.assert_allclose(s.tcp_position, pads.mean(axis=0), atol=1e-9)


def test_unknown_camera_lists_cameras(world):
    """An unknown camera name lists the scene's cameras."""
    with pytest.raises(WorldError, match="agentview"):
        world.camera("nope")
