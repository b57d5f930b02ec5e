"""A small ray-cast scene for Canvas tests: a table (z = 0) with a 6 cm block, seen by real cameras."""

from __future__ import annotations

import numpy as np

from waa.perception.sources.labels import PointLabel
from waa.workspace.canvas import Canvas, Panel, compose_canvas
from waa.world.camera import Camera

BLOCK = np.array([[-0.03, -0.03, 0.0], [0.03, 0.03, 0.06]])


def depth_image(cam: Camera) -> np.ndarray:
    """Metric z-depth of the table plane and the block per pixel (``inf`` where nothing is hit)."""
    v, u = np.mgrid[0 : cam.height, 0 : cam.width]
    o, d = cam.rays(np.column_stack([u.ravel() + 0.5, v.ravel() + 0.5]))
    with np.errstate(divide="ignore", invalid="ignore"):
        t_plane = np.where(d[:, 2] < 0, -o[:, 2] / d[:, 2], np.inf)
        t0 = (BLOCK[0] - o) / d
        t1 = (BLOCK[1] - o) / d
    near = np.nanmax(np.minimum(t0, t1), axis=1)
    far = np.nanmin(np.maximum(t0, t1), axis=1)
    t_box = np.where((near <= far) & (near > 0), near, np.inf)
    t = np.minimum(t_plane, t_box)
    z_cam = t * (d @ cam.T_base_cam[:3, 2])
    return z_cam.reshape(cam.height, cam.width).astype(np.float32)


def panel(name: str, eye, target, contact: bool, size: int = 96) -> Panel:
    cam = Camera.look_at(name, eye, target, size, size, 50.0)
    depth = depth_image(cam)
    rgb = np.full((size, size, 3), 200, np.uint8)
    label = np.where(np.isfinite(depth), int(PointLabel.SCENE), int(PointLabel.NONE)).astype(np.int8)
    return Panel(name, name.upper(), cam, rgb, depth, label, contact)


def canvas(tcp=(0.0, 0.0, 0.2)) -> Canvas:
    """NOW from above and one Contact view from the side, with the finger-pad midpoint at ``tcp``."""
    c = compose_canvas(
        [
            panel("now", (0.0, -0.25, 0.6), (0.0, 0.0, 0.0), False),
            panel("contact_front", (0.6, 0.0, 0.2), (0.0, 0.0, 0.15), True),
        ]
    )
    c.tcp = np.asarray(tcp, float)
    return c


def canvas_pixel(c: Canvas, name: str, point) -> np.ndarray:
    """Canvas pixel of base-frame ``point`` in panel ``name``."""
    uv, _ = c.panel(name).camera.project(np.asarray(point, float))
    return c.to_canvas(name, np.asarray(uv).reshape(-1)[:2])
