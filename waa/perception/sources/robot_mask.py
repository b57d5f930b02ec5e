"""Robot self-filter in image space: mask the pixels the FK robot covers.

A rig camera that sees the arm measures it; the self-filter then drops those points
(the FK surface stands for the robot). Filters such as ROS's ``realtime_urdf_filter``
do this per depth image instead: they draw the robot model at the encoder angles into
the camera and drop every pixel where the model lies in front of (or at) the measured
surface. Here the model is the FK surface samples, splatted into a robot depth image
(a minimum filter as wide as the samples' spacing at their depth closes the gaps
between them).

Drawing the arm's visual meshes costs most of a frame on a CPU renderer (~170k
triangles) and every pixel they cover is filtered anyway, so a camera filtered this
way can be drawn without them: what remains visible is the same up to the masks' one
or two pixel rim.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import grey_erosion

from waa.world.camera import Camera, project_points


def robot_depth(camera: Camera, robot: NDArray[np.float64], spacing: float) -> NDArray[np.float32]:
    """Depth (H, W) of the nearest FK robot sample per pixel, each sample spread over a square
    as wide as ``spacing`` (m) appears at the nearest sample's depth; ``inf`` where none.

    Args:
        camera: The rig camera.
        robot: FK surface samples (N, 3), base frame.
        spacing: Largest distance between neighbouring samples (m).
    """
    W, H = camera.width, camera.height
    out = np.full(H * W, np.inf, np.float32)
    if len(robot) == 0:
        return out.reshape(H, W)
    uv, z = project_points(camera, robot, float32=True)
    front = z > 1e-3
    if not front.any():
        return out.reshape(H, W)
    uv, z = uv[front], z[front]
    u, v = np.floor(uv[:, 0]).astype(np.intp), np.floor(uv[:, 1]).astype(np.intp)
    ok = (u >= 0) & (u < W) & (v >= 0) & (v < H)
    np.minimum.at(out, v[ok] * W + u[ok], z[ok])
    size = int(np.clip(np.ceil(camera.K[0, 0] * spacing / float(z.min())), 2, 15))
    return grey_erosion(out.reshape(H, W), size=(size, size), mode="constant", cval=np.inf)


def mask_robot(
    depth: NDArray[np.float32], camera: Camera, robot: NDArray[np.float64], spacing: float, margin: float = 0.01
) -> NDArray[np.float32]:
    """``depth`` with ``inf`` wherever the FK robot lies in front of the measured surface or
    within ``margin`` (m) of it (the robot itself, or what it hides).

    Args:
        depth: Measured z-depth (H, W), ``inf`` = nothing.
        camera: The camera that measured it.
        robot: FK surface samples (N, 3), base frame.
        spacing: Largest distance between neighbouring samples (m).
        margin: Depth tolerance (m) of the comparison.
    """
    hidden = robot_depth(camera, robot, spacing) < depth + np.float32(margin)
    out = depth.copy()
    out[hidden] = np.inf
    return out
