"""Drags previewed before they are sent: the same conversion ``move_tcp_delta`` will apply.

The page sends the drag's two Canvas pixels; :func:`preview_drag` converts them with
:func:`waa.workspace.drag.convert_drag` on the Canvas the person sees and answers the bounded
displacement, the note when it was shortened, and the line to draw (start and clamped end
projected into the panel), plus the ``move_tcp_delta`` arguments in the run's coordinates.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from waa.agents.pilot import PilotView
from waa.workspace.drag import AXES, DragConfig, convert_drag
from waa.workspace.errors import DragError


def auto_axis(start: Sequence[float], end: Sequence[float]) -> str:
    """The axis a free-hand drag means: mostly sideways, mostly up/down, or both."""
    dx, dy = abs(end[0] - start[0]), abs(end[1] - start[1])
    if dx >= 2.5 * dy:
        return "horizontal"
    if dy >= 2.5 * dx:
        return "vertical"
    return "diagonal"


def preview_drag(
    view: PilotView,
    start: Sequence[float],
    end: Sequence[float],
    axis: str = "auto",
    from_tcp: bool = True,
    config: DragConfig | None = None,
) -> dict[str, Any]:
    """Convert a drag drawn between two Canvas pixels, without moving anything.

    Args:
        view: The view the drag was drawn on.
        start, end: Canvas pixels ``[x, y]``.
        axis: ``horizontal``, ``vertical``, ``diagonal`` or ``auto`` (from the drag's direction).
        from_tcp: Start at the finger-pad midpoint (the call omits ``start``) instead of the surface
            under the start pixel.
        config: The harness's drag settings (bounds); the defaults when omitted.

    Returns:
        ``ok`` with ``delta_m``, ``requested_m``, ``note``, ``panel``, ``line`` (Canvas pixels of
        the start and the bounded end) and ``call`` (the ``move_tcp_delta`` arguments); or ``ok``
        false and the ``error`` the tool would answer.
    """
    if axis == "auto":
        axis = auto_axis(start, end)
    if axis not in AXES:
        return {"ok": False, "error": f"axis must be auto or one of {', '.join(AXES)}, got {axis!r}"}
    canvas, profile = view.canvas, view.profile
    args: dict[str, Any] = {"axis": axis, "end": [round(float(v), 2) for v in profile.from_pixel(end, canvas)]}
    if not from_tcp:
        args["start"] = [round(float(v), 2) for v in profile.from_pixel(start, canvas)]
    try:
        d = convert_drag(canvas, axis, args["end"], args.get("start"), profile, None, config)
    except DragError as e:
        return {"ok": False, "error": f"move_tcp_delta: {e}", "axis": axis}
    cam = canvas.panel(d.panel).camera
    uv, _ = cam.project(np.stack([d.start_xyz, d.start_xyz + d.delta]))
    line = [[float(v) for v in canvas.to_canvas(d.panel, p)] for p in uv]
    return {
        "ok": True,
        "axis": axis,
        "panel": d.panel,
        "delta_m": [float(v) for v in d.delta],
        "requested_m": [float(v) for v in d.requested],
        "note": d.note,
        "start_kind": d.start_kind,
        "line": line,
        "call": {"name": "move_tcp_delta", "arguments": args},
    }
