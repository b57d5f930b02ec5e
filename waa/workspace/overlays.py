"""Marks drawn on a panel: the TCP marker, point anchors, region outlines, drag arrows.

Marks are given in 3-D (base frame) and projected through each panel's camera, so
the same reference appears consistently in every view. ``scale`` draws them for a panel that many
times wider than the reference one (line widths, radii and text grow with it), so they read the same.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from PIL import ImageDraw
from scipy.spatial import ConvexHull, QhullError

from waa.workspace.canvas import label_font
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


def _label(draw: ImageDraw.ImageDraw, xy: tuple[float, float], text: str, color, scale: float) -> None:
    draw.text(xy, text, fill=color, stroke_width=max(1, round(scale)), stroke_fill=(0, 0, 0), font=label_font(scale))


def draw_tcp_marker(
    draw: ImageDraw.ImageDraw, camera: Camera, tcp: NDArray[np.float64], r: int = 5, scale: float = 1.0
) -> None:
    """A ring with a cross at the finger-pad midpoint (``scale``: sizes for a panel that many times wider)."""
    uv, ok = _visible(camera, tcp)
    if not ok[0]:
        return
    u, v = uv[0]
    r, arm, thin = r * scale, 3 * scale, max(1, round(scale))
    draw.ellipse([u - r, v - r, u + r, v + r], outline=TCP_COLOR, width=round(2 * scale))
    draw.line([u - r - arm, v, u + r + arm, v], fill=TCP_COLOR, width=thin)
    draw.line([u, v - r - arm, u, v + r + arm], fill=TCP_COLOR, width=thin)


def draw_anchor(draw: ImageDraw.ImageDraw, camera: Camera, anchor: Anchor, scale: float = 1.0) -> None:
    uv, ok = _visible(camera, np.asarray(anchor.position))
    if not ok[0]:
        return
    u, v = uv[0]
    r = 4 * scale
    draw.ellipse([u - r, v - r, u + r, v + r], fill=ANCHOR_COLOR, outline=(0, 0, 0), width=max(1, round(scale)))
    _label(draw, (u + 6 * scale, v - 12 * scale), anchor.id, ANCHOR_COLOR, scale)


def draw_region(draw: ImageDraw.ImageDraw, camera: Camera, region: RegionMark, scale: float = 1.0) -> None:
    """Convex outline of the region's projected points, labelled at its top."""
    uv, ok = _visible(camera, np.asarray(region.points))
    uv = uv[ok]
    if len(uv) < 3:
        return
    try:
        hull = uv[ConvexHull(uv).vertices]
    except QhullError:  # collinear projection
        return
    draw.polygon([tuple(p) for p in hull], outline=REGION_COLOR, width=round(2 * scale))
    top = hull[np.argmin(hull[:, 1])]
    _label(draw, (top[0] + 3 * scale, top[1] - 14 * scale), region.id, REGION_COLOR, scale)


def draw_arrow(draw: ImageDraw.ImageDraw, camera: Camera, arrow: DragArrow, scale: float = 1.0) -> None:
    uv, ok = _visible(camera, np.array([arrow.start, arrow.end]))
    if not ok.all():
        return
    (u0, v0), (u1, v1) = uv
    draw.line([u0, v0, u1, v1], fill=ARROW_COLOR, width=round(3 * scale))
    d = np.array([u1 - u0, v1 - v0])
    n = np.linalg.norm(d)
    if n > 1e-6:
        d /= n
        side = np.array([-d[1], d[0]])
        tip = np.array([u1, v1])
        back, wing = 9 * scale * d, 5 * scale * side
        head = [tuple(tip), tuple(tip - back + wing), tuple(tip - back - wing)]
        draw.polygon(head, fill=ARROW_COLOR)
    if arrow.label:
        _label(draw, (u1 + 5 * scale, v1 + 3 * scale), arrow.label, ARROW_COLOR, scale)
