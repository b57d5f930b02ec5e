"""A region from a box drawn on one calibrated view: the pixels inside, lifted with depth, minus the support.

Used by every grounding backend whose answer is a box on an image (a VLM's, a person's): the
pixels inside the box are lifted with the view's metric depth, points no higher than the box's
border ring (plus a tolerance) count as the surface the object stands on and are dropped, and
the scene points around what is left become the region's collision context.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from waa.perception.grounding.base import NotVisibleError
from waa.perception.grounding.types import Region
from waa.world.camera import Camera


@dataclass(frozen=True)
class BoxLift:
    """How a box becomes a region.

    Attributes:
        surface_tolerance_m: Height above the box border below which points count as the support.
        min_points: Fewest region points kept after removing the support (else all box points).
        context_radius: Scene points this far around the region become its collision context (m).
    """

    surface_tolerance_m: float = 0.006
    min_points: int = 20
    context_radius: float = 0.12


def _above_support(pts, rows, cols, inside, box, tolerance: float) -> NDArray[np.bool_]:
    u0, v0, u1, v1 = box
    ring_w = max(1, int(0.12 * min(u1 - u0, v1 - v0)))
    inner = (cols >= u0 + ring_w) & (cols < u1 - ring_w) & (rows >= v0 + ring_w) & (rows < v1 - ring_w)
    ring = inside & ~inner
    if not ring.any():
        return np.ones(len(pts), bool)
    return pts[:, 2] > float(np.median(pts[ring, 2])) + tolerance


def region_from_box(
    camera: Camera,
    depth: NDArray[np.floating],
    box: tuple[int, int, int, int],
    *,
    query: str,
    label: str,
    backend: str,
    note: str,
    where: str = "",
    lift: BoxLift,
    within: Region | None = None,
    exclude: NDArray[np.bool_] | None = None,
) -> Region:
    """The region inside pixel box ``(u0, v0, u1, v1)`` of ``camera``'s view.

    Args:
        camera, depth: The view and its metric depth.
        box: Pixel box, corners included-excluded.
        query, label, backend, note: What the region records (``note`` says how it was drawn).
        where: Added to the description (``" in Contact Front"``).
        lift: Support removal and context settings.
        within: Keep only points inside this region.
        exclude: Per-pixel mask of points never part of the region (the robot's own body).

    Raises:
        NotVisibleError: When no depth lies inside the box.
    """
    u0, v0, u1, v1 = box
    pts, flat = camera.unproject_depth(depth)
    rows, cols = flat // camera.width, flat % camera.width
    inside = (cols >= u0) & (cols < u1) & (rows >= v0) & (rows < v1)
    if exclude is not None:
        inside &= ~exclude.reshape(-1)[flat]
    if within is not None:
        inside &= within.contains(pts, 0.01)
    if not inside.any():
        raise NotVisibleError(f"no depth inside the box for {query!r}{where}: box a visible surface")
    keep = inside & _above_support(pts, rows, cols, inside, box, lift.surface_tolerance_m)
    if keep.sum() < lift.min_points:
        keep = inside
    region_pts = pts[keep]
    mask = np.zeros((camera.height, camera.width), bool)
    mask.reshape(-1)[flat[keep]] = True
    lo, hi = region_pts.min(axis=0) - lift.context_radius, region_pts.max(axis=0) + lift.context_radius
    near = ~keep & np.all((pts >= lo) & (pts <= hi), axis=1)
    region = Region(
        query=query,
        label=label,
        kind="object",
        points=region_pts,
        centroid=region_pts.mean(axis=0),
        view=camera,
        mask=mask,
        bbox=(int(u0), int(v0), int(u1), int(v1)),
        context=pts[near],
        backend=backend,
        privileged=False,
        notes=[note],
    )
    size = (region.box[1] - region.box[0]) * 100
    region.description = (
        f"{label}: {len(region_pts)} visible points{where}, "
        f"centroid [{', '.join(f'{c:.3f}' for c in region.centroid)}] m, "
        f"extent {size[0]:.1f} x {size[1]:.1f} x {size[2]:.1f} cm"
    )
    return region
