"""Tests of the scripted push's approach behind the object."""

from types import SimpleNamespace

import numpy as np
import pytest

from waa.agents.scripted import push
from waa.agents.scripted.pilot import ScriptedPilot
from waa.tools import Feedback

BOX = np.array([[0.63, 0.0, -0.011], [0.68, 0.05, 0.016]])  # a pudding box beside a cabinet
FEASIBLE = Feedback(True, "action_3: feasible", {"feasible": True, "action_id": "action_3"})


def _pilot(z: float) -> ScriptedPilot:
    p = ScriptedPilot()
    p.view = SimpleNamespace(canvas=SimpleNamespace(tcp=[0.655, -0.015, z]), profile=None)
    return p


def _behind(p: ScriptedPilot, lowered_to: float | None):
    """Run ``push._behind`` with lowering drags that reach ``lowered_to`` (``None``: refused, nothing moves)."""

    def move(p, delta, axis, why):
        yield ("move_tcp_delta", {"axis": axis}, why)
        if lowered_to is None:
            return False
        p.view.canvas.tcp[2] = lowered_to
        return True

    gen = push._behind(p, "point_1", np.zeros(3), BOX, BOX.mean(0), np.array([0.0, 1.0, 0.0]), 0.021, 0.0, "pudding")
    assert next(gen)[0] == "preview_pose"
    assert gen.send(FEASIBLE)[0] == "execute_action"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(push, "move", move)
        call = gen.send(Feedback(True, "executed"))
        try:
            while True:
                assert call[0] == "move_tcp_delta"
                call = gen.send(Feedback(lowered_to is not None, "lowered" if lowered_to else "collides after 0%"))
        except StopIteration as stop:
            return stop.value


def test_a_lowering_stopped_above_the_object_gives_up_that_side():
    """Refused while the fingertips are still above the object's top, the pose counts as not found."""
    assert _behind(_pilot(0.07), None) is False


def test_a_lowering_that_reaches_push_height_is_kept():
    """Lowered to the push height (the box's bottom plus the push height), the pose is taken."""
    assert _behind(_pilot(0.07), BOX[0, 2] + 0.021) is True
