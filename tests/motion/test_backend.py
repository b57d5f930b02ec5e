"""The motion facade's per-turn planner seeding."""

import pytest

from waa.motion import MotionBackend


def test_seed_turn_is_stable_and_distinct(lift_world):
    """The same (task, init, turn) always gives the same seed; another turn gives another, and the planner takes it."""
    motion = MotionBackend(lift_world)
    a = motion.seed_turn("robosuite/lift", 3, 1)
    assert a == MotionBackend(lift_world).seed_turn("robosuite/lift", 3, 1)
    b = motion.seed_turn("robosuite/lift", 3, 2)
    assert a != b and motion.turn_seed == b == motion.rehearsal.planner.seed
    assert motion.rehearsal.planner.searches == 0


def test_seed_turn_refuses_bad_arguments(lift_world):
    """A missing task or a negative turn is refused with what was given."""
    motion = MotionBackend(lift_world)
    with pytest.raises(ValueError, match="task name"):
        motion.seed_turn("", 0, 1)
    with pytest.raises(ValueError, match="non-negative int turn, got -2"):
        motion.seed_turn("robosuite/lift", 0, -2)
