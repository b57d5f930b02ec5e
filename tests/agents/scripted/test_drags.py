"""Tests for drags computed from the Canvas calibration."""

import numpy as np
import pytest

from waa.agents.scripted.drags import drag_for
from waa.harness import Harness
from waa.workspace.drag import panel_horizontal
from waa.world import make_world


@pytest.fixture(scope="module")
def harness():
    world = make_world("robosuite/stack", 1)
    h = Harness(world)
    yield h
    h.close()
    world.close()


def _drag(harness, delta, axis):
    """Draw the pilot's drag for ``delta`` on a fresh Canvas; returns (TCP motion, the view's horizontal)."""
    canvas = harness.build_canvas()
    start = harness.world.robot_state().tcp_position.copy()
    args = drag_for(canvas, harness.profile, canvas.tcp, delta, axis)
    assert args is not None
    panel, _ = harness.profile.to_panel(args["end"], canvas)
    _, fb = harness.call("move_tcp_delta", args)
    assert fb.ok, fb.message
    return harness.world.robot_state().tcp_position - start, panel_horizontal(panel.camera)


@pytest.mark.parametrize("delta", [[0.0, 0.0, 0.025], [0.0, 0.0, -0.02]])
def test_vertical_drag_moves_tcp_by_intended_displacement(harness, delta):
    """A vertical drag the pilot computes from the Canvas moves the TCP by the intended displacement (3 mm)."""
    moved, _ = _drag(harness, delta, "vertical")
    assert np.linalg.norm(moved - np.asarray(delta)) < 0.003, moved


def test_horizontal_drags_move_along_one_view_each(harness):
    """A horizontal drag moves along its view's horizontal direction only; a second drag (other view) finishes it."""
    goal = np.array([0.025, -0.005, 0.0])
    first, h = _drag(harness, goal, "horizontal")
    assert np.linalg.norm(first - (goal @ h) * h) < 0.003, first
    second, h2 = _drag(harness, goal - first, "horizontal")
    assert abs(h @ h2) < 0.2  # the other Contact view: its horizontal is nearly orthogonal
    assert np.linalg.norm(first + second - goal) < 0.004, first + second
