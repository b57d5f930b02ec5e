"""Validation of the motion settings."""

import numpy as np
import pytest

from waa.motion.config import (
    CollisionConfig,
    ExecutionConfig,
    IKConfig,
    MotionBounds,
    MotionConfig,
    PlannerConfig,
    TimingConfig,
)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        pytest.param(lambda: IKConfig(restarts=-1), r"restarts >= 0", id="ik-restarts"),
        pytest.param(
            lambda: IKConfig(position_tolerance=0.0),
            r"position_tolerance must be a positive finite number, got 0\.0",
            id="ik-position_tolerance",
        ),
        pytest.param(
            lambda: IKConfig(max_reach=float("nan")),
            r"max_reach must be a positive finite number, got nan",
            id="ik-max_reach",
        ),
        pytest.param(
            lambda: CollisionConfig(clearance=0.2),
            r"clearance must be in \[0, 0\.05\] m, got 0\.2",
            id="collision-clearance",
        ),
        pytest.param(
            lambda: PlannerConfig(dense_resolution=0.1, coarse_resolution=0.01),
            r"dense_resolution must not be coarser than coarse_resolution",
            id="planner-resolutions",
        ),
        pytest.param(lambda: PlannerConfig(attempts=0), r"attempts must be >= 1", id="planner-attempts"),
        pytest.param(
            lambda: PlannerConfig(simplify="smooth"),
            r"simplify must be 'fast', 'full' or 'none', got 'smooth'",
            id="planner-simplify",
        ),
        pytest.param(
            lambda: TimingConfig(velocity_scale=0.0),
            r"velocity_scale and acceleration_scale must be in \(0, 1\]",
            id="timing-velocity_scale",
        ),
        pytest.param(
            lambda: TimingConfig(max_velocity=(1.0,) * 6),
            r"max_velocity and max_acceleration need 7 entries",
            id="timing-max_velocity",
        ),
        pytest.param(
            lambda: MotionBounds(max_axis=-0.03),
            r"max_axis must be a positive finite number, got -0\.03",
            id="bounds-max_axis",
        ),
        pytest.param(
            lambda: ExecutionConfig(empty_grip_opening=0.0),
            r"empty_grip_opening must be a positive finite number, got 0\.0",
            id="execution-empty_grip_opening",
        ),
    ],
)
def test_invalid_settings_raise(make, message):
    """Out-of-range settings are rejected at construction with a ValueError."""
    with pytest.raises(ValueError, match=message):
        make()


def test_defaults_match_the_paper_bounds():
    """Default bounds are 3 cm per axis, 8 cm up, 8 cm total and 10 degrees."""
    b = MotionBounds()
    assert (b.max_axis, b.max_up, b.max_total, b.max_rotation_deg) == (0.03, 0.08, 0.08, 10.0)


def test_velocity_limits_are_capped_by_the_controller():
    """Scaled velocity limits never exceed what the world's controller can track."""
    cfg = MotionConfig()
    free = cfg.velocity_limits()
    capped = cfg.velocity_limits(controller_limit=1.0)
    assert np.all(capped <= 1.0 * cfg.timing.velocity_scale + 1e-12)
    assert np.all(free > capped)
