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
    "make",
    [
        lambda: IKConfig(restarts=-1),
        lambda: IKConfig(position_tolerance=0.0),
        lambda: IKConfig(max_reach=float("nan")),
        lambda: CollisionConfig(clearance=0.2),
        lambda: PlannerConfig(dense_resolution=0.1, coarse_resolution=0.01),
        lambda: PlannerConfig(attempts=0),
        lambda: PlannerConfig(simplify="smooth"),
        lambda: TimingConfig(velocity_scale=0.0),
        lambda: TimingConfig(max_velocity=(1.0,) * 6),
        lambda: MotionBounds(max_axis=-0.03),
        lambda: ExecutionConfig(empty_grip_opening=0.0),
    ],
)
def test_invalid_settings_raise(make):
    """Out-of-range settings are rejected at construction with a ValueError."""
    with pytest.raises(ValueError):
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
