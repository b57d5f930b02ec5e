"""The world room: one :class:`World` interface, its cameras and the benchmark tasks."""

from waa.world.base import World
from waa.world.camera import Camera
from waa.world.errors import InitIndexError, SimulatorError, UnknownTaskError, WorldError
from waa.world.factory import make_world, world_class
from waa.world.registry import TaskSpec, all_tasks, get_task, suite_names
from waa.world.types import CameraFrame, GripperResult, Observation, PathResult, RobotState

__all__ = [
    "Camera",
    "CameraFrame",
    "GripperResult",
    "InitIndexError",
    "Observation",
    "PathResult",
    "RobotState",
    "SimulatorError",
    "TaskSpec",
    "UnknownTaskError",
    "World",
    "WorldError",
    "all_tasks",
    "get_task",
    "make_world",
    "suite_names",
    "world_class",
]
