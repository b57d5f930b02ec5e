"""``rgbd``: only what a real rig measures, fused, plus the robot from forward kinematics.

The rig is the scene's agentview camera, the wrist camera (``robot0_eye_in_hand``)
and two RGB-D cameras at fixed poses beside the table (left and right of the
workspace, looking at it). Their frames are fused into one base-frame cloud; points
near the robot's FK surface are filtered out and the robot's own FK samples (its
meshes at the encoder angles, as a real robot has them) stand for the arm and gripper
(the usual robot self-filter), and the held object is grown from between the closed
finger pads. The side cameras are filtered in the image instead (:mod:`robot_mask`):
every pixel the FK robot covers is dropped, so they are drawn without the arm's meshes,
which would only be filtered out. No simulator-only information is used.

Cached between turns: the fixed cameras' calibrations and per-pixel rays, the render
context and the robot surface samples; the wrist camera is re-calibrated every turn
(it moves). A capture of the very same instant (nothing stepped or moved, e.g. after a
query or proposal turn) reuses the previous frames. With two render threads the side
cameras are drawn and lifted in a second thread (:mod:`render_thread`) while this one
draws the agentview and wrist cameras, each frame also de-duplicated and distance-checked
against the FK robot in its own thread: the same cloud in about 60 % of the time on two cores.
"""

from __future__ import annotations

from concurrent.futures import wait
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any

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
from waa.perception.sources.render_thread import RenderThread
from waa.perception.sources.robot_mask import mask_robot
from waa.stopwatch import Stopwatch
from waa.world.camera import Camera
from waa.world.pointcloud import first_per_key, voxel_keys
from waa.world.types import CameraFrame

if TYPE_CHECKING:
    from waa.world.sim import SimWorld

WRIST_CAMERA = "robot0_eye_in_hand"
_SIDE_NAMES = ("rig_left", "rig_right")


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
        robot_radius: Observed points this close to the FK surface are labelled robot (m).
        self_filter: Observed points this close to the FK surface are the robot itself and
            are dropped; the FK samples stand for it (m). Smaller than ``robot_radius``, so a
            held object keeps its points next to the fingers.
        render_threads: 1: every camera is drawn in the capturing thread; 2: the side
            cameras in a second thread with a GL context of its own. That context is one
            more upload of the scene's meshes and textures, once per scene: about 1 s and
            0.5 GB on a LIBERO scene on llvmpipe.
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
    self_filter: float = 0.005
    render_threads: int = 2

    def __post_init__(self) -> None:
        if self.size < 16 or self.voxel <= 0 or self.max_depth <= 0 or min(self.robot_radius, self.self_filter) < 0:
            raise ValueError("size >= 16, positive voxel and max_depth, robot_radius, self_filter >= 0 are required")
        if self.render_threads not in (1, 2):
            raise ValueError(f"render_threads must be 1 or 2, got {self.render_threads}")


@dataclass
class _Measured:
    """One rig frame and its points: lifted, cropped, the first per voxel, with their voxel keys
    and their distance to the FK robot (``inf`` beyond the filter's reach)."""

    frame: CameraFrame
    points: NDArray[np.float64]
    colors: NDArray[np.uint8]
    feet: NDArray[np.float32]
    keys: NDArray[np.int64]
    dist: NDArray[np.float64]


def side_cameras(center: np.ndarray, cfg: RGBDSourceConfig) -> list[Camera]:
    """The left and right rig cameras (fixed poses beside the table)."""
    target = center + np.array([0.0, 0.0, 0.08])
    cams = []
    for name, sign in zip(_SIDE_NAMES, (1.0, -1.0), strict=True):
        eye = center + np.array([-cfg.side_back, sign * cfg.side_offset, cfg.side_height])
        cams.append(Camera.look_at(name, eye, target, cfg.size, cfg.size, cfg.side_fovy_deg))
    return cams


@register_source
class RGBDSource(PointCloudSource):
    """Fused RGB-D rig + FK hand; see the module docstring."""

    name = "rgbd"
    config_class = RGBDSourceConfig
    privileged = False

    def __init__(self, config: Any | None = None) -> None:
        super().__init__(config)
        self._thread: RenderThread | None = None

    def reset(self) -> None:
        super().reset()
        if self._thread is not None:
            self._thread.close()
        self._thread = None
        self._fixed: list[Camera] = []
        self._ray_cache: dict[str, np.ndarray] = {}
        self._last: tuple[bytes, Capture] | None = None

    def _setup(self, world: SimWorld) -> None:
        cfg = self.config
        center = world.workspace_center()
        self._renderer = FastRGBDRenderer(world.model, world.T_world_base)
        if cfg.render_threads == 2:
            self._thread = RenderThread(world.model, world.T_world_base, cfg.size)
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

    def _rays(self, cam: Camera, fixed: bool) -> np.ndarray:
        """Base-frame ray per pixel scaled to unit z-depth (H*W, 3); cached for fixed cameras."""
        key = cam.name
        if fixed and key in self._ray_cache:
            return self._ray_cache[key]
        rows, cols = np.mgrid[0 : cam.height, 0 : cam.width]
        d_cam = np.stack(
            [
                (cols.ravel() + 0.5 - cam.K[0, 2]) / cam.K[0, 0],
                (rows.ravel() + 0.5 - cam.K[1, 2]) / cam.K[1, 1],
                np.ones(rows.size),
            ],
            axis=1,
        )
        rays = np.einsum("ij,nj->ni", cam.T_base_cam[:3, :3], d_cam).astype(np.float32)
        if fixed:
            self._ray_cache[key] = rays
        return rays

    def _lift(self, f: CameraFrame, fixed: bool) -> tuple[NDArray, NDArray, NDArray]:
        """A frame's valid pixels as base-frame points, colours and footprints (the pixel's width
        at its depth, m: how far apart that camera samples there), cropped to the workspace (the
        same geometry as :meth:`Camera.unproject_depth`, with cached rays)."""
        lo, hi = self._bounds.astype(np.float32)
        depth = f.depth.ravel()
        ok = np.flatnonzero((depth > 0) & (depth < self.config.max_depth))  # inf and nan fail too
        # single precision is ample here (0.1 mm at 3 m) and halves the memory traffic
        p = self._rays(f.camera, fixed)[ok] * depth[ok, None] + f.camera.position.astype(np.float32)
        inside = (p[:, 0] >= lo[0]) & (p[:, 0] <= hi[0]) & (p[:, 1] >= lo[1]) & (p[:, 1] <= hi[1])
        inside &= (p[:, 2] >= lo[2]) & (p[:, 2] <= hi[2])
        kept = ok[inside]
        return p[inside].astype(np.float64), f.rgb.reshape(-1, 3)[kept], depth[kept] / np.float32(f.camera.K[0, 0])

    def _frame(self, renderer: FastRGBDRenderer, world: SimWorld, cam: Camera, robot: NDArray) -> CameraFrame:
        """One rig frame. The side cameras' are self-filtered in the image (:mod:`robot_mask`), so
        they are drawn without the robot's meshes; the agentview and wrist frames are also shown
        as images, so they keep the robot and are filtered in the cloud."""
        if cam.name not in _SIDE_NAMES:
            return renderer.render_rgbd(world.data, cam)
        # only the geoms the FK samples stand for (not the fixed mount, which stays measured)
        hidden = frozenset(int(g) for g in self.surface.geoms)
        f = renderer.render_rgbd(world.data, cam, hidden=hidden)
        depth = mask_robot(f.depth, cam, robot, self.surface.spacing, self.config.self_filter)
        return CameraFrame(cam, f.rgb, depth)

    def _measure(
        self, renderer: FastRGBDRenderer, world: SimWorld, cam: Camera, robot: NDArray, fixed: bool
    ) -> _Measured:
        """One rig frame with its lifted pixels (:meth:`_lift`), de-duplicated by voxel on the
        capture's common grid, so that the frames' points then merge with one more pass."""
        cfg = self.config
        frame = self._frame(renderer, world, cam, robot)
        pts, cols, feet = self._lift(frame, fixed)
        keys = voxel_keys(pts, cfg.voxel, self._bounds[0] - cfg.voxel)
        first = first_per_key(keys)
        pts = pts[first]
        dist = self.surface.distance(world.data, pts, max(cfg.robot_radius, cfg.self_filter))
        return _Measured(frame, pts, cols[first], feet[first], keys[first], dist)

    def _measure_all(self, world: SimWorld, cams: list[Camera], robot: NDArray) -> list[_Measured]:
        """Every rig camera's :meth:`_measure`, in ``cams``' order; the side cameras in the render
        thread when there is one (about half the work, beside agentview and wrist here)."""
        n_fixed = len(self._fixed)

        def measure(renderer: FastRGBDRenderer, k: int) -> _Measured:
            return self._measure(renderer, world, cams[k], robot, fixed=k < n_fixed)

        thread = self._thread
        away = (
            {}
            if thread is None
            else {k: thread.submit(partial(measure, k=k)) for k, c in enumerate(cams) if c.name in _SIDE_NAMES}
        )
        try:
            here = {k: measure(self._renderer, k) for k in range(len(cams)) if k not in away}
        finally:
            wait(away.values())  # the thread reads the world: done with it before the caller goes on
        return [away[k].result() if k in away else here[k] for k in range(len(cams))]

    def capture(self, world: SimWorld) -> Capture:
        sw = Stopwatch()
        cams = self.cameras(world)
        # the same instant (nothing stepped or moved since the last capture) gives the same
        # frames: a query or proposal turn reuses them instead of rendering again
        key = state_key(world)
        if self._last is not None and self._last[0] == key:
            cap = self._last[1]
            cap.timings = {"reused": 1.0, "total": sw.total()["total"]}
            return cap
        cfg = self.config
        with sw.stage("frames"):
            robot = self.surface.points(world.data)
            measured = self._measure_all(world, cams, robot)
        with sw.stage("fuse"):
            # each frame kept its first point per voxel: the first of those is the first of all
            idx = first_per_key(np.concatenate([m.keys for m in measured]))
            pts, cols, feet, dist = (
                np.concatenate([getattr(m, a) for m in measured])[idx] for a in ("points", "colors", "feet", "dist")
            )
        with sw.stage("label"):
            # self-filter, as real rigs do: the measured robot points are replaced by the FK surface (the
            # rig sees the arm only in patches, and two interleaved copies of it streak the Contact views);
            # one distance query serves the filter and the label
            keep = dist > cfg.self_filter
            pts, cols, dist, feet = pts[keep], cols[keep], dist[keep], feet[keep]
            labels = self.label_points(world, pts, robot=dist <= cfg.robot_radius)
            points = np.concatenate([pts, robot])
            colors = np.concatenate([cols, self.surface.colors])
            labels = np.concatenate([labels, np.full(len(robot), int(PointLabel.ROBOT), np.int32)])
            # the FK samples are as dense as the renderer's voxel: no footprint of their own
            feet = np.concatenate([feet, np.zeros(len(robot), np.float32)])
        cap = Capture(
            cloud=labelled_cloud(points, colors, labels, feet),
            robot=world.robot_state(),
            pad_positions=self.pad_positions(world),
            frames={m.frame.camera.name: m.frame for m in measured},
            source=self.name,
            privileged=False,
            timings=sw.total(),
        )
        self._last = (key, cap)
        return cap
