"""World registry: which :class:`World` runs a task family."""

from __future__ import annotations

from waa.world.base import World
from waa.world.errors import WorldError

# Importing the world modules registers their tasks.
from waa.world.libero import LiberoWorld
from waa.world.registry import get_task
from waa.world.robosuite_world import RobosuiteWorld
from waa.world.sim import SimWorldConfig

WORLDS: dict[str, type[World]] = {family: cls for cls in (LiberoWorld, RobosuiteWorld) for family in cls.families}


def world_class(task: str) -> type[World]:
    """The world class that runs ``task``."""
    family = get_task(task).family
    if family not in WORLDS:
        raise WorldError(f"no world runs the {family!r} family")
    return WORLDS[family]


def make_world(task: str, init_index: int = 0, config: SimWorldConfig | None = None) -> World:
    """Build the right world for ``task`` and reset it to ``init_index``."""
    cls = world_class(task)
    world = cls(config)  # type: ignore[call-arg]
    try:
        world.reset(task, init_index)
    except BaseException:
        world.close()
        raise
    return world
