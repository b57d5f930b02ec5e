"""Choosing one object among look-alikes from the instruction's spatial words.

Pure geometry on grounded centroids (base frame): the scripted pilot grounds the
candidates and the anchors, then asks :func:`choose_instance` which candidate the
words describe.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from waa.agents.scripted.instruction import Selector

#: How far (m) below an anchor's top side the centre of an object on it may lie: a top side is uneven
#: (a stove's box top is its frame, the burner a bowl stands on is lower).
ON_TOP_TOL = 0.02


def segment_distance(p: NDArray, a: NDArray, b: NDArray) -> float:
    """Horizontal distance from ``p`` to the segment ``a``–``b``."""
    p, a, b = (np.asarray(v, float)[:2] for v in (p, a, b))
    ab = b - a
    t = 0.0 if not ab.any() else float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def _xy_dist(p: NDArray, q: NDArray) -> float:
    return float(np.linalg.norm(np.asarray(p, float)[:2] - np.asarray(q, float)[:2]))


def choose_instance(
    candidates: Mapping[str, NDArray],
    selector: Selector | None,
    anchors: Sequence[NDArray] = (),
    scene_center: NDArray | None = None,
    among: Mapping[str, NDArray] | None = None,
) -> str:
    """The label of the candidate that ``selector`` picks.

    Args:
        candidates: label -> centroid (base frame) of every look-alike.
        selector: The spatial words (``None``: the first candidate).
        anchors: Centroids of the selector's anchor objects, in its order; for ``on``, the centre
            of the anchor's top side.
        scene_center: Where "the table centre" is (for ``center``).
        among: Every look-alike, when ``candidates`` leaves some out (those other phrases
            named): "the middle one" is the middle of them all, not of those left.
    """
    if not candidates:
        raise ValueError("no candidates to choose from")
    labels = list(candidates)
    if selector is None or len(labels) == 1:
        return labels[0]
    c = {k: np.asarray(v, float) for k, v in candidates.items()}
    rel = selector.relation

    def pick(key, reverse: bool = False) -> str:
        return sorted(labels, key=key, reverse=reverse)[0]

    if rel in ("between", "not_between") and len(anchors) >= 2:
        return pick(lambda k: segment_distance(c[k], anchors[0], anchors[1]), reverse=rel == "not_between")
    if rel in ("next_to", "in") and anchors:
        return pick(lambda k: _xy_dist(c[k], anchors[0]))
    if rel == "on" and anchors:
        # on top of the anchor (its point: the centre of its top side): the look-alikes whose centre is
        # not below that top (within ON_TOP_TOL) first, the nearest in plan of them (a bowl in the
        # cabinet's drawer is nearer the cabinet's centre than the bowl on top of it); with none, close
        # in plan and high
        above = [k for k in labels if c[k][2] > anchors[0][2] - ON_TOP_TOL]
        if above:
            return sorted(above, key=lambda k: _xy_dist(c[k], anchors[0]))[0]
        return pick(lambda k: _xy_dist(c[k], anchors[0]) - 0.5 * max(0.0, c[k][2] - anchors[0][2]))
    if rel == "center" and scene_center is not None:
        return pick(lambda k: _xy_dist(c[k], scene_center))
    if rel in ("left", "right"):  # as the scene camera, facing the robot, sees it: "left" is -y (LIBERO's init regions)
        return pick(lambda k: c[k][1], reverse=rel == "right")
    if rel in ("front", "back"):  # the robot faces +x: "front" of the table is far side, nearer the viewer
        return pick(lambda k: c[k][0], reverse=rel == "front")
    if rel == "middle":
        mean = np.mean([np.asarray(v, float) for v in (among or c).values()], axis=0)
        return pick(lambda k: _xy_dist(c[k], mean))
    return labels[0]
