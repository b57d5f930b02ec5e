"""Tests of choosing one look-alike from the instruction's spatial words."""

import numpy as np

from waa.agents.scripted.instruction import Selector
from waa.agents.scripted.select import choose_instance

BOWLS = {"bowl_1": np.array([0.40, -0.13, 0.02]), "bowl_2": np.array([0.40, 0.05, 0.02])}


def test_left_and_right_are_the_scene_cameras():
    """LIBERO's 'left' bowl starts in its left init region, at -y of the robot base (the camera faces the robot)."""
    assert choose_instance(BOWLS, Selector("left")) == "bowl_1"
    assert choose_instance(BOWLS, Selector("right")) == "bowl_2"


def test_front_is_the_far_side_of_the_table():
    """'at the front' is the larger x: nearer the scene camera."""
    cands = {"a": np.array([0.74, 0.15, 0.0]), "b": np.array([0.60, 0.19, 0.0])}
    assert choose_instance(cands, Selector("front")) == "a"
    assert choose_instance(cands, Selector("back")) == "b"


def test_the_middle_one_is_the_middle_of_every_look_alike():
    """With the front bowl bound to another phrase, 'the middle bowl' is the middle of all three, not of two."""
    row = {
        "front": np.array([0.74, 0.16, 0.0]),
        "middle": np.array([0.58, 0.20, 0.0]),
        "back": np.array([0.49, 0.06, 0.0]),
    }
    left = {k: v for k, v in row.items() if k != "front"}
    assert choose_instance(left, Selector("middle"), among=row) == "middle"
    assert choose_instance(row, Selector("middle")) == "middle"


def test_on_top_of_is_above_the_anchors_top_side():
    """'the bowl on top of the cabinet' is the look-alike above the cabinet's top side, even when
    another (in its drawer) lies nearer the cabinet's centre in plan; with none above, the nearest."""
    top = np.array([0.729, -0.213, 0.215])  # the cabinet's centroid in plan, at its top side
    cands = {"in_drawer": np.array([0.757, -0.150, 0.181]), "on_top": np.array([0.644, -0.271, 0.247])}
    assert choose_instance(cands, Selector("on", ("cabinet",)), [top]) == "on_top"
    low = {"near": np.array([0.70, -0.20, 0.03]), "far": np.array([0.40, 0.10, 0.03])}
    assert choose_instance(low, Selector("on", ("cabinet",)), [top]) == "near"
    # a stove's box top is its frame (4.7 cm): the bowl on its burner is centred just below it
    stove = np.array([0.393, -0.107, 0.0469])
    bowls = {"on_cabinet": np.array([0.671, -0.280, 0.246]), "on_burner": np.array([0.392, -0.135, 0.0449])}
    assert choose_instance(bowls, Selector("on", ("stove",)), [stove]) == "on_burner"
