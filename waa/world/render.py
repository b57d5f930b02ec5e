"""Offscreen MuJoCo rendering of any calibrated :class:`Camera`.

Every image in waa (scene cameras and virtual viewpoints alike) is rendered the same
way: the camera's pose and intrinsics are written into MuJoCo's OpenGL camera
(``mjvGLCamera``) after the scene update, so the rendered pixels obey exactly the
pinhole model of :class:`~waa.world.camera.Camera`.

For an image of size ``W x H`` with intrinsics ``fx, fy, cx, cy`` the frustum at the
near plane ``n`` spans ``x in [-cx/fx, (W-cx)/fx] * n`` and, with OpenGL's y up,
``y in [-(H-cy)/fy, cy/fy] * n``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera
from waa.world.gl_context import close_renderer


@dataclass
class RenderedView:
    """Images of one camera: colour (H, W, 3) uint8, metric z-depth (H, W) float32
    (``inf`` where nothing was hit) and, when asked for, the MuJoCo geom id per
    pixel (H, W) int32 (``-1`` for background)."""

    camera: Camera
    rgb: NDArray[np.uint8] | None
    depth: NDArray[np.float32] | None
    geom_ids: NDArray[np.int32] | None = None


class MujocoRenderer:
    """Renders calibrated cameras of one MuJoCo model.

    Args:
        model: The MuJoCo model (its offscreen buffer is enlarged on demand).
        T_world_base: 4x4 pose of the robot base in MuJoCo's world frame; cameras are
            given in the base frame.
        show_collision_geoms: Whether collision geoms (group 0) are drawn.
    """

    def __init__(
        self, model: mujoco.MjModel, T_world_base: NDArray[np.float64], show_collision_geoms: bool = False
    ) -> None:
        self.model = model
        self.T_world_base = np.asarray(T_world_base, dtype=np.float64)
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._option = mujoco.MjvOption()
        if not show_collision_geoms:
            self._option.geomgroup[0] = 0

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            vis = self.model.vis.global_
            vis.offwidth = max(vis.offwidth, width)
            vis.offheight = max(vis.offheight, height)
            self._renderers[key] = mujoco.Renderer(self.model, height=height, width=width)
        return self._renderers[key]

    def _apply_camera(self, r: mujoco.Renderer, cam: Camera) -> None:
        T = self.T_world_base @ cam.T_base_cam
        R, pos = T[:3, :3], T[:3, 3]
        forward, up = R[:, 2], -R[:, 1]  # OpenCV z forward, y down -> GL up = -y
        extent = self.model.stat.extent
        near = self.model.vis.map.znear * extent
        far = self.model.vis.map.zfar * extent
        fx, fy, cx, cy = cam.K[0, 0], cam.K[1, 1], cam.K[0, 2], cam.K[1, 2]
        left, right = -cx / fx * near, (cam.width - cx) / fx * near
        bottom, top = -(cam.height - cy) / fy * near, cy / fy * near
        for gl in r.scene.camera:
            gl.pos[:] = pos
            gl.forward[:] = forward
            gl.up[:] = up
            gl.frustum_center = 0.5 * (left + right)
            gl.frustum_width = 0.5 * (right - left)
            gl.frustum_bottom = bottom
            gl.frustum_top = top
            gl.frustum_near = near
            gl.frustum_far = far
            gl.orthographic = 0

    def render(
        self,
        data: mujoco.MjData,
        cam: Camera,
        rgb: bool = True,
        depth: bool = True,
        segmentation: bool = False,
    ) -> RenderedView:
        """Render the current state ``data`` through ``cam``."""
        r = self._renderer(cam.width, cam.height)
        r.update_scene(data, camera=-1, scene_option=self._option)
        self._apply_camera(r, cam)
        out_rgb = out_depth = out_seg = None
        if rgb:
            out_rgb = r.render().copy()
        if depth:
            r.enable_depth_rendering()
            out_depth = r.render().copy()
            r.disable_depth_rendering()
            far = self.model.vis.map.zfar * self.model.stat.extent
            out_depth[out_depth >= far * 0.999] = np.inf
        if segmentation:
            r.enable_segmentation_rendering()
            seg = r.render()
            r.disable_segmentation_rendering()
            # (objid, objtype); keep geoms only
            out_seg = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1).astype(np.int32)
        return RenderedView(cam, out_rgb, out_depth, out_seg)

    def close(self) -> None:
        for r in self._renderers.values():
            # MuJoCo frees the GL objects in whichever context is current: only under this
            # renderer's own, or another live renderer's framebuffers are freed (its next frames
            # come back as garbage); one another thread holds is left (see waa.world.gl_context)
            close_renderer(r)
        self._renderers.clear()
