"""Drags computed from the Canvas calibration, as any pilot would draw them.

To move the TCP by a base-frame displacement ``d``, project the TCP and ``TCP + d``
through a Contact panel's camera, and write the end pixel in the active coordinate
profile. The harness turns the drawn drag back into 3-D with the same calibration.

A horizontal drag moves only along its panel's horizontal direction (projected onto
the table), and a diagonal one only in the vertical plane the panel faces, so a
horizontal displacement in an arbitrary direction takes one drag per Contact view:
:func:`drag_for` draws the part of ``d`` that the best-aligned view can express, and
the caller drags again for what is left (the other view then expresses it).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from waa.models.coordinates import CoordinateProfile
from waa.workspace.canvas import Canvas
from waa.workspace.drag import panel_horizontal

CONTACT_PANELS = ("contact_front", "contact_side")


def _in_panel(canvas: Canvas, name: str, uv: np.ndarray, margin: float = 2.0) -> bool:
    cam = canvas.panel(name).camera
    return bool(margin <= uv[0] < cam.width - margin and margin <= uv[1] < cam.height - margin)


def expressible(camera, delta: np.ndarray, axis: str) -> np.ndarray:
    """The part of ``delta`` a drag of mode ``axis`` in the view of ``camera`` can move."""
    if axis == "vertical":
        return np.array([0.0, 0.0, delta[2]])
    h = panel_horizontal(camera)
    part = float(delta @ h) * h
    if axis == "diagonal":
        part[2] = delta[2]
    return part


def best_drag(
    canvas: Canvas,
    profile: CoordinateProfile,
    tcp: ArrayLike,
    delta: ArrayLike,
    axis: str,
    min_pixels: float = 6.0,
    max_len: float | None = None,
) -> tuple[dict, np.ndarray] | None:
    """``(move_tcp_delta arguments, displacement they draw)`` for the part of ``delta`` one view expresses.

    Picks the Contact panel that can express the largest part of ``delta`` (ties: the
    longer drag on screen), with both ends inside the image, and draws that part, shortened
    to ``max_len`` (m) when given (the harness's bound, so the drag is not cut by it). The
    start is left out: it defaults to the finger-pad midpoint. Returns ``None`` when no
    Contact panel shows the motion usably.
    """
    tcp = np.asarray(tcp, float)
    delta = np.asarray(delta, float)
    best, best_key = None, (-1.0, min_pixels)
    for name in CONTACT_PANELS:
        try:
            cam = canvas.panel(name).camera
        except Exception:
            continue
        part = expressible(cam, delta, axis)
        n = float(np.linalg.norm(part))
        if max_len is not None and n > max_len:
            part = part * (max_len / n)
        (uv0, z0), (uv1, z1) = cam.project(tcp), cam.project(tcp + part)
        if z0 <= 0 or z1 <= 0 or not (_in_panel(canvas, name, uv0) and _in_panel(canvas, name, uv1)):
            continue
        length = float(np.linalg.norm(uv1 - uv0))
        if length < min_pixels:
            continue
        key = (round(n, 3), length)  # mm resolution (before shortening), then screen length
        if key > best_key:
            best, best_key = (name, uv1, part), key
    if best is None:
        return None
    name, uv1, part = best
    end = profile.from_panel(name, uv1, canvas)
    return {"axis": axis, "end": [round(float(v), 2) for v in end]}, part


def drag_for(
    canvas: Canvas,
    profile: CoordinateProfile,
    tcp: ArrayLike,
    delta: ArrayLike,
    axis: str,
    min_pixels: float = 6.0,
) -> dict | None:
    """Arguments of ``move_tcp_delta`` that move the TCP by what a view can express of ``delta``
    (see :func:`best_drag`); ``None`` when no Contact panel shows the motion usably."""
    found = best_drag(canvas, profile, tcp, delta, axis, min_pixels)
    return None if found is None else found[0]
