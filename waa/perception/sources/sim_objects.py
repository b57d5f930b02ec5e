"""The moving parts of the ``sim`` source: each captured once on its own, then posed by its body.

A body on its own joint moves its geoms rigidly: an object on a free joint, a drawer on
its slide, a door or a knob on its hinge. So each such part is rendered once, alone
(everything else hidden, so nothing occludes it: a closed drawer's inside is captured
too), stored in its body frame, and moved with the body's pose each capture: a Canvas
right after objects or drawers moved needs no rendering at all. The fixtures (table,
cabinet frames, stove) are rendered without any part, so lifting an object or opening a
drawer never leaves a hole where it stood.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.world.camera import Camera
from waa.world.pointcloud import fuse_frames, ring_cameras, voxel_indices

if TYPE_CHECKING:
    from waa.world.sim import SimWorld

#: Views of one object: three around it from above, one from nearly straight above.
OBJECT_VIEWS = ((40.0, (0.0, 120.0, 240.0)), (80.0, (30.0,)))
OBJECT_FOVY = 50.0


@dataclass
class ObjectSurface:
    """One moving part's surface samples in its body's frame.

    Attributes:
        body: The body on the part's own joint.
        geoms: Its geoms and those of the bodies it carries.
        local: Points in the body frame (N, 3).
        colors: Their colours (N, 3).
    """

    body: int
    geoms: frozenset[int]
    local: NDArray[np.float64]
    colors: NDArray[np.uint8]


def moving_parts(model: mujoco.MjModel, robot_geom: NDArray[np.bool_]) -> dict[int, list[int]]:
    """Bodies with a joint of their own and the (non-robot) geoms each one moves rigidly.

    A geom belongs to its nearest ancestor body (itself included) that has a joint: a
    drawer's handle moves with the drawer, a knob on a stove with the knob. Geoms with no
    jointed ancestor are fixtures and are left out."""
    jointed = {int(model.jnt_bodyid[j]) for j in range(model.njnt)}
    out: dict[int, list[int]] = {}
    for g in range(model.ngeom):
        if robot_geom[g]:
            continue
        b = int(model.geom_bodyid[g])
        while b > 0 and b not in jointed:
            b = int(model.body_parentid[b])
        if b > 0:
            out.setdefault(b, []).append(g)
    return out


def is_free(model: mujoco.MjModel, body: int) -> bool:
    """Whether ``body`` moves on a free joint (a loose object, not an articulated fixture part)."""
    adr, num = int(model.body_jntadr[body]), int(model.body_jntnum[body])
    return any(model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE for j in range(adr, adr + num))


def body_pose(world: SimWorld, body: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(R, p)`` of a body in the robot base frame."""
    R = world.T_base_world[:3, :3] @ world.data.xmat[body].reshape(3, 3)
    return R, world.to_base(world.data.xpos[body])


def object_cameras(world: SimWorld, body: int, geoms: list[int], size: int) -> list[Camera]:
    """:data:`OBJECT_VIEWS` around a loose object, as close as its size allows."""
    m, d = world.model, world.data
    centers = world.to_base(d.geom_xpos[geoms])
    center = centers.mean(axis=0)
    reach = float(np.max(np.linalg.norm(centers - center, axis=1) + m.geom_rbound[geoms]))
    distance = max(0.2, 1.3 * reach / np.tan(np.deg2rad(OBJECT_FOVY) / 2))
    return [
        c
        for elevation, azimuths in OBJECT_VIEWS
        for c in ring_cameras(center, size, distance, elevation, azimuths, OBJECT_FOVY, prefix=f"sim_obj{body}_")
    ]


def capture_part(
    renderer: FastRGBDRenderer, world: SimWorld, body: int, geoms: list[int], cams: list[Camera], voxel: float
) -> ObjectSurface:
    """Render one part alone from ``cams`` and keep its points in its body frame."""
    hidden = frozenset(range(world.model.ngeom)) - frozenset(geoms)
    cloud, _ = fuse_frames([renderer.render_rgbd(world.data, c, hidden) for c in cams], voxel=None)
    idx = voxel_indices(cloud.points, voxel)
    R, p = body_pose(world, body)
    return ObjectSurface(body, frozenset(geoms), (cloud.points[idx] - p) @ R, cloud.colors[idx])


def posed_points(world: SimWorld, obj: ObjectSurface) -> NDArray[np.float64]:
    """The object's points at its body's current pose (base frame)."""
    R, p = body_pose(world, obj.body)
    return obj.local @ R.T + p
