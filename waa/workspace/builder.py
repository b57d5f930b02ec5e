"""One turn of the visual action workspace: capture -> Contact views -> panels -> Canvas.

:class:`VisualWorkspace` owns a point-cloud source, remembers the previous Contact
views (for the stability term) and the last Canvas (for drags). Panels:

* ``now`` ("NOW"): the source's own agentview image when it has one (``rgbd``),
  otherwise the simulator's agentview image (one pass, or the movable geoms over a kept
  layer of the unmovable ones: :mod:`waa.workspace.static_layer`);
* ``contact_front`` / ``contact_side``: splat renders of the cloud through the
  selected Contact cameras (with depth and labels: drags are drawn here);
* ``wrist``: the same for the wrist camera.

Splat-rendered panels are shaded (:mod:`waa.workspace.shading`: eye-dome lighting,
normals, held-object rim, interaction-region emphasis). Every panel gets the overlays:
the whole ghost robot (arm and hand) where it projects, TCP marker, anchors, region
outlines, arrows.

A helper thread finds the interaction region and the Contact views and splats the Contact
panels while this one draws the camera panels; whichever is free takes the next Contact panel
(:mod:`waa.workspace.jobs`). MuJoCo's drawing and most of numpy's work let go of Python's GIL,
so on two cores the two overlap. The helper never draws with GL, whose contexts stay in the
calling thread.

Panel size: splat, shading and overlay settings are tuned for :data:`REFERENCE_PANEL` (320 px)
panels; larger panels scale them (``SplatConfig.scaled``, ``ShadingConfig.scaled``, the marks'
``scale``), so a 1024 px panel shows the 320 px picture at its own resolution: splats as wide in
the picture (wider than 8 px on coarse grids), gaps closed as far, outlines and rims as thick.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image, ImageDraw

from waa.config_flags import IntArg, flag
from waa.perception.sources.base import Capture, PointCloudSource
from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.perception.sources.labels import PointLabel
from waa.stopwatch import Stopwatch
from waa.workspace.canvas import Canvas, Panel, compose_canvas
from waa.workspace.contact_views import ContactViewConfig, ContactViews, select_contact_views
from waa.workspace.drag import DragConfig, DragResult, convert_drag
from waa.workspace.ghost import GHOST_SPLAT, GhostSpec, blend_ghost, ghost_points, ghost_splat
from waa.workspace.jobs import share_jobs
from waa.workspace.overlays import (
    Anchor,
    DragArrow,
    RegionMark,
    draw_anchor,
    draw_arrow,
    draw_region,
    draw_tcp_marker,
)
from waa.workspace.region import InteractionRegion, interaction_region
from waa.workspace.reuse import CaptureMemo, array_key, camera_key
from waa.workspace.shading import ShadingConfig, shade_panel
from waa.workspace.splat import PanelRender, SplatConfig, render_points, typical_splat_px
from waa.workspace.static_layer import StaticLayers
from waa.world.camera import Camera
from waa.world.types import CameraFrame

if TYPE_CHECKING:
    from waa.world.sim import SimWorld

GLOBAL_CAMERA = "agentview"
WRIST_CAMERA = "robot0_eye_in_hand"
CONTACT_PANELS = ("contact_front", "contact_side")
#: Named panel edges (px): ``default`` is ours; ``paper`` the paper's Canvas, whose panels are 1024 px
#: wide (its figures crop 1024-px columns from a two-column Canvas).
PANEL_SIZES = {"default": 320, "paper": 1024}
_GhostSplat = tuple[NDArray[np.float32], NDArray[np.bool_]]  # the ghost's depth and coverage in a panel
#: The panel edge (px) the splat, shading and overlay settings are tuned for; larger panels scale them
#: (:attr:`WorkspaceConfig.panel_scale`), so a panel of any size shows the same picture at its resolution.
REFERENCE_PANEL = PANEL_SIZES["default"]


@dataclass(frozen=True)
class WorkspaceConfig:
    """Panel size (px, square; the paper's panels are about 1024 px wide), the Contact-view
    objective, splatting and shading, the active profile."""

    panel_size: int = field(
        default=PANEL_SIZES["default"],
        metadata=flag("--panel-size", "Canvas panel edge, px", type=IntArg(64, presets=PANEL_SIZES)),
    )
    contact: ContactViewConfig = field(default_factory=ContactViewConfig)
    splat: SplatConfig = field(default_factory=SplatConfig)
    shading: ShadingConfig = field(default_factory=ShadingConfig)
    drag: DragConfig = field(default_factory=DragConfig)
    profile: str = "pixel_xy"
    show_wrist: bool = True
    overlap_panels: bool = True  # splat the Contact panels in a helper thread (see the module docstring)

    @property
    def panel_scale(self) -> float:
        """Panel edge over :data:`REFERENCE_PANEL`: pixel sizes of splats, outlines and marks grow with it
        (never shrink: smaller panels keep the tuned ones)."""
        return self.panel_size / REFERENCE_PANEL

    def __post_init__(self) -> None:
        if self.panel_size < 64:
            raise ValueError("panel_size must be at least 64 px")
        if (self.contact.width, self.contact.height) != (self.panel_size, self.panel_size):
            # the Contact cameras render straight into panels, so they share the panel size
            object.__setattr__(self, "contact", replace(self.contact, width=self.panel_size, height=self.panel_size))


@dataclass
class Overlays:
    """What to draw on top of the views this turn."""

    ghost: GhostSpec | None = None
    anchors: Sequence[Anchor] = ()
    regions: Sequence[RegionMark] = ()
    arrows: Sequence[DragArrow] = ()


def _frozen(pr: PanelRender) -> PanelRender:
    """``pr`` with read-only arrays: kept renders are shared by later Canvases, never changed."""
    for a in (pr.rgb, pr.depth, pr.label):
        if a is not None:
            a.flags.writeable = False
    return pr


def _frame_panel(frame: CameraFrame, size: int) -> PanelRender:
    """A camera image as a panel at ``size`` (nearest-neighbour depth keeps it exact)."""
    cam = frame.camera.resized(size, size)
    rgb = np.asarray(Image.fromarray(frame.rgb).resize((size, size), Image.BILINEAR))
    depth = np.asarray(Image.fromarray(frame.depth).resize((size, size), Image.NEAREST))
    return PanelRender(cam, rgb, depth, None)


class VisualWorkspace:
    """Builds the Canvas of a world's current state; see the module docstring."""

    def __init__(self, source: PointCloudSource, config: WorkspaceConfig | None = None) -> None:
        self.source = source
        self.config = config or WorkspaceConfig()
        self.previous_views: ContactViews | None = None
        self.last_canvas: Canvas | None = None
        self.last_capture: Capture | None = None
        self.timings: dict[str, float] = {}
        self._sim_renderer: FastRGBDRenderer | None = None
        self._sim_layers: StaticLayers | None = None
        self._sim_model: int | None = None
        self._memo = CaptureMemo()
        self._world: SimWorld | None = None
        self._helper: ThreadPoolExecutor | None = None
        # the settings at this panel size (the same objects at the reference size)
        scale = self.config.panel_scale
        self._splat_config = self.config.splat.scaled(scale)
        self._shading_config = self.config.shading.scaled(scale)
        self._ghost_config = GHOST_SPLAT.scaled(scale)

    def close(self) -> None:
        if self._helper is not None:
            self._helper.shutdown(wait=True)
            self._helper = None
        if self._sim_renderer is not None:
            self._sim_renderer.close()
            self._sim_renderer = None
            self._sim_layers = None
        self.source.close()
        self._memo.clear()

    def forget_views(self) -> None:
        """Drop the previous Contact views (a new episode)."""
        self.previous_views = None
        self._memo.clear()

    # ------------------------------------------------------------------ panels
    def _camera_frame(self, world: SimWorld, capture: Capture, name: str) -> CameraFrame:
        """The source's own image of camera ``name`` when it has one, else the simulator's (one pass)."""
        if name in capture.frames:
            return capture.frames[name]
        if self._sim_renderer is None or self._sim_model != id(world.model):
            if self._sim_renderer is not None:
                self._sim_renderer.close()
            self._sim_renderer = FastRGBDRenderer(world.model, world.T_world_base)
            self._sim_layers = StaticLayers(self._sim_renderer)
            self._sim_model = id(world.model)
        s = self.config.panel_size
        return self._sim_layers.render(world.data, world.camera(name, s, s))

    def _image_key(self, world: SimWorld, name: str) -> tuple:
        s = self.config.panel_size
        return name, camera_key(world.camera(name, s, s))

    def _image_panel(self, world: SimWorld, capture: Capture, name: str) -> PanelRender:
        s = self.config.panel_size
        key = self._image_key(world, name)
        return self._memo.get("image", key, lambda: _frozen(_frame_panel(self._camera_frame(world, capture, name), s)))

    def _splat(self, camera: Camera, capture: Capture, region: InteractionRegion) -> PanelRender:
        def render() -> PanelRender:
            c = capture.cloud
            splat, shading = self._splat_config, self._shading_config
            pr = render_points(camera, self._points32(c.points), c.colors, c.labels, splat, spacing=c.spacing)
            splat_px = typical_splat_px(camera, pr.depth, splat)
            pr.rgb = shade_panel(pr.rgb, pr.depth, pr.label, camera, shading, region.center, region.radius, splat_px)
            return _frozen(pr)

        key = (camera_key(camera), array_key(region.center), region.radius)
        return self._memo.get("contact", key, render)

    def _points32(self, points: NDArray[np.float64]) -> NDArray[np.float32]:
        # projection runs in single precision: convert the cloud once per capture, not per view
        return self._memo.get("points32", (), lambda: points.astype(np.float32), count=False)

    def _decorate(self, pr: PanelRender, capture: Capture, ghost: _GhostSplat | None, ov: Overlays) -> NDArray:
        rgb = pr.rgb if ghost is None else blend_ghost(pr.rgb, pr.depth, *ghost)
        img = Image.fromarray(rgb)
        d = ImageDraw.Draw(img)
        k = self.config.panel_scale
        for r in ov.regions:
            draw_region(d, pr.camera, r, scale=k)
        for a in ov.arrows:
            draw_arrow(d, pr.camera, a, scale=k)
        for a in ov.anchors:
            draw_anchor(d, pr.camera, a, scale=k)
        draw_tcp_marker(d, pr.camera, capture.robot.tcp_position, scale=k)
        return np.asarray(img)

    def _panel(
        self, name: str, make: Callable[[], PanelRender], ghost: GhostSpec | None, sw: Stopwatch
    ) -> tuple[PanelRender, _GhostSplat | None]:
        """Panel ``name`` (timed as ``panel_<name>``) and the ghost's splat in its camera (``ghost_<name>``)."""
        with sw.stage(f"panel_{name}"):
            pr = make()
        if ghost is None:
            return pr, None
        with sw.stage(f"ghost_{name}"):
            pts = self._memo.get("ghost_points", (ghost,), lambda: self._ghost_points(ghost))
            key = (ghost, camera_key(pr.camera))
            return pr, self._memo.get("ghost_splat", key, lambda: ghost_splat(pr.camera, pts, self._ghost_config))

    def _ghost_points(self, ghost: GhostSpec) -> NDArray[np.float64]:
        # every other surface sample: ~4 mm apart, as dense as the ghost's splats need
        return ghost_points(self._world, self.source.surface, ghost)[::2]

    # ------------------------------------------------------------------ the turn
    def build_canvas(
        self,
        world: SimWorld,
        target: ArrayLike | None = None,
        target_points: NDArray[np.float64] | None = None,
        overlays: Overlays | None = None,
    ) -> Canvas:
        """Capture the world and compose this turn's Canvas.

        Args:
            world: The world to look at (never moved).
            target: Current target point (base frame), e.g. a located point.
            target_points: Points of the current target region, e.g. a detected object.
            overlays: Ghost preview and marks to draw.
        """
        ov = overlays or Overlays()
        s = self.config.panel_size
        sw = Stopwatch()
        self._world = world
        with sw.stage("capture"):
            cap = self.source.capture(world)
        self._memo.begin(cap)
        tcp = cap.robot.tcp_position
        if ov.ghost is not None:
            # FK on the robot surface's own MuJoCo data, which one thread at a time may use: here, first
            self._memo.get("ghost_points", (ov.ghost,), lambda: self._ghost_points(ov.ghost))

        def views_of() -> tuple[InteractionRegion, ContactViews]:
            self._points32(cap.cloud.points)  # before any splat asks for it, in either thread
            with sw.stage("region"):
                region = self._memo.get(
                    "region",
                    (array_key(target), array_key(target_points)),
                    lambda: interaction_region(cap.cloud, tcp, target=target, target_points=target_points),
                )
            with sw.stage("select"):
                prev = self.previous_views
                views = self._memo.get(
                    "views",
                    (id(region), None if prev is None else (camera_key(prev.front), camera_key(prev.side))),
                    lambda: select_contact_views(region, world.camera(GLOBAL_CAMERA, s, s), prev, self.config.contact),
                )
            return region, views

        def contact(name: str) -> Callable[[tuple[InteractionRegion, ContactViews]], tuple]:
            def job(rv: tuple[InteractionRegion, ContactViews]) -> tuple:
                region, views = rv
                camera = views.front if name == "contact_front" else views.side
                return self._panel(name, lambda: self._splat(camera, cap, region), ov.ghost, sw)

            return job

        def image(name: str, camera: str) -> Callable[[], tuple]:
            return lambda: self._panel(name, lambda: self._image_panel(world, cap, camera), ov.ghost, sw)

        images = [("now", GLOBAL_CAMERA)] + ([("wrist", WRIST_CAMERA)] if self.config.show_wrist else [])
        if self.config.overlap_panels and self._helper is None:
            self._helper = ThreadPoolExecutor(max_workers=1, thread_name_prefix="waa-splat")
        with sw.stage("render"):
            (_, views), drawn, splatted = share_jobs(
                self._helper if self.config.overlap_panels else None,
                views_of,
                [image(n, c) for n, c in images],
                [contact(n) for n in CONTACT_PANELS],
            )
        made = dict(zip([n for n, _ in images] + list(CONTACT_PANELS), drawn + splatted, strict=True))
        order = ["now", *CONTACT_PANELS] + (["wrist"] if self.config.show_wrist else [])
        titles = {"now": "NOW", "contact_front": "Contact Front", "contact_side": "Contact Side", "wrist": "Wrist"}
        with sw.stage("overlay_compose"):
            # the paper draws the target configuration, arm and hand, in every view
            panels = []
            for name in order:
                pr, ghost = made[name]
                rgb = self._decorate(pr, cap, ghost, ov)
                panels.append(Panel(name, titles[name], pr.camera, rgb, pr.depth, pr.label, name in CONTACT_PANELS))
            canvas = compose_canvas(
                panels,
                columns=2,
                meta={"source": cap.source, "privileged": cap.privileged, "contact_terms": views.terms},
                scale=self.config.panel_scale,
            )
            canvas.tcp = tcp.copy()
        self.previous_views = views
        self.last_canvas, self.last_capture = canvas, cap
        self.timings = {**sw.total(), "reused": float(len(self._memo.hits))}
        return canvas

    def drag(
        self, axis: str, end: Sequence[float], start: Sequence[float] | None = None, profile: str | None = None
    ) -> DragResult:
        """Convert a drag drawn on the last Canvas (see :func:`convert_drag`)."""
        if self.last_canvas is None or self.last_capture is None:
            raise RuntimeError("no Canvas yet: call build_canvas(world) first")
        cap = self.last_capture
        robot = cap.cloud.points[cap.mask(PointLabel.ROBOT)]
        return convert_drag(self.last_canvas, axis, end, start, profile or self.config.profile, robot, self.config.drag)
