"""The simulator's image of a fixed camera drawn in two layers: what can never move, kept, and the rest.

On llvmpipe a frame costs its triangles plus its pixels' shading, and at large panels the pixels
dominate: a 1024 px agentview of a LIBERO scene spends most of its time on the table, the walls and
the fixtures, which no turn moves. So the geoms of bodies that cannot move (no joint on their way to
the world, not mocap) are drawn once per camera into a kept layer with their depth, and every turn
draws only the others (the arm, the objects, drawers and doors) and keeps, per pixel, the nearer of
the two. A camera is drawn that way from its second frame at the same pose on (a wrist camera, which
moves with the arm, is always drawn in one pass). Without shadows and reflections a geom's pixels do
not depend on any other geom, so the result is the one-pass image (the tests check it pixel for
pixel); a scene with a visible transparent geom, which blends with whatever lies behind it, is always
drawn in one pass.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.workspace.reuse import camera_key
from waa.world.camera import Camera
from waa.world.types import CameraFrame


def movable_geoms(model: mujoco.MjModel) -> NDArray[np.bool_]:
    """Per geom, whether its body can move: it or a body on its way to the world has a joint, or is mocap."""
    moves = np.zeros(model.nbody, bool)
    for b in range(1, model.nbody):  # parents come before their children
        moves[b] = model.body_jntnum[b] > 0 or model.body_mocapid[b] >= 0 or moves[model.body_parentid[b]]
    return moves[model.geom_bodyid]


def has_visible_transparency(model: mujoco.MjModel, groups: NDArray[np.uint8]) -> bool:
    """Whether a geom drawn with these ``groups`` visible (``MjvOption.geomgroup``) is translucent."""
    alpha = model.geom_rgba[:, 3].copy()
    mat = model.geom_matid
    alpha[mat >= 0] = model.mat_rgba[mat[mat >= 0], 3]  # a material's colour replaces the geom's
    shown = np.asarray(groups, bool)[np.clip(model.geom_group, 0, len(groups) - 1)] & (alpha > 0)
    return bool((shown & (alpha < 1)).any())


class StaticLayers:
    """Draws camera frames, those of cameras that stay put as a kept layer of the unmovable geoms plus
    the movable ones (see the module docstring)."""

    def __init__(self, renderer: FastRGBDRenderer) -> None:
        self.renderer = renderer
        model = renderer.model
        moving = movable_geoms(model)
        self._moving = frozenset(np.flatnonzero(moving).tolist())
        self._still = frozenset(np.flatnonzero(~moving).tolist())
        self._still_ids = np.flatnonzero(~moving)
        #: Whether frames may be drawn in layers at all (both kinds of geoms, nothing translucent).
        self.layered = bool(self._moving and self._still) and not has_visible_transparency(
            model, renderer.visible_groups
        )
        # per camera name: its last pose, and the kept layer (pose, unmovable geoms' poses, frame)
        self._last: dict[str, tuple] = {}
        self._kept: dict[str, tuple[tuple, bytes, CameraFrame]] = {}

    def render(self, data: mujoco.MjData, cam: Camera) -> CameraFrame:
        """The frame of ``cam`` at ``data``'s state: in one pass the first time the camera is at this pose,
        else over the kept layer (drawn now if an unmovable geom changed)."""
        key = camera_key(cam)
        repeated = self._last.get(cam.name) == key
        self._last[cam.name] = key
        if not (self.layered and repeated):
            self._kept.pop(cam.name, None)
            return self.renderer.render_rgbd(data, cam)
        poses = data.geom_xpos[self._still_ids].tobytes() + data.geom_xmat[self._still_ids].tobytes()
        kept = self._kept.get(cam.name)
        if kept is None or kept[0] != key or kept[1] != poses:
            kept = self._kept[cam.name] = (key, poses, self.renderer.render_rgbd(data, cam, hidden=self._moving))
        layer = kept[2]
        front = self.renderer.render_rgbd(data, cam, hidden=self._still)
        nearer = front.depth < layer.depth
        rgb = np.where(nearer[..., None], front.rgb, layer.rgb)
        return CameraFrame(cam, rgb, np.where(nearer, front.depth, layer.depth))
