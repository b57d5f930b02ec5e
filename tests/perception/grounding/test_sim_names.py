"""Words for simulator names: things, parts, goal regions, robot bodies, ordinals and their reading back."""

import pytest

from waa.perception.grounding.sim_names import (
    ORDER_RULE,
    ordinal,
    part_words,
    plural,
    robot_words,
    split_ordinal,
    thing_words,
)


@pytest.mark.parametrize(
    "label,words",
    [
        ("akita_black_bowl_2", "akita black bowl"),
        ("glazed_rim_porcelain_ramekin_1", "glazed rim porcelain ramekin"),
        ("cookies_1", "cookies box"),
        ("milk_1", "milk carton box"),
        ("cube", "red cube"),
        ("cubeB", "green cube"),
        ("living_room_table", "table"),
        ("wooden_cabinet_1", "wooden cabinet"),
    ],
)
def test_things_are_said_without_their_instance_number(label, words):
    """A label's words drop the instance number and add what the name leaves unsaid (a colour, box, can)."""
    assert thing_words(label) == words


def test_parts_robot_bodies_plurals_and_ordinals():
    """A handle belongs to its part, robot bodies are said as a person would, numbers read as ordinals."""
    assert part_words("top_drawer_handle") == "top drawer's handle" and part_words("knob") == "knob"
    assert robot_words("gripper0_leftfinger") == "the left finger"
    assert robot_words("robot0_link7") == "the arm's link 7" and robot_words("mount0_pedestal") == "the robot's stand"
    assert [plural(w) for w in ("bowl", "cookies box", "ramekin", "candy")] == [
        "bowls",
        "cookies boxes",
        "ramekins",
        "candies",
    ]
    assert [ordinal(k) for k in (1, 2, 3, 4, 11, 12, 13, 21, 22)] == [
        "1st",
        "2nd",
        "3rd",
        "4th",
        "11th",
        "12th",
        "13th",
        "21st",
        "22nd",
    ]


def test_an_ordinal_is_read_back_as_messages_state_it():
    """The phrase a message names a look-alike by, and a shorter one, give the number and the words."""
    assert split_ordinal(f"the 2nd of 3 akita black bowls {ORDER_RULE}") == ("the akita black bowls", 2)
    assert split_ordinal("1st akita black bowl") == ("akita black bowl", 1)
    assert split_ordinal("akita_black_bowl_2") == ("akita_black_bowl_2", None)
    assert split_ordinal("chefmate_8_frypan_1") == ("chefmate_8_frypan_1", None)
