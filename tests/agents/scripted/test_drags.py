"""Tests for drags computed from the Canvas calibration."""

import numpy as np
import pytest

from waa.agents.scripted.drags import drag_for
from waa.harness import Harness
from waa.world import make_world


@pytest.fixture(scope="module")
def harness():
    world = make_world("robosuite/stack", 1)
    h = Harness(world)
    yield h
    h.close()
    world.close()


@pytest.mark.parametrize(
    "delta,axis",
    [([0.02, -0.015, 0.0], "horizontal"), ([0.0, 0.0, 0.025], "vertical"), ([0.0, 0.0, -0.02], "vertical")],
)
def test_drag_moves_tcp_by_intended_displacement(harness, delta, axis):
    """A drag the pilot computes from the Canvas moves the TCP by the intended displacement (within 3 mm)."""
    canvas = harness.build_canvas()
    start = harness.world.robot_state().tcp_position.copy()
    args = drag_for(canvas, harness.profile, canvas.tcp, delta, axis)
    assert args is not None
    _, fb = harness.call("move_tcp_delta", args)
    assert fb.ok, fb.message
    moved = harness.world.robot_state().tcp_position - start
    assert np.linalg.norm(moved - np.asarray(delta)) < 0.003, (moved, fb.message)
