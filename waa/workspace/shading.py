"""Shading of splat-rendered panels, so shapes and contacts read at a glance.

A point cloud's colours alone leave a white gripper invisible on a white table. Three
cheap screen-space passes over the panel's own depth fix that:

* eye-dome lighting: a pixel lying behind its neighbours (a silhouette's far side, a
  crease) is darkened by ``exp(-k * sum(max(0, log z - log z_n)))``, which outlines
  every depth edge, e.g. the gripper against the table right behind it;
* Lambert shading from normals estimated on the (smoothed) depth, lit from above, so
  surfaces facing different ways differ in brightness;
* emphasis: the held object gets a coloured rim, and what lies far from the
  interaction region is dimmed a little, so the region draws the eye.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import binary_erosion, gaussian_filter

from waa.perception.sources.labels import PointLabel
from waa.world.camera import Camera

HELD_COLOR = (255, 150, 40)


@dataclass(frozen=True)
class ShadingConfig:
    """Strengths of the passes (0 turns one off).

    Attributes:
        edl_strength: ``k`` of the eye-dome term.
        edl_radius: Neighbour distance of the eye-dome term (px).
        edl_floor: Log-depth steps below this are ignored by the eye-dome term.
        lambert: Weight of the Lambert term (0 = flat colours).
        smooth_px: Depth smoothing before normals are estimated (Gaussian sigma, px), at
            least ``smooth_per_splat`` times the typical splat edge of the panel.
        smooth_per_splat: See ``smooth_px``.
        focus_dim: Brightness factor far from the interaction region (1 = no dimming).
        focus_reach: "Far" starts at this multiple of the region's radius.
        held_rim: Width of the held object's rim (px).
    """

    edl_strength: float = 60.0
    edl_radius: int = 2
    edl_floor: float = 0.03
    lambert: float = 0.4
    smooth_px: float = 2.0
    smooth_per_splat: float = 0.7
    focus_dim: float = 0.75
    focus_reach: float = 1.6
    held_rim: int = 2

    def __post_init__(self) -> None:
        if min(self.edl_strength, self.edl_floor, self.lambert, self.smooth_px) < 0 or self.edl_radius < 1:
            raise ValueError("edl_strength, edl_floor, lambert and smooth_px must be >= 0 and edl_radius >= 1")
        if not 0 < self.focus_dim <= 1 or self.focus_reach <= 0 or self.held_rim < 0 or self.lambert > 1:
            raise ValueError("0 < focus_dim <= 1, focus_reach > 0, held_rim >= 0 and lambert <= 1 are required")


def eye_dome(depth: NDArray[np.float32], strength: float, radius: int, floor: float) -> NDArray[np.float32]:
    """Brightness factor (H, W) in (0, 1]: darker where a pixel lies behind its neighbours.

    Steps below ``floor`` (in log depth) are ignored: adjacent splats of one surface differ
    by a few millimetres, which would otherwise print the splat pattern.
    """
    H, W = depth.shape
    r = radius
    hit = np.isfinite(depth)
    far = np.float32(1e3)  # empty pixels: farther than anything, so they darken nothing
    logz = np.full((H + 2 * r, W + 2 * r), far, np.float32)
    logz[r:-r, r:-r][hit] = np.log(depth[hit])
    centre = logz[r:-r, r:-r]
    resp = np.zeros((H, W), np.float32)
    for dr, dc in ((2 * r, r), (0, r), (r, 2 * r), (r, 0), (2 * r, 2 * r), (0, 0)):
        step = centre - logz[dr : dr + H, dc : dc + W] - np.float32(floor)
        resp += np.where(hit & (step > 0), step, np.float32(0))
    return np.exp(np.float32(-strength / 6.0) * resp)


def _pixel_rays(camera: Camera, H: int, W: int) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    u = ((np.arange(W) + 0.5 - camera.K[0, 2]) / camera.K[0, 0]).astype(np.float32)
    v = ((np.arange(H) + 0.5 - camera.K[1, 2]) / camera.K[1, 1]).astype(np.float32)
    return u[None, :], v[:, None]


def lambert(depth: NDArray[np.float32], camera: Camera, weight: float, smooth_px: float) -> NDArray[np.float32]:
    """Brightness factor (H, W): ``1 - weight + weight * max(n . l, 0)``, light from above and the camera.

    The normal of a depth map ``z(u, v)`` (pinhole, focal lengths ``fx, fy``, ray
    ``(x, y, 1)``) is ``(-fx z_u, -fy z_v, fx x z_u + fy y z_v + z)``; the depth is first
    smoothed (normalised convolution, so empty pixels do not pull surfaces toward zero).
    """
    H, W = depth.shape
    hit = np.isfinite(depth)
    z = np.where(hit, depth, np.float32(0)).astype(np.float32)
    wgt = gaussian_filter(hit.astype(np.float32), smooth_px)
    zs = np.where(wgt > 1e-3, gaussian_filter(z, smooth_px) / np.maximum(wgt, np.float32(1e-3)), np.float32(0))
    zu = np.zeros_like(zs)
    zv = np.zeros_like(zs)
    zu[:, 1:-1] = 0.5 * (zs[:, 2:] - zs[:, :-2])
    zv[1:-1] = 0.5 * (zs[2:] - zs[:-2])
    fx, fy = np.float32(camera.K[0, 0]), np.float32(camera.K[1, 1])
    x, y = _pixel_rays(camera, H, W)
    nx, ny = -fx * zu, -fy * zv
    nz = fx * x * zu + fy * y * zv + zs
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    R = camera.T_base_cam[:3, :3]
    toward_cam = -R[:, 2] * [1.0, 1.0, 0.0]
    light = np.array([0.0, 0.0, 1.0]) + 0.5 * toward_cam / max(np.linalg.norm(toward_cam), 1e-9)
    lx, ly, lz = ((light / np.linalg.norm(light)) @ R).astype(np.float32)  # base -> camera frame
    # the normal faces the camera (-z side); depth edges (a jump over one pixel) are left flat
    lit = -(nx * lx + ny * ly + nz * lz) / np.maximum(norm, np.float32(1e-12))
    known = hit & (norm > 0) & (np.abs(zu) < 0.01) & (np.abs(zv) < 0.01)
    return np.where(known, np.float32(1 - weight) + np.float32(weight) * np.clip(lit, 0, 1), np.float32(1))


def focus(
    depth: NDArray[np.float32], camera: Camera, center: NDArray[np.float64], reach: float, dim: float
) -> NDArray[np.float32]:
    """Brightness factor (H, W): 1 within ``reach`` of ``center``, falling to ``dim`` at twice that."""
    H, W = depth.shape
    x, y = _pixel_rays(camera, H, W)
    c = camera.to_camera(np.asarray(center, np.float64)).astype(np.float32)
    z = np.where(np.isfinite(depth), depth, np.float32(0))
    d = np.sqrt((z * x - c[0]) ** 2 + (z * y - c[1]) ** 2 + (z - c[2]) ** 2)
    t = np.clip((d - np.float32(reach)) / np.float32(reach), 0, 1)
    return np.float32(1) - np.float32(1 - dim) * t


def shade_panel(
    rgb: NDArray[np.uint8],
    depth: NDArray[np.float32],
    label: NDArray[np.int8] | None,
    camera: Camera,
    config: ShadingConfig,
    region_center: NDArray[np.float64] | None = None,
    region_radius: float = 0.0,
    splat_px: float = 0.0,
) -> NDArray[np.uint8]:
    """The panel image with the passes of the module docstring applied (background untouched).

    ``splat_px`` is the panel's typical splat edge (px): normals are smoothed over a few of them.
    """
    f = np.ones(depth.shape, np.float32)
    if config.edl_strength > 0:
        f *= eye_dome(depth, config.edl_strength, config.edl_radius, config.edl_floor)
    if config.lambert > 0 and config.smooth_px > 0:
        f *= lambert(depth, camera, config.lambert, max(config.smooth_px, config.smooth_per_splat * splat_px))
    if region_center is not None and region_radius > 0 and config.focus_dim < 1:
        f *= focus(depth, camera, region_center, config.focus_reach * region_radius, config.focus_dim)
    out = rgb.astype(np.float32) * f[..., None]
    if label is not None and config.held_rim > 0:
        held = label == int(PointLabel.HELD)
        if held.any():
            rim = held & ~binary_erosion(held, iterations=config.held_rim, border_value=0)
            out[rim] = HELD_COLOR
    return np.clip(out, 0, 255).astype(np.uint8)
