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
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera
from waa.world.gl_context import close_renderer
from waa.world.render import MujocoRenderer
from waa.world.types import CameraFrame


@dataclass
class _Context:
    """A GL context (with its MuJoCo render context) shared by every renderer of one model."""

    model: mujoco.MjModel
    renderer: mujoco.Renderer
    users: int = 0


#: Contexts by model id. Making a context uploads every mesh and texture of the model (seconds
#: on llvmpipe, for each one); an image smaller than the offscreen buffer is drawn into its corner,
#: so the sim source, the Canvas and the grounding views of one scene share one.
_CONTEXTS: dict[int, list[_Context]] = {}


class FastRGBDRenderer(MujocoRenderer):
    """A :class:`MujocoRenderer` that reads colour and depth from a single draw.

    Args:
        model: Scene model.
        T_world_base: Robot base pose in MuJoCo's world frame.
        hidden_geoms: Geom ids never drawn (moved out of sight after the scene update),
            e.g. the robot when only the static scene is captured.
        private: Keep contexts of its own instead of sharing the model's, for a renderer that
            draws in another thread (:mod:`~waa.perception.sources.render_thread`).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        T_world_base: NDArray[np.float64],
        hidden_geoms: Sequence[int] = (),
        private: bool = False,
    ) -> None:
        super().__init__(model, T_world_base)
        self.hidden_geoms = frozenset(int(g) for g in hidden_geoms)
        self.private = private
        self._held: dict[int, _Context] = {}

    @property
    def visible_groups(self) -> NDArray[np.uint8]:
        """Per geom group, whether this renderer draws it (``MjvOption.geomgroup``)."""
        return np.asarray(self._option.geomgroup, np.uint8)

    def prepare_context(self, width: int, height: int) -> None:
        """Make the context that ``width x height`` images are drawn with, if there is none yet."""
        self._renderer(width, height)

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        """The model's shared context if its offscreen buffer holds ``width x height`` (any image
        is drawn into the buffer's corner), else a new shared one large enough; a private
        renderer looks among, and adds to, its own contexts only."""
        pool = [*self._held.values()] if self.private else _CONTEXTS.get(id(self.model), [])
        for ctx in pool:
            r = ctx.renderer
            if ctx.model is self.model and width <= r._mjr_context.offWidth and height <= r._mjr_context.offHeight:
                break
        else:
            ctx = _Context(self.model, self._new_renderer(width, height))
            if not self.private:
                _CONTEXTS.setdefault(id(self.model), []).append(ctx)
        if id(ctx) not in self._held:
            self._held[id(ctx)] = ctx
            ctx.users += 1
        return ctx.renderer

    def _new_renderer(self, width: int, height: int) -> mujoco.Renderer:
        # Without multisampling the depth read back with the colour is exact (the
        # multisample resolve blends depth) and the draw is cheaper; the model's own
        # setting is restored for every other renderer.
        vis = self.model.vis.global_
        vis.offwidth = max(vis.offwidth, width)
        vis.offheight = max(vis.offheight, height)
        quality = self.model.vis.quality
        saved = int(quality.offsamples)
        quality.offsamples = 0
        try:
            return mujoco.Renderer(self.model, height=vis.offheight, width=vis.offwidth)
        finally:
            quality.offsamples = saved

    def close(self) -> None:
        """Release the shared contexts this renderer used (the last user closes them)."""
        for ctx in self._held.values():
            ctx.users -= 1
            if ctx.users == 0:
                if not self.private:
                    _CONTEXTS[id(self.model)].remove(ctx)
                    if not _CONTEXTS[id(self.model)]:
                        del _CONTEXTS[id(self.model)]
                # MuJoCo frees GL objects in whichever context is current: only under this one
                close_renderer(ctx.renderer)
        self._held.clear()
        super().close()

    def render_rgbd(self, data: mujoco.MjData, cam: Camera, hidden: frozenset[int] | None = None) -> CameraFrame:
        """Colour (H, W, 3) and metric z-depth (H, W) (``inf`` = nothing hit) of ``cam``;
        ``hidden`` replaces the renderer's own hidden geoms for this frame."""
        r = self._prepare(data, cam, self.hidden_geoms if hidden is None else hidden)
        scn = r.scene
        scn.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        return self._draw(r, cam)

    def _prepare(self, data: mujoco.MjData, cam: Camera, hidden: frozenset[int] = frozenset()) -> mujoco.Renderer:
        """The renderer of ``cam``'s size with the scene of ``data`` seen through ``cam``, less the
        ``hidden`` geoms and those wholly outside the view.

        On llvmpipe a frame costs about its triangles (the robot's visual meshes alone have ~170k),
        so a geom that cannot show is not drawn at all: its type becomes ``mjGEOM_NONE``, which the
        renderer skips. Without shadows and reflections a geom outside the frustum changes no
        pixel, so the image is the same.
        """
        r = self._renderer(cam.width, cam.height)
        r.update_scene(data, camera=-1, scene_option=self._option)
        self._apply_camera(r, cam)
        scn = r.scene
        geom_type = int(mujoco.mjtObj.mjOBJ_GEOM)
        slots, ids = [], []
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.objtype == geom_type:
                slots.append(i)
                ids.append(g.objid)
        if slots:
            ids_a = np.asarray(ids, np.intp)
            drop = ~self._in_view(data, cam, ids_a)
            if hidden:
                drop |= np.isin(ids_a, np.fromiter(hidden, np.intp, len(hidden)))
            none = mujoco.mjtGeom.mjGEOM_NONE
            for i in np.asarray(slots)[drop]:
                scn.geoms[int(i)].type = none
        return r

    def _in_view(self, data: mujoco.MjData, cam: Camera, geoms: NDArray[np.intp]) -> NDArray[np.bool_]:
        """Whether each geom's bounding sphere reaches into ``cam``'s frustum (planes: radius 0, kept)."""
        T = np.linalg.inv(self.T_world_base @ cam.T_base_cam)  # MuJoCo world -> camera (OpenCV axes)
        p = data.geom_xpos[geoms] @ T[:3, :3].T + T[:3, 3]
        r = self.model.geom_rbound[geoms]
        fx, fy, cx, cy = cam.K[0, 0], cam.K[1, 1], cam.K[0, 2], cam.K[1, 2]
        # inward normals of the four side planes through the optical centre, as (N, 3) rows
        sides = np.array([[fx, 0.0, cx], [-fx, 0.0, cam.width - cx], [0.0, fy, cy], [0.0, -fy, cam.height - cy]])
        sides /= np.linalg.norm(sides, axis=1, keepdims=True)
        near = self.model.vis.map.znear * self.model.stat.extent
        far = self.model.vis.map.zfar * self.model.stat.extent
        inside = np.all(p @ sides.T >= -r[:, None], axis=1) & (p[:, 2] + r >= near) & (p[:, 2] - r <= far)
        return inside | (r <= 0)

    def _draw(self, r: mujoco.Renderer, cam: Camera) -> CameraFrame:
        """Draw the prepared scene of ``r`` once and read colour and metric depth back."""
        scn = r.scene
        r._gl_context.make_current()
        rect = mujoco.MjrRect(0, 0, cam.width, cam.height)  # the buffer's lower-left corner
        mujoco.mjr_render(rect, scn, r._mjr_context)
        rgb = np.empty((cam.height, cam.width, 3), np.uint8)
        zbuf = np.empty((cam.height, cam.width), np.float32)
        mujoco.mjr_readPixels(rgb, zbuf, rect, r._mjr_context)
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
        r = self._prepare(data, cam)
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
