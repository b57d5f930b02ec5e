"""The ``vlm`` grounding backend: a vision-language model points or boxes the query in the global view.

Not privileged: it sees only the view's RGB image and lifts the answer with the view's
metric depth (what an RGB-D camera measures). ``locate_point`` asks for a point and lifts
the depth under it (the nearest valid depth within a few pixels, so a point on an edge
does not fall through to the background). ``detect_region`` asks for a box, lifts the
pixels inside it and drops the supporting surface: points no higher than the box's border
ring (plus a tolerance) are background, the rest is the region. Coordinates follow the
run's coordinate profile applied to the view image (e.g. ``norm_yx_1000`` for Gemini).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from waa.models.coordinates import ImageSize
from waa.perception.grounding.base import GroundingBackend, GroundingError, NotVisibleError, register_grounding
from waa.perception.grounding.box_region import BoxLift, region_from_box
from waa.perception.grounding.types import Point, Region
from waa.world.camera import Camera

if TYPE_CHECKING:
    from waa.models.config import ModelConfig
    from waa.world.base import World

_TOOLS = [
    ("point_at", "The spot, as one point in the stated coordinates.", "point", 2),
    ("box_around", "Tight box: top-left point then bottom-right point, in the stated coordinates.", "box", 4),
]


@dataclass(frozen=True)
class VLMGroundingConfig:
    """Settings of the ``vlm`` backend.

    Attributes:
        model: The model endpoint; ``None`` reads ``WAA_GROUNDING_MODEL`` or ``WAA_MODEL`` (and
            ``WAA_BASE_URL``) when the backend is first used.
        profile: Coordinate profile the model writes in (the run's ``--profile``).
        depth_window: Half size (px) of the window searched for a valid depth around a point.
        surface_tolerance_m: Height above the box border below which points count as the support.
        min_points: Fewest region points kept after removing the support (else all box points).
        context_radius: Scene points this far around the region become its collision context (m).
    """

    model: ModelConfig | None = None
    profile: str = "pixel_xy"
    depth_window: int = 3
    surface_tolerance_m: float = 0.006
    min_points: int = 20
    context_radius: float = 0.12

    def __post_init__(self) -> None:
        from waa.models.coordinates import get_profile

        get_profile(self.profile)
        if self.depth_window < 0 or self.min_points < 1:
            raise ValueError("depth_window must be >= 0 and min_points >= 1")
        if self.surface_tolerance_m < 0 or self.context_radius <= 0:
            raise ValueError("surface_tolerance_m must be >= 0 and context_radius > 0")


def view_frame(rgb: NDArray[np.uint8]) -> ImageSize:
    """The view image as a frame the coordinate profiles write on (its pixels are the Canvas pixels)."""
    h, w = rgb.shape[:2]
    return ImageSize(int(w), int(h))


def lift_pixel(camera: Camera, depth: NDArray[np.floating], uv: NDArray[np.float64], window: int) -> NDArray:
    """Base-frame point under pixel ``uv``: its own depth, else the nearest valid one within ``window`` px.

    Raises:
        NotVisibleError: When no valid depth lies near the pixel (sky, out of range).
    """
    h, w = depth.shape
    col, row = int(np.clip(np.floor(uv[0]), 0, w - 1)), int(np.clip(np.floor(uv[1]), 0, h - 1))
    best = None
    for r in range(max(0, row - window), min(h, row + window + 1)):
        for c in range(max(0, col - window), min(w, col + window + 1)):
            z = float(depth[r, c])
            if np.isfinite(z) and z > 0:
                d = (r - row) ** 2 + (c - col) ** 2
                if best is None or d < best[0]:
                    best = (d, z)
    if best is None:
        raise NotVisibleError(f"no depth near pixel ({uv[0]:.0f}, {uv[1]:.0f}) of {camera.name}; point at a surface")
    return camera.unproject(np.asarray(uv, float), best[1])


@register_grounding
class VLMGrounding(GroundingBackend):
    """Grounding by a VLM on the view image, lifted with depth (module docstring)."""

    name = "vlm"
    config_class = VLMGroundingConfig
    privileged = False

    def __init__(self, config: VLMGroundingConfig | None = None, backend: Any | None = None) -> None:
        super().__init__(config)
        self._backend = backend
        self._cache: dict[tuple, Point] = {}

    def reset(self) -> None:
        self._cache.clear()

    # ------------------------------------------------------------------ model
    def backend(self) -> Any:
        if self._backend is None:
            import os

            from waa.models.client import ChatBackend
            from waa.models.config import ModelConfig

            model = self.config.model or ModelConfig.from_env(os.environ.get("WAA_GROUNDING_MODEL"))
            self._backend = ChatBackend(model, role="grounding")
        return self._backend

    def ask(self, kind: str, query: str, rgb: NDArray[np.uint8], camera: Camera) -> NDArray[np.float64]:
        """Canvas pixels the model answered: (2,) for ``point``, (2, 2) corners for ``box``."""
        from waa.models.arguments import parse_arguments
        from waa.models.coordinates import get_profile
        from waa.models.prompts import load_prompt

        if not isinstance(query, str) or not query.strip():
            raise GroundingError(f"query must name something in the scene, got {query!r}")
        canvas = view_frame(rgb)
        profile = get_profile(self.config.profile)
        coords = profile.describe(canvas).replace("Canvas image", "image").replace("Canvas", "image")
        b = self.backend()
        ask = "Point at" if kind == "point" else "Box"
        messages = [
            {"role": "system", "content": load_prompt("grounding", coordinate_text=coords)},
            {"role": "user", "content": [{"type": "text", "text": f"{ask}: {query}"}, b.image_part(rgb)]},
        ]
        reply = b.complete(messages, _tool_schemas(kind))
        if len(reply.calls) != 1:
            raise GroundingError(f"the grounding model gave {len(reply.calls)} answers for {query!r}; try again")
        call = reply.calls[0]
        try:
            args = parse_arguments(call.arguments)
        except Exception as e:
            raise GroundingError(f"the grounding model's answer for {query!r} did not decode: {e}") from None
        if call.name == "not_visible":
            raise NotVisibleError(f"the grounding model does not see {query!r}: {args.get('reason', '')}".strip())
        key, n = ("point", 2) if kind == "point" else ("box", 4)
        vals = args.get(key)
        if call.name not in ("point_at", "box_around") or not isinstance(vals, list) or len(vals) != n:
            raise GroundingError(f"the grounding model answered {call.name}({args}) for {query!r}; expected {key}")
        try:
            pts = [profile.to_pixel(vals[i : i + 2], canvas) for i in range(0, n, 2)]
        except Exception as e:
            raise GroundingError(f"the grounding model's {key} {vals} is not a valid position: {e}") from None
        out = np.array(pts, dtype=np.float64)
        out[..., 0] = np.clip(out[..., 0], 0, canvas.width - 1e-3)
        out[..., 1] = np.clip(out[..., 1], 0, canvas.height - 1e-3)
        return out[0] if kind == "point" else np.sort(out, axis=0)

    # ------------------------------------------------------------------ interface
    def locate_point(
        self, world: World, query: str, view: Camera, within: Region | None = None, force_refresh: bool = False
    ) -> Point:
        key = (query.strip().lower() if isinstance(query, str) else query, view.name, view.T_base_cam.tobytes())
        key += (round(float(getattr(world, "sim_time", 0.0)), 6),)
        if not force_refresh and key in self._cache:
            return self._cache[key]
        frame = world.render(view)
        uv = self.ask("point", query, frame.rgb, view)
        pos = lift_pixel(view, frame.depth, uv, self.config.depth_window)
        if within is not None and not within.contains(pos, 0.02)[0]:
            raise GroundingError(f"the model's point for {query!r} lies outside {within.words}")
        point = Point(
            query=query,
            position=np.asarray(pos, np.float64),
            pixel=uv,
            view=view,
            on=query,
            kind="surface",
            description=f"VLM point at pixel ({uv[0]:.0f}, {uv[1]:.0f}) of {view.name}, lifted with depth",
            name="the surface the grounding model pointed at",
            backend=self.name,
            privileged=False,
        )
        self._cache[key] = point
        return point

    def detect_region(self, world: World, query: str, view: Camera, within: Region | None = None) -> Region:
        frame = world.render(view)
        box = self.ask("box", query, frame.rgb, view)
        (u0, v0), (u1, v1) = np.floor(box[0]).astype(int), np.ceil(box[1]).astype(int)
        u1, v1 = max(u1, u0 + 1), max(v1, v0 + 1)
        c = self.config
        region = region_from_box(
            view,
            frame.depth,
            (int(u0), int(v0), int(u1), int(v1)),
            query=query,
            label="_".join(query.lower().split())[:60],
            backend=self.name,
            note="located by a VLM box in the global view; the far side is not observed",
            lift=BoxLift(c.surface_tolerance_m, c.min_points, c.context_radius),
            within=within,
        )
        region.name = "the box the grounding model drew in the global view"
        return region


def _tool_schemas(kind: str) -> list[dict[str, Any]]:
    name, desc, key, n = _TOOLS[0] if kind == "point" else _TOOLS[1]
    coords = {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n, "description": desc}
    reason = {"type": "string", "description": "Why it cannot be located."}
    return [
        {
            "type": "function",
            "function": {
                "name": name,
                "description": desc,
                "parameters": {"type": "object", "properties": {key: coords}, "required": [key]},
            },
        },
        {
            "type": "function",
            "function": {
                "name": "not_visible",
                "description": "The requested thing is not in the image.",
                "parameters": {"type": "object", "properties": {"reason": reason}, "required": ["reason"]},
            },
        },
    ]
