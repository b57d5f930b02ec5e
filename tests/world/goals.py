"""Test helper: teleport objects into a task's goal configuration (privileged)."""

from __future__ import annotations

import numpy as np

from waa.world.sim import SimWorld


def settle(world: SimWorld, steps: int = 40) -> None:
    for _ in range(steps):
        world._step()


def place_above(world: SimWorld, obj: str, target_xy: np.ndarray, support_z: float, gap: float = 0.005) -> None:
    """Put ``obj`` with its bottom ``gap`` above ``support_z`` at ``target_xy`` (base frame)."""
    o = world.privileged("test: teleport to goal")
    pos, _ = o.object_pose(obj)
    box = o.object_aabb(obj)
    bottom_offset = pos[2] - box[0, 2]
    center_xy = 0.5 * (box[0, :2] + box[1, :2]) - pos[:2]
    o.set_object_pose(obj, [target_xy[0] - center_xy[0], target_xy[1] - center_xy[1], support_z + gap + bottom_offset])


def teleport_to_goal(world: SimWorld) -> None:
    """Satisfy each BDDL goal predicate of a LIBERO task by moving objects/joints."""
    o = world.privileged("test: teleport to goal")
    for pred in o.goal_predicates():
        kind = pred[0].lower()
        if kind == "on" and pred[2] in o.object_names():
            obj, target = pred[1], pred[2]
            box = o.object_aabb(target)
            place_above(world, obj, 0.5 * (box[0, :2] + box[1, :2]), box[1, 2])
        elif kind in ("on", "in"):
            site = o.site_position(pred[2])
            place_above(world, pred[1], site[:2], site[2] + (0.0 if kind == "in" else 0.0))
        elif kind == "open":
            level = pred[1].removesuffix("_region").replace("_top", "_top_level")
            level = level.replace("_middle", "_middle_level").replace("_bottom", "_bottom_level")
            o.set_joint(level, -0.15)
        else:
            raise NotImplementedError(f"no teleport for {pred}")
    settle(world)
