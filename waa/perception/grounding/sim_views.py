"""One rendered view with a geom id per lifted point (privileged), for the ``sim`` backend."""

from __future__ import annotations

import atexit
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.perception.grounding.sim_entities import Entity, site_box
from waa.perception.sources.base import state_key
from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.world.camera import Camera
from waa.world.pointcloud import voxel_indices

if TYPE_CHECKING:
    from waa.world.privileged import SimOracle
    from waa.world.sim import SimWorld

#: How far above a flat goal region's box its visible surface may lie (the stove's cook
#: region sits under the burner plate, the basket's contain region on its floor).
SITE_HEADROOM = 0.05


@dataclass
class SceneView:
    """Points lifted from one camera's depth with the geom each pixel shows.

    Attributes:
        camera: The camera.
        points: Base-frame points (M, 3) of the pixels that hit something.
        pixels: Their flat pixel indices ``row * W + col``.
        geoms: Their geom ids.
        robot: Which of them lie on the robot.
        world: The world it was rendered from (for goal-region boxes).
    """

    camera: Camera
    points: NDArray[np.float64]
    pixels: NDArray[np.intp]
    geoms: NDArray[np.int32]
    robot: NDArray[np.bool_]
    world: SimWorld
    _masks: dict[str, NDArray[np.bool_]] = field(default_factory=dict, repr=False)

    def entity_mask(self, entity: Entity) -> NDArray[np.bool_]:
        """Which points belong to ``entity`` (for a goal region: the non-robot points in its
        box's column, up to :data:`SITE_HEADROOM` above it)."""
        if entity.label not in self._masks:
            if entity.site >= 0:
                lo, hi = site_box(self.world, entity.site)
                if hi[2] - lo[2] < 0.02:  # a flat region marks a surface that may lie above it
                    hi = hi + np.array([0.0, 0.0, SITE_HEADROOM])
                lo = lo - np.array([0.0, 0.0, 0.01])
                inside = np.all((self.points >= lo) & (self.points <= hi), axis=1)
                self._masks[entity.label] = inside & ~self.robot
            else:
                self._masks[entity.label] = np.isin(self.geoms, np.fromiter(entity.geoms, np.int32))
        return self._masks[entity.label]


_SEGMENTER: list = []  # [(model, renderer)]: one kept, a new model replaces it


def _release_segmenter() -> None:
    """Close the kept renderer (and forget the views it rendered)."""
    _VIEWS.clear()
    if _SEGMENTER:
        _SEGMENTER.pop()[1].close()


def _segmenter(world: SimWorld) -> FastRGBDRenderer:
    """The one-pass depth + segmentation renderer of ``world``'s model."""
    if not _SEGMENTER or _SEGMENTER[0][0] is not world.model:
        _release_segmenter()
        r = FastRGBDRenderer(world.model, world.T_world_base)
        c = world.workspace_center()
        r.render_depth_geoms(world.data, Camera.look_at("warm_up", c + [1.0, 0.0, 1.0], c, 16, 16, 45.0))
        # the GL backend is up now: this exit hook comes after its own, so runs first (last in, first out)
        atexit.register(_release_segmenter)
        _SEGMENTER.append((world.model, r))
    return _SEGMENTER[0][1]


#: Views kept for reuse: queries on an unchanged scene (detect, then locate, the same view)
#: render each viewpoint once.
_KEPT_VIEWS = 8
_VIEWS: OrderedDict[tuple, SceneView] = OrderedDict()


def render_view(oracle: SimOracle, camera: Camera) -> SceneView:
    """Render ``camera``'s depth and geom segmentation (one draw) and lift every hit pixel.

    A view of the same camera at the same instant (:func:`~waa.perception.sources.base.state_key`)
    is the one rendered before.
    """
    world = oracle.world
    pose = (camera.width, camera.height, camera.K.tobytes(), camera.T_base_cam.tobytes())
    key = (id(world.model), state_key(world), pose)
    view = _VIEWS.get(key)
    if view is not None and view.world is world:
        _VIEWS.move_to_end(key)
        return view
    view = _render_view(world, camera)
    _VIEWS[key] = view
    while len(_VIEWS) > _KEPT_VIEWS:
        _VIEWS.popitem(last=False)
    return view


def _render_view(world: SimWorld, camera: Camera) -> SceneView:
    depth, seg = _segmenter(world).render_depth_geoms(world.data, camera)
    seg = seg.reshape(-1)
    points, flat = camera.unproject_depth(depth)
    geoms = seg[flat]
    keep = geoms >= 0
    points, flat, geoms = points[keep], flat[keep], geoms[keep]
    robot = np.asarray(world.robot_geom, bool)[geoms]
    return SceneView(camera, points, flat, geoms, robot, world)


def entity_points(view: SceneView, entity: Entity) -> NDArray[np.float64]:
    """The points of ``view`` that belong to ``entity``."""
    return view.points[view.entity_mask(entity)]


def gather(
    oracle: SimOracle,
    entity: Entity,
    main: SceneView,
    cameras: list[Camera],
    keep: Callable[[NDArray[np.float64]], NDArray[np.bool_]],
    voxel: float,
    context_radius: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Fuse ``entity``'s points from ``main`` and extra ``cameras``.

    Args:
        oracle: Privileged access to the world.
        entity: What to collect.
        main: The given view (its mask is returned).
        cameras: Extra viewpoints to render.
        keep: Which of the entity's points to keep (a ``within`` restriction).
        voxel: Voxel edge thinning the fused points (m).
        context_radius: How far around the entity's box other points are kept (m).

    Returns:
        ``(points, context, mask)``: the entity's fused points, the other non-robot scene
        points around them, and the entity's pixels in ``main`` (H, W).
    """
    own, rest = [], []
    for v in [main, *(render_view(oracle, c) for c in cameras)]:
        sel = v.entity_mask(entity)
        p = v.points[sel]
        own.append(p[keep(p)])
        rest.append(v.points[~sel & ~v.robot])
    pts = np.concatenate(own)
    pts = pts[voxel_indices(pts, voxel)]
    sel = main.entity_mask(entity)
    mask = np.zeros((main.camera.height, main.camera.width), bool)
    mask.reshape(-1)[main.pixels[sel][keep(main.points[sel])]] = True
    context = np.concatenate(rest)
    if len(pts):
        lo, hi = pts.min(axis=0) - context_radius, pts.max(axis=0) + context_radius
        context = context[np.all((context >= lo) & (context <= hi), axis=1)]
        context = context[voxel_indices(context, voxel)]
    return pts, context, mask


def aim_point(world: SimWorld, entity: Entity) -> NDArray[np.float64]:
    """Where to point the extra viewpoints when the given view does not see the match."""
    if entity.site >= 0:
        return world.to_base(world.data.site_xpos[entity.site])
    return world.to_base(world.data.geom_xpos[sorted(entity.geoms)].mean(axis=0))


def top_centre(points: NDArray[np.float64], radius: float) -> NDArray[np.float64]:
    """Centre of the horizontal footprint, at the highest point within ``radius`` of it."""
    lo, hi = np.percentile(points[:, :2], [2.0, 98.0], axis=0)
    c = 0.5 * (lo + hi)
    near = np.linalg.norm(points[:, :2] - c, axis=1) < radius
    z = points[near, 2].max() if near.any() else points[:, 2].max()
    return np.array([c[0], c[1], z])
