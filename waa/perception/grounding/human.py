"""The ``human`` grounding backend: a person clicks (or boxes) the spot on the Canvas.

Not privileged: the clicked pixel is lifted with the depth rendered for that panel of the
Canvas the person was shown (what the agent sees), through that panel's calibration. The
person's gesture travels inside the query of the ordinary tools, so the trace holds a plain
``locate_point`` / ``detect_region`` call:

* ``locate_point(query="bowl rim @ [x, y]")``: the surface under Canvas pixel ``[x, y]``;
* ``detect_region(query="red cube @ [x0, y0, x1, y1]")``: the points inside that box of one
  panel, less the surface they stand on (points no higher than the box's border ring).

Coordinates are always Canvas pixels (``pixel_xy``) whatever the run's profile: the GUI
writes them. The words before ``@`` name the thing (they become the region label).

``human+sim`` is the backend of an agent episode a person may take over: gestures are lifted
as above, queries in words go to the ``sim`` backend, so the agent grounds as before (and the
backend is recorded as privileged, like ``sim``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from waa.models.errors import CoordinateError
from waa.perception.grounding.base import GroundingBackend, GroundingError, register_grounding
from waa.perception.grounding.box_region import BoxLift, region_from_box
from waa.perception.grounding.types import Point, Region
from waa.perception.grounding.vlm import lift_pixel
from waa.perception.sources.labels import PointLabel
from waa.world.camera import Camera

if TYPE_CHECKING:
    from waa.world.base import World

_NUM = r"-?\d+(?:\.\d+)?"
_GESTURE = re.compile(rf"^(?P<words>.*?)\s*@\s*\[(?P<nums>\s*{_NUM}(?:\s*,\s*{_NUM})*\s*)\]\s*$", re.S)


@dataclass(frozen=True)
class HumanGroundingConfig:
    """Settings of the ``human`` backend.

    Attributes:
        depth_window: Half size (px) of the window searched for a valid depth around a click.
        surface_tolerance_m: Height above the box border below which points count as the support.
        min_points: Fewest region points kept after removing the support (else all box points).
        context_radius: Scene points this far around the region become its collision context (m).
    """

    depth_window: int = 3
    surface_tolerance_m: float = 0.006
    min_points: int = 20
    context_radius: float = 0.12

    def __post_init__(self) -> None:
        if self.depth_window < 0 or self.min_points < 1:
            raise ValueError("depth_window must be >= 0 and min_points >= 1")
        if self.surface_tolerance_m < 0 or self.context_radius <= 0:
            raise ValueError("surface_tolerance_m must be >= 0 and context_radius > 0")


def is_gesture(query: Any) -> bool:
    """Whether ``query`` ends with a gesture ``@ [..]`` (a click or a box on the Canvas)."""
    return isinstance(query, str) and _GESTURE.match(query) is not None


def parse_gesture(query: Any, count: int) -> tuple[str, list[float]]:
    """Split ``"words @ [n1, n2, ...]"`` into the words and ``count`` numbers.

    Raises:
        GroundingError: When the query does not end with ``@ [..]`` holding ``count`` numbers.
    """
    shape = "[x, y]" if count == 2 else "[x0, y0, x1, y1]"
    m = _GESTURE.match(query) if isinstance(query, str) else None
    if m is None:
        raise GroundingError(
            f"the human grounding backend reads a gesture on the Canvas: end the query with '@ {shape}' "
            f"in Canvas pixels (e.g. 'red cube @ {shape}'); got {query!r}"
        )
    nums = [float(v) for v in m.group("nums").split(",")]
    if len(nums) != count:
        raise GroundingError(f"expected {count} numbers after '@' ({shape}), got {len(nums)} in {query!r}")
    return m.group("words").strip(), nums


@register_grounding
class HumanGrounding(GroundingBackend):
    """A person's clicks and boxes lifted with the clicked panel's depth (module docstring)."""

    name = "human"
    config_class = HumanGroundingConfig
    privileged = False

    def __init__(self, config: HumanGroundingConfig | None = None) -> None:
        super().__init__(config)
        self.canvas: Any | None = None

    def observe_canvas(self, canvas: Any) -> None:
        self.canvas = canvas

    def _panel_at(self, x: float, y: float) -> tuple[Any, np.ndarray]:
        if self.canvas is None:
            raise GroundingError("no Canvas has been shown yet, so a click cannot be lifted")
        try:
            return self.canvas.locate(x, y)
        except CoordinateError as e:
            raise GroundingError(str(e)) from None

    def locate_point(
        self, world: World, query: str, view: Camera, within: Region | None = None, force_refresh: bool = False
    ) -> Point:
        words, (x, y) = parse_gesture(query, 2)
        panel, uv = self._panel_at(x, y)
        pos = lift_pixel(panel.camera, panel.depth, uv, self.config.depth_window)
        if within is not None and not within.contains(pos, 0.02)[0]:
            raise GroundingError(f"the clicked point lies outside {within.words}")
        return Point(
            query=query,
            position=np.asarray(pos, np.float64),
            pixel=np.asarray(uv, np.float64),
            view=panel.camera,
            on=words or "clicked surface",
            kind="surface",
            description=f"clicked at pixel ({uv[0]:.0f}, {uv[1]:.0f}) of {panel.title}, lifted with its depth",
            backend=self.name,
            privileged=False,
            name=f"the surface clicked in {panel.title}",
        )

    def detect_region(self, world: World, query: str, view: Camera, within: Region | None = None) -> Region:
        words, (x0, y0, x1, y1) = parse_gesture(query, 4)
        xa, xb, ya, yb = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
        panel, uv0 = self._panel_at(xa, ya)
        panel_b, _ = self._panel_at(xb - 1e-3, yb - 1e-3)
        if panel_b.name != panel.name:
            raise GroundingError(f"the box spans {panel.title} and {panel_b.title}: draw it inside one panel")
        cam = panel.camera
        u0, v0 = int(np.floor(uv0[0])), int(np.floor(uv0[1]))
        u1, v1 = max(int(np.ceil(uv0[0] + xb - xa)), u0 + 1), max(int(np.ceil(uv0[1] + yb - ya)), v0 + 1)
        c = self.config
        robot = None
        if panel.label is not None:  # the robot's own body is known from its kinematics
            robot = panel.label == int(PointLabel.ROBOT)
        region = region_from_box(
            cam,
            panel.depth,
            (u0, v0, u1, v1),
            query=query,
            label="_".join(words.lower().split())[:60] or "boxed_region",
            backend=self.name,
            note=f"boxed by a person in {panel.title}; the far side is not observed",
            where=f" in {panel.title}",
            lift=BoxLift(c.surface_tolerance_m, c.min_points, c.context_radius),
            within=within,
            exclude=robot,
        )
        region.name = f"the box drawn in {panel.title}"
        return region


@register_grounding
class HumanOverSimGrounding(HumanGrounding):
    """Gestures lifted with depth (a person taking over), words grounded by ``sim`` (the agent)."""

    name = "human+sim"
    privileged = True

    def __init__(self, config: HumanGroundingConfig | None = None) -> None:
        from waa.perception.grounding.sim import SimGrounding

        super().__init__(config)
        self.words = SimGrounding()

    def reset(self) -> None:
        self.words.reset()

    def locate_point(
        self, world: World, query: str, view: Camera, within: Region | None = None, force_refresh: bool = False
    ) -> Point:
        if is_gesture(query):
            return super().locate_point(world, query, view, within, force_refresh)
        return self.words.locate_point(world, query, view, within, force_refresh)

    def detect_region(self, world: World, query: str, view: Camera, within: Region | None = None) -> Region:
        if is_gesture(query):
            return super().detect_region(world, query, view, within)
        return self.words.detect_region(world, query, view, within)
