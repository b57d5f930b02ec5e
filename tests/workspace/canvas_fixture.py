"""A synthetic Canvas: two orthogonal Contact panels around a synthetic gripper + NOW."""

from __future__ import annotations

import numpy as np

from tests.workspace.synthetic import TCP, scene_cloud
from waa.workspace.canvas import Canvas, Panel, compose_canvas
from waa.workspace.splat import render_points
from waa.world.camera import Camera

SIZE = 200


def contact_cameras() -> tuple[Camera, Camera]:
    front = Camera.look_at("contact_front", TCP + [0.35, 0.0, 0.2], TCP, SIZE, SIZE, 45.0)
    side = Camera.look_at("contact_side", TCP + [0.0, 0.35, 0.25], TCP, SIZE, SIZE, 45.0)
    return front, side


def make_canvas() -> Canvas:
    cloud = scene_cloud()
    panels = []
    glob = Camera.look_at("agentview", [1.3, 0.0, 0.8], [0.5, 0.0, 0.0], SIZE, SIZE, 45.0)
    for name, title, cam, contact in [
        ("now", "NOW", glob, False),
        ("contact_front", "Contact Front", contact_cameras()[0], True),
        ("contact_side", "Contact Side", contact_cameras()[1], True),
    ]:
        pr = render_points(cam, cloud.points, cloud.colors, cloud.labels)
        panels.append(Panel(name, title, cam, pr.rgb, pr.depth, pr.label, contact))
    canvas = compose_canvas(panels, columns=2)
    canvas.tcp = TCP.copy()
    return canvas


def robot_points() -> np.ndarray:
    c = scene_cloud()
    return c.points[c.labels == 1]
