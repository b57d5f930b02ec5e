"""Tests for turning a held object to fit a slot."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.agents.scripted.fit import (
    FIT_HEIGHTS,
    SHIFT_M,
    SHIFTS,
    closing_yaw_deg,
    fitting_yaws,
    slot_tries,
    square_tries,
)


def _top_down(closing_deg: float) -> list[float]:
    """A top-down hand (+Z down) whose closing direction (+X) lies at ``closing_deg`` in the x-y plane."""
    down = Rotation.from_euler("x", 180, degrees=True)
    return list((Rotation.from_euler("z", closing_deg, degrees=True) * down).as_quat())


@pytest.mark.parametrize("closing", [0.0, 54.0, -120.0, 179.0])
def test_closing_yaw_reads_the_tool_x_axis(closing):
    """The closing yaw is the tool +X direction's angle in the base plane."""
    assert closing_yaw_deg(_top_down(closing)) == pytest.approx(closing, abs=1e-6)


def test_narrow_along_x_turns_the_closing_direction_onto_x():
    """A slot 5.6 cm deep in x and 12.4 cm wide in y: both turns put the closing direction along x."""
    box = [[0.35, -0.206, -0.02], [0.406, -0.082, 0.051]]
    turns = fitting_yaws(_top_down(54.0), box)
    assert turns == sorted(turns, key=abs) and len(turns) == 2
    for t in turns:
        after = closing_yaw_deg(_top_down(54.0 + t))
        assert abs(np.sin(np.radians(after))) < 1e-6


def test_narrow_along_y_and_square_slots():
    """A slot narrow in y asks for the closing direction along y; a square one asks for nothing."""
    (first, _) = fitting_yaws(_top_down(10.0), [[0.0, 0.0, 0.0], [0.2, 0.05, 0.1]])
    assert abs(np.cos(np.radians(10.0 + first))) < 1e-6
    assert fitting_yaws(_top_down(10.0), [[0.0, 0.0, 0.0], [0.123, 0.124, 0.1]]) == []


def test_slot_tries_shift_across_the_narrow_side_then_rise():
    """Each fitting turn is tried low at every shift across the narrow side, then higher, centred."""
    box = [[0.0, 0.0, 0.0], [0.05, 0.2, 0.1]]
    tries = slot_tries(_top_down(30.0), box)
    assert len(tries) == 2 * (len(SHIFTS) + len(FIT_HEIGHTS) - 1)
    low = tries[: len(SHIFTS)]
    assert {h for h, _, _ in low} == {FIT_HEIGHTS[0]}
    assert [round(dx / SHIFT_M) for _, _, (dx, _) in low] == list(SHIFTS)
    assert all(dy == 0.0 for _, _, (_, dy) in tries)
    assert abs(tries[0][1]) <= abs(tries[-1][1])


def test_square_slot_tries_align_with_either_side():
    """A square slot gets turns putting the closing direction along x or y; an elongated one gets none here."""
    square = [[0.0, 0.0, 0.0], [0.123, 0.124, 0.1]]
    tries = square_tries(_top_down(30.0), square)
    turns = [y for _, y, _ in tries]
    assert turns == sorted(turns, key=abs) and len(set(turns)) == 4
    for t in set(turns):
        after = np.radians(30.0 + t)
        assert min(abs(np.sin(after)), abs(np.cos(after))) < 1e-6
    assert square_tries(_top_down(30.0), [[0.0, 0.0, 0.0], [0.05, 0.2, 0.1]]) == []
