"""The terms of the Contact-view objective (paper eq. 2), each on its own.

``score = S_vis + l1 S_frame - l2 E_red - l3 E_stab``; see
:mod:`waa.workspace.contact_views` for how they combine over view pairs. Each term
has a batched form over a :class:`CameraBatch` (what the selection uses) and a
one-camera form.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from waa.workspace.camera_batch import CameraBatch
from waa.world.camera import Camera

Cameras = CameraBatch | Sequence[Camera]


def _batch(cams: Cameras) -> CameraBatch:
    return cams if isinstance(cams, CameraBatch) else CameraBatch.from_cameras(list(cams))


def occluder_depth_buffers(
    cams: Cameras, occluders: NDArray[np.float64], resolution: int = 64, dilate: int = 3
) -> tuple[CameraBatch, NDArray[np.float64]]:
    """Coarse z-buffers (C, h, w) of the occluders, one per camera at ``resolution`` px
    wide, each point dilated to ``dilate`` px so thinned surfaces stay closed."""
    b = _batch(cams)
    small = b.resized(resolution, int(round(resolution * b.height / b.width)))
    W, H, C = small.width, small.height, len(small)
    zbuf = np.full(C * H * W, np.inf)
    if len(occluders):
        col, row, z = small.pixels(np.asarray(occluders, dtype=np.float64))
        ok = col >= 0
        cam_idx = np.broadcast_to(np.arange(C)[:, None], col.shape)
        np.minimum.at(zbuf, ((cam_idx * H + row) * W + col)[ok], z[ok])
    return small, _square_min(zbuf.reshape(C, H, W), dilate)


def _square_min(img: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """Per image of a stack (C, H, W), the minimum over a ``size`` x ``size`` square, edges
    repeated: ``scipy.ndimage.minimum_filter(img, (1, size, size), mode="nearest")`` as
    shifted minimums (several times cheaper on small images)."""
    if size <= 1:
        return img.copy()
    before, after = size // 2, (size - 1) // 2
    _, H, W = img.shape
    rows = np.pad(img, ((0, 0), (before, after), (0, 0)), mode="edge")
    out = rows[:, :H].copy()
    for k in range(1, size):
        np.minimum(out, rows[:, k : k + H], out=out)
    cols = np.pad(out, ((0, 0), (0, 0), (before, after)), mode="edge")
    out = cols[:, :, :W].copy()
    for k in range(1, size):
        np.minimum(out, cols[:, :, k : k + W], out=out)
    return out


def fractions_seen(
    small: CameraBatch, zimg: NDArray[np.float64], targets: NDArray[np.float64], tolerance: float = 0.015
) -> NDArray[np.float64]:
    """Per camera, the fraction of ``targets`` in the image, in front of the camera and
    not behind an occluder by more than ``tolerance`` metres (``small, zimg`` from
    :func:`occluder_depth_buffers`)."""
    if len(targets) == 0:
        return np.zeros(len(small))
    col, row, z = small.pixels(np.asarray(targets, dtype=np.float64))
    ok = col >= 0
    cam_idx = np.broadcast_to(np.arange(len(small))[:, None], col.shape)
    seen = np.zeros(col.shape, bool)
    seen[ok] = z[ok] <= zimg[cam_idx[ok], row[ok], col[ok]] + tolerance
    return seen.mean(axis=1)


def visible_fractions(
    cams: Cameras,
    targets: NDArray[np.float64],
    occluders: NDArray[np.float64],
    resolution: int = 64,
    tolerance: float = 0.01,
    dilate: int = 3,
) -> NDArray[np.float64]:
    """Fraction of ``targets`` each camera sees past the ``occluders``: a target is
    visible when it projects into the image and no occluder is more than ``tolerance``
    nearer on its pixel of a coarse ``resolution``-px depth buffer."""
    small, zimg = occluder_depth_buffers(cams, occluders, resolution, dilate)
    return fractions_seen(small, zimg, targets, tolerance)


def visible_fraction(
    camera: Camera,
    targets: NDArray[np.float64],
    occluders: NDArray[np.float64],
    resolution: int = 64,
    tolerance: float = 0.01,
    dilate: int = 3,
) -> float:
    """:func:`visible_fractions` of one camera."""
    return float(visible_fractions([camera], targets, occluders, resolution, tolerance, dilate)[0])


def visibility_scores(
    cams: Cameras,
    region: NDArray[np.float64],
    gripper: NDArray[np.float64],
    occluders: NDArray[np.float64],
    resolution: int = 64,
) -> NDArray[np.float64]:
    """``S_vis`` per camera: mean visible fraction of the region and of the gripper
    (each counts half; a missing part leaves its share to the other)."""
    small, zimg = occluder_depth_buffers(cams, occluders, resolution)
    parts = [fractions_seen(small, zimg, p) for p in (region, gripper) if len(p)]
    return np.mean(parts, axis=0) if parts else np.zeros(len(small))


def visibility_score(
    camera: Camera,
    region: NDArray[np.float64],
    gripper: NDArray[np.float64],
    occluders: NDArray[np.float64],
    resolution: int = 64,
) -> float:
    """``S_vis`` of one camera (see :func:`visibility_scores`)."""
    return float(visibility_scores([camera], region, gripper, occluders, resolution)[0])


def framing_scores(cams: Cameras, points: NDArray[np.float64], target_fill: float = 0.3) -> NDArray[np.float64]:
    """``S_frame`` per camera: the region fills about ``target_fill`` of the image, all inside.

    ``S = inside * max(0, 1 - |fill - target_fill| / target_fill)`` with ``fill`` the
    area of the projected bounding box (clipped to the image) over the image area
    and ``inside`` the fraction of points that project into the image.
    """
    b = _batch(cams)
    if len(points) == 0:
        return np.zeros(len(b))
    uv, z = b.project(np.asarray(points, dtype=np.float64))
    front = z > 1e-3
    u, v = uv[..., 0], uv[..., 1]
    inside = (front & (u >= 0) & (u < b.width) & (v >= 0) & (v < b.height)).mean(axis=1)
    uc = np.where(front, np.clip(u, 0, b.width), np.nan)
    vc = np.where(front, np.clip(v, 0, b.height), np.nan)
    with np.errstate(all="ignore"):
        fill = (np.nanmax(uc, 1) - np.nanmin(uc, 1)) * (np.nanmax(vc, 1) - np.nanmin(vc, 1)) / (b.width * b.height)
    score = inside * np.maximum(0.0, 1.0 - np.abs(fill - target_fill) / target_fill)
    return np.where(front.any(axis=1), np.nan_to_num(score), 0.0)


def framing_score(camera: Camera, points: NDArray[np.float64], target_fill: float = 0.3) -> float:
    """``S_frame`` of one camera (see :func:`framing_scores`)."""
    return float(framing_scores([camera], points, target_fill)[0])


def redundancy_penalty(
    fa: NDArray[np.float64], fb: NDArray[np.float64], fg: NDArray[np.float64] | None = None
) -> NDArray[np.float64] | float:
    """``E_red``: how much two views (and each with the global view) look the same way.

    ``max(0, f_a . f_b) + 0.5 (max(0, f_a . f_g) + max(0, f_b . f_g))`` for unit optical
    axes ``f`` (arrays (..., 3) broadcast; pass ``camera.forward``). With horizontally
    orthogonal views the first term is their shared downward part ``sin(e_a) sin(e_b)``.
    """
    fa, fb = np.asarray(fa, dtype=np.float64), np.asarray(fb, dtype=np.float64)
    e = np.maximum(0.0, np.sum(fa * fb, axis=-1))
    if fg is not None:
        fg = np.asarray(fg, dtype=np.float64)
        e = e + 0.5 * (np.maximum(0.0, fa @ fg) + np.maximum(0.0, fb @ fg))
    return float(e) if np.ndim(e) == 0 else e


def stability_penalties(cams: Cameras, previous: Camera | None, position_scale: float = 0.3) -> NDArray[np.float64]:
    """``E_stab`` per camera: angle to the previous optical axis (in units of 90 deg)
    plus the camera's displacement in units of ``position_scale`` metres; 0 without a
    previous view."""
    b = _batch(cams)
    if previous is None:
        return np.zeros(len(b))
    cos = np.clip(b.forwards @ previous.forward, -1.0, 1.0)
    return np.arccos(cos) / (np.pi / 2) + np.linalg.norm(b.t - previous.position, axis=1) / position_scale


def stability_penalty(camera: Camera, previous: Camera | None, position_scale: float = 0.3) -> float:
    """``E_stab`` of one camera (see :func:`stability_penalties`)."""
    return float(stability_penalties([camera], previous, position_scale)[0])


def horizontal_angles_deg(forwards: NDArray[np.float64], reference: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles (0-180 deg) between the xy projections of ``forwards`` (N, 3) and ``reference``."""
    h = np.asarray(forwards, dtype=np.float64)[..., :2]
    r = np.asarray(reference, dtype=np.float64)[:2]
    n = np.linalg.norm(h, axis=-1) * np.linalg.norm(r)
    with np.errstate(all="ignore"):
        cos = np.clip((h @ r) / n, -1.0, 1.0)
    return np.where(n > 1e-9, np.rad2deg(np.arccos(cos)), np.nan)  # straight down: no direction


def horizontal_angle_deg(a: Camera, b: Camera) -> float:
    """Angle (0-180 deg) between the horizontal (xy) projections of two optical axes."""
    return float(horizontal_angles_deg(a.forward[None], b.forward)[0])
