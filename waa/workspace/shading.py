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

from dataclasses import dataclass, replace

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
        coarse: The Lambert term runs on a grid this many times coarser and is interpolated
            back (1 = at full resolution; see :func:`lambert`).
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
    coarse: int = 1

    def __post_init__(self) -> None:
        if min(self.edl_strength, self.edl_floor, self.lambert, self.smooth_px) < 0 or self.edl_radius < 1:
            raise ValueError("edl_strength, edl_floor, lambert and smooth_px must be >= 0 and edl_radius >= 1")
        if not 0 < self.focus_dim <= 1 or self.focus_reach <= 0 or self.held_rim < 0 or self.lambert > 1:
            raise ValueError("0 < focus_dim <= 1, focus_reach > 0, held_rim >= 0 and lambert <= 1 are required")
        if self.coarse < 1:
            raise ValueError(f"coarse must be >= 1 (1: smoothing at full resolution), got {self.coarse}")

    def scaled(self, factor: float) -> ShadingConfig:
        """These settings for images ``factor`` times wider than the ones they are tuned for: outlines,
        rims and smoothing as wide in the picture (so in pixels ``factor`` times wider), the Lambert
        term on a grid ``floor(factor)`` times coarser. ``factor <= 1``: unchanged."""
        if factor <= 1:
            return self
        return replace(
            self,
            edl_radius=round(self.edl_radius * factor),
            smooth_px=self.smooth_px * factor,
            held_rim=round(self.held_rim * factor),
            coarse=max(self.coarse, int(factor)),
        )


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
    centre = logz[r:-r, r:-r]
    np.log(depth, out=centre, where=hit)  # masks as irregular as a splat image are slow to index with
    resp = np.zeros((H, W), np.float32)
    step = np.empty((H, W), np.float32)
    for dr, dc in ((2 * r, r), (0, r), (r, 2 * r), (r, 0), (2 * r, 2 * r), (0, 0)):
        np.subtract(centre, logz[dr : dr + H, dc : dc + W], out=step)
        step -= np.float32(floor)
        resp += np.maximum(step, np.float32(0), out=step)
    resp *= np.float32(-strength / 6.0)
    np.copyto(resp, np.float32(0), where=~hit)
    return np.exp(resp, out=resp)


def _pixel_rays(camera: Camera, H: int, W: int) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    u = ((np.arange(W) + 0.5 - camera.K[0, 2]) / camera.K[0, 0]).astype(np.float32)
    v = ((np.arange(H) + 0.5 - camera.K[1, 2]) / camera.K[1, 1]).astype(np.float32)
    return u[None, :], v[:, None]


def _block_mean(a: NDArray[np.float32], k: int) -> NDArray[np.float32]:
    """Means over ``k x k`` blocks (the image zero-padded to whole blocks)."""
    H, W = a.shape
    Hc, Wc = -(-H // k), -(-W // k)
    padded = np.zeros((Hc * k, Wc * k), np.float32)
    padded[:H, :W] = a
    # sums of strided slices: several times faster than a mean over a reshaped view's inner axes
    rows = padded[0::k].copy()
    for i in range(1, k):
        rows += padded[i::k]
    out = rows[:, 0::k].copy()
    for j in range(1, k):
        out += rows[:, j::k]
    out *= np.float32(1 / (k * k))
    return out


def _upsample(c: NDArray[np.float32], k: int, H: int, W: int) -> NDArray[np.float32]:
    """Bilinear interpolation of a grid ``k`` times coarser (:func:`_block_mean`'s blocks) at every
    pixel centre of an (H, W) image; clamped at the borders."""

    def taps(n: int, n_coarse: int) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float32]]:
        x = (np.arange(n) + 0.5) / k - 0.5  # pixel centre in coarse pixel units
        i0 = np.clip(np.floor(x).astype(np.intp), 0, n_coarse - 1)
        w = np.clip(x - i0, 0.0, 1.0).astype(np.float32)
        return i0, np.minimum(i0 + 1, n_coarse - 1), w

    r0, r1, wr = taps(H, c.shape[0])
    rows = np.take(c, r0, axis=0) * (1 - wr)[:, None] + np.take(c, r1, axis=0) * wr[:, None]
    c0, c1, wc = taps(W, c.shape[1])
    return np.take(rows, c0, axis=1) * (1 - wc) + np.take(rows, c1, axis=1) * wc


def _normalised_gaussian(z: NDArray[np.float32], w: NDArray[np.float32], sigma: float) -> NDArray[np.float32]:
    """Gaussian smoothing of ``z`` weighted by ``w`` (normalised convolution; 0 far from any weight)."""
    wgt = gaussian_filter(w, sigma)
    return np.where(wgt > 1e-3, gaussian_filter(z, sigma) / np.maximum(wgt, np.float32(1e-3)), np.float32(0))


def smooth_depth(depth: NDArray[np.float32], sigma: float) -> NDArray[np.float32]:
    """Gaussian-smoothed depth by normalised convolution: empty pixels neither count nor pull surfaces
    toward zero (0 far from any surface)."""
    hit = np.isfinite(depth)
    return _normalised_gaussian(np.where(hit, depth, np.float32(0)).astype(np.float32), hit.astype(np.float32), sigma)


def _lit(
    zs: NDArray[np.float32], hit: NDArray[np.bool_], K: NDArray[np.float64], camera: Camera, weight: float, edge: float
) -> NDArray[np.float32]:
    """Lambert factor of a smoothed depth ``zs`` on a grid of intrinsics ``K`` (a jump of ``edge`` m between
    neighbours is a depth edge, left flat); see :func:`lambert`."""
    H, W = zs.shape
    zu = np.zeros_like(zs)
    zv = np.zeros_like(zs)
    zu[:, 1:-1] = 0.5 * (zs[:, 2:] - zs[:, :-2])
    zv[1:-1] = 0.5 * (zs[2:] - zs[:-2])
    fx, fy = np.float32(K[0, 0]), np.float32(K[1, 1])
    x = ((np.arange(W) + 0.5 - K[0, 2]) / K[0, 0]).astype(np.float32)[None, :]
    y = ((np.arange(H) + 0.5 - K[1, 2]) / K[1, 1]).astype(np.float32)[:, None]
    nx, ny = -fx * zu, -fy * zv
    nz = fx * x * zu + fy * y * zv + zs
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    R = camera.T_base_cam[:3, :3]
    toward_cam = -R[:, 2] * [1.0, 1.0, 0.0]
    light = np.array([0.0, 0.0, 1.0]) + 0.5 * toward_cam / max(np.linalg.norm(toward_cam), 1e-9)
    lx, ly, lz = ((light / np.linalg.norm(light)) @ R).astype(np.float32)  # base -> camera frame
    # the normal faces the camera (-z side); depth edges (a jump over one pixel) are left flat
    lit = -(nx * lx + ny * ly + nz * lz) / np.maximum(norm, np.float32(1e-12))
    known = hit & (norm > 0) & (np.abs(zu) < edge) & (np.abs(zv) < edge)
    return np.where(known, np.float32(1 - weight) + np.float32(weight) * np.clip(lit, 0, 1), np.float32(1))


def lambert(
    depth: NDArray[np.float32], camera: Camera, weight: float, smooth_px: float, coarse: int = 1
) -> NDArray[np.float32]:
    """Brightness factor (H, W): ``1 - weight + weight * max(n . l, 0)``, light from above and the camera.

    The normal of a depth map ``z(u, v)`` (pinhole, focal lengths ``fx, fy``, ray
    ``(x, y, 1)``) is ``(-fx z_u, -fy z_v, fx x z_u + fy y z_v + z)``; the depth is first
    smoothed (:func:`smooth_depth`). With ``coarse = k > 1`` all of it runs on ``k x k`` block
    means of the depth (focal lengths ``f / k``, smoothing ``smooth_px / k``), and the factor is
    interpolated back: the light varies smoothly, so the picture is the same for a fraction of the work.
    """
    hit = np.isfinite(depth)
    if coarse <= 1:
        return _lit(smooth_depth(depth, smooth_px), hit, camera.K, camera, weight, 0.01)
    k = coarse
    H, W = depth.shape
    z = _block_mean(np.where(hit, depth, np.float32(0)).astype(np.float32), k)
    w = _block_mean(hit.astype(np.float32), k)
    zs = _normalised_gaussian(z, w, smooth_px / k)
    K = camera.K.copy()
    K[:2] /= k  # coarse pixel j covers full pixels [k j, k j + k): its centre is k (j + 1/2)
    f = _lit(zs, w > 0.5, K, camera, weight, 0.01 * k)
    return np.where(hit, _upsample(f, k, H, W), np.float32(1))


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
        sigma = max(config.smooth_px, config.smooth_per_splat * splat_px)
        f *= lambert(depth, camera, config.lambert, sigma, config.coarse)
    if region_center is not None and region_radius > 0 and config.focus_dim < 1:
        f *= focus(depth, camera, region_center, config.focus_reach * region_radius, config.focus_dim)
    out = rgb.astype(np.float32)
    out *= f[..., None]
    if label is not None and config.held_rim > 0:
        held = label == int(PointLabel.HELD)
        if held.any():
            rim = held & ~binary_erosion(held, iterations=config.held_rim, border_value=0)
            out[rim] = HELD_COLOR
    return np.clip(out, 0, 255, out=out).astype(np.uint8)
