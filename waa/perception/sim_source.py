"""``sim``: the scene as the simulator renders it, from virtual viewpoints around the table.

Depth is perfect and the ring of viewpoints leaves few occlusion holes. The robot is
hidden in those renders and added back as dense forward-kinematics surface samples,
so the rendered part (table, fixtures, objects) only changes when an object moves:
it is cached and re-rendered only when a non-robot body's pose changed. Reading body
poses to validate that cache is simulator-only information, hence
``privileged = True`` (no object identity ever reaches the labels).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.perception.fast_render import FastRGBDRenderer
from waa.perception.labels import PointLabel
from waa.perception.source import (
    Capture,
    PointCloudSource,
    labelled_cloud,
    register_source,
)
from waa.world.camera import Camera
from waa.world.pointcloud import fuse_frames, ring_cameras, voxel_indices

if TYPE_CHECKING:
    from waa.world.sim import SimWorld


@dataclass(frozen=True)
class SimSourceConfig:
    """Viewpoints and resolution of the simulator source.

    Attributes:
        size: Square image size of each virtual viewpoint (px).
        radius: Distance of the ring cameras from the table centre (m).
        elevation_deg: Elevation of the ring cameras.
        azimuths_deg: Ring camera azimuths (0 = in front of the robot, facing it).
        include_agentview: Also fuse the scene's agentview camera.
        voxel: De-duplication voxel edge (m).
        half_extent: Half size (m) of the box around the table centre that is kept.
        height: Height above the table centre up to which points are kept (m).
    """

    size: int = 256
    radius: float = 1.0
    elevation_deg: float = 50.0
    azimuths_deg: Sequence[float] = (0.0, 70.0, 145.0, 215.0, 290.0)
    include_agentview: bool = False
    voxel: float = 0.003
    half_extent: float = 0.7
    height: float = 1.2

    def __post_init__(self) -> None:
        if self.size < 16 or self.radius <= 0 or self.voxel <= 0 or self.half_extent <= 0:
            raise ValueError("size >= 16 and positive radius, voxel, half_extent are required")
        if not self.azimuths_deg and not self.include_agentview:
            raise ValueError("the sim source needs at least one viewpoint")


@register_source
class SimSource(PointCloudSource):
    """Simulator-rendered cloud; see the module docstring."""

    name = "sim"
    config_class = SimSourceConfig
    privileged = True

    def reset(self) -> None:
        super().reset()
        self._cameras: list[Camera] = []
        self._static_key: bytes | None = None
        self._static: tuple[NDArray, NDArray] | None = None
        self._movable_bodies: NDArray[np.intp] | None = None

    def invalidate(self) -> None:
        """Drop the cached static scene: the next capture renders every viewpoint again."""
        self._static_key = None
        self._static = None

    def _setup(self, world: SimWorld) -> None:
        cfg = self.config
        center = world.workspace_center()
        self._renderer = FastRGBDRenderer(world.model, world.T_world_base, np.flatnonzero(world.robot_geom))
        self._cameras = ring_cameras(
            center, cfg.size, cfg.radius, cfg.elevation_deg, cfg.azimuths_deg, prefix="sim_ring"
        )
        if cfg.include_agentview:
            self._cameras.insert(0, world.camera("agentview", cfg.size, cfg.size))
        lo = center - [cfg.half_extent, cfg.half_extent, 0.03]
        hi = center + [cfg.half_extent, cfg.half_extent, cfg.height]
        self._bounds = np.stack([lo, hi])
        labels = world.geom_labels_by_body
        self._movable_bodies = np.array([b for b in range(1, world.model.nbody) if labels[b] != "robot"])

    def _scene_key(self, world: SimWorld) -> bytes:
        d = world.data
        b = self._movable_bodies
        pose = np.concatenate([d.xpos[b].ravel(), d.xquat[b].ravel()])
        return np.round(pose, 4).tobytes()  # 0.1 mm: settling jitter does not re-render

    def capture(self, world: SimWorld) -> Capture:
        t0 = time.perf_counter()
        if self._bind(world) or self._renderer is None:
            self._setup(world)
        uses = getattr(world, "privileged_uses", None)
        if uses is not None:  # the episode trace must say the cloud came from the simulator
            uses.add("point cloud: sim source (virtual viewpoints; body poses validate its cache)")
        timings: dict[str, float] = {}
        key = self._scene_key(world)
        if key != self._static_key or self._static is None:
            frames = [self._renderer.render_rgbd(world.data, c) for c in self._cameras]
            t1 = time.perf_counter()
            cloud, _ = fuse_frames(frames, voxel=None, bounds=self._bounds)
            idx = voxel_indices(cloud.points, self.config.voxel)
            self._static = (cloud.points[idx], cloud.colors[idx])
            self._static_key = key
            timings["render"] = t1 - t0
            timings["fuse"] = time.perf_counter() - t1
        t2 = time.perf_counter()
        pts, cols = self._static
        labels = self.label_points(world, pts, robot_radius=0.0)  # the robot was hidden
        robot_pts = self.surface.points(world.data)
        points = np.concatenate([pts, robot_pts])
        colors = np.concatenate([cols, self.surface.colors])
        labels = np.concatenate([labels, np.full(len(robot_pts), int(PointLabel.ROBOT), np.int32)])
        timings["label"] = time.perf_counter() - t2
        timings["total"] = time.perf_counter() - t0
        return Capture(
            cloud=labelled_cloud(points, colors, labels),
            robot=world.robot_state(),
            pad_positions=self.pad_positions(world),
            source=self.name,
            privileged=True,
            timings=timings,
        )
