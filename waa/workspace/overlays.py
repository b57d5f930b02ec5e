"""Marks drawn on a panel: the TCP marker, point anchors, region outlines, drag arrows.

Marks are given in 3-D (base frame) and projected through each panel's camera, so
the same reference appears consistently in every view.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from PIL import ImageDraw
from scipy.spatial import ConvexHull, QhullError

from waa.world.camera import Camera

TCP_COLOR = (255, 220, 40)
ANCHOR_COLOR = (255, 80, 80)
REGION_COLOR = (60, 220, 255)
ARROW_COLOR = (80, 255, 120)


@dataclass(frozen=True)
class Anchor:
    """A point reference (``locate_point``) shown as a dot with its id."""

    id: str
    position: tuple[float, float, float]


@dataclass
class RegionMark:
    """A region reference (``detect_region``) shown as its outline with its id."""

    id: str
    points: NDArray[np.float64]


@dataclass(frozen=True)
class DragArrow:
    """A drag (requested or executed) from ``start`` to ``end`` (base frame)."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    label: str = ""


def _visible(camera: Camera, p: NDArray[np.float64]) -> tuple[NDArray, NDArray[np.bool_]]:
    uv, z = camera.project(np.atleast_2d(p))
    return uv, z > 1e-3


def draw_tcp_marker(draw: ImageDraw.ImageDraw, camera: Camera, tcp: NDArray[np.float64], r: int = 5) -> None:
    """A ring with a cross at the finger-pad midpoint."""
    uv, ok = _visible(camera, tcp)
    if not ok[0]:
        return
    u, v = uv[0]
    draw.ellipse([u - r, v - r, u + r, v + r], outline=TCP_COLOR, width=2)
    draw.line([u - r - 3, v, u + r + 3, v], fill=TCP_COLOR, width=1)
    draw.line([u, v - r - 3, u, v + r + 3], fill=TCP_COLOR, width=1)


def draw_anchor(draw: ImageDraw.ImageDraw, camera: Camera, anchor: Anchor) -> None:
    uv, ok = _visible(camera, np.asarray(anchor.position))
    if not ok[0]:
        return
    u, v = uv[0]
    draw.ellipse([u - 4, v - 4, u + 4, v + 4], fill=ANCHOR_COLOR, outline=(0, 0, 0))
    draw.text((u + 6, v - 12), anchor.id, fill=ANCHOR_COLOR, stroke_width=1, stroke_fill=(0, 0, 0))


def draw_region(draw: ImageDraw.ImageDraw, camera: Camera, region: RegionMark) -> None:
    """Convex outline of the region's projected points, labelled at its top."""
    uv, ok = _visible(camera, np.asarray(region.points))
    uv = uv[ok]
    if len(uv) < 3:
        return
    try:
        hull = uv[ConvexHull(uv).vertices]
    except QhullError:  # collinear projection
        return
    draw.polygon([tuple(p) for p in hull], outline=REGION_COLOR, width=2)
    top = hull[np.argmin(hull[:, 1])]
    draw.text((top[0] + 3, top[1] - 14), region.id, fill=REGION_COLOR, stroke_width=1, stroke_fill=(0, 0, 0))


def draw_arrow(draw: ImageDraw.ImageDraw, camera: Camera, arrow: DragArrow) -> None:
    uv, ok = _visible(camera, np.array([arrow.start, arrow.end]))
    if not ok.all():
        return
    (u0, v0), (u1, v1) = uv
    draw.line([u0, v0, u1, v1], fill=ARROW_COLOR, width=3)
    d = np.array([u1 - u0, v1 - v0])
    n = np.linalg.norm(d)
    if n > 1e-6:
        d /= n
        side = np.array([-d[1], d[0]])
        tip = np.array([u1, v1])
        head = [tuple(tip), tuple(tip - 9 * d + 5 * side), tuple(tip - 9 * d - 5 * side)]
        draw.polygon(head, fill=ARROW_COLOR)
    if arrow.label:
        draw.text((u1 + 5, v1 + 3), arrow.label, fill=ARROW_COLOR, stroke_width=1, stroke_fill=(0, 0, 0))
