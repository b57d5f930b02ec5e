"""``rgbd``: only what a real rig measures, fused, plus the hand from forward kinematics.

The rig is the scene's agentview camera, the wrist camera (``robot0_eye_in_hand``)
and two RGB-D cameras at fixed poses beside the table (left and right of the
workspace, looking at it). Their frames are fused into one base-frame cloud; points
near the robot's FK surface are labelled robot, the hand's own FK samples fill in
what the cameras miss of the gripper, and the held object is grown from between the
closed finger pads. No simulator-only information is used.

Cached between turns: the fixed cameras' calibrations, the render context and the
robot surface samples; the wrist camera is re-calibrated every turn (it moves).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from waa.perception.fast_render import FastRGBDRenderer
from waa.perception.labels import PointLabel
from waa.perception.source import (
    Capture,
    PointCloudSource,
    fast_voxel_indices,
    labelled_cloud,
    register_source,
)
from waa.world.camera import Camera
from waa.world.pointcloud import fuse_frames

if TYPE_CHECKING:
    from waa.world.sim import SimWorld

WRIST_CAMERA = "robot0_eye_in_hand"


@dataclass(frozen=True)
class RGBDSourceConfig:
    """The rig and the fusion settings.

    Attributes:
        size: Square image size of every rig camera (px).
        side_offset: Lateral distance (m) of the left/right cameras from the table centre.
        side_back: How far behind the table centre (towards the robot) they stand (m).
        side_height: Their height above the table centre (m).
        side_fovy_deg: Their vertical field of view.
        use_wrist: Whether the wrist camera is part of the rig.
        voxel: De-duplication voxel edge (m).
        max_depth: Depth beyond which pixels are dropped (m).
        half_extent: Half size (m) of the box around the table centre that is kept.
        height: Height above the table centre up to which points are kept (m).
        robot_radius: Observed points this close to the FK surface are robot (m).
    """

    size: int = 256
    side_offset: float = 0.75
    side_back: float = 0.05
    side_height: float = 0.6
    side_fovy_deg: float = 55.0
    use_wrist: bool = True
    voxel: float = 0.003
    max_depth: float = 2.5
    half_extent: float = 0.7
    height: float = 1.2
    robot_radius: float = 0.01

    def __post_init__(self) -> None:
        if self.size < 16 or self.voxel <= 0 or self.max_depth <= 0 or self.robot_radius < 0:
            raise ValueError("size >= 16, positive voxel and max_depth, robot_radius >= 0 are required")


def side_cameras(center: np.ndarray, cfg: RGBDSourceConfig) -> list[Camera]:
    """The left and right rig cameras (fixed poses beside the table)."""
    target = center + np.array([0.0, 0.0, 0.08])
    cams = []
    for name, sign in (("rig_left", 1.0), ("rig_right", -1.0)):
        eye = center + np.array([-cfg.side_back, sign * cfg.side_offset, cfg.side_height])
        cams.append(Camera.look_at(name, eye, target, cfg.size, cfg.size, cfg.side_fovy_deg))
    return cams


@register_source
class RGBDSource(PointCloudSource):
    """Fused RGB-D rig + FK hand; see the module docstring."""

    name = "rgbd"
    config_class = RGBDSourceConfig
    privileged = False

    def reset(self) -> None:
        super().reset()
        r = getattr(self, "_renderer", None)
        if r is not None:
            r.close()
        self._renderer: FastRGBDRenderer | None = None
        self._fixed: list[Camera] = []

    def _setup(self, world: SimWorld) -> None:
        cfg = self.config
        center = world.workspace_center()
        self._renderer = FastRGBDRenderer(world.model, world.T_world_base)
        self._fixed = [world.camera("agentview", cfg.size, cfg.size), *side_cameras(center, cfg)]
        lo = center - [cfg.half_extent, cfg.half_extent, 0.03]
        hi = center + [cfg.half_extent, cfg.half_extent, cfg.height]
        self._bounds = np.stack([lo, hi])

    def cameras(self, world: SimWorld) -> list[Camera]:
        """This turn's rig (the wrist camera at its current pose)."""
        if self._bind(world) or self._renderer is None:
            self._setup(world)
        cams = list(self._fixed)
        if self.config.use_wrist:
            cams.append(world.camera(WRIST_CAMERA, self.config.size, self.config.size))
        return cams

    def capture(self, world: SimWorld) -> Capture:
        t0 = time.perf_counter()
        cams = self.cameras(world)
        frames = [self._renderer.render_rgbd(world.data, c) for c in cams]
        t1 = time.perf_counter()
        cloud, _ = fuse_frames(frames, voxel=None, max_depth=self.config.max_depth, bounds=self._bounds)
        idx = fast_voxel_indices(cloud.points, self.config.voxel)
        pts, cols = cloud.points[idx], cloud.colors[idx]
        t2 = time.perf_counter()
        labels = self.label_points(world, pts, self.config.robot_radius)
        hand = self.surface.points(world.data, hand_only=True)
        points = np.concatenate([pts, hand])
        colors = np.concatenate([cols, self.surface.colors[self.surface.is_hand]])
        labels = np.concatenate([labels, np.full(len(hand), int(PointLabel.ROBOT), np.int32)])
        t3 = time.perf_counter()
        return Capture(
            cloud=labelled_cloud(points, colors, labels),
            robot=world.robot_state(),
            pad_positions=self.pad_positions(world),
            frames={f.camera.name: f for f in frames},
            source=self.name,
            privileged=False,
            timings={"render": t1 - t0, "fuse": t2 - t1, "label": t3 - t2, "total": t3 - t0},
        )
