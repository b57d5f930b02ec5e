"""The point-cloud source interface, its result and the registry of sources by name.

A source turns the current state of a world into coloured base-frame points with a
:class:`~waa.perception.sources.labels.PointLabel` per point. Callers only ever see
:class:`PointCloudSource` and :class:`Capture`, so a learned reconstruction model
(e.g. VGGT from RGB views) plugs in as one more registered subclass.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from waa.perception.errors import UnknownSourceError
from waa.perception.sources.labels import LABEL_NAMES, PointLabel, held_object_mask
from waa.perception.sources.robot_surface import RobotSurface, near_surface
from waa.registry import Registered, Registry
from waa.world.pointcloud import PointCloud
from waa.world.types import CameraFrame, RobotState

if TYPE_CHECKING:
    from waa.perception.sources.fast_render import FastRGBDRenderer
    from waa.world.sim import SimWorld


@dataclass
class Capture:
    """What a source saw in one turn.

    Attributes:
        cloud: Base-frame points with ``labels`` (:class:`PointLabel` values) and
            ``label_names == LABEL_NAMES``.
        robot: Proprioception at capture time.
        pad_positions: The two finger-pad centres (2, 3) from forward kinematics.
        frames: Camera images the source rendered that a Canvas may show as they are
            (e.g. ``agentview``, ``robot0_eye_in_hand``); empty when it has none.
        source: Name of the source that produced it.
        privileged: Whether simulator-only information shaped the cloud.
        timings: Seconds spent per stage (for benchmarks).
    """

    cloud: PointCloud
    robot: RobotState
    pad_positions: NDArray[np.float64]
    frames: dict[str, CameraFrame] = field(default_factory=dict)
    source: str = ""
    privileged: bool = False
    timings: dict[str, float] = field(default_factory=dict)

    def mask(self, label: PointLabel) -> NDArray[np.bool_]:
        """Boolean mask of the points with ``label``."""
        return self.cloud.labels == int(label)


class PointCloudSource(Registered, ABC):
    """Produces a labelled base-frame point cloud of a world's current state.

    Subclasses set :attr:`name` and :attr:`config_class` and implement :meth:`capture`.
    One instance serves one world at a time; anything that does not change between
    turns (camera lists, render contexts, robot surface samples, static scene parts)
    is cached on the instance and dropped by :meth:`reset`.
    """

    def __init__(self, config: Any | None = None) -> None:
        super().__init__(config)
        self._renderer: FastRGBDRenderer | None = None
        self._world_key: tuple[int, str] | None = None
        self._surface: RobotSurface | None = None

    @abstractmethod
    def capture(self, world: SimWorld) -> Capture:
        """Labelled point cloud of ``world``'s current state."""

    def reset(self) -> None:
        """Forget every cache (a new world or task) and release the render context."""
        if self._renderer is not None:
            self._renderer.close()
        self._renderer = None
        self._world_key = None
        self._surface = None

    def close(self) -> None:
        """Release rendering contexts."""
        self.reset()

    # ------------------------------------------------------------------ shared helpers
    def _bind(self, world: SimWorld) -> bool:
        """Attach to ``world``; returns True when the caches had to be rebuilt."""
        key = (id(world.model), world.task.name)
        if key == self._world_key:
            return False
        self.reset()
        self._world_key = key
        self._surface = RobotSurface(world.model, world.robot_geom, world.T_base_world)
        return True

    @property
    def surface(self) -> RobotSurface:
        if self._surface is None:
            raise RuntimeError("source is not bound to a world yet: call capture(world) first")
        return self._surface

    @staticmethod
    def pad_positions(world: SimWorld) -> NDArray[np.float64]:
        """Finger-pad centres in the base frame (forward kinematics)."""
        return world.to_base(world.data.geom_xpos[world.pad_geom_ids])

    def label_points(
        self,
        world: SimWorld,
        points: NDArray[np.float64],
        robot_radius: float = 0.01,
        robot: NDArray[np.bool_] | None = None,
    ) -> NDArray[np.int32]:
        """Robot membership from FK geometry (or the given ``robot`` mask), then the held object,
        else scene."""
        if robot is None:
            robot = near_surface(points, self.surface.points(world.data), robot_radius)
        held = held_object_mask(points, ~robot, self.pad_positions(world), bool(world.gripper_closed))
        labels = np.full(len(points), int(PointLabel.SCENE), np.int32)
        labels[robot] = int(PointLabel.ROBOT)
        labels[held] = int(PointLabel.HELD)
        return labels


def state_key(world: SimWorld) -> bytes:
    """The instant a capture shows: simulated time, joint positions, mocap poses and the gripper
    command (it decides the held-object label). Equal keys mean nothing stepped or moved, so a
    query or proposal turn can reuse the previous capture instead of building it again."""
    d = world.data
    parts = [[world.sim_time, float(bool(world.gripper_closed))], d.qpos, d.mocap_pos.ravel(), d.mocap_quat.ravel()]
    return np.concatenate([np.asarray(x, np.float64) for x in parts]).tobytes()


def labelled_cloud(points: NDArray, colors: NDArray, labels: NDArray, spacing: NDArray | None = None) -> PointCloud:
    """A :class:`PointCloud` carrying :class:`PointLabel` labels (and per-point ``spacing``, m, if known)."""
    return PointCloud(
        np.asarray(points, np.float64),
        np.asarray(colors, np.uint8),
        labels.astype(np.int32),
        LABEL_NAMES,
        None if spacing is None else np.asarray(spacing, np.float32),
    )


#: Built-in sources are imported (and so registered) on first use.
SOURCES: Registry[PointCloudSource] = Registry(
    "point-cloud source", UnknownSourceError, ("waa.perception.sources.sim", "waa.perception.sources.rgbd")
)
register_source = SOURCES.register
source_names = SOURCES.names
make_source = SOURCES.make
