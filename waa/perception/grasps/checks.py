"""Fit and collision checks of grasp candidates, vectorised over the candidates of one rotation.

A candidate is a tool rotation ``R`` and a TCP position ``p``. With the points rotated once,
``q = x R`` (row vectors), a point's tool coordinates are ``q - t`` with ``t = p R``: every box
of the gripper model (:class:`~waa.perception.grasps.gripper_model.GripperModel`) is the same
axis-aligned box ``[lo, hi]`` for every candidate of that rotation, shifted by its ``t``. So the
candidates that share a rotation (the depths of a top-down pinch, the heights and depths of a
side grasp) are checked together:

1. the points are rotated once per rotation;
2. for each box they are cropped to the union of its shifted copies,
   ``[lo + min_k t_k, hi + max_k t_k]``, widened by :data:`CROP_MARGIN` — far more than the
   rounding of ``q - t`` (~1e-16 m), so a crop never drops a point that a box holds;
3. the few points left are tested against all shifted boxes at once, ``lo <= q - t_k <= hi``.

Each point's arithmetic (``q - t_k``, then the comparisons) is the one a test of that candidate
alone over all points would do, so the answers are the same bit for bit: this only skips the
points that cannot be inside.

The clearance (distance from the bare gripper boxes to the nearest point within
:data:`REACH` of the TCP) is a minimum over points and boxes. A point within distance ``m`` of
a box lies inside the box widened by ``m`` on every side, so the minimum over the points in
the widened boxes is exact whenever it is ``<= m``: :func:`clearances` measures every
candidate's up to a given ``m`` (a score that stops rewarding clearance beyond ``m`` needs no
more), and :func:`clearance` measures one pose's exactly, pruning the points with a lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from waa.perception.grasps.candidates import Candidate
from waa.perception.grasps.gripper_model import box_distance
from waa.perception.grasps.types import GraspConfig

#: How much wider than the union of a box's shifted copies the points are cropped (m).
CROP_MARGIN = 1e-9
#: Only points this close to the TCP count for the clearance (the hand reaches ~0.13 m from it).
REACH = 0.2
#: Points whose exact distance gives :func:`clearance` its first upper bound.
_PROBES = 16
#: Clearance when no point lies within :data:`REACH` (m).
FREE_CLEARANCE = 0.1


@dataclass(frozen=True)
class Fit:
    """A candidate that fits and is free of collision.

    Attributes:
        position: TCP centred between the pads on the pinched points (3,), base frame.
        width: Extent of the pinched points along the closing direction (m).
        clearance: Distance from the bare gripper boxes to the nearest scene point (m),
            ``inf`` where more than :func:`check_candidates` was asked to measure.
    """

    position: NDArray[np.float64]
    width: float
    clearance: float


def check_candidates(
    cands: list[Candidate],
    obj: NDArray[np.float64],
    ctx: NDArray[np.float64],
    cfg: GraspConfig,
    clearance_up_to: float,
) -> list[Fit | str]:
    """Check every candidate; a string says why one failed (the first failed check).

    For each candidate, in order: some object points lie between the pads; their extent along
    the closing direction fits (``min_width`` to ``max_width``); the TCP is moved to their
    middle (edge pinches stay where they were sampled: the inner finger stands on the object
    by design); the inflated finger and palm boxes, swept back along the approach, hold no
    object point; they and the gap between the fingers hold no scene point.

    Args:
        cands: Candidates (each ``R`` is compared bytewise to group them by rotation).
        obj: The object's points (N, 3).
        ctx: Scene points around it (M, 3), the object's own excluded.
        cfg: Sampler settings (gripper model, margins, approach length).
        clearance_up_to: Clearances above this (m) are not measured: ``inf`` in the fits (a
            score term that saturates needs no more; measure those kept with :func:`clearance`).

    Returns:
        One :class:`Fit` or reason per candidate, in the candidates' order.
    """
    groups: dict[bytes, list[int]] = {}
    for i, c in enumerate(cands):
        groups.setdefault(c.R.tobytes(), []).append(i)
    out: list[Fit | str] = [""] * len(cands)
    for idx in groups.values():
        for i, r in zip(idx, _check_rotation([cands[i] for i in idx], obj, ctx, cfg, clearance_up_to), strict=True):
            out[i] = r
    return out


def _check_rotation(
    cands: list[Candidate], obj: NDArray[np.float64], ctx: NDArray[np.float64], cfg: GraspConfig, clearance_up_to: float
) -> list[Fit | str]:
    """:func:`check_candidates` for candidates that share one rotation."""
    g = cfg.gripper
    R = cands[0].R
    obj_r, ctx_r = obj @ R, ctx @ R
    t = np.array([c.position @ R for c in cands])
    pinched, lo, hi = pinch_span(obj_r, t, g.pad_zone())
    res: list[Fit | str] = [""] * len(cands)
    pos: dict[int, NDArray[np.float64]] = {}
    width: dict[int, float] = {}
    for k, c in enumerate(cands):
        if not pinched[k]:
            res[k] = "nothing between the pads"
            continue
        width[k] = float(hi[k] - lo[k])
        if width[k] > cfg.max_width:
            res[k] = f"wider than {cfg.max_width * 100:.1f} cm"
        elif width[k] < cfg.min_width:
            res[k] = "too thin a pinch"
        else:
            pos[k] = c.position if c.kind == "edge" else c.position + c.R[:, 0] * 0.5 * (lo[k] + hi[k])
    body = g.body_boxes(cfg.clearance, cfg.approach_distance, cfg.tip_clearance)
    inner = [k for k in pos if cands[k].kind != "edge"]
    if inner:
        cut = any_hits(obj_r, np.array([pos[k] @ R for k in inner]), body)
        for k in np.asarray(inner)[cut]:
            res[k] = "fingers or palm inside the object"
            del pos[k]
    if not pos:
        return res
    keys = list(pos)
    tp = np.array([pos[k] @ R for k in keys])
    swept, bare = [*body, g.gap_box(cfg.clearance, cfg.approach_distance)], g.body_boxes()
    # one crop of the scene serves both: what the swept boxes might hold, what lies near the bare ones
    lo, hi = _union(swept, tp)
    lo_b, hi_b = _union(bare, tp, clearance_up_to)
    ctx_r = crop(ctx_r, np.minimum(lo, lo_b), np.maximum(hi, hi_b))
    if len(ctx_r):
        hit = any_hits(ctx_r, tp, swept)
        for k in np.asarray(keys)[hit]:
            res[k] = "collides with the scene"
        keys, tp = [k for k, h in zip(keys, hit, strict=True) if not h], tp[~hit]
    clear = clearances(ctx_r, tp, bare, clearance_up_to)
    for k, cl in zip(keys, clear, strict=True):
        res[k] = Fit(pos[k], width[k], float(cl))
    return res


def crop(q: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64]) -> NDArray[np.float64]:
    """The points of ``q`` (N, 3) inside ``[lo, hi]`` widened by :data:`CROP_MARGIN`."""
    lo, hi = lo - CROP_MARGIN, hi + CROP_MARGIN
    keep = (q[:, 0] >= lo[0]) & (q[:, 0] <= hi[0])  # column by column: ~5x faster than np.all(axis=1)
    keep &= (q[:, 1] >= lo[1]) & (q[:, 1] <= hi[1])
    keep &= (q[:, 2] >= lo[2]) & (q[:, 2] <= hi[2])
    return q[keep]


def _union(boxes: list[NDArray[np.float64]], t: NDArray[np.float64], pad: float = 0.0) -> tuple[NDArray, NDArray]:
    """Bounds of every box shifted by every offset in ``t`` (K, 3), widened by ``pad``."""
    lo = np.min([b[0] for b in boxes], axis=0) + t.min(axis=0) - pad
    hi = np.max([b[1] for b in boxes], axis=0) + t.max(axis=0) + pad
    return lo, hi


def _inside(q: NDArray[np.float64], t: NDArray[np.float64], box: NDArray[np.float64]) -> NDArray[np.bool_]:
    """(K, n): whether point ``j`` lies in ``box`` shifted by ``t[k]`` (``lo <= q - t <= hi``)."""
    d = q[None, :, :] - t[:, None, :]
    return np.all((d >= box[0]) & (d <= box[1]), axis=2)


def pinch_span(
    q: NDArray[np.float64], t: NDArray[np.float64], zone: NDArray[np.float64]
) -> tuple[NDArray[np.bool_], NDArray[np.float64], NDArray[np.float64]]:
    """Which offsets ``t`` (K, 3) put points of ``q`` in ``zone``, and their tool-X range there.

    Returns:
        ``(any, lo, hi)``, each (K,): whether ``zone + t_k`` holds a point, and the least and
        greatest ``q_x - t_kx`` of those it holds (``inf`` / ``-inf`` when none).
    """
    sub = crop(q, zone[0] + t.min(axis=0), zone[1] + t.max(axis=0))
    if not len(sub):
        return np.zeros(len(t), bool), np.full(len(t), np.inf), np.full(len(t), -np.inf)
    inside = _inside(sub, t, zone)
    x = sub[None, :, 0] - t[:, None, 0]
    return inside.any(axis=1), np.where(inside, x, np.inf).min(axis=1), np.where(inside, x, -np.inf).max(axis=1)


def any_hits(q: NDArray[np.float64], t: NDArray[np.float64], boxes: list[NDArray[np.float64]]) -> NDArray[np.bool_]:
    """(K,): whether any of ``boxes``, shifted by ``t[k]``, holds a point of ``q`` (N, 3)."""
    hit = np.zeros(len(t), bool)
    near = crop(q, *_union(boxes, t))
    for box in boxes:
        todo = ~hit
        if not todo.any():
            break
        sub = crop(near, box[0] + t[todo].min(axis=0), box[1] + t[todo].max(axis=0))
        if len(sub):
            hit[todo] = _inside(sub, t[todo], box).any(axis=1)
    return hit


def clearances(
    q: NDArray[np.float64], t: NDArray[np.float64], boxes: list[NDArray[np.float64]], up_to: float
) -> NDArray[np.float64]:
    """(K,): distance from ``boxes`` shifted by ``t[k]`` to the nearest point of ``q`` within
    :data:`REACH` of ``t[k]`` where it is at most ``up_to``, ``inf`` where it is more.

    Only the points inside the shifted boxes widened by ``up_to`` are measured (the others are
    farther than ``up_to`` from every box)."""
    out = np.full(len(t), np.inf)
    if not len(t):
        return out
    near = crop(q, *_union(boxes, t, up_to))
    for box in boxes:
        sub = crop(near, box[0] + t.min(axis=0) - up_to, box[1] + t.max(axis=0) + up_to)
        if not len(sub):
            continue
        d = sub[None, :, :] - t[:, None, :]
        dist = box_distance(d.reshape(-1, 3), box).reshape(len(t), -1)
        dist = np.where(np.linalg.norm(d, axis=2) < REACH, dist, np.inf)
        out = np.minimum(out, dist.min(axis=1))
    out[out > up_to] = np.inf
    return out


def clearance(
    ctx: NDArray[np.float64], R: NDArray[np.float64], position: NDArray[np.float64], boxes: list[NDArray[np.float64]]
) -> float:
    """Distance from ``boxes`` (tool frame) at the pose ``(R, position)`` to the nearest scene
    point within :data:`REACH` of the TCP (:data:`FREE_CLEARANCE` when there is none).

    A point's distance to the bounding box of all ``boxes`` is a lower bound of its distance to
    each; the exact distance of the few points with the least bound is an upper bound ``U`` of
    the answer, which only points whose lower bound is at most ``U`` can reach."""
    d = ctx @ R - position @ R
    d = d[np.linalg.norm(d, axis=1) < REACH]
    if not len(d):
        return FREE_CLEARANCE
    bound = np.stack([np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)])
    lower = box_distance(d, bound)
    if len(d) > _PROBES:
        probe = d[np.argpartition(lower, _PROBES)[:_PROBES]]
        upper = min(float(box_distance(probe, b).min()) for b in boxes)
        d = d[lower <= upper + CROP_MARGIN]
    return min(float(box_distance(d, b).min()) for b in boxes)
