"""The control-rate recorder on a real world: a sample every control_rate/hz steps, state before the command."""

import numpy as np
import pytest

from waa.world.errors import WorldError
from waa.world.step_recorder import StepRecorder, steps_between_samples


@pytest.mark.parametrize(("hz", "every"), [(20, 1), (10, 2), (5, 4), (1, 20)])
def test_rates_that_divide_the_control_rate(hz, every):
    """A rate dividing the 20 Hz control rate samples every 20/hz steps."""
    assert steps_between_samples(hz, 20.0) == every


@pytest.mark.parametrize("hz", [7, 40, 0, -5])
def test_other_rates_are_refused(hz):
    """A rate that does not divide the control rate (or is not positive) is refused with the choices."""
    with pytest.raises(WorldError, match="recording rate|must be positive"):
        steps_between_samples(hz, 20.0)


def test_records_state_and_command_of_each_sampled_step(lift_world):
    """At 10 Hz a 6-step path gives 3 samples: the state before each sampled step and that step's target."""
    w = lift_world
    saved = w.get_state()
    chunks = []
    rec = StepRecorder(10.0, size=32, chunk_len=2, sink=chunks.append)
    try:
        rec.attach(w)
        q0 = w.robot_state().joint_positions
        path = q0 + np.linspace(0, 0.05, 6)[:, None] * np.array([1, 0, 0, 0, 0, 0, 0])
        t0 = w.sim_time
        w.follow_joint_path(path, settle=False)
        rest = rec.take()
    finally:
        rec.detach()
        w.set_state(saved)
    assert rec.samples == 3 and len(chunks) == 1 and len(chunks[0]["t"]) == 2 and len(rest["t"]) == 1
    assert np.allclose(chunks[0]["t"], [t0, t0 + 0.1])
    assert np.allclose(chunks[0]["joint_positions"][0], q0)
    assert np.allclose(chunks[0]["joint_target"], path[[0, 2]])
    assert chunks[0]["image/agentview"].shape == (2, 32, 32, 3) and chunks[0]["image/agentview"].dtype == np.uint8
    assert not w.step_observers


def test_unknown_camera_is_refused_at_attach(lift_world):
    """A camera the scene lacks is refused before any step, and nothing stays attached."""
    rec = StepRecorder(20.0, cameras=("agentview", "no_such_cam"))
    with pytest.raises(WorldError, match="unknown camera 'no_such_cam'"):
        rec.attach(lift_world)
    assert not lift_world.step_observers


def test_a_failing_render_stops_recording_not_the_robot(lift_world, monkeypatch):
    """A renderer error inside the recorder is kept in .error; the path is still executed to its end."""
    w = lift_world
    saved = w.get_state()
    rec = StepRecorder(20.0, size=16)

    def broken(*_):
        raise RuntimeError("GL context lost")

    monkeypatch.setattr(rec, "_rgb", broken)
    try:
        rec.attach(w)
        q0 = w.robot_state().joint_positions
        result = w.follow_joint_path(q0 + np.linspace(0, 0.03, 4)[:, None] * np.eye(7)[0], settle=False)
    finally:
        rec.detach()
        w.set_state(saved)
    assert result.steps == 4 and rec.samples == 0 and rec.error == "RuntimeError: GL context lost"
