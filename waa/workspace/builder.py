"""One turn of the visual action workspace: capture -> Contact views -> panels -> Canvas.

:class:`VisualWorkspace` owns a point-cloud source, remembers the previous Contact
views (for the stability term) and the last Canvas (for drags). Panels:

* ``now`` ("NOW"): the source's own agentview image when it has one (``rgbd``),
  otherwise the simulator's agentview image (a one-pass render);
* ``contact_front`` / ``contact_side``: splat renders of the cloud through the
  selected Contact cameras (with depth and labels: drags are drawn here);
* ``wrist``: the same for the wrist camera.

Splat-rendered panels are shaded (:mod:`waa.workspace.shading`: eye-dome lighting,
normals, held-object rim, interaction-region emphasis). Every panel gets the overlays:
the whole ghost robot (arm and hand) where it projects, TCP marker, anchors, region
outlines, arrows.

The Contact panels are splatted in a helper thread while this one draws the camera
panels: MuJoCo's drawing lets go of Python's GIL, so the two overlap (about 40-55 ms of
a ~220 ms Canvas on two cores). The helper never draws with GL, whose contexts stay in
the calling thread.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, wait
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
from waa.workspace.ghost import GhostSpec, blend_ghost, ghost_points, ghost_splat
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
        self._sim_model: int | None = None
        self._memo = CaptureMemo()
        self._world: SimWorld | None = None
        self._helper: ThreadPoolExecutor | None = None

    def close(self) -> None:
        if self._helper is not None:
            self._helper.shutdown(wait=True)
            self._helper = None
        if self._sim_renderer is not None:
            self._sim_renderer.close()
            self._sim_renderer = None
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
            self._sim_renderer = FastRGBDRenderer(world.model, world.T_world_base)
            self._sim_model = id(world.model)
        s = self.config.panel_size
        return self._sim_renderer.render_rgbd(world.data, world.camera(name, s, s))

    def _image_key(self, world: SimWorld, name: str) -> tuple:
        s = self.config.panel_size
        return name, camera_key(world.camera(name, s, s))

    def _image_panel(self, world: SimWorld, capture: Capture, name: str) -> PanelRender:
        s = self.config.panel_size
        key = self._image_key(world, name)
        return self._memo.get("image", key, lambda: _frozen(_frame_panel(self._camera_frame(world, capture, name), s)))

    def _draws_images(self, world: SimWorld, capture: Capture, names: Sequence[str]) -> bool:
        """Whether a camera panel of ``names`` will be drawn this turn (neither the source's own
        image nor kept from the previous Canvas of this capture)."""
        return any(n not in capture.frames and not self._memo.has("image", self._image_key(world, n)) for n in names)

    def _splat(self, camera: Camera, capture: Capture, region: InteractionRegion) -> PanelRender:
        def render() -> PanelRender:
            c = capture.cloud
            cfg = self.config
            pr = render_points(camera, self._points32(c.points), c.colors, c.labels, cfg.splat, spacing=c.spacing)
            splat_px = typical_splat_px(camera, pr.depth, cfg.splat)
            pr.rgb = shade_panel(
                pr.rgb, pr.depth, pr.label, camera, cfg.shading, region.center, region.radius, splat_px
            )
            return _frozen(pr)

        key = (camera_key(camera), array_key(region.center), region.radius)
        return self._memo.get("contact", key, render)

    def _points32(self, points: NDArray[np.float64]) -> NDArray[np.float32]:
        # projection runs in single precision: convert the cloud once per capture, not per view
        return self._memo.get("points32", (), lambda: points.astype(np.float32), count=False)

    def _decorate(self, pr: PanelRender, capture: Capture, ghost: GhostSpec | None, ov: Overlays) -> NDArray:
        rgb = pr.rgb
        if ghost is not None:
            key = (ghost, camera_key(pr.camera))
            gdepth, hit = self._memo.get("ghost_splat", key, lambda: self._ghost_splat(pr, ghost))
            rgb = blend_ghost(rgb, pr.depth, gdepth, hit)
        img = Image.fromarray(rgb)
        d = ImageDraw.Draw(img)
        for r in ov.regions:
            draw_region(d, pr.camera, r)
        for a in ov.arrows:
            draw_arrow(d, pr.camera, a)
        for a in ov.anchors:
            draw_anchor(d, pr.camera, a)
        draw_tcp_marker(d, pr.camera, capture.robot.tcp_position)
        return np.asarray(img)

    def _make_panels(
        self, make: dict[str, Callable[[], PanelRender]], sw: Stopwatch, drawn: bool
    ) -> dict[str, PanelRender]:
        """Every panel of ``make``, each timed as ``panel_<name>``: the Contact panels in the helper
        thread while the camera panels are ``drawn`` here; when none is (the source's own images,
        or kept ones), one Contact panel here beside the other (all here without ``overlap_panels``)."""

        def timed(name: str) -> PanelRender:
            with sw.stage(f"panel_{name}"):
                return make[name]()

        away = [n for n in make if n in CONTACT_PANELS] if self.config.overlap_panels else []
        away = away if drawn else away[:1]
        if not away:
            return {n: timed(n) for n in make}
        if self._helper is None:
            self._helper = ThreadPoolExecutor(max_workers=1, thread_name_prefix="waa-splat")
        future = self._helper.submit(lambda: {n: timed(n) for n in away})
        try:
            made = {n: timed(n) for n in make if n not in away}
        finally:
            wait([future])  # never leave the helper writing into the memo after this turn
        made.update(future.result())
        return made

    def _ghost_splat(self, pr: PanelRender, ghost: GhostSpec) -> tuple[NDArray, NDArray]:
        pts = self._memo.get("ghost_points", (ghost,), lambda: self._ghost_points(ghost))
        return ghost_splat(pr.camera, pts)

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
        make: dict[str, Callable[[], PanelRender]] = {
            "now": lambda: self._image_panel(world, cap, GLOBAL_CAMERA),
            "contact_front": lambda: self._splat(views.front, cap, region),
            "contact_side": lambda: self._splat(views.side, cap, region),
        }
        if self.config.show_wrist:
            make["wrist"] = lambda: self._image_panel(world, cap, WRIST_CAMERA)
        with sw.stage("render"):
            images = [GLOBAL_CAMERA, WRIST_CAMERA] if self.config.show_wrist else [GLOBAL_CAMERA]
            made = self._make_panels(make, sw, drawn=self._draws_images(world, cap, images))
        titles = {"now": "NOW", "contact_front": "Contact Front", "contact_side": "Contact Side", "wrist": "Wrist"}
        renders = [(name, titles[name], made[name], name in CONTACT_PANELS) for name in make]
        with sw.stage("overlay_compose"):
            # the paper draws the target configuration, arm and hand, in every view
            panels = [
                Panel(name, title, pr.camera, self._decorate(pr, cap, ov.ghost, ov), pr.depth, pr.label, contact)
                for name, title, pr, contact in renders
            ]
            canvas = compose_canvas(
                panels,
                columns=2,
                meta={"source": cap.source, "privileged": cap.privileged, "contact_terms": views.terms},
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
