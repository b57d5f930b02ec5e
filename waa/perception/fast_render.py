"""One-pass RGB-D rendering for point-cloud capture.

:class:`~waa.world.render.MujocoRenderer` draws the scene twice per camera (colour,
then depth) with shadows and reflections on. A capture needs neither the effects nor
the second pass: here colour and depth are read back from one draw, which on a CPU
(llvmpipe) roughly halves the cost per camera. Multisampling is off so that depth is
exact. Metric depth follows MuJoCo's reverse-Z
projection, exactly as ``mujoco.Renderer`` converts it.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera
from waa.world.render import MujocoRenderer
from waa.world.types import CameraFrame


class FastRGBDRenderer(MujocoRenderer):
    """A :class:`MujocoRenderer` that reads colour and depth from a single draw.

    Args:
        model: Scene model.
        T_world_base: Robot base pose in MuJoCo's world frame.
        hidden_geoms: Geom ids never drawn (moved out of sight after the scene update),
            e.g. the robot when only the static scene is captured.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        T_world_base: NDArray[np.float64],
        hidden_geoms: Sequence[int] = (),
    ) -> None:
        super().__init__(model, T_world_base)
        self.hidden_geoms = frozenset(int(g) for g in hidden_geoms)

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        # Without multisampling the depth read back with the colour is exact (the
        # multisample resolve blends depth) and the draw is cheaper; the model's own
        # setting is restored for every other renderer.
        quality = self.model.vis.quality
        saved = int(quality.offsamples)
        quality.offsamples = 0
        try:
            return super()._renderer(width, height)
        finally:
            quality.offsamples = saved

    def render_rgbd(self, data: mujoco.MjData, cam: Camera, hidden: frozenset[int] | None = None) -> CameraFrame:
        """Colour (H, W, 3) and metric z-depth (H, W) (``inf`` = nothing hit) of ``cam``;
        ``hidden`` replaces the renderer's own hidden geoms for this frame."""
        r = self._renderer(cam.width, cam.height)
        r.update_scene(data, camera=-1, scene_option=self._option)
        self._apply_camera(r, cam)
        scn = r.scene
        scn.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        hidden = self.hidden_geoms if hidden is None else hidden
        if hidden:
            geom_type = int(mujoco.mjtObj.mjOBJ_GEOM)
            for i in range(scn.ngeom):
                g = scn.geoms[i]
                if g.objtype == geom_type and g.objid in hidden:
                    g.rgba[3] = 0.0
                    g.pos[:] = (0.0, 0.0, -1e3)  # far below the floor, outside every frustum
        return self._draw(r, cam)

    def _draw(self, r: mujoco.Renderer, cam: Camera) -> CameraFrame:
        """Draw the prepared scene of ``r`` once and read colour and metric depth back."""
        scn = r.scene
        r._gl_context.make_current()
        mujoco.mjr_render(r._rect, scn, r._mjr_context)
        rgb = np.empty((cam.height, cam.width, 3), np.uint8)
        zbuf = np.empty((cam.height, cam.width), np.float32)
        mujoco.mjr_readPixels(rgb, zbuf, r._rect, r._mjr_context)
        extent = self.model.stat.extent
        near = np.float32(self.model.vis.map.znear * extent)
        far = np.float32(self.model.vis.map.zfar * extent)
        c = np.float32(-0.5) * (-(far + near) / (far - near)) - np.float32(0.5)
        d = np.float32(-0.5) * (-(np.float32(2) * far * near) / (far - near))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # the far plane maps to inf
            depth = d / (zbuf.astype(np.float64) + c)
        depth[~np.isfinite(depth) | (depth >= far * 0.999)] = np.inf
        depth = depth.astype(np.float32)
        return CameraFrame(cam, np.flipud(rgb).copy(), np.flipud(depth).copy())

    def render_depth_geoms(self, data: mujoco.MjData, cam: Camera) -> tuple[NDArray[np.float32], NDArray[np.int32]]:
        """Metric z-depth (``inf`` = nothing hit) and the geom id per pixel (``-1`` = none) from
        one segmentation draw (``mujoco.Renderer`` needs two: a depth pass and a segmentation pass)."""
        r = self._renderer(cam.width, cam.height)
        r.update_scene(data, camera=-1, scene_option=self._option)
        self._apply_camera(r, cam)
        scn = r.scene
        flags = (mujoco.mjtRndFlag.mjRND_SEGMENT, mujoco.mjtRndFlag.mjRND_IDCOLOR)
        for f in flags:
            scn.flags[f] = 1
        try:
            frame = self._draw(r, cam)
        finally:
            for f in flags:
                scn.flags[f] = 0
        seg = frame.rgb.astype(np.int32)
        seg = seg[..., 0] + (seg[..., 1] << 8) + (seg[..., 2] << 16)  # segid + 1, 0 = background
        lut = np.full(scn.ngeom + 1, -1, np.int32)
        geom_type = int(mujoco.mjtObj.mjOBJ_GEOM)
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.segid >= 0 and g.objtype == geom_type:
                lut[g.segid + 1] = g.objid
        return frame.depth, lut[np.clip(seg, 0, scn.ngeom)]
