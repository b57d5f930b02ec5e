"""Tests for the LIBERO-Pro / LIBERO world (real MuJoCo scenes)."""

import numpy as np
import pytest

from waa.world import make_world
from waa.world.errors import WorldError
from waa.world.libero import LiberoWorld
from waa.world.registry import all_tasks

from .goals import teleport_to_goal

# One task per suite in the default run; the goals are teleportable (on / in / open).
SUITE_TASKS = {
    "libero_pro/object_swap/0": 0,
    "libero_pro/object_task/3": 7,
    "libero_pro/goal_swap/8": 2,
    "libero_pro/goal_task/0": 11,
    "libero_pro/spatial_swap/0": 3,
    "libero_pro/spatial_task/4": 49,
    "libero/90/0": 0,
}


@pytest.fixture(scope="module")
def world():
    w = LiberoWorld()
    yield w
    w.close()


@pytest.mark.parametrize("task,init", SUITE_TASKS.items())
def test_builds_resets_observes(world, task, init):
    """A task of every suite builds, resets, observes, and is not solved at its init state."""
    world.reset(task, init)
    obs = world.observe(["agentview", "robot0_eye_in_hand"], 128)
    for frame in obs.frames.values():
        assert frame.rgb.shape == (128, 128, 3) and frame.rgb.std() > 5
        assert np.isfinite(frame.depth).mean() > 0.5
    assert obs.robot.joint_positions.shape == (7,)
    assert 0.0 < obs.robot.gripper_opening < 0.09
    assert world.success() is False
    if task.startswith("libero_pro/"):
        teleport_to_goal(world)
        assert world.success() is True, f"{task}: teleported into the goal but the check says no"


def test_init_states_differ(world):
    """Different init indices give different object layouts."""
    world.reset("libero_pro/spatial_swap/0", 0)
    o = world.privileged("test")
    a = o.object_pose("akita_black_bowl_1")[0]
    world.reset("libero_pro/spatial_swap/0", 5)
    b = o.object_pose("akita_black_bowl_1")[0]
    assert np.linalg.norm(a - b) > 1e-3


def test_refuses_other_family(world):
    """A robosuite task is refused by the LIBERO world with the reason."""
    with pytest.raises(WorldError, match="robosuite"):
        world.reset("robosuite/lift", 0)


@pytest.mark.slow
@pytest.mark.parametrize("spec", all_tasks("libero_pro") + all_tasks("libero/90"), ids=lambda t: t.name)
def test_every_task_builds(spec):
    """Every LIBERO task builds and resets (slow: ~10 s per task)."""
    with make_world(spec.name, spec.num_init_states - 1) as w:
        assert w.instruction == spec.instruction
        assert w.success() is False
