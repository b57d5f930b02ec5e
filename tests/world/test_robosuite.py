"""Tests for the robosuite world: lift, stack and our restack."""

import numpy as np
import pytest

from waa.world.robosuite_world import RobosuiteWorld

from .goals import settle


@pytest.fixture(scope="module")
def world():
    w = RobosuiteWorld()
    yield w
    w.close()


def _cube_top(world, name):
    box = world.privileged("test").object_aabb(name)
    return 0.5 * (box[0, :2] + box[1, :2]), box[1, 2]


@pytest.mark.parametrize("task", ["robosuite/lift", "robosuite/stack", "robosuite/restack"])
def test_not_solved_at_init(world, task):
    """Every robosuite task starts unsolved and observes."""
    world.reset(task, 3)
    assert world.success() is False
    obs = world.observe(["agentview"], 96)
    assert obs.frames["agentview"].rgb.std() > 5


def test_init_index_is_reproducible(world):
    """The same init index gives the same layout; another index a different one."""
    o = world.privileged("test")
    world.reset("robosuite/stack", 4)
    a = o.object_pose("cubeA")[0]
    world.reset("robosuite/stack", 4)
    b = o.object_pose("cubeA")[0]
    world.reset("robosuite/stack", 5)
    c = o.object_pose("cubeA")[0]
    np.testing.assert_allclose(a, b, atol=1e-9)
    assert np.linalg.norm(a - c) > 1e-3


def test_lift_success_after_raising_cube(world):
    """Lift is solved once the cube is held high above the table."""
    world.reset("robosuite/lift", 0)
    o = world.privileged("test")
    p, _ = o.object_pose("cube")
    o.set_object_pose("cube", p + [0, 0, 0.1])
    assert world.success() is True


def test_stack_success_after_teleport(world):
    """Stack is solved with the red cube resting on the green one."""
    world.reset("robosuite/stack", 1)
    o = world.privileged("test")
    xy, top = _cube_top(world, "cubeB")
    o.set_object_pose("cubeA", [xy[0], xy[1], top + 0.021])
    settle(world, 30)
    assert world.success() is True


def test_restack_starts_with_green_on_red(world):
    """Restack starts with B (green) resting on A (red)."""
    world.reset("robosuite/restack", 2)
    settle(world, 20)
    o = world.privileged("test")
    a, _ = o.object_pose("cubeA")
    b, _ = o.object_pose("cubeB")
    assert np.linalg.norm(a[:2] - b[:2]) < 0.01
    assert b[2] - a[2] == pytest.approx(0.045, abs=0.005)
    assert world.success() is False


def test_restack_success_after_teleport(world):
    """Restack is solved with B on the table and A resting on B, and not while A floats."""
    world.reset("robosuite/restack", 2)
    o = world.privileged("test")
    a, _ = o.object_pose("cubeA")
    o.set_object_pose("cubeB", [a[0] + 0.12, a[1], a[2] + 0.005])
    settle(world, 30)
    xy, top = _cube_top(world, "cubeB")
    o.set_object_pose("cubeA", [xy[0], xy[1], top + 0.08])
    assert world.success() is False  # in the air above B
    o.set_object_pose("cubeA", [xy[0], xy[1], top + 0.021])
    settle(world, 30)
    assert world.success() is True
