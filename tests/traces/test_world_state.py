"""A recorded simulator state restores the world exactly (branching from any recorded turn)."""

import numpy as np
import pytest

from tests.traces.fakes import turn_kwargs
from waa.traces import EpisodeTrace, EpisodeWriter


@pytest.fixture(scope="module")
def world():
    from waa.world import make_world

    w = make_world("robosuite/lift", 0)
    yield w
    w.close()


def test_recorded_state_restores_world(tmp_path, info, world):
    """State saved in turn 1, after the gripper closed, brings the world back to turn 1 exactly."""
    w = EpisodeWriter(tmp_path, info)
    before = world.get_state()
    opening = world.robot_state().gripper_opening
    w.record_turn(**(turn_kwargs(1) | {"state": before}))
    world.close_gripper()
    assert world.get_state() != before
    w.record_turn(**(turn_kwargs(2) | {"state": world.get_state()}))
    w.close()
    trace = EpisodeTrace.open(tmp_path)
    world.set_state(trace.load_state(trace.turn(1)))
    after = world.get_state()
    assert after == before
    np.testing.assert_allclose(world.robot_state().gripper_opening, opening, atol=1e-12)
