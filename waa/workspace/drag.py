"""Drag conversion for ``move_tcp_delta``: two points on a Contact panel -> a bounded
base-frame displacement of the gripper.

The start ``P0`` is the finger-pad midpoint (default) or the visible surface point
under the start pixel (gripper or held object, from the panel's depth). The end
pixel's ray ``o + t d`` is intersected with the set of endpoints the axis mode
allows:

* ``horizontal``: the horizontal plane ``z = P0_z`` (only x, y change);
* ``vertical``: the vertical line through ``P0`` (only z changes; closest point of
  the line to the ray);
* ``diagonal``: the vertical plane through ``P0`` facing the camera (normal = the
  view's horizontal direction), so horizontal position and height both change.

The displacement ``P1 - P0`` is then bounded by the motion room's
:func:`~waa.motion.local.clamp_translation` (the one source of the bounds).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from waa.models.coordinates import CoordinateProfile, get_profile
from waa.motion.config import MotionBounds
from waa.motion.local import clamp_translation
from waa.perception.labels import PointLabel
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
    between the end ray and the constraint surface, and the bounds."""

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


def horizontal_endpoint(p0: NDArray, origin: NDArray, direction: NDArray, min_sin: float) -> NDArray:
    """Ray ∩ plane ``z = p0_z``."""
    if abs(direction[2]) < min_sin:
        raise DragDegenerateError(
            "this view looks almost level, so a horizontal drag is ambiguous here: draw it in the other "
            "Contact view or use axis='diagonal'"
        )
    t = (p0[2] - origin[2]) / direction[2]
    if t <= 0:
        raise DragDegenerateError("the end point's ray meets the start height behind the camera")
    return origin + t * direction


def vertical_endpoint(p0: NDArray, origin: NDArray, direction: NDArray, min_sin: float) -> NDArray:
    """Point of the vertical line through ``p0`` closest to the ray."""
    up = np.array([0.0, 0.0, 1.0])
    # closest points of two lines: p0 + s up and origin + t direction
    w = p0 - origin
    b = float(up @ direction)
    denom = 1.0 - b * b
    if denom < min_sin**2:
        raise DragDegenerateError(
            "this view looks almost straight down, so a vertical drag is ambiguous: use the other Contact view"
        )
    d, e = float(up @ w), float(direction @ w)
    s = (b * e - d) / denom
    return p0 + s * up


def diagonal_endpoint(p0: NDArray, origin: NDArray, direction: NDArray, forward: NDArray, min_sin: float) -> NDArray:
    """Ray ∩ the vertical plane through ``p0`` whose normal is the view's horizontal direction."""
    n = np.array([forward[0], forward[1], 0.0])
    nn = np.linalg.norm(n)
    if nn < 1e-6:
        raise DragDegenerateError("a view looking straight down cannot express a diagonal drag")
    n /= nn
    denom = float(n @ direction)
    if abs(denom) < min_sin:
        raise DragDegenerateError("the end point's ray runs almost parallel to the drag plane")
    t = float(n @ (p0 - origin)) / denom
    if t <= 0:
        raise DragDegenerateError("the end point's ray meets the drag plane behind the camera")
    return origin + t * direction


def endpoint_for_axis(axis: str, p0: NDArray, panel: Panel, uv_end: NDArray, min_sin: float) -> NDArray:
    """3-D end point of a drag ending at panel pixel ``uv_end``."""
    o, d = panel.camera.rays(uv_end)
    if axis == "horizontal":
        return horizontal_endpoint(p0, o, d, min_sin)
    if axis == "vertical":
        return vertical_endpoint(p0, o, d, min_sin)
    if axis == "diagonal":
        return diagonal_endpoint(p0, o, d, panel.camera.forward, min_sin)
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
