"""Tests of the drag displacement bounds."""

import numpy as np
import pytest

from waa.workspace.bounds import DragBounds, bound_drag_delta


def test_within_bounds_is_unchanged():
    """A small displacement passes unchanged with no note."""
    d, note = bound_drag_delta([0.01, -0.02, 0.05])
    assert np.allclose(d, [0.01, -0.02, 0.05]) and note == ""


@pytest.mark.parametrize(
    "delta, expected",
    [
        ([0.06, 0.0, 0.0], [0.03, 0.0, 0.0]),  # horizontal axis limit
        ([0.0, 0.0, -0.09], [0.0, 0.0, -0.03]),  # downward limit
        ([0.0, 0.0, 0.12], [0.0, 0.0, 0.08]),  # upward limit
        ([0.03, 0.0, 0.08], None),  # total above 8 cm: shortened along its direction
    ],
)
def test_oversized_displacements_are_shortened_along_their_direction(delta, expected):
    """Each limit shortens the displacement without changing its direction."""
    d, note = bound_drag_delta(delta)
    assert note
    v = np.asarray(delta)
    assert np.allclose(np.cross(d, v), 0.0, atol=1e-12) and d @ v > 0
    if expected is not None:
        assert np.allclose(d, expected)
    else:
        assert abs(np.linalg.norm(d) - 0.08) < 1e-9
    assert np.all(np.abs(d[:2]) <= 0.03 + 1e-12) and -0.03 - 1e-12 <= d[2] <= 0.08 + 1e-12


def test_bad_input():
    """Non-finite displacements and non-positive bounds are refused."""
    with pytest.raises(ValueError):
        bound_drag_delta([0.0, np.nan, 0.0])
    with pytest.raises(ValueError):
        DragBounds(max_axis=0.0)
