"""``sim``: the scene as the simulator renders it, from virtual viewpoints around the table.

Depth is perfect and the ring of viewpoints leaves few occlusion holes. The cloud has
three parts (:mod:`waa.perception.sources.sim_objects`):

* fixtures (table, cabinet frames, stove), rendered from the ring with the robot and
  every moving part hidden; cached (re-rendered only if a fixture body itself moved);
* moving parts — loose objects, drawers, doors, knobs — each rendered once on its own
  (objects from views around them, articulated parts from the ring) and then posed by
  its body every capture, so a Canvas right after objects or drawers moved renders nothing;
* the robot, as dense forward-kinematics surface samples.

Reading body poses is simulator-only information, hence ``privileged = True`` (no
object identity ever reaches the labels).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.perception.sources.base import (
    Capture,
    PointCloudSource,
    labelled_cloud,
    register_source,
    state_key,
)
from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.perception.sources.labels import PointLabel
from waa.perception.sources.sim_objects import (
    ObjectSurface,
    capture_part,
    is_free,
    moving_parts,
    object_cameras,
    posed_points,
)
from waa.stopwatch import Stopwatch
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
        self._fixture_bodies: NDArray[np.intp] | None = None
        self._object_geoms: dict[int, list[int]] = {}
        self._objects: list[ObjectSurface] | None = None
        self._last: tuple[bytes, Capture] | None = None

    def invalidate(self) -> None:
        """Drop every cached part: the next capture renders fixtures and objects again."""
        self._static_key = None
        self._static = None
        self._objects = None
        self._last = None

    def _setup(self, world: SimWorld) -> None:
        cfg = self.config
        center = world.workspace_center()
        self._object_geoms = moving_parts(world.model, world.robot_geom)
        hidden = set(np.flatnonzero(world.robot_geom).tolist())
        for geoms in self._object_geoms.values():
            hidden.update(geoms)
        self._renderer = FastRGBDRenderer(world.model, world.T_world_base, sorted(hidden))
        self._cameras = ring_cameras(
            center, cfg.size, cfg.radius, cfg.elevation_deg, cfg.azimuths_deg, prefix="sim_ring"
        )
        if cfg.include_agentview:
            self._cameras.insert(0, world.camera("agentview", cfg.size, cfg.size))
        lo = center - [cfg.half_extent, cfg.half_extent, 0.03]
        hi = center + [cfg.half_extent, cfg.half_extent, cfg.height]
        self._bounds = np.stack([lo, hi])
        labels = world.geom_labels_by_body
        carried = {int(world.model.geom_bodyid[g]) for gs in self._object_geoms.values() for g in gs}
        self._fixture_bodies = np.array(
            [b for b in range(1, world.model.nbody) if labels[b] != "robot" and b not in carried], dtype=np.intp
        )

    def _part_cameras(self, world: SimWorld, body: int, geoms: list[int], size: int) -> list[Camera]:
        """Close views around a loose object; the ring for an articulated part, which is seen
        from where the fixtures are (a drawer's front faces the robot, not the sky)."""
        return object_cameras(world, body, geoms, size) if is_free(world.model, body) else self._cameras

    def _scene_key(self, world: SimWorld) -> bytes:
        d = world.data
        b = self._fixture_bodies
        pose = np.concatenate([d.xpos[b].ravel(), d.xquat[b].ravel()])
        return np.round(pose, 4).tobytes()  # 0.1 mm: settling jitter does not re-render

    def capture(self, world: SimWorld) -> Capture:
        sw = Stopwatch()
        if self._bind(world) or self._renderer is None:
            self._setup(world)
        uses = getattr(world, "privileged_uses", None)
        if uses is not None:  # the episode trace must say the cloud came from the simulator
            uses.add("point cloud: sim source (virtual viewpoints; body poses validate its cache and pose objects)")
        # the same instant (nothing stepped or moved since the last capture) gives the same
        # cloud: a query or proposal turn hands back the previous capture
        instant = state_key(world)
        if self._last is not None and self._last[0] == instant:
            cap = self._last[1]
            cap.timings = {"reused": 1.0, "total": sw.total()["total"]}
            return cap
        cfg = self.config
        key = self._scene_key(world)
        if key != self._static_key or self._static is None:
            with sw.stage("render"):
                frames = [self._renderer.render_rgbd(world.data, c) for c in self._cameras]
            with sw.stage("fuse"):
                cloud, _ = fuse_frames(frames, voxel=None, bounds=self._bounds)
                idx = voxel_indices(cloud.points, cfg.voxel)
                self._static = (cloud.points[idx], cloud.colors[idx])
                self._static_key = key
        if self._objects is None:
            with sw.stage("objects"):
                size = max(64, cfg.size // 2)
                self._objects = [
                    capture_part(self._renderer, world, b, gs, self._part_cameras(world, b, gs, size), cfg.voxel)
                    for b, gs in self._object_geoms.items()
                ]
        with sw.stage("label"):
            pts, cols = self._static
            moving = np.concatenate([np.zeros((0, 3)), *(posed_points(world, o) for o in self._objects)])
            moving_cols = np.concatenate([np.zeros((0, 3), np.uint8), *(o.colors for o in self._objects)])
            inside = np.all((moving >= self._bounds[0]) & (moving <= self._bounds[1]), axis=1)  # fixtures are cropped
            scene = np.concatenate([pts, moving[inside]])
            scene_cols = np.concatenate([cols, moving_cols[inside]])
            labels = self.label_points(world, scene, robot_radius=0.0)  # the robot was hidden
            robot_pts = self.surface.points(world.data)
            points = np.concatenate([scene, robot_pts])
            colors = np.concatenate([scene_cols, self.surface.colors])
            labels = np.concatenate([labels, np.full(len(robot_pts), int(PointLabel.ROBOT), np.int32)])
        cap = Capture(
            cloud=labelled_cloud(points, colors, labels),
            robot=world.robot_state(),
            pad_positions=self.pad_positions(world),
            source=self.name,
            privileged=True,
            timings=sw.total(),
        )
        self._last = (instant, cap)
        return cap
