"""Tests of reading an object's scene name off a failed detection's candidate list."""

from waa.agents.scripted.naming import candidates_in, match_candidate
from waa.perception.grounding.sim_names import PRIVILEGED_KEY

MESSAGE = {
    PRIVILEGED_KEY: {
        "candidates": [
            "chefmate_8_frypan_1",
            "flat_stove_1",
            "flat_stove_1/burner",
            "flat_stove_1/knob",
            "table",
            "white_bowl_1",
            "wooden_two_layer_shelf_1",
        ],
        "regions": ["kitchen_table_flat_stove_init_region", "flat_stove_1_cook_region"],
    }
}


def test_candidates_are_read_from_the_data_not_the_goal_regions():
    """The candidates are the privileged data's objects, fixtures and parts; goal regions are not among them."""
    names = candidates_in(MESSAGE)
    assert names[0] == "chefmate_8_frypan_1" and names[-1] == "wooden_two_layer_shelf_1"
    assert "flat_stove_1_cook_region" not in names
    assert candidates_in({}) == [] and candidates_in(None) == []


def test_a_frying_pan_is_the_frypan():
    """'frying' shares its start with 'frypan' and 'pan' lies inside it."""
    assert match_candidate("frying pan", candidates_in(MESSAGE)) == "chefmate_8_frypan_1"


def test_no_match_when_nothing_or_two_candidates_spell_it():
    """Nothing spelled, or a tie between two look-alikes: no guess."""
    assert match_candidate("red mug", candidates_in(MESSAGE)) is None
    assert match_candidate("bowl", ["white_bowl_1", "black_bowl_2"]) is None
    assert match_candidate("shelf", candidates_in(MESSAGE)) == "wooden_two_layer_shelf_1"


def test_the_white_mug_is_not_the_yellow_and_white_one():
    """A name with a colour the query does not say loses to a plain one; an exact colour match wins."""
    from waa.agents.scripted.naming import closest_colours, extra_colours

    mugs = ["white_yellow_mug_1", "porcelain_mug_1", "red_coffee_mug_1"]
    assert extra_colours("white mug", "white_yellow_mug_1") == {"yellow"}
    assert not extra_colours("yellow and white mug", "white_yellow_mug_1")
    assert closest_colours("white mug", mugs) == "porcelain_mug_1"
    assert closest_colours("yellow and white mug", mugs) == "white_yellow_mug_1"
    assert closest_colours("red mug", mugs) == "red_coffee_mug_1"
