"""Candidate gripper frames around a region's points: top-down, rim and side grasps.

Every candidate is a tool rotation ``R`` (columns: closing X, Y = Z x X, approach Z) and a
TCP position, in the base frame. They are generated deterministically from the object's
horizontal footprint (the axes of its smallest bounding rectangle in the x-y plane):

- **top-down**: approach straight down at the footprint centre, closing along the principal
  axes and every ``180 / yaw_steps`` degrees in between, at several depths below the top;
- **rim**: approach straight down on points of the object's upper rim, closing across the
  rim (radially): the pinch a bowl or a plate needs;
- **side**: approach horizontally along a principal axis (or straight from the robot), with
  the fingers closing horizontally (a bottle) or vertically (a horizontal handle bar);
- **tilted rim**: the same pinch with the hand leaning out over the rim by a few tens of
  degrees (closing still across the rim, the approach tilted towards the object's centre):
  the wrist then stays clear of what stands above the object (a bowl inside a drawer);
- **edge**: for a flat object wider than the hand opens (a plate), a straight-down pinch
  across its outer edge with the fingertips just above the surface it rests on: the outer
  finger stands beside the edge, the inner one on the object's floor, and closing slides the
  inner one to the rim (no finger fits under a rim only ~1 cm high any other way).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

DOWN = np.array([0.0, 0.0, -1.0])
UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Candidate:
    """An unscored gripper frame.

    Attributes:
        kind: ``top-down``, ``rim``, ``tilted-rim``, ``side`` or ``edge``.
        R: Tool rotation (3, 3) in the base frame.
        position: TCP position (3,) before re-centring between the pads.
        depth: How far the TCP lies inside the object from where the fingers meet it (m).
    """

    kind: str
    R: NDArray[np.float64]
    position: NDArray[np.float64]
    depth: float


@dataclass(frozen=True)
class Footprint:
    """The horizontal shape of a region's points.

    Attributes:
        centre: Centre of the smallest bounding rectangle (x, y).
        axes: The rectangle's axes (2, 2): rows are unit x-y vectors, the longer side first.
        extent: Extent along each axis (2,).
        z_min: Lowest point.
        z_max: Highest point (98th percentile, robust to stray points).
    """

    centre: NDArray[np.float64]
    axes: NDArray[np.float64]
    extent: NDArray[np.float64]
    z_min: float
    z_max: float


def footprint(points: NDArray[np.float64]) -> Footprint:
    """Smallest-area bounding rectangle of the points' x-y projection (rotating calipers
    over the convex hull's edges; principal axes when the hull is degenerate)."""
    xy = points[:, :2]
    axes = _rectangle_axes(xy)
    proj = xy @ axes.T
    lo, hi = proj.min(axis=0), proj.max(axis=0)
    centre = 0.5 * (lo + hi) @ axes
    return Footprint(centre, axes, hi - lo, float(points[:, 2].min()), float(np.percentile(points[:, 2], 98)))


def _rectangle_axes(xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rows: unit axes of the smallest-area rectangle, the longer side first, signs fixed."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = xy[ConvexHull(xy).vertices]
        edges = np.diff(np.vstack([hull, hull[:1]]), axis=0)
        angles = np.unique(np.round(np.arctan2(edges[:, 1], edges[:, 0]) % (np.pi / 2), 9))
    except (QhullError, ValueError):  # collinear or too few points
        mean = xy.mean(axis=0)
        vecs = np.linalg.eigh(np.cov((xy - mean).T) if len(xy) > 2 else np.eye(2))[1]
        angles = np.array([np.arctan2(vecs[1, -1], vecs[0, -1]) % (np.pi / 2)])
        hull = xy
    best, best_area = angles[0], np.inf
    for a in angles:
        u, v = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
        area = np.ptp(hull @ u) * np.ptp(hull @ v)
        if area < best_area - 1e-12:
            best, best_area = a, area
    u, v = np.array([np.cos(best), np.sin(best)]), np.array([-np.sin(best), np.cos(best)])
    axes = np.stack([u, v]) if np.ptp(hull @ u) >= np.ptp(hull @ v) else np.stack([v, u])
    for a in axes:  # a deterministic sign: first non-zero coordinate positive
        if a[0] < -1e-9 or (abs(a[0]) <= 1e-9 and a[1] < 0):
            a *= -1.0
    return axes


def top_down_frame(closing_xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Tool rotation approaching straight down and closing along ``closing_xy``, with the
    closing direction's yaw folded into [0, 180) degrees (the two are the same grasp)."""
    x = np.array([closing_xy[0], closing_xy[1], 0.0])
    x /= np.linalg.norm(x)
    if np.arctan2(x[1], x[0]) < -1e-9 or np.arctan2(x[1], x[0]) >= np.pi - 1e-9:
        x = -x
    return np.column_stack([x, np.cross(DOWN, x), DOWN])


def side_frame(approach_xy: NDArray[np.float64], vertical_closing: bool) -> NDArray[np.float64]:
    """Tool rotation approaching horizontally along ``approach_xy``; the fingers close
    horizontally (tool Y up) or vertically (tool X up)."""
    z = np.array([approach_xy[0], approach_xy[1], 0.0])
    z /= np.linalg.norm(z)
    x = UP.copy() if vertical_closing else np.cross(UP, z)
    return np.column_stack([x, np.cross(z, x), z])


def farthest_points(points: NDArray[np.float64], k: int) -> NDArray[np.intp]:
    """``k`` well-spread indices (farthest-point sampling from the first point)."""
    if len(points) <= k:
        return np.arange(len(points))
    picked = [0]
    d = np.linalg.norm(points - points[0], axis=1)
    for _ in range(k - 1):
        i = int(np.argmax(d))
        picked.append(i)
        d = np.minimum(d, np.linalg.norm(points - points[i], axis=1))
    return np.array(picked)


def top_down_candidates(fp: Footprint, yaw_steps: int, depths: tuple[float, ...]) -> list[Candidate]:
    """Straight-down grasps at the footprint centre (see the module docstring)."""
    base = float(np.arctan2(fp.axes[0, 1], fp.axes[0, 0]))
    yaws = {round(float((base + k * np.pi / yaw_steps) % np.pi), 6) for k in range(yaw_steps)}
    yaws |= {round(float((base + np.pi / 2) % np.pi), 6)}
    out = []
    for yaw in sorted(yaws):
        R = top_down_frame(np.array([np.cos(yaw), np.sin(yaw)]))
        for d in depths:
            out.append(Candidate("top-down", R, np.array([*fp.centre, fp.z_max - d]), d))
    return out


def rim_candidates(
    points: NDArray[np.float64],
    fp: Footprint,
    samples: int,
    depths: tuple[float, ...],
    band: float = 0.01,
    tilts: tuple[float, ...] = (),
) -> list[Candidate]:
    """Pinches across the upper rim, straight down and leaning by each of ``tilts`` (degrees;
    see the module docstring)."""
    upper = points[points[:, 2] >= fp.z_max - band]
    radial = upper[:, :2] - fp.centre
    r = np.linalg.norm(radial, axis=1)
    upper, radial, r = upper[r > 0.01], radial[r > 0.01], r[r > 0.01]
    if len(upper) == 0:
        return []
    # the outermost upper points form the rim; spread the samples around it
    outer = r >= np.percentile(r, 60)
    upper, radial, r = upper[outer], radial[outer], r[outer]
    order = np.lexsort((upper[:, 1], upper[:, 0]))  # deterministic start for the sampling
    upper, radial, r = upper[order], radial[order], r[order]
    if tilts and not _hollow(points, fp):
        tilts = ()  # a leaning pinch needs a real rim: a solid top would be pinched at its corner
    out = []
    for i in farthest_points(upper[:, :2], samples):
        frames = [("rim", top_down_frame(radial[i] / r[i]))]
        frames += [("tilted-rim", tilted_frame(radial[i] / r[i], t)) for t in tilts]
        for kind, R in frames:
            for d in depths:
                out.append(Candidate(kind, R, np.array([upper[i, 0], upper[i, 1], upper[i, 2] - d]), d))
    return out


def _hollow(points: NDArray[np.float64], fp: Footprint, depth: float = 0.01) -> bool:
    """The object's middle lies at least ``depth`` below its top (a bowl, a plate), seen from above."""
    r = np.linalg.norm(points[:, :2] - fp.centre, axis=1)
    middle = points[r < 0.4 * max(float(r.max()), 1e-6), 2]
    return bool(len(middle)) and float(np.median(middle)) < fp.z_max - depth


def tilted_frame(radial_xy: NDArray[np.float64], tilt_deg: float) -> NDArray[np.float64]:
    """Tool rotation closing along the outward ``radial_xy`` tilted ``tilt_deg`` below the
    horizontal (the outer finger lower); the approach, perpendicular to it in the same vertical
    plane, points down and leans towards the object's centre (the hand stands outside the rim)."""
    if not 0.0 < tilt_deg < 90.0:
        raise ValueError(f"tilt_deg must lie in (0, 90), got {tilt_deg}")
    u = np.array([radial_xy[0], radial_xy[1], 0.0]) / np.linalg.norm(radial_xy)
    t = np.deg2rad(tilt_deg)
    x = np.cos(t) * u - np.sin(t) * UP
    z = -np.sin(t) * u - np.cos(t) * UP
    return np.column_stack([x, np.cross(z, x), z])


def edge_candidates(
    points: NDArray[np.float64], fp: Footprint, samples: int, heights: tuple[float, ...], inset: float
) -> list[Candidate]:
    """Low pinches across the outer edge of a flat object (see the module docstring): closing
    radially, the pads' midpoint ``inset`` inside the outermost points, the TCP ``heights``
    above the object's lowest point."""
    xy = points[:, :2] - fp.centre
    r = np.linalg.norm(xy, axis=1)
    edge = points[r >= max(float(np.percentile(r, 85)), 0.01)]
    if len(edge) == 0:
        return []
    edge = edge[np.lexsort((edge[:, 1], edge[:, 0]))]
    out = []
    for i in farthest_points(edge[:, :2], samples):
        u = edge[i, :2] - fp.centre
        u /= np.linalg.norm(u)
        R = top_down_frame(u)
        for h in heights:
            out.append(Candidate("edge", R, np.array([*(edge[i, :2] - inset * u), fp.z_min + h]), 0.0))
    return out


def side_candidates(
    points: NDArray[np.float64],
    fp: Footprint,
    robot_xy: NDArray[np.float64],
    heights: tuple[float, ...],
    depths: tuple[float, ...],
) -> list[Candidate]:
    """Horizontal approaches from the robot's side of the object (see the module docstring)."""
    to_obj = fp.centre - robot_xy
    dirs = [fp.axes[0], -fp.axes[0], fp.axes[1], -fp.axes[1]]
    if np.linalg.norm(to_obj) > 1e-6:
        dirs.append(to_obj / np.linalg.norm(to_obj))
        dirs = [a for a in dirs if a @ to_obj > 0.0]  # the hand comes from the robot's side
    out = []
    height = fp.z_max - fp.z_min
    for a in dirs:
        near = float((points[:, :2] @ a).min())  # where the fingers meet the object
        far = float((points[:, :2] @ a).max())
        lateral = fp.centre - (fp.centre @ a) * a
        for vertical in (False, True):
            R = side_frame(a, vertical)
            for f in heights:
                z = fp.z_min + f * height
                for d in depths:
                    s = min(near + d, 0.5 * (near + far))
                    out.append(Candidate("side", R, np.array([*(lateral + s * a), z]), s - near))
    return out
