"""Per-point "what was hit" labels and the non-privileged held-object segmentation.

Labels say only what a real robot can know: which points lie on its own body (from
forward kinematics) and which points move with its hand (the held object, found by
growing a region from the space between the closed finger pads). Everything else is
``SCENE``; object identities are never read from the simulator here.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

#: ``PointCloud.label_names`` of every cloud a source returns.
LABEL_NAMES = ["scene", "robot", "held"]


class PointLabel(IntEnum):
    """What a point (or a rendered pixel) belongs to; ``NONE`` marks empty pixels."""

    NONE = -1
    SCENE = 0
    ROBOT = 1
    HELD = 2


def held_object_mask(
    points: NDArray[np.float64],
    free: NDArray[np.bool_],
    pad_positions: NDArray[np.float64],
    closed: bool,
    min_opening: float = 0.004,
    link_radius: float = 0.008,
    max_reach: float = 0.12,
) -> NDArray[np.bool_]:
    """Points of the object held between the finger pads.

    Seeds are the ``free`` (not robot) points inside the slab between the two pads;
    the region then grows through neighbours closer than ``link_radius``, never
    farther than ``max_reach`` from the pad midpoint (so an object still resting on
    the table does not swallow the table). Nothing is held when the gripper is open
    or closed on nothing (pads closer than ``min_opening``).

    Args:
        points: Cloud points (N, 3), base frame.
        free: Mask of points that may belong to the held object (not robot).
        pad_positions: The two finger-pad centres (2, 3), base frame.
        closed: Whether the last gripper command was "close".
        min_opening: Pad distance below which the fingers hold nothing (m).
        link_radius: Neighbour distance of the region growing (m).
        max_reach: Largest distance of a held point from the pad midpoint (m).

    Returns:
        Boolean mask (N,) of held points.
    """
    out = np.zeros(len(points), bool)
    p1, p2 = np.asarray(pad_positions, dtype=np.float64)
    axis = p2 - p1
    opening = float(np.linalg.norm(axis))
    if not closed or opening < min_opening or len(points) == 0:
        return out
    axis /= opening
    mid = 0.5 * (p1 + p2)
    near = free & (np.linalg.norm(points - mid, axis=1) < max_reach)
    idx = np.flatnonzero(near)
    if len(idx) == 0:
        return out
    rel = points[idx] - mid
    along = rel @ axis
    across = np.linalg.norm(rel - np.outer(along, axis), axis=1)
    seeds = (np.abs(along) < 0.5 * opening) & (across < 0.015)
    if not seeds.any():
        return out
    tree = cKDTree(points[idx])
    grown = seeds.copy()
    frontier = np.flatnonzero(seeds)
    while len(frontier):
        nbrs = tree.query_ball_point(points[idx[frontier]], link_radius)
        new = np.unique(np.concatenate([np.asarray(n, dtype=np.intp) for n in nbrs]))
        new = new[~grown[new]]
        grown[new] = True
        frontier = new
    out[idx[grown]] = True
    return out
