"""Coordinate profiles: how a model writes a point on the full Canvas.

``pixel_xy``: ``[x, y]`` in canvas pixels; ``norm_xy_1000``: ``[x, y]`` scaled to 0-1000
over the canvas width and height; ``norm_yx_1000``: ``[y, x]`` scaled to 0-1000
(Gemini's convention). Each profile converts to and from canvas pixels and knows the
sentence that explains it to the model.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from waa.models.errors import CoordinateError


class Frame(Protocol):
    """What a profile needs of an image: its size (a Canvas, or one camera view)."""

    width: int
    height: int


class PanelFrame(Frame, Protocol):
    """A composed image of panels (the Canvas): pixel <-> (panel, panel pixel)."""

    def locate(self, x: float, y: float) -> tuple[Any, NDArray[np.float64]]: ...

    def to_canvas(self, panel: str, uv: NDArray[np.float64]) -> NDArray[np.float64]: ...


@dataclass(frozen=True)
class ImageSize:
    """A bare image size, e.g. one camera view a grounding model answers on."""

    width: int
    height: int


def _pair(coords: Sequence[float]) -> NDArray[np.float64]:
    try:
        c = np.asarray(coords, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise CoordinateError(f"coordinates must be two numbers, got {coords!r}") from exc
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise CoordinateError(f"coordinates must be two finite numbers, got {coords!r}")
    return c


class CoordinateProfile(ABC):
    """One way of writing canvas coordinates."""

    name: str = ""

    @abstractmethod
    def to_pixel(self, coords: Sequence[float], canvas: Frame) -> NDArray[np.float64]:
        """Profile coordinates -> canvas pixel ``[x, y]``."""

    @abstractmethod
    def from_pixel(self, xy: Sequence[float], canvas: Frame) -> NDArray[np.float64]:
        """Canvas pixel ``[x, y]`` -> profile coordinates."""

    @abstractmethod
    def describe(self, canvas: Frame) -> str:
        """The sentence telling a model how to write a point on this Canvas."""

    def to_panel(self, coords: Sequence[float], canvas: PanelFrame) -> tuple[Any, NDArray[np.float64]]:
        """Profile coordinates -> (panel, panel pixel ``[u, v]``)."""
        x, y = self.to_pixel(coords, canvas)
        return canvas.locate(x, y)

    def from_panel(self, panel: str, uv: Sequence[float], canvas: PanelFrame) -> NDArray[np.float64]:
        """(panel, panel pixel) -> profile coordinates."""
        return self.from_pixel(canvas.to_canvas(panel, np.asarray(uv, dtype=np.float64)), canvas)


class PixelXY(CoordinateProfile):
    name = "pixel_xy"

    def to_pixel(self, coords, canvas):
        return _pair(coords)

    def from_pixel(self, xy, canvas):
        return _pair(xy)

    def describe(self, canvas):
        return (
            f"Points are [x, y] in pixels of the whole {canvas.width}x{canvas.height} Canvas image: "
            "x grows to the right from the left edge, y grows downwards from the top edge."
        )


class NormXY1000(CoordinateProfile):
    name = "norm_xy_1000"

    def to_pixel(self, coords, canvas):
        c = _pair(coords)
        return c / 1000.0 * [canvas.width, canvas.height]

    def from_pixel(self, xy, canvas):
        return _pair(xy) / [canvas.width, canvas.height] * 1000.0

    def describe(self, canvas):
        return (
            "Points are [x, y] on the whole Canvas image, each scaled to 0-1000: [0, 0] is the top-left "
            "corner, [1000, 1000] the bottom-right; x runs left to right, y top to bottom."
        )


class NormYX1000(CoordinateProfile):
    name = "norm_yx_1000"

    def to_pixel(self, coords, canvas):
        c = _pair(coords)
        return c[::-1] / 1000.0 * [canvas.width, canvas.height]

    def from_pixel(self, xy, canvas):
        return (_pair(xy) / [canvas.width, canvas.height] * 1000.0)[::-1]

    def describe(self, canvas):
        return (
            "Points are [y, x] on the whole Canvas image (row first), each scaled to 0-1000: [0, 0] is the "
            "top-left corner, [1000, 1000] the bottom-right; y runs top to bottom, x left to right."
        )


PROFILES: dict[str, CoordinateProfile] = {p.name: p for p in (PixelXY(), NormXY1000(), NormYX1000())}


def get_profile(name: str) -> CoordinateProfile:
    """The profile registered as ``name``."""
    if name not in PROFILES:
        raise CoordinateError(f"unknown coordinate profile {name!r}; profiles are: {', '.join(PROFILES)}")
    return PROFILES[name]
