"""Drags computed from the Canvas calibration, as any pilot would draw them.

To move the TCP by a base-frame displacement ``d``, project the TCP and ``TCP + d``
through a Contact panel's camera, and write both pixels in the active coordinate
profile. The harness turns the drawn drag back into 3-D with the same calibration.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from waa.models.coordinates import CoordinateProfile
from waa.workspace.canvas import Canvas

CONTACT_PANELS = ("contact_front", "contact_side")


def _in_panel(canvas: Canvas, name: str, uv: np.ndarray, margin: float = 2.0) -> bool:
    cam = canvas.panel(name).camera
    return bool(margin <= uv[0] < cam.width - margin and margin <= uv[1] < cam.height - margin)


def drag_for(
    canvas: Canvas,
    profile: CoordinateProfile,
    tcp: ArrayLike,
    delta: ArrayLike,
    axis: str,
    min_pixels: float = 6.0,
) -> dict | None:
    """Arguments of ``move_tcp_delta`` that move the TCP by ``delta`` (base frame, m).

    Picks the Contact panel where the drag is longest on screen (best resolved) and both
    ends are inside the image. The start is left out: it defaults to the finger-pad
    midpoint. Returns ``None`` when no Contact panel shows the motion usably.
    """
    tcp = np.asarray(tcp, float)
    end3 = tcp + np.asarray(delta, float)
    best, best_len = None, min_pixels
    for name in CONTACT_PANELS:
        try:
            cam = canvas.panel(name).camera
        except Exception:
            continue
        (uv0, z0), (uv1, z1) = cam.project(tcp), cam.project(end3)
        if z0 <= 0 or z1 <= 0 or not (_in_panel(canvas, name, uv0) and _in_panel(canvas, name, uv1)):
            continue
        length = float(np.linalg.norm(uv1 - uv0))
        if axis == "vertical":
            length = abs(float(uv1[1] - uv0[1]))  # only the image-vertical part should carry the motion
        if length > best_len:
            best, best_len = (name, uv1), length
    if best is None:
        return None
    name, uv1 = best
    end = profile.from_panel(name, uv1, canvas)
    return {"axis": axis, "end": [round(float(v), 2) for v in end]}
