"""Tests of the hinged-door skill's geometry and of the microwave family it solves."""

import numpy as np
import pytest

from waa.agents.scripted.hinge import door_frame
from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task

# boxes as sim grounding reported them (base frame): a shut door facing +y with its hinge at +x,
# and a door facing -y with its hinge at -x, open about 81 deg
_TOP_A = [[0.535, -0.343, 0.195], [0.775, -0.176, 0.231]]
_SHUT = ([[0.569, -0.16, 0.014], [0.828, -0.097, 0.195]], [0.70, -0.142, 0.116])
_TOP_B = [[0.535, 0.283, 0.195], [0.774, 0.45, 0.195]]
_OPEN = ([[0.462, 0.003, 0.013], [0.526, 0.26, 0.195]], [0.495, 0.126, 0.107])


def test_shut_door_hinge_and_axes():
    """A shut door: the front normal points out of the top's footprint, the hinge is at the door's far end."""
    f = door_frame(_SHUT[0], _SHUT[1], _TOP_A)
    assert np.allclose(f.normal, [0, 1, 0]) and np.allclose(f.closed, [-1, 0, 0])
    assert f.hinge[0] == pytest.approx(0.828) and f.hinge[1] == pytest.approx(-0.16)
    assert f.angle < np.radians(5)


def test_open_door_reads_past_the_perpendicular():
    """An open door's box is read as the door past 90 deg, so the start of a shutting sweep lies outside it."""
    f = door_frame(_OPEN[0], _OPEN[1], _TOP_B)
    assert np.allclose(f.normal, [0, -1, 0]) and np.allclose(f.closed, [1, 0, 0])
    assert np.pi / 2 < f.angle < np.radians(110)
    assert f.angle_of(f.point(0.3, 0.2, 0.1)) == pytest.approx(0.3)


def test_bad_boxes_are_refused():
    """Boxes that are not min/max corners give a clear error."""
    with pytest.raises(ValueError, match="min/max corners"):
        door_frame([[0, 0, 0]], [0, 0, 0], _TOP_A)


@pytest.mark.slow
def test_close_the_microwave(tmp_path):
    """'close the microwave' (libero/90/33, init 2, the door open past 90 deg): pushed shut round its hinge."""
    res = run_task("libero/90/33", 2, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason


@pytest.mark.slow
def test_open_the_microwave(tmp_path):
    """'open the microwave' (libero/90/35, init 2): the handle pulled ajar, then the inner face pushed round."""
    res = run_task("libero/90/35", 2, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
