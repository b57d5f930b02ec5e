"""The highlighted interaction region: the gripper and what it is about to touch."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from waa.perception.sources.labels import PointLabel
from waa.workspace.errors import ViewSelectionError
from waa.world.pointcloud import PointCloud, voxel_indices


@dataclass
class InteractionRegion:
    """Points the Contact views must show, and the points that may hide them.

    Attributes:
        center: Point the Contact cameras look at (base frame).
        radius: Radius of the sphere around ``center`` holding region and gripper (m).
        points: Highlighted region points (target object / neighbourhood), (N, 3).
        gripper: Gripper points near the finger pads, (M, 3).
        occluders: Every other cloud point near the region, voxel-thinned, (K, 3).
    """

    center: NDArray[np.float64]
    radius: float
    points: NDArray[np.float64]
    gripper: NDArray[np.float64]
    occluders: NDArray[np.float64]


def _thin(points: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """At most ``n`` points, evenly strided (deterministic)."""
    if len(points) <= n:
        return points
    return points[np.linspace(0, len(points) - 1, n).astype(int)]


def _sq_dist(points: NDArray[np.float64], c: NDArray[np.float64]) -> NDArray[np.float64]:
    d = points - c
    return np.einsum("ij,ij->i", d, d)


def surface_below(
    points: NDArray[np.float64], free: NDArray[np.bool_], tcp: NDArray[np.float64], radius: float, depth: float = 0.03
) -> NDArray[np.bool_]:
    """The top surface under the gripper: ``free`` points in the vertical column of
    ``radius`` below the TCP that lie within ``depth`` of the column's highest point."""
    # the exact distance only for points in the column's bounding square (a cheap first cut)
    near = np.flatnonzero(
        (np.abs(points[:, 0] - tcp[0]) < radius) & (np.abs(points[:, 1] - tcp[1]) < radius) & (points[:, 2] < tcp[2])
    )
    col = np.zeros(len(points), bool)
    col[near] = free[near] & (_sq_dist(points[near, :2], tcp[:2]) < radius**2)
    if not col.any():
        return col
    top = points[col, 2].max()
    return col & (points[:, 2] > top - depth)


def interaction_region(
    cloud: PointCloud,
    tcp: ArrayLike,
    target: ArrayLike | None = None,
    target_points: NDArray[np.float64] | None = None,
    neighbourhood: float = 0.05,
    gripper_reach: float = 0.08,
    occluder_reach: float = 0.6,
    occluder_voxel: float = 0.02,
    local_margin: float = 0.03,
    max_points: int = 400,
) -> InteractionRegion:
    """Build the region from a labelled cloud.

    The region is ``target_points`` when given (a detected object), else the scene
    points within ``neighbourhood`` of ``target`` (a located point), else the surface
    right below the gripper (:func:`surface_below`); the held object always belongs
    to it. The gripper part is the robot points within ``gripper_reach`` of
    the TCP (finger-pad midpoint). Occluders are the other points within
    ``occluder_reach``, voxel-thinned, minus those within ``local_margin`` of a shown
    point.
    """
    tcp = np.asarray(tcp, dtype=np.float64)
    pts, lab = cloud.points, cloud.labels
    if lab is None:
        raise ViewSelectionError("the cloud has no labels: build it with a waa.perception source")
    robot = lab == int(PointLabel.ROBOT)
    held = lab == int(PointLabel.HELD)
    gripper_mask = np.zeros(len(pts), bool)
    robot_idx = np.flatnonzero(robot)
    gripper_mask[robot_idx] = _sq_dist(pts[robot_idx], tcp) < gripper_reach**2
    if target_points is not None and len(target_points):
        region_pts = np.asarray(target_points, dtype=np.float64)
        region_mask = np.zeros(len(pts), bool)
    elif target is not None:
        anchor = np.asarray(target, dtype=np.float64)
        region_mask = ~robot & ~held & (_sq_dist(pts, anchor) < neighbourhood**2)
        region_pts = pts[region_mask]
    else:
        region_mask = surface_below(pts, ~robot & ~held, tcp, neighbourhood)
        region_pts = pts[region_mask]
    region_mask = region_mask | held
    region_pts = np.concatenate([region_pts, pts[held]])
    gripper = pts[gripper_mask]
    if len(gripper) == 0 and len(region_pts) == 0:
        raise ViewSelectionError("nothing to look at: no gripper or region points in the cloud")
    both = np.concatenate([region_pts, gripper, tcp[None]])
    lo, hi = both.min(axis=0), both.max(axis=0)
    center = 0.5 * (lo + hi)
    radius = float(max(np.linalg.norm(both - center, axis=1).max(), 0.03))
    others = ~(region_mask | gripper_mask) & (_sq_dist(pts, center) < occluder_reach**2)
    occ = pts[others]
    # occluders only need voxel coverage: a regular subsample first keeps the voxel pass cheap
    stride = max(1, len(occ) // 30_000)
    occ = occ[::stride]
    occ = occ[voxel_indices(occ, occluder_voxel)]
    region_pts, gripper = _thin(region_pts, max_points), _thin(gripper, max_points)
    # the surface right around the region (the table under an object, the rest of the
    # object) is not an occluder: on a coarse z-buffer it would hide its own neighbours
    shown = np.concatenate([region_pts, gripper])
    if len(occ) and len(shown):
        dist, _ = cKDTree(shown).query(occ, k=1, distance_upper_bound=local_margin)
        occ = occ[~np.isfinite(dist)]
    return InteractionRegion(center, radius, region_pts, gripper, occ)
