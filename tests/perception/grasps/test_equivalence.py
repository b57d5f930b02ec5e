"""The vectorised grasp checks answer exactly as the per-candidate code they replaced
(``reference.py``), on synthetic scenes; real scenes are compared in ``test_propose.py``."""

import numpy as np
import pytest

from tests.perception.grasps.scenes import (
    assert_matches_reference,
    bowl_points,
    box_points,
    clutter,
    cylinder_points,
    dish_points,
    handle_scene,
    synthetic_region,
    table,
)
from waa.perception.grasps.propose import GraspConfig

C = np.array([0.55, 0.05, 0.0])


@pytest.mark.parametrize("seed", range(4))
def test_random_boxes_among_clutter(seed):
    """Boxes of random size and yaw among random neighbours get the reference's seeds."""
    rng = np.random.default_rng(seed)
    size = tuple(rng.uniform([0.02, 0.02, 0.02], [0.09, 0.07, 0.12]))
    obj = box_points(C, size, float(rng.uniform(0, 180)))
    region = synthetic_region(obj, np.concatenate([table(C), clutter(rng, C, 3 + seed)]))
    assert_matches_reference(region)


def test_bottle_bowl_and_dish():
    """A bottle (top-down and side), a hollow bowl (rim and tilted rim) and a dish (edge) match."""
    rng = np.random.default_rng(7)
    bottle = assert_matches_reference(
        synthetic_region(cylinder_points(C, 0.02, 0.16), np.concatenate([table(C), clutter(rng, C, 4)]), "bottle")
    )
    bowl = assert_matches_reference(synthetic_region(bowl_points(C), table(C, 0.25), "bowl"))
    floor = table(C, half=0.25)
    floor = floor[np.linalg.norm(floor[:, :2] - C[:2], axis=1) > 0.072]
    dish = assert_matches_reference(synthetic_region(dish_points(C), floor, "plate"))
    kinds = {s.kind for seeds in (bottle, bowl, dish) for s in seeds}
    assert {"top-down", "rim", "edge"} <= kinds, kinds


def test_handle_before_a_wall():
    """A horizontal bar in front of a wall gets the reference's side pinches."""
    bar, wall = handle_scene(np.array([0.6, 0.0, 0.3]))
    seeds = assert_matches_reference(synthetic_region(bar, wall, "handle"))
    assert any(s.kind == "side" for s in seeds)


def test_refusals_carry_the_same_counts():
    """Too wide, walled in, or nothing pinched: the same NoGraspError message, reasons counted alike."""
    slab = synthetic_region(box_points(C, (0.2, 0.2, 0.05), 0.0, 0.006), table(C))
    assert "wider than" in assert_matches_reference(slab)
    box = box_points(C, (0.04, 0.04, 0.05), 0.0)
    wall = box_points(C, (0.07, 0.07, 0.08), 0.0, 0.004)
    walled = synthetic_region(box, np.concatenate([table(C), wall[wall[:, 2] < 0.079]]))
    assert "collides with the scene" in assert_matches_reference(walled)
    thin = synthetic_region(box_points(C, (0.002, 0.3, 0.002), 0.0, 0.001), table(C))
    assert assert_matches_reference(thin).startswith("NoGraspError")


def test_scene_override_empty_context_and_other_settings():
    """The ``scene`` argument, a region without context and non-default settings (many seeds) match."""
    rng = np.random.default_rng(3)
    obj = box_points(C, (0.05, 0.03, 0.06), 20.0)
    scene = np.concatenate([table(C), clutter(rng, C, 5), obj])
    assert_matches_reference(synthetic_region(obj, np.zeros((0, 3))), scene=scene)
    lonely = assert_matches_reference(synthetic_region(obj, np.zeros((0, 3))))
    assert all(s.clearance == 0.1 for s in lonely)  # nothing within reach of the hand
    cfg = GraspConfig(yaw_steps=9, rim_tilts_deg=(20.0, 40.0), clearance=0.004, max_seeds=40, rim_samples=16)
    many = assert_matches_reference(synthetic_region(obj, scene[: -len(obj)]), config=cfg)
    assert len(many) > 8
