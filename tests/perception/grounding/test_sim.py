"""Tests for the ``sim`` grounding backend on real robosuite and LIBERO-Pro scenes."""

import re

import numpy as np
import pytest

from waa.perception.grounding.base import (
    GroundingError,
    NoMatchError,
    NotVisibleError,
    UnknownGroundingError,
    grounding_names,
    make_grounding,
)
from waa.perception.grounding.sim import SimGrounding, SimGroundingConfig
from waa.perception.grounding.sim_names import PRIVILEGED_KEY
from waa.world import make_world

GOAL = "libero_pro/goal_task/0"
SPATIAL = "libero_pro/spatial_task/0"
OBJECT = "libero_pro/object_task/0"

# The objects, fixtures and regions each scene's instructions talk about.
# (ordered so that the scene-specific tests after the parametrised one reuse its world)
INSTRUCTION_QUERIES = {
    "robosuite/lift": {"the red cube": "cube"},
    "robosuite/stack": {"red cube": "cubeA", "the green cube": "cubeB"},
    OBJECT: {
        "alphabet soup": "alphabet_soup_1",
        "cream cheese": "cream_cheese_1",
        "tomato sauce": "tomato_sauce_1",
        "milk": "milk_1",
        "butter": "butter_1",
        "salad dressing": "salad_dressing_1",
        "basket": "basket_1",
        "inside the basket": "basket_1_contain_region",
    },
    SPATIAL: {
        "the plate": "plate_1",
        "the ramekin": "glazed_rim_porcelain_ramekin_1",
        "cookie box": "cookies_1",
        "top of the cookies box": "cookies_1",
        "the wooden cabinet": "wooden_cabinet_1",
        "stove": "flat_stove_1",
        "top of the cabinet": "wooden_cabinet_1_top_side",
    },
    GOAL: {
        "black bowl": "akita_black_bowl_1",
        "wine bottle": "wine_bottle_1",
        "cream cheese": "cream_cheese_1",
        "rack": "wine_rack_1",
        "plate": "plate_1",
        "bottom drawer of the cabinet": "wooden_cabinet_1/bottom_drawer",
        "top layer of the drawer": "wooden_cabinet_1/top_drawer",
        "middle drawer handle": "wooden_cabinet_1/middle_drawer_handle",
        "stove knob": "flat_stove_1/knob",
        "the front of the stove": "main_table_stove_front_region",
        "the top of the drawer": "wooden_cabinet_1_top_side",
        "stove burner": "flat_stove_1/burner",
        "top of the rack": "wine_rack_1_top_region",
    },
}


class _Worlds:
    """One world alive at a time (each LIBERO env holds a lot of memory)."""

    def __init__(self) -> None:
        self.task, self.world = None, None

    def get(self, task):
        if task != self.task:
            self.close()
            self.world, self.task = make_world(task, 0), task
        return self.world

    def close(self) -> None:
        if self.world is not None:
            self.world.close()
        self.task, self.world = None, None


@pytest.fixture(scope="module")
def worlds():
    w = _Worlds()
    yield w
    w.close()


@pytest.fixture(scope="module")
def fast():
    """A backend that uses the given view only (matching tests need no extra viewpoints)."""
    return make_grounding("sim", SimGroundingConfig(extra_views=0))


@pytest.fixture(scope="module")
def full():
    return make_grounding("sim")


def _view(world):
    return world.camera("agentview", 256, 256)


def _geom_box(world, label):
    """Privileged bounds of a label, a part (its geoms) or a site, for checking answers."""
    from waa.perception.grounding.sim_entities import scene_entities, site_box

    e = next(e for e in scene_entities(world) if e.label == label)
    if e.site >= 0:
        return site_box(world, e.site)
    if e.kind in ("object", "fixture"):
        return world.privileged("test").object_aabb(label)
    m, d = world.model, world.data
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    pts = [
        world.to_base(
            (m.geom_aabb[g, :3] + signs * m.geom_aabb[g, 3:]) @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
        )
        for g in e.geoms
    ]
    pts = np.concatenate(pts)
    return np.stack([pts.min(axis=0), pts.max(axis=0)])


def test_sim_backend_is_privileged_and_recorded(worlds, fast):
    """The backend declares itself privileged, its answers say so, and the world records it."""
    world = worlds.get("robosuite/lift")
    world.privileged_uses.clear()
    region = fast.detect_region(world, "cube", _view(world))
    assert SimGrounding.privileged and region.privileged and region.backend == "sim"
    assert "grounding: sim" in world.privileged_uses


def test_no_match_lists_candidates(worlds, fast):
    """An unknown thing is refused with the scene's candidates; a wrong colour does not match."""
    world = worlds.get("robosuite/lift")
    with pytest.raises(NoMatchError, match=r"no match for 'banana'.*candidates are: .*cube") as err:
        fast.detect_region(world, "banana", _view(world))
    assert "cube" in err.value.candidates
    with pytest.raises(NoMatchError, match=r"no match for 'green cube'.*candidates are: .*cube"):
        fast.detect_region(world, "green cube", _view(world))


@pytest.mark.parametrize("query", ["", "   ", "the", 42])
def test_empty_query_is_refused(worlds, fast, query):
    """A query without words naming a thing gets its own error, not a no-match."""
    world = worlds.get("robosuite/lift")
    message = (
        r"query 'the' has no words that name a thing"
        if query == "the"
        else r"query must be a non-empty string naming something in the scene, got " + re.escape(repr(query))
    )
    with pytest.raises(GroundingError, match=message) as err:
        fast.detect_region(world, query, _view(world))
    assert not isinstance(err.value, NoMatchError)


def test_locate_point_cache_and_refresh(worlds, fast):
    """The same query in the same state is answered from the cache unless a refresh is forced."""
    world = worlds.get("robosuite/lift")
    view = _view(world)
    a = fast.locate_point(world, "red cube", view)
    assert fast.locate_point(world, "red cube", view) is a
    b = fast.locate_point(world, "red cube", view, force_refresh=True)
    assert b is not a and np.allclose(a.position, b.position)


def test_fused_views_complete_the_object(worlds, fast, full):
    """Extra viewpoints add the far side of an object the given view cannot see."""
    world = worlds.get("robosuite/lift")
    view = _view(world)
    one = fast.detect_region(world, "cube", view)
    many = full.detect_region(world, "cube", view)
    assert len(many.points) > len(one.points)
    p, _ = world.privileged("test").object_pose("cube")
    assert np.linalg.norm(many.centroid[:2] - p[:2]) < 0.005
    assert len(many.context) > 100


@pytest.mark.parametrize("task", list(INSTRUCTION_QUERIES))
def test_resolves_instruction_objects(worlds, fast, task):
    """Every object, part and region an instruction mentions resolves, with its points on it."""
    world = worlds.get(task)
    view = _view(world)
    for query, label in INSTRUCTION_QUERIES[task].items():
        region = fast.detect_region(world, query, view)
        assert region.label == label, f"{query!r} -> {region.label}"
        lo, hi = _geom_box(world, label)
        inside = np.all((region.points >= lo - 0.01) & (region.points <= hi + [0.01, 0.01, 0.06]), axis=1)
        assert inside.mean() > 0.95, f"{query!r}: points off the {label}"
        assert region.mask.sum() > 0 and region.bbox is not None
        uv, _ = view.project(region.centroid)
        u0, v0, u1, v1 = region.bbox
        assert u0 - 2 <= uv[0] <= u1 + 2 and v0 - 2 <= uv[1] <= v1 + 2


def test_within_restricts_to_a_region(worlds, fast):
    """A handle searched inside the top drawer is the top drawer's; inside the plate there is none."""
    world = worlds.get(GOAL)
    view = _view(world)
    drawer = fast.detect_region(world, "top drawer", view)
    handle = fast.detect_region(world, "drawer handle", view, within=drawer)
    assert handle.label == "wooden_cabinet_1/top_drawer_handle"
    assert drawer.contains(handle.points, 0.011).all()
    plate = fast.detect_region(world, "plate", view)
    with pytest.raises(NotVisibleError, match="visible inside the plate;"):
        fast.detect_region(world, "drawer handle", view, within=plate)


def test_locate_point_anchors(worlds, full):
    """Anchors: the plate's centre on its surface, the stove-front region, a handle's centroid."""
    world = worlds.get(GOAL)
    view = _view(world)
    oracle = world.privileged("test")
    plate = full.locate_point(world, "centre of the plate", view)
    p, _ = oracle.object_pose("plate_1")
    assert plate.on == "plate_1" and np.linalg.norm(plate.position[:2] - p[:2]) < 0.015
    lo, hi = oracle.object_aabb("plate_1")
    assert lo[2] - 0.005 < plate.position[2] < hi[2] + 0.005
    assert plate.pixel is not None and view.in_image(plate.pixel)[0]
    on_plate = full.locate_point(world, "the centre", view, within=full.detect_region(world, "plate", view))
    assert on_plate.on == "plate_1" and np.linalg.norm(on_plate.position - plate.position) < 0.005
    front = full.locate_point(world, "front of the stove", view)
    site = oracle.site_position("main_table_stove_front_region")
    assert np.linalg.norm(front.position[:2] - site[:2]) < 0.01
    handle = full.locate_point(world, "top drawer handle", view)
    lo, hi = _geom_box(world, "wooden_cabinet_1/top_drawer_handle")
    assert np.all(handle.position > lo - 0.005) and np.all(handle.position < hi + 0.005)


def test_lists_both_black_bowls(worlds, fast):
    """Two look-alike bowls: the best visible is chosen, both are listed with their centroids."""
    world = worlds.get(SPATIAL)
    view = _view(world)
    region = fast.detect_region(world, "akita black bowl between the plate and the ramekin", view)
    labels = {a.label: a for a in region.alternatives}
    assert set(labels) == {"akita_black_bowl_1", "akita_black_bowl_2"}
    for label, inst in labels.items():
        p, _ = world.privileged("test").object_pose(label)
        assert np.linalg.norm(inst.centroid[:2] - p[:2]) < 0.03
    assert labels[region.label].visible_points == max(a.visible_points for a in labels.values())
    assert any("between the plate and the ramekin" in n for n in region.notes)


def test_explicit_label_picks_an_instance(worlds, fast):
    """Naming an instance by its label selects it even when the other one is more visible."""
    world = worlds.get(SPATIAL)
    view = _view(world)
    default = fast.detect_region(world, "black bowl", view).label
    other = "akita_black_bowl_1" if default == "akita_black_bowl_2" else "akita_black_bowl_2"
    region = fast.detect_region(world, f"the bowl {other}", view)
    assert region.label == other


def test_registry_and_config():
    """The registry builds 'sim' and names the valid backends; bad settings are refused."""
    assert "sim" in grounding_names()
    assert isinstance(make_grounding("sim"), SimGrounding)
    with pytest.raises(UnknownGroundingError, match="backends are: .*sim"):
        make_grounding("vlm-pointer")
    with pytest.raises(ValueError, match="extra_views"):
        SimGroundingConfig(extra_views=-1)
    with pytest.raises(TypeError, match=r"SimGrounding takes a SimGroundingConfig, got <class 'dict'>"):
        SimGrounding(config={"extra_views": 2})


def test_needs_a_simulated_world(fast):
    """On a world without simulator internals the sim backend says what to use instead."""
    from waa.world.camera import Camera

    cam = Camera.look_at("v", [1, 0, 1], [0, 0, 0], 32, 32, 50)
    with pytest.raises(GroundingError, match="needs a simulated world"):
        fast.detect_region(object(), "cube", cam)


def internal_names(world) -> set[str]:
    """The simulator's own names in a scene that are no plain word (they hold ``_``, ``/``, a digit or a
    capital): bodies, geoms, sites, cameras and the groundable things' labels."""
    from waa.perception.grounding.sim_entities import scene_entities

    m = world.model
    names = {m.body(i).name for i in range(m.nbody)} | {m.geom(i).name for i in range(m.ngeom)}
    names |= {m.site(i).name for i in range(m.nsite)} | set(world.geom_labels)
    names |= {e.label for e in scene_entities(world)}
    return {n for n in names if n and re.search(r"[_/0-9A-Z]", n)}


def named(text: str, names: set[str]) -> list[str]:
    """Which of ``names`` appear in ``text`` as a name (not as part of a longer one)."""
    return [n for n in names if re.search(r"(?<![A-Za-z0-9_/])" + re.escape(n) + r"(?![A-Za-z0-9_])", text)]


def test_look_alikes_are_numbered_from_the_left_in_the_now_view(worlds, fast):
    """Two akita black bowls: the region and its alternatives say which one by its number, counted left to
    right in the NOW (agentview) image, and the rule; the words name no body, geom or site."""
    world = worlds.get(SPATIAL)
    view = _view(world)
    region = fast.detect_region(world, "black bowl", view)
    bowls = [a for a in region.alternatives if a.label.startswith("akita_black_bowl")]
    assert len(bowls) == 2 and {a.ordinal for a in bowls} == {1, 2}
    by_u = sorted(bowls, key=lambda a: view.project(a.centroid)[0][0])  # left to right in the image
    assert [a.ordinal for a in by_u] == [1, 2]
    for a in bowls:
        assert (
            a.name == f"the {'1st' if a.ordinal == 1 else '2nd'} of 2 akita black bowls from the left in the NOW view"
        )
    assert region.name == next(a.name for a in bowls if a.label == region.label)
    text = region.description + " " + " ".join(a.describe() for a in region.alternatives)
    assert named(text, internal_names(world)) == []


def test_a_numbered_look_alike_can_be_asked_for(worlds, fast):
    """'the 2nd akita black bowl', or the phrase a message used, grounds that bowl; a number past the
    look-alikes is refused with how many there are."""
    world = worlds.get(SPATIAL)
    view = _view(world)
    region = fast.detect_region(world, "black bowl", view)
    for a in region.alternatives:
        if a.ordinal:
            assert fast.detect_region(world, a.name, view).label == a.label
            assert (
                fast.detect_region(world, f"{'1st' if a.ordinal == 1 else '2nd'} akita black bowl", view).label
                == a.label
            )
    with pytest.raises(GroundingError, match="there are 2 akita black bowls: number them 1 to 2"):
        fast.detect_region(world, "the 3rd black bowl", view)
    with pytest.raises(GroundingError, match="there is only one plate"):
        fast.detect_region(world, "the 2nd plate", view)


def test_the_simulator_names_are_privileged_data(worlds, fast):
    """The summary keeps the label and the instances under the privileged key only; a no-match says the
    candidates in words, while the error keeps their labels."""
    world = worlds.get(SPATIAL)
    view = _view(world)
    region = fast.detect_region(world, "plate", view)
    data = region.summary()
    assert "label" not in data and data["name"] == "the plate" and data["privileged"] is True
    assert data[PRIVILEGED_KEY]["label"] == region.label
    assert [i["label"] for i in data[PRIVILEGED_KEY]["instances"]] == [a.label for a in region.alternatives]
    assert named(repr({k: v for k, v in data.items() if k != PRIVILEGED_KEY}), internal_names(world)) == []
    with pytest.raises(NoMatchError, match=r"candidates are: 2 akita black bowls, .*the plate") as err:
        fast.detect_region(world, "banana", view)
    assert named(str(err.value), internal_names(world)) == []
    assert "akita_black_bowl_1" in err.value.candidates and err.value.regions
    point = fast.locate_point(world, "plate", view)
    assert point.summary()[PRIVILEGED_KEY] == {"on": region.label} and point.summary()["name"] == "the plate"
