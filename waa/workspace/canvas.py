"""The Canvas: labelled panels composed into one image, each keeping its calibration.

Panel pixel ``(u, v)`` (continuous, origin at the panel image's top-left corner) sits
at canvas pixel ``(x0 + u, y0 + v)``: a panel's image is stored at exactly its camera's
resolution, so the mapping is a pure offset and a canvas pixel maps to a ray exactly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from waa.workspace.errors import CoordinateError
from waa.world.camera import Camera

TITLE_HEIGHT = 20
GAP = 4
CANVAS_BACKGROUND = (16, 16, 20)


@dataclass
class Panel:
    """One view on the Canvas.

    Attributes:
        name: Stable key (``now``, ``contact_front``, ``contact_side``, ``wrist``).
        title: Caption drawn above the image (``NOW``, ``Contact Front`` ...).
        camera: Calibration of the panel image (its resolution is the image's).
        rgb: Panel image (H, W, 3) with overlays.
        depth: Metric z-depth per pixel (``inf`` where empty).
        label: :class:`~waa.perception.sources.labels.PointLabel` per pixel, or ``None`` for
            panels taken from a camera image rather than the point cloud.
        contact: Whether drags may be drawn in it.
        rect: ``(x0, y0, width, height)`` of the image inside the Canvas.
    """

    name: str
    title: str
    camera: Camera
    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    label: NDArray[np.int8] | None
    contact: bool = False
    rect: tuple[int, int, int, int] = (0, 0, 0, 0)

    def contains(self, x: float, y: float) -> bool:
        x0, y0, w, h = self.rect
        return x0 <= x < x0 + w and y0 <= y < y0 + h


@dataclass
class Canvas:
    """The composed image and its panels (see the module docstring)."""

    image: NDArray[np.uint8]
    panels: list[Panel]
    tcp: NDArray[np.float64] | None = None
    meta: dict = field(default_factory=dict)

    @property
    def width(self) -> int:
        return int(self.image.shape[1])

    @property
    def height(self) -> int:
        return int(self.image.shape[0])

    def panel(self, name: str) -> Panel:
        for p in self.panels:
            if p.name == name:
                return p
        raise CoordinateError(f"no panel {name!r}; panels are: {', '.join(p.name for p in self.panels)}")

    def locate(self, x: float, y: float) -> tuple[Panel, NDArray[np.float64]]:
        """Canvas pixel -> (panel, panel pixel ``[u, v]``)."""
        for p in self.panels:
            if p.contains(x, y):
                return p, np.array([x - p.rect[0], y - p.rect[1]], dtype=np.float64)
        raise CoordinateError(
            f"canvas pixel ({x:.1f}, {y:.1f}) is in no panel (canvas is {self.width}x{self.height}; "
            f"panels: {', '.join(f'{p.title} at {p.rect}' for p in self.panels)})"
        )

    def to_canvas(self, panel: str, uv: NDArray[np.float64]) -> NDArray[np.float64]:
        """Panel pixel ``[u, v]`` -> canvas pixel ``[x, y]``."""
        p = self.panel(panel)
        return np.asarray(uv, dtype=np.float64) + [p.rect[0], p.rect[1]]

    def ray(self, x: float, y: float) -> tuple[str, NDArray[np.float64], NDArray[np.float64]]:
        """Canvas pixel -> (panel name, ray origin, unit direction) in the base frame."""
        p, uv = self.locate(x, y)
        o, d = p.camera.rays(uv)
        return p.name, o, d

    def calibration(self) -> dict:
        """JSON-ready description of every panel (calibration and rectangle)."""
        return {
            "width": self.width,
            "height": self.height,
            "panels": [
                {
                    "name": p.name,
                    "title": p.title,
                    "contact": p.contact,
                    "rect": list(p.rect),
                    "camera": p.camera.to_dict(),
                }
                for p in self.panels
            ],
            **self.meta,
        }

    def save(self, path: str | Path, with_calibration: bool = True) -> Path:
        """Write the PNG (and ``<stem>.json`` with the calibration beside it)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(self.image).save(path)
        if with_calibration:
            path.with_suffix(".json").write_text(json.dumps(self.calibration(), indent=1))
        return path


def label_font(scale: float) -> ImageFont.FreeTypeFont | None:
    """PIL's default font (10 px) grown by ``scale``; ``None`` (the default itself) up to 1."""
    return None if scale <= 1 else ImageFont.load_default(size=round(10 * scale))


def compose_canvas(panels: list[Panel], columns: int = 2, meta: dict | None = None, scale: float = 1.0) -> Canvas:
    """Lay panels out in a grid (row-major), each under a caption bar, and draw them; ``scale`` > 1 grows
    the caption bars, their text and the gaps for panels that many times wider than the reference ones."""
    if not panels:
        raise CoordinateError("a Canvas needs at least one panel")
    k = max(scale, 1.0)
    title_h, gap = round(TITLE_HEIGHT * k), round(GAP * k)
    cell_w = max(p.camera.width for p in panels)
    cell_h = max(p.camera.height for p in panels) + title_h
    rows = (len(panels) + columns - 1) // columns
    W = columns * cell_w + (columns + 1) * gap
    H = rows * cell_h + (rows + 1) * gap
    img = Image.new("RGB", (W, H), CANVAS_BACKGROUND)
    draw = ImageDraw.Draw(img)
    font = label_font(k)
    for n, p in enumerate(panels):
        r, c = divmod(n, columns)
        x0 = gap + c * (cell_w + gap)
        y0 = gap + r * (cell_h + gap)
        p.rect = (x0, y0 + title_h, p.camera.width, p.camera.height)
        draw.rectangle([x0, y0, x0 + p.camera.width - 1, y0 + title_h - 1], fill=(44, 44, 56))
        draw.text((x0 + round(6 * k), y0 + round(4 * k)), p.title, fill=(235, 235, 235), font=font)
        img.paste(Image.fromarray(p.rgb), (x0, y0 + title_h))
    return Canvas(np.asarray(img), panels, meta=dict(meta or {}))
