"""One rendered view with a geom id per lifted point (privileged), for the ``sim`` backend."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.perception.sim_entities import Entity, site_box
from waa.world.camera import Camera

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


def render_view(oracle: SimOracle, camera: Camera) -> SceneView:
    """Render ``camera``'s depth and geom segmentation and lift every hit pixel."""
    world = oracle.world
    frame = world.render(camera)
    seg = oracle.geom_segmentation(camera).reshape(-1)
    points, flat = camera.unproject_depth(frame.depth)
    geoms = seg[flat]
    keep = geoms >= 0
    points, flat, geoms = points[keep], flat[keep], geoms[keep]
    robot = np.asarray(world.robot_geom, bool)[geoms]
    return SceneView(camera, points, flat, geoms, robot, world)


def entity_points(view: SceneView, entity: Entity) -> NDArray[np.float64]:
    """The points of ``view`` that belong to ``entity``."""
    return view.points[view.entity_mask(entity)]
