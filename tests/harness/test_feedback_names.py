"""What the pilot reads names no simulator internal: grounding and planner feedback through the harness.

The scene has look-alikes (two akita black bowls) and a cabinet; the checks compare each message with
every body, geom, site and label name of the world, and find those names in the feedback's privileged data.
"""

import re

import pytest

from waa.harness import Harness
from waa.perception.grounding.sim_entities import scene_entities
from waa.perception.grounding.sim_names import ORDER_RULE, PRIVILEGED_KEY
from waa.world import make_world

TASK = "libero_pro/spatial_task/0"  # two akita black bowls, a plate, a ramekin, a cabinet


@pytest.fixture(scope="module")
def harness():
    world = make_world(TASK, 5)
    h = Harness(world)
    h.build_canvas()
    yield h
    h.close()
    world.close()


@pytest.fixture(scope="module")
def internal(harness) -> set[str]:
    """The world's own names that are no plain word (they hold ``_``, ``/``, a digit or a capital)."""
    w = harness.world
    m = w.model
    names = {m.body(i).name for i in range(m.nbody)} | {m.geom(i).name for i in range(m.ngeom)}
    names |= {m.site(i).name for i in range(m.nsite)} | set(w.geom_labels) | {e.label for e in scene_entities(w)}
    return {n for n in names if n and re.search(r"[_/0-9A-Z]", n)}


def _named(text: str, names: set[str]) -> list[str]:
    return [n for n in names if re.search(r"(?<![A-Za-z0-9_/])" + re.escape(n) + r"(?![A-Za-z0-9_])", text)]


def _shown(data: dict) -> str:
    """Everything in a feedback's data but its privileged parts, as text."""

    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k != PRIVILEGED_KEY}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v

    return repr(strip(data))


def test_a_look_alike_is_named_by_its_number_and_the_rule(harness, internal):
    """'black bowl' is answered with which of the two bowls it is, counted from the left in the NOW view;
    the message names no body, geom or site, and the label is in the privileged data."""
    harness.build_canvas()
    _, fb = harness.call("detect_region", {"query": "black bowl"})
    assert fb.ok
    assert re.search(rf"'black bowl' is the (1st|2nd) of 2 akita black bowls {ORDER_RULE}", fb.message), fb.message
    assert "the other akita black bowls: the " in fb.message
    assert _named(fb.message, internal) == [] and _named(_shown(fb.data), internal) == []
    names = fb.data[PRIVILEGED_KEY]
    assert names["label"] in internal and {i["label"] for i in names["instances"]} >= {names["label"]}
    number = re.search(r"is the (\d)", fb.message)[1]
    _, again = harness.call("detect_region", {"query": f"the {number}{'st' if number == '1' else 'nd'} black bowl"})
    assert again.data[PRIVILEGED_KEY]["label"] == names["label"]  # the number reads back as the same bowl


def test_a_no_match_lists_the_scene_in_words(harness, internal):
    """A refused query lists the candidates in words; their labels are privileged data."""
    _, fb = harness.call("detect_region", {"query": "purple elephant"})
    assert not fb.ok and "candidates are: 2 akita black bowls" in fb.message
    assert _named(fb.message, internal) == []
    names = fb.data[PRIVILEGED_KEY]
    assert (
        "plate_1" in names["candidates"] and names["regions"] and not set(names["regions"]) & set(names["candidates"])
    )


def test_a_planner_refusal_names_no_geom(harness, internal):
    """A pose pressed into the table by something on it is refused with what the hand touches in words; the
    contacts' simulator names are in the feasibility record's privileged data."""
    refused = None
    for query in ("ramekin", "black bowl", "cookies box", "plate"):
        _, fb = harness.call("locate_point", {"query": query})
        assert fb.ok and _named(fb.message, internal) == []
        _, fb = harness.call("preview_pose", {"point_id": fb.data["point_id"], "offset_xyz_m": [0.0, 0.0, -0.03]})
        if fb.ok and fb.data["feasibility"]["reason"] == "target_in_collision":
            refused = fb
            break
    assert refused is not None, "no pose in the table was refused for a collision"
    assert " touches the " in refused.message, refused.message
    assert _named(refused.message, internal) == [] and _named(_shown(refused.data), internal) == []
    listed = refused.data["feasibility"][PRIVILEGED_KEY]["contacts"]
    assert listed and all(c["robot_part"] in internal or c["robot_part"].startswith("held ") for c in listed)
    assert any(c["other"] in set(harness.world.geom_labels) for c in listed)


def test_a_grasp_refusal_says_the_region_in_words(harness, internal):
    """Grasps asked of a goal region are refused naming the region as the pilot was told it."""
    _, fb = harness.call("detect_region", {"query": "top of the cabinet"})
    assert fb.ok and "is the top side of the wooden cabinet" in fb.message
    _, fb = harness.call("propose_grasps", {"region_id": fb.data["region_id"]})
    assert not fb.ok and fb.message.startswith("the top side of the wooden cabinet is a goal region")
    assert _named(fb.message, internal) == []
