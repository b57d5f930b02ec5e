"""Drag conversion for ``move_tcp_delta``: two points on a Contact panel -> a bounded
base-frame displacement of the gripper.

The start ``P0`` is the finger-pad midpoint (default) or the visible surface point
under the start pixel (gripper or held object, from the panel's depth). Each axis mode
allows one family of end points (paper, ``move_tcp_delta``), so the two orthogonal
Contact views give complementary corrections:

* ``horizontal``: along the panel's horizontal image direction projected onto the table
  plane (one degree of freedom per view); only the end pixel's column counts;
* ``vertical``: straight up or down; only the end pixel's row counts;
* ``diagonal``: in the vertical plane through ``P0`` spanned by those two directions
  (the plane the view shows face-on): the end pixel's ray meets it.

The displacement ``P1 - P0`` is then bounded by the motion room's
:func:`~waa.motion.local.clamp_translation` (the one source of the bounds: 3 cm
horizontally, 3 cm down, 8 cm up, 8 cm in total).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from waa.models.coordinates import CoordinateProfile, get_profile
from waa.motion.config import MotionBounds
from waa.motion.local import clamp_translation
from waa.perception.sources.labels import PointLabel
from waa.workspace.canvas import Canvas, Panel
from waa.workspace.errors import (
    CoordinateError,
    DragCrossPanelError,
    DragDegenerateError,
    DragEmptyStartError,
    DragError,
    DragNotInContactViewError,
    DragOccludedStartError,
    DragOutOfCanvasError,
    DragStationaryStartError,
)

AXES = ("horizontal", "vertical", "diagonal")


@dataclass(frozen=True)
class DragConfig:
    """Start snapping radius (px), occlusion tolerance (m), the smallest angle (deg)
    between the view ray and the allowed motion direction or plane, and the bounds."""

    snap_px: int = 3
    occlusion_tol: float = 0.01
    min_ray_angle_deg: float = 8.0
    bounds: MotionBounds = field(default_factory=MotionBounds)

    def __post_init__(self) -> None:
        if self.snap_px < 0 or self.occlusion_tol <= 0 or not 0 < self.min_ray_angle_deg < 90:
            raise ValueError("snap_px >= 0, occlusion_tol > 0 and 0 < min_ray_angle_deg < 90 are required")


@dataclass
class DragResult:
    """A converted drag.

    Attributes:
        axis: The axis mode.
        panel: Panel the drag was drawn in.
        start_xyz: 3-D start point ``P0`` (base frame).
        end_xyz: 3-D end point ``P1`` before bounding.
        requested: ``P1 - P0`` (m).
        delta: The bounded displacement to apply to the TCP (m).
        note: Why it was shortened ("" when it was not).
        start_kind: ``tcp``, ``robot`` or ``held``: what the start point lies on.
    """

    axis: str
    panel: str
    start_xyz: NDArray[np.float64]
    end_xyz: NDArray[np.float64]
    requested: NDArray[np.float64]
    delta: NDArray[np.float64]
    note: str
    start_kind: str

    @property
    def shortened(self) -> bool:
        return bool(self.note)


UP = np.array([0.0, 0.0, 1.0])


def panel_horizontal(camera) -> NDArray[np.float64]:
    """The panel's horizontal image direction (image right) projected onto the table plane, unit length."""
    x = camera.T_base_cam[:3, 0]
    h = np.array([x[0], x[1], 0.0])
    n = float(np.linalg.norm(h))
    if n < 1e-6:
        raise DragDegenerateError("this view is rolled so far that its image rows run vertically: use the other view")
    return h / n


def _along_axis(p0: NDArray, axis_dir: NDArray, camera, coord: int, value: float, min_sin: float, what: str) -> NDArray:
    """The point ``p0 + s axis_dir`` whose image coordinate ``coord`` (0 = u, 1 = v) equals ``value``.

    Only that one image coordinate of the end pixel constrains the drag; the solution is
    exact for a pinhole (``u`` or ``v`` is a ratio of two linear functions of ``s``).
    """
    R, t = camera.T_base_cam[:3, :3], camera.T_base_cam[:3, 3]
    to_p0 = p0 - t
    ray = to_p0 / np.linalg.norm(to_p0)
    if np.linalg.norm(np.cross(ray, axis_dir)) < min_sin:
        raise DragDegenerateError(
            f"this view looks almost along the {what} direction, so a {what} drag is ambiguous here: "
            "draw it in the other Contact view"
        )
    pc, ac = to_p0 @ R, axis_dir @ R  # camera-frame start and axis
    k = (value - camera.K[coord, 2]) / camera.K[coord, coord]
    denom = ac[coord] - k * ac[2]
    if abs(denom) < 1e-9:
        raise DragDegenerateError(f"the drag end cannot be reached by a {what} motion in this view")
    s = (k * pc[2] - pc[coord]) / denom
    if pc[2] + s * ac[2] <= 1e-3:
        raise DragDegenerateError("the drag end lies behind the camera along the allowed direction")
    return p0 + s * axis_dir


def horizontal_endpoint(p0: NDArray, camera, uv_end: NDArray, min_sin: float) -> NDArray:
    """Along the panel's horizontal direction, to the end pixel's column (its row is ignored)."""
    return _along_axis(p0, panel_horizontal(camera), camera, 0, float(uv_end[0]), min_sin, "horizontal")


def vertical_endpoint(p0: NDArray, camera, uv_end: NDArray, min_sin: float) -> NDArray:
    """Straight up or down, to the end pixel's row (its column is ignored)."""
    return _along_axis(p0, UP, camera, 1, float(uv_end[1]), min_sin, "vertical")


def diagonal_endpoint(p0: NDArray, camera, uv_end: NDArray, min_sin: float) -> NDArray:
    """The end pixel's ray met with the vertical plane through ``p0`` spanned by the
    panel's horizontal direction and the vertical (what the panel shows face-on)."""
    o, d = camera.rays(uv_end)
    n = np.cross(panel_horizontal(camera), UP)
    denom = float(n @ d)
    if abs(denom) < min_sin:
        raise DragDegenerateError("the end point's ray runs almost parallel to the drag plane")
    t = float(n @ (p0 - o)) / denom
    if t <= 0:
        raise DragDegenerateError("the end point's ray meets the drag plane behind the camera")
    return o + t * d


def endpoint_for_axis(axis: str, p0: NDArray, panel: Panel, uv_end: NDArray, min_sin: float) -> NDArray:
    """3-D end point of a drag ending at panel pixel ``uv_end``."""
    if axis == "horizontal":
        return horizontal_endpoint(p0, panel.camera, uv_end, min_sin)
    if axis == "vertical":
        return vertical_endpoint(p0, panel.camera, uv_end, min_sin)
    if axis == "diagonal":
        return diagonal_endpoint(p0, panel.camera, uv_end, min_sin)
    raise DragError(f"axis must be one of {', '.join(AXES)}, got {axis!r}")


def _in_panel(canvas: Canvas, profile: CoordinateProfile, coords: Sequence[float], what: str) -> tuple[Panel, NDArray]:
    try:
        panel, uv = profile.to_panel(coords, canvas)
    except CoordinateError as exc:
        raise DragOutOfCanvasError(f"the drag {what} {list(coords)} lies outside every panel: {exc}") from exc
    if not panel.contact:
        contact = [p.title for p in canvas.panels if p.contact]
        raise DragNotInContactViewError(
            f"the drag {what} lies in the {panel.title} panel; drags are drawn in a Contact view "
            f"({' or '.join(contact)})"
        )
    return panel, uv


def _start_point(panel: Panel, uv: NDArray, cfg: DragConfig, robot_points: NDArray | None) -> tuple[NDArray, str]:
    """Surface point under (or snapped near) the start pixel, on the gripper or held object."""
    H, W = panel.depth.shape
    c, r = int(np.clip(uv[0], 0, W - 1)), int(np.clip(uv[1], 0, H - 1))
    lab = panel.label
    if lab is None:
        raise DragNotInContactViewError(f"the {panel.title} panel carries no depth labels for a drag start")
    k = cfg.snap_px
    r0, r1, c0, c1 = max(r - k, 0), min(r + k + 1, H), max(c - k, 0), min(c + k + 1, W)
    win = lab[r0:r1, c0:c1]
    movable = (win == int(PointLabel.ROBOT)) | (win == int(PointLabel.HELD))
    if movable.any():
        rr, cc = np.nonzero(movable)
        best = np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2)
        r, c = int(rr[best] + r0), int(cc[best] + c0)
        kind = "held" if lab[r, c] == int(PointLabel.HELD) else "robot"
        p = panel.camera.unproject(np.array([c + 0.5, r + 0.5]), float(panel.depth[r, c]))
        return p, kind
    if not np.isfinite(panel.depth[r, c]):
        raise DragEmptyStartError(
            "the drag start shows empty space: start on the gripper or the held object, or omit start "
            "to use the finger-pad midpoint"
        )
    if robot_points is not None and len(robot_points):
        ruv, rz = panel.camera.project(robot_points)
        near = (np.abs(ruv[:, 0] - (c + 0.5)) <= k + 1) & (np.abs(ruv[:, 1] - (r + 0.5)) <= k + 1)
        if np.any(near & (rz > panel.depth[r, c] + cfg.occlusion_tol)):
            raise DragOccludedStartError(
                "the gripper is hidden behind the scene at the drag start: start where the gripper is "
                "visible, use the other Contact view, or omit start"
            )
    raise DragStationaryStartError(
        "the drag start lies on a stationary object, which moving the gripper cannot move: start on "
        "the gripper or the held object, or omit start to use the finger-pad midpoint"
    )


def convert_drag(
    canvas: Canvas,
    axis: str,
    end: Sequence[float],
    start: Sequence[float] | None = None,
    profile: str | CoordinateProfile = "pixel_xy",
    robot_points: NDArray[np.float64] | None = None,
    config: DragConfig | None = None,
) -> DragResult:
    """Turn a drag drawn on ``canvas`` into a bounded TCP displacement.

    Args:
        canvas: The Canvas the drag was drawn on (its panels keep calibration and depth).
        axis: ``horizontal``, ``vertical`` or ``diagonal``.
        end: End point in the profile's coordinates.
        start: Start point in the profile's coordinates; ``None`` = the finger-pad midpoint.
        profile: The active coordinate profile (name or instance).
        robot_points: Current robot surface samples, to tell an occluded start apart.
        config: Snapping, tolerances and bounds.

    Raises:
        DragError: A subclass naming the exact problem (see :mod:`waa.workspace.errors`).
    """
    cfg = config or DragConfig()
    if axis not in AXES:
        raise DragError(f"axis must be one of {', '.join(AXES)}, got {axis!r}")
    prof = get_profile(profile) if isinstance(profile, str) else profile
    panel, uv_end = _in_panel(canvas, prof, end, "end")
    if start is None:
        if canvas.tcp is None:
            raise DragError("this Canvas has no finger-pad midpoint: give an explicit start")
        p0, kind = np.asarray(canvas.tcp, dtype=np.float64), "tcp"
    else:
        panel_s, uv_start = _in_panel(canvas, prof, start, "start")
        if panel_s.name != panel.name:
            raise DragCrossPanelError(
                f"the drag starts in {panel_s.title} but ends in {panel.title}: draw both points in one Contact view"
            )
        p0, kind = _start_point(panel, uv_start, cfg, robot_points)
    min_sin = float(np.sin(np.deg2rad(cfg.min_ray_angle_deg)))
    p1 = endpoint_for_axis(axis, p0, panel, uv_end, min_sin)
    requested = p1 - p0
    delta, note = clamp_translation(requested, cfg.bounds)
    return DragResult(axis, panel.name, p0, p1, requested, delta, note, kind)
