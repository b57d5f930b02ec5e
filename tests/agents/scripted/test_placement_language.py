"""Placement phrasing: 'in the <side> compartment of X' is a compartment, 'to the <side> ... of X' beside X."""

import pytest

from waa.agents.scripted.instruction import parse_instruction


@pytest.mark.parametrize(
    ("text", "relation", "part"),
    [
        ("pick up the red mug and place it to the right compartment of the caddy", "right_of", ""),
        ("pick up the book and place it in the right compartment of the caddy", "in", "right"),
        ("pick up the book and place it in the front compartment of the caddy", "in", "front"),
        ("put the white bowl to the right of the plate", "right_of", ""),
        ("put the bowl to the back of the plate", "behind", ""),
    ],
)
def test_side_words_after_to_name_a_region_beside(text, relation, part):
    """'to the <side> <noun> of X' reads as beside X; 'in the <side> compartment' keeps the compartment."""
    (s,) = parse_instruction(text)
    assert (s.relation, s.part) == (relation, part)
    assert s.target.noun in ("caddy", "plate")
