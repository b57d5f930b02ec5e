"""The wording rule: numbers only as ranges or bounds, no coordinates."""

from __future__ import annotations

import pytest

from waa.skills.wording import wording_problems


@pytest.mark.parametrize(
    "text",
    ["lift 3-5 cm", "between 2 and 4 cm", "2 cm to 4 cm", "at most 10 degrees", "about 2 cm", "±1 cm", "two fingers"],
)
def test_ranges_bounds_and_plain_counts_pass(text):
    """Ranges, bounded or approximate values and unit-less counts are allowed."""
    assert wording_problems(text) == []


@pytest.mark.parametrize(
    ("text", "found"),
    [("lift 5 cm", "'5 cm' is a fixed number"), ("turn 30 deg", "'30 deg' is a fixed number")],
)
def test_fixed_numbers_are_refused_with_the_fix(text, found):
    """A bare number with a unit is refused and the message says how to write it."""
    ((line, msg),) = wording_problems(text)
    assert line == 0 and msg.startswith(found) and "tentative range" in msg


def test_coordinates_are_refused_on_their_line():
    """A coordinate triple (or quaternion) is refused on the line it is written."""
    problems = wording_problems("first line\ngo to [0.1, -0.2, 0.3]\nq (0, 0, 0, 1)")
    assert [ln for ln, _ in problems] == [1, 2] and all("looks like coordinates" in m for _, m in problems)
