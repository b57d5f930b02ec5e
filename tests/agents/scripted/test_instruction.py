"""Tests for reading instructions into scripted-pilot steps."""

import pytest

from waa.agents.scripted.instruction import InstructionParseError, Selector, parse_instruction
from waa.world.registry import all_tasks

TASKS = all_tasks()


@pytest.mark.parametrize("spec", TASKS, ids=[t.name for t in TASKS])
def test_every_registered_instruction_parses(spec):
    """Every registered instruction (LIBERO-Pro, LIBERO-90, robosuite) reads into at least one step."""
    steps = parse_instruction(spec.instruction)
    assert steps and all(s.action for s in steps)


def test_spatial_between_and_not_between():
    """'between A and B' and 'not between A and B' keep both anchors and the negation."""
    (s,) = parse_instruction("pick the akita black bowl between the plate and the ramekin and place it on the plate")
    assert s.obj.noun == "akita black bowl"
    assert s.obj.selector == Selector("between", ("plate", "ramekin"))
    assert (s.relation, s.target.noun) == ("on", "plate")
    (s,) = parse_instruction(
        "pick the akita black bowl not between the plate and the ramekin and place it on the plate"
    )
    assert s.obj.selector.relation == "not_between"


@pytest.mark.parametrize(
    "text,relation,anchors,part",
    [
        (
            "pick up the black bowl next to the cookie box and place it on the plate",
            "next_to",
            ("cookie box",),
            "",
        ),
        ("pick the akita black bowl on the stove and place it on the plate", "on", ("stove",), ""),
        ("pick the akita black bowl from table center and place it on the plate", "center", (), ""),
        (
            "pick the akita black bowl in the top layer of the wooden cabinet and place it on the plate",
            "in",
            ("wooden cabinet",),
            "top",
        ),
    ],
)
def test_spatial_selectors(text, relation, anchors, part):
    """Each spatial phrase of the LIBERO spatial suites becomes its selector."""
    (s,) = parse_instruction(text)
    assert s.obj.selector == Selector(relation, anchors, part)


def test_open_drawer_then_put_inside():
    """'open the top layer … and put the bowl inside' is two steps; the second targets the opened drawer."""
    a, b = parse_instruction("open the top layer of the drawer and put the bowl inside")
    assert (a.action, a.part) == ("open", "top")
    assert (b.action, b.obj.noun, b.relation, b.target) == ("pick_place", "bowl", "in", None)


@pytest.mark.parametrize(
    "text,action",
    [("turn on the stove", "turn_on"), ("turn off the stove", "turn_off"), ("lift the red cube", "lift")],
)
def test_single_verb_tasks(text, action):
    """Stove and lift instructions map to their actions and objects."""
    (s,) = parse_instruction(text)
    assert s.action == action


def test_push_and_top_surface():
    """Push keeps its target region; 'on the top of the drawer' marks the top surface."""
    (p,) = parse_instruction("push the plate to the front of the stove")
    assert (p.action, p.relation, p.target.noun) == ("push", "front_of", "stove")
    (t,) = parse_instruction("put the wine bottle on the top of the drawer")
    assert (t.relation, t.target.noun, t.part) == ("on", "drawer", "top")


def test_restack_reads_goal_after_colon():
    """The restack instruction's goal (after the colon) names what goes on top."""
    (s,) = parse_instruction(
        "the green cube is on the red cube: restack them so the red cube is on top of the green cube"
    )
    assert (s.action, s.obj.noun, s.target.noun) == ("restack", "red cube", "green cube")


def test_unknown_instruction_is_refused():
    """An instruction of no known family raises with the unreadable part."""
    with pytest.raises(InstructionParseError, match="juggle"):
        parse_instruction("juggle three oranges")


def test_a_stack_to_carry_is_built_at_its_destination():
    """'stack A on B and place them in C' reads as B into C, then A onto B (no stack is carried)."""
    first, second = parse_instruction("stack the left bowl on the right bowl and place them in the tray")
    assert (first.obj.noun, first.relation, first.target.noun) == ("right bowl", "in", "tray")
    assert (second.obj.noun, second.relation, second.target.noun) == ("left bowl", "on", "right bowl")
    (only,) = parse_instruction("stack the black bowl at the front on the black bowl in the middle")
    assert only.relation == "on" and only.target.noun == "black bowl"
