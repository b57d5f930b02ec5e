"""Synthetic scenes for workspace tests: a table, an object, a gripper (no simulator)."""

from __future__ import annotations

import numpy as np

from waa.perception.sources.labels import LABEL_NAMES, PointLabel
from waa.world.pointcloud import PointCloud

TCP = np.array([0.5, 0.0, 0.15])


def box_points(center, half, step=0.004):
    """Points on the surface of an axis-aligned box."""
    c, h = np.asarray(center, float), np.asarray(half, float)
    axes = [np.arange(-h[i], h[i] + 1e-9, step) for i in range(3)]
    pts = []
    for i in range(3):
        j, k = [a for a in range(3) if a != i]
        g = np.stack(np.meshgrid(axes[j], axes[k], indexing="ij"), -1).reshape(-1, 2)
        for s in (-1, 1):
            p = np.zeros((len(g), 3))
            p[:, i] = s * h[i]
            p[:, j], p[:, k] = g[:, 0], g[:, 1]
            pts.append(p + c)
    return np.concatenate(pts)


def scene_cloud(tcp=TCP) -> PointCloud:
    """Table plane, a box object below the gripper, and a two-finger gripper at ``tcp``."""
    xs, ys = np.meshgrid(np.arange(0.2, 0.8, 0.006), np.arange(-0.3, 0.3, 0.006), indexing="ij")
    table = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1)
    obj = box_points([tcp[0], tcp[1], 0.03], [0.025, 0.025, 0.03])
    fingers = np.concatenate(
        [box_points(tcp + [0, s * 0.03, 0.0], [0.008, 0.004, 0.02], 0.003) for s in (-1, 1)]
        + [box_points(tcp + [0, 0, 0.05], [0.02, 0.045, 0.015], 0.004)]
    )
    pts = np.concatenate([table, obj, fingers])
    labels = np.concatenate(
        [
            np.full(len(table) + len(obj), int(PointLabel.SCENE)),
            np.full(len(fingers), int(PointLabel.ROBOT)),
        ]
    ).astype(np.int32)
    colors = np.full((len(pts), 3), 180, np.uint8)
    colors[labels == int(PointLabel.ROBOT)] = (240, 240, 240)
    return PointCloud(pts, colors, labels, LABEL_NAMES)
