"""The one interface every benchmark (and a future real robot) implements."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from waa.world.camera import Camera
from waa.world.steps import StepObserver
from waa.world.types import GripperResult, Observation, PathResult, RobotState


class World(ABC):
    """A robot arm in a scene, seen through calibrated RGB-D cameras.

    All poses are in the robot base frame. Camera observations are never produced by
    the control loop itself: images are rendered only in :meth:`observe`, only for the
    cameras asked for.
    """

    #: Cameras observed when ``observe()`` is called without a list.
    default_cameras: tuple[str, ...] = ()

    @abstractmethod
    def reset(self, task: str, init_index: int = 0) -> Observation:
        """Load ``task`` (a registry name) in its init state ``init_index``."""

    @property
    @abstractmethod
    def instruction(self) -> str:
        """The natural-language goal of the current task."""

    @abstractmethod
    def camera_names(self) -> list[str]:
        """Names of the scene's own cameras."""

    @abstractmethod
    def camera(self, name: str, width: int = 256, height: int = 256) -> Camera:
        """Current calibration of a scene camera at the given resolution."""

    @abstractmethod
    def robot_state(self) -> RobotState:
        """Proprioception without rendering."""

    def observe(self, cameras: Sequence[str | Camera] | None = None, size: int = 256) -> Observation:
        """Render RGB + metric depth for ``cameras`` (names or virtual cameras)."""
        names = list(self.default_cameras) if cameras is None else list(cameras)
        frames = {}
        for c in names:
            cam = self.camera(c, size, size) if isinstance(c, str) else c
            frames[cam.name] = self.render(cam)
        return Observation(frames=frames, robot=self.robot_state(), sim_time=self.sim_time)

    @abstractmethod
    def render(self, camera: Camera):  # -> CameraFrame
        """Render one calibrated camera of the current state."""

    @property
    def sim_time(self) -> float:
        return 0.0

    @property
    def step_observers(self) -> list[StepObserver]:
        """Observers called before every control step (empty unless control-rate recording is on)."""
        return self.__dict__.setdefault("_step_observers", [])

    def add_step_observer(self, observer: StepObserver) -> Callable[[], None]:
        """Call ``observer(world, command)`` before every control step (see :mod:`waa.world.steps`).

        Returns:
            A function that removes the observer again.
        """
        observers = self.step_observers
        observers.append(observer)
        return lambda: observers.remove(observer) if observer in observers else None

    @abstractmethod
    def follow_joint_path(self, path: ArrayLike, settle: bool = True) -> PathResult:
        """Track a dense joint-space path (N, 7) with the robot's controller."""

    @abstractmethod
    def set_gripper(self, closed: bool) -> GripperResult:
        """Open or close the gripper and wait for the fingers to settle."""

    def open_gripper(self) -> GripperResult:
        return self.set_gripper(False)

    def close_gripper(self) -> GripperResult:
        return self.set_gripper(True)

    @abstractmethod
    def success(self) -> bool:
        """The benchmark's own goal check."""

    @abstractmethod
    def get_state(self) -> dict[str, Any]:
        """A JSON-serialisable snapshot that :meth:`set_state` restores exactly."""

    @abstractmethod
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a snapshot taken by :meth:`get_state` (same task)."""

    @abstractmethod
    def close(self) -> None:
        """Release the simulator and rendering contexts."""

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def joint_path_array(path: ArrayLike, dof: int) -> np.ndarray:
    """Validate a joint path: finite values, shape (N, dof)."""
    arr = np.asarray(path, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[1] != dof or len(arr) == 0:
        raise ValueError(f"joint path must have shape (N, {dof}), got {np.shape(path)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("joint path contains non-finite values")
    return arr
