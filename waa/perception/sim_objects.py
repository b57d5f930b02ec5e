"""The movable objects of the ``sim`` source: each captured once on its own, then posed by its body.

An object on a free joint only ever moves rigidly, so its surface is rendered once,
alone (everything else hidden, so no other object or fixture occludes it), stored in
its body frame, and moved with the body's pose each capture: a Canvas right after
objects moved needs no rendering at all. The fixtures (table, cabinets, drawers) are
rendered without any object, so lifting an object never leaves a hole where it stood.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.perception.fast_render import FastRGBDRenderer
from waa.world.pointcloud import fuse_frames, ring_cameras, voxel_indices

if TYPE_CHECKING:
    from waa.world.sim import SimWorld

#: Views of one object: three around it from above, one from nearly straight above.
OBJECT_VIEWS = ((40.0, (0.0, 120.0, 240.0)), (80.0, (30.0,)))
OBJECT_FOVY = 50.0


@dataclass
class ObjectSurface:
    """One free body's surface samples in its own frame.

    Attributes:
        body: The body on the free joint.
        geoms: Its geoms and those of the bodies it carries.
        local: Points in the body frame (N, 3).
        colors: Their colours (N, 3).
    """

    body: int
    geoms: frozenset[int]
    local: NDArray[np.float64]
    colors: NDArray[np.uint8]


def free_bodies(model: mujoco.MjModel, robot_geom: NDArray[np.bool_]) -> dict[int, list[int]]:
    """Bodies on a free joint and the (non-robot) geoms each one carries."""
    roots = {int(model.jnt_bodyid[j]) for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE}
    out: dict[int, list[int]] = {b: [] for b in roots}
    for g in range(model.ngeom):
        if robot_geom[g]:
            continue
        b = int(model.geom_bodyid[g])
        while b > 0 and b not in roots:
            b = int(model.body_parentid[b])
        if b > 0:
            out[b].append(g)
    return {b: gs for b, gs in out.items() if gs}


def body_pose(world: SimWorld, body: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(R, p)`` of a body in the robot base frame."""
    R = world.T_base_world[:3, :3] @ world.data.xmat[body].reshape(3, 3)
    return R, world.to_base(world.data.xpos[body])


def capture_object(
    renderer: FastRGBDRenderer, world: SimWorld, body: int, geoms: list[int], size: int, voxel: float
) -> ObjectSurface:
    """Render one object alone from :data:`OBJECT_VIEWS` and keep its points in its body frame."""
    m, d = world.model, world.data
    centers = world.to_base(d.geom_xpos[geoms])
    center = centers.mean(axis=0)
    reach = float(np.max(np.linalg.norm(centers - center, axis=1) + m.geom_rbound[geoms]))
    distance = max(0.2, 1.3 * reach / np.tan(np.deg2rad(OBJECT_FOVY) / 2))
    cams = [
        c
        for elevation, azimuths in OBJECT_VIEWS
        for c in ring_cameras(center, size, distance, elevation, azimuths, OBJECT_FOVY, prefix=f"sim_obj{body}_")
    ]
    hidden = frozenset(range(m.ngeom)) - frozenset(geoms)
    cloud, _ = fuse_frames([renderer.render_rgbd(d, c, hidden) for c in cams], voxel=None)
    idx = voxel_indices(cloud.points, voxel)
    R, p = body_pose(world, body)
    return ObjectSurface(body, frozenset(geoms), (cloud.points[idx] - p) @ R, cloud.colors[idx])


def posed_points(world: SimWorld, obj: ObjectSurface) -> NDArray[np.float64]:
    """The object's points at its body's current pose (base frame)."""
    R, p = body_pose(world, obj.body)
    return obj.local @ R.T + p
