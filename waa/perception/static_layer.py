"""A fixed camera's frame as its static scene, drawn once, and the moving geoms, drawn every turn.

On a CPU renderer a frame costs about the triangles it draws, and most of a LIBERO scene
never moves: the floor, walls, table and the fixtures' carcasses are welded to the world.
For a fixed camera their colour and depth are drawn once and kept; each turn draws only
the geoms that can move (objects, drawers, doors, the robot) and keeps, per pixel, the
nearer of the two. Without shadows, reflections or multisampling (see
:mod:`~waa.perception.fast_render`), and with every drawn geom opaque and every light on
a static body, that is the frame one draw of the whole scene gives: each pixel shows the
nearest surface, shaded by the same lights. A scene that breaks one of those conditions
is drawn whole.

The kept layer is keyed on the static geoms' poses and colours, so a change to them (a
new layout, a recoloured fixture) draws it anew.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.perception.fast_render import FastRGBDRenderer
from waa.world.camera import Camera
from waa.world.types import CameraFrame


def static_geoms(model: mujoco.MjModel) -> NDArray[np.intp]:
    """Geoms on bodies welded to the world (no joint and no mocap body between them and it)."""
    welded = (model.body_weldid == 0) & (model.body_mocapid < 0)
    return np.flatnonzero(welded[model.geom_bodyid]).astype(np.intp)


def layerable(model: mujoco.MjModel, option: mujoco.MjvOption) -> bool:
    """Whether the static and moving geoms of ``model`` may be drawn apart and composited by
    depth: every geom drawn (its group enabled in ``option``) is opaque, and no light moves."""
    drawn = np.asarray(option.geomgroup, bool)[np.clip(model.geom_group, 0, 5)]
    alpha = model.geom_rgba[:, 3].copy()
    mat = model.geom_matid
    alpha[mat >= 0] = model.mat_rgba[mat[mat >= 0], 3]
    opaque = bool(np.all((alpha[drawn] >= 1.0) | (alpha[drawn] <= 0.0)))  # alpha 0 is never drawn
    fixed_lights = bool(np.all(model.body_weldid[model.light_bodyid] == 0)) if model.nlight else True
    return opaque and fixed_lights


class StaticLayer:
    """Fixed cameras' frames as a kept static layer plus the moving geoms of each turn.

    Args:
        renderer: The renderer every draw goes through.
    """

    def __init__(self, renderer: FastRGBDRenderer) -> None:
        self.renderer = renderer
        model = renderer.model
        self.static = static_geoms(model)
        self._static_set = frozenset(int(g) for g in self.static)
        self.moving = frozenset(range(model.ngeom)) - self._static_set
        self.enabled = layerable(model, renderer._option) and len(self.static) > 0
        self._kept: dict[tuple, CameraFrame] = {}

    def _key(self, data: mujoco.MjData, cam: Camera, hidden: frozenset[int]) -> tuple:
        m, s = self.renderer.model, self.static
        return (
            cam.name,
            cam.T_base_cam.tobytes(),
            cam.K.tobytes(),
            hidden & self._static_set,
            data.geom_xpos[s].tobytes(),
            data.geom_xmat[s].tobytes(),
            m.geom_rgba[s].tobytes(),
            m.geom_matid[s].tobytes(),
        )

    def render_rgbd(self, data: mujoco.MjData, cam: Camera, hidden: frozenset[int] = frozenset()) -> CameraFrame:
        """The frame of fixed camera ``cam`` less the ``hidden`` geoms, as one draw would give it."""
        if not self.enabled:
            return self.renderer.render_rgbd(data, cam, hidden=hidden)
        key = self._key(data, cam, hidden)
        back = self._kept.get(key)
        if back is None:
            self._kept = {k: v for k, v in self._kept.items() if k[0] != cam.name}  # one layer per camera
            back = self._kept[key] = self.renderer.render_rgbd(data, cam, hidden=hidden | self.moving)
        front = self.renderer.render_rgbd(data, cam, hidden=hidden | self._static_set)
        nearer = front.depth < back.depth
        rgb = np.where(nearer[..., None], front.rgb, back.rgb)
        return CameraFrame(cam, rgb, np.where(nearer, front.depth, back.depth))
